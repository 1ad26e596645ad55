//! The `RobotIo` seam: how the daemon's loop reads the robot's sensors and writes its goals.
//!
//! A backend delivers the freshest [`RobotState`] it has (never blocking) and takes one
//! [`JointGoals`] per tick. Backends: [`sim`] (the in-process simulator, the default), [`shm`]
//! (iceoryx2 topics to a driver process) and [`can`] (SocketCAN, MIT-protocol actuators).
//! [`virtual_robot`] puts the simulator on the far side of a hardware backend's bus.
//!
//! Units: SI, angles in rad (URDF joint convention), times in ns on `CLOCK_MONOTONIC`
//! (the daemon's clock; [`RobotState`] stamps say when each part was last updated).
//!
//! RT contract: [`RobotIo::read`] and [`RobotIo::write`] are called from the real-time loop:
//! they allocate nothing, take no locks, never block and never panic.

pub mod can;
pub mod shm;
pub mod sim;
pub mod virtual_robot;

use nalgebra::{UnitQuaternion, Vector3};

use crate::joints::JointArray;

/// The robot's sensor state as last received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// When the joint values were last updated, ns (0 = never).
    pub joints_t_ns: u64,
    /// Measured joint positions, rad.
    pub joints_rad: JointArray<f64>,
    /// Measured joint velocities, rad/s.
    pub joint_velocities_rad_s: JointArray<f64>,
    /// Measured joint efforts, N·m.
    pub joint_efforts_nm: JointArray<f64>,
    /// When the IMU values were last updated, ns (0 = never).
    pub imu_t_ns: u64,
    /// IMU orientation in the world (z up).
    pub imu_orientation: UnitQuaternion<f64>,
    /// IMU angular velocity in the IMU frame, rad/s.
    pub imu_angular_velocity_rad_s: Vector3<f64>,
    /// IMU specific force in the IMU frame, m/s².
    pub imu_acceleration_m_s2: Vector3<f64>,
}

impl Default for RobotState {
    fn default() -> Self {
        RobotState {
            joints_t_ns: 0,
            joints_rad: JointArray::splat(0.0),
            joint_velocities_rad_s: JointArray::splat(0.0),
            joint_efforts_nm: JointArray::splat(0.0),
            imu_t_ns: 0,
            imu_orientation: UnitQuaternion::identity(),
            imu_angular_velocity_rad_s: Vector3::zeros(),
            imu_acceleration_m_s2: Vector3::zeros(),
        }
    }
}

impl RobotState {
    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        self.joints_rad.0.iter().all(|v| v.is_finite())
            && self.imu_orientation.coords.iter().all(|v| v.is_finite())
            && self
                .imu_angular_velocity_rad_s
                .iter()
                .all(|v| v.is_finite())
    }
}

/// One tick's goals for every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointGoals {
    /// Goal positions, rad (within joint limits, finite: the daemon guarantees it).
    pub position_rad: JointArray<f64>,
    /// Goal velocities (feed-forward), rad/s.
    pub velocity_rad_s: JointArray<f64>,
    /// Stiffness scale of every servo's position gains in [0, 1] (0 = torque off).
    pub stiffness: f64,
}

/// A backend failure reported to the watchdog.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IoError {
    /// The backend could not be set up.
    #[error("{backend} backend: {message}")]
    Setup {
        /// Backend name.
        backend: &'static str,
        /// What went wrong.
        message: String,
    },
}

/// A robot as the loop sees it.
pub trait RobotIo {
    /// Backend name (`sim`, `shm`, `can`).
    fn name(&self) -> &'static str;

    /// The freshest state received so far (never blocks). `now_ns` is the loop's clock.
    fn read(&mut self, now_ns: u64) -> &RobotState;

    /// Sends this tick's goals (never blocks).
    fn write(&mut self, goals: &JointGoals);

    /// Whether the backend has seen an error it could not recover from (bus off, dead peer).
    fn failed(&self) -> bool {
        false
    }

    /// How many transport errors the backend has counted so far (rejected frames, timeouts,
    /// dropped sends; 0 for backends without a transport). RT-safe.
    fn error_count(&self) -> u32 {
        0
    }

    /// Torque off and release the hardware (not RT; called once at exit).
    fn shutdown(&mut self);
}

/// A boxed backend is a backend (so that the daemon can choose one at run time).
impl<T: RobotIo + ?Sized> RobotIo for Box<T> {
    fn name(&self) -> &'static str {
        (**self).name()
    }

    fn read(&mut self, now_ns: u64) -> &RobotState {
        (**self).read(now_ns)
    }

    fn write(&mut self, goals: &JointGoals) {
        (**self).write(goals)
    }

    fn failed(&self) -> bool {
        (**self).failed()
    }

    fn error_count(&self) -> u32 {
        (**self).error_count()
    }

    fn shutdown(&mut self) {
        (**self).shutdown()
    }
}
