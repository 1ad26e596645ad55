//! Helpers shared by the integration tests.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

pub mod alloc_count;
pub mod daemon;

use nalgebra::{UnitQuaternion, Vector3};
use upright::engine::{Direction, Input};
use upright::joints::JointArray;
use upright::model::RobotModel;
use upright::motion::{Motion, MotionConfig};

/// The three bundled robots.
pub const ROBOTS: [&str; 3] = ["wolfgang", "darwin", "sigmaban"];

/// A bundled robot and its motion parameters.
pub fn load(robot: &str) -> (RobotModel, MotionConfig) {
    let model = RobotModel::bundled(robot).unwrap_or_else(|e| panic!("{robot}: {e}"));
    let motions = MotionConfig::load(&model.dir.join("motions.toml"))
        .unwrap_or_else(|e| panic!("{robot}: {e}"));
    (model, motions)
}

/// The trunk orientation of a robot lying as `motion` expects (identity for the others).
pub fn lying_orientation(motion: Motion) -> UnitQuaternion<f64> {
    let half_pi = core::f64::consts::FRAC_PI_2;
    match motion {
        Motion::Front => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), half_pi),
        Motion::Back => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -half_pi),
        Motion::SideLeft => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -half_pi),
        Motion::SideRight => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), half_pi),
        _ => UnitQuaternion::identity(),
    }
}

/// The stand-up direction matching a stand-up motion.
pub fn direction(motion: Motion) -> Direction {
    match motion {
        Motion::Front => Direction::Front,
        Motion::Back => Direction::Back,
        Motion::SideLeft => Direction::Left,
        Motion::SideRight => Direction::Right,
        _ => Direction::Auto,
    }
}

/// A measurement: joints, the IMU (mounted as the model says) showing trunk orientation `trunk`.
pub fn input(
    model: &RobotModel,
    t_ns: u64,
    joints: JointArray<f64>,
    trunk: UnitQuaternion<f64>,
) -> Input {
    Input {
        t_ns,
        joints_rad: joints,
        imu_orientation: trunk * model.kinematics.imu_in_base.rotation,
        imu_angular_velocity_rad_s: Vector3::zeros(),
    }
}

/// A deterministic pseudo-random number in [0, 1).
pub fn unit(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}
