//! 6-DoF leg inverse kinematics: closed-form seed from Paden–Kahan subproblems, Newton polish.
//!
//! Leg layout (checked when the model loads, see [`LegIk::new`]): hip yaw, hip roll, hip pitch,
//! knee, ankle pitch, ankle roll; hip roll and pitch axes meet in the hip centre H, ankle pitch
//! and roll axes meet in the ankle centre A, hip pitch, knee and ankle pitch are parallel. The hip
//! yaw axis may miss H (Wolfgang's is 23 mm behind it): the yaw angle is then found first, from a
//! scalar equation (the pitch plane: a closed-form start for perpendicular roll axes, then a few
//! secant steps), and the hip roll and pitch follow from it. Target: the sole frame's pose in
//! the base frame (m, rad).
//!
//! Cost (stand-alone): one closed-form pass over all branches, exact for the bundled robots, and
//! one forward pass of the tip that checks it; axes that miss their ideal by a little (e.g.
//! rounded model figures) add a Newton step or two. In a running motion: one Newton step from the previous
//! goals. Every residual evaluation also yields the chain state the next Jacobian is built from
//! (one forward pass per Newton step).
//!
//! RT contract: allocation-free, bounded work (one closed-form pass, at most
//! [`PLANAR_YAW_STEPS`] secant and [`BRACKETED_YAW_STEPS`] bracketed scalar steps per seed, plus
//! [`NEWTON_STEPS`] damped Newton steps; a stand-alone solve that no start reaches adds a seed per
//! root of the pitch-plane condition on either side of the pitch axis, at most
//! 2 × [`PLANAR_YAW_SCAN_PIECES`]), never panics, always
//! returns joint angles within limits; unreachable targets get the closest solution found and
//! `reachable = false`.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use super::chain::Chain;
use super::refine::{PoseGoal, Residual, norm_sq, refine};
use super::subproblems::{line_meeting, rotation_for_distance, rotation_onto, two_axis_rotation};
use super::{IkSolution, REACH_TOLERANCE, REFINE_TOLERANCE, TRACKING_STEPS};

/// Most secant steps on the pitch-plane condition for an offset hip yaw.
pub const PLANAR_YAW_STEPS: usize = 10;
/// Most steps of the bracketed search for the pitch-plane yaw (when the secant fails).
pub const BRACKETED_YAW_STEPS: usize = 40;
/// Pieces the hip yaw range is cut into when a stand-alone solve looks for every root of the
/// pitch-plane condition, on either side (each piece whose ends differ in sign is searched).
pub const PLANAR_YAW_SCAN_PIECES: usize = 16;
/// Secant step of the pitch-plane yaw below which it counts as settled, rad.
const PLANAR_YAW_SETTLED_RAD: f64 = 1e-10;
/// Largest pitch-plane residual at a settled bracketed root, m (beyond: a jump of the
/// condition, not a root).
const PLANAR_YAW_ROOT_RESIDUAL_M: f64 = 1e-8;
/// Largest distance of the pitch-plane yaw from its starting point, rad (beyond: a wrong root).
const MAX_PLANAR_YAW_SHIFT_RAD: f64 = 1.5;
/// Most Newton steps after the closed-form seed.
pub const NEWTON_STEPS: usize = 8;
/// Largest accepted distance between axes that must intersect, m.
const MAX_AXIS_GAP_M: f64 = 0.002;
/// Largest accepted misalignment of axes that must be parallel or perpendicular, rad.
const MAX_AXIS_SKEW_RAD: f64 = 0.02;

/// Why a chain is not a leg this solver handles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LegShapeError {
    /// Hip pitch, knee and ankle pitch axes are not parallel (angle between them, rad).
    PitchAxesNotParallel(f64),
    /// The two axes (0-based joint indices) do not meet: closest distance in m.
    AxesDoNotMeet(usize, usize, f64),
    /// The two axes (0-based joint indices) are parallel where they must not be.
    AxesParallel(usize, usize),
}

impl core::fmt::Display for LegShapeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LegShapeError::PitchAxesNotParallel(a) => write!(
                f,
                "hip pitch, knee and ankle pitch axes must be parallel, but differ by {:.2}°",
                a.to_degrees()
            ),
            LegShapeError::AxesDoNotMeet(i, k, d) => write!(
                f,
                "axes of leg joints {} and {} must intersect, but pass {:.1} mm apart",
                i + 1,
                k + 1,
                d * 1e3
            ),
            LegShapeError::AxesParallel(i, k) => {
                write!(
                    f,
                    "axes of leg joints {} and {} must not be parallel",
                    i + 1,
                    k + 1
                )
            }
        }
    }
}

fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b).abs())
}

/// A leg solver for one leg, built once from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegIk {
    chain: Chain<6>,
    /// Hip centre H in the base frame at q = 0.
    hip_center: Vector3<f64>,
    /// Ankle centre A in the base frame at q = 0.
    ankle_center: Vector3<f64>,
    /// Whether the hip-yaw axis misses H (the yaw then comes from the pitch-plane condition).
    offset_yaw: bool,
    /// Range of hip-centre-to-ankle-centre distances the knee allows, widened by the hip-yaw
    /// offset, m: targets outside it are certainly out of reach.
    reach_m: (f64, f64),
    /// Pitch-axis invariants at q = 0 for the offset-yaw equation: pitch axis · hip roll axis,
    /// pitch axis · ankle roll axis, and pitch axis · (A − H) in m (rotations about the parallel
    /// pitch axes keep them).
    pitch_invariants: [f64; 3],
    /// Vectors fixed to the hip-yaw link at q = 0, each split for rotation about the yaw axis a
    /// (Rodrigues, `R(ψ) v = v₀ + v₁ cos ψ + v₂ sin ψ` with `[a (a·v), v − a (a·v), a × v]`): the
    /// hip roll axis u, the hip centre h seen from a point on the yaw axis (m), h × u (m) and
    /// pitch axis × u.
    yawed: [[Vector3<f64>; 3]; 4],
    /// u · h, m: the same for every yaw (both turn with it).
    roll_dot_hip_m: f64,
    /// The sole frame at q = 0, inverted: `target · home⁻¹` is the product of the joint motions.
    home_inverse: Isometry3<f64>,
    /// Unit vector across the hip pitch and roll axes at q = 0, whose turn about the pitch axis
    /// gives the hip pitch.
    pitch_probe: Vector3<f64>,
}

impl LegIk {
    /// Checks the leg layout and precomputes the hip and ankle centres.
    pub fn new(chain: Chain<6>) -> Result<LegIk, LegShapeError> {
        let s = &chain.screws;
        for (i, k) in [(2, 3), (2, 4)] {
            let a = angle_between(&s[i].axis, &s[k].axis);
            if a > MAX_AXIS_SKEW_RAD {
                return Err(LegShapeError::PitchAxesNotParallel(a));
            }
        }
        for (i, k) in [(0, 1), (1, 2), (4, 5)] {
            if angle_between(&s[i].axis, &s[k].axis) < 0.2 {
                return Err(LegShapeError::AxesParallel(i, k));
            }
        }
        let (hip_center, hip_gap) = line_meeting(&s[1].point, &s[1].axis, &s[2].point, &s[2].axis);
        if hip_gap > MAX_AXIS_GAP_M {
            return Err(LegShapeError::AxesDoNotMeet(1, 2, hip_gap));
        }
        let (ankle_center, ankle_gap) =
            line_meeting(&s[4].point, &s[4].axis, &s[5].point, &s[5].axis);
        if ankle_gap > MAX_AXIS_GAP_M {
            return Err(LegShapeError::AxesDoNotMeet(4, 5, ankle_gap));
        }
        let to_hip = hip_center - s[0].point;
        let yaw_offset = (to_hip - s[0].axis * s[0].axis.dot(&to_hip)).norm();
        let offset_yaw = yaw_offset >= 1e-9;
        let reach_m = knee_reach(&s[3], &hip_center, &ankle_center, yaw_offset);
        let n0 = s[2].axis;
        let pitch_invariants = [
            n0.dot(&s[1].axis),
            n0.dot(&s[5].axis),
            n0.dot(&(ankle_center - hip_center)),
        ];
        let a = s[0].axis;
        let split = |v: Vector3<f64>| {
            let along = a * a.dot(&v);
            [along, v - along, a.cross(&v)]
        };
        let (roll, hip) = (s[1].axis, hip_center - s[0].point);
        let yawed = [
            split(roll),
            split(hip),
            split(hip.cross(&roll)),
            split(s[2].axis.cross(&roll)),
        ];
        Ok(LegIk {
            chain,
            hip_center,
            ankle_center,
            offset_yaw,
            reach_m,
            pitch_invariants,
            yawed,
            roll_dot_hip_m: roll.dot(&hip),
            home_inverse: chain.home.inverse(),
            pitch_probe: s[2].axis.cross(&s[1].axis).normalize(),
        })
    }

    /// The exact chain (for forward kinematics).
    pub fn chain(&self) -> &Chain<6> {
        &self.chain
    }

    /// Sole pose in the base frame for joint angles `q_rad`.
    pub fn forward(&self, q_rad: &[f64; 6]) -> Isometry3<f64> {
        self.chain.forward(q_rad)
    }

    /// Joint angles that put the sole frame at `target` (base frame); among equivalent solutions
    /// the one nearest the middle of the joint ranges.
    pub fn solve(&self, target: &Isometry3<f64>) -> IkSolution<6> {
        let mid = self.chain.screws.map(|s| s.mid_rad());
        self.solve_inner(target, &mid, true)
    }

    /// Like [`LegIk::solve`], choosing among equivalent solutions (knee bent either way, hip
    /// flipped) the one nearest `reference` (e.g. the previous goals, for continuity).
    pub fn solve_near(&self, target: &Isometry3<f64>, reference: &[f64; 6]) -> IkSolution<6> {
        self.solve_inner(target, reference, false)
    }

    fn solve_inner(
        &self,
        target: &Isometry3<f64>,
        reference: &[f64; 6],
        exhaustive: bool,
    ) -> IkSolution<6> {
        let finite = target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return IkSolution::unreachable(self.chain.clamp(&[0.0; 6]));
        }
        let goal = PoseGoal {
            target,
            orientation_weight_m: 1.0,
        };
        let s = &self.chain.screws;
        // Near previous goals (a running motion) the answer is one or two Newton steps away.
        let tracked = (!exhaustive).then(|| {
            let refined = refine(
                &self.chain,
                *reference,
                REFINE_TOLERANCE,
                TRACKING_STEPS,
                &goal,
            );
            from_residual(refined.q, &refined.residual)
        });
        if let Some(sol) = tracked.filter(|sol| sol.reachable) {
            return sol;
        }
        // g = e1·…·e6 with g = target · home⁻¹ (product-of-exponentials form).
        let g = target * self.home_inverse;
        let ankle_target = g.transform_point(&Point3::from(self.ankle_center)).coords;
        if let Some(sol) = tracked {
            // A target the knee cannot span is out of reach on every branch: the closest point
            // near the previous goals is the answer, without a closed-form search.
            let d = (ankle_target - self.hip_center).norm();
            if d < self.reach_m.0 || d > self.reach_m.1 {
                return sol;
            }
        }
        let mut best = tracked;
        // Start 0 is the foot's yaw. A start can lead to a wrong root or branch, so a stand-alone
        // solve (no previous goals to stay near) goes on to the reference's yaw, zero and eight
        // yaws spread over the range until one reaches the target.
        let foot_yaw = rotation_onto(
            &s[0].axis,
            &(self.chain.home.rotation * Vector3::x()),
            &(target.rotation * Vector3::x()),
        );
        let (lower, span) = (s[0].lower_rad, s[0].upper_rad - s[0].lower_rad);
        let start = |i: usize| match i {
            0 => foot_yaw,
            1 => reference[0],
            2 => 0.0,
            _ => lower + span * ((i - 3) as f64 + 0.5) / 8.0,
        };
        let (starts, steps) = if exhaustive {
            (11, NEWTON_STEPS)
        } else {
            (1, 2 * TRACKING_STEPS)
        };
        // An exact seed (the bundled robots' legs) needs only its tip checked.
        let polish = |seed: [f64; 6]| {
            let q = self.chain.clamp(&seed);
            let r = goal.residual(&self.chain.forward(&q));
            if norm_sq(&r) < REFINE_TOLERANCE * REFINE_TOLERANCE {
                from_residual(q, &r)
            } else {
                let refined = refine(&self.chain, q, REFINE_TOLERANCE, steps, &goal);
                from_residual(refined.q, &refined.residual)
            }
        };
        let mut keep_best = |sol: IkSolution<6>| {
            if best.is_none_or(|b| {
                sol.position_error_m + sol.orientation_error_rad
                    < b.position_error_m + b.orientation_error_rad
            }) {
                best = Some(sol);
            }
        };
        for i in 0..starts {
            let initial_yaw = s[0].clamp(start(i));
            let yaw = if self.offset_yaw {
                self.planar_yaw(&g, &ankle_target, initial_yaw, exhaustive)
            } else {
                initial_yaw
            };
            let sol = polish(self.closed_form(&g, &ankle_target, yaw, reference));
            if sol.reachable {
                return sol;
            }
            keep_best(sol);
        }
        // The starts above all lead to the pitch-plane root nearest them. Near hip roll ±90°
        // (the hip pitch axis lined up with the yaw axis) the condition is nearly flat, has
        // other roots (one may put the ankle beyond its limits) and the pitch axis's side is
        // ill-determined: a stand-alone solve that reached nothing tries every root of either
        // side's condition.
        if exhaustive && self.offset_yaw {
            let plane = self.pitch_plane(&g, &ankle_target);
            let (lower, upper) = (s[0].lower_rad, s[0].upper_rad);
            let edge =
                |i: usize| lower + (upper - lower) * i as f64 / PLANAR_YAW_SCAN_PIECES as f64;
            for (side, i) in [1.0, -1.0]
                .into_iter()
                .flat_map(|side| (0..PLANAR_YAW_SCAN_PIECES).map(move |i| (side, i)))
            {
                let f = |y: f64| plane.residual_on_side_m(y, Some(side));
                let Some(yaw) = bracketed_root(&f, edge(i), edge(i + 1)) else {
                    continue;
                };
                let sol = polish(self.closed_form(&g, &ankle_target, yaw, reference));
                if sol.reachable {
                    return sol;
                }
                keep_best(sol);
            }
        }
        best.unwrap_or_else(|| IkSolution::unreachable(self.chain.clamp(reference)))
    }

    /// Closed-form solution for the ideal geometry, `g = target · home⁻¹` (e1·…·e6 in
    /// product-of-exponentials form) with the ankle centre's target `ankle_target`. An offset
    /// hip-yaw axis takes `yaw` as its angle (the pitch-plane yaw, [`LegIk::planar_yaw`], exact
    /// for parallel pitch axes); a yaw through the hip centre comes out of the hip's own
    /// solution, `yaw` only picking the turn.
    fn closed_form(
        &self,
        g: &Isometry3<f64>,
        ankle_target: &Vector3<f64>,
        yaw: f64,
        reference: &[f64; 6],
    ) -> [f64; 6] {
        let yaw_motion = self.chain.screws[0].motion(yaw);
        let hip = yaw_motion
            .transform_point(&Point3::from(self.hip_center))
            .coords;
        let known_yaw = self.offset_yaw.then_some(yaw_motion.rotation);
        self.solve_given_yaw(g, yaw, known_yaw, &hip, ankle_target, reference)
    }

    /// The pitch-plane condition of the target `g`, `ankle_target` ([`LegIk::closed_form`]).
    fn pitch_plane(&self, g: &Isometry3<f64>, ankle_target: &Vector3<f64>) -> PitchPlane {
        let s = &self.chain.screws;
        PitchPlane::new(
            self,
            &(g.rotation * s[5].axis),
            &(ankle_target - s[0].point),
        )
    }

    /// The hip yaw from the pitch-plane condition, by secant steps from `initial_yaw`, and with
    /// `search_range` (a stand-alone solve) by a bracketed search over the joint range where
    /// the secant fails or settles beyond the range (a step costs one `sin_cos` and a few dozen
    /// flops, a closed-form pass about twenty transcendental calls). A solve near previous goals
    /// keeps the secant's answer, which stays near them: the bracketed root can lie across the
    /// range, and the motions were tuned with the secant alone. The pitch axis n keeps its
    /// q = 0 angles to the hip roll axis (moved by the yaw only) and to the ankle roll axis
    /// (fixed by the target), which gives n for a yaw; and n · (A − H) keeps its q = 0 value,
    /// with H moved by the yaw only: one scalar equation.
    /// Exact for exactly parallel pitch axes; otherwise the Newton polish that follows settles
    /// the rest. A failed secant gives `initial_yaw` (diverged) or its last step.
    fn planar_yaw(
        &self,
        g: &Isometry3<f64>,
        ankle_target: &Vector3<f64>,
        initial_yaw: f64,
        search_range: bool,
    ) -> f64 {
        let s = &self.chain.screws;
        let plane = self.pitch_plane(g, ankle_target);
        let f = |yaw: f64| plane.residual_m(yaw);
        // The secant starts at the perpendicular yaw nearest the start, which it then settles
        // in a step or two. Should it leave the joint range or find a root beyond it (started
        // on a flat stretch of f), a bracketed search over the range finds the root there: f
        // mostly changes sign once over it.
        let (lower, upper) = (s[0].lower_rad, s[0].upper_rad);
        let start = plane.perpendicular_yaw(initial_yaw, lower, upper);
        let secant = secant_root(&f, start);
        match secant {
            Ok(yaw) if !search_range || (lower..=upper).contains(&yaw) => yaw,
            Err(last) if !search_range => last,
            _ => bracketed_root(&f, lower, upper)
                .or(secant.ok())
                .unwrap_or(start),
        }
    }

    /// Knee, ankle, then hip, with the hip centre at `hip` (base frame, m). With `known_yaw`
    /// (the rotation of hip yaw `yaw`) the hip yaw is taken as given, else it comes out of the
    /// hip's two-axis solution (`yaw` then only picks the turn). Every branch (knee bent either
    /// way, both ankle and hip solutions) is tried; the one within limits nearest `reference`
    /// is returned.
    fn solve_given_yaw(
        &self,
        g: &Isometry3<f64>,
        yaw: f64,
        known_yaw: Option<UnitQuaternion<f64>>,
        hip: &Vector3<f64>,
        ankle_target: &Vector3<f64>,
        reference: &[f64; 6],
    ) -> [f64; 6] {
        let s = &self.chain.screws;
        let (h, a) = (self.hip_center, self.ankle_center);
        // Knee: |e4·A − H| = |A_target − e1·H|.
        let reach = (ankle_target - hip).norm();
        let knee = rotation_for_distance(&s[3].axis, &s[3].point, &a, &h, reach);
        // Every knee × ankle branch is tried, and within each the hip's solutions (two, about π
        // apart in yaw, or the one for a known yaw). Cheapest within limits, then nearest the
        // reference.
        let rot = |i: usize, angle: f64| s[i].rotation(angle);
        let x = g.inverse_transform_point(&Point3::from(*hip)).coords - a;
        let probe = self.pitch_probe;
        let cost = |q: &[f64; 6]| {
            1e3 * self.chain.violation(q)
                + q.iter()
                    .zip(reference)
                    .skip(1)
                    .map(|(v, r)| (v - r).abs())
                    .sum::<f64>()
                + (q[0] - yaw).abs()
        };
        // A known yaw's hip roll axis, turned by it (for the hip pitch below).
        let yawed_roll_axis = known_yaw.map(|yaw_rot| yaw_rot * s[1].axis);
        let mut best = [0.0; 6];
        let mut best_cost = f64::INFINITY;
        let knees = [knee.plus_rad, knee.minus_rad].map(|k| wrap_near(k, reference[3]));
        for knee_angle in candidates(knees, |k| s[3].violation(*k)) {
            // Ankle: e5·e6·(g⁻¹·e1·H) = e4⁻¹·H, both axes through A.
            let knee_rot = rot(3, knee_angle);
            let y = s[3].point + knee_rot.inverse_transform_vector(&(h - s[3].point)) - a;
            let ankle = two_axis_rotation(&s[4].axis, &s[5].axis, &x, &y);
            let ankles = ankle
                .solutions
                .map(|(p, r)| (wrap_near(p, reference[4]), wrap_near(r, reference[5])));
            for (ap, ar) in candidates(ankles, |(p, r)| s[4].violation(*p) + s[5].violation(*r)) {
                // Hip: R1·R2·R3 = R(g · (e4·e5·e6)⁻¹); R3 fixes its own axis.
                let hip_rot = g.rotation * (knee_rot * rot(4, ap) * rot(5, ar)).inverse();
                let pitch_axis = hip_rot * s[2].axis;
                let hips = match known_yaw {
                    // R2·R3 = R1⁻¹·R: one roll turns the pitch axis into place.
                    Some(yaw_rot) => {
                        let roll = rotation_onto(
                            &s[1].axis,
                            &s[2].axis,
                            &yaw_rot.inverse_transform_vector(&pitch_axis),
                        );
                        [(yaw, wrap_near(roll, reference[1])); 2]
                    }
                    None => two_axis_rotation(&s[0].axis, &s[1].axis, &s[2].axis, &pitch_axis)
                        .solutions
                        .map(|(y, r)| (wrap_near(y, yaw), wrap_near(r, reference[1]))),
                };
                for (hy, hr) in candidates(hips, |(y, r)| s[0].violation(*y) + s[1].violation(*r)) {
                    let pitch = match yawed_roll_axis {
                        // R2 fixes its own axis, so R3 turns (R1·R2·R3)⁻¹·R1·(roll axis)
                        // back onto it.
                        Some(roll_axis) => rotation_onto(
                            &s[2].axis,
                            &hip_rot.inverse_transform_vector(&roll_axis),
                            &s[1].axis,
                        ),
                        None => {
                            let rest = (rot(0, hy) * rot(1, hr)).inverse() * hip_rot;
                            rotation_onto(&s[2].axis, &probe, &(rest * probe))
                        }
                    };
                    let hp = wrap_near(pitch, reference[2]);
                    let q = [hy, hr, hp, knee_angle, ap, ar];
                    let c = cost(&q);
                    if c < best_cost {
                        best_cost = c;
                        best = q;
                    }
                }
            }
        }
        best
    }
}

/// The pitch-plane condition of one target ([`LegIk::planar_yaw`]) with its yaw dependence made
/// explicit: every scalar it is built from is `k₀ + k₁ cos ψ + k₂ sin ψ` in the hip yaw ψ, so an
/// evaluation costs one `sin_cos` and a few dozen flops. u is the yawed hip roll axis, w the
/// ankle roll axis (fixed by the target), d = A − H the ankle centre's target seen from the
/// yawed hip centre.
struct PitchPlane {
    /// u · w.
    roll_dot_ankle: [f64; 3],
    /// u · d, m.
    roll_along_m: [f64; 3],
    /// w · d, m.
    ankle_along_m: [f64; 3],
    /// (u × w) · d, m.
    normal_along_m: [f64; 3],
    /// (pitch axis × u) · w: its sign keeps the pitch axis on its q = 0 side of u and w.
    side: [f64; 3],
    /// The leg's q = 0 invariants: pitch axis · u, pitch axis · w, pitch axis · d (m).
    invariants: [f64; 3],
}

impl PitchPlane {
    /// The coefficients for ankle roll axis `w` and ankle centre target `ankle` (seen from the
    /// point on the yaw axis that the hip centre is split about), both in the base frame.
    fn new(leg: &LegIk, w: &Vector3<f64>, ankle: &Vector3<f64>) -> PitchPlane {
        let [roll, hip, hip_cross_roll, pitch_cross_roll] = &leg.yawed;
        let dots = |v: &[Vector3<f64>; 3], x: &Vector3<f64>| v.map(|part| part.dot(x));
        let mut roll_along_m = dots(roll, ankle);
        roll_along_m[0] -= leg.roll_dot_hip_m;
        let hip_along_w = dots(hip, w);
        // u · (w × d) with w × d = w × A − w × R h, and u · (w × R h) = w · R (h × u).
        let roll_along_normal = dots(roll, &w.cross(ankle));
        let offset_along_w = dots(hip_cross_roll, w);
        PitchPlane {
            roll_dot_ankle: dots(roll, w),
            roll_along_m,
            ankle_along_m: [
                w.dot(ankle) - hip_along_w[0],
                -hip_along_w[1],
                -hip_along_w[2],
            ],
            normal_along_m: [0, 1, 2].map(|i| roll_along_normal[i] - offset_along_w[i]),
            side: dots(pitch_cross_roll, w),
            invariants: leg.pitch_invariants,
        }
    }

    /// The yaw within `[lower, upper]` nearest `near` at which the pitch axis, taken
    /// perpendicular to u and w (n ∥ u × w), passes through both centres: (u × w) · d =
    /// k₀ + k₁ cos ψ + k₂ sin ψ = 0, two roots in closed form. That is the pitch-plane yaw of
    /// a leg whose roll axes are perpendicular to the pitch axes and whose centres share a pitch
    /// plane, and close to it for the bundled legs (Wolfgang's left hip and ankle centres lie
    /// 1.5 mm apart along the pitch axis). `near` when neither root lies in the range.
    fn perpendicular_yaw(&self, near: f64, lower: f64, upper: f64) -> f64 {
        let [k0, k1, k2] = self.normal_along_m;
        let amplitude = (k1 * k1 + k2 * k2).sqrt();
        // Also catches a NaN amplitude.
        if amplitude.partial_cmp(&k0.abs()) != Some(core::cmp::Ordering::Greater) {
            return near;
        }
        // k₁ cos ψ + k₂ sin ψ = amplitude · cos(ψ − phase).
        let phase = k2.atan2(k1);
        let spread = (-k0 / amplitude).acos();
        let middle = 0.5 * (lower + upper);
        [phase + spread, phase - spread]
            .map(|root| wrap_near(root, middle))
            .into_iter()
            .filter(|root| (lower..=upper).contains(root))
            .min_by(|a, b| (a - near).abs().total_cmp(&(b - near).abs()))
            .unwrap_or(near)
    }

    /// How far the pitch axis that yaw `yaw_rad` implies misses the q = 0 offset between hip and
    /// ankle centres along it, m (zero at the pitch-plane yaw). The pitch axis n = α u + β w +
    /// γ (u × w) keeps its q = 0 angles to u and w (|n| = 1), and its q = 0 side of them.
    fn residual_m(&self, yaw_rad: f64) -> f64 {
        self.residual_on_side_m(yaw_rad, None)
    }

    /// [`PitchPlane::residual_m`] with the pitch axis on the side of u and w whose sign
    /// `side` gives (the sign of γ) instead of its q = 0 side. Near hip roll ±90°, where the
    /// pitch axis lines up with the yaw axis, that side is ill-determined and the target's
    /// pitch-plane yaw may be a root of the other side's condition only.
    fn residual_on_side_m(&self, yaw_rad: f64, side: Option<f64>) -> f64 {
        let (sin, cos) = yaw_rad.sin_cos();
        let at = |k: &[f64; 3]| k[0] + k[1] * cos + k[2] * sin;
        let [k_roll, k_ankle, offset_m] = self.invariants;
        let uw = at(&self.roll_dot_ankle);
        let den = 1.0 - uw * uw;
        let alpha = (k_roll - uw * k_ankle) / den;
        let beta = (k_ankle - uw * k_roll) / den;
        let gamma =
            ((1.0 - alpha * alpha - beta * beta - 2.0 * alpha * beta * uw).max(0.0) / den).sqrt();
        alpha * at(&self.roll_along_m)
            + beta * at(&self.ankle_along_m)
            + gamma.copysign(side.unwrap_or_else(|| at(&self.side))) * at(&self.normal_along_m)
            - offset_m
    }
}

/// A root of `f` by secant steps from `start`, or an error holding `start` if a step is
/// undefined or moves more than [`MAX_PLANAR_YAW_SHIFT_RAD`] from it, or the last iterate if
/// the steps run out first.
fn secant_root(f: &impl Fn(f64) -> f64, start: f64) -> Result<f64, f64> {
    let (mut y0, mut y1) = (start, start + 1e-3);
    let (mut f0, mut f1) = (f(y0), f(y1));
    for _ in 0..PLANAR_YAW_STEPS {
        let y2 = y1 - f1 * (y1 - y0) / (f1 - f0);
        if !y2.is_finite() || (y2 - start).abs() > MAX_PLANAR_YAW_SHIFT_RAD {
            return Err(start);
        }
        // Superlinear: the step just taken bounds the error of the previous iterate, so the
        // new one is far closer still.
        if (y2 - y1).abs() < PLANAR_YAW_SETTLED_RAD {
            return Ok(y2);
        }
        (y0, f0, y1) = (y1, f1, y2);
        f1 = f(y1);
    }
    Err(y1)
}

/// A root of `f` in `[lower, upper]` by the Illinois variant of regula falsi (superlinear, and
/// never leaves the bracket): `None` if `f` has the same sign at both ends, the steps run out,
/// or the bracket closes on a jump of `f` rather than a root.
fn bracketed_root(f: &impl Fn(f64) -> f64, lower: f64, upper: f64) -> Option<f64> {
    let (mut a, mut fa, mut b, mut fb) = (lower, f(lower), upper, f(upper));
    let ends = fa * fb;
    if ends.is_nan() || ends >= 0.0 {
        return None;
    }
    // Which end the last step replaced: a second step on the same side halves the other end's
    // value, so that end moves too.
    let mut last_replaced_b = None;
    let mut x_prev = f64::NAN;
    for _ in 0..BRACKETED_YAW_STEPS {
        let x = (a * fb - b * fa) / (fb - fa);
        let fx = f(x);
        if !fx.is_finite() {
            return None;
        }
        if (x - x_prev).abs() < PLANAR_YAW_SETTLED_RAD || fx == 0.0 {
            return (fx.abs() < PLANAR_YAW_ROOT_RESIDUAL_M).then_some(x);
        }
        if fx * fb > 0.0 {
            (b, fb) = (x, fx);
            if last_replaced_b == Some(true) {
                fa *= 0.5;
            }
            last_replaced_b = Some(true);
        } else {
            (a, fa) = (x, fx);
            if last_replaced_b == Some(false) {
                fb *= 0.5;
            }
            last_replaced_b = Some(false);
        }
        x_prev = x;
    }
    None
}

/// The smallest and largest hip-to-ankle distance over the knee's range, widened by `slack`.
fn knee_reach(
    knee: &super::chain::Screw,
    hip: &Vector3<f64>,
    ankle: &Vector3<f64>,
    slack: f64,
) -> (f64, f64) {
    let distance =
        |q: f64| (knee.motion(q).transform_point(&Point3::from(*ankle)).coords - hip).norm();
    // |e(q)·A − H| is extremal where A's arm about the knee points at or away from H, or at a limit.
    let folded = rotation_for_distance(&knee.axis, &knee.point, ankle, hip, 0.0).plus_rad;
    let candidates = [
        knee.lower_rad,
        knee.upper_rad,
        folded,
        folded + core::f64::consts::PI,
        folded - core::f64::consts::PI,
    ];
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for q in candidates
        .into_iter()
        .filter(|q| (knee.lower_rad..=knee.upper_rad).contains(q))
    {
        lo = lo.min(distance(q));
        hi = hi.max(distance(q));
    }
    (lo - slack - 1e-6, hi + slack + 1e-6)
}

/// The candidates to try: those within limits only, unless neither is (prunes the branch
/// search). Equal candidates (a solution without a second branch) are tried once.
fn candidates<T: Copy + PartialEq>(
    candidates: [T; 2],
    violation: impl Fn(&T) -> f64,
) -> impl Iterator<Item = T> {
    let [a, b] = candidates;
    let (va, vb) = (violation(&a), violation(&b));
    let keep_a = va == 0.0 || vb > 0.0;
    let keep_b = (vb == 0.0 || va > 0.0) && b != a;
    [a, b]
        .into_iter()
        .zip([keep_a, keep_b])
        .filter(|(_, k)| *k)
        .map(|(c, _)| c)
}

/// `angle` shifted by whole turns to lie within π of `center`. The turns are rounded by adding
/// and taking away 1.5 · 2⁵² (exact below 2⁵¹ turns): baseline x86-64 has no rounding
/// instruction, and `f64::round` is a library call there (this runs a dozen times per solve).
pub(crate) fn wrap_near(angle: f64, center: f64) -> f64 {
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let tau = core::f64::consts::TAU;
    let turns = (angle - center) / tau;
    angle - ((turns + ROUNDER) - ROUNDER) * tau
}

/// An IK result from the refinement's final residual (no extra forward kinematics).
fn from_residual(q_rad: [f64; 6], r: &[f64; 6]) -> IkSolution<6> {
    let position_error_m = Vector3::new(r[0], r[1], r[2]).norm();
    let orientation_error_rad = Vector3::new(r[3], r[4], r[5]).norm();
    IkSolution {
        q_rad,
        position_error_m,
        orientation_error_rad,
        reachable: position_error_m <= REACH_TOLERANCE && orientation_error_rad <= REACH_TOLERANCE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use super::super::chain::Screw;

    #[test]
    fn wrap_near_shifts_by_whole_turns_to_within_half_a_turn() {
        let tau = core::f64::consts::TAU;
        for center in [-7.0, -3.1, 0.0, 0.4, 2.9, 40.0] {
            for turns in [-1000.0, -3.0, -1.0, 0.0, 1.0, 2.0, 1e6] {
                for offset in [-3.1, -1.0, 0.0, 0.5, 3.1] {
                    let angle = center + offset + turns * tau;
                    let wrapped = wrap_near(angle, center);
                    let moved_turns = (angle - wrapped) / tau;
                    assert!((wrapped - center - offset).abs() < 1e-8 * (1.0 + turns.abs()));
                    assert!((moved_turns - moved_turns.round()).abs() < 1e-9);
                }
            }
        }
        assert!(wrap_near(f64::NAN, 0.0).is_nan());
    }

    /// A leg shaped like Wolfgang's (hip yaw axis 23 mm behind the hip centre), its ankle pitch
    /// axis turned by `ankle_skew_rad` about the forward axis (no longer parallel to the hip
    /// pitch and knee).
    fn offset_yaw_leg(ankle_skew_rad: f64) -> LegIk {
        let joint = |axis: Vector3<f64>, point: [f64; 3], lower_rad: f64, upper_rad: f64| Screw {
            axis: axis.normalize(),
            point: Vector3::from(point),
            lower_rad,
            upper_rad,
        };
        let ankle_pitch = Vector3::new(0.0, ankle_skew_rad.cos(), ankle_skew_rad.sin());
        let chain = Chain {
            screws: [
                joint(Vector3::z(), [-0.023, 0.05, 0.0], -0.8, 0.8),
                joint(Vector3::x(), [0.0, 0.05, -0.04], -0.5, 0.5),
                joint(Vector3::y(), [0.0, 0.05, -0.04], -1.2, 0.6),
                joint(Vector3::y(), [0.0, 0.05, -0.21], 0.0, 2.2),
                joint(ankle_pitch, [0.0, 0.05, -0.38], -1.0, 1.0),
                joint(Vector3::x(), [0.0, 0.05, -0.38], -0.6, 0.6),
            ],
            home: Isometry3::translation(0.01, 0.05, -0.43),
        };
        LegIk::new(chain).expect("a leg this solver handles")
    }

    /// Worst position and orientation error of stand-alone solves of 200 poses from joint
    /// angles in the middle 60 % of the ranges, and how many were flagged unreachable.
    fn round_trip_errors(leg: &LegIk) -> (f64, f64, usize) {
        let mut seed = 5_u64;
        let mut unit = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1_u64 << 53) as f64
        };
        let (mut position_m, mut orientation_rad, mut unreachable) = (0.0_f64, 0.0_f64, 0);
        for _ in 0..200 {
            let q = leg
                .chain()
                .screws
                .map(|s| s.lower_rad + (0.2 + 0.6 * unit()) * (s.upper_rad - s.lower_rad));
            let target = leg.forward(&q);
            let sol = leg.solve(&target);
            let reached = leg.forward(&sol.q_rad);
            position_m =
                position_m.max((reached.translation.vector - target.translation.vector).norm());
            orientation_rad =
                orientation_rad.max((target.rotation * reached.rotation.inverse()).angle());
            unreachable += usize::from(!sol.reachable);
        }
        (position_m, orientation_rad, unreachable)
    }

    #[test]
    fn an_offset_hip_yaw_is_solved_with_parallel_and_slightly_skewed_pitch_axes() {
        // Parallel: the pitch-plane yaw and the closed form are exact. Skewed by 0.01 rad (half
        // of what a model may have): the Newton polish removes the seed's error.
        for skew_rad in [0.0, 0.01] {
            let (position_m, orientation_rad, unreachable) =
                round_trip_errors(&offset_yaw_leg(skew_rad));
            assert_eq!(unreachable, 0, "skew {skew_rad}");
            assert!(position_m < 1e-7, "skew {skew_rad}: {position_m} m");
            assert!(
                orientation_rad < 1e-7,
                "skew {skew_rad}: {orientation_rad} rad"
            );
        }
    }

    /// Like the pitch-plane condition of many targets: flat far from its root, steep near it.
    fn sigmoid(x: f64) -> f64 {
        (20.0 * (x - 0.3)).tanh()
    }

    #[test]
    fn the_secant_settles_near_a_root_and_gives_up_on_a_flat_stretch() {
        let near = secant_root(&sigmoid, 0.32).expect("converges from near the root");
        assert!((near - 0.3).abs() < 1e-9, "root {near}");
        assert_eq!(secant_root(&sigmoid, -1.4), Err(-1.4));
    }

    #[test]
    fn the_bracketed_search_finds_the_root_the_secant_misses() {
        let root = bracketed_root(&sigmoid, -1.571, 1.571).expect("sign change in range");
        assert!((root - 0.3).abs() < 1e-9, "root {root}");
        let shifted = |x: f64| sigmoid(x) + 0.5;
        let root = bracketed_root(&shifted, -1.571, 1.571).expect("sign change in range");
        assert!(shifted(root).abs() < 1e-8, "residual {}", shifted(root));
    }

    #[test]
    fn the_bracketed_search_rejects_no_sign_change_and_a_jump() {
        assert_eq!(bracketed_root(&|x: f64| x * x + 0.1, -1.0, 1.0), None);
        let jump = |x: f64| if x < 0.3 { -1.0 } else { 1.0 };
        assert_eq!(bracketed_root(&jump, -1.571, 1.571), None);
        assert_eq!(bracketed_root(&|_: f64| f64::NAN, -1.0, 1.0), None);
    }
}
