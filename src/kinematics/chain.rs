//! A serial chain of revolute joints in product-of-exponentials form, and its forward kinematics.
//!
//! Every joint is stored as a unit axis and a point on that axis, both in the base frame with all
//! joints at zero; the chain's tip frame at q = 0 is `home`. This form is built from any URDF
//! (origins, rpy and fixed joints are folded in at load time), so the solvers need no per-robot
//! constants. Units: m, rad.
//!
//! Forward kinematics is one pass of quaternion products: each joint's current point is the
//! previous one plus the accumulated rotation of their offset at q = 0 (one quaternion product
//! and one quaternion–vector product per joint). [`Chain::state`] adds each joint's current axis
//! (for Jacobians) in the same pass. [`rotation_error`] is the rotation vector computed from the
//! half-angle sine, accurate to rounding for small errors.
//!
//! RT contract: fixed-size, `Copy`, allocation-free, never panics.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// A revolute joint of a chain, in the base frame at q = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screw {
    /// Unit rotation axis.
    pub axis: Vector3<f64>,
    /// A point on the axis, m.
    pub point: Vector3<f64>,
    /// Lower joint limit, rad.
    pub lower_rad: f64,
    /// Upper joint limit, rad.
    pub upper_rad: f64,
}

impl Screw {
    /// The rotation by `angle_rad` about this joint's axis (through the origin).
    #[inline]
    pub fn rotation(&self, angle_rad: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Unit::new_unchecked(self.axis), angle_rad)
    }

    /// The rigid motion of rotating by `angle_rad` about this joint's axis line.
    pub fn motion(&self, angle_rad: f64) -> Isometry3<f64> {
        let rotation = self.rotation(angle_rad);
        let translation = self.point - rotation * self.point;
        Isometry3::from_parts(Translation3::from(translation), rotation)
    }

    /// `angle_rad` limited to this joint's range (never panics; a NaN angle becomes the
    /// upper limit).
    pub fn clamp(&self, angle_rad: f64) -> f64 {
        angle_rad.min(self.upper_rad).max(self.lower_rad)
    }

    /// Distance by which `angle_rad` lies outside the range (0 inside).
    pub fn violation(&self, angle_rad: f64) -> f64 {
        (self.lower_rad - angle_rad)
            .max(angle_rad - self.upper_rad)
            .max(0.0)
    }

    /// Middle of the joint range.
    pub fn mid_rad(&self) -> f64 {
        0.5 * (self.lower_rad + self.upper_rad)
    }
}

/// A serial chain of `N` revolute joints ending in a tip frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain<const N: usize> {
    /// The joints, from the torso outwards.
    pub screws: [Screw; N],
    /// Tip frame in the base frame at q = 0.
    pub home: Isometry3<f64>,
}

/// The current world axes and points of a chain's joints, for Jacobians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainState<const N: usize> {
    /// Tip frame in the base frame.
    pub tip: Isometry3<f64>,
    /// Each joint's current axis in the base frame.
    pub axes: [Vector3<f64>; N],
    /// A point on each joint's current axis in the base frame, m.
    pub points: [Vector3<f64>; N],
}

impl<const N: usize> Chain<N> {
    /// Tip frame in the base frame for joint angles `q_rad`.
    pub fn forward(&self, q_rad: &[f64; N]) -> Isometry3<f64> {
        let mut rotation = UnitQuaternion::identity();
        let mut point = self
            .screws
            .first()
            .map_or(self.home.translation.vector, |s| s.point);
        for (i, (screw, &q)) in self.screws.iter().zip(q_rad).enumerate() {
            rotation *= screw.rotation(q);
            point += rotation * (self.next_point(i) - screw.point);
        }
        Isometry3::from_parts(Translation3::from(point), rotation * self.home.rotation)
    }

    /// Tip frame plus every joint's current axis and a point on it, for the Jacobian: one pass,
    /// costing one quaternion–vector product per joint more than [`Chain::forward`].
    pub fn state(&self, q_rad: &[f64; N]) -> ChainState<N> {
        let mut rotation = UnitQuaternion::identity();
        let mut point = self
            .screws
            .first()
            .map_or(self.home.translation.vector, |s| s.point);
        let mut axes = [Vector3::zeros(); N];
        let mut points = [Vector3::zeros(); N];
        for (i, (((screw, &q), axis), current)) in self
            .screws
            .iter()
            .zip(q_rad)
            .zip(&mut axes)
            .zip(&mut points)
            .enumerate()
        {
            *axis = rotation * screw.axis;
            *current = point;
            rotation *= screw.rotation(q);
            point += rotation * (self.next_point(i) - screw.point);
        }
        ChainState {
            tip: Isometry3::from_parts(Translation3::from(point), rotation * self.home.rotation),
            axes,
            points,
        }
    }

    /// The point after joint `i` at q = 0: the next joint's point, or the tip's origin after
    /// the last joint.
    fn next_point(&self, i: usize) -> Vector3<f64> {
        self.screws
            .get(i + 1)
            .map_or(self.home.translation.vector, |s| s.point)
    }

    /// `q_rad` limited to every joint's range.
    pub fn clamp(&self, q_rad: &[f64; N]) -> [f64; N] {
        let mut out = *q_rad;
        for (screw, q) in self.screws.iter().zip(&mut out) {
            *q = screw.clamp(*q);
        }
        out
    }

    /// Sum of every joint's limit violation, rad.
    pub fn violation(&self, q_rad: &[f64; N]) -> f64 {
        self.screws
            .iter()
            .zip(q_rad)
            .map(|(s, &q)| s.violation(q))
            .sum()
    }
}

/// Below this sine of half the angle, [`rotation_error`] uses a series instead of `atan2`.
const SMALL_HALF_SINE: f64 = 1e-3;

/// Orientation error between two rotations as a rotation vector (axis · angle), base frame.
/// Accurate to rounding for small angles too (from the half-angle sine, not the cosine, whose
/// `acos` resolves angles only to about 3e-8 rad).
pub fn rotation_error(target: &UnitQuaternion<f64>, current: &UnitQuaternion<f64>) -> Vector3<f64> {
    let d = (target * current.inverse()).into_inner();
    // The shorter way round: w ≥ 0.
    let (w, v) = if d.w < 0.0 {
        (-d.w, -d.imag())
    } else {
        (d.w, d.imag())
    };
    let s = v.norm();
    // angle / sin(angle / 2) = 2 atan2(s, w) / s; for small s by atan(x)/x = 1 − x²/3 + x⁴/5 − …
    let scale = if s < SMALL_HALF_SINE {
        let x2 = (s / w) * (s / w);
        2.0 / w * (1.0 - x2 / 3.0 + x2 * x2 / 5.0)
    } else {
        2.0 * s.atan2(w) / s
    };
    v * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_joint_rotates_about_its_line() {
        let chain = Chain::<1> {
            screws: [Screw {
                axis: Vector3::z(),
                point: Vector3::new(1.0, 0.0, 0.0),
                lower_rad: -3.0,
                upper_rad: 3.0,
            }],
            home: Isometry3::translation(2.0, 0.0, 0.0),
        };
        let tip = chain.forward(&[core::f64::consts::FRAC_PI_2]);
        assert!((tip.translation.vector - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-12);
        let st = chain.state(&[0.3]);
        assert!((st.points[0] - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!(
            (st.tip.translation.vector - chain.forward(&[0.3]).translation.vector).norm() < 1e-15
        );
    }

    #[test]
    fn rotation_error_is_the_rotation_vector_at_every_scale() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        let base = UnitQuaternion::from_euler_angles(0.4, -1.1, 2.0);
        for angle in [0.0, 1e-12, 3e-9, 1e-6, 5e-4, 2e-3, 0.1, 1.5, 3.1] {
            let target = UnitQuaternion::from_axis_angle(&axis, angle) * base;
            let e = rotation_error(&target, &base);
            let expected = axis.into_inner() * angle;
            assert!(
                (e - expected).norm() <= 1e-15 + 1e-12 * angle,
                "{angle}: {e:?} vs {expected:?}"
            );
        }
        // The shorter way round.
        let target = UnitQuaternion::from_axis_angle(&axis, 3.5) * base;
        let e = rotation_error(&target, &base);
        assert!((e + axis.into_inner() * (core::f64::consts::TAU - 3.5)).norm() < 1e-12);
    }
}
