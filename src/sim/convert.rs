//! Conversions between upright's `f64` nalgebra types and rapier's `f32` glam types, at the
//! boundary of the simulator's rapier world. Units pass through unchanged.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};

pub(super) fn vec_f32(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

pub(super) fn vec_f64(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

pub(super) fn rot_f32(q: &UnitQuaternion<f64>) -> Rotation {
    Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize()
}

pub(super) fn rot_f64(q: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(
        f64::from(q.w),
        f64::from(q.x),
        f64::from(q.y),
        f64::from(q.z),
    ))
}

pub(super) fn pose_f32(i: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec_f32(&i.translation.vector), rot_f32(&i.rotation))
}

pub(super) fn pose_f64(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_f64(p.translation)),
        rot_f64(p.rotation),
    )
}
