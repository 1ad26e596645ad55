//! The real-time tick allocates nothing: a counting global allocator watches 10,000 ticks of
//! every motion of every robot (stabilizer, IK, planning at motion start included).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::sync::atomic::Ordering;

use common::alloc_count::{Counting, count};
use nalgebra::{UnitQuaternion, Vector3};
use upright::engine::{Command, Engine, State};
use upright::motion::Motion;

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn tick_allocates_nothing() {
    const TICKS: u64 = 10_000;
    for robot in common::ROBOTS {
        let (model, motions) = common::load(robot);
        for motion in Motion::ALL {
            let mut engine = Engine::new(&model, motions.params());
            let joints = engine.stance_joints();
            let trunk = common::lying_orientation(motion);
            let command = match motion {
                Motion::Rise => Command::Rise,
                Motion::Descend => Command::SitDown,
                Motion::Walkready => Command::Walkready,
                m => Command::StandUp(common::direction(m)),
            };
            // Warm up outside the count (first tick, nothing else is lazily allocated).
            engine.tick(&common::input(&model, 0, joints, trunk));
            let mut wobble = 0u64;
            let ((restarts, replanned), n) = count(|| {
                engine.command(command).unwrap();
                let mut restarts = 0;
                // The trunk reads lying throughout: the front and back stand-ups take that for
                // a fall back in their squat and re-plan inside a tick.
                let mut replanned = false;
                for i in 1..=TICKS {
                    // A slightly moving trunk keeps the stabilizer busy.
                    wobble = wobble.wrapping_mul(6364136223846793005).wrapping_add(1);
                    let tilt = ((wobble >> 40) as f64 / (1u64 << 24) as f64 - 0.5) * 0.1;
                    let imu = trunk * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt);
                    let out = *engine.tick(&common::input(&model, i * 2_000_000, joints, imu));
                    replanned |= out.replans > 0;
                    if !matches!(out.state, State::StandingUp | State::SittingDown) {
                        // Motion over: start it again (planning happens inside the next tick).
                        engine.command(Command::Hold).unwrap();
                        engine.tick(&common::input(&model, i * 2_000_000 + 1, joints, imu));
                        engine.command(command).unwrap();
                        restarts += 1;
                    }
                }
                (restarts, replanned)
            });
            assert_eq!(n, 0, "{robot} {motion:?}: {n} allocations in {TICKS} ticks");
            assert!(restarts > 0, "{robot} {motion:?}: motion never completed");
            if matches!(motion, Motion::Front | Motion::Back) {
                assert!(replanned, "{robot} {motion:?}: the re-plan path never ran");
            }
        }
    }
}

/// The daemon's whole tick (commands served over real iceoryx2, simulator backend read and
/// written, supervisor, telemetry and status published, flight recorder, a fault and its dump,
/// a shutdown) allocates nothing on the loop thread while a client in another thread connects,
/// commands and subscribes.
#[test]
fn daemon_tick_allocates_nothing() {
    use std::sync::Arc;
    use std::sync::atomic::AtomicU32;
    use std::time::Duration;
    use upright::daemon::clock::Clock;
    use upright::daemon::recorder::FlightRecorder;
    use upright::daemon::rt::Ticker;
    use upright::daemon::runner::{Daemon, LoopSettings};
    use upright::daemon::supervisor::{Behaviour, Supervisor};
    use upright::daemon::watchdog::WatchdogLimits;
    use upright::io::sim::{SimFaults, SimIo, SimOptions};
    use upright::ipc::client::DaemonClient;
    use upright::ipc::server::IpcBridge;
    use upright::ipc::{CommandKind, CommandRequest, DaemonState, WireDirection, fault};
    use upright::sim::WorldOptions;
    use upright::sim::scenario::Fall;

    let (model, motions) = common::load("wolfgang");
    let params = motions.params();
    let prefix = format!("upright-test/no-alloc-{}/", std::process::id());
    let dir = std::env::temp_dir().join(format!("upright-no-alloc-{}", std::process::id()));
    let clock = Clock::start();
    let limits = WatchdogLimits {
        // Shared CI cores: the test is about allocation, the stale fault is made for certain.
        stale_s: 0.1,
        overrun_streak: 1000,
        ..WatchdogLimits::default()
    };
    let supervisor = Supervisor::new(&model, params, Behaviour::default(), limits);
    let stance = Engine::new(&model, params).stance_joints();
    let io = SimIo::start(
        &model,
        stance,
        params.stance.trunk_height_m,
        SimOptions {
            fall: Some(Fall::Front),
            world: WorldOptions::default(),
            faults: SimFaults {
                stale_imu_at_s: Some(5.0),
                ..SimFaults::default()
            },
        },
        clock,
    )
    .unwrap();
    let ports = IpcBridge::start(&prefix).unwrap();
    let recorder = FlightRecorder::start(5000, &dir).unwrap();
    let signals = Arc::new(AtomicU32::new(0));
    let settings = LoopSettings {
        rate_hz: 500.0,
        status_rate_hz: 50.0,
        dump_on_fault: true,
    };
    let rt = upright::daemon::rt::apply(&upright::daemon::rt::RtSettings::default());
    let mut daemon = Daemon::new(
        supervisor,
        io,
        ports,
        recorder,
        clock,
        settings,
        rt,
        "wolfgang",
        None,
        Arc::clone(&signals),
    );
    let mut ticker = Ticker::new(2_000_000);
    // Warm-up outside the count: the first ticks (first measurement, first status).
    for _ in 0..50 {
        daemon.tick(&ticker.wait());
    }
    let client_prefix = prefix.clone();
    let client = std::thread::spawn(move || {
        let mut c = DaemonClient::connect(&client_prefix).unwrap();
        let telemetry = c.telemetry().unwrap();
        let mut rows = Vec::new();
        let t = Duration::from_secs(2);
        let mut replies = Vec::new();
        replies.push(
            c.request(CommandKind::StandUp, WireDirection::Auto, t)
                .unwrap()
                .code,
        );
        replies.push(
            c.request(CommandKind::StandUp, WireDirection::Front, t)
                .unwrap()
                .code,
        );
        replies.push(
            c.request_raw(
                CommandRequest::new(CommandKind::Hold, WireDirection::Auto, 9),
                t,
            )
            .unwrap()
            .code,
        );
        let mut raw = CommandRequest::new(CommandKind::Hold, WireDirection::Auto, 10);
        raw.command = 1234;
        replies.push(c.request_raw(raw, t).unwrap().code);
        replies.push(
            c.request(CommandKind::Dump, WireDirection::Auto, t)
                .unwrap()
                .code,
        );
        for _ in 0..100 {
            telemetry.drain(&mut rows).unwrap();
            std::thread::sleep(Duration::from_millis(20));
        }
        let status = c.status(t).unwrap();
        (replies, rows.len(), status)
    });
    let ((), n) = count(|| {
        // 7 s: stand-up requests, a stale IMU fault at 5 s and its reaction and dump.
        for _ in 0..3500 {
            daemon.tick(&ticker.wait());
        }
        signals.store(1, Ordering::Relaxed);
        let mut shutdown_ticks = 0;
        while !daemon.supervisor().shutdown_done() && shutdown_ticks < 5000 {
            daemon.tick(&ticker.wait());
            shutdown_ticks += 1;
        }
    });
    let (replies, telemetry_rows, status) = client.join().unwrap();
    let s = daemon.supervisor();
    assert_eq!(n, 0, "{n} allocations on the loop thread");
    assert_eq!(
        replies,
        [0, 1, 0, 4, 0],
        "accepted, busy, accepted (hold), unknown, dump"
    );
    assert!(telemetry_rows > 500, "{telemetry_rows} telemetry samples");
    assert!(status.stats.ticks > 100, "{status:?}");
    assert_ne!(
        s.faults() & fault::STALE_IMU,
        0,
        "the fault happened inside the count"
    );
    assert!(
        s.shutdown_done() && s.state() == DaemonState::Limp,
        "{:?}",
        s.state()
    );
    drop(daemon);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The shared-memory backend's loop side (read the newest state, write the goals) allocates
/// nothing on the loop thread while a virtual robot in another thread publishes its state over
/// real iceoryx2 and applies the goals.
#[test]
fn shm_io_read_write_allocates_nothing() {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    use std::time::{Duration, Instant};
    use upright::daemon::clock::Clock;
    use upright::daemon::rt::Ticker;
    use upright::io::shm::{ShmIo, ShmSettings};
    use upright::io::virtual_robot::{self, VirtualBus, VirtualRobotOptions};
    use upright::io::{JointGoals, RobotIo};
    use upright::joints::JointArray;
    use upright::sim::scenario::Fall;

    let (model, motions) = common::load("wolfgang");
    let prefix = format!("upright-test/no-alloc-shm-{}/", std::process::id());
    let stop = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel();
    let robot = {
        let stop = Arc::clone(&stop);
        let options = VirtualRobotOptions {
            bus: VirtualBus::Shm {
                prefix: prefix.clone(),
            },
            fall: Some(Fall::Back),
            seed: 0,
            dt_s: 0.002,
            silent_after_s: None,
            clock: upright::daemon::clock::Clock::start(),
        };
        std::thread::spawn(move || {
            let (model, motions) = common::load("wolfgang");
            virtual_robot::run(&model, motions.params(), &options, &stop, move || {
                let _ = ready_tx.send(());
            })
        })
    };
    ready_rx
        .recv_timeout(Duration::from_secs(20))
        .expect("virtual robot ready");
    let clock = Clock::start();
    let mut io = ShmIo::start(&prefix, ShmSettings::default().gains(&model), clock).unwrap();
    let stance = Engine::new(&model, motions.params()).stance_joints();
    let mut goals = JointGoals {
        position_rad: stance,
        velocity_rad_s: JointArray::splat(0.0),
        stiffness: 0.0,
    };
    // Warm up outside the count: until the first state has arrived.
    let end = Instant::now() + Duration::from_secs(10);
    while io.read(clock.now_ns()).joints_t_ns == 0 {
        assert!(Instant::now() < end, "no state from the virtual robot");
        io.write(&goals);
        std::thread::sleep(Duration::from_millis(2));
    }
    let first_ns = io.read(clock.now_ns()).joints_t_ns;
    let mut ticker = Ticker::new(2_000_000);
    let mut fresh = 0u32;
    let mut last_ns = first_ns;
    let ((), n) = count(|| {
        for i in 0..2000u32 {
            let wake = ticker.wait();
            let state = io.read(clock.since_start_ns(wake.woke_ns));
            if state.joints_t_ns != last_ns {
                fresh += 1;
                last_ns = state.joints_t_ns;
            }
            // Torque on after 1 s, following the measured joints with a small wobble.
            goals.stiffness = if i >= 500 { 1.0 } else { 0.0 };
            goals.position_rad = state.joints_rad;
            goals.position_rad[upright::joints::Role::HeadPan] = 0.1 * f64::from(i % 10);
            io.write(&goals);
        }
    });
    let counters = io.counters();
    io.shutdown();
    stop.store(true, Ordering::Relaxed);
    let report = robot.join().unwrap().unwrap();
    assert_eq!(n, 0, "{n} allocations on the loop thread");
    assert!(fresh > 1000, "only {fresh} fresh states in 2000 ticks");
    assert!(counters.state.accepted > 1000, "{counters:?}");
    assert_eq!(counters.state.wrong_version, 0, "{counters:?}");
    assert!(counters.goals_sent > 1000, "{counters:?}");
    assert!(report.torque_was_on, "{report:?}");
    assert!(report.goals_applied > 1000, "{report:?}");
}
