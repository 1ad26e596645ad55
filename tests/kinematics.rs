//! Forward → inverse → forward round trips for every limb of every robot, and unreachable targets.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use core::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use proptest::prelude::*;
use upright::kinematics::Chain;

/// Joint angles inside the middle 90 % of every range, from proptest's unit samples.
fn within<const N: usize>(chain: &Chain<N>, unit: &[f64]) -> [f64; N] {
    let mut q = [0.0; N];
    for ((v, s), u) in q.iter_mut().zip(&chain.screws).zip(unit) {
        *v = s.lower_rad + (s.upper_rad - s.lower_rad) * (0.05 + 0.9 * u);
    }
    q
}

fn errors(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        (a.rotation * b.rotation.inverse()).angle(),
    )
}

proptest! {
    // A fixed seed keeps CI deterministic; with random seeds, `PROPTEST_CASES=20000 cargo test
    // --release --test kinematics` passes too (about 6 minutes on 2 cores).
    #![proptest_config(ProptestConfig {
        cases: 300,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_1234),
        ..ProptestConfig::default()
    })]

    #[test]
    fn legs_round_trip(robot in 0usize..3, left in any::<bool>(), unit in proptest::collection::vec(0.0..1.0f64, 6)) {
        let (model, _) = common::load(common::ROBOTS[robot]);
        let leg = if left { &model.kinematics.left_leg } else { &model.kinematics.right_leg };
        let target = leg.forward(&within(leg.chain(), &unit));
        let sol = leg.solve(&target);
        let (dp, dr) = errors(&leg.forward(&sol.q_rad), &target);
        prop_assert!(sol.reachable, "{}: {sol:?}", common::ROBOTS[robot]);
        prop_assert!(dp <= 1e-6 && dr <= 1e-6, "{}: {dp:e} m {dr:e} rad", common::ROBOTS[robot]);
        prop_assert!(leg.chain().violation(&sol.q_rad) == 0.0);
    }

    #[test]
    fn arms_round_trip(robot in 0usize..3, left in any::<bool>(), unit in proptest::collection::vec(0.0..1.0f64, 3)) {
        let (model, _) = common::load(common::ROBOTS[robot]);
        let arm = if left { &model.kinematics.left_arm } else { &model.kinematics.right_arm };
        let target = arm.forward(&within(arm.chain(), &unit));
        let sol = arm.solve(&target);
        let (dp, _) = errors(&arm.forward(&sol.q_rad), &target);
        prop_assert!(sol.reachable && dp <= 1e-6, "{}: {dp:e} m", common::ROBOTS[robot]);
        prop_assert!(arm.chain().violation(&sol.q_rad) == 0.0);
    }

    #[test]
    fn unreachable_targets_are_flagged_and_stay_in_limits(
        robot in 0usize..3,
        x in -1.5..1.5f64, y in -1.5..1.5f64, z in -1.5..1.5f64,
        roll in -3.0..3.0f64, pitch in -1.5..1.5f64, yaw in -3.0..3.0f64,
    ) {
        let (model, _) = common::load(common::ROBOTS[robot]);
        let k = &model.kinematics;
        // Far outside the robot: at least 1 m from the base in some direction.
        let far = Isometry3::from_parts(
            Translation3::new(x.signum() * (1.0 + x.abs()), y, z),
            UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        );
        for leg in [&k.left_leg, &k.right_leg] {
            let sol = leg.solve(&far);
            prop_assert!(!sol.reachable && sol.position_error_m > 0.3);
            prop_assert!(sol.q_rad.iter().all(|v| v.is_finite()) && leg.chain().violation(&sol.q_rad) == 0.0);
        }
        for arm in [&k.left_arm, &k.right_arm] {
            let sol = arm.solve(&far);
            prop_assert!(!sol.reachable && sol.position_error_m > 0.3);
            prop_assert!(sol.q_rad.iter().all(|v| v.is_finite()) && arm.chain().violation(&sol.q_rad) == 0.0);
        }
    }
}

#[test]
fn non_finite_targets_are_unreachable_not_nan() {
    let (model, _) = common::load("wolfgang");
    let mut bad = Isometry3::identity();
    bad.translation.vector.x = f64::NAN;
    let sol = model.kinematics.left_leg.solve(&bad);
    assert!(!sol.reachable);
    assert!(sol.q_rad.iter().all(|v| v.is_finite()));
    let sol = model.kinematics.right_arm.solve(&bad);
    assert!(!sol.reachable && sol.q_rad.iter().all(|v| v.is_finite()));
}

/// Wolfgang's arm stretched sideways lies along its shoulder pitch axis, so the hand position
/// (nearly) leaves that joint free: in a running motion the orientation sets it. bitbots'
/// "hands to the side" (yaw 90°) wants the pitch at −90°, "rotate hands" (then roll −90°) the arm
/// turned a quarter further about itself, to −180°.
#[test]
fn the_orientation_turns_an_arm_stretched_along_its_shoulder_pitch_axis() {
    let (model, _) = common::load("wolfgang");
    let arm = &model.kinematics.left_arm;
    let half_pi = core::f64::consts::FRAC_PI_2;
    let sideways = |roll: f64| {
        arm.from_shoulder(&Isometry3::from_parts(
            Translation3::new(0.0, 0.40, 0.0),
            UnitQuaternion::from_euler_angles(roll, 0.0, half_pi),
        ))
    };
    let track = |mut q: [f64; 3], roll: f64| {
        let mut sol = arm.solve_near(&sideways(roll), &q);
        for _ in 0..100 {
            sol = arm.solve_near(&sideways(roll), &q);
            q = sol.q_rad;
        }
        sol
    };
    // Stretched sideways (0.40 m is beyond reach: the straight arm points at the target), the
    // arm turned to a pitch of −1 rad.
    let side = track([-1.0, -half_pi, -half_pi], 0.0);
    assert!(side.position_error_m < 0.04, "{side:?}");
    assert!((side.q_rad[1] + half_pi).abs() < 0.05, "roll: {side:?}");
    assert!((side.q_rad[0] + half_pi).abs() < 0.1, "pitch: {side:?}");
    assert!(side.orientation_error_rad < 0.1, "{side:?}");
    let rotated = track(side.q_rad, -half_pi);
    assert!(rotated.position_error_m < 0.04, "{rotated:?}");
    assert!(
        (rotated.q_rad[0] + 2.0 * half_pi).abs() < 0.1,
        "pitch: {rotated:?}"
    );
    assert!(rotated.orientation_error_rad < 0.1, "{rotated:?}");
}

#[test]
fn ik_is_deterministic() {
    let (model, _) = common::load("wolfgang");
    let leg = &model.kinematics.left_leg;
    let target = leg.forward(&[0.1, 0.2, 0.5, 1.0, -0.4, 0.05]);
    let a = leg.solve(&target);
    let b = leg.solve(&target);
    assert_eq!(a.q_rad.map(f64::to_bits), b.q_rad.map(f64::to_bits));
}

/// Wolfgang's left hip rolled 90° sideways lines its hip pitch axis up with the yaw axis: the
/// pitch-plane condition that gives the yaw is nearly flat there. In the first pose it has two
/// roots in the range, and the one every start leads to (0.145 rad) puts the ankle pitch beyond
/// its limit; in the second the pitch axis's q = 0 side is the wrong one, and the yaw is a root
/// of the other side's condition only. Stand-alone solves used to stop 2.2 and 2.5 mm off.
#[test]
fn a_leg_rolled_ninety_degrees_sideways_is_solved() {
    let (model, _) = common::load("wolfgang");
    let leg = &model.kinematics.left_leg;
    for q_rad in [
        [1.105, FRAC_PI_2 - 1e-4, 0.5406, -0.05, -1.3305, -1.431],
        [-1.4139, 1.5759, 2.3777, -0.05, -1.3305, -1.431],
    ] {
        let target = leg.forward(&q_rad);
        let sol = leg.solve(&target);
        let (dp, dr) = errors(&leg.forward(&sol.q_rad), &target);
        assert!(
            sol.reachable && dp <= 1e-6 && dr <= 1e-6,
            "{q_rad:?} -> {sol:?}: {dp:e} m {dr:e} rad"
        );
        assert!(leg.chain().violation(&sol.q_rad) == 0.0);
    }
}
