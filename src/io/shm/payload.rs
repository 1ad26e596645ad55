//! The payloads of the shared-memory robot bus and their conversions to and from the
//! daemon's [`RobotState`] and [`JointGoals`].
//!
//! Both payloads are fixed-size `#[repr(C)]` structs without implicit padding, so a driver in
//! C, C++ or Python (iceoryx2's bindings) can mirror them field by field. Joint arrays are
//! indexed in [`Role::ALL`] order (index 0 `head_pan` … 19 `r_ankle_roll`, the table in
//! `docs/shm.md`); angles are in the URDF joint's convention of the robot's `robot.toml`
//! mapping, in rad. Every payload starts with a version ([`SHM_VERSION`]): a sample of another
//! version is counted and ignored, never interpreted.
//!
//! RT contract: the payloads are plain `Copy` data; every conversion here allocates nothing,
//! takes no locks and never panics.

use iceoryx2::prelude::ZeroCopySend;
use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};

use crate::io::{JointGoals, RobotState};
use crate::joints::{JointArray, ROLE_COUNT, Role};
use crate::sim::ServoGains;

/// Version of the robot-bus payload layout ([`RobotStateMsg`], [`JointGoalsMsg`]).
pub const SHM_VERSION: u32 = 1;

/// [`RobotStateMsg::valid`] bit: the joint fields hold a new measurement.
pub const VALID_JOINTS: u32 = 1 << 0;
/// [`RobotStateMsg::valid`] bit: the IMU fields hold a new measurement.
pub const VALID_IMU: u32 = 1 << 1;

/// How far the norm of a received IMU quaternion may be from 1 and still be renormalized
/// (float32 drivers round); beyond it the orientation counts as non-finite input.
pub const QUATERNION_NORM_TOLERANCE: f64 = 0.05;

/// One sample of the robot's sensors, published by the driver on `<prefix>robot/state`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct RobotStateMsg {
    /// [`SHM_VERSION`] of the driver.
    pub version: u32,
    /// Which parts are new: [`VALID_JOINTS`] | [`VALID_IMU`]. A part without its bit is
    /// ignored (e.g. a bus read of the IMU failed this cycle): its values and its freshness
    /// stay what they were.
    pub valid: u32,
    /// Sample counter of the driver, +1 per sample. A repeated value is a duplicate and
    /// ignored; a jump forward counts lost samples; a jump back is a driver restart.
    pub seq: u64,
    /// When the sample was measured, ns on the driver's `CLOCK_MONOTONIC` (informational: the
    /// daemon judges freshness by its own arrival time).
    pub t_ns: u64,
    /// Measured joint positions, rad, [`Role::ALL`] order.
    pub position_rad: [f64; ROLE_COUNT],
    /// Measured joint velocities, rad/s.
    pub velocity_rad_s: [f64; ROLE_COUNT],
    /// Measured joint efforts (output torque, positive along the joint axis), N·m.
    pub effort_nm: [f64; ROLE_COUNT],
    /// IMU orientation as a Hamilton quaternion `[w, x, y, z]`: the rotation from the IMU
    /// frame to the world frame (world z up, yaw arbitrary). Unit norm (within
    /// [`QUATERNION_NORM_TOLERANCE`]).
    pub imu_orientation_wxyz: [f64; 4],
    /// IMU angular velocity in the IMU frame, rad/s.
    pub imu_angular_velocity_rad_s: [f64; 3],
    /// IMU specific force (acceleration minus gravity: +9.81 along world up at rest) in the IMU
    /// frame, m/s².
    pub imu_acceleration_m_s2: [f64; 3],
}

impl Default for RobotStateMsg {
    fn default() -> Self {
        RobotStateMsg {
            version: SHM_VERSION,
            valid: 0,
            seq: 0,
            t_ns: 0,
            position_rad: [0.0; ROLE_COUNT],
            velocity_rad_s: [0.0; ROLE_COUNT],
            effort_nm: [0.0; ROLE_COUNT],
            imu_orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
            imu_angular_velocity_rad_s: [0.0; 3],
            imu_acceleration_m_s2: [0.0; 3],
        }
    }
}

impl RobotStateMsg {
    /// A complete sample (joints and IMU valid) of `state`, number `seq`, measured at `t_ns`
    /// on the sender's `CLOCK_MONOTONIC`.
    pub fn from_state(state: &RobotState, seq: u64, t_ns: u64) -> RobotStateMsg {
        let q = state.imu_orientation.quaternion();
        let v = &state.imu_angular_velocity_rad_s;
        let a = &state.imu_acceleration_m_s2;
        RobotStateMsg {
            version: SHM_VERSION,
            valid: VALID_JOINTS | VALID_IMU,
            seq,
            t_ns,
            position_rad: state.joints_rad.0,
            velocity_rad_s: state.joint_velocities_rad_s.0,
            effort_nm: state.joint_efforts_nm.0,
            imu_orientation_wxyz: [q.w, q.i, q.j, q.k],
            imu_angular_velocity_rad_s: [v.x, v.y, v.z],
            imu_acceleration_m_s2: [a.x, a.y, a.z],
        }
    }
}

/// Per joint goals, published by the daemon every tick on `<prefix>robot/goals`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct JointGoalsMsg {
    /// [`SHM_VERSION`] of the daemon.
    pub version: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Goal counter of the daemon, +1 per tick.
    pub seq: u64,
    /// When the goals were sent, ns on the daemon host's `CLOCK_MONOTONIC` (the same clock as a
    /// local driver's: `now - t_ns` is the goal's age).
    pub t_ns: u64,
    /// The daemon's stiffness scale in [0, 1] that [`JointGoalsMsg::kp_nm_per_rad`] and
    /// [`JointGoalsMsg::kd_nm_s_per_rad`] already include (for drivers that keep their servos'
    /// own gains and scale them).
    pub stiffness: f64,
    /// Goal positions, rad, [`Role::ALL`] order (within joint limits, finite).
    pub position_rad: [f64; ROLE_COUNT],
    /// Feed-forward goal velocities, rad/s.
    pub velocity_rad_s: [f64; ROLE_COUNT],
    /// Position gain, N·m/rad: `stiffness` × the configured gain (`[shm]`).
    pub kp_nm_per_rad: [f64; ROLE_COUNT],
    /// Velocity (damping) gain, N·m·s/rad: `stiffness` × the configured gain.
    pub kd_nm_s_per_rad: [f64; ROLE_COUNT],
    /// Torque enable per joint: 1 = on, 0 = off (limp; the other fields of the joint are then
    /// meaningless).
    pub torque_enable: [u8; ROLE_COUNT],
    /// Reserved, 0 (explicit padding to a multiple of 8 bytes).
    pub reserved_tail: [u8; 4],
}

impl Default for JointGoalsMsg {
    fn default() -> Self {
        JointGoalsMsg {
            version: SHM_VERSION,
            reserved: 0,
            seq: 0,
            t_ns: 0,
            stiffness: 0.0,
            position_rad: [0.0; ROLE_COUNT],
            velocity_rad_s: [0.0; ROLE_COUNT],
            kp_nm_per_rad: [0.0; ROLE_COUNT],
            kd_nm_s_per_rad: [0.0; ROLE_COUNT],
            torque_enable: [0; ROLE_COUNT],
            reserved_tail: [0; 4],
        }
    }
}

/// Why a received sample was ignored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejected {
    /// The sample's version is not [`SHM_VERSION`] (the value it had).
    WrongVersion(u32),
    /// The same sequence number as the previous accepted sample.
    Duplicate,
    /// Goals with torque on and a non-finite position or velocity.
    NonFinite,
}

impl core::fmt::Display for Rejected {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Rejected::{self:?}")
    }
}

impl JointGoalsMsg {
    /// The goals for `goals` with full-stiffness `gains`, number `seq`, sent at `t_ns`.
    ///
    /// The stiffness scale is clamped to [0, 1] (NaN = 0); torque is on where it is > 0. A
    /// joint whose goal position is not finite gets torque off (the daemon never sends one;
    /// this keeps a NaN off the bus); a non-finite velocity is sent as 0.
    pub fn from_goals(
        goals: &JointGoals,
        gains: &JointArray<ServoGains>,
        seq: u64,
        t_ns: u64,
    ) -> JointGoalsMsg {
        let s = if goals.stiffness.is_nan() {
            0.0
        } else {
            goals.stiffness.clamp(0.0, 1.0)
        };
        let mut m = JointGoalsMsg {
            seq,
            t_ns,
            stiffness: s,
            ..JointGoalsMsg::default()
        };
        for (k, r) in Role::ALL.into_iter().enumerate() {
            let p = goals.position_rad[r];
            let v = goals.velocity_rad_s[r];
            let on = s > 0.0 && p.is_finite();
            if let (Some(pos), Some(vel), Some(kp), Some(kd), Some(te)) = (
                m.position_rad.get_mut(k),
                m.velocity_rad_s.get_mut(k),
                m.kp_nm_per_rad.get_mut(k),
                m.kd_nm_s_per_rad.get_mut(k),
                m.torque_enable.get_mut(k),
            ) {
                *pos = if p.is_finite() { p } else { 0.0 };
                *vel = if v.is_finite() { v } else { 0.0 };
                *kp = if on { s * gains[r].kp_nm_per_rad } else { 0.0 };
                *kd = if on {
                    s * gains[r].kd_nm_s_per_rad
                } else {
                    0.0
                };
                *te = u8::from(on);
            }
        }
        m
    }

    /// Whether any joint has torque on.
    pub fn any_torque(&self) -> bool {
        self.torque_enable.iter().any(|&t| t != 0)
    }

    /// The goals as a [`JointGoals`] with one stiffness scale for every joint (what the
    /// simulator takes): [`JointGoalsMsg::stiffness`] if any joint has torque on, else 0.
    pub fn to_goals(&self) -> Result<JointGoals, Rejected> {
        if self.version != SHM_VERSION {
            return Err(Rejected::WrongVersion(self.version));
        }
        let on = self.any_torque();
        let finite = self.position_rad.iter().all(|v| v.is_finite())
            && self.velocity_rad_s.iter().all(|v| v.is_finite())
            && self.stiffness.is_finite();
        if on && !finite {
            return Err(Rejected::NonFinite);
        }
        Ok(JointGoals {
            position_rad: JointArray(self.position_rad),
            velocity_rad_s: JointArray(self.velocity_rad_s),
            stiffness: if on {
                self.stiffness.clamp(0.0, 1.0)
            } else {
                0.0
            },
        })
    }
}

/// Counters of the samples received on one side of the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BusCounters {
    /// Samples accepted.
    pub accepted: u64,
    /// Samples of another [`SHM_VERSION`], ignored.
    pub wrong_version: u64,
    /// Samples repeating the previous sequence number, ignored.
    pub duplicates: u64,
    /// Samples missing between accepted ones (sequence jumps forward).
    pub lost: u64,
    /// Sequence jumps back (the sender restarted).
    pub restarts: u64,
    /// Other ignored samples (non-finite goals).
    pub invalid: u64,
}

/// The daemon's decoder of [`RobotStateMsg`]s: keeps the newest [`RobotState`], stamping
/// each part with the arrival time of the sample that last updated it.
#[derive(Debug, Clone)]
pub struct StateReceiver {
    state: RobotState,
    last_seq: Option<u64>,
    counters: BusCounters,
}

impl Default for StateReceiver {
    fn default() -> Self {
        StateReceiver::new()
    }
}

impl StateReceiver {
    /// Nothing received yet (stamps 0 = never).
    pub fn new() -> StateReceiver {
        StateReceiver {
            state: RobotState::default(),
            last_seq: None,
            counters: BusCounters::default(),
        }
    }

    /// The state as last updated.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// What was received so far.
    pub fn counters(&self) -> BusCounters {
        self.counters
    }

    /// Takes `msg`, arrived at `arrival_ns` on the daemon clock. A wrong version or a duplicate
    /// is counted and changes nothing. Non-finite values are taken as they are (the watchdog
    /// latches `non-finite-input`); so is a quaternion whose norm is off by more than
    /// [`QUATERNION_NORM_TOLERANCE`] (it becomes NaN).
    pub fn accept(&mut self, msg: &RobotStateMsg, arrival_ns: u64) -> Result<(), Rejected> {
        if msg.version != SHM_VERSION {
            self.counters.wrong_version += 1;
            return Err(Rejected::WrongVersion(msg.version));
        }
        match self.last_seq {
            Some(last) if msg.seq == last => {
                self.counters.duplicates += 1;
                return Err(Rejected::Duplicate);
            }
            Some(last) if msg.seq > last => self.counters.lost += msg.seq - last - 1,
            Some(_) => self.counters.restarts += 1,
            None => {}
        }
        self.last_seq = Some(msg.seq);
        self.counters.accepted += 1;
        let s = &mut self.state;
        if msg.valid & VALID_JOINTS != 0 {
            s.joints_t_ns = arrival_ns;
            s.joints_rad = JointArray(msg.position_rad);
            s.joint_velocities_rad_s = JointArray(msg.velocity_rad_s);
            s.joint_efforts_nm = JointArray(msg.effort_nm);
        }
        if msg.valid & VALID_IMU != 0 {
            s.imu_t_ns = arrival_ns;
            s.imu_orientation = orientation(msg.imu_orientation_wxyz);
            let [x, y, z] = msg.imu_angular_velocity_rad_s;
            s.imu_angular_velocity_rad_s = Vector3::new(x, y, z);
            let [x, y, z] = msg.imu_acceleration_m_s2;
            s.imu_acceleration_m_s2 = Vector3::new(x, y, z);
        }
        Ok(())
    }
}

/// `[w, x, y, z]` renormalized, or NaN if its norm is not within the tolerance of 1.
fn orientation([w, x, y, z]: [f64; 4]) -> UnitQuaternion<f64> {
    let q = Quaternion::new(w, x, y, z);
    let n = q.norm();
    if n.is_finite() && (n - 1.0).abs() <= QUATERNION_NORM_TOLERANCE {
        Unit::new_unchecked(q / n)
    } else {
        Unit::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0))
    }
}

/// The goals counterpart of [`StateReceiver`] for drivers: the newest valid goals.
#[derive(Debug, Clone, Default)]
pub struct GoalsReceiver {
    last_seq: Option<u64>,
    counters: BusCounters,
}

impl GoalsReceiver {
    /// What was received so far.
    pub fn counters(&self) -> BusCounters {
        self.counters
    }

    /// Checks `msg` (version, sequence, finite values when torque is on) and decodes it.
    pub fn accept(&mut self, msg: &JointGoalsMsg) -> Result<JointGoals, Rejected> {
        let goals = match msg.to_goals() {
            Ok(g) => g,
            Err(e) => {
                match e {
                    Rejected::WrongVersion(_) => self.counters.wrong_version += 1,
                    _ => self.counters.invalid += 1,
                }
                return Err(e);
            }
        };
        match self.last_seq {
            Some(last) if msg.seq == last => {
                self.counters.duplicates += 1;
                return Err(Rejected::Duplicate);
            }
            Some(last) if msg.seq > last => self.counters.lost += msg.seq - last - 1,
            Some(_) => self.counters.restarts += 1,
            None => {}
        }
        self.last_seq = Some(msg.seq);
        self.counters.accepted += 1;
        Ok(goals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> JointArray<ServoGains> {
        JointArray::splat(ServoGains {
            kp_nm_per_rad: 40.0,
            kd_nm_s_per_rad: 0.5,
        })
    }

    fn sample_state() -> RobotState {
        let mut s = RobotState::default();
        for (k, r) in Role::ALL.into_iter().enumerate() {
            s.joints_rad[r] = 0.01 * k as f64;
            s.joint_velocities_rad_s[r] = -0.1 * k as f64;
            s.joint_efforts_nm[r] = 0.5 + k as f64;
        }
        s.imu_orientation = UnitQuaternion::from_euler_angles(0.1, -1.2, 0.3);
        s.imu_angular_velocity_rad_s = Vector3::new(0.1, 0.2, 0.3);
        s.imu_acceleration_m_s2 = Vector3::new(-9.7, 0.1, 0.4);
        s
    }

    #[test]
    fn payloads_have_no_implicit_padding() {
        assert_eq!(core::mem::size_of::<RobotStateMsg>(), 24 + 60 * 8 + 10 * 8);
        assert_eq!(core::mem::size_of::<JointGoalsMsg>(), 32 + 80 * 8 + 24);
        // The offsets docs/shm.md gives for drivers in other languages.
        use core::mem::offset_of;
        assert_eq!(offset_of!(RobotStateMsg, t_ns), 16);
        assert_eq!(offset_of!(RobotStateMsg, effort_nm), 344);
        assert_eq!(offset_of!(RobotStateMsg, imu_orientation_wxyz), 504);
        assert_eq!(offset_of!(RobotStateMsg, imu_acceleration_m_s2), 560);
        assert_eq!(offset_of!(JointGoalsMsg, stiffness), 24);
        assert_eq!(offset_of!(JointGoalsMsg, kp_nm_per_rad), 352);
        assert_eq!(offset_of!(JointGoalsMsg, torque_enable), 672);
        assert_eq!(offset_of!(JointGoalsMsg, reserved_tail), 692);
    }

    #[test]
    fn state_round_trips_and_is_stamped_on_arrival() {
        let sent = sample_state();
        let msg = RobotStateMsg::from_state(&sent, 7, 123_456);
        let mut rx = StateReceiver::new();
        rx.accept(&msg, 5_000).expect("accepted");
        let got = rx.state();
        assert_eq!(got.joints_t_ns, 5_000);
        assert_eq!(got.imu_t_ns, 5_000);
        assert_eq!(got.joints_rad, sent.joints_rad);
        assert_eq!(got.joint_velocities_rad_s, sent.joint_velocities_rad_s);
        assert_eq!(got.joint_efforts_nm, sent.joint_efforts_nm);
        assert!(got.imu_orientation.angle_to(&sent.imu_orientation) < 1e-12);
        assert_eq!(
            got.imu_angular_velocity_rad_s,
            sent.imu_angular_velocity_rad_s
        );
        assert_eq!(got.imu_acceleration_m_s2, sent.imu_acceleration_m_s2);
        assert!(got.is_finite());
    }

    #[test]
    fn wrong_versions_and_duplicates_are_counted_and_change_nothing() {
        let mut rx = StateReceiver::new();
        let mut msg = RobotStateMsg::from_state(&sample_state(), 1, 0);
        msg.version = SHM_VERSION + 1;
        assert_eq!(
            rx.accept(&msg, 10),
            Err(Rejected::WrongVersion(SHM_VERSION + 1))
        );
        assert_eq!(rx.state().joints_t_ns, 0, "never updated");
        msg.version = SHM_VERSION;
        rx.accept(&msg, 20).expect("accepted");
        assert_eq!(rx.accept(&msg, 30), Err(Rejected::Duplicate));
        assert_eq!(rx.state().joints_t_ns, 20, "a duplicate is not fresh");
        msg.seq = 5;
        rx.accept(&msg, 40).expect("accepted");
        msg.seq = 0;
        rx.accept(&msg, 50).expect("a restart is accepted");
        let c = rx.counters();
        assert_eq!(
            (
                c.accepted,
                c.wrong_version,
                c.duplicates,
                c.lost,
                c.restarts
            ),
            (3, 1, 1, 3, 1)
        );
    }

    #[test]
    fn parts_without_their_valid_bit_keep_their_values_and_stamps() {
        let mut rx = StateReceiver::new();
        let mut msg = RobotStateMsg::from_state(&sample_state(), 1, 0);
        rx.accept(&msg, 100).expect("accepted");
        msg.seq = 2;
        msg.valid = VALID_JOINTS;
        msg.imu_orientation_wxyz = [f64::NAN; 4];
        msg.position_rad[0] = 1.0;
        rx.accept(&msg, 200).expect("accepted");
        let s = rx.state();
        assert_eq!((s.joints_t_ns, s.imu_t_ns), (200, 100));
        assert_eq!(s.joints_rad[Role::HeadPan], 1.0);
        assert!(s.is_finite(), "the invalid IMU part was ignored");
    }

    #[test]
    fn non_finite_and_non_unit_inputs_reach_the_watchdog_as_non_finite() {
        let mut rx = StateReceiver::new();
        let mut msg = RobotStateMsg::from_state(&sample_state(), 1, 0);
        msg.position_rad[3] = f64::NAN;
        rx.accept(&msg, 1).expect("accepted");
        assert!(!rx.state().is_finite());
        let mut msg = RobotStateMsg::from_state(&sample_state(), 2, 0);
        msg.imu_orientation_wxyz = [0.0; 4];
        rx.accept(&msg, 2).expect("accepted");
        assert!(!rx.state().is_finite(), "a zero quaternion is invalid");
        msg.seq = 3;
        msg.imu_orientation_wxyz = [1.02, 0.0, 0.0, 0.0];
        rx.accept(&msg, 3).expect("accepted");
        assert!(
            rx.state().is_finite(),
            "a slightly long quaternion is renormalized"
        );
        assert!((rx.state().imu_orientation.coords.norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn goals_carry_scaled_gains_and_torque_enable() {
        let mut g = JointGoals {
            position_rad: JointArray::splat(0.2),
            velocity_rad_s: JointArray::splat(-0.5),
            stiffness: 0.5,
        };
        let m = JointGoalsMsg::from_goals(&g, &gains(), 9, 77);
        assert_eq!(
            (m.version, m.seq, m.t_ns, m.stiffness),
            (SHM_VERSION, 9, 77, 0.5)
        );
        assert!(m.torque_enable.iter().all(|&t| t == 1));
        assert!(m.kp_nm_per_rad.iter().all(|&k| k == 20.0));
        assert!(m.kd_nm_s_per_rad.iter().all(|&k| k == 0.25));
        assert!(m.position_rad.iter().all(|&p| p == 0.2));
        assert!(m.velocity_rad_s.iter().all(|&v| v == -0.5));
        let back = m.to_goals().expect("valid");
        assert_eq!(back, g);

        g.stiffness = 0.0;
        let m = JointGoalsMsg::from_goals(&g, &gains(), 10, 0);
        assert!(!m.any_torque());
        assert!(m.kp_nm_per_rad.iter().all(|&k| k == 0.0));
        assert_eq!(m.to_goals().expect("valid").stiffness, 0.0);

        g.stiffness = f64::NAN;
        assert!(!JointGoalsMsg::from_goals(&g, &gains(), 11, 0).any_torque());
        g.stiffness = 3.0;
        assert_eq!(
            JointGoalsMsg::from_goals(&g, &gains(), 12, 0).stiffness,
            1.0
        );
    }

    #[test]
    fn a_non_finite_goal_turns_that_joint_off_and_is_never_sent() {
        let mut g = JointGoals {
            position_rad: JointArray::splat(0.1),
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 1.0,
        };
        g.position_rad[Role::LKnee] = f64::NAN;
        g.velocity_rad_s[Role::RKnee] = f64::INFINITY;
        let m = JointGoalsMsg::from_goals(&g, &gains(), 1, 0);
        let k = Role::LKnee.index();
        assert_eq!(m.torque_enable[k], 0);
        assert_eq!((m.position_rad[k], m.kp_nm_per_rad[k]), (0.0, 0.0));
        assert_eq!(m.velocity_rad_s[Role::RKnee.index()], 0.0);
        assert_eq!(m.torque_enable[Role::RKnee.index()], 1);
        assert!(
            m.position_rad
                .iter()
                .chain(&m.velocity_rad_s)
                .all(|v| v.is_finite())
        );
    }

    #[test]
    fn the_goals_receiver_checks_version_sequence_and_values() {
        let g = JointGoals {
            position_rad: JointArray::splat(0.1),
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 1.0,
        };
        let mut rx = GoalsReceiver::default();
        let mut m = JointGoalsMsg::from_goals(&g, &gains(), 1, 0);
        assert!(rx.accept(&m).is_ok());
        assert_eq!(rx.accept(&m), Err(Rejected::Duplicate));
        m.seq = 2;
        m.version = 0;
        assert_eq!(rx.accept(&m), Err(Rejected::WrongVersion(0)));
        m.version = SHM_VERSION;
        m.position_rad[4] = f64::NAN;
        assert_eq!(rx.accept(&m), Err(Rejected::NonFinite));
        let c = rx.counters();
        assert_eq!(
            (c.accepted, c.duplicates, c.wrong_version, c.invalid),
            (1, 1, 1, 1)
        );
    }
}
