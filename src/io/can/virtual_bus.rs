//! The virtual robot's CAN side (`upright virtual-robot --io can --bus vcan0`): a simulated
//! robot ([`SimIo`](crate::io::sim::SimIo)) behind MIT-protocol actuators and a CAN IMU, for
//! testing the daemon's [`super::CanIo`] over a real (virtual) bus.
//!
//! Each actuator answers every frame sent to its id with a reply built from the simulated
//! joint (as a real MIT actuator does), obeys commands only in motor mode (no torque before
//! enter-motor-mode or after exit-motor-mode), and turns a command's `kp` into the simulator's
//! stiffness (`kp / configured kp`, averaged over the joints: the simulator has one stiffness
//! for the whole robot). The IMU frames A, B, C are sent every `period` (real-time pace).
//! `silent_after_s` stops every transmission that long after the first enter-motor-mode frame
//! (that is, once a controller has taken over; for watchdog tests).
//!
//! RT contract: none (a test tool); allocation-free in its loop anyway.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use socketcan::{CanSocket, Socket};

use super::codec::{self, EncodeCounters, ImuSample, MitReply, Special};
use super::config::CanRobot;
use super::rx::RxFrame;
use super::{MAX_BUSES, data_frame, open_socket, rx_frame};
use crate::daemon::clock::Clock;
use crate::io::{JointGoals, RobotIo, RobotState};
use crate::joints::{JointArray, ROLE_COUNT, Role};

/// How the virtual robot behaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualOptions {
    /// IMU period, s (default 0.002: 500 Hz).
    pub imu_period_s: f64,
    /// Stop transmitting this many seconds after the first enter-motor-mode frame.
    pub silent_after_s: Option<f64>,
}

impl Default for VirtualOptions {
    fn default() -> Self {
        VirtualOptions {
            imu_period_s: 0.002,
            silent_after_s: None,
        }
    }
}

/// What the virtual robot has seen, for its final report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VirtualStats {
    /// Command frames obeyed (in motor mode).
    pub commands: u64,
    /// Command frames ignored (not in motor mode).
    pub ignored: u64,
    /// Replies sent.
    pub replies: u64,
    /// IMU samples sent.
    pub imu_samples: u64,
    /// Enter-motor-mode frames received.
    pub enters: u64,
    /// Frames for no actuator of ours, or of the wrong length.
    pub rejected: u64,
}

/// Runs the virtual robot on `interfaces` (bus index = position) until `stop` is set.
pub fn run(
    robot: &CanRobot,
    mut sim: impl RobotIo,
    interfaces: &[String],
    options: VirtualOptions,
    clock: Clock,
    stop: &AtomicBool,
) -> Result<VirtualStats, String> {
    let buses = robot.bus_count().min(MAX_BUSES);
    let mut sockets: Vec<CanSocket> = Vec::new();
    for bus in 0..buses {
        // One interface serves every bus when fewer are given.
        let name = interfaces
            .get(bus)
            .or(interfaces.last())
            .ok_or_else(|| "no CAN interface given".to_string())?;
        sockets.push(open_socket(name).map_err(|e| format!("cannot open {name:?}: {e}"))?);
    }
    let mut by_id = [[u8::MAX; 256]; MAX_BUSES];
    for r in Role::ALL {
        let j = robot.joints[r];
        if let Some(slot) = by_id
            .get_mut(j.bus)
            .and_then(|b| b.get_mut(usize::from(j.id)))
        {
            *slot = r.index() as u8;
        }
    }
    let mut motor_on = [false; ROLE_COUNT];
    let mut stiffness = [0.0f64; ROLE_COUNT];
    let mut goal_vel: JointArray<f64> = JointArray::splat(0.0);
    // Wait for the simulator's first sample, so that the first replies are real.
    let mut state: RobotState = *sim.read(clock.now_ns());
    for _ in 0..1000 {
        if state.joints_t_ns > 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(1));
        state = *sim.read(clock.now_ns());
    }
    let mut goal_rad = state.joints_rad;
    let mut stats = VirtualStats::default();
    let mut n = EncodeCounters::default();
    let start_ns = clock.now_ns();
    let period_ns = (options.imu_period_s * 1e9).max(1e5) as u64;
    let mut next_imu_ns = start_ns;
    let mut seq: u16 = 0;
    let mut entered_ns: Option<u64> = None;
    // A frame the idle wait received, processed first on the next pass.
    let mut pending: Option<socketcan::CanFrame> = None;
    let send = |sock: &CanSocket, id: u32, data: &[u8]| {
        if let Some(f) = data_frame(id, data) {
            sock.write_frame(&f).is_ok()
        } else {
            false
        }
    };
    while !stop.load(Ordering::Relaxed) {
        let now = clock.now_ns();
        let silent = match (options.silent_after_s, entered_ns) {
            (Some(s), Some(t)) => now.saturating_sub(t) as f64 * 1e-9 >= s,
            _ => false,
        };
        state = *sim.read(now);
        let mut changed = false;
        let mut got_any = false;
        for (bus, sock) in sockets.iter().enumerate() {
            for _ in 0..512 {
                let frame = match pending.take().filter(|_| bus == 0) {
                    Some(f) => f,
                    None => match sock.read_frame() {
                        Ok(f) => f,
                        Err(_) => break,
                    },
                };
                got_any = true;
                let RxFrame::Data { id, data } = rx_frame(&frame) else {
                    continue;
                };
                let role = by_id
                    .get(bus)
                    .and_then(|b| b.get(id as usize))
                    .and_then(|i| Role::ALL.get(usize::from(*i)))
                    .copied();
                let Some(role) = role.filter(|_| data.len() == codec::COMMAND_LEN) else {
                    stats.rejected += 1;
                    continue;
                };
                let j = robot.joints[role];
                let i = role.index();
                match codec::special(data) {
                    Some(Special::EnterMotorMode) => {
                        stats.enters += 1;
                        entered_ns.get_or_insert(now);
                        motor_on[i] = true;
                    }
                    Some(Special::ExitMotorMode) => {
                        motor_on[i] = false;
                        stiffness[i] = 0.0;
                        changed = true;
                    }
                    Some(Special::SetZero) => {}
                    None => {
                        if motor_on[i] {
                            if let Ok(c) = codec::decode_command(data, &j.model.range) {
                                goal_rad[role] = j.to_joint_rad(c.position_rad);
                                goal_vel[role] = j.direction * c.velocity_rad_s;
                                stiffness[i] = if j.model.kp > 0.0 {
                                    (c.kp / j.model.kp).clamp(0.0, 1.0)
                                } else {
                                    0.0
                                };
                                changed = true;
                                stats.commands += 1;
                            }
                        } else {
                            stats.ignored += 1;
                        }
                    }
                }
                if !silent {
                    let reply = codec::encode_reply(
                        &MitReply {
                            id: j.id,
                            position_rad: j.to_actuator_rad(state.joints_rad[role]),
                            velocity_rad_s: j.direction * state.joint_velocities_rad_s[role],
                            torque_nm: j.direction * state.joint_efforts_nm[role],
                        },
                        &j.model.range,
                        &mut n,
                    );
                    if send(sock, robot.host_id, &reply) {
                        stats.replies += 1;
                    }
                }
            }
        }
        if changed {
            let s = stiffness.iter().sum::<f64>() / ROLE_COUNT as f64;
            sim.write(&JointGoals {
                position_rad: goal_rad,
                velocity_rad_s: goal_vel,
                stiffness: s,
            });
        }
        if now >= next_imu_ns {
            next_imu_ns = next_imu_ns.saturating_add(period_ns).max(now);
            if !silent && let Some(sock) = sockets.get(robot.imu.bus) {
                let q = state.imu_orientation.into_inner();
                let sample = ImuSample {
                    quaternion_wxyz: [q.w, q.i, q.j, q.k],
                    angular_velocity_rad_s: state.imu_angular_velocity_rad_s.into(),
                    acceleration_m_s2: state.imu_acceleration_m_s2.into(),
                    sequence: seq,
                };
                seq = seq.wrapping_add(1);
                for (id, data) in codec::encode_imu(&sample, &robot.imu.ids, &mut n) {
                    send(sock, id, &data);
                }
                stats.imu_samples += 1;
            }
        }
        if !got_any {
            // Idle: wait for a frame on the first bus, at most until the next IMU sample.
            let wait_ns = next_imu_ns
                .saturating_sub(clock.now_ns())
                .clamp(50_000, 5_000_000);
            if let Some(s) = sockets.first() {
                pending = s
                    .read_frame_timeout(Duration::from_nanos(clock.wall_ns(wait_ns)))
                    .ok();
            }
        }
    }
    // Torque off in the simulator.
    sim.write(&JointGoals {
        position_rad: state.joints_rad,
        velocity_rad_s: JointArray::splat(0.0),
        stiffness: 0.0,
    });
    sim.shutdown();
    Ok(stats)
}
