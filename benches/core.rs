//! Criterion benchmarks of the hot paths: pose-spline evaluation, leg and arm IK of the bundled
//! robots, one full engine tick with the stabilizer on, and the `k` crate's Jacobian IK on the
//! same leg targets for comparison (its accuracy is printed before it is timed).
//!
//! The engine tick is timed twice: on a fresh copy of each snapshot in a batch (`tick_*`: the
//! 72 KB engine, most of it the motion plan's splines, is cold in the cache, so the spline
//! lookups miss), and on one resident engine that the snapshot was copied into just before the
//! tick (`tick_*_warm`: cache-resident, as in a loop that ticks the same engine every period).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use k::InverseKinematicsSolver;
use k::nalgebra as kna;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use upright::engine::{Command, Direction, Engine, Input, State};
use upright::joints::{JointArray, Limb};
use upright::kinematics::{Chain, LegIk};
use upright::model::RobotModel;
use upright::motion::{Motion, MotionConfig, MotionParams, StartPose};
use upright::spline::PoseSpline;

const ROBOTS: [&str; 3] = ["wolfgang", "darwin", "sigmaban"];
/// Targets per IK benchmark (a power of two: the index wraps with a mask).
const TARGETS: usize = 256;
/// Control period, ns.
const TICK_NS: u64 = 2_000_000;
/// Error bound for counting an IK answer as a success, m and rad.
const SUCCESS_TOLERANCE: f64 = 1e-6;

fn load(robot: &str) -> (RobotModel, MotionParams) {
    let model = RobotModel::bundled(robot).unwrap_or_else(|e| panic!("{robot}: {e}"));
    let config = MotionConfig::load(&model.dir.join("motions.toml"))
        .unwrap_or_else(|e| panic!("{robot}: {e}"));
    (model, config.params())
}

/// Deterministic pseudo-random number in [0, 1) (64-bit LCG, top 53 bits).
fn unit(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Random joint angles in the middle 60 % of every joint range of `chain`.
fn random_q<const N: usize>(chain: &Chain<N>, seed: &mut u64) -> [f64; N] {
    let mut q = [0.0; N];
    for (v, s) in q.iter_mut().zip(&chain.screws) {
        *v = s.lower_rad + (0.2 + 0.6 * unit(seed)) * (s.upper_rad - s.lower_rad);
    }
    q
}

/// `TARGETS` reachable tip poses from forward kinematics of random joint angles.
fn targets<const N: usize>(chain: &Chain<N>, seed: u64) -> Vec<Isometry3<f64>> {
    let mut seed = seed;
    (0..TARGETS)
        .map(|_| chain.forward(&random_q(chain, &mut seed)))
        .collect()
}

/// The plan-frame start pose of a robot with all joints at zero (clamped to the limits).
fn zero_start_pose(model: &RobotModel) -> StartPose {
    StartPose::from_joints(&model.kinematics, &model.clamp(&JointArray::splat(0.0)))
}

fn bench_spline(c: &mut Criterion) {
    let (model, params) = load("wolfgang");
    let plan = Motion::Front
        .plan(&zero_start_pose(&model), &params)
        .expect("front plan");
    let splines: [PoseSpline; 4] = plan.splines().map(|s| *s);
    let knots: Vec<usize> = splines.iter().map(|s| s.axes()[0].knot_count()).collect();
    let duration = plan.duration_s();
    eprintln!(
        "spline: wolfgang front plan, {duration:.2} s, knots per pose spline (x axis) {knots:?}"
    );
    // Times spread over the whole motion, in a scrambled order so that consecutive calls hit
    // different segments.
    let mut seed = 7;
    let times: Vec<f64> = (0..TARGETS).map(|_| unit(&mut seed) * duration).collect();
    let mut group = c.benchmark_group("spline");
    let mut i = 0;
    group.bench_function("eval_24_scalars", |b| {
        b.iter(|| {
            i = (i + 1) & (TARGETS - 1);
            let t = black_box(times[i]);
            let s = black_box(&splines);
            [
                s[0].position(t),
                s[1].position(t),
                s[2].position(t),
                s[3].position(t),
            ]
        })
    });
    group.finish();
}

fn bench_ik(c: &mut Criterion) {
    let mut group = c.benchmark_group("ik");
    for robot in ROBOTS {
        let (model, _) = load(robot);
        let leg = model.kinematics.left_leg;
        let leg_targets = targets(leg.chain(), 1);
        let mut i = 0;
        group.bench_function(format!("leg_{robot}"), |b| {
            b.iter(|| {
                i = (i + 1) & (TARGETS - 1);
                black_box(&leg).solve(black_box(&leg_targets[i]))
            })
        });
        let arm = model.kinematics.left_arm;
        let arm_targets = targets(arm.chain(), 2);
        let mut i = 0;
        group.bench_function(format!("arm_{robot}"), |b| {
            b.iter(|| {
                i = (i + 1) & (TARGETS - 1);
                black_box(&arm).solve(black_box(&arm_targets[i]))
            })
        });
    }
    group.finish();
}

/// Position and orientation error of `q` (our role order) against `target`, by our FK.
fn leg_error(leg: &LegIk, q: &[f64; 6], target: &Isometry3<f64>) -> (f64, f64) {
    let achieved = leg.forward(q);
    let p = (achieved.translation.vector - target.translation.vector).norm();
    let r = (target.rotation * achieved.rotation.inverse()).angle();
    (p, r)
}

fn report(name: &str, errors: &[(f64, f64)]) {
    let ok = errors
        .iter()
        .filter(|(p, r)| *p <= SUCCESS_TOLERANCE && *r <= SUCCESS_TOLERANCE)
        .count();
    let stats = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[v.len() - 1])
    };
    let (p_med, p_max) = stats(errors.iter().map(|e| e.0).collect());
    let (r_med, r_max) = stats(errors.iter().map(|e| e.1).collect());
    eprintln!(
        "accuracy {name:>20}: {ok}/{} within 1e-6 m and 1e-6 rad; position error median {p_med:.2e} m, max {p_max:.2e} m; \
         orientation error median {r_med:.2e} rad, max {r_max:.2e} rad",
        errors.len()
    );
}

fn to_k(iso: &Isometry3<f64>) -> kna::Isometry3<f64> {
    let t = iso.translation.vector;
    let q = iso.rotation.coords; // [i, j, k, w]
    kna::Isometry3::from_parts(
        kna::Translation3::new(t.x, t.y, t.z),
        kna::UnitQuaternion::from_quaternion(kna::Quaternion::new(q[3], q[0], q[1], q[2])),
    )
}

fn from_k(iso: &kna::Isometry3<f64>) -> Isometry3<f64> {
    let t = iso.translation.vector;
    let q = iso.rotation.coords;
    Isometry3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        UnitQuaternion::from_quaternion(Quaternion::new(q[3], q[0], q[1], q[2])),
    )
}

/// The `k` chain base → left sole of a robot, with the maps between its joint order and ours.
struct KLeg {
    arm: k::SerialChain<f64>,
    /// `k_index[i]` = position in k's joint vector of our i-th leg joint.
    k_index: [usize; 6],
    /// Our base frame expressed in k's root frame (identity if they coincide).
    base_in_k: kna::Isometry3<f64>,
    /// Seed of every solve, in k's joint order.
    neutral_k: Vec<f64>,
}

impl KLeg {
    fn new(model: &RobotModel, leg: &LegIk) -> KLeg {
        let chain = k::Chain::<f64>::from_urdf_file(model.dir.join("robot.urdf")).expect("k: URDF");
        let sole = chain.find_link("l_sole").expect("k: no l_sole link");
        let arm = k::SerialChain::from_end(sole);
        let names: Vec<String> = arm.iter_joints().map(|j| j.name.clone()).collect();
        assert_eq!(names.len(), 6, "k: left-leg chain has joints {names:?}");
        let mut k_index = [0; 6];
        for (slot, role) in k_index.iter_mut().zip(Limb::LeftLeg.roles()) {
            let name = &model.joint_names[*role];
            *slot = names
                .iter()
                .position(|n| n == name)
                .unwrap_or_else(|| panic!("k: joint {name} not in {names:?}"));
        }
        let mut kl = KLeg {
            arm,
            k_index,
            base_in_k: kna::Isometry3::identity(),
            neutral_k: vec![0.0; 6],
        };
        // Base offset from q = 0, then checked on random poses.
        let zero = [0.0; 6];
        kl.set(&zero);
        kl.base_in_k = kl.arm.end_transform() * to_k(&leg.forward(&zero)).inverse();
        let mut seed = 99;
        for _ in 0..16 {
            let q = random_q(leg.chain(), &mut seed);
            kl.set(&q);
            let ours = leg.forward(&q);
            let theirs = from_k(&(kl.base_in_k.inverse() * kl.arm.end_transform()));
            let gap = (ours.translation.vector - theirs.translation.vector).norm()
                + (ours.rotation * theirs.rotation.inverse()).angle();
            assert!(
                gap < 1e-9,
                "k and our forward kinematics disagree by {gap:e}"
            );
        }
        let mid: [f64; 6] = std::array::from_fn(|i| leg.chain().screws[i].mid_rad());
        kl.neutral_k = kl.to_k_order(&mid);
        kl
    }

    fn to_k_order(&self, q: &[f64; 6]) -> Vec<f64> {
        let mut out = vec![0.0; 6];
        for (v, &ki) in q.iter().zip(&self.k_index) {
            out[ki] = *v;
        }
        out
    }

    fn set(&self, q: &[f64; 6]) {
        self.arm
            .set_joint_positions(&self.to_k_order(q))
            .expect("k: set joints");
    }

    fn q_ours(&self) -> [f64; 6] {
        let qk = self.arm.joint_positions();
        std::array::from_fn(|i| qk[self.k_index[i]])
    }

    /// Seeds from the neutral pose and solves; the target is in k's root frame.
    fn solve(&self, solver: &k::JacobianIkSolver<f64>, target_k: &kna::Isometry3<f64>) -> bool {
        self.arm.set_joint_positions_unchecked(&self.neutral_k);
        solver.solve(&self.arm, target_k).is_ok()
    }
}

/// k's stopping tolerances (position m, orientation rad): its usual 1e-6, and 1e-10, nearer our
/// accuracy (about 1e-13 m), at which it still converges where it does at 1e-6.
const K_TOLERANCES: [(&str, f64); 2] = [("", 1e-6), ("_tol1e-10", 1e-10)];

fn bench_k_leg(c: &mut Criterion) {
    let mut group = c.benchmark_group("ik");
    for robot in ROBOTS {
        let (model, _) = load(robot);
        let leg = model.kinematics.left_leg;
        let leg_targets = targets(leg.chain(), 1);
        let kl = KLeg::new(&model, &leg);
        let k_targets: Vec<kna::Isometry3<f64>> =
            leg_targets.iter().map(|t| kl.base_in_k * to_k(t)).collect();
        let ours: Vec<(f64, f64)> = leg_targets
            .iter()
            .map(|t| leg_error(&leg, &leg.solve(t).q_rad, t))
            .collect();
        report(&format!("{robot} ours"), &ours);
        for (suffix, tolerance) in K_TOLERANCES {
            let solver = k::JacobianIkSolver::new(tolerance, tolerance, 0.5, 100);
            let mut converged = 0;
            let theirs: Vec<(f64, f64)> = leg_targets
                .iter()
                .zip(&k_targets)
                .map(|(t, tk)| {
                    converged += usize::from(kl.solve(&solver, tk));
                    leg_error(&leg, &kl.q_ours(), t)
                })
                .collect();
            eprintln!(
                "accuracy: {robot} left leg, {TARGETS} targets; k (tolerance {tolerance:e}) reported convergence on {converged}/{TARGETS}"
            );
            report(&format!("{robot} k {tolerance:e}"), &theirs);
            let mut i = 0;
            group.bench_function(format!("leg_{robot}_k_jacobian{suffix}"), |b| {
                b.iter(|| {
                    i = (i + 1) & (TARGETS - 1);
                    black_box(kl.solve(&solver, black_box(&k_targets[i])))
                })
            });
        }
    }
    group.finish();
}

/// Engine snapshots taken before every 4th stabilized tick of `commands` run one after the
/// other from `joints` (each command once the previous motion has ended). The trunk is fed as
/// `lying` until the first stabilized phase, then slightly off upright; measured joints track
/// the goals.
fn stabilized_snapshots(
    model: &RobotModel,
    params: MotionParams,
    joints: JointArray<f64>,
    lying: UnitQuaternion<f64>,
    commands: &[Command],
) -> Vec<(Engine, Input)> {
    let imu = model.kinematics.imu_in_base.rotation;
    let input = |t_ns: u64, trunk: UnitQuaternion<f64>, joints: JointArray<f64>| Input {
        t_ns,
        joints_rad: joints,
        imu_orientation: trunk * imu,
        imu_angular_velocity_rad_s: Vector3::new(0.01, -0.02, 0.005),
    };
    let tilted = UnitQuaternion::from_euler_angles(0.03, 0.08, 0.0);
    let mut engine = Engine::new(model, params);
    engine.tick(&input(0, lying, joints));
    let mut snapshots: Vec<(Engine, Input)> = Vec::new();
    let (mut t, mut measured, mut n, mut trunk) = (TICK_NS, joints, 0, lying);
    for (k, command) in commands.iter().enumerate() {
        engine.command(*command).expect("command accepted");
        loop {
            let stabilized = engine.output().stabilizer.active;
            if stabilized {
                trunk = tilted;
            }
            let inp = input(t, trunk, measured);
            if stabilized && n % 4 == 0 && k + 1 == commands.len() {
                snapshots.push((engine.clone(), inp));
            }
            n += usize::from(stabilized);
            let out = *engine.tick(&inp);
            measured = out.goals_rad;
            t += TICK_NS;
            if !matches!(out.state, State::StandingUp | State::SittingDown) {
                break;
            }
            assert!(t < 60_000_000_000, "motion never ends");
        }
    }
    // Keep only snapshots whose next tick runs the stabilizer and stays within the motion.
    snapshots.retain(|(e, inp)| {
        let mut e = e.clone();
        let out = e.tick(inp);
        out.stabilizer.active && matches!(out.state, State::StandingUp | State::SittingDown)
    });
    assert!(
        snapshots.len() > 10,
        "too few stabilized ticks: {}",
        snapshots.len()
    );
    snapshots
}

fn bench_engine(c: &mut Criterion) {
    let (model, params) = load("wolfgang");
    let lying = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), core::f64::consts::FRAC_PI_2);
    let stance = Engine::new(&model, params).stance_joints();
    let cases = [
        (
            "tick_front_stabilized_wolfgang",
            stabilized_snapshots(
                &model,
                params,
                stance,
                lying,
                &[Command::StandUp(Direction::Front)],
            ),
        ),
        (
            "tick_rise_stabilized_wolfgang",
            stabilized_snapshots(
                &model,
                params,
                stance,
                UnitQuaternion::identity(),
                &[Command::SitDown, Command::Rise],
            ),
        ),
    ];
    let mut group = c.benchmark_group("engine");
    for (name, snapshots) in &cases {
        eprintln!(
            "engine: {name}: {} snapshots (engine {} bytes)",
            snapshots.len(),
            size_of::<Engine>()
        );
        let mut i = 0;
        group.bench_function(*name, |b| {
            b.iter_batched_ref(
                || {
                    i = (i + 1) % snapshots.len();
                    snapshots[i].clone()
                },
                |(e, inp)| e.tick(black_box(inp)).goals_rad,
                BatchSize::SmallInput,
            )
        });
        let mut resident = snapshots[0].clone();
        group.bench_function(format!("{name}_warm"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    i = (i + 1) % snapshots.len();
                    resident.clone_from(&snapshots[i]);
                    let (e, inp) = &mut resident;
                    let start = Instant::now();
                    black_box(e.tick(black_box(inp)).goals_rad);
                    total += start.elapsed();
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_spline, bench_ik, bench_k_leg, bench_engine);
criterion_main!(benches);
