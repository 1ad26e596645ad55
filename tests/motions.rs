//! Every motion of every robot, run through the engine from the robot's measured pose: goals are
//! finite, within joint limits and never faster than their servos' no-load speed over the whole
//! motion; standing and seated poses are reached; the hands of the symmetric motions move as
//! mirror images at any control rate, and Darwin's joint goals do to rounding.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use nalgebra::UnitQuaternion;
use upright::engine::{Command, Engine, State, Stiffness};
use upright::joints::{JointArray, Limb, Role};
use upright::model::RobotModel;
use upright::motion::{Motion, MotionConfig};

const TICK_NS: u64 = 2_000_000;

fn command_for(m: Motion) -> Command {
    match m {
        Motion::Rise => Command::Rise,
        Motion::Descend => Command::SitDown,
        Motion::Walkready => Command::Walkready,
        _ => Command::StandUp(common::direction(m)),
    }
}

/// An engine that has seen one tick lying as `lies` says (at the stance) and been given
/// `command`; with the trunk orientation and the joints it saw.
fn started_engine(
    model: &RobotModel,
    motions: &MotionConfig,
    lies: Motion,
    command: Command,
) -> (Engine, UnitQuaternion<f64>, JointArray<f64>) {
    let mut engine = Engine::new(model, motions.params());
    // The trunk reads lying throughout these tests, which a stand-up in its squat takes for
    // a fall back (see the re-plan test below).
    engine.set_fall_back_replans(0);
    let trunk = common::lying_orientation(lies);
    let joints = engine.stance_joints();
    engine.tick(&common::input(model, 0, joints, trunk));
    engine.command(command).unwrap();
    (engine, trunk, joints)
}

#[test]
fn every_motion_gives_finite_in_limit_goals() {
    for robot in common::ROBOTS {
        let (model, motions) = common::load(robot);
        for motion in Motion::ALL {
            let (mut engine, trunk, joints) =
                started_engine(&model, &motions, motion, command_for(motion));
            let mut t = TICK_NS;
            let mut worst_leg = 0.0_f64;
            let mut worst_arm = 0.0_f64;
            let mut worst_phase = "";
            // A side roll goes on with two more rolls and then the back motion here (the trunk
            // still reads a side).
            let side = matches!(motion, Motion::SideLeft | Motion::SideRight);
            let mut rolled = false;
            let mut previous = joints;
            loop {
                let out = *engine.tick(&common::input(&model, t, joints, trunk));
                if out.motion != Some(motion) {
                    assert!(side && out.motion == Some(Motion::Back), "{out:?}");
                    rolled = true;
                }
                assert_eq!(out.stiffness, Stiffness::Full);
                for r in Role::ALL {
                    let g = out.goals_rad[r];
                    let l = model.limits[r];
                    assert!(
                        g.is_finite() && g >= l.lower_rad && g <= l.upper_rad,
                        "{robot} {motion:?} {r:?} = {g}"
                    );
                    // No goal jumps: at most the servo's no-load speed over one tick. (A plan
                    // starts from the measured joints, which here stay at the stance.)
                    let step = if out.motion_time_s > 0.0 {
                        (g - previous[r]).abs()
                    } else {
                        0.0
                    };
                    let allowed = model.servos[r].no_load_speed_rad_s * TICK_NS as f64 * 1e-9;
                    assert!(
                        step <= allowed * (1.0 + 1e-9),
                        "{robot} {motion:?} {r:?} moves {step} rad in one tick ({}), {allowed} allowed",
                        out.phase_name
                    );
                }
                previous = out.goals_rad;
                if out.ik.leg_position_error_m > worst_leg {
                    worst_phase = out.phase_name;
                }
                worst_leg = worst_leg.max(out.ik.leg_position_error_m);
                worst_arm = worst_arm.max(out.ik.arm_position_error_m);
                if out.state != State::StandingUp && out.state != State::SittingDown {
                    break;
                }
                t += TICK_NS;
                assert!(t < 30_000_000_000, "{robot} {motion:?} never ends");
            }
            assert_eq!(rolled, side, "{robot} {motion:?}");
            let duration = engine.plan().unwrap().duration_s();
            println!(
                "{robot:9} {:9} {duration:5.2} s  worst IK error: legs {:.2} mm (in {worst_phase}), arms {:.1} mm",
                motion.name(),
                worst_leg * 1e3,
                worst_arm * 1e3
            );
            // The stand-up keyframes still carry the reference robot's parameters, some of which
            // ask for more than the joints allow (bitbots relied on BioIK's approximate answers);
            // the standing and seated poses must be reached exactly.
            if matches!(motion, Motion::Rise | Motion::Descend | Motion::Walkready) {
                assert!(
                    worst_leg < 1e-6,
                    "{robot} {motion:?}: leg targets missed by {:.3} mm",
                    worst_leg * 1e3
                );
            }
        }
    }
}

/// A side motion is the roll only; the stand-up goes on with the motion for the way the IMU
/// says the robot lies once the roll has ended (front or back), from the same tick on.
#[test]
fn a_side_roll_continues_with_the_motion_for_how_the_robot_lies_after_it() {
    let (model, motions) = common::load("wolfgang");
    for (lies, expected) in [(Motion::Front, Motion::Front), (Motion::Back, Motion::Back)] {
        let (mut engine, trunk, joints) = started_engine(
            &model,
            &motions,
            lies,
            Command::StandUp(upright::engine::Direction::Left),
        );
        let mut t = TICK_NS;
        let first = *engine.tick(&common::input(&model, t, joints, trunk));
        assert_eq!(first.motion, Some(Motion::SideLeft));
        let roll_s = engine.plan().unwrap().duration_s();
        let mut switched_at_s = None;
        while t < 30_000_000_000 {
            t += TICK_NS;
            let out = *engine.tick(&common::input(&model, t, joints, trunk));
            assert_eq!(out.state, State::StandingUp, "{out:?}");
            if out.motion != Some(Motion::SideLeft) {
                assert_eq!(out.motion, Some(expected), "lying {lies:?}");
                assert!(
                    out.motion_time_s < 0.01,
                    "the next motion starts at its beginning"
                );
                switched_at_s = Some((t - TICK_NS) as f64 * 1e-9);
                break;
            }
        }
        let at = switched_at_s.expect("the roll never ended");
        assert!(
            (at - roll_s).abs() < 0.01,
            "switched at {at} s, roll lasts {roll_s} s"
        );
    }
}

/// A roll that leaves the robot on its side is followed by another roll, at most
/// `EXTRA_SIDE_ROLLS` more, and then by the back motion; the output counts the rolls, and a new
/// stand-up command allows the extra rolls again.
#[test]
fn a_robot_still_on_its_side_after_a_roll_rolls_again_then_runs_the_back_motion() {
    let (model, motions) = common::load("wolfgang");
    let side = Motion::SideRight;
    let stand_up = Command::StandUp(upright::engine::Direction::Auto);
    let (mut engine, trunk, joints) = started_engine(&model, &motions, side, stand_up);
    let expected: Vec<Option<Motion>> = std::iter::repeat_n(
        Some(side),
        1 + usize::from(upright::engine::EXTRA_SIDE_ROLLS),
    )
    .chain([Some(Motion::Back)])
    .collect();
    let mut t = 0;
    for attempt in 0..2 {
        if attempt > 0 {
            engine.command(stand_up).unwrap();
        }
        // Each plan that starts, in order (a new plan starts at motion time 0).
        let mut motions_run = Vec::new();
        let mut rolls_counted = Vec::new();
        loop {
            t += TICK_NS;
            let out = *engine.tick(&common::input(&model, t, joints, trunk));
            if out.state != State::StandingUp {
                break;
            }
            if out.motion_time_s < 0.001 || motions_run.last() != Some(&out.motion) {
                motions_run.push(out.motion);
                rolls_counted.push(out.side_rolls);
            }
            assert!(t < 120_000_000_000, "the stand-up never ends");
        }
        assert_eq!(motions_run, expected, "attempt {attempt}");
        // 1, 2, … while rolling; the back motion keeps the count of the rolls before it.
        let rolls = 1 + upright::engine::EXTRA_SIDE_ROLLS;
        let expected_counts: Vec<u8> = (1..=rolls).chain([rolls]).collect();
        assert_eq!(rolls_counted, expected_counts, "attempt {attempt}");
    }
}

/// A front or back stand-up that finds the robot lying again in a stabilized phase (the squat
/// or the rise) starts the motion for the way it lies then, from that tick on, as often as its
/// re-plan budget allows; then it runs its motion to the end. With no budget it never does.
#[test]
fn a_stand_up_lying_again_in_its_squat_starts_over_as_often_as_allowed() {
    let (model, motions) = common::load("darwin");
    for (lies, budget) in [(Motion::Back, 0u8), (Motion::Back, 2), (Motion::Front, 1)] {
        let (mut engine, trunk, joints) = started_engine(&model, &motions, lies, command_for(lies));
        engine.set_fall_back_replans(budget);
        let mut t = 0;
        let mut starts = Vec::new();
        let mut last_phase_stabilized = false;
        loop {
            t += TICK_NS;
            let out = *engine.tick(&common::input(&model, t, joints, trunk));
            if out.state != State::StandingUp {
                break;
            }
            assert_eq!(out.motion, Some(lies));
            if out.motion_time_s == 0.0 {
                starts.push((t, out.replans));
                // A re-plan happens at the first stabilized tick of the plan before.
                if starts.len() > 1 {
                    assert!(
                        last_phase_stabilized,
                        "{lies:?}: re-planned outside the squat"
                    );
                }
            }
            let plan = engine.plan().unwrap();
            last_phase_stabilized = plan
                .phases()
                .iter()
                .position(|p| p.stabilized)
                .is_some_and(|first| out.phase + 1 >= first);
            assert!(t < 60_000_000_000, "the stand-up never ends");
        }
        let replans: Vec<u8> = starts.iter().map(|&(_, n)| n).collect();
        let expected: Vec<u8> = (0..=budget).collect();
        assert_eq!(replans, expected, "{lies:?} with {budget} re-plans");
        assert_eq!(engine.output().replans, budget);
        assert_eq!(engine.output().state, State::Standing);
        // A new command has the whole budget again.
        engine.command(command_for(lies)).unwrap();
        engine.tick(&common::input(&model, t + TICK_NS, joints, trunk));
        assert_eq!(engine.output().replans, 0);
    }
}

/// The front and back motions are symmetric, so the hands must move as mirror images, at any
/// control rate. Where the arm's position leaves a joint free (a stretched arm), the orientation
/// decides it, and a target half a turn from the current pose is a tie that numerical noise broke
/// differently for the two arms: Wolfgang's front at 100 Hz swung one arm the long way round
/// (hands 0.35 m from mirror images). What remains are different closest points where a target
/// is out of reach (up to 8 cm).
#[test]
fn the_hands_of_the_symmetric_motions_move_as_mirror_images_at_any_control_rate() {
    for robot in common::ROBOTS {
        let (model, motions) = common::load(robot);
        for motion in [Motion::Front, Motion::Back] {
            for rate_hz in [100u64, 200, 500] {
                let tick_ns = 1_000_000_000 / rate_hz;
                let (mut engine, trunk, joints) =
                    started_engine(&model, &motions, motion, command_for(motion));
                let (mut worst_m, mut worst_phase) = (0.0_f64, "");
                let mut t = tick_ns;
                loop {
                    let out = *engine.tick(&common::input(&model, t, joints, trunk));
                    if out.state != State::StandingUp {
                        break;
                    }
                    let f = model.kinematics.frames(&out.goals_rad);
                    let (l, r) = (
                        f.left_hand.translation.vector,
                        f.right_hand.translation.vector,
                    );
                    let gap_m = (l - nalgebra::Vector3::new(r.x, -r.y, r.z)).norm();
                    if gap_m > worst_m {
                        (worst_m, worst_phase) = (gap_m, out.phase_name);
                    }
                    t += tick_ns;
                    assert!(t < 30_000_000_000, "{robot} {motion:?} never ends");
                }
                println!(
                    "{robot:9} {:6} {rate_hz:3} Hz: hands at most {:.1} mm from mirror images ({worst_phase})",
                    motion.name(),
                    worst_m * 1e3
                );
                assert!(
                    worst_m < 0.1,
                    "{robot} {motion:?} at {rate_hz} Hz: the hands are {:.0} mm from mirror images in {worst_phase}",
                    worst_m * 1e3
                );
            }
        }
    }
}

/// The speed limit holds a goal back; it must not steer the IK. Each tick's IK starts from the
/// last tick's IK solution, so with servos too fast to limit anything the goals are the IK's
/// solutions, and with the real servos they must be exactly those solutions followed at the
/// servos' no-load speed. (When the IK started from the limited goals, a held-back arm goal
/// reversed by a full speed step from tick to tick: Sigmaban's front shoulders 121-166 times.)
#[test]
fn the_speed_limit_holds_goals_back_without_steering_the_ik() {
    let mut held_back_anywhere = 0;
    for robot in common::ROBOTS {
        let (model, motions) = common::load(robot);
        let mut unlimited = model.clone();
        for servo in unlimited.servos.0.iter_mut() {
            servo.no_load_speed_rad_s = 1e9;
        }
        for motion in [Motion::Front, Motion::Back] {
            let (mut limited_engine, trunk, joints) =
                started_engine(&model, &motions, motion, command_for(motion));
            let (mut free_engine, _, _) =
                started_engine(&unlimited, &motions, motion, command_for(motion));
            let (mut held_back_ticks, mut t) = (0, TICK_NS);
            let mut previous = model.clamp(&joints);
            loop {
                let input = common::input(&model, t, joints, trunk);
                let limited = *limited_engine.tick(&input);
                let free = *free_engine.tick(&input);
                if limited.state != State::StandingUp {
                    break;
                }
                for r in Role::ALL {
                    let step = model.servos[r].no_load_speed_rad_s * TICK_NS as f64 * 1e-9;
                    let expected = free.goals_rad[r].clamp(previous[r] - step, previous[r] + step);
                    assert!(
                        (limited.goals_rad[r] - expected).abs() < 1e-12,
                        "{robot} {motion:?} {r:?} at {:.3} s ({}): goal {:.6} rad ({:.1e} off), the \
                         IK's {:.6} followed at the servo's speed from {:.6} is {expected:.6}",
                        t as f64 * 1e-9,
                        limited.phase_name,
                        limited.goals_rad[r],
                        limited.goals_rad[r] - expected,
                        free.goals_rad[r],
                        previous[r]
                    );
                    if expected != free.goals_rad[r] {
                        held_back_ticks += 1;
                    }
                }
                previous = limited.goals_rad;
                t += TICK_NS;
                assert!(t < 30_000_000_000, "{robot} {motion:?} never ends");
            }
            println!(
                "{robot:9} {:6}: {held_back_ticks} joint-ticks held back",
                motion.name()
            );
            held_back_anywhere += held_back_ticks;
        }
    }
    // The comparison means something only where the limit holds goals back (each of these
    // motions has some: 450-3316 joint-ticks).
    assert!(held_back_anywhere > 0, "no goal was ever held back");
}

/// Where a hand target is out of reach, the arm IK must settle on one compromise, not alternate
/// between two: Darwin's front motion reaches for a point 60 mm beyond the hand near the
/// shoulder pitch axis, and its IK sent that joint between 0.3 and 0.6 rad on alternate ticks
/// for 0.1 s, a 250 Hz vibration a servo would try to follow. With servos too fast to hold
/// anything back the goals are the IK's solutions. A flip is a step of more than 10 mrad one way
/// and straight back on the next tick (a smooth motion reverses through zero speed; 10 mrad per
/// 2 ms tick is 5 rad/s); a joint may flip on at most `MAX_FLIP_RUN` ticks in a row.
#[test]
fn arm_goals_do_not_alternate_where_the_hand_target_is_out_of_reach() {
    const FLIP_RAD: f64 = 0.01;
    const MAX_FLIP_RUN: usize = 4;
    let mut sustained = Vec::new();
    for robot in common::ROBOTS {
        let (mut model, motions) = common::load(robot);
        for servo in model.servos.0.iter_mut() {
            servo.no_load_speed_rad_s = 1e9;
        }
        for motion in [Motion::Front, Motion::Back] {
            let (mut engine, trunk, joints) =
                started_engine(&model, &motions, motion, command_for(motion));
            let (mut t, mut last) = (TICK_NS, [model.clamp(&joints); 2]);
            let mut run = JointArray::splat(0_usize);
            let mut longest = 0;
            while engine.tick(&common::input(&model, t, joints, trunk)).state == State::StandingUp {
                let now = engine.output().goals_rad;
                for &r in [Limb::LeftArm, Limb::RightArm]
                    .iter()
                    .flat_map(|l| l.roles())
                {
                    let (before, step) = (last[1][r] - last[0][r], now[r] - last[1][r]);
                    let flip =
                        before.abs() > FLIP_RAD && step.abs() > FLIP_RAD && before * step < 0.0;
                    run[r] = if flip { run[r] + 1 } else { 0 };
                    if run[r] > MAX_FLIP_RUN {
                        sustained.push(format!(
                            "{robot} {motion:?} {r:?} at {:.3} s",
                            t as f64 * 1e-9
                        ));
                    }
                    longest = longest.max(run[r]);
                }
                last = [last[1], now];
                t += TICK_NS;
                assert!(t < 30_000_000_000, "{robot} {motion:?} never ends");
            }
            println!(
                "{robot:9} {:6}: longest run of flips {longest}",
                motion.name()
            );
        }
    }
    assert!(
        sustained.is_empty(),
        "arm goals alternating for long: {sustained:?}"
    );
}

/// Darwin-OP's kinematics are exact mirror images and the engine narrows its joint ranges to
/// mirror images (`RobotModel::motion_limits`), so every joint goal of its front and back
/// motions must mirror its partner's. With the published ranges, which do not mirror, the back
/// motion's elbows ended 1.34 rad from mirror images. The bound allows rounding, not another
/// branch: each tick's IK starts from the last tick's solution, so the two chains' rounding differences
/// add up over a motion (up to 3.7e-9 rad in the back motion's rise, where the targets are 0.7 mm
/// out of reach in this test's lying-trunk input).
#[test]
fn darwins_symmetric_motions_have_mirror_image_joint_goals() {
    let (model, motions) = common::load("darwin");
    let pairs: Vec<(Role, Role, f64)> = [
        (Limb::LeftLeg, Limb::RightLeg),
        (Limb::LeftArm, Limb::RightArm),
    ]
    .into_iter()
    .flat_map(|(l, r)| l.roles().iter().copied().zip(r.roles().iter().copied()))
    .map(|(l, r)| {
        let same = model.motion_limits[l].lower_rad == model.motion_limits[r].lower_rad;
        (l, r, if same { 1.0 } else { -1.0 })
    })
    .collect();
    for motion in [Motion::Front, Motion::Back] {
        let (mut engine, trunk, joints) =
            started_engine(&model, &motions, motion, command_for(motion));
        let mut t = TICK_NS;
        loop {
            let out = *engine.tick(&common::input(&model, t, joints, trunk));
            if out.state != State::StandingUp {
                break;
            }
            for &(l, r, sign) in &pairs {
                let (gl, gr) = (out.goals_rad[l], out.goals_rad[r]);
                assert!(
                    (gl - sign * gr).abs() < 1e-8,
                    "{motion:?} at {:.3} s ({}): {l:?} {gl:.6} rad, {r:?} {gr:.6} rad",
                    t as f64 * 1e-9,
                    out.phase_name
                );
            }
            t += TICK_NS;
            assert!(t < 30_000_000_000, "{motion:?} never ends");
        }
    }
}

/// A leg counts as out of reach (what the watchdog and the simulator's early termination act
/// on) only when its IK misses by more than a quarter of the leg's length: a walkready pose a
/// little too high for Wolfgang's straight legs (0.43 m) is executed as the closest pose, one
/// far too high is not the robot's plan.
#[test]
fn a_leg_is_out_of_reach_only_beyond_a_quarter_of_its_length() {
    let (model, motions) = common::load("wolfgang");
    for (trunk_height_m, expect_out_of_reach) in [(0.39, false), (0.46, false), (0.6, true)] {
        let mut params = motions.params();
        params.stance.trunk_height_m = trunk_height_m;
        let mut engine = Engine::new(&model, params);
        let trunk = UnitQuaternion::identity();
        let joints = engine.stance_joints();
        engine.tick(&common::input(&model, 0, joints, trunk));
        engine.command(Command::Walkready).unwrap();
        let (mut t, mut worst_m, mut out_of_reach) = (TICK_NS, 0.0_f64, false);
        loop {
            let out = *engine.tick(&common::input(&model, t, joints, trunk));
            worst_m = worst_m.max(out.ik.leg_position_error_m);
            out_of_reach |= out.ik.unreachable;
            if out.state != State::SittingDown && out.state != State::StandingUp {
                break;
            }
            t += TICK_NS;
            assert!(t < 30_000_000_000, "walkready never ends");
        }
        println!(
            "trunk height {trunk_height_m} m: legs missed by {:.1} mm",
            worst_m * 1e3
        );
        assert_eq!(
            out_of_reach,
            expect_out_of_reach,
            "trunk height {trunk_height_m} m: legs missed by {:.1} mm",
            worst_m * 1e3
        );
        if trunk_height_m > 0.45 {
            assert!(worst_m > 0.01, "the pose must be out of the legs' reach");
        }
    }
}
