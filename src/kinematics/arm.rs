//! 3-DoF arm inverse kinematics: hand position exact where reachable, orientation best effort.
//!
//! Arm layout: shoulder pitch, shoulder roll, elbow. The closed-form seed treats the shoulder as
//! the point where the pitch and roll axes (nearly) meet, solves the elbow from the
//! shoulder–hand distance and the shoulder from a two-axis rotation; of the candidate solutions
//! within limits the one whose hand orientation is closest to the target is kept (a 3-DoF arm
//! cannot match a 6-D goal, as in the paper's BioIK use). Damped Newton on the exact chain then
//! removes the seed's error (Darwin's shoulder axes miss each other by 16 mm). Where the position
//! leaves a joint free (the hand on the shoulder pitch axis), an orientation step sets it: that
//! is how bitbots_dynup's "rotate hands" phase turns a stretched arm about itself. A running
//! motion ([`ArmIk::solve_near`]) is followed from the previous goals only, never by switching
//! branches; out of reach it settles on one compromise of position, orientation and travel
//! instead of alternating between two. Units: m, rad.
//!
//! RT contract: allocation-free, bounded work, never panics, results within joint limits.

use nalgebra::{Isometry3, Point3, Vector3};

use super::chain::{Chain, ChainState};
use super::leg::wrap_near;
use super::refine::{Objective, PoseGoal, Residual, refine, refine_from};
use super::subproblems::{line_meeting, rotation_for_distance, two_axis_rotation};
use super::{IkSolution, REACH_TOLERANCE, REFINE_TOLERANCE, TRACKING_STEPS};

/// Most Newton steps after the closed-form seed (a 3 × 3 step is cheap; a straight elbow is
/// singular and converges slowly).
pub const NEWTON_STEPS: usize = 30;
/// Aim-point corrections of the closed-form seed.
const SEED_PASSES: usize = 3;
/// Weight of the hand's orientation error against its position error in the orientation step,
/// m/rad. Small: off a singularity the step hardly moves the arm; where the hand lies on the
/// shoulder pitch axis (arm stretched sideways) that joint leaves the position unchanged, and
/// the orientation alone decides it (bitbots_dynup's "rotate hands" phase turns the arm there).
const ORIENTATION_WEIGHT_M: f64 = 0.01;
/// Largest joint step, rad, that a tracking solve out of reach takes without checking it against
/// the alternatives ([`ArmIk::solve_near`]): 2.5 rad/s at 500 Hz, half a servo's no-load speed.
/// Checking every out-of-reach tick added 14 % of instructions to the benchmark's engine tick;
/// checking only steps above this adds none there and 7 % over a whole front motion, and
/// settles the goals nearly as well.
const SMOOTH_STEP_RAD: f64 = 0.005;
/// Orientation steps (each followed by a position refinement) in a stand-alone solve.
const ORIENTATION_PASSES: usize = 4;

/// An arm solver for one arm, built once from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmIk {
    chain: Chain<3>,
    /// Where shoulder pitch and roll axes (nearly) meet, base frame, m.
    shoulder_center: Vector3<f64>,
    /// Upper bound of the hand's distance from the shoulder centre, m.
    reach_m: f64,
    /// Distance between the shoulder pitch and roll axes, m (0 when they meet).
    shoulder_gap_m: f64,
}

impl ArmIk {
    /// Precomputes the shoulder centre (midpoint of the closest points of the first two axes),
    /// the axes' gap and the reach.
    pub fn new(chain: Chain<3>) -> ArmIk {
        let s = &chain.screws;
        let (shoulder_center, shoulder_gap_m) =
            line_meeting(&s[0].point, &s[0].axis, &s[1].point, &s[1].axis);
        let elbow_to_hand = (chain.home.translation.vector - s[2].point).norm();
        // Triangle inequality; the shoulder axes' gap covers the centre not lying on both axes.
        let reach_m = (s[2].point - shoulder_center).norm() + elbow_to_hand + shoulder_gap_m;
        ArmIk {
            chain,
            shoulder_center,
            reach_m,
            shoulder_gap_m,
        }
    }

    /// The exact chain.
    pub fn chain(&self) -> &Chain<3> {
        &self.chain
    }

    /// The shoulder centre in the base frame, m (hand splines are relative to it).
    pub fn shoulder_center(&self) -> Vector3<f64> {
        self.shoulder_center
    }

    /// A hand pose given relative to the shoulder centre (orientation in the base frame) as a
    /// base-frame target.
    pub fn from_shoulder(&self, relative: &Isometry3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(
            (relative.translation.vector + self.shoulder_center).into(),
            relative.rotation,
        )
    }

    /// Hand frame in the base frame for joint angles `q_rad`.
    pub fn forward(&self, q_rad: &[f64; 3]) -> Isometry3<f64> {
        self.chain.forward(q_rad)
    }

    /// Joint angles putting the hand at `target`'s position; its orientation picks between the
    /// candidate solutions and, where the position leaves a joint free, sets that joint.
    /// `reachable` and the errors refer to the position only.
    pub fn solve(&self, target: &Isometry3<f64>) -> IkSolution<3> {
        let goal = target.translation.vector;
        if !goal.iter().all(|v| v.is_finite()) {
            return IkSolution::unreachable(self.chain.clamp(&[0.0; 3]));
        }
        // Seeds: the closed-form candidates, best first, and for a goal within reach a fixed
        // grid over the joint ranges (it rescues the rare seed that stalls at a singularity;
        // bounded: 31). The first seed that reaches the goal is turned to its orientation.
        let within_reach = (goal - self.shoulder_center).norm() <= self.reach_m;
        let ranked = self.ranked_candidates(target);
        let seeds = ranked
            .into_iter()
            .chain((0..27).map(|i| self.grid_seed(i)))
            .take(if within_reach { 31 } else { 1 });
        let mut best: Option<IkSolution<3>> = None;
        for seed in seeds {
            let sol = self.position_step(seed, target, NEWTON_STEPS);
            if best.is_none_or(|b| sol.position_error_m < b.position_error_m - REACH_TOLERANCE) {
                best = Some(sol);
            }
            if sol.reachable {
                break;
            }
        }
        match best {
            Some(b) => self.oriented(b, target),
            None => IkSolution::unreachable(self.chain.clamp(&[0.0; 3])),
        }
    }

    /// The goals of a running motion: `target` followed from `reference` (the last tick's
    /// solution) by an orientation step and Newton steps on the position, without a
    /// search over the closed-form branches. Near a singularity (e.g. the hole around the
    /// shoulder pitch axis that a bent arm cannot reach) a Newton step can still land far from
    /// `reference`; the engine limits how fast its goals move. Where the target is out of reach
    /// and a joint steps more than `SMOOTH_STEP_RAD`, the move competes with the position
    /// refinement alone and with `reference` itself on `tracking_cost`.
    pub fn solve_near(&self, target: &Isometry3<f64>, reference: &[f64; 3]) -> IkSolution<3> {
        if !target.translation.vector.iter().all(|v| v.is_finite()) {
            return IkSolution::unreachable(self.chain.clamp(reference));
        }
        let (q, state) = self.orientation_step(reference, target);
        let moved = self.position_step_from(q, state, target, TRACKING_STEPS);
        let last = self.chain.clamp(reference);
        let step_rad = moved
            .q_rad
            .iter()
            .zip(&last)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if moved.reachable || step_rad <= SMOOTH_STEP_RAD {
            return moved;
        }
        // Out of reach, a joint the position leaves nearly free is set by tiny differences in
        // the miss: the position refinement swung Darwin's shoulder pitch by 0.3 rad for a
        // tenth of a millimetre, and the orientation step swung it back on the next tick, a
        // 250 Hz vibration. Of the candidates the least costly is taken, so the goals settle.
        let last_state = self.chain.state(&last);
        let mut stay = IkSolution::evaluate(last, &last_state.tip, target);
        stay.reachable = stay.position_error_m <= REACH_TOLERANCE;
        let refined = self.position_step_from(last, last_state, target, TRACKING_STEPS);
        let cost = |sol: &IkSolution<3>| tracking_cost(sol, &last);
        [refined, stay].into_iter().fold(
            moved,
            |best, c| if cost(&c) < cost(&best) { c } else { best },
        )
    }

    /// One Gauss-Newton step from `q` on the hand position and the orientation weighted by
    /// [`ORIENTATION_WEIGHT_M`]: off a singularity it hardly moves the arm, where the position
    /// leaves a joint free it sets that joint. Returns the joint angles and their chain state.
    fn orientation_step(&self, q: &[f64; 3], target: &Isometry3<f64>) -> ([f64; 3], ChainState<3>) {
        let refined = refine(
            &self.chain,
            *q,
            REFINE_TOLERANCE,
            1,
            &PoseGoal {
                target,
                orientation_weight_m: ORIENTATION_WEIGHT_M,
            },
        );
        (refined.q, refined.state)
    }

    /// `placed` turned towards the target orientation where that costs no position: orientation
    /// steps, each followed by a position refinement, while the position does not get worse.
    fn oriented(&self, placed: IkSolution<3>, target: &Isometry3<f64>) -> IkSolution<3> {
        let mut out = placed;
        for _ in 0..ORIENTATION_PASSES {
            let (q, state) = self.orientation_step(&out.q_rad, target);
            let sol = self.position_step_from(q, state, target, TRACKING_STEPS);
            if sol.position_error_m > out.position_error_m + REACH_TOLERANCE {
                break;
            }
            out = sol;
        }
        out
    }

    /// Newton refinement of the hand position from `seed`.
    fn position_step(
        &self,
        seed: [f64; 3],
        target: &Isometry3<f64>,
        steps: usize,
    ) -> IkSolution<3> {
        let q = self.chain.clamp(&seed);
        self.position_step_from(q, self.chain.state(&q), target, steps)
    }

    /// [`ArmIk::position_step`] from joint angles within limits and their chain state.
    fn position_step_from(
        &self,
        q: [f64; 3],
        state: ChainState<3>,
        target: &Isometry3<f64>,
        steps: usize,
    ) -> IkSolution<3> {
        let refined = refine_from(
            &self.chain,
            q,
            state,
            REFINE_TOLERANCE,
            steps,
            &HandGoal {
                goal: target.translation.vector,
            },
        );
        let mut sol = IkSolution::evaluate(refined.q, &refined.state.tip, target);
        sol.reachable = sol.position_error_m <= REACH_TOLERANCE;
        sol
    }

    /// The four closed-form candidates, best first: within limits, aimed, then closest to the
    /// target position and orientation.
    fn ranked_candidates(&self, target: &Isometry3<f64>) -> [[f64; 3]; 4] {
        let goal = target.translation.vector;
        let mut ranked = self.candidates(&goal).map(|q| {
            let q = self.aimed(&q, &goal);
            let tip = self.chain.forward(&q);
            let position_gap = (tip.translation.vector - goal).norm();
            let orientation_gap = (target.rotation * tip.rotation.inverse()).angle();
            (
                q,
                1e3 * self.chain.violation(&q) + 10.0 * position_gap + orientation_gap,
            )
        });
        ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
        ranked.map(|(q, _)| q)
    }

    /// `q` re-solved on the same branch aiming at a shifted goal, so that the seed's own
    /// geometric error (shoulder axes that miss each other) cancels: a fixed-point iteration on
    /// the aim point. A no-op when the shoulder axes meet.
    fn aimed(&self, q: &[f64; 3], goal: &Vector3<f64>) -> [f64; 3] {
        if self.shoulder_gap_m < 1e-9 {
            return *q;
        }
        let branch_of = |c: &[[f64; 3]; 4]| {
            c.iter()
                .enumerate()
                .min_by(|a, b| dist(a.1, q).total_cmp(&dist(b.1, q)))
                .map_or(0, |(i, _)| i)
        };
        let branch = branch_of(&self.candidates(goal));
        let mut aim = *goal;
        let mut out = *q;
        for _ in 0..SEED_PASSES {
            aim += goal - self.chain.forward(&out).translation.vector;
            out = self.candidates(&aim).get(branch).copied().unwrap_or(out);
        }
        out
    }

    /// Seed `i` (0–26) of a 3 × 3 × 3 grid over the middle of the joint ranges.
    fn grid_seed(&self, i: usize) -> [f64; 3] {
        let fractions = [0.2, 0.5, 0.8];
        let mut q = [0.0; 3];
        let mut k = i;
        for (v, s) in q.iter_mut().zip(&self.chain.screws) {
            let f = fractions.get(k % 3).copied().unwrap_or(0.5);
            *v = s.lower_rad + f * (s.upper_rad - s.lower_rad);
            k /= 3;
        }
        q
    }

    /// The closed-form solutions for the ideal shoulder (elbow sign × shoulder sign).
    fn candidates(&self, aim: &Vector3<f64>) -> [[f64; 3]; 4] {
        let s = &self.chain.screws;
        let center = self.shoulder_center;
        let hand_home = self.chain.home.translation.vector;
        let elbow = rotation_for_distance(
            &s[2].axis,
            &s[2].point,
            &hand_home,
            &center,
            (aim - center).norm(),
        );
        let mut out = [[0.0; 3]; 4];
        for (pair, elbow_angle) in out
            .chunks_exact_mut(2)
            .zip([elbow.plus_rad, elbow.minus_rad])
        {
            let elbow_angle = wrap_near(elbow_angle, s[2].mid_rad());
            let hand = s[2]
                .motion(elbow_angle)
                .transform_point(&Point3::from(hand_home))
                .coords;
            let shoulder =
                two_axis_rotation(&s[0].axis, &s[1].axis, &(hand - center), &(aim - center));
            for (slot, (pitch, roll)) in pair.iter_mut().zip(shoulder.solutions) {
                *slot = [
                    wrap_near(pitch, s[0].mid_rad()),
                    wrap_near(roll, s[1].mid_rad()),
                    elbow_angle,
                ];
            }
        }
        out
    }
}

/// What an out-of-reach tracking solve minimises, squared: the position miss, m, and the
/// orientation miss and the joints' travel from `last`, rad, both weighted by
/// [`ORIENTATION_WEIGHT_M`] (a radian of travel counts as much as a radian of orientation; the
/// travel term breaks near-ties towards staying, so candidates do not take turns).
fn tracking_cost(sol: &IkSolution<3>, last: &[f64; 3]) -> f64 {
    let travel_sq: f64 = sol
        .q_rad
        .iter()
        .zip(last)
        .map(|(a, b)| (a - b).powi(2))
        .sum();
    sol.position_error_m.powi(2)
        + ORIENTATION_WEIGHT_M.powi(2) * (sol.orientation_error_rad.powi(2) + travel_sq)
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

/// The arm's refinement objective: hand position error only.
struct HandGoal {
    goal: Vector3<f64>,
}

impl Residual<3> for HandGoal {
    fn residual(&self, tip: &Isometry3<f64>) -> [f64; 3] {
        let d = self.goal - tip.translation.vector;
        [d.x, d.y, d.z]
    }
}

impl Objective<3, 3> for HandGoal {
    fn jacobian(&self, st: &ChainState<3>) -> [[f64; 3]; 3] {
        let p = st.tip.translation.vector;
        let mut jac = [[0.0; 3]; 3];
        for (c, (axis, point)) in st.axes.iter().zip(&st.points).enumerate() {
            let lin = axis.cross(&(p - point));
            for (r, row) in jac.iter_mut().enumerate() {
                row[c] = lin[r];
            }
        }
        jac
    }
}
