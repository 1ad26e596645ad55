//! Paden–Kahan geometric subproblems: the closed-form pieces the limb solvers are built from.
//!
//! All vectors are in one frame (the base frame at q = 0 for the solvers); axes are unit vectors.
//! Angles follow the right-hand rule about the axis.
//!
//! RT contract: allocation-free, never panics; degenerate inputs return a best-effort answer and
//! say so through the `exact` flags.

use nalgebra::Vector3;

/// Below this, a vector's component perpendicular to an axis is treated as zero.
const DEGENERATE: f64 = 1e-12;

/// Subproblem 1: the angle that rotates `p` about `axis` (through the origin) onto the direction of
/// `q`. Exact when `p` and `q` have equal projections on the axis and equal distances from it.
/// Returns 0 when either vector lies on the axis.
pub fn rotation_onto(axis: &Vector3<f64>, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let p_perp = p - axis * axis.dot(p);
    let q_perp = q - axis * axis.dot(q);
    if p_perp.norm_squared() < DEGENERATE || q_perp.norm_squared() < DEGENERATE {
        return 0.0;
    }
    axis.dot(&p_perp.cross(&q_perp)).atan2(p_perp.dot(&q_perp))
}

/// Subproblem 3 (distance form): the two angles θ = θ₀ ± δ that rotate point `p` about the axis
/// through `axis_point` with direction `axis` so that its distance from `q` becomes `distance`.
/// `exact` is false when no angle achieves the distance; the angle giving the nearest achievable
/// distance is returned (both solutions then coincide).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistanceSolution {
    /// Solution with `+δ`.
    pub plus_rad: f64,
    /// Solution with `−δ`.
    pub minus_rad: f64,
    /// Whether the requested distance is achievable.
    pub exact: bool,
}

/// See [`DistanceSolution`].
pub fn rotation_for_distance(
    axis: &Vector3<f64>,
    axis_point: &Vector3<f64>,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    distance: f64,
) -> DistanceSolution {
    let u = p - axis_point;
    let v = q - axis_point;
    let u_par = axis.dot(&u);
    let v_par = axis.dot(&v);
    let u_perp = u - axis * u_par;
    let v_perp = v - axis * v_par;
    let nu = u_perp.norm();
    let nv = v_perp.norm();
    let theta0 = rotation_onto(axis, &u_perp, &v_perp);
    if nu * nv < DEGENERATE {
        return DistanceSolution {
            plus_rad: theta0,
            minus_rad: theta0,
            exact: false,
        };
    }
    let d_par = u_par - v_par;
    let cos_delta = (d_par * d_par + nu * nu + nv * nv - distance * distance) / (2.0 * nu * nv);
    let exact = (-1.0..=1.0).contains(&cos_delta);
    let delta = cos_delta.clamp(-1.0, 1.0).acos();
    DistanceSolution {
        plus_rad: theta0 + delta,
        minus_rad: theta0 - delta,
        exact,
    }
}

/// Subproblem 2: the angle pairs (θ₁, θ₂) with `R(axis1, θ₁) · R(axis2, θ₂) · x = y`, for two
/// non-parallel axes through the origin. Both solutions are returned; `exact` is false when none
/// exists (|x| ≠ |y| or the cones do not meet), in which case the closest pair is returned twice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoAxisSolution {
    /// The two solutions as (θ₁, θ₂) in rad.
    pub solutions: [(f64, f64); 2],
    /// Whether the rotation exists.
    pub exact: bool,
}

/// See [`TwoAxisSolution`].
pub fn two_axis_rotation(
    axis1: &Vector3<f64>,
    axis2: &Vector3<f64>,
    x: &Vector3<f64>,
    y: &Vector3<f64>,
) -> TwoAxisSolution {
    let a = axis1.dot(axis2);
    let cross = axis1.cross(axis2);
    let cross_sq = cross.norm_squared();
    let denom = 1.0 - a * a;
    if cross_sq < DEGENERATE || denom.abs() < DEGENERATE {
        // Parallel axes: a single rotation about axis1 does the work.
        let t = rotation_onto(axis1, x, y);
        return TwoAxisSolution {
            solutions: [(t, 0.0), (t, 0.0)],
            exact: false,
        };
    }
    let alpha = (axis1.dot(y) - a * axis2.dot(x)) / denom;
    let beta = (axis2.dot(x) - a * axis1.dot(y)) / denom;
    let gamma_sq =
        (x.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * a) / cross_sq;
    let exact = gamma_sq >= -1e-12;
    let gamma = gamma_sq.max(0.0).sqrt();
    let base = axis1 * alpha + axis2 * beta;
    let solve = |z: Vector3<f64>| (rotation_onto(axis1, &z, y), rotation_onto(axis2, x, &z));
    TwoAxisSolution {
        solutions: [solve(base + cross * gamma), solve(base - cross * gamma)],
        exact,
    }
}

/// Where two lines (point, direction) come closest: the midpoint of the closest points and
/// their distance, m.
pub fn line_meeting(
    p1: &Vector3<f64>,
    d1: &Vector3<f64>,
    p2: &Vector3<f64>,
    d2: &Vector3<f64>,
) -> (Vector3<f64>, f64) {
    let w = p1 - p2;
    let (a, b, c, d, e) = (d1.dot(d1), d1.dot(d2), d2.dot(d2), d1.dot(&w), d2.dot(&w));
    let den = a * c - b * b;
    if den.abs() < 1e-12 {
        return (*p1, d1.cross(&w).norm() / a.sqrt());
    }
    let s = (b * e - c * d) / den;
    let t = (a * e - b * d) / den;
    let q1 = p1 + d1 * s;
    let q2 = p2 + d2 * t;
    ((q1 + q2) * 0.5, (q1 - q2).norm())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn rot(axis: &Vector3<f64>, angle: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle)
    }

    #[test]
    fn subproblem_one_recovers_angle() {
        let axis = Vector3::new(0.3, -0.4, 0.8).normalize();
        let p = Vector3::new(0.2, 0.5, -0.1);
        for angle in [-3.0, -1.0, 0.0, 0.5, 2.9] {
            let q = rot(&axis, angle) * p;
            assert!((rotation_onto(&axis, &p, &q) - angle).abs() < 1e-12);
        }
    }

    #[test]
    fn subproblem_two_recovers_both_angles() {
        let a1 = Vector3::new(0.0, 0.0, 1.0);
        let a2 = Vector3::new(1.0, 0.2, 0.0).normalize();
        let x = Vector3::new(0.3, -0.7, 0.4);
        let (t1, t2) = (0.7, -1.2);
        let y = rot(&a1, t1) * rot(&a2, t2) * x;
        let s = two_axis_rotation(&a1, &a2, &x, &y);
        assert!(s.exact);
        for (s1, s2) in s.solutions {
            let y2 = rot(&a1, s1) * rot(&a2, s2) * x;
            assert!((y2 - y).norm() < 1e-12);
        }
        assert!(
            s.solutions
                .iter()
                .any(|&(s1, s2)| (s1 - t1).abs() < 1e-9 && (s2 - t2).abs() < 1e-9)
        );
    }

    #[test]
    fn subproblem_three_hits_distance() {
        let axis = Vector3::new(0.0, 1.0, 0.0);
        let c = Vector3::new(0.0, 0.0, -0.2);
        let p = Vector3::new(0.0, 0.0, -0.4);
        let q = Vector3::new(0.0, 0.0, 0.0);
        let s = rotation_for_distance(&axis, &c, &p, &q, 0.3);
        assert!(s.exact);
        for t in [s.plus_rad, s.minus_rad] {
            let moved = c + rot(&axis, t) * (p - c);
            assert!(((moved - q).norm() - 0.3).abs() < 1e-12);
        }
        let far = rotation_for_distance(&axis, &c, &p, &q, 1.0);
        assert!(!far.exact);
    }
}
