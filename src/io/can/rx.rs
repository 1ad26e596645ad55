//! The receiving side of [`super::CanIo`], free of sockets so that it is testable anywhere:
//! classifies every frame, decodes replies and IMU frames into a [`RobotState`], counts every
//! rejected frame by kind, and tracks timeouts.
//!
//! RT contract: fixed arrays only; no allocation, never panics for any frame.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::MAX_BUSES;
use super::codec::{self, FrameError, ImuAssembler};
use super::config::CanRobot;
use crate::io::RobotState;
use crate::joints::{ROLE_COUNT, Role};

/// Linux `CAN_ERR_BUSOFF` error class bit.
pub const CAN_ERR_BUSOFF: u32 = 0x0000_0040;

/// A received frame, reduced to what the receiver needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RxFrame<'a> {
    /// A classic data frame with an 11-bit id.
    Data {
        /// CAN id.
        id: u32,
        /// Payload (0–8 bytes).
        data: &'a [u8],
    },
    /// A data frame with a 29-bit id (never ours).
    Extended,
    /// A remote-transmission request (never ours).
    Remote,
    /// An error frame with its error class bits.
    Error {
        /// `CAN_ERR_*` class bits.
        class: u32,
    },
}

/// Everything the CAN backend counts (wrapping `u64`s, never reset).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CanCounters {
    /// Frames received.
    pub rx_frames: u64,
    /// Replies and IMU frames accepted.
    pub accepted: u64,
    /// Frames on an id that is neither the host's nor the IMU's, replies naming no actuator
    /// of that bus, and 29-bit ids.
    pub unknown_id: u64,
    /// Replies or IMU frames of the wrong length.
    pub wrong_length: u64,
    /// Remote-transmission requests.
    pub remote: u64,
    /// Error frames (any class).
    pub error_frames: u64,
    /// Error frames with the bus-off class.
    pub bus_off: u64,
    /// Times an actuator or the IMU fell silent for longer than the stale limit.
    pub timeouts: u64,
    /// IMU samples dropped because a part was missing.
    pub imu_incomplete: u64,
    /// Frames sent.
    pub tx_frames: u64,
    /// Frames the kernel would not queue (transmit queue full, interface down).
    pub tx_dropped: u64,
    /// Values clamped to their protocol range before encoding.
    pub clamped: u64,
    /// NaN values replaced before encoding.
    pub nan: u64,
}

impl CanCounters {
    /// The number of problems (rejected frames, error frames, timeouts, dropped sends),
    /// saturated to `u32`: what the daemon's status reports as `io_errors`.
    pub fn errors(&self) -> u32 {
        let n = self
            .unknown_id
            .saturating_add(self.wrong_length)
            .saturating_add(self.remote)
            .saturating_add(self.error_frames)
            .saturating_add(self.timeouts)
            .saturating_add(self.tx_dropped);
        u32::try_from(n).unwrap_or(u32::MAX)
    }
}

/// Which role owns actuator id `i` on a bus (`NONE` = no actuator).
const NONE: u8 = u8::MAX;

/// Classifies and decodes received frames. See the module docs.
#[derive(Debug, Clone)]
pub struct Receiver {
    robot: CanRobot,
    by_id: [[u8; 256]; MAX_BUSES],
    stale_ns: u64,
    imu: ImuAssembler,
    last_reply_ns: [u64; ROLE_COUNT],
    silent: [bool; ROLE_COUNT],
    imu_silent: bool,
    state: RobotState,
    counters: CanCounters,
}

impl Receiver {
    /// A receiver for `robot`; a part silent for longer than `stale_ns` counts as a timeout.
    pub fn new(robot: &CanRobot, stale_ns: u64) -> Receiver {
        let mut by_id = [[NONE; 256]; MAX_BUSES];
        for r in Role::ALL {
            let j = robot.joints[r];
            if let Some(bus) = by_id.get_mut(j.bus)
                && let Some(slot) = bus.get_mut(usize::from(j.id))
            {
                *slot = r.index() as u8;
            }
        }
        Receiver {
            robot: robot.clone(),
            by_id,
            stale_ns,
            imu: ImuAssembler::default(),
            last_reply_ns: [0; ROLE_COUNT],
            silent: [false; ROLE_COUNT],
            imu_silent: false,
            state: RobotState::default(),
            counters: CanCounters::default(),
        }
    }

    /// Whether `role`'s actuator has replied at least once.
    pub fn answered(&self, role: Role) -> bool {
        self.last_reply_ns.get(role.index()).is_some_and(|t| *t > 0)
    }

    /// The state decoded so far.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// The receive counters.
    pub fn counters(&self) -> CanCounters {
        let mut c = self.counters;
        c.imu_incomplete = self.imu.incomplete;
        c
    }

    fn count(&mut self, e: FrameError) {
        match e {
            FrameError::UnknownId => self.counters.unknown_id += 1,
            FrameError::WrongLength => self.counters.wrong_length += 1,
        }
    }

    /// Takes one frame received on `bus` at `now_ns` (≥ 1).
    pub fn accept(&mut self, bus: usize, frame: RxFrame<'_>, now_ns: u64) {
        self.counters.rx_frames = self.counters.rx_frames.wrapping_add(1);
        let (id, data) = match frame {
            RxFrame::Data { id, data } => (id, data),
            RxFrame::Extended => return self.count(FrameError::UnknownId),
            RxFrame::Remote => {
                self.counters.remote = self.counters.remote.wrapping_add(1);
                return;
            }
            RxFrame::Error { class } => {
                self.counters.error_frames = self.counters.error_frames.wrapping_add(1);
                if class & CAN_ERR_BUSOFF != 0 {
                    self.counters.bus_off = self.counters.bus_off.wrapping_add(1);
                }
                return;
            }
        };
        let now_ns = now_ns.max(1);
        if id == self.robot.host_id {
            match self.reply(bus, data, now_ns) {
                Ok(()) => self.counters.accepted = self.counters.accepted.wrapping_add(1),
                Err(e) => self.count(e),
            }
        } else if bus == self.robot.imu.bus && self.is_imu_id(id) {
            match self.imu.push(id, data, &self.robot.imu.ids) {
                Ok(Some(s)) => {
                    self.counters.accepted = self.counters.accepted.wrapping_add(1);
                    let [w, x, y, z] = s.quaternion_wxyz;
                    let q = Quaternion::new(w, x, y, z);
                    if q.norm() > 0.5 {
                        self.state.imu_orientation = UnitQuaternion::from_quaternion(q);
                        self.state.imu_angular_velocity_rad_s =
                            Vector3::from(s.angular_velocity_rad_s);
                        self.state.imu_acceleration_m_s2 = Vector3::from(s.acceleration_m_s2);
                        self.state.imu_t_ns = now_ns;
                        self.imu_silent = false;
                    }
                }
                Ok(None) => self.counters.accepted = self.counters.accepted.wrapping_add(1),
                Err(e) => self.count(e),
            }
        } else {
            self.count(FrameError::UnknownId);
        }
    }

    fn is_imu_id(&self, id: u32) -> bool {
        let ids = self.robot.imu.ids;
        id == ids.quaternion_id || id == ids.gyro_id || id == ids.accel_id
    }

    fn reply(&mut self, bus: usize, data: &[u8], now_ns: u64) -> Result<(), FrameError> {
        let (aid, raw) = codec::decode_reply_raw(data)?;
        let role_index = self
            .by_id
            .get(bus)
            .and_then(|b| b.get(usize::from(aid)))
            .copied()
            .unwrap_or(NONE);
        let Some(&role) = Role::ALL.get(usize::from(role_index)) else {
            return Err(FrameError::UnknownId);
        };
        let j = self.robot.joints[role];
        let r = codec::reply_values(aid, raw, &j.model.range);
        self.state.joints_rad[role] = j.to_joint_rad(r.position_rad);
        self.state.joint_velocities_rad_s[role] = j.direction * r.velocity_rad_s;
        self.state.joint_efforts_nm[role] = j.direction * r.torque_nm;
        if let Some(t) = self.last_reply_ns.get_mut(role.index()) {
            *t = now_ns;
        }
        if let Some(s) = self.silent.get_mut(role.index()) {
            *s = false;
        }
        Ok(())
    }

    /// Updates the joints' stamp (the oldest actuator's last reply) and counts new timeouts.
    pub fn update(&mut self, now_ns: u64) {
        let mut oldest = u64::MAX;
        for (t, silent) in self.last_reply_ns.iter().zip(self.silent.iter_mut()) {
            oldest = oldest.min(*t);
            if *t > 0 && !*silent && now_ns.saturating_sub(*t) > self.stale_ns {
                *silent = true;
                self.counters.timeouts = self.counters.timeouts.wrapping_add(1);
            }
        }
        self.state.joints_t_ns = if oldest == u64::MAX { 0 } else { oldest };
        let t = self.state.imu_t_ns;
        if t > 0 && !self.imu_silent && now_ns.saturating_sub(t) > self.stale_ns {
            self.imu_silent = true;
            self.counters.timeouts = self.counters.timeouts.wrapping_add(1);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use proptest::prelude::*;

    use super::super::codec::{EncodeCounters, ImuSample, MitReply, encode_imu, encode_reply};
    use super::*;

    fn wolfgang() -> CanRobot {
        CanRobot::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/wolfgang"))
            .expect("wolfgang [can]")
    }

    #[test]
    fn replies_and_imu_fill_the_state() {
        let robot = wolfgang();
        let mut rx = Receiver::new(&robot, 50_000_000);
        let mut n = EncodeCounters::default();
        for r in Role::ALL {
            let j = robot.joints[r];
            let b = encode_reply(
                &MitReply {
                    id: j.id,
                    position_rad: j.to_actuator_rad(0.25),
                    velocity_rad_s: 0.0,
                    torque_nm: 0.0,
                },
                &j.model.range,
                &mut n,
            );
            rx.accept(
                0,
                RxFrame::Data {
                    id: robot.host_id,
                    data: &b,
                },
                10,
            );
        }
        let s = ImuSample {
            quaternion_wxyz: [1.0, 0.0, 0.0, 0.0],
            angular_velocity_rad_s: [0.1, 0.2, 0.3],
            acceleration_m_s2: [0.0, 0.0, 9.81],
            sequence: 7,
        };
        for (id, data) in encode_imu(&s, &robot.imu.ids, &mut n) {
            rx.accept(robot.imu.bus, RxFrame::Data { id, data: &data }, 11);
        }
        rx.update(12);
        let st = rx.state();
        assert_eq!((st.joints_t_ns, st.imu_t_ns), (10, 11));
        for r in Role::ALL {
            assert!((st.joints_rad[r] - 0.25).abs() < 1e-3, "{r:?}");
            assert!(rx.answered(r));
        }
        assert!((st.imu_acceleration_m_s2.z - 9.81).abs() < 0.002);
        assert_eq!(rx.counters().errors(), 0);
        // Silence: one timeout per part, counted once.
        rx.update(100_000_000);
        rx.update(200_000_000);
        assert_eq!(rx.counters().timeouts, ROLE_COUNT as u64 + 1);
    }

    #[test]
    fn bad_frames_are_counted_by_kind() {
        let robot = wolfgang();
        let mut rx = Receiver::new(&robot, 1);
        let known = robot.joints[Role::RKnee].id;
        rx.accept(
            0,
            RxFrame::Data {
                id: 0x123,
                data: &[0xDE, 0xAD],
            },
            1,
        );
        rx.accept(
            0,
            RxFrame::Data {
                id: robot.host_id,
                data: &[known, 1, 2],
            },
            1,
        );
        rx.accept(
            0,
            RxFrame::Data {
                id: robot.host_id,
                data: &[0xEE, 0, 0, 0, 0, 0],
            },
            1,
        );
        rx.accept(0, RxFrame::Remote, 1);
        rx.accept(0, RxFrame::Extended, 1);
        rx.accept(
            0,
            RxFrame::Error {
                class: CAN_ERR_BUSOFF,
            },
            1,
        );
        let c = rx.counters();
        assert_eq!(
            (
                c.unknown_id,
                c.wrong_length,
                c.remote,
                c.error_frames,
                c.bus_off
            ),
            (3, 1, 1, 1, 1)
        );
        assert_eq!(c.accepted, 0);
        assert!(!rx.answered(Role::RKnee));
    }

    proptest! {
        #[test]
        fn arbitrary_frames_are_accepted_or_counted(
            frames in proptest::collection::vec(
                (0u32..0x800, proptest::collection::vec(any::<u8>(), 0..=8)), 1..40)
        ) {
            let robot = wolfgang();
            let mut rx = Receiver::new(&robot, 1_000_000);
            for (i, (id, data)) in frames.iter().enumerate() {
                rx.accept(0, RxFrame::Data { id: *id, data }, i as u64 + 1);
                rx.update(i as u64 + 1);
            }
            let c = rx.counters();
            prop_assert_eq!(c.rx_frames, frames.len() as u64);
            prop_assert_eq!(c.accepted + c.unknown_id + c.wrong_length, frames.len() as u64);
            prop_assert!(rx.state().joints_rad.0.iter().all(|q| q.is_finite()));
        }
    }
}
