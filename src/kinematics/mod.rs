//! Forward and inverse kinematics of the five limbs, built from the robot model.
//!
//! Frames: everything is in the base frame (torso, between the first hip joints, x forward,
//! y left, z up); units m and rad. Legs solve the full 6-D sole pose, arms the hand position
//! (orientation best effort), the head is forward-only. Joint angles are in the URDF convention.
//!
//! RT contract: every solver is fixed-size and `Copy`; `solve` and `forward` allocate nothing,
//! take bounded time and never panic. Unreachable or non-finite targets return the closest joint
//! angles found, always within limits, flagged `reachable = false` with the remaining error.

mod arm;
mod chain;
mod leg;
mod refine;
mod subproblems;

pub use arm::ArmIk;
pub use chain::{Chain, ChainState, Screw, rotation_error};
pub use leg::{LegIk, LegShapeError};

use nalgebra::Isometry3;

use crate::joints::{JointArray, Limb};

/// Position (m) and orientation (rad) error below which a target counts as reached.
pub const REACH_TOLERANCE: f64 = 1e-7;
/// Residual norm at which Newton refinement stops (a tenth of [`REACH_TOLERANCE`]).
pub const REFINE_TOLERANCE: f64 = 1e-8;
/// Newton steps from the previous goals in a running motion (`solve_near`): targets move little
/// between ticks, and an unreachable target's closest point is approached over successive ticks.
pub const TRACKING_STEPS: usize = 3;

/// The result of an inverse-kinematics solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution<const N: usize> {
    /// Joint angles, rad, within limits.
    pub q_rad: [f64; N],
    /// Distance between the achieved and the requested position, m.
    pub position_error_m: f64,
    /// Angle between the achieved and the requested orientation, rad.
    pub orientation_error_rad: f64,
    /// Whether the target was reached within [`REACH_TOLERANCE`].
    pub reachable: bool,
}

impl<const N: usize> IkSolution<N> {
    fn unreachable(q_rad: [f64; N]) -> Self {
        IkSolution {
            q_rad,
            position_error_m: f64::INFINITY,
            orientation_error_rad: f64::INFINITY,
            reachable: false,
        }
    }

    fn evaluate(q_rad: [f64; N], achieved: &Isometry3<f64>, target: &Isometry3<f64>) -> Self {
        let position_error_m = (achieved.translation.vector - target.translation.vector).norm();
        let orientation_error_rad = (target.rotation * achieved.rotation.inverse()).angle();
        let reachable =
            position_error_m <= REACH_TOLERANCE && orientation_error_rad <= REACH_TOLERANCE;
        IkSolution {
            q_rad,
            position_error_m,
            orientation_error_rad,
            reachable,
        }
    }
}

/// All limb solvers of one robot plus its fixed frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Left leg, tip = left sole frame.
    pub left_leg: LegIk,
    /// Right leg, tip = right sole frame.
    pub right_leg: LegIk,
    /// Left arm, tip = left hand frame.
    pub left_arm: ArmIk,
    /// Right arm, tip = right hand frame.
    pub right_arm: ArmIk,
    /// Head pan/tilt, tip = top of the head.
    pub head: Chain<2>,
    /// IMU frame in the base frame (fixed to the torso).
    pub imu_in_base: Isometry3<f64>,
}

/// Forward kinematics of every end-effector for one set of joint angles (base frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frames {
    /// Left sole.
    pub left_sole: Isometry3<f64>,
    /// Right sole.
    pub right_sole: Isometry3<f64>,
    /// Left hand.
    pub left_hand: Isometry3<f64>,
    /// Right hand.
    pub right_hand: Isometry3<f64>,
    /// Top of the head.
    pub head: Isometry3<f64>,
}

/// The joint angles of `limb` gathered from a full joint array.
pub fn gather<const N: usize>(limb: Limb, q: &JointArray<f64>) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, r) in out.iter_mut().zip(limb.roles()) {
        *o = q[*r];
    }
    out
}

/// Writes a limb's joint angles into a full joint array.
pub fn scatter<const N: usize>(limb: Limb, values: &[f64; N], q: &mut JointArray<f64>) {
    for (v, r) in values.iter().zip(limb.roles()) {
        q[*r] = *v;
    }
}

impl Kinematics {
    /// Forward kinematics of every end-effector.
    pub fn frames(&self, q: &JointArray<f64>) -> Frames {
        Frames {
            left_sole: self.left_leg.forward(&gather(Limb::LeftLeg, q)),
            right_sole: self.right_leg.forward(&gather(Limb::RightLeg, q)),
            left_hand: self.left_arm.forward(&gather(Limb::LeftArm, q)),
            right_hand: self.right_arm.forward(&gather(Limb::RightArm, q)),
            head: self.head.forward(&gather(Limb::Head, q)),
        }
    }
}
