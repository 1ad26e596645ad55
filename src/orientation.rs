//! Fused angles and tilt angles: a body orientation split into heading and tilt, for balance.
//!
//! Implements the representations of Allgeuer & Behnke, "Fused Angles: A representation of body
//! orientation for balance" (IROS 2015), from their definitions:
//!
//! * **Tilt angles** `(ψ, γ, α)`: every rotation is `q = q_yaw(ψ) · q_tilt(γ, α)`, a rotation by
//!   the *fused yaw* ψ about world z after a *tilt* by α ∈ [0, π] about the horizontal axis
//!   `(cos γ, sin γ, 0)` of the yaw-rotated frame (γ ∈ (−π, π] is the tilt axis angle).
//! * **Fused angles** `(ψ, θ, φ, h)`: fused yaw ψ as above, fused pitch θ and fused roll φ with
//!   `sin θ = sin α sin γ` and `sin φ = sin α cos γ` (both in [−π/2, π/2]), and the hemisphere
//!   `h`, which says whether the body z axis points up (α ≤ π/2) or down.
//!
//! # Frames and sign conventions
//! An orientation is a [`UnitQuaternion`] `q = (w, x, y, z)` rotating body coordinates into the
//! world frame (z up); `R = R(q)` is world←body. Its bottom row is world z in body coordinates:
//! `sin θ = −R₂₀ = 2(wy − xz)`, `sin φ = R₂₁ = 2(wx + yz)`, `cos α = R₂₂ = 1 − 2(x² + y²)`.
//! For the robot's trunk (x forward, y left, z up), verified by the tests:
//! * **positive fused pitch = leaning forward, nose down** (a positive rotation about body y):
//!   a robot lying on its belly has θ = +π/2, lying on its back θ = −π/2;
//! * **positive fused roll = leaning to the right, right side down** (a positive rotation about
//!   body x lifts the left side);
//! * fused yaw is the heading, positive counter-clockwise seen from above, `ψ = 2·atan2(z, w)`.
//!
//! A pure pitch by β about y with |β| ≤ π/2 has fused pitch β; beyond that the body is in the
//! [`Hemisphere::Lower`] and fused pitch folds back (100° → 80°, lower hemisphere).
//!
//! # Singular and degenerate cases
//! * α = 0 (upright): the tilt axis is arbitrary; γ = 0 is returned.
//! * α = π (upside down, body z straight down): only `γ + ψ/2` is defined. This module puts it
//!   all into the yaw: γ = 0, θ = φ = 0, hemisphere Lower, and `ψ = 2·atan2(y, x)`, so that
//!   `q_yaw(ψ) · q_tilt(0, π)` is the input rotation. Rotations within ~1e-154 of that set (in
//!   quaternion distance) are treated as on it; all others use the general formulas.
//! * An invalid fused combination (`sin²θ + sin²φ > 1`) is projected onto the unit circle along
//!   its tilt direction γ = atan2(sin θ, sin φ), i.e. it becomes a tilt of α = π/2.
//!
//! # Accuracy
//! All formulas use atan2 of separately computed sines and cosines (never a bare asin/acos).
//! Quaternion → tilt → quaternion is accurate to ~1e-15 rad everywhere, including arbitrarily
//! close to α = π. Quaternion → fused → quaternion is accurate to ~1e-15 rad for pure pitch or
//! roll at and near ±90°, and to better than 1e-12 rad wherever |cos α| > 1e-4. Close to the
//! equator α = π/2 *with both* θ and φ non-zero the fused representation itself is
//! ill-conditioned: cos α = √(cos(θ+φ)·cos(θ−φ)) has an infinite slope there, so one rounding
//! of θ or φ (1e-16) moves the rotation by up to √1e-16 ≈ 1e-8 rad (measured worst: 1e-8 rad).
//! No algorithm can do better from f64 fused angles; use [`TiltAngles`] where that matters.
//!
//! # RT contract
//! Pure functions on `Copy` values: allocation-free, never panic, never block, deterministic.
//!
//! # Failure behaviour
//! None of these functions fail. Non-finite inputs (NaN or infinite angles, a NaN quaternion)
//! give non-finite outputs; callers that take sensor data check it is finite first.

use core::f64::consts::{PI, TAU};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Below this `|(w, z)|` a rotation counts as a tilt of exactly π (see the module docs). It is
/// small enough to cost nothing in accuracy and large enough that products with it stay normal
/// floating-point numbers (full relative precision).
const UPSIDE_DOWN_WZ: f64 = 1e-150;

/// Which hemisphere the body z axis points into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hemisphere {
    /// Body z has a non-negative world z component (tilt α ≤ π/2).
    Upper,
    /// Body z has a negative world z component (tilt α > π/2): the body is past horizontal.
    Lower,
}

impl Hemisphere {
    /// The hemisphere of a body whose z axis has world z component `cos_alpha`.
    fn of(cos_alpha: f64) -> Hemisphere {
        if cos_alpha >= 0.0 {
            Hemisphere::Upper
        } else {
            Hemisphere::Lower
        }
    }

    /// +1 for Upper, −1 for Lower.
    fn sign(self) -> f64 {
        match self {
            Hemisphere::Upper => 1.0,
            Hemisphere::Lower => -1.0,
        }
    }
}

/// Fused angles of a body orientation. See the module docs for definitions and signs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusedAngles {
    /// Fused yaw ψ (heading), rad, in (−π, π].
    pub yaw_rad: f64,
    /// Fused pitch θ, rad, in [−π/2, π/2]; positive = leaning forward (nose down).
    pub pitch_rad: f64,
    /// Fused roll φ, rad, in [−π/2, π/2]; positive = leaning to the right (right side down).
    pub roll_rad: f64,
    /// Whether body z points up or down.
    pub hemisphere: Hemisphere,
}

/// Tilt angles of a body orientation: `q = q_yaw(ψ) · q_tilt(γ, α)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltAngles {
    /// Fused yaw ψ, rad, in (−π, π].
    pub yaw_rad: f64,
    /// Tilt axis angle γ, rad, in (−π, π]: the tilt is about `(cos γ, sin γ, 0)` of the
    /// yaw-rotated frame.
    pub axis_rad: f64,
    /// Tilt angle α, rad, in [0, π]: the angle between body z and world z.
    pub tilt_rad: f64,
}

/// The parts of a quaternion that both representations are computed from.
struct Split {
    /// `|(w, z)| = cos(α/2)`.
    wz: f64,
    /// `|(x, y)| = sin(α/2)`.
    xy: f64,
    /// Fused yaw, wrapped.
    yaw_rad: f64,
    /// `(x, y)` rotated by −ψ/2: `sin(α/2)·(cos γ, sin γ)`, or `(x, y)` when upside down.
    tilt_xy: (f64, f64),
    /// True on the α = π set, where ψ carries `2·atan2(y, x)` and γ is 0.
    upside_down: bool,
}

impl Split {
    fn of(q: &UnitQuaternion<f64>) -> Split {
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        let wz = w.hypot(z);
        let xy = x.hypot(y);
        // NaN takes the general path and propagates.
        if wz > UPSIDE_DOWN_WZ || wz.is_nan() {
            // (c, s) = (cos ψ/2, sin ψ/2) up to the sign of q, which cancels below.
            let (c, s) = (w / wz, z / wz);
            Split {
                wz,
                xy,
                yaw_rad: wrap_angle_rad(2.0 * z.atan2(w)),
                tilt_xy: (c * x + s * y, c * y - s * x),
                upside_down: false,
            }
        } else {
            Split {
                wz,
                xy,
                yaw_rad: if xy > 0.0 {
                    wrap_angle_rad(2.0 * y.atan2(x))
                } else {
                    0.0
                },
                tilt_xy: (x, y),
                upside_down: true,
            }
        }
    }
}

/// How fast fused pitch and fused roll change, rad/s (see [`FusedAngles::rates`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FusedRates {
    /// dθ/dt, rad/s.
    pub pitch_rad_s: f64,
    /// dφ/dt, rad/s.
    pub roll_rad_s: f64,
}

impl FusedAngles {
    /// The rates of fused pitch and fused roll of a body with orientation `q` (body → world)
    /// turning at `angular_velocity_rad_s` in body coordinates (what a gyro on it measures).
    /// World up in body coordinates, g = (R₂₀, R₂₁, R₂₂), moves as ġ = g × ω; with
    /// sin θ = −R₂₀ and sin φ = R₂₁ this gives θ̇ = −(g × ω)ₓ / cos θ and φ̇ = (g × ω)ᵧ / cos φ.
    /// At θ or φ = ±π/2, where that rate is unbounded, it is reported as 0.
    pub fn rates(q: &UnitQuaternion<f64>, angular_velocity_rad_s: &Vector3<f64>) -> FusedRates {
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        let up = Vector3::new(
            2.0 * (x * z - w * y),
            2.0 * (w * x + y * z),
            1.0 - 2.0 * (x * x + y * y),
        );
        let turning = up.cross(angular_velocity_rad_s);
        let cos_pitch = up.y.hypot(up.z);
        let cos_roll = up.x.hypot(up.z);
        let rate = |numerator: f64, cos: f64| {
            if cos > MIN_COS_FOR_RATE {
                numerator / cos
            } else {
                0.0
            }
        };
        FusedRates {
            pitch_rad_s: rate(-turning.x, cos_pitch),
            roll_rad_s: rate(turning.y, cos_roll),
        }
    }

    /// Fused angles of the orientation `q` (body → world).
    pub fn from_quaternion(q: &UnitQuaternion<f64>) -> FusedAngles {
        let split = Split::of(q);
        if split.upside_down {
            return FusedAngles {
                yaw_rad: split.yaw_rad,
                pitch_rad: 0.0,
                roll_rad: 0.0,
                hemisphere: Hemisphere::Lower,
            };
        }
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        // Bottom row of R, all homogeneous of degree 2 in q so that atan2 ignores |q| ≠ 1.
        let sin_pitch = 2.0 * (w * y - x * z); // −R₂₀
        let sin_roll = 2.0 * (w * x + y * z); // R₂₁
        let cos_alpha = (split.wz - split.xy) * (split.wz + split.xy); // R₂₂
        FusedAngles {
            yaw_rad: split.yaw_rad,
            pitch_rad: sin_pitch.atan2(sin_roll.hypot(cos_alpha)),
            roll_rad: sin_roll.atan2(sin_pitch.hypot(cos_alpha)),
            hemisphere: Hemisphere::of(cos_alpha),
        }
    }

    /// The orientation (body → world) with these fused angles.
    ///
    /// If `sin²θ + sin²φ > 1` (no rotation has these angles), the pair is scaled back onto the
    /// unit circle along its direction, giving a tilt of exactly π/2.
    pub fn to_quaternion(&self) -> UnitQuaternion<f64> {
        self.to_tilt().to_quaternion()
    }

    /// Fused angles of the orientation described by tilt angles `t`.
    pub fn from_tilt(t: &TiltAngles) -> FusedAngles {
        let (sin_a, cos_a) = t.tilt_rad.sin_cos();
        let (sin_g, cos_g) = t.axis_rad.sin_cos();
        let sin_pitch = sin_a * sin_g;
        let sin_roll = sin_a * cos_g;
        // cos²θ = cos²α + sin²α cos²γ, cos²φ = cos²α + sin²α sin²γ.
        FusedAngles {
            yaw_rad: wrap_angle_rad(t.yaw_rad),
            pitch_rad: sin_pitch.atan2(cos_a.hypot(sin_roll)),
            roll_rad: sin_roll.atan2(cos_a.hypot(sin_pitch)),
            hemisphere: Hemisphere::of(cos_a),
        }
    }

    /// The same orientation as tilt angles.
    pub fn to_tilt(&self) -> TiltAngles {
        let sin_pitch = self.pitch_rad.sin();
        let sin_roll = self.roll_rad.sin();
        let sin_a = sin_pitch.hypot(sin_roll);
        // cos²α = 1 − sin²θ − sin²φ = cos²θ − sin²φ = cos(θ + φ)·cos(θ − φ), accurate near 0.
        // Negative means an invalid combination: clamp to 0 (tilt π/2), keeping the direction.
        let cos_sq =
            (self.pitch_rad + self.roll_rad).cos() * (self.pitch_rad - self.roll_rad).cos();
        let cos_a = self.hemisphere.sign() * cos_sq.max(0.0).sqrt();
        let axis_rad = if sin_a > 0.0 {
            wrap_angle_rad(sin_pitch.atan2(sin_roll))
        } else {
            0.0
        };
        TiltAngles {
            yaw_rad: wrap_angle_rad(self.yaw_rad),
            axis_rad,
            tilt_rad: sin_a.atan2(cos_a),
        }
    }
}

impl TiltAngles {
    /// Tilt angles of the orientation `q` (body → world).
    pub fn from_quaternion(q: &UnitQuaternion<f64>) -> TiltAngles {
        let split = Split::of(q);
        if split.upside_down {
            return TiltAngles {
                yaw_rad: split.yaw_rad,
                axis_rad: 0.0,
                tilt_rad: PI,
            };
        }
        let (tx, ty) = split.tilt_xy;
        TiltAngles {
            yaw_rad: split.yaw_rad,
            axis_rad: if split.xy > 0.0 {
                wrap_angle_rad(ty.atan2(tx))
            } else {
                0.0
            },
            tilt_rad: 2.0 * split.xy.atan2(split.wz),
        }
    }

    /// The orientation (body → world) `q_yaw(ψ) · q_tilt(γ, α)`.
    pub fn to_quaternion(&self) -> UnitQuaternion<f64> {
        let (s, c) = (0.5 * self.yaw_rad).sin_cos();
        let (sin_half_a, cos_half_a) = (0.5 * self.tilt_rad).sin_cos();
        let (sin_g, cos_g) = self.axis_rad.sin_cos();
        let (t1, t2) = (sin_half_a * cos_g, sin_half_a * sin_g);
        // (c + s k)(cos α/2 + t1 i + t2 j), expanded.
        UnitQuaternion::new_normalize(Quaternion::new(
            c * cos_half_a,
            c * t1 - s * t2,
            c * t2 + s * t1,
            s * cos_half_a,
        ))
    }

    /// The same orientation as fused angles.
    pub fn to_fused(&self) -> FusedAngles {
        FusedAngles::from_tilt(self)
    }
}

/// Smallest cos θ (cos φ) at which [`FusedAngles::rates`] reports a pitch (roll) rate.
const MIN_COS_FOR_RATE: f64 = 1e-9;

/// Wraps an angle to (−π, π], rad. Angles already in range are returned unchanged (bit for bit);
/// non-finite input gives NaN.
pub fn wrap_angle_rad(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    if !a.is_finite() {
        return f64::NAN;
    }
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::FRAC_PI_2;
    use nalgebra::Vector3;
    use proptest::prelude::*;

    /// Round-trip tolerance through fused angles near the equator α = π/2, where the
    /// representation itself is ill-conditioned (cos α = √(cos(θ+φ)·cos(θ−φ))).
    const EQUATOR_TOLERANCE_RAD: f64 = 3e-8;

    /// Rotation angle between two orientations, accurate for tiny angles (unlike acos).
    fn rot_dist(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
        let d = a.inverse() * b;
        2.0 * d.imag().norm().atan2(d.w.abs())
    }

    fn axis(x: f64, y: f64, z: f64, angle: f64) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(x, y, z)),
            angle,
        )
    }

    fn rx(a: f64) -> UnitQuaternion<f64> {
        axis(1.0, 0.0, 0.0, a)
    }
    fn ry(a: f64) -> UnitQuaternion<f64> {
        axis(0.0, 1.0, 0.0, a)
    }
    fn rz(a: f64) -> UnitQuaternion<f64> {
        axis(0.0, 0.0, 1.0, a)
    }

    #[test]
    fn fused_rates_match_a_finite_difference() {
        let mut seed = 5u64;
        let mut unit = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut checked = 0;
        while checked < 200 {
            let q = UnitQuaternion::from_scaled_axis(Vector3::new(unit(), unit(), unit()) * 3.0);
            let f = FusedAngles::from_quaternion(&q);
            if f.pitch_rad.abs() > 1.4 || f.roll_rad.abs() > 1.4 {
                continue; // the rate grows without bound near ±π/2
            }
            let omega = Vector3::new(unit(), unit(), unit()) * 2.0;
            // Body-frame angular velocity: q(t) = q · exp(ω t).
            let h = 1e-6;
            let at = |t: f64| {
                FusedAngles::from_quaternion(&(q * UnitQuaternion::from_scaled_axis(omega * t)))
            };
            let (ahead, behind) = (at(h), at(-h));
            let rates = FusedAngles::rates(&q, &omega);
            let pitch = (ahead.pitch_rad - behind.pitch_rad) / (2.0 * h);
            let roll = (ahead.roll_rad - behind.roll_rad) / (2.0 * h);
            assert!(
                (rates.pitch_rad_s - pitch).abs() < 1e-6,
                "{q:?} {omega:?}: {rates:?} vs {pitch}"
            );
            assert!(
                (rates.roll_rad_s - roll).abs() < 1e-6,
                "{q:?} {omega:?}: {rates:?} vs {roll}"
            );
            checked += 1;
        }
        // A pure pitch at rate w has fused pitch rate w and no roll rate.
        let rates = FusedAngles::rates(&ry(0.4), &Vector3::new(0.0, 0.7, 0.0));
        assert!((rates.pitch_rad_s - 0.7).abs() < 1e-12 && rates.roll_rad_s.abs() < 1e-12);
        // Lying on the belly (θ = π/2) the pitch rate is unbounded: reported as 0.
        assert_eq!(
            FusedAngles::rates(&ry(FRAC_PI_2), &Vector3::new(0.0, 0.7, 0.0)).pitch_rad_s,
            0.0
        );
    }

    /// Checks every round trip and consistency relation for one orientation.
    fn check_all(q: &UnitQuaternion<f64>, tol: f64) {
        let f = FusedAngles::from_quaternion(q);
        let t = TiltAngles::from_quaternion(q);
        let via_fused = f.to_quaternion();
        let via_tilt = t.to_quaternion();
        let via_f2t = f.to_tilt().to_quaternion();
        let via_t2f = FusedAngles::from_tilt(&t).to_quaternion();
        let r22 = q.to_rotation_matrix().matrix()[(2, 2)];
        // Through fused angles, the equator (α ≈ π/2) costs half the digits: see the module docs.
        let fused_tol = if r22.abs() < 1e-4 {
            tol.max(EQUATOR_TOLERANCE_RAD)
        } else {
            tol
        };
        for (name, back, tol) in [
            ("fused", via_fused, fused_tol),
            ("tilt", via_tilt, tol),
            ("fused→tilt", via_f2t, fused_tol),
            ("tilt→fused", via_t2f, fused_tol),
        ] {
            let d = rot_dist(q, &back);
            assert!(d < tol, "{name}: {d:e} for {q:?} ({f:?}, {t:?})");
        }
        // Ranges.
        assert!(f.yaw_rad > -PI && f.yaw_rad <= PI, "{f:?}");
        assert!(
            f.pitch_rad.abs() <= FRAC_PI_2 && f.roll_rad.abs() <= FRAC_PI_2,
            "{f:?}"
        );
        assert!(t.axis_rad > -PI && t.axis_rad <= PI, "{t:?}");
        assert!((0.0..=PI).contains(&t.tilt_rad), "{t:?}");
        assert_eq!(f.yaw_rad, t.yaw_rad);
        // Hemisphere matches the sign of R₂₂ (except on the knife edge R₂₂ ≈ 0).
        if r22.abs() > 1e-12 {
            let expected = if r22 >= 0.0 {
                Hemisphere::Upper
            } else {
                Hemisphere::Lower
            };
            assert_eq!(f.hemisphere, expected, "{q:?}");
        }
        // The defining relations.
        let (sa, ca) = t.tilt_rad.sin_cos();
        assert!((f.pitch_rad.sin() - sa * t.axis_rad.sin()).abs() < 1e-12);
        assert!((f.roll_rad.sin() - sa * t.axis_rad.cos()).abs() < 1e-12);
        assert!((ca - r22).abs() < 1e-12);
    }

    fn unit_quaternion() -> impl Strategy<Value = UnitQuaternion<f64>> {
        (-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64)
            .prop_filter("non-degenerate", |(w, x, y, z)| {
                w * w + x * x + y * y + z * z > 1e-2
            })
            .prop_map(|(w, x, y, z)| UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z)))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn random_round_trips(q in unit_quaternion()) {
            check_all(&q, 1e-9);
        }

        #[test]
        fn near_singular_round_trips(
            yaw in -PI..=PI,
            gamma in -PI..=PI,
            which in 0usize..8,
            eps_exp in -15.0..-1.0f64,
        ) {
            let eps = 10f64.powf(eps_exp);
            let alpha = match which {
                0 => eps,
                1 => FRAC_PI_2 - eps,
                2 => FRAC_PI_2 + eps,
                3 => PI - eps,
                4 => PI,
                5 => 0.0,
                6 => FRAC_PI_2,
                _ => PI - eps * 1e-140,
            };
            let q = rz(yaw) * axis(gamma.cos(), gamma.sin(), 0.0, alpha);
            check_all(&q, 1e-9);
        }

        #[test]
        fn fused_round_trip_from_valid_angles(
            yaw in -PI..=PI,
            gamma in -PI..=PI,
            alpha in 0.0..=PI,
        ) {
            // Valid fused angles, generated from tilt angles.
            let t = TiltAngles { yaw_rad: yaw, axis_rad: gamma, tilt_rad: alpha };
            let f = FusedAngles::from_tilt(&t);
            let back = FusedAngles::from_quaternion(&f.to_quaternion());
            prop_assert!(rot_dist(&f.to_quaternion(), &t.to_quaternion()) < 1e-9);
            prop_assert!((back.pitch_rad - f.pitch_rad).abs() < 1e-9);
            prop_assert!((back.roll_rad - f.roll_rad).abs() < 1e-9);
            if alpha < PI - 1e-6 {
                prop_assert!(wrap_angle_rad(back.yaw_rad - f.yaw_rad).abs() < 1e-9);
                prop_assert_eq!(back.hemisphere, f.hemisphere);
            }
        }

        #[test]
        fn to_quaternion_is_always_a_rotation(
            yaw in -10.0..10.0f64,
            pitch in -FRAC_PI_2..=FRAC_PI_2,
            roll in -FRAC_PI_2..=FRAC_PI_2,
            upper in proptest::bool::ANY,
        ) {
            let hemisphere = if upper { Hemisphere::Upper } else { Hemisphere::Lower };
            let f = FusedAngles { yaw_rad: yaw, pitch_rad: pitch, roll_rad: roll, hemisphere };
            let q = f.to_quaternion();
            prop_assert!((q.quaternion().norm() - 1.0).abs() < 1e-12);
            let back = FusedAngles::from_quaternion(&q);
            let (sp, sr) = (pitch.sin(), roll.sin());
            let n = sp.hypot(sr);
            if n <= 1.0 {
                // Valid: reproduced.
                prop_assert!((back.pitch_rad - pitch).abs() < 1e-7);
                prop_assert!((back.roll_rad - roll).abs() < 1e-7);
            } else {
                // Invalid: projected onto the unit circle along the same direction.
                prop_assert!((back.pitch_rad.sin() - sp / n).abs() < 1e-9);
                prop_assert!((back.roll_rad.sin() - sr / n).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn special_orientations_round_trip() {
        let yaws = [0.0, 0.3, -2.0, PI, -PI, FRAC_PI_2];
        let mut qs = Vec::new();
        for &yaw in &yaws {
            for &p in &[FRAC_PI_2, -FRAC_PI_2] {
                qs.push(rz(yaw) * ry(p));
                qs.push(rz(yaw) * rx(p));
                for d in [1e-9, -1e-9, 1e-12, 1e-15, 1e-6] {
                    qs.push(rz(yaw) * ry(p + d));
                    qs.push(rz(yaw) * rx(p + d));
                    qs.push(rz(yaw) * ry(p + d) * rx(0.2));
                    qs.push(rz(yaw) * rx(p + d) * ry(-0.4));
                }
            }
            // Upside down and nearly so.
            for g in [0.0, 0.7, -2.5, PI] {
                for a in [PI, PI - 1e-9, PI - 1e-12, PI - 1e-15, PI - 1e-200] {
                    qs.push(rz(yaw) * axis(g.cos(), g.sin(), 0.0, a));
                }
            }
            qs.push(rz(yaw) * rx(PI));
            qs.push(rz(yaw) * ry(PI));
            qs.push(rz(yaw));
        }
        // Exact quaternions on the α = π set, and sign-flipped quaternions.
        qs.push(UnitQuaternion::new_unchecked(Quaternion::new(
            0.0, 0.6, 0.8, 0.0,
        )));
        qs.push(UnitQuaternion::new_unchecked(Quaternion::new(
            -0.0, -0.6, 0.8, -0.0,
        )));
        qs.push(UnitQuaternion::new_unchecked(Quaternion::new(
            1e-300, 0.6, 0.8, 0.0,
        )));
        qs.push(UnitQuaternion::new_unchecked(Quaternion::new(
            -1.0, 0.0, 0.0, 0.0,
        )));
        for q in &qs {
            check_all(q, 1e-9);
            let neg = UnitQuaternion::new_unchecked(-q.into_inner());
            check_all(&neg, 1e-9);
            let dy = FusedAngles::from_quaternion(q).yaw_rad
                - FusedAngles::from_quaternion(&neg).yaw_rad;
            assert!(wrap_angle_rad(dy).abs() < 1e-14);
        }
    }

    #[test]
    fn pure_pitch_and_roll() {
        for i in -90..=90 {
            let b = f64::from(i).to_radians();
            let f = FusedAngles::from_quaternion(&ry(b));
            assert!((f.pitch_rad - b).abs() < 1e-12, "{i}: {f:?}");
            assert!(f.roll_rad.abs() < 1e-12 && f.yaw_rad.abs() < 1e-12);
            assert_eq!(f.hemisphere, Hemisphere::Upper);
            let f = FusedAngles::from_quaternion(&rx(b));
            assert!((f.roll_rad - b).abs() < 1e-12, "{i}: {f:?}");
            assert!(f.pitch_rad.abs() < 1e-12 && f.yaw_rad.abs() < 1e-12);
            assert_eq!(f.hemisphere, Hemisphere::Upper);
        }
        let f = FusedAngles::from_quaternion(&ry(100f64.to_radians()));
        assert!((f.pitch_rad - 80f64.to_radians()).abs() < 1e-12, "{f:?}");
        assert!(f.roll_rad.abs() < 1e-12);
        assert_eq!(f.hemisphere, Hemisphere::Lower);
        let f = FusedAngles::from_quaternion(&rx(-100f64.to_radians()));
        assert!((f.roll_rad + 80f64.to_radians()).abs() < 1e-12, "{f:?}");
        assert!(f.pitch_rad.abs() < 1e-12);
        assert_eq!(f.hemisphere, Hemisphere::Lower);
        // Fused angles of the 100° pitch map back to that rotation.
        let q = ry(100f64.to_radians());
        assert!(rot_dist(&FusedAngles::from_quaternion(&q).to_quaternion(), &q) < 1e-12);
    }

    #[test]
    fn pure_pitch_and_roll_near_90_deg_are_exact() {
        for yaw in [0.0, 0.4, -1.3, PI] {
            for base in [FRAC_PI_2, -FRAC_PI_2] {
                for d in [0.0, 1e-9, -1e-9, 1e-12, -1e-12, 1e-15, 1e-6, -1e-6] {
                    for q in [rz(yaw) * ry(base + d), rz(yaw) * rx(base + d)] {
                        let back = FusedAngles::from_quaternion(&q).to_quaternion();
                        let err = rot_dist(&q, &back);
                        assert!(err < 1e-12, "{err:e} at {yaw} {base} {d}");
                    }
                    let f = FusedAngles::from_quaternion(&ry(base + d));
                    let expected = if (base + d).abs() <= FRAC_PI_2 {
                        base + d
                    } else {
                        base.signum() * PI - (base + d)
                    };
                    assert!((f.pitch_rad - expected).abs() < 1e-15, "{f:?} {d}");
                }
            }
        }
    }

    #[test]
    fn pure_yaw() {
        for i in -180..=180 {
            let y = f64::from(i).to_radians();
            let f = FusedAngles::from_quaternion(&rz(y));
            assert!(wrap_angle_rad(f.yaw_rad - y).abs() < 1e-12, "{i}: {f:?}");
            assert!(f.pitch_rad.abs() < 1e-15 && f.roll_rad.abs() < 1e-15);
            let t = TiltAngles::from_quaternion(&rz(y));
            assert_eq!(t.tilt_rad, 0.0);
            assert_eq!(t.axis_rad, 0.0);
        }
        assert!((FusedAngles::from_quaternion(&rz(PI)).yaw_rad - PI).abs() < 1e-15);
        // Yaw does not change pitch or roll.
        let f0 = FusedAngles::from_quaternion(&(ry(0.3) * rx(0.2)));
        let f1 = FusedAngles::from_quaternion(&(rz(1.1) * ry(0.3) * rx(0.2)));
        assert!((f0.pitch_rad - f1.pitch_rad).abs() < 1e-15);
        assert!((f0.roll_rad - f1.roll_rad).abs() < 1e-15);
        assert!((f1.yaw_rad - f0.yaw_rad - 1.1).abs() < 1e-12);
    }

    #[test]
    fn sign_conventions_on_the_robot() {
        // Lying on the belly: body x (forward) points down, y left, z (up) points forward.
        let belly = ry(FRAC_PI_2);
        let forward = belly * Vector3::x();
        assert!((forward - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
        let f = FusedAngles::from_quaternion(&belly);
        assert!((f.pitch_rad - FRAC_PI_2).abs() < 1e-15, "{f:?}");
        assert!(f.roll_rad.abs() < 1e-15);
        // Lying on the back.
        let f = FusedAngles::from_quaternion(&ry(-FRAC_PI_2));
        assert!((f.pitch_rad + FRAC_PI_2).abs() < 1e-15);
        // Leaning a little forward: positive pitch.
        assert!(FusedAngles::from_quaternion(&ry(0.1)).pitch_rad > 0.0);
        // Leaning to the right: the left side (body y) goes up, positive roll.
        let lean_right = rx(0.1);
        assert!((lean_right * Vector3::y()).z > 0.0);
        assert!(FusedAngles::from_quaternion(&lean_right).roll_rad > 0.0);
        // Lying on the right side.
        let f = FusedAngles::from_quaternion(&rx(FRAC_PI_2));
        assert!((f.roll_rad - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn degenerate_tilts() {
        let t = TiltAngles::from_quaternion(&UnitQuaternion::identity());
        assert_eq!(
            t,
            TiltAngles {
                yaw_rad: 0.0,
                axis_rad: 0.0,
                tilt_rad: 0.0
            }
        );
        // α = π: γ = 0 and the yaw carries 2·atan2(y, x).
        let q = UnitQuaternion::new_unchecked(Quaternion::new(0.0, 0.6, 0.8, 0.0));
        let t = TiltAngles::from_quaternion(&q);
        assert_eq!(t.axis_rad, 0.0);
        assert_eq!(t.tilt_rad, PI);
        assert!((t.yaw_rad - 2.0 * 0.8f64.atan2(0.6)).abs() < 1e-15);
        let f = FusedAngles::from_quaternion(&q);
        assert_eq!(f.hemisphere, Hemisphere::Lower);
        assert_eq!((f.pitch_rad, f.roll_rad), (0.0, 0.0));
        assert_eq!(f.yaw_rad, t.yaw_rad);
        // Upside down about x: tilt π about (1, 0, 0), yaw 0.
        let t = TiltAngles::from_quaternion(&rx(PI));
        assert!(t.yaw_rad.abs() < 1e-15 && (t.tilt_rad - PI).abs() < 1e-15);
        // Fused (0, 0, 0, Lower) is that rotation.
        let f = FusedAngles {
            yaw_rad: 0.0,
            pitch_rad: 0.0,
            roll_rad: 0.0,
            hemisphere: Hemisphere::Lower,
        };
        assert!(rot_dist(&f.to_quaternion(), &rx(PI)) < 1e-15);
        // Tilt axis convention: a tilt about y (γ = π/2) is a positive pitch.
        let t = TiltAngles {
            yaw_rad: 0.0,
            axis_rad: FRAC_PI_2,
            tilt_rad: 0.3,
        };
        assert!(rot_dist(&t.to_quaternion(), &ry(0.3)) < 1e-15);
        let f = t.to_fused();
        assert!((f.pitch_rad - 0.3).abs() < 1e-15 && f.roll_rad.abs() < 1e-15);
    }

    #[test]
    fn invalid_fused_combination_is_projected() {
        let f = FusedAngles {
            yaw_rad: 0.5,
            pitch_rad: 60f64.to_radians(),
            roll_rad: 60f64.to_radians(),
            hemisphere: Hemisphere::Upper,
        };
        let q = f.to_quaternion();
        assert!((q.quaternion().norm() - 1.0).abs() < 1e-15);
        let t = f.to_tilt();
        assert!((t.tilt_rad - FRAC_PI_2).abs() < 1e-15);
        assert!((t.axis_rad - PI / 4.0).abs() < 1e-15);
        let back = FusedAngles::from_quaternion(&q);
        assert!((back.pitch_rad - PI / 4.0).abs() < 1e-12, "{back:?}");
        assert!((back.roll_rad - PI / 4.0).abs() < 1e-12);
        assert!((back.yaw_rad - 0.5).abs() < 1e-12);
    }

    #[test]
    fn wrap() {
        assert_eq!(wrap_angle_rad(PI), PI);
        assert_eq!(wrap_angle_rad(-PI), PI);
        assert_eq!(wrap_angle_rad(0.0), 0.0);
        assert_eq!(wrap_angle_rad(-3.0), -3.0);
        assert!((wrap_angle_rad(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle_rad(-3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle_rad(7.0) - (7.0 - TAU)).abs() < 1e-15);
        assert!((wrap_angle_rad(-7.0) - (TAU - 7.0)).abs() < 1e-15);
        assert!(wrap_angle_rad(1e300).abs() <= PI);
        assert_eq!(wrap_angle_rad(-1e-300), -1e-300);
        assert!(wrap_angle_rad(f64::NAN).is_nan());
        assert!(wrap_angle_rad(f64::INFINITY).is_nan());
        for i in -1000..1000 {
            let w = wrap_angle_rad(f64::from(i) * 0.37);
            assert!(w > -PI && w <= PI);
        }
    }

    #[test]
    fn nan_input_does_not_panic() {
        let q = UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
        let f = FusedAngles::from_quaternion(&q);
        assert!(f.pitch_rad.is_nan() || f.yaw_rad.is_nan());
        let _ = TiltAngles::from_quaternion(&q);
        let f = FusedAngles {
            yaw_rad: f64::NAN,
            pitch_rad: f64::INFINITY,
            roll_rad: 0.0,
            hemisphere: Hemisphere::Upper,
        };
        let _ = f.to_quaternion();
        let _ = f.to_tilt();
    }
}
