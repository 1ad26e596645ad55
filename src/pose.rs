//! 6-D poses (x, y, z, roll, pitch, yaw) and their conversion to rigid transforms.
//!
//! Units: m and rad. Orientation convention: extrinsic roll about x, then pitch about y, then yaw
//! about z, i.e. `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (the ROS `setRPY` convention). A pose
//! `a_in_b` maps coordinates in frame `a` to frame `b`.
//!
//! RT contract: allocation-free, never panics.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A pose as six scalars: position in m, orientation as roll/pitch/yaw in rad.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose6 {
    /// Position along x, m.
    pub x_m: f64,
    /// Position along y, m.
    pub y_m: f64,
    /// Position along z, m.
    pub z_m: f64,
    /// Rotation about x, rad.
    pub roll_rad: f64,
    /// Rotation about y, rad.
    pub pitch_rad: f64,
    /// Rotation about z, rad.
    pub yaw_rad: f64,
}

impl Pose6 {
    /// A pose from its six scalars in the order x, y, z, roll, pitch, yaw.
    pub const fn new(
        x_m: f64,
        y_m: f64,
        z_m: f64,
        roll_rad: f64,
        pitch_rad: f64,
        yaw_rad: f64,
    ) -> Self {
        Pose6 {
            x_m,
            y_m,
            z_m,
            roll_rad,
            pitch_rad,
            yaw_rad,
        }
    }

    /// The six scalars in the order x, y, z, roll, pitch, yaw.
    pub const fn to_array(self) -> [f64; 6] {
        [
            self.x_m,
            self.y_m,
            self.z_m,
            self.roll_rad,
            self.pitch_rad,
            self.yaw_rad,
        ]
    }

    /// A pose from six scalars in the order x, y, z, roll, pitch, yaw.
    pub const fn from_array(a: [f64; 6]) -> Self {
        Pose6::new(a[0], a[1], a[2], a[3], a[4], a[5])
    }

    /// True if all six scalars are finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// The rigid transform of this pose.
    pub fn to_isometry(self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x_m, self.y_m, self.z_m),
            UnitQuaternion::from_euler_angles(self.roll_rad, self.pitch_rad, self.yaw_rad),
        )
    }

    /// The pose of a rigid transform. Roll and yaw are in (−π, π], pitch in [−π/2, π/2].
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        let (roll_rad, pitch_rad, yaw_rad) = iso.rotation.euler_angles();
        let t: Vector3<f64> = iso.translation.vector;
        Pose6::new(t.x, t.y, t.z, roll_rad, pitch_rad, yaw_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_convention_is_z_y_x() {
        let p = Pose6::new(0.1, -0.2, 0.3, 0.4, -0.5, 0.6);
        let iso = p.to_isometry();
        let r = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.6)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), -0.5)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.4);
        assert!((iso.rotation.to_rotation_matrix().matrix() - r.matrix()).norm() < 1e-12);
        let back = Pose6::from_isometry(&iso);
        for (a, b) in p.to_array().iter().zip(back.to_array()) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
