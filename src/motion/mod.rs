//! Stand-up motions: parameters, keyframes and time-parametrized plans.
//!
//! A [`Motion`] plus the robot's measured start pose and its [`MotionParams`] make a
//! [`MotionPlan`]: quintic pose splines for both soles and both hands, head splines and a phase
//! table saying which phases are stabilized. The motions are those of the paper and
//! bitbots_dynup: front, back (each followed by rise), side (roll onto the back, then back and
//! rise), rise, descend (sit down) and walkready.
//!
//! RT contract: [`Motion::plan`] allocates nothing and never panics; it runs inside the tick when
//! a motion starts. Loading `motions.toml` ([`MotionConfig`]) is setup only.

mod config;
mod keyframes;
mod params;
mod plan;

pub use config::{Entry, MotionConfig, MotionParams, OverrideError, SECTIONS};
pub use params::{
    Back, Descend, Front, ParamSet, ParamSpec, Rise, Side, Stabilizer, Stance, Unit, Walkready,
};
pub use plan::{Keyframe, MAX_PHASES, MotionPlan, Phase, PlanBuilder, StartPose, Targets, mirror};

use crate::spline::SplineError;

/// Every motion the engine can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Motion {
    /// Lying on the belly: front phases, then rise.
    Front = 0,
    /// Lying on the back: back phases, then rise.
    Back,
    /// Lying on the left side: roll onto the back, back phases, rise.
    SideLeft,
    /// Lying on the right side: roll onto the back, back phases, rise.
    SideRight,
    /// From a squat into the standing pose.
    Rise,
    /// Sit down into the squat (the safe posture).
    Descend,
    /// Straight into the standing pose.
    Walkready,
}

impl Motion {
    /// Every motion.
    pub const ALL: [Motion; 7] = [
        Motion::Front,
        Motion::Back,
        Motion::SideLeft,
        Motion::SideRight,
        Motion::Rise,
        Motion::Descend,
        Motion::Walkready,
    ];

    /// Lowercase name (CLI and messages).
    pub const fn name(self) -> &'static str {
        match self {
            Motion::Front => "front",
            Motion::Back => "back",
            Motion::SideLeft => "left",
            Motion::SideRight => "right",
            Motion::Rise => "rise",
            Motion::Descend => "descend",
            Motion::Walkready => "walkready",
        }
    }

    /// The motion called `name`.
    pub fn from_name(name: &str) -> Option<Motion> {
        Motion::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether this motion stands the robot up from the ground.
    pub const fn is_stand_up(self) -> bool {
        matches!(
            self,
            Motion::Front | Motion::Back | Motion::SideLeft | Motion::SideRight
        )
    }

    /// The `motions.toml` sections whose parameters shape this motion.
    pub const fn sections(self) -> &'static [&'static str] {
        match self {
            Motion::Front => &["front", "rise"],
            Motion::Back => &["back", "rise"],
            // The roll, then whichever of the front and back motions the robot lies for.
            Motion::SideLeft | Motion::SideRight => &["side", "front", "back", "rise"],
            Motion::Rise => &["rise"],
            Motion::Descend => &["descend"],
            Motion::Walkready => &["walkready"],
        }
    }

    /// The plan of this motion from `start` with parameters `p`.
    pub fn plan(self, start: &StartPose, p: &MotionParams) -> Result<MotionPlan, SplineError> {
        let mut b = PlanBuilder::new(start)?;
        match self {
            Motion::Front => {
                keyframes::front(&mut b, p)?;
                keyframes::rise(&mut b, p)?;
            }
            Motion::Back => {
                keyframes::back(&mut b, p)?;
                keyframes::rise(&mut b, p)?;
            }
            // Only the roll: the engine continues with the front or back motion, chosen from
            // the IMU once the roll has ended (the way a robot rolls is not certain).
            Motion::SideLeft | Motion::SideRight => {
                keyframes::side(&mut b, p, self == Motion::SideLeft)?;
            }
            Motion::Rise => keyframes::rise(&mut b, p)?,
            Motion::Descend => keyframes::descend(&mut b, p)?,
            Motion::Walkready => keyframes::walkready(&mut b, p)?,
        }
        Ok(b.finish())
    }
}
