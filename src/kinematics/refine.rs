//! Damped Newton refinement of a closed-form seed on the exact chain.
//!
//! The closed-form limb solvers are exact for ideal geometry (intersecting hip, ankle and shoulder
//! axes); real models deviate by fractions of a millimetre or, like Wolfgang's hip yaw, by a few
//! centimetres. A few damped least-squares steps on the exact chain remove the rest. Iterations
//! are bounded (the caller's step limit × the damping ladder), every step stays within joint limits,
//! and a step is only taken if it lowers the residual, so the result is never worse than the seed.
//! The residual is checked before the first step (an exact seed costs one forward pass), and each
//! residual is computed from a chain state that the Jacobian is then built from (one forward
//! pass per trial step); [`refine_from`] starts from a known state (no pass at all for the start).
//! The normal equations of the damped steps are built once per iteration; the linear solves are
//! Gaussian elimination on fixed-size arrays.
//!
//! RT contract: fixed-size arrays only, allocation-free, never panics, deterministic.

use nalgebra::Isometry3;

use super::chain::{Chain, ChainState, rotation_error};

/// A step must shrink the squared residual below this fraction for the iteration to go on.
const STALL_RATIO: f64 = 0.99;
/// Damping factors tried in turn until one lowers the residual (after a square system's Newton
/// step, the first, nearly undamped factor would repeat that step and is skipped).
const DAMPING_LADDER: [f64; 4] = [1e-9, 1e-4, 1e-2, 1e-1];

/// The residual `target − current` of `M` scalars that a refinement drives to zero, from the
/// tip frame alone (a check needs no more than [`Chain::forward`]).
pub trait Residual<const M: usize> {
    /// `target − current` for the chain's tip frame `tip` (base frame).
    fn residual(&self, tip: &Isometry3<f64>) -> [f64; M];
}

/// A [`Residual`] with its Jacobian `∂current/∂q` (M × N) from the chain's state (one pass of
/// [`Chain::state`] serves both).
pub trait Objective<const N: usize, const M: usize>: Residual<M> {
    /// `∂current/∂q` at the chain state.
    fn jacobian(&self, state: &ChainState<N>) -> [[f64; N]; M];
}

/// The tip's full-pose objective: position error (m) and orientation error as a rotation vector
/// (rad) times `orientation_weight_m` (m/rad): 1 for a leg's sole, which must match both; small
/// for an arm's hand, whose orientation only decides what the position leaves free.
pub struct PoseGoal<'a> {
    /// The tip's target pose in the base frame.
    pub target: &'a Isometry3<f64>,
    /// Weight of the orientation rows, m/rad.
    pub orientation_weight_m: f64,
}

impl Residual<6> for PoseGoal<'_> {
    fn residual(&self, tip: &Isometry3<f64>) -> [f64; 6] {
        let dp = self.target.translation.vector - tip.translation.vector;
        let dr = self.orientation_weight_m * rotation_error(&self.target.rotation, &tip.rotation);
        [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z]
    }
}

impl<const N: usize> Objective<N, 6> for PoseGoal<'_> {
    fn jacobian(&self, st: &ChainState<N>) -> [[f64; N]; 6] {
        let p = st.tip.translation.vector;
        let mut jac = [[0.0; N]; 6];
        for (c, (axis, point)) in st.axes.iter().zip(&st.points).enumerate() {
            let lin = axis.cross(&(p - point));
            for r in 0..3 {
                jac[r][c] = lin[r];
                jac[r + 3][c] = self.orientation_weight_m * axis[r];
            }
        }
        jac
    }
}

/// The outcome of [`refine`].
#[derive(Debug, Clone, Copy)]
pub struct Refined<const N: usize, const M: usize> {
    /// Refined joint angles, within limits.
    pub q: [f64; N],
    /// Residual at `q`.
    pub residual: [f64; M],
    /// Chain state at `q` (its tip frame saves the caller a forward pass).
    pub state: ChainState<N>,
}

/// Squared Euclidean norm of a residual.
pub(super) fn norm_sq<const M: usize>(r: &[f64; M]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Solves `A x = b` for a small dense system by Gaussian elimination with partial pivoting.
/// Returns `None` if `A` is singular to working precision (every index is below `N`).
fn solve_linear<const N: usize>(mut a: [[f64; N]; N], mut b: [f64; N]) -> Option<[f64; N]> {
    for col in 0..N {
        // The last row of largest magnitude (NaN never wins, and an all-NaN column is singular).
        let mut pivot = col;
        let mut largest = a[col][col].abs();
        for (row, a_row) in a.iter().enumerate().skip(col + 1) {
            if a_row[col].abs() >= largest {
                (pivot, largest) = (row, a_row[col].abs());
            }
        }
        if largest.is_nan() || largest < 1e-300 {
            return None;
        }
        if pivot != col {
            a.swap(col, pivot);
            b.swap(col, pivot);
        }
        let pivot_row = a[col];
        for row in col + 1..N {
            let f = a[row][col] / pivot_row[col];
            // Whole rows (a loop of fixed length, cheaper than the tail): entries left of the
            // diagonal, and the eliminated one, are never read again.
            for k in 0..N {
                a[row][k] -= f * pivot_row[k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let mut s = b[row];
        for k in row + 1..N {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The undamped Newton step `J Δq = r` when `J` is square and regular (a fraction of the cost of
/// the normal equations); `None` otherwise.
fn newton_step<const N: usize, const M: usize>(
    j: &[[f64; N]; M],
    r: &[f64; M],
) -> Option<[f64; N]> {
    if M != N {
        return None;
    }
    let mut a = [[0.0; N]; N];
    let mut b = [0.0; N];
    for ((dst, src), (bd, rs)) in a.iter_mut().zip(j).zip(b.iter_mut().zip(r)) {
        *dst = *src;
        *bd = *rs;
    }
    solve_linear(a, b)
}

/// The normal equations `(JᵀJ, Jᵀr)` of the damped steps (built once for the whole ladder).
fn normal_equations<const N: usize, const M: usize>(
    j: &[[f64; N]; M],
    r: &[f64; M],
) -> ([[f64; N]; N], [f64; N]) {
    let mut a = [[0.0; N]; N];
    let mut b = [0.0; N];
    for (row, &ri) in j.iter().zip(r) {
        for c in 0..N {
            b[c] += row[c] * ri;
            for k in 0..N {
                a[c][k] += row[c] * row[k];
            }
        }
    }
    (a, b)
}

/// One damped least-squares step from the normal equations: `(JᵀJ + λ²I) Δq = Jᵀ r`.
fn damped_step<const N: usize>(
    jtj: &[[f64; N]; N],
    jtr: &[f64; N],
    lambda: f64,
) -> Option<[f64; N]> {
    let mut a = *jtj;
    for (c, a_row) in a.iter_mut().enumerate() {
        a_row[c] += lambda * lambda;
    }
    solve_linear(a, *jtr)
}

/// Refines `q` so that the residual of `objective` approaches zero, within `chain`'s limits.
/// Stops when the residual norm falls below `tolerance` (checked first: an exact seed costs one
/// forward pass), after `max_iterations` steps, or when no damped step improves it.
pub fn refine<const N: usize, const M: usize>(
    chain: &Chain<N>,
    seed: [f64; N],
    tolerance: f64,
    max_iterations: usize,
    objective: &impl Objective<N, M>,
) -> Refined<N, M> {
    let q = chain.clamp(&seed);
    refine_from(
        chain,
        q,
        chain.state(&q),
        tolerance,
        max_iterations,
        objective,
    )
}

/// [`refine`] from joint angles `q` within limits whose chain state is known (e.g. the outcome
/// of a refinement on another objective of the same chain): no forward pass for the start.
pub fn refine_from<const N: usize, const M: usize>(
    chain: &Chain<N>,
    q: [f64; N],
    state: ChainState<N>,
    tolerance: f64,
    max_iterations: usize,
    objective: &impl Objective<N, M>,
) -> Refined<N, M> {
    let (mut q, mut state) = (q, state);
    let mut r = objective.residual(&state.tip);
    let mut cost = norm_sq(&r);
    for _ in 0..max_iterations {
        if cost.is_nan() || cost < tolerance * tolerance {
            break;
        }
        let j = objective.jacobian(&state);
        let mut improved = false;
        // A plain Newton step first (square systems), then the damping ladder (its normal
        // equations are built when first needed).
        let newton = newton_step(&j, &r);
        let ladder = DAMPING_LADDER.iter().skip(usize::from(newton.is_some()));
        let mut normal = None;
        let steps = core::iter::once(newton).chain(ladder.map(|&l| {
            let (jtj, jtr) = normal.get_or_insert_with(|| normal_equations(&j, &r));
            damped_step(jtj, jtr, l)
        }));
        for step in steps {
            let Some(dq) = step else {
                continue;
            };
            let mut candidate = q;
            for (c, d) in candidate.iter_mut().zip(dq) {
                *c += d;
            }
            let candidate = chain.clamp(&candidate);
            let state2 = chain.state(&candidate);
            let r2 = objective.residual(&state2.tip);
            let c2 = norm_sq(&r2);
            if c2 < cost {
                // Less than 1 % progress: an unreachable target's closest point (or a stall)
                // is as good as it gets; stop rather than creep.
                improved = c2 < STALL_RATIO * cost;
                (q, r, state, cost) = (candidate, r2, state2, c2);
                break;
            }
        }
        if !improved {
            break;
        }
    }
    Refined {
        q,
        residual: r,
        state,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_elimination_solves_and_detects_singular() {
        let x = solve_linear([[2.0, 1.0], [1.0, 3.0]], [3.0, 5.0]).unwrap();
        assert!((x[0] - 0.8).abs() < 1e-12 && (x[1] - 1.4).abs() < 1e-12);
        assert!(solve_linear([[1.0, 2.0], [2.0, 4.0]], [1.0, 2.0]).is_none());
    }
}
