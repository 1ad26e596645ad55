//! A serial chain of revolute joints in product-of-exponentials form, and its forward kinematics.
//!
//! Every joint is stored as a unit axis and a point on that axis, both in the base frame with all
//! joints at zero; the chain's tip frame at q = 0 is `home`. This form is built from any URDF
//! (origins, rpy and fixed joints are folded in at load time), so the solvers need no per-robot
//! constants. Units: m, rad.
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
    /// The rigid motion of rotating by `angle_rad` about this joint's axis line.
    pub fn motion(&self, angle_rad: f64) -> Isometry3<f64> {
        let rotation = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(self.axis), angle_rad);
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
        let mut t = Isometry3::identity();
        for (screw, &q) in self.screws.iter().zip(q_rad) {
            t *= screw.motion(q);
        }
        t * self.home
    }

    /// Tip frame plus every joint's current axis, for the Jacobian.
    pub fn state(&self, q_rad: &[f64; N]) -> ChainState<N> {
        let mut t = Isometry3::identity();
        let mut axes = [Vector3::zeros(); N];
        let mut points = [Vector3::zeros(); N];
        for (((screw, &q), axis), point) in self
            .screws
            .iter()
            .zip(q_rad)
            .zip(&mut axes)
            .zip(&mut points)
        {
            *axis = t.rotation * screw.axis;
            *point = t
                .transform_point(&nalgebra::Point3::from(screw.point))
                .coords;
            t *= screw.motion(q);
        }
        ChainState {
            tip: t * self.home,
            axes,
            points,
        }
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

/// Orientation error between two rotations as a rotation vector (axis · angle), base frame.
pub fn rotation_error(target: &UnitQuaternion<f64>, current: &UnitQuaternion<f64>) -> Vector3<f64> {
    (target * current.inverse()).scaled_axis()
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
    }
}
