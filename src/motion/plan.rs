//! A motion plan: four end-effector pose splines, two head splines and a phase table.
//!
//! Frames (as in bitbots_dynup): the trunk spline is the right sole in the base frame (the
//! stabilizer corrects it), the left-foot spline is the left sole in the right-sole frame, and
//! each hand spline is the hand's position relative to its shoulder centre plus its orientation
//! (roll, pitch, yaw) in the base frame. Units: m, rad, s from the motion's start.
//!
//! RT contract: fixed-size and `Copy`; building and sampling allocate nothing and never panic.
//! Building fails with a `Copy` [`SplineError`] (e.g. too many knots).

use nalgebra::{Isometry3, Translation3, Vector3};

use crate::joints::{JointArray, Role};
use crate::kinematics::Kinematics;

use crate::pose::Pose6;
use crate::spline::{Knot, PoseSpline, Spline, SplineError};

/// Most phases in one plan (side = 3 roll phases + 5 back phases + rise).
pub const MAX_PHASES: usize = 12;

/// One phase of a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// Short name (e.g. `"hands_side"`).
    pub name: &'static str,
    /// End time of the phase, s from the motion start.
    pub end_s: f64,
    /// Whether the trunk stabilizer acts during this phase.
    pub stabilized: bool,
}

/// The robot's pose when a motion starts, in the plan's frames (see the module header).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartPose {
    /// Right sole in the base frame.
    pub r_sole: Pose6,
    /// Left sole in the right-sole frame.
    pub l_sole_in_r: Pose6,
    /// Left hand relative to the left shoulder centre.
    pub l_hand: Pose6,
    /// Right hand relative to the right shoulder centre.
    pub r_hand: Pose6,
    /// Head pan and tilt, rad.
    pub head_rad: [f64; 2],
}

impl StartPose {
    /// The pose of a robot with joint angles `q` (forward kinematics), in the plan's frames.
    pub fn from_joints(k: &Kinematics, q: &JointArray<f64>) -> StartPose {
        let f = k.frames(q);
        let rel = |hand: &Isometry3<f64>, shoulder: nalgebra::Vector3<f64>| {
            Pose6::from_isometry(&Isometry3::from_parts(
                Translation3::from(hand.translation.vector - shoulder),
                hand.rotation,
            ))
        };
        StartPose {
            r_sole: Pose6::from_isometry(&f.right_sole),
            l_sole_in_r: Pose6::from_isometry(&(f.right_sole.inverse() * f.left_sole)),
            l_hand: rel(&f.left_hand, k.left_arm.shoulder_center()),
            r_hand: rel(&f.right_hand, k.right_arm.shoulder_center()),
            head_rad: [q[Role::HeadPan], q[Role::HeadTilt]],
        }
    }
}

/// Goals of every end-effector at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// Right sole in the base frame.
    pub r_sole: Isometry3<f64>,
    /// Left sole in the right-sole frame.
    pub l_sole_in_r: Isometry3<f64>,
    /// Left hand relative to the left shoulder centre (orientation in the base frame).
    pub l_hand: Isometry3<f64>,
    /// Right hand relative to the right shoulder centre.
    pub r_hand: Isometry3<f64>,
    /// Head pan and tilt goals, rad.
    pub head_rad: [f64; 2],
    /// Index of the current phase.
    pub phase: usize,
    /// Whether the current phase is stabilized.
    pub stabilized: bool,
}

/// A complete, time-parametrized motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionPlan {
    r_sole: PoseSpline,
    l_sole_in_r: PoseSpline,
    l_hand: PoseSpline,
    r_hand: PoseSpline,
    head: [Spline; 2],
    phases: [Phase; MAX_PHASES],
    phase_count: usize,
}

impl MotionPlan {
    /// Total duration, s.
    pub fn duration_s(&self) -> f64 {
        self.phases().last().map_or(0.0, |p| p.end_s)
    }

    /// The phase table.
    pub fn phases(&self) -> &[Phase] {
        self.phases.get(..self.phase_count).unwrap_or(&[])
    }

    /// Goals at `t_s` (clamped to the plan).
    pub fn sample(&self, t_s: f64) -> Targets {
        let phase = self
            .phases()
            .iter()
            .position(|p| t_s < p.end_s)
            .unwrap_or(self.phase_count.saturating_sub(1));
        let iso = |s: &PoseSpline| Pose6::from_array(s.position(t_s)).to_isometry();
        Targets {
            r_sole: iso(&self.r_sole),
            l_sole_in_r: iso(&self.l_sole_in_r),
            l_hand: iso(&self.l_hand),
            r_hand: iso(&self.r_hand),
            head_rad: [self.head[0].sample(t_s).pos, self.head[1].sample(t_s).pos],
            phase,
            stabilized: self.phases().get(phase).is_some_and(|p| p.stabilized),
        }
    }

    /// The end-effector splines (right sole, left sole in right, left hand, right hand), for plots.
    pub fn splines(&self) -> [&PoseSpline; 4] {
        [&self.r_sole, &self.l_sole_in_r, &self.l_hand, &self.r_hand]
    }
}

/// Keyframes of one phase: `None` leaves an end-effector's spline without a knot at this phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Keyframe {
    /// Right sole in the base frame.
    pub r_sole: Option<Pose6>,
    /// Left sole in the right-sole frame.
    pub l_sole_in_r: Option<Pose6>,
    /// Left hand relative to its shoulder.
    pub l_hand: Option<Pose6>,
    /// Right hand relative to its shoulder.
    pub r_hand: Option<Pose6>,
    /// How far the hands' paths bend from the straight line towards the arc about the shoulder
    /// (0: straight, 1: on the sphere through the two ends; see [`PlanBuilder::phase`]).
    pub hands_arc: f64,
    /// The left hand's velocity at the keyframe, per axis of its pose (m/s, rad/s); the right
    /// hand's is its mirror image. `None`: both hands are at rest there.
    pub hands_velocity: Option<[f64; 6]>,
}

impl Keyframe {
    /// Both feet: right sole in base, left sole in right sole.
    pub fn feet(mut self, r_sole: Pose6, l_sole_in_r: Pose6) -> Self {
        self.r_sole = Some(r_sole);
        self.l_sole_in_r = Some(l_sole_in_r);
        self
    }

    /// Both hands: `left` as given, the right hand its mirror image (y, roll, yaw negated).
    pub fn hands(mut self, left: Pose6) -> Self {
        self.l_hand = Some(left);
        self.r_hand = Some(mirror(left));
        self
    }

    /// The hands' paths bent towards the arc about the shoulder by `arc` (0–1).
    pub fn on_arc(mut self, arc: f64) -> Self {
        self.hands_arc = arc;
        self
    }

    /// The hands pass through this keyframe at `left_per_s` (the left hand's pose rate, m/s
    /// and rad/s per axis; the right hand's is mirrored) instead of stopping there.
    pub fn passing_at(mut self, left_per_s: [f64; 6]) -> Self {
        self.hands_velocity = Some(left_per_s);
        self
    }

    /// Each hand separately.
    pub fn hands_each(mut self, left: Pose6, right: Pose6) -> Self {
        self.l_hand = Some(left);
        self.r_hand = Some(right);
        self
    }
}

/// The mirror image of a left-side pose on the right side.
pub fn mirror(p: Pose6) -> Pose6 {
    Pose6::new(p.x_m, -p.y_m, p.z_m, -p.roll_rad, p.pitch_rad, -p.yaw_rad)
}

/// Appends phases to a plan, starting from the measured pose.
#[derive(Debug, Clone, Copy)]
pub struct PlanBuilder {
    plan: MotionPlan,
    t_s: f64,
}

impl PlanBuilder {
    /// A plan whose every spline starts at `start` at t = 0.
    pub fn new(start: &StartPose) -> Result<PlanBuilder, SplineError> {
        let plan = MotionPlan {
            r_sole: PoseSpline::new(0.0, start.r_sole.to_array())?,
            l_sole_in_r: PoseSpline::new(0.0, start.l_sole_in_r.to_array())?,
            l_hand: PoseSpline::new(0.0, start.l_hand.to_array())?,
            r_hand: PoseSpline::new(0.0, start.r_hand.to_array())?,
            head: [
                Spline::new(Knot::rest(0.0, start.head_rad[0]))?,
                Spline::new(Knot::rest(0.0, start.head_rad[1]))?,
            ],
            phases: [Phase {
                name: "",
                end_s: 0.0,
                stabilized: false,
            }; MAX_PHASES],
            phase_count: 0,
        };
        Ok(PlanBuilder { plan, t_s: 0.0 })
    }

    /// Time at the end of the last phase, s.
    pub fn now_s(&self) -> f64 {
        self.t_s
    }

    /// The left hand's pose at the end of the last phase (relative to its shoulder).
    pub fn left_hand_pose(&self) -> Pose6 {
        Pose6::from_array(self.plan.l_hand.last_pose())
    }

    /// Appends a phase of `duration_s` ending in keyframe `k`. Every knot is at rest but the
    /// hands' with `k.hands_velocity`; a hand moving with `k.hands_arc` > 0 gets a moving knot
    /// halfway (see `arc_midpoint`).
    pub fn phase(
        &mut self,
        name: &'static str,
        duration_s: f64,
        stabilized: bool,
        k: Keyframe,
    ) -> Result<(), SplineError> {
        let end = self.t_s + duration_s;
        let slot = self
            .plan
            .phases
            .get_mut(self.plan.phase_count)
            .ok_or(SplineError::TooManyKnots)?;
        // (spline, its keyframe, arc, its velocity at the keyframe)
        let l_velocity = k.hands_velocity.map(Pose6::from_array);
        let moves = [
            (&mut self.plan.r_sole, k.r_sole, 0.0, None),
            (&mut self.plan.l_sole_in_r, k.l_sole_in_r, 0.0, None),
            (&mut self.plan.l_hand, k.l_hand, k.hands_arc, l_velocity),
            (
                &mut self.plan.r_hand,
                k.r_hand,
                k.hands_arc,
                l_velocity.map(mirror),
            ),
        ];
        for (spline, pose, arc, velocity) in moves {
            let Some(p) = pose else {
                continue;
            };
            if arc > 0.0 {
                let (via, velocity) =
                    arc_midpoint(&spline.last_pose(), &p.to_array(), duration_s, arc);
                spline.push_moving(self.t_s + 0.5 * duration_s, via, velocity)?;
            }
            match velocity {
                Some(v) => spline.push_moving(end, p.to_array(), v.to_array())?,
                None => spline.push_rest(end, p.to_array())?,
            }
        }
        *slot = Phase {
            name,
            end_s: end,
            stabilized,
        };
        self.plan.phase_count += 1;
        self.t_s = end;
        Ok(())
    }

    /// Moves the head to pan/tilt `head_rad` over `duration_s`, starting at `at_s`.
    pub fn head(
        &mut self,
        at_s: f64,
        duration_s: f64,
        head_rad: [f64; 2],
    ) -> Result<(), SplineError> {
        for (spline, goal) in self.plan.head.iter_mut().zip(head_rad) {
            let last = spline.last_knot();
            if at_s > last.t_s {
                spline.push(Knot::rest(at_s, last.pos))?;
            }
            spline.push(Knot::rest(at_s.max(last.t_s) + duration_s, goal))?;
        }
        Ok(())
    }

    /// The finished plan.
    pub fn finish(self) -> MotionPlan {
        self.plan
    }
}

/// The halfway knot (pose, velocity) of a hand move from pose `a` to `b` (relative to the
/// shoulder, m and rad) over `duration_s`, its position bent by `arc` from the straight line
/// towards the arc about the shoulder. With `arc` = 0 the knot is the straight rest-to-rest
/// quintic's own midpoint (so the path is unchanged); with 1 it lies on the sphere of the ends'
/// mean distance, moving along the great circle at the speed the quintic has halfway along it.
/// Between the ends a stretched arm then swings about the shoulder instead of folding to follow
/// the chord past it. Orientations and degenerate moves (an end at the shoulder, or the two ends
/// opposite each other) keep the straight midpoint.
fn arc_midpoint(a: &[f64; 6], b: &[f64; 6], duration_s: f64, arc: f64) -> ([f64; 6], [f64; 6]) {
    /// Speed of a rest-to-rest quintic halfway, as a multiple of its mean speed.
    const QUINTIC_PEAK: f64 = 1.875;
    let mut via = [0.0; 6];
    let mut velocity = [0.0; 6];
    for ((v, dv), (ai, bi)) in via.iter_mut().zip(&mut velocity).zip(a.iter().zip(b)) {
        *v = 0.5 * (ai + bi);
        *dv = QUINTIC_PEAK * (bi - ai) / duration_s;
    }
    let (pa, pb) = (
        Vector3::new(a[0], a[1], a[2]),
        Vector3::new(b[0], b[1], b[2]),
    );
    let (ra, rb) = (pa.norm(), pb.norm());
    if ra < 1e-6 || rb < 1e-6 {
        return (via, velocity);
    }
    let bisector = pa / ra + pb / rb;
    let chord = pb - pa;
    let tangent = chord - bisector * (bisector.dot(&chord) / bisector.norm_squared());
    if bisector.norm() < 1e-3 || tangent.norm() < 1e-9 {
        return (via, velocity);
    }
    let radius_m = 0.5 * (ra + rb);
    let on_sphere = bisector.normalize() * radius_m;
    let along_arc = tangent.normalize() * (QUINTIC_PEAK * radius_m * pa.angle(&pb) / duration_s);
    for k in 0..3 {
        via[k] += arc * (on_sphere[k] - via[k]);
        velocity[k] += arc * (along_arc[k] - velocity[k]);
    }
    (via, velocity)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DURATION_S: f64 = 0.5;

    /// The hand spline of one phase from `a` to `b`, with the halfway knot for `arc` (if any).
    fn hand_move(a: [f64; 6], b: [f64; 6], arc: Option<f64>) -> PoseSpline {
        let mut spline = PoseSpline::new(0.0, a).expect("finite start");
        if let Some(arc) = arc {
            let (via, velocity) = arc_midpoint(&a, &b, DURATION_S, arc);
            spline
                .push_moving(0.5 * DURATION_S, via, velocity)
                .expect("finite halfway knot");
        }
        spline.push_rest(DURATION_S, b).expect("finite end");
        spline
    }

    /// Distances of the hand from the shoulder over the move, m: (smallest, largest).
    fn radius_range_m(spline: &PoseSpline) -> (f64, f64) {
        (0..=100)
            .map(|i| {
                let p = spline.position(DURATION_S * f64::from(i) / 100.0);
                Vector3::new(p[0], p[1], p[2]).norm()
            })
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), r| {
                (lo.min(r), hi.max(r))
            })
    }

    /// Hanging down to stretched sideways (a quarter turn about the shoulder), turning the hand.
    const DOWN: [f64; 6] = [0.0, 0.0, -0.4, 0.0, 0.0, 0.0];
    const SIDE: [f64; 6] = [0.0, 0.4, 0.0, 0.3, 0.0, 1.5];

    #[test]
    fn without_arc_the_halfway_knot_leaves_the_straight_move_as_it_was() {
        let (straight, with_knot) = (
            hand_move(DOWN, SIDE, None),
            hand_move(DOWN, SIDE, Some(0.0)),
        );
        for i in 0..=20 {
            let t = DURATION_S * f64::from(i) / 20.0;
            for (a, b) in straight.position(t).iter().zip(with_knot.position(t)) {
                assert!((a - b).abs() < 1e-12, "t {t}: {a} vs {b}");
            }
        }
        // The chord passes 0.28 m from the shoulder: a stretched arm folds to follow it.
        let (closest, _) = radius_range_m(&straight);
        assert!((closest - 0.4 * core::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9);
    }

    #[test]
    fn on_the_arc_the_hand_stays_near_its_reach_sphere_and_turns_as_on_the_chord() {
        let arc = hand_move(DOWN, SIDE, Some(1.0));
        let (closest, farthest) = radius_range_m(&arc);
        // Each half is a quintic, not a circle: within 4 % of the radius (the chord dips 29 %).
        assert!(
            closest > 0.399 && farthest < 0.416,
            "{closest}..{farthest} m"
        );
        let halfway = arc.position(0.5 * DURATION_S);
        let expected = [
            0.0,
            0.4 * core::f64::consts::FRAC_1_SQRT_2,
            -0.4 * core::f64::consts::FRAC_1_SQRT_2,
        ];
        for (p, e) in halfway.iter().zip(expected) {
            assert!((p - e).abs() < 1e-12, "{halfway:?}");
        }
        // Orientation is interpolated as on the straight move.
        let straight = hand_move(DOWN, SIDE, None);
        for t in [0.1, 0.25, 0.4] {
            let (a, b) = (arc.position(t), straight.position(t));
            assert!(
                a[3..]
                    .iter()
                    .zip(&b[3..])
                    .all(|(x, y)| (x - y).abs() < 1e-12)
            );
        }
    }

    #[test]
    fn hands_passing_a_keyframe_keep_its_velocity_mirrored_and_the_feet_stop() {
        let start = StartPose {
            r_sole: Pose6::new(0.0, -0.05, -0.3, 0.0, 0.0, 0.0),
            l_sole_in_r: Pose6::new(0.0, 0.1, 0.0, 0.0, 0.0, 0.0),
            l_hand: Pose6::from_array(DOWN),
            r_hand: mirror(Pose6::from_array(DOWN)),
            head_rad: [0.0, 0.0],
        };
        let through = [0.1, 0.2, -0.3, 0.4, -0.5, 0.6];
        let mut b = PlanBuilder::new(&start).expect("finite start");
        let side = Pose6::from_array(SIDE);
        b.phase(
            "side",
            DURATION_S,
            false,
            Keyframe::default()
                .feet(start.r_sole, start.l_sole_in_r)
                .hands(side)
                .passing_at(through),
        )
        .expect("knots fit");
        assert_eq!(b.left_hand_pose(), side);
        b.phase("front", DURATION_S, false, Keyframe::default().hands(side))
            .expect("knots fit");
        let plan = b.finish();
        let at = |spline: &PoseSpline| spline.sample(DURATION_S).map(|s| (s.pos, s.vel));
        let (l, r) = (at(&plan.l_hand), at(&plan.r_hand));
        let mirrored = mirror(Pose6::from_array(through)).to_array();
        for i in 0..6 {
            assert!((l[i].0 - SIDE[i]).abs() < 1e-12 && (l[i].1 - through[i]).abs() < 1e-12);
            assert!(
                (r[i].1 - mirrored[i]).abs() < 1e-12,
                "right axis {i}: {:?}",
                r[i]
            );
        }
        assert!(at(&plan.r_sole).iter().all(|(_, v)| v.abs() < 1e-12));
    }

    #[test]
    fn a_degenerate_move_keeps_the_straight_midpoint() {
        let up = [0.0, 0.0, 0.4, 0.0, 0.0, 0.0];
        let at_shoulder = [0.0; 6];
        for (a, b) in [(DOWN, up), (at_shoulder, SIDE)] {
            let (via, _) = arc_midpoint(&a, &b, DURATION_S, 1.0);
            for k in 0..6 {
                assert!((via[k] - 0.5 * (a[k] + b[k])).abs() < 1e-15, "{via:?}");
            }
        }
    }
}
