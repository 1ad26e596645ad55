//! Scenario runs are deterministic: the same robot, parameters and options give bit-identical
//! traces and outcomes; another seed gives another run. Every robot stands up from front and
//! back on flat ground; Wolfgang's lower hand pushing off rolls a side fall onto its back;
//! the time to stand ends when the robot stands; the outcome reports the legs' IK misses and the
//! bodies that touched; a robot that falls back
//! in its squat starts again; a robot standing on terrain comes to rest.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use upright::sim::scenario::{Fall, Outcome, ScenarioOptions, TraceRow, run};

#[test]
fn same_scenario_twice_gives_identical_traces() {
    let (model, motions) = common::load("darwin");
    let mut opts = ScenarioOptions::randomized(Fall::Back, 7);
    opts.settle_s = 0.5;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let oa = run(&model, &motions.params(), &opts, Some(&mut a)).unwrap();
    let ob = run(&model, &motions.params(), &opts, Some(&mut b)).unwrap();
    assert_eq!(oa, ob);
    assert!(!a.is_empty());
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "traces differ");
    opts.world.seed = 8;
    let mut c = Vec::new();
    run(&model, &motions.params(), &opts, Some(&mut c)).unwrap();
    assert_ne!(
        format!("{a:?}"),
        format!("{c:?}"),
        "another seed must give another run"
    );
}

#[test]
fn bad_options_are_refused() {
    let (model, motions) = common::load("darwin");
    let opts = ScenarioOptions {
        control_rate_hz: 333.0,
        ..ScenarioOptions::default()
    };
    let e = run(&model, &motions.params(), &opts, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("control_rate_hz"), "{e}");
}

/// The default options for a `fall` on seed `seed`'s 1 cm random terrain.
fn on_terrain(fall: Fall, seed: u64) -> ScenarioOptions {
    let mut opts = ScenarioOptions {
        fall,
        ..ScenarioOptions::default()
    };
    opts.world.seed = seed;
    opts.world.terrain_amplitude_m = 0.01;
    opts
}

/// One attempt of `robot` after a `fall`, with the default options.
fn attempt(robot: &str, fall: Fall) -> Outcome {
    attempt_traced(robot, fall, None)
}

/// [`attempt`], writing every tick into `trace`.
fn attempt_traced(robot: &str, fall: Fall, trace: Option<&mut Vec<TraceRow>>) -> Outcome {
    let (model, motions) = common::load(robot);
    let opts = ScenarioOptions {
        fall,
        ..ScenarioOptions::default()
    };
    run(&model, &motions.params(), &opts, trace).unwrap()
}

/// Every robot stands up from its front and from its back on flat ground (default seed), with
/// the motion for the way it lies, in well under the 10 s an attempt may take.
#[test]
fn every_robot_stands_up_from_the_front_and_the_back_on_flat_ground() {
    use upright::motion::Motion;
    for robot in ["wolfgang", "darwin", "sigmaban"] {
        for (fall, motion) in [(Fall::Front, Motion::Front), (Fall::Back, Motion::Back)] {
            let out = attempt(robot, fall);
            assert!(out.success, "{robot} {fall:?}: {out:?}");
            assert_eq!(out.motion, Some(motion), "{robot} {fall:?}: {out:?}");
            assert!(out.time_to_stand_s < 5.0, "{robot} {fall:?}: {out:?}");
        }
    }
}

/// The time to stand ends when the robot stands, not when its trunk stops turning: Wolfgang's
/// back motion keeps its trunk nearly still through the squat and the slow rise, and the time
/// is the first tick of the standing stretch that confirmed the success (the motion finished,
/// the base at standing height), as the daemon's supervisor reports it.
#[test]
fn the_time_to_stand_ends_when_the_robot_stands_not_when_its_trunk_stops_turning() {
    use upright::engine::State;
    let mut trace = Vec::new();
    let out = attempt_traced("wolfgang", Fall::Back, Some(&mut trace));
    assert!(out.success, "{out:?}");
    let (_, motions) = common::load("wolfgang");
    let stance_m = motions.params().stance.trunk_height_m;
    let finished = trace.iter().find(|r| r.state == State::Standing).unwrap();
    let rise_start = trace.iter().find(|r| r.phase == "rise").unwrap();
    assert!(rise_start.base_height_m < 0.8 * stance_m, "{rise_start:?}");
    assert!(out.time_to_stand_s >= finished.t_s, "{out:?} {finished:?}");
    let at = trace
        .iter()
        .find(|r| (r.t_s - out.time_to_stand_s).abs() < 1e-9)
        .unwrap();
    assert_eq!(at.state, State::Standing, "{at:?}");
    assert!(at.base_height_m >= 0.8 * stance_m, "{at:?}");
}

#[test]
fn the_outcome_reports_leg_misses_and_the_bodies_that_touched() {
    let mut trace = Vec::new();
    let out = attempt_traced("wolfgang", Fall::Back, Some(&mut trace));
    assert!(out.success, "{out:?}");
    assert_eq!(out.self_collision_ticks, 0, "{out:?}");
    assert!(out.self_collision_bodies.is_empty(), "{out:?}");
    // The deepest squat asks the legs for a few mm more than their range gives: the outcome
    // reports the largest per-tick miss, and a miss below the out-of-reach limit is not counted
    // as unreachable. The legs move into the squat over full_squat_hands and full_squat_legs
    // (no leg keyframe between them), so the miss lies in one of the two.
    let worst = trace
        .iter()
        .max_by(|a, b| a.leg_ik_error_m.total_cmp(&b.leg_ik_error_m))
        .unwrap();
    assert_eq!(out.max_leg_ik_error_m, worst.leg_ik_error_m, "{out:?}");
    assert!(out.max_leg_ik_error_m > 1e-3, "{out:?}");
    assert!(
        matches!(worst.phase, "full_squat_hands" | "full_squat_legs"),
        "{worst:?}"
    );
    assert_eq!(out.longest_ik_unreachable_s, 0.0, "{out:?}");
    // Lying on its side, the upper leg rests on the lower one.
    let out = attempt("wolfgang", Fall::Right);
    let (model, _) = common::load("wolfgang");
    assert!(out.self_collision_ticks > 0, "{out:?}");
    assert!(out.self_collision_bodies.len() >= 2, "{out:?}");
    for name in &out.self_collision_bodies {
        assert!(
            model.urdf.links.iter().any(|l| &l.name == name),
            "{name} is not a link of the robot"
        );
    }
}

/// Wolfgang lying on its left side on seed 37's 1 cm terrain. With the hand pressing the ground
/// ahead of the belly, the first roll tips it onto its back and the back motion stands it up;
/// with the lower hand along the body during the roll (the push pose at that hand's old place),
/// the roll leaves it on its side, and the engine has to roll it again.
#[test]
fn the_lower_hand_pushing_off_rolls_a_side_fall_onto_the_back_in_one_roll() {
    let (model, mut motions) = common::load("wolfgang");
    let opts = on_terrain(Fall::Left, 37);
    let pushing = run(&model, &motions.params(), &opts, None).unwrap();
    assert!(pushing.success, "{pushing:?}");
    assert_eq!(pushing.motion, Some(upright::motion::Motion::Back));
    assert_eq!(pushing.side_rolls, 1, "{pushing:?}");
    assert_eq!(pushing.replans, 0, "{pushing:?}");
    let arm_m = motions.params().stance.arm_extended_length_m;
    for (key, value_m) in [
        ("roll_push_x_m", 0.0),
        ("roll_push_y_m", 0.25 * arm_m),
        ("roll_push_z_m", -arm_m),
    ] {
        motions.set("side", key, value_m).unwrap();
    }
    let along_body = run(&model, &motions.params(), &opts, None).unwrap();
    assert!(along_body.side_rolls >= 2, "{along_body:?}");
}

/// Darwin stands up from the front on seed 36's 1 cm terrain and then stands still. With rapier's
/// contact recycling on, its feet chattered on the height field (|ω| 0.05–0.3 rad/s) and the
/// attempt timed out standing.
#[test]
fn a_robot_standing_on_terrain_comes_to_rest() {
    let (model, motions) = common::load("darwin");
    let opts = on_terrain(Fall::Front, 36);
    let out = run(&model, &motions.params(), &opts, None).unwrap();
    assert!(out.success, "{out:?}");
    assert_eq!(out.replans, 0, "{out:?}");
    assert!(out.time_to_stand_s < 6.0, "{out:?}");
}

/// Darwin on seed 6's 1 cm terrain falls back in its squat (the push does not carry the trunk
/// over the feet; which seeds do moves with every change to the motion or the IK). As a single
/// attempt that is a failure; with the default re-plan the engine starts the back motion again
/// from where the robot lies, and it stands up within the 10 s.
#[test]
fn a_robot_that_falls_back_in_its_squat_starts_again_and_stands_up() {
    let (model, motions) = common::load("darwin");
    let mut opts = on_terrain(Fall::Back, 6);
    opts.fall_back_replans = 0;
    let single = run(&model, &motions.params(), &opts, None).unwrap();
    assert!(!single.success, "{single:?}");
    assert_eq!(single.replans, 0);
    opts.fall_back_replans = upright::engine::FALL_BACK_REPLANS;
    let again = run(&model, &motions.params(), &opts, None).unwrap();
    assert!(again.success, "{again:?}");
    assert_eq!(again.replans, 1, "{again:?}");
    assert_eq!(again.motion, Some(upright::motion::Motion::Back));
    // The failed push took about 2 s and the whole back motion takes about 2.9 s more.
    assert!(
        again.time_to_stand_s > 4.5 && again.time_to_stand_s < 10.0,
        "{again:?}"
    );
}
