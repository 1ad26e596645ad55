//! 3-DoF arm inverse kinematics: hand position exact where reachable, orientation best effort.
//!
//! Arm layout: shoulder pitch, shoulder roll, elbow. The closed-form seed treats the shoulder as
//! the point where the pitch and roll axes (nearly) meet, solves the elbow from the
//! shoulder–hand distance and the shoulder from a two-axis rotation; of the candidate solutions
//! within limits the one whose hand orientation is closest to the target is kept (a 3-DoF arm
//! cannot match a 6-D goal, as in the paper's BioIK use). Damped Newton on the exact chain then
//! removes the seed's error (Darwin's shoulder axes miss each other by 16 mm). Units: m, rad.
//!
//! RT contract: allocation-free, bounded work, never panics, results within joint limits.

use nalgebra::{Isometry3, Point3, Vector3};

use super::chain::Chain;
use super::leg::wrap_near;
use super::refine::{Linearization, refine};
use super::subproblems::{rotation_for_distance, two_axis_rotation};
use super::{IkSolution, REACH_TOLERANCE};

/// Most Newton steps after the closed-form seed (a 3 × 3 step is cheap; a straight elbow is
/// singular and converges slowly).
pub const NEWTON_STEPS: usize = 12;
/// Aim-point corrections of the closed-form seed.
const SEED_PASSES: usize = 3;

/// An arm solver for one arm, built once from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmIk {
    chain: Chain<3>,
    /// Where shoulder pitch and roll axes (nearly) meet, base frame, m.
    shoulder_center: Vector3<f64>,
    /// Upper bound of the hand's distance from the shoulder centre, m.
    reach_m: f64,
}

impl ArmIk {
    /// Precomputes the shoulder centre (midpoint of the closest points of the first two axes).
    pub fn new(chain: Chain<3>) -> ArmIk {
        let s = &chain.screws;
        let w = s[0].point - s[1].point;
        let (a, b, c, d, e) = (
            1.0,
            s[0].axis.dot(&s[1].axis),
            1.0,
            s[0].axis.dot(&w),
            s[1].axis.dot(&w),
        );
        let den = a * c - b * b;
        let shoulder_center = if den.abs() < 1e-12 {
            s[0].point
        } else {
            let p1 = s[0].point + s[0].axis * ((b * e - c * d) / den);
            let p2 = s[1].point + s[1].axis * ((a * e - b * d) / den);
            (p1 + p2) * 0.5
        };
        let elbow_to_hand = (chain.home.translation.vector - s[2].point).norm();
        let reach_m = (s[2].point - shoulder_center).norm() + elbow_to_hand;
        ArmIk {
            chain,
            shoulder_center,
            reach_m,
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

    /// Hand frame in the base frame for joint angles `q_rad`.
    pub fn forward(&self, q_rad: &[f64; 3]) -> Isometry3<f64> {
        self.chain.forward(q_rad)
    }

    /// Joint angles putting the hand at `target`'s position; its orientation picks between the
    /// candidate solutions. `reachable` and the errors refer to the position only.
    pub fn solve(&self, target: &Isometry3<f64>) -> IkSolution<3> {
        self.solve_inner(target, None)
    }

    /// Like [`ArmIk::solve`], preferring the candidate nearest `reference` (e.g. the previous
    /// goals, for continuity) over orientation.
    pub fn solve_near(&self, target: &Isometry3<f64>, reference: &[f64; 3]) -> IkSolution<3> {
        self.solve_inner(target, Some(reference))
    }

    fn solve_inner(&self, target: &Isometry3<f64>, reference: Option<&[f64; 3]>) -> IkSolution<3> {
        let goal = target.translation.vector;
        if !goal.iter().all(|v| v.is_finite()) {
            return IkSolution::unreachable(self.chain.clamp(&[0.0; 3]));
        }
        // Closed-form seeds first; a fixed grid over the joint ranges only if all of them stall
        // at a singularity although the goal is within reach (bounded: 4 + 27 refinements).
        // The reference (the previous goals) goes first: in a running motion it is one or two
        // Newton steps from the answer. Beyond reach, only the best closed-form seed is tried.
        let within_reach = (goal - self.shoulder_center).norm() <= self.reach_m;
        let grid = (0..27).filter(|_| within_reach).map(|i| self.grid_seed(i));
        let closed = self.closed_form(target, reference);
        let closed_count = if within_reach { closed.len() } else { 1 };
        let seeds = reference
            .copied()
            .into_iter()
            .chain(closed.into_iter().take(closed_count))
            .chain(grid);
        let mut best: Option<IkSolution<3>> = None;
        for seed in seeds {
            let q = refine(
                &self.chain,
                seed,
                REACH_TOLERANCE * 1e-3,
                NEWTON_STEPS,
                |q| self.linearize(q, &goal),
            );
            let mut sol = IkSolution::evaluate(q, &self.chain.forward(&q), target);
            sol.reachable = sol.position_error_m <= REACH_TOLERANCE;
            let better =
                best.is_none_or(|b| sol.position_error_m < b.position_error_m - REACH_TOLERANCE);
            if better {
                best = Some(sol);
            }
            if sol.reachable {
                break;
            }
        }
        best.unwrap_or_else(|| IkSolution::unreachable(self.chain.clamp(&[0.0; 3])))
    }

    fn linearize(&self, q: &[f64; 3], goal: &Vector3<f64>) -> Linearization<3, 3> {
        let st = self.chain.state(q);
        let p = st.tip.translation.vector;
        let dp = goal - p;
        let mut jac = [[0.0; 3]; 3];
        for (c, (axis, point)) in st.axes.iter().zip(&st.points).enumerate() {
            let lin = axis.cross(&(p - point));
            for (r, row) in jac.iter_mut().enumerate() {
                row[c] = lin[r];
            }
        }
        ([dp.x, dp.y, dp.z], jac)
    }

    /// The closed-form candidates, best first (within limits, then nearest `reference`, then
    /// closest in orientation).
    fn closed_form(&self, target: &Isometry3<f64>, reference: Option<&[f64; 3]>) -> [[f64; 3]; 4] {
        let goal = target.translation.vector;
        let mut candidates = [([0.0; 3], f64::INFINITY); 4];
        for (i, slot) in candidates.iter_mut().enumerate() {
            // Aim at a shifted goal so that the seed's own geometric error (non-intersecting
            // shoulder axes) is cancelled: a fixed-point iteration on the aim point.
            let mut aim = goal;
            let mut q = self.branch(&aim, i);
            for _ in 0..SEED_PASSES {
                aim += goal - self.chain.forward(&q).translation.vector;
                q = self.branch(&aim, i);
            }
            let tip = self.chain.forward(&q);
            let position_gap = (tip.translation.vector - goal).norm();
            let orientation_gap = (target.rotation * tip.rotation.inverse()).angle();
            let continuity =
                reference.map_or(0.0, |r| q.iter().zip(r).map(|(a, b)| (a - b).abs()).sum());
            *slot = (
                q,
                1e3 * self.chain.violation(&q)
                    + 10.0 * position_gap
                    + orientation_gap
                    + 10.0 * continuity,
            );
        }
        candidates.sort_by(|a, b| a.1.total_cmp(&b.1));
        candidates.map(|(q, _)| q)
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

    /// Closed-form solution number `branch` (0–3: elbow sign × shoulder sign) aiming at `aim`.
    fn branch(&self, aim: &Vector3<f64>, branch: usize) -> [f64; 3] {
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
        let elbow_angle = if branch < 2 {
            elbow.plus_rad
        } else {
            elbow.minus_rad
        };
        let elbow_angle = wrap_near(elbow_angle, s[2].mid_rad());
        let hand = s[2]
            .motion(elbow_angle)
            .transform_point(&Point3::from(hand_home))
            .coords;
        let shoulder = two_axis_rotation(&s[0].axis, &s[1].axis, &(hand - center), &(aim - center));
        let (pitch, roll) = if branch.is_multiple_of(2) {
            shoulder.solutions[0]
        } else {
            shoulder.solutions[1]
        };
        [
            wrap_near(pitch, s[0].mid_rad()),
            wrap_near(roll, s[1].mid_rad()),
            elbow_angle,
        ]
    }
}
