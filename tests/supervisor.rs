//! The daemon's state machine with synthetic sensors (no physics, no processes): retries slower
//! each time and giving up, success detection, fault reactions, commands, shutdown, and goals
//! that stay finite and within limits whatever the input.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use upright::daemon::supervisor::{Behaviour, Supervisor};
use upright::daemon::watchdog::WatchdogLimits;
use upright::engine::{Engine, State};
use upright::io::RobotState;
use upright::ipc::{AttemptResult, CommandKind, DaemonState, ReplyCode, WireDirection, fault};
use upright::joints::{JointArray, Role};
use upright::model::RobotModel;
use upright::motion::Motion;

const TICK_NS: u64 = 2_000_000;

/// A robot whose servos follow their goals exactly and whose trunk is where the test says.
struct Fake {
    model: RobotModel,
    sup: Supervisor,
    joints: JointArray<f64>,
    now_ns: u64,
}

impl Fake {
    fn new(behaviour: Behaviour) -> Fake {
        let (model, motions) = common::load("wolfgang");
        let params = motions.params();
        let joints = Engine::new(&model, params).stance_joints();
        let sup = Supervisor::new(&model, params, behaviour, WatchdogLimits::default());
        Fake {
            model,
            sup,
            joints,
            now_ns: 0,
        }
    }

    fn state(&self, trunk: UnitQuaternion<f64>) -> RobotState {
        RobotState {
            joints_t_ns: self.now_ns,
            joints_rad: self.joints,
            imu_t_ns: self.now_ns,
            imu_orientation: trunk * self.model.kinematics.imu_in_base.rotation,
            ..RobotState::default()
        }
    }

    /// One tick with the trunk at `trunk`; the joints then follow the goals.
    fn tick(&mut self, trunk: UnitQuaternion<f64>) {
        self.now_ns += TICK_NS;
        let s = self.state(trunk);
        let goals = *self.sup.tick(self.now_ns, &s, 0, false);
        if goals.stiffness > 0.0 {
            self.joints = goals.position_rad;
        }
    }
}

fn lying_front() -> UnitQuaternion<f64> {
    common::lying_orientation(Motion::Front)
}

#[test]
fn failed_attempts_are_retried_slower_then_it_gives_up() {
    let behaviour = Behaviour::default();
    let mut f = Fake::new(behaviour);
    // The trunk never rises: every attempt ends "not upright".
    let mut motion_ticks = Vec::new();
    let mut running = 0u64;
    for _ in 0..40_000 {
        f.tick(lying_front());
        let engine_moving = f.sup.engine_output().state == State::StandingUp;
        if engine_moving {
            running += 1;
        } else if running > 0 {
            motion_ticks.push(running);
            running = 0;
        }
        if f.sup.state() == DaemonState::Limp {
            break;
        }
    }
    assert_eq!(f.sup.state(), DaemonState::Limp);
    assert_eq!(f.sup.last_result(), AttemptResult::GaveUp);
    assert_ne!(f.sup.faults() & fault::GAVE_UP, 0);
    assert_eq!(f.sup.attempts(), behaviour.max_retries + 1);
    assert_eq!(f.sup.goals().stiffness, 0.0, "gave up: torque off");
    assert_eq!(motion_ticks.len(), 3, "{motion_ticks:?}");
    // Attempt k runs its motion 1 + (k−1)·0.25 times slower (to a tick).
    for (k, &ticks) in motion_ticks.iter().enumerate() {
        let expected = motion_ticks[0] as f64 * (1.0 + k as f64 * behaviour.retry_slowdown);
        assert!(
            (ticks as f64 - expected).abs() <= 2.0,
            "attempt {}: {ticks} ticks, expected {expected}",
            k + 1
        );
    }
    // Given up: no automatic stand-up while the fault is latched.
    let reply = f.sup.command(CommandKind::StandUp, WireDirection::Auto);
    assert_eq!(reply, ReplyCode::Faulted);
}

#[test]
fn a_stand_up_that_ends_upright_is_a_success_with_its_time() {
    let mut f = Fake::new(Behaviour::default());
    let mut upright_from_tick = None;
    for k in 0..20_000u64 {
        // The trunk follows the motion: lying until the motion has ended, upright after.
        let engine_done = f.sup.engine_output().state == State::Standing;
        if engine_done && upright_from_tick.is_none() {
            upright_from_tick = Some(k);
        }
        let trunk = if engine_done {
            UnitQuaternion::identity()
        } else {
            lying_front()
        };
        f.tick(trunk);
        if f.sup.state() == DaemonState::Standing {
            break;
        }
    }
    assert_eq!(f.sup.state(), DaemonState::Standing);
    assert_eq!(f.sup.last_result(), AttemptResult::Stood);
    assert_eq!(f.sup.stand_ups(), 1);
    assert_eq!(f.sup.attempts(), 1);
    let t = f.sup.last_time_to_stand_s();
    assert!(t > 1.0 && t < 15.0, "time to stand {t}");
    assert_eq!(f.sup.faults(), 0);
}

#[test]
fn a_fault_while_standing_upright_sits_down_and_rejects_stand_up_until_cleared() {
    let mut f = Fake::new(Behaviour {
        auto_stand_up: false,
        ..Behaviour::default()
    });
    for _ in 0..100 {
        f.tick(UnitQuaternion::identity());
    }
    assert_eq!(f.sup.state(), DaemonState::Holding);
    // NaN in the IMU: fault in the same tick, and an upright robot sits down.
    f.now_ns += TICK_NS;
    let mut s = f.state(UnitQuaternion::identity());
    s.imu_angular_velocity_rad_s = Vector3::new(f64::NAN, 0.0, 0.0);
    let goals = *f.sup.tick(f.now_ns, &s, 0, false);
    assert_ne!(f.sup.faults() & fault::NON_FINITE_INPUT, 0);
    assert_eq!(f.sup.state(), DaemonState::SittingDown);
    assert_eq!(f.sup.motion(), Some(Motion::Descend));
    assert!(goals.position_rad.0.iter().all(|v| v.is_finite()));
    assert_eq!(
        f.sup.command(CommandKind::Rise, WireDirection::Auto),
        ReplyCode::Faulted
    );
    // The sit-down finishes (sensors fine again) and the fault stays latched.
    for _ in 0..5000 {
        f.tick(UnitQuaternion::identity());
    }
    assert_eq!(f.sup.state(), DaemonState::SafeHold);
    assert_ne!(f.sup.faults(), 0);
    assert_eq!(
        f.sup.command(CommandKind::ClearFault, WireDirection::Auto),
        ReplyCode::Accepted
    );
    f.tick(UnitQuaternion::identity());
    assert_eq!(f.sup.faults(), 0);
    assert_eq!(
        f.sup.command(CommandKind::Rise, WireDirection::Auto),
        ReplyCode::Accepted
    );
}

#[test]
fn stand_up_is_refused_without_data_and_while_busy() {
    let mut f = Fake::new(Behaviour {
        auto_stand_up: false,
        ..Behaviour::default()
    });
    assert_eq!(
        f.sup.command(CommandKind::StandUp, WireDirection::Front),
        ReplyCode::NoMeasurement
    );
    f.tick(UnitQuaternion::identity());
    assert_eq!(
        f.sup.command(CommandKind::StandUp, WireDirection::Auto),
        ReplyCode::NotLying
    );
    for _ in 0..10 {
        f.tick(lying_front());
    }
    assert_eq!(
        f.sup.command(CommandKind::StandUp, WireDirection::Auto),
        ReplyCode::Accepted
    );
    f.tick(lying_front());
    assert_eq!(
        f.sup.command(CommandKind::StandUp, WireDirection::Back),
        ReplyCode::Busy
    );
    // Safety commands are always accepted.
    assert_eq!(
        f.sup.command(CommandKind::Limp, WireDirection::Auto),
        ReplyCode::Accepted
    );
    f.tick(lying_front());
    assert_eq!(f.sup.state(), DaemonState::Limp);
    assert_eq!(f.sup.goals().stiffness, 0.0);
}

#[test]
fn shutdown_sits_an_upright_robot_down_then_goes_limp() {
    let mut f = Fake::new(Behaviour {
        auto_stand_up: false,
        ..Behaviour::default()
    });
    for _ in 0..100 {
        f.tick(UnitQuaternion::identity());
    }
    f.sup.request_shutdown();
    f.tick(UnitQuaternion::identity());
    assert_eq!(f.sup.state(), DaemonState::SittingDown);
    assert_eq!(
        f.sup.command(CommandKind::StandUp, WireDirection::Auto),
        ReplyCode::ShuttingDown
    );
    let mut ticks = 0;
    while !f.sup.shutdown_done() && ticks < 10_000 {
        f.tick(UnitQuaternion::identity());
        ticks += 1;
    }
    assert!(f.sup.shutdown_done());
    assert_eq!(f.sup.state(), DaemonState::Limp);
    assert_eq!(f.sup.goals().stiffness, 0.0);
    // Bounded: the descend motion plus its settling, well within the 6 s timeout.
    assert!(ticks < 3000, "{ticks} ticks");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    /// Whatever arrives (NaN, infinities, huge angles, any orientation), the goals are finite
    /// and within every joint's limits.
    #[test]
    fn goals_stay_finite_and_within_limits(
        values in proptest::collection::vec(prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), -1e6..1e6f64, -4.0..4.0f64
        ], 20 * 30),
        angles in proptest::collection::vec(-4.0..4.0f64, 3 * 30),
        command in 1u32..=6,
    ) {
        let mut f = Fake::new(Behaviour::default());
        let limits = f.model.limits;
        for k in 0..30 {
            f.now_ns += TICK_NS;
            let trunk = UnitQuaternion::from_euler_angles(angles[3 * k], angles[3 * k + 1], angles[3 * k + 2]);
            let mut s = f.state(trunk);
            for r in Role::ALL {
                s.joints_rad[r] = values[20 * k + r.index()];
            }
            if k == 10 {
                let _ = f.sup.command(CommandKind::try_from(command).unwrap(), WireDirection::Auto);
            }
            let goals = *f.sup.tick(f.now_ns, &s, 0, false);
            for r in Role::ALL {
                let g = goals.position_rad[r];
                prop_assert!(g.is_finite(), "{r:?} goal {g}");
                prop_assert!(g >= limits[r].lower_rad && g <= limits[r].upper_rad, "{r:?} goal {g}");
            }
            prop_assert!((0.0..=1.0).contains(&goals.stiffness));
        }
    }
}

#[test]
fn the_configured_re_plan_budget_reaches_the_engine() {
    // The trunk never rises, so every stabilized phase finds the robot lying: an attempt
    // re-plans exactly as often as its budget allows.
    for budget in [0, 1, 2] {
        let mut f = Fake::new(Behaviour {
            fall_back_replans: budget,
            ..Behaviour::default()
        });
        let (mut most_replans, mut started) = (0, false);
        for _ in 0..20_000 {
            f.tick(lying_front());
            let out = f.sup.engine_output();
            if out.state == State::StandingUp {
                started = true;
                most_replans = most_replans.max(out.replans);
            } else if started {
                break;
            }
        }
        assert!(started, "budget {budget}: no stand-up started");
        assert_eq!(most_replans, budget, "budget {budget}");
    }
}
