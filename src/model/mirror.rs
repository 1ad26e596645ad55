//! Mirror-common joint ranges: for each left limb joint and its mirror image on the right, the
//! range both of them have.
//!
//! The stand-up motions are symmetric, but published joint ranges need not be mirror images:
//! Darwin-OP's right shoulder roll stops at −0.68 rad where the mirror image of the left one's
//! range reaches −0.77 rad, and both stance arms ask for more than their ranges give. Clamping each
//! side to its own range made the two arms move differently (in the back motion the elbows ended
//! 1.34 rad from mirror images). The engine therefore plans and clamps within the common ranges;
//! the published ones stay the physical bounds (the simulator's joints, the bus backends' last
//! clamp).
//!
//! A pair mirrors when, at q = 0 in the base frame (x forward, y left, z up), the right joint's
//! axis line is the left one's reflected through the x–z plane, within [`AXIS_TOLERANCE_RAD`] and
//! [`POINT_TOLERANCE_M`]. A rotation axis is a pseudovector, so the reflected axis is
//! (−x, y, −z); if it equals the right axis, equal angles are mirror images, if it is the right
//! axis reversed, opposite angles are. Pairs that do not mirror keep their own ranges.
//!
//! RT contract: setup only.

use nalgebra::Vector3;

use super::JointLimits;
use crate::joints::{JointArray, Limb};
use crate::kinematics::{Kinematics, Screw};

/// Largest angle between a right axis and its left partner's mirror image, rad (0.5°, the
/// tolerance the robot models are checked to).
pub const AXIS_TOLERANCE_RAD: f64 = 0.5 * core::f64::consts::PI / 180.0;
/// Largest distance of a left axis point's mirror image from the right axis line, m.
pub const POINT_TOLERANCE_M: f64 = 1e-3;

/// `limits` with every mirrored left/right joint pair narrowed to the range both sides have.
pub fn common_limits(
    kinematics: &Kinematics,
    limits: &JointArray<JointLimits>,
) -> JointArray<JointLimits> {
    let mut out = *limits;
    let legs = (
        kinematics.left_leg.chain().screws,
        kinematics.right_leg.chain().screws,
    );
    let arms = (
        kinematics.left_arm.chain().screws,
        kinematics.right_arm.chain().screws,
    );
    let pairs = legs
        .0
        .iter()
        .zip(legs.1.iter())
        .zip(Limb::LeftLeg.roles().iter().zip(Limb::RightLeg.roles()))
        .chain(
            arms.0
                .iter()
                .zip(arms.1.iter())
                .zip(Limb::LeftArm.roles().iter().zip(Limb::RightArm.roles())),
        );
    for ((left, right), (&l, &r)) in pairs {
        let Some(sign) = mirror_sign(left, right) else {
            continue;
        };
        // The right range in left-joint angles, intersected with the left range.
        let (r_lo, r_hi) = mapped(sign, limits[r].lower_rad, limits[r].upper_rad);
        let lower = limits[l].lower_rad.max(r_lo);
        let upper = limits[l].upper_rad.min(r_hi);
        if lower >= upper {
            continue; // no common range: keep both as published
        }
        out[l].lower_rad = lower;
        out[l].upper_rad = upper;
        (out[r].lower_rad, out[r].upper_rad) = mapped(sign, lower, upper);
    }
    out
}

/// +1 when equal angles of `left` and `right` are mirror images, −1 when opposite angles are,
/// `None` when the joints are not mirror images of each other.
fn mirror_sign(left: &Screw, right: &Screw) -> Option<f64> {
    let axis = Vector3::new(-left.axis.x, left.axis.y, -left.axis.z);
    let point = Vector3::new(left.point.x, -left.point.y, left.point.z);
    let cos = axis.dot(&right.axis);
    let offset = point - right.point;
    let off_line_m = (offset - right.axis * offset.dot(&right.axis)).norm();
    (cos.abs() >= AXIS_TOLERANCE_RAD.cos() && off_line_m <= POINT_TOLERANCE_M)
        .then_some(cos.signum())
}

/// The range [lower, upper] of one side in the other side's angles.
fn mapped(sign: f64, lower_rad: f64, upper_rad: f64) -> (f64, f64) {
    if sign > 0.0 {
        (lower_rad, upper_rad)
    } else {
        (-upper_rad, -lower_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn screw(axis: [f64; 3], point: [f64; 3]) -> Screw {
        Screw {
            axis: Vector3::from(axis).normalize(),
            point: Vector3::from(point),
            lower_rad: -1.0,
            upper_rad: 1.0,
        }
    }

    #[test]
    fn a_pitch_axis_along_y_mirrors_with_equal_angles_and_a_roll_axis_with_opposite_ones() {
        let pitch_l = screw([0.0, 1.0, 0.0], [0.0, 0.05, -0.1]);
        let pitch_r = screw([0.0, 1.0, 0.0], [0.0, -0.05, -0.1]);
        assert_eq!(mirror_sign(&pitch_l, &pitch_r), Some(1.0));
        let roll_l = screw([1.0, 0.0, 0.0], [0.0, 0.05, -0.1]);
        let roll_r = screw([1.0, 0.0, 0.0], [0.02, -0.05, -0.1]);
        assert_eq!(mirror_sign(&roll_l, &roll_r), Some(-1.0));
        let flipped_roll_r = screw([-1.0, 0.0, 0.0], [0.0, -0.05, -0.1]);
        assert_eq!(mirror_sign(&roll_l, &flipped_roll_r), Some(1.0));
    }

    #[test]
    fn joints_that_are_not_mirror_images_have_no_sign() {
        let l = screw([0.0, 1.0, 0.0], [0.0, 0.05, -0.1]);
        // 1° off, and 2 mm off the mirrored line.
        let tilted = screw([0.0, 1.0, 1f64.to_radians().tan()], [0.0, -0.05, -0.1]);
        let shifted = screw([0.0, 1.0, 0.0], [0.0, -0.05, -0.102]);
        assert_eq!(mirror_sign(&l, &tilted), None);
        assert_eq!(mirror_sign(&l, &shifted), None);
    }

    #[test]
    fn a_range_maps_to_the_other_side_reversed_for_opposite_angles() {
        assert_eq!(mapped(1.0, -0.5, 2.0), (-0.5, 2.0));
        assert_eq!(mapped(-1.0, -0.5, 2.0), (-2.0, 0.5));
    }
}
