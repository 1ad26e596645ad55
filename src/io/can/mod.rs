//! The SocketCAN backend (`io = "can"`): MIT mini-cheetah protocol actuators and a CAN IMU.
//!
//! # Protocol
//!
//! Every actuator has an id (1–255) and obeys the MIT mini-cheetah protocol (classic CAN,
//! 11-bit ids, big-endian bit fields):
//!
//! - **Special frames** (to the actuator's id, 8 bytes): `FF FF FF FF FF FF FF FC` enter motor
//!   mode (torque on), `… FD` exit motor mode (torque off), `… FE` set the encoder zero.
//! - **Command** (to the actuator's id, 8 bytes): position `p` 16 bit over
//!   [−P_MAX, P_MAX] rad, velocity `v` 12 bit over [−V_MAX, V_MAX] rad/s, `kp` 12 bit over
//!   [0, KP_MAX] N·m/rad, `kd` 12 bit over [0, KD_MAX] N·m·s/rad, feed-forward torque `t`
//!   12 bit over [−T_MAX, T_MAX] N·m, each an unsigned integer mapped linearly onto its range:
//!   `b0 = p>>8, b1 = p&FF, b2 = v>>4, b3 = (v&F)<<4 | kp>>8, b4 = kp&FF, b5 = kd>>4,
//!   b6 = (kd&F)<<4 | t>>8, b7 = t&FF`. The actuator applies
//!   `τ = kp·(p − θ) + kd·(v − ω) + t`. (We always send `t = 0`, so a command can never look
//!   like a special frame, which would need `t ≥ FFC`.)
//! - **Reply** (from the actuator, on the host id, 6 bytes): `b0` = actuator id, position 16 bit,
//!   velocity 12 bit, torque 12 bit over the same ranges: `b1 = p>>8, b2 = p&FF, b3 = v>>4,
//!   b4 = (v&F)<<4 | t>>8, b5 = t&FF`. An actuator replies to every frame it receives, in
//!   motor mode or not.
//!
//! **IMU frames** (from the IMU, 8 bytes each, little-endian `i16`s, ids configurable):
//!
//! | frame | id key | bytes 0–1 | bytes 2–3 | bytes 4–5 | bytes 6–7 |
//! |---|---|---|---|---|---|
//! | A | `quaternion_id` | w | x | y | z |
//! | B | `gyro_id` | ω_x | ω_y | ω_z | sequence (u16) |
//! | C | `accel_id` | a_x | a_y | a_z | sequence (u16) |
//!
//! Quaternion components scale 1/32767 (orientation of the IMU frame in the world, z up).
//! Angular velocity in the IMU frame, 1 LSB = 0.001 rad/s (±32.767 rad/s). Specific force in
//! the IMU frame, 1 LSB = 0.002 m/s² (±65.534 m/s²). The IMU sends A, B, C per sample; a
//! sample is complete when an A and then a B and a C with one sequence number have arrived.
//!
//! # Configuration
//!
//! `robot.toml` `[can]` (see [`config`]): `host_id` (default 0), `[can.actuator_models.<type>]`
//! `p_max_rad, v_max_rad_s, kp_max, kd_max, t_max_nm` and the gains at stiffness 1 `kp, kd`;
//! `[can.joints.<role>]` `id, model, bus` (index into the daemon's interfaces, default 0),
//! `direction` (±1), `zero_offset_rad`; `[can.imu]` `bus, quaternion_id, gyro_id, accel_id`.
//! Actuator angle = direction × (joint angle − zero offset).
//!
//! Daemon config `[can]`: `interfaces` (default `["can0"]`), `startup_timeout_s` (2),
//! `stale_ms` (50).
//!
//! # Behaviour
//!
//! Start-up ([`CanIo::start`]) sends exit-motor-mode (torque off) to every actuator and waits
//! until every one has answered; only then does it send enter-motor-mode, followed by zero-gain
//! commands (no torque until the daemon raises the stiffness). A silent actuator is a start-up
//! error naming its joint, id and interface. Every tick, [`RobotIo::read`] drains up to
//! [`MAX_RX_PER_TICK`] frames per interface (non-blocking) and [`RobotIo::write`] sends one
//! command per joint: the goal clamped to the joint's limits (NaN → the last good goal), gains
//! = stiffness × the configured `kp`, `kd`, velocity = the goal velocity, `t = 0`.
//! [`RobotIo::shutdown`] sends exit-motor-mode to every actuator.
//!
//! Failure: every rejected frame is counted by kind in [`CanCounters`] (unknown id, wrong
//! length, error frame, remote frame), as are bus-off, timeouts (an actuator or the IMU silent
//! longer than `stale_ms`), full transmit queues and clamped or NaN values. Bus-off makes
//! [`RobotIo::failed`] true. Joint stamps are the *oldest* actuator's last reply, so one silent
//! actuator makes the joints stale for the watchdog.
//!
//! Units: SI, angles in rad, stamps in ns on the daemon clock.
//!
//! RT contract: [`CanIo`]'s `read` and `write` use fixed arrays only: no allocation, no locks,
//! never block (non-blocking sockets), never panic. `start` and `shutdown` are setup code.

pub mod codec;
pub mod config;
mod rx;
pub mod virtual_bus;

use std::time::Duration;

use socketcan::{
    CanDataFrame, CanFrame, CanSocket, EmbeddedFrame, Id, Socket, SocketOptions, StandardId,
};

use self::codec::{CommandEncoder, ENTER_MOTOR_MODE, EXIT_MOTOR_MODE, EncodeCounters, MitCommand};
pub use self::config::{CanRobot, CanSettings};
pub use self::rx::{CanCounters, Receiver, RxFrame};
use super::{IoError, JointGoals, RobotIo, RobotState};
use crate::daemon::clock::Clock;
use crate::joints::{JointArray, Role};
use crate::model::{JointLimits, RobotModel};

/// Most buses (interfaces) one robot may use.
pub const MAX_BUSES: usize = 4;
/// Most frames drained per interface and tick (20 replies + 3 IMU frames fit many times).
pub const MAX_RX_PER_TICK: usize = 256;

/// The SocketCAN backend. See the module docs.
#[derive(Debug)]
pub struct CanIo {
    sockets: Vec<CanSocket>,
    names: Vec<String>,
    robot: CanRobot,
    limits: JointArray<JointLimits>,
    encoders: JointArray<CommandEncoder>,
    encode: EncodeCounters,
    rx: Receiver,
    tx_dropped: u64,
    tx_frames: u64,
}

fn setup_error(message: String) -> IoError {
    IoError::Setup {
        backend: "can",
        message,
    }
}

/// A classic data frame to 11-bit `id` (`None` if `id` or `data` cannot be one).
pub fn data_frame(id: u32, data: &[u8]) -> Option<CanFrame> {
    let id = StandardId::new(u16::try_from(id).ok()?)?;
    CanDataFrame::new(Id::Standard(id), data).map(CanFrame::Data)
}

/// `frame` as the receiver sees it.
pub fn rx_frame(frame: &CanFrame) -> RxFrame<'_> {
    match frame {
        CanFrame::Data(d) => match d.id() {
            Id::Standard(s) => RxFrame::Data {
                id: u32::from(s.as_raw()),
                data: d.data(),
            },
            Id::Extended(_) => RxFrame::Extended,
        },
        CanFrame::Remote(_) => RxFrame::Remote,
        CanFrame::Error(e) => RxFrame::Error {
            class: e.error_bits(),
        },
    }
}

/// Opens `name` non-blocking with every error class delivered.
pub fn open_socket(name: &str) -> std::io::Result<CanSocket> {
    let s = CanSocket::open(name)?;
    s.set_nonblocking(true)?;
    s.set_error_filter_accept_all()?;
    Ok(s)
}

impl CanIo {
    /// Opens the interfaces, waits for every actuator to answer (torque off), then enters motor
    /// mode with zero gains. Errors name the interface, or every silent joint with its id.
    pub fn start(
        model: &RobotModel,
        robot: &CanRobot,
        settings: &CanSettings,
        clock: Clock,
    ) -> Result<CanIo, IoError> {
        let buses = robot.bus_count();
        if buses > MAX_BUSES {
            return Err(setup_error(format!("{buses} buses; at most {MAX_BUSES}")));
        }
        if settings.interfaces.len() < buses {
            return Err(setup_error(format!(
                "the robot uses {buses} bus(es) but [can] interfaces lists {}",
                settings.interfaces.len()
            )));
        }
        let mut sockets = Vec::new();
        for name in settings.interfaces.iter().take(buses) {
            let s = open_socket(name)
                .map_err(|e| setup_error(format!("cannot open CAN interface {name:?}: {e}")))?;
            sockets.push(s);
        }
        let stale_ns = (settings.stale_ms * 1e6) as u64;
        let mut io = CanIo {
            sockets,
            names: settings.interfaces.iter().take(buses).cloned().collect(),
            robot: robot.clone(),
            limits: model.limits,
            encoders: JointArray(robot.joints.0.map(|j| CommandEncoder::new(j.model.range))),
            encode: EncodeCounters::default(),
            rx: Receiver::new(robot, stale_ns),
            tx_dropped: 0,
            tx_frames: 0,
        };
        // 1. Torque off everywhere, until every actuator has answered.
        let start_ns = clock.now_ns();
        let timeout_ns = (settings.startup_timeout_s * 1e9) as u64;
        loop {
            let now = clock.now_ns();
            for r in Role::ALL {
                if !io.rx.answered(r) {
                    io.send_to(r, &EXIT_MOTOR_MODE);
                }
            }
            std::thread::sleep(Duration::from_millis(10));
            io.drain(clock.now_ns());
            if Role::ALL.iter().all(|r| io.rx.answered(*r)) {
                break;
            }
            if now.saturating_sub(start_ns) > timeout_ns {
                let missing: Vec<String> = Role::ALL
                    .iter()
                    .filter(|r| !io.rx.answered(**r))
                    .map(|r| {
                        let j = robot.joints[*r];
                        let bus = io.names.get(j.bus).map_or("?", String::as_str);
                        format!("{} (id 0x{:02x} on {bus})", r.key(), j.id)
                    })
                    .collect();
                for r in Role::ALL {
                    io.send_to(r, &EXIT_MOTOR_MODE);
                }
                return Err(setup_error(format!(
                    "no reply within {} s from {} actuator(s): {}",
                    settings.startup_timeout_s,
                    missing.len(),
                    missing.join(", ")
                )));
            }
        }
        // 2. Every actuator answered: hold where they are with zero gains, then motor mode.
        let measured = io.rx.state().joints_rad;
        for r in Role::ALL {
            let j = io.robot.joints[r];
            io.encoders[r] = CommandEncoder::with_last(
                j.model.range,
                MitCommand::limp(j.to_actuator_rad(measured[r])),
            );
            io.send_to(r, &ENTER_MOTOR_MODE);
        }
        io.write(&JointGoals {
            position_rad: measured,
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.0,
        });
        Ok(io)
    }

    fn send_to(&mut self, role: Role, data: &[u8; 8]) {
        let j = self.robot.joints[role];
        self.send(j.bus, u32::from(j.id), data);
    }

    fn send(&mut self, bus: usize, id: u32, data: &[u8]) {
        let (Some(sock), Some(frame)) = (self.sockets.get(bus), data_frame(id, data)) else {
            return;
        };
        match sock.write_frame(&frame) {
            Ok(()) => self.tx_frames = self.tx_frames.wrapping_add(1),
            Err(_) => self.tx_dropped = self.tx_dropped.wrapping_add(1),
        }
    }

    fn drain(&mut self, now_ns: u64) {
        for (bus, sock) in self.sockets.iter().enumerate() {
            for _ in 0..MAX_RX_PER_TICK {
                match sock.read_frame() {
                    Ok(f) => self.rx.accept(bus, rx_frame(&f), now_ns),
                    Err(_) => break,
                }
            }
        }
    }

    /// Every counter so far.
    pub fn counters(&self) -> CanCounters {
        let mut c = self.rx.counters();
        c.tx_frames = self.tx_frames;
        c.tx_dropped = self.tx_dropped;
        c.clamped = self.encode.clamped;
        c.nan = self.encode.nan;
        c
    }
}

impl RobotIo for CanIo {
    fn name(&self) -> &'static str {
        "can"
    }

    fn read(&mut self, now_ns: u64) -> &RobotState {
        self.drain(now_ns);
        self.rx.update(now_ns);
        self.rx.state()
    }

    fn write(&mut self, goals: &JointGoals) {
        let s = if goals.stiffness.is_finite() {
            goals.stiffness.clamp(0.0, 1.0)
        } else {
            0.0
        };
        for r in Role::ALL {
            let j = self.robot.joints[r];
            let q = goals.position_rad[r];
            // Limits first (NaN stays NaN so that the encoder repeats the last good goal).
            let q = if q.is_nan() {
                q
            } else {
                self.limits[r].clamp(q)
            };
            let cmd = MitCommand {
                position_rad: j.to_actuator_rad(q),
                velocity_rad_s: j.direction * goals.velocity_rad_s[r],
                kp: s * j.model.kp,
                kd: s * j.model.kd,
                torque_nm: 0.0,
            };
            let data = self.encoders[r].encode(&cmd, &mut self.encode);
            self.send(j.bus, u32::from(j.id), &data);
        }
    }

    fn failed(&self) -> bool {
        self.rx.counters().bus_off > 0
    }

    fn error_count(&self) -> u32 {
        self.counters().errors()
    }

    fn shutdown(&mut self) {
        eprintln!("can backend: counters {:?}", self.counters());
        for _ in 0..3 {
            for r in Role::ALL {
                self.send_to(r, &EXIT_MOTOR_MODE);
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}
