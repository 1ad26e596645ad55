//! The built-in physics simulator: a rapier3d world built from a robot's URDF and `robot.toml`,
//! with a servo model per joint, an IMU model and flat or randomly uneven ground.
//!
//! - [`SimWorld`] ([`world`]): one rigid body per massive URDF link (fixed-joint children
//!   without mass are merged into their parent as frames, with mass they are merged as mass),
//!   the torso as the free-floating root of one reduced-coordinate multibody, one revolute
//!   multibody joint per URDF revolute joint (limits from the URDF), primitive colliders, ground,
//!   robot–ground contacts and the self-collisions between links of different limbs that are at
//!   least four joints apart (e.g. forearm against thigh); the body plan from the URDF is
//!   `body_plan`'s, the rapier bodies, joints and servo bindings built from it `assembly`'s,
//!   the ground (flat or a seeded height field) [`ground`]'s.
//! - [`Servo`] ([`servo`]): position PD with the torque–speed line, viscous and Coulomb friction,
//!   armature, optional command latency and backlash.
//! - [`Imu`] ([`imu`]): orientation, angular velocity and specific force of the IMU frame, with
//!   Gaussian noise and latency.
//!
//! Frames and units: SI (m, kg, s, rad, N·m). The world is z up, gravity −9.81 m/s² along z; the
//! ground surface is at z = 0 (flat) or between 0 and `terrain_amplitude_m` (uneven). Joint
//! angles are in the URDF joint's own convention (as everywhere in upright). The base frame is
//! the URDF root link (torso). rapier works in `f32` (glam types); the API here is `f64` /
//! nalgebra and converts at the boundary.
//!
//! RT note: the simulator is not part of the real-time loop; [`SimWorld::new`] and
//! [`SimWorld::set_pose`] allocate, [`SimWorld::step`] may allocate inside rapier. It is,
//! however, strictly deterministic: no threads, no hash-map iteration order, seeded noise; the
//! same options, seed and commands give bit-identical states.

mod assembly;
mod body_plan;
mod convert;
pub mod eval;
pub mod ground;
pub mod imu;
pub mod plot;
mod rng;
pub mod scenario;
pub mod servo;
pub mod world;

pub use imu::{Imu, ImuOptions, ImuReading};
pub use rng::SplitMix64;
pub use servo::{SATURATION_ERROR_RAD, Servo, ServoCommand, ServoGains};
pub use world::{Contacts, FrameName, SimWorld};

use std::path::PathBuf;

/// Everything that configures a [`SimWorld`] (physics settings and domain randomization).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldOptions {
    /// Duration of one [`SimWorld::step`] call (one control tick), s. Default 0.002 (500 Hz).
    pub dt_s: f64,
    /// Physics sub-steps per [`SimWorld::step`]; the servo model runs on every sub-step.
    /// Default 1 (the physics step is `dt_s`).
    pub substeps: u32,
    /// rapier solver iterations per physics step. Default 2: the multibody mass matrix is
    /// re-solved per iteration and dominates the cost; 2 is stable at 2 ms for all three robots.
    pub solver_iterations: u32,
    /// Peak-to-peak height of the random terrain, m (0 = flat ground). Heights are uniform in
    /// `[0, amplitude]`, one value per 10 cm × 10 cm block (2 × 2 cells of 5 cm).
    pub terrain_amplitude_m: f64,
    /// Coulomb friction coefficient robot–ground (and robot–robot). Default 1.0.
    pub friction: f64,
    /// Distance below which rapier creates (speculative) contacts, m. Default 0.01: enough for
    /// 5 m/s at 2 ms; rapier's 0.02 doubles the contact work for nothing.
    pub contact_prediction_m: f64,
    /// Seed of every random choice (terrain, IMU noise).
    pub seed: u64,
    /// Scale on every servo's stall torque (and so on its PD torque limit). Default 1.0.
    pub servo_strength_scale: f64,
    /// Scale on every link's mass and inertia. Default 1.0.
    pub mass_scale: f64,
    /// IMU noise and latency.
    pub imu: ImuOptions,
    /// Servo command latency, in [`SimWorld::step`] calls (ticks). Default 0.
    pub command_latency_ticks: u32,
    /// Total backlash (dead band) of every servo's gear, rad. Default 0.
    pub backlash_rad: f64,
    /// Position error at which the PD torque reaches the stall torque, rad: kp = τ_stall / this.
    /// Default [`SATURATION_ERROR_RAD`] (0.1).
    pub saturation_error_rad: f64,
}

/// Largest supported command latency, ticks.
pub const MAX_LATENCY_TICKS: u32 = 256;

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            dt_s: 0.002,
            substeps: 1,
            solver_iterations: 1,
            terrain_amplitude_m: 0.0,
            friction: 1.0,
            contact_prediction_m: 0.01,
            seed: 0,
            servo_strength_scale: 1.0,
            mass_scale: 1.0,
            imu: ImuOptions::default(),
            command_latency_ticks: 0,
            backlash_rad: 0.0,
            saturation_error_rad: SATURATION_ERROR_RAD,
        }
    }
}

impl WorldOptions {
    /// Checks every option; the first bad one is reported.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |name: &'static str, value: f64, expected: &'static str| {
            Err(SimError::BadOption {
                name,
                value,
                expected,
            })
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if !positive(self.dt_s) || self.dt_s > 0.02 {
            return bad("dt_s", self.dt_s, "a step in (0, 0.02] s");
        }
        if self.substeps == 0 || self.substeps > 64 {
            return bad("substeps", f64::from(self.substeps), "1 to 64");
        }
        if self.solver_iterations == 0 || self.solver_iterations > 64 {
            return bad(
                "solver_iterations",
                f64::from(self.solver_iterations),
                "1 to 64",
            );
        }
        if !non_negative(self.terrain_amplitude_m) || self.terrain_amplitude_m > 0.2 {
            return bad(
                "terrain_amplitude_m",
                self.terrain_amplitude_m,
                "0 to 0.2 m",
            );
        }
        if !non_negative(self.friction) || self.friction > 10.0 {
            return bad("friction", self.friction, "0 to 10");
        }
        if !positive(self.contact_prediction_m) || self.contact_prediction_m > 0.1 {
            return bad(
                "contact_prediction_m",
                self.contact_prediction_m,
                "a distance in (0, 0.1] m",
            );
        }
        if !positive(self.servo_strength_scale) || self.servo_strength_scale > 10.0 {
            return bad(
                "servo_strength_scale",
                self.servo_strength_scale,
                "a scale in (0, 10]",
            );
        }
        if !positive(self.mass_scale) || self.mass_scale > 10.0 {
            return bad("mass_scale", self.mass_scale, "a scale in (0, 10]");
        }
        if self.command_latency_ticks > MAX_LATENCY_TICKS {
            return bad(
                "command_latency_ticks",
                f64::from(self.command_latency_ticks),
                "0 to 256 ticks",
            );
        }
        if !non_negative(self.backlash_rad) || self.backlash_rad > 0.2 {
            return bad("backlash_rad", self.backlash_rad, "0 to 0.2 rad");
        }
        if !positive(self.saturation_error_rad) || self.saturation_error_rad > 10.0 {
            return bad(
                "saturation_error_rad",
                self.saturation_error_rad,
                "an error in (0, 10] rad",
            );
        }
        self.imu.validate()
    }
}

/// Why a [`SimWorld`] could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// An option is out of range.
    #[error("simulator option `{name}` = {value}: expected {expected}")]
    BadOption {
        /// Option name (a field of [`WorldOptions`] or [`ImuOptions`]).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The URDF cannot be simulated as it is.
    #[error("URDF of robot `{robot}`: {what}")]
    Urdf {
        /// Robot name.
        robot: String,
        /// What is wrong, naming the link or joint.
        what: String,
    },
    /// `robot.toml`'s `[frames]` table could not be read.
    #[error("{}: [frames]: {what}", path.display())]
    Frames {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
}

impl SimError {
    /// A URDF error of robot `robot`; `what` names the link or joint.
    pub(crate) fn urdf(robot: &str, what: impl Into<String>) -> SimError {
        SimError::Urdf {
            robot: robot.to_owned(),
            what: what.into(),
        }
    }
}
