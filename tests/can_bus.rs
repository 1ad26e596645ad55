//! CAN tests on a real (virtual) bus: `vcan0`.
//!
//! They need a kernel with SocketCAN and a `vcan0` interface, so they are `#[ignore]`d in a
//! plain `cargo test` (shown as ignored, never as passed). `scripts/can-tests.sh` runs them
//! with `--ignored` inside a QEMU guest that has vcan0 and sets `UPRIGHT_REQUIRE_VCAN=1`; run
//! by hand without a bus, each test prints why and returns early unless that variable is set,
//! in which case absence is a failure.
//!
//! - the backend against a fake actuator thread (torque only after every actuator answered,
//!   a silent actuator named in the start-up error, goals clamped and NaN-free on the bus);
//! - end to end: `uprightd` (`io = "can"`) against `upright virtual-robot --io can`: our
//!   frames seen by `candump`, an unknown id and a wrong-length reply sent with `cansend`
//!   counted (in `io_errors`, and by kind in the daemon's final counters); a commanded
//!   stand-up with `uprightctl stand-up --wait` at the daemon's production rate and limits;
//! - a virtual robot going silent latches the watchdog's stale faults;
//! - the backend's read and write allocate nothing on the loop thread (a counting allocator);
//! - a robot split over vcan0 and vcan1: each bus carries only its own actuators.
//!
//! The stand-up needs the simulator at real-time pace, which a software-emulated guest cannot
//! keep (the physics runs about 8 times slower than real time there). With
//! `UPRIGHT_CAN_SLOWDOWN=N` (set by `scripts/can-tests.sh` without KVM) the daemon
//! (`clock_slowdown`) and the virtual robot (`--clock-slowdown`) both run on a clock N times
//! slower than real time, so every period, limit and motion keeps its meaning; the test's own
//! wall-clock timeouts scale with N.
//!
//! The tests share `vcan0`, so they take a lock and run one at a time.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

#[global_allocator]
static GLOBAL: common::alloc_count::Counting = common::alloc_count::Counting;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use common::daemon::{UPRIGHTCTL, UPRIGHTD, faults, unique};
use serde_json::Value;
use socketcan::{CanSocket, Socket};
use upright::daemon::clock::Clock;
use upright::daemon::rt::{RT_MLOCKALL, RT_SCHED_FIFO};
use upright::io::can::codec::{self, EncodeCounters, MitReply, Special};
use upright::io::can::{self as can, CanIo, CanRobot, CanSettings, RxFrame};
use upright::io::{JointGoals, RobotIo};
use upright::joints::{JointArray, Role};
use upright::model::RobotModel;

const UPRIGHT: &str = env!("CARGO_BIN_EXE_upright");
const BUS: &str = "vcan0";

static BUS_LOCK: Mutex<()> = Mutex::new(());

/// Whether vcan0 can be used; panics instead of skipping when `UPRIGHT_REQUIRE_VCAN` is set.
fn vcan_available(test: &str) -> bool {
    let err = match CanSocket::open(BUS) {
        Ok(_) => return true,
        Err(e) => e,
    };
    let why = if err.raw_os_error() == Some(97) {
        format!("this kernel has no SocketCAN (socket(AF_CAN): {err})")
    } else {
        format!("cannot open {BUS}: {err}")
    };
    if std::env::var_os("UPRIGHT_REQUIRE_VCAN").is_some() {
        panic!("{test}: UPRIGHT_REQUIRE_VCAN is set but {why}");
    }
    eprintln!(
        "{test}: SKIPPED (not a pass): {why}; run scripts/can-tests.sh to run it in a VM with vcan0"
    );
    false
}

fn lock() -> std::sync::MutexGuard<'static, ()> {
    BUS_LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

fn wolfgang() -> (RobotModel, CanRobot) {
    let model = RobotModel::bundled("wolfgang").expect("wolfgang");
    let robot = CanRobot::load(&model.dir).expect("wolfgang [can]");
    (model, robot)
}

/// What the fake actuators saw, in order.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Seen {
    Exit(Role),
    Enter(Role),
    Command(Role, codec::MitCommand),
    ReplySent(Role),
}

/// Fake MIT actuators on `sock` (opened by the caller before the backend starts, so that no
/// frame is sent before it listens): answer every frame to the ids of `answering` roles with their
/// fixed position `q_rad` (joint frame), record everything, until `stop` and the socket's
/// queue is empty.
fn fake_actuators(
    sock: CanSocket,
    robot: &CanRobot,
    answering: &[Role],
    q_rad: f64,
    stop: &AtomicBool,
) -> Vec<Seen> {
    let mut seen = Vec::new();
    let mut n = EncodeCounters::default();
    loop {
        // Read before looking at `stop`, and stop only on an empty queue: vcan delivers a
        // frame into this socket's queue as it is written, so every frame sent before `stop`
        // is seen, however far behind this thread runs (it lagged in the emulated guest).
        let stopping = stop.load(Ordering::Relaxed);
        let Ok(f) = sock.read_frame() else {
            if stopping {
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
            continue;
        };
        let RxFrame::Data { id, data } = can::rx_frame(&f) else {
            continue;
        };
        let Some(role) = Role::ALL
            .iter()
            .copied()
            .find(|r| u32::from(robot.joints[*r].id) == id)
        else {
            continue;
        };
        let j = robot.joints[role];
        match codec::special(data) {
            Some(Special::EnterMotorMode) => seen.push(Seen::Enter(role)),
            Some(Special::ExitMotorMode) => seen.push(Seen::Exit(role)),
            Some(Special::SetZero) => {}
            None => seen.push(Seen::Command(
                role,
                codec::decode_command(data, &j.model.range).expect("8-byte command"),
            )),
        }
        if answering.contains(&role) {
            let b = codec::encode_reply(
                &MitReply {
                    id: j.id,
                    position_rad: j.to_actuator_rad(q_rad),
                    velocity_rad_s: 0.0,
                    torque_nm: 0.0,
                },
                &j.model.range,
                &mut n,
            );
            let frame = can::data_frame(robot.host_id, &b).expect("frame");
            sock.write_frame(&frame).expect("reply");
            seen.push(Seen::ReplySent(role));
        }
    }
    seen
}

#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn a_silent_actuator_is_a_startup_error_naming_it_and_torque_stays_off() {
    if !vcan_available("a_silent_actuator_is_a_startup_error") {
        return;
    }
    let _bus = lock();
    let (model, robot) = wolfgang();
    let stop = AtomicBool::new(false);
    let answering: Vec<Role> = Role::ALL
        .iter()
        .copied()
        .filter(|r| *r != Role::RKnee)
        .collect();
    let settings = CanSettings {
        interfaces: vec![BUS.into()],
        startup_timeout_s: 0.5,
        stale_ms: 50.0,
    };
    let (result, seen) = std::thread::scope(|s| {
        let sock = can::open_socket(BUS).expect("fake actuator socket");
        let fake = s.spawn(|| fake_actuators(sock, &robot, &answering, 0.1, &stop));
        let r = CanIo::start(&model, &robot, &settings, Clock::start());
        stop.store(true, Ordering::Relaxed);
        (r, fake.join().expect("fake"))
    });
    let err = result.expect_err("r_knee is silent").to_string();
    assert!(err.contains("r_knee (id 0x24 on vcan0)"), "{err}");
    assert!(err.contains("1 actuator(s)"), "{err}");
    assert!(
        !seen
            .iter()
            .any(|s| matches!(s, Seen::Enter(_) | Seen::Command(..))),
        "torque was enabled although r_knee never answered: {seen:?}"
    );
}

#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn the_backend_round_trips_over_the_bus_and_enables_torque_only_after_every_answer() {
    if !vcan_available("the_backend_round_trips_over_the_bus") {
        return;
    }
    let _bus = lock();
    let (model, robot) = wolfgang();
    let stop = AtomicBool::new(false);
    let settings = CanSettings {
        interfaces: vec![BUS.into()],
        startup_timeout_s: 2.0,
        stale_ms: 50.0,
    };
    let clock = Clock::start();
    let (state, counters, seen) = std::thread::scope(|s| {
        let sock = can::open_socket(BUS).expect("fake actuator socket");
        let fake = s.spawn(|| fake_actuators(sock, &robot, &Role::ALL, 0.2, &stop));
        let mut io = CanIo::start(&model, &robot, &settings, clock).expect("start");
        let mut goals = JointGoals {
            position_rad: JointArray::splat(0.2),
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.5,
        };
        goals.position_rad[Role::LKnee] = 100.0; // beyond the limit: clamped
        goals.position_rad[Role::LElbow] = f64::NAN; // NaN: the last good goal
        let mut state = None;
        for _ in 0..50 {
            io.write(&goals);
            std::thread::sleep(Duration::from_millis(2));
            state = Some(*io.read(clock.now_ns()));
        }
        let counters = io.counters();
        io.shutdown();
        stop.store(true, Ordering::Relaxed);
        (state.expect("state"), counters, fake.join().expect("fake"))
    });
    // Torque on only after every actuator had replied.
    let first_enter = seen
        .iter()
        .position(|s| matches!(s, Seen::Enter(_)))
        .expect("enter-motor-mode sent");
    for r in Role::ALL {
        assert!(
            seen[..first_enter].contains(&Seen::ReplySent(r)),
            "{r:?} had not answered before torque was enabled"
        );
    }
    assert!(
        !seen[..first_enter]
            .iter()
            .any(|s| matches!(s, Seen::Command(..))),
        "a command before enter-motor-mode"
    );
    // The measured state came back over the bus.
    for r in Role::ALL {
        assert!(
            (state.joints_rad[r] - 0.2).abs() < 1e-3,
            "{r:?}: {}",
            state.joints_rad[r]
        );
    }
    assert!(state.joints_t_ns > 0);
    // Commands: gains = stiffness × configured, goal clamped to the joint limit, no NaN.
    let commands = |role: Role| -> Vec<codec::MitCommand> {
        seen.iter()
            .filter_map(|s| match s {
                Seen::Command(r, c) if *r == role => Some(*c),
                _ => None,
            })
            .collect()
    };
    let knee = robot.joints[Role::RKnee];
    let last = *commands(Role::RKnee).last().expect("r_knee commands");
    assert!((last.kp - 0.5 * knee.model.kp).abs() < 0.2, "{last:?}");
    assert!(
        (knee.to_joint_rad(last.position_rad) - 0.2).abs() < 1e-3,
        "{last:?}"
    );
    let upper = model.limits[Role::LKnee].upper_rad;
    let lk = robot.joints[Role::LKnee];
    let last = *commands(Role::LKnee).last().expect("l_knee commands");
    assert!(
        (lk.to_joint_rad(last.position_rad) - upper).abs() < 1e-3,
        "{last:?} vs {upper}"
    );
    let el = robot.joints[Role::LElbow];
    for c in commands(Role::LElbow) {
        assert!(c.position_rad.is_finite());
        assert!(
            (el.to_joint_rad(c.position_rad) - 0.2).abs() < 1e-3,
            "{c:?}"
        );
    }
    assert!(counters.nan >= 1, "{counters:?}");
    assert_eq!(
        counters.unknown_id + counters.wrong_length,
        0,
        "{counters:?}"
    );
    // Shutdown: exit-motor-mode to every actuator.
    let last_exit = seen.iter().rposition(|s| matches!(s, Seen::Exit(_)));
    assert!(
        last_exit > Some(first_enter),
        "no exit-motor-mode at shutdown"
    );
}

/// The virtual robot (simulator lying on its back, MIT actuators, IMU) of `model`/`robot` on
/// `interfaces`, run on this thread until `stop`.
fn run_virtual_robot(
    model: &RobotModel,
    robot: &CanRobot,
    interfaces: &[String],
    clock: Clock,
    stop: &AtomicBool,
) -> can::virtual_bus::VirtualStats {
    use upright::engine::Engine;
    use upright::io::sim::{SimIo, SimOptions};
    use upright::motion::MotionConfig;
    use upright::sim::WorldOptions;
    use upright::sim::scenario::Fall;

    let motions = MotionConfig::load(&model.dir.join("motions.toml")).expect("motions");
    let params = motions.params();
    let sim = SimIo::start(
        model,
        Engine::new(model, params).stance_joints(),
        params.stance.trunk_height_m,
        SimOptions {
            fall: Some(Fall::Back),
            world: WorldOptions::default(),
            faults: Default::default(),
        },
        clock,
    )
    .expect("simulator");
    can::virtual_bus::run(robot, sim, interfaces, Default::default(), clock, stop)
        .expect("virtual robot ran")
}

/// Reads `io` until joints and IMU have both arrived (panics after 30 s), writing `goals`.
fn wait_for_state(io: &mut CanIo, goals: &JointGoals, clock: Clock) {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let state = *io.read(clock.now_ns());
        if state.joints_t_ns > 0 && state.imu_t_ns > 0 {
            return;
        }
        assert!(Instant::now() < end, "no state from the virtual robot");
        io.write(goals);
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The backend's loop side (read: drain the socket and decode; write: clamp, encode and send a
/// command per actuator) allocates nothing on the loop thread, at 500 Hz against the virtual
/// robot on vcan0 in another thread.
#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn the_backend_reads_and_writes_without_allocating() {
    use upright::daemon::rt::Ticker;

    if !vcan_available("the_backend_reads_and_writes_without_allocating") {
        return;
    }
    let _bus = lock();
    let (model, robot) = wolfgang();
    let stop = AtomicBool::new(false);
    let clock = Clock::start();
    let settings = CanSettings {
        interfaces: vec![BUS.into()],
        startup_timeout_s: 10.0,
        stale_ms: 1000.0,
    };
    let (n, fresh, counters) = std::thread::scope(|s| {
        let peer =
            s.spawn(|| run_virtual_robot(&model, &robot, &settings.interfaces, clock, &stop));
        let mut io = CanIo::start(&model, &robot, &settings, clock).expect("start");
        let mut goals = JointGoals {
            position_rad: JointArray::splat(0.0),
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.0,
        };
        // Warm up outside the count.
        wait_for_state(&mut io, &goals, clock);
        let mut ticker = Ticker::new(2_000_000);
        let mut last_imu_ns = 0;
        // At least 1500 ticks and at least 100 fresh IMU samples. How fast the virtual robot
        // produces them depends on the machine (one run in the emulated CI guest saw 55 in the
        // first 1500 ticks), so the loop waits for them, up to 15,000 ticks.
        let (fresh, n) = common::alloc_count::count(|| {
            let mut fresh = 0u32;
            for i in 0..15_000u32 {
                if i >= 1500 && fresh >= 100 {
                    break;
                }
                let wake = ticker.wait();
                let state = *io.read(clock.since_start_ns(wake.woke_ns));
                if state.imu_t_ns != last_imu_ns {
                    fresh += 1;
                    last_imu_ns = state.imu_t_ns;
                }
                // Torque on after 0.5 s, following the measured joints; one goal beyond its
                // joint limit (clamped) and one NaN (the last good goal is sent) every tick.
                goals.stiffness = if i >= 250 { 0.5 } else { 0.0 };
                goals.position_rad = state.joints_rad;
                goals.position_rad[Role::LKnee] = 100.0;
                goals.position_rad[Role::HeadPan] = f64::NAN;
                io.write(&goals);
            }
            fresh
        });
        let counters = io.counters();
        io.shutdown();
        stop.store(true, Ordering::Relaxed);
        peer.join().expect("virtual robot");
        (n, fresh, counters)
    });
    println!("CAN backend: {n} allocations, {fresh} fresh IMU samples, {counters:?}");
    assert_eq!(n, 0, "{n} allocations on the loop thread");
    assert!(
        fresh >= 100,
        "only {fresh} fresh IMU samples in 15,000 ticks"
    );
    assert!(counters.nan >= 1500, "{counters:?}");
}

/// A robot on two interfaces (legs and IMU on vcan0, arms and head on vcan1, as a
/// `bus = 1` per joint in robot.toml puts them): every actuator answers on its own bus, and each
/// bus carries only its own actuators' commands.
#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn two_interfaces_each_carry_their_own_actuators() {
    const BUS1: &str = "vcan1";
    if !vcan_available("two_interfaces_each_carry_their_own_actuators") {
        return;
    }
    let _bus = lock();
    // Wolfgang with its upper body moved to bus 1.
    let src = RobotModel::bundled("wolfgang").expect("wolfgang").dir;
    let dir = std::env::temp_dir().join(format!("upright-two-buses-{}", unique("robot")));
    std::fs::create_dir_all(&dir).expect("robot dir");
    for f in ["robot.urdf", "motions.toml"] {
        std::fs::copy(src.join(f), dir.join(f)).expect("copy");
    }
    let upper = ["shoulder", "elbow", "head"];
    let toml: String = std::fs::read_to_string(src.join("robot.toml"))
        .expect("robot.toml")
        .lines()
        .map(|l| {
            if upper.iter().any(|u| l.contains(u)) && l.contains("{ id = ") {
                format!("{}\n", l.replacen("{ id = ", "{ bus = 1, id = ", 1))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(dir.join("robot.toml"), toml).expect("robot.toml");
    let model = RobotModel::load(&dir).expect("two-bus wolfgang");
    let robot = CanRobot::load(&dir).expect("two-bus [can]");
    assert_eq!(robot.bus_count(), 2);
    let on_bus1 = |r: Role| robot.joints[r].bus == 1;
    assert_eq!(Role::ALL.iter().filter(|r| on_bus1(**r)).count(), 8);

    let stop = AtomicBool::new(false);
    let clock = Clock::start();
    let settings = CanSettings {
        interfaces: vec![BUS.into(), BUS1.into()],
        startup_timeout_s: 10.0,
        stale_ms: 1000.0,
    };
    // Listeners on both buses, opened before the daemon side starts.
    let listeners = [
        can::open_socket(BUS).expect("listen vcan0"),
        can::open_socket(BUS1).expect("listen vcan1"),
    ];
    let (commands, counters) = std::thread::scope(|s| {
        let peer =
            s.spawn(|| run_virtual_robot(&model, &robot, &settings.interfaces, clock, &stop));
        // Start-up succeeds only once every actuator has answered (on its own bus).
        let mut io = CanIo::start(&model, &robot, &settings, clock).expect("start on two buses");
        let goals = JointGoals {
            position_rad: JointArray::splat(0.0),
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.0,
        };
        wait_for_state(&mut io, &goals, clock);
        // Drop what the listeners saw during start-up, then watch 200 writes (draining the
        // listeners as they go: a socket's receive buffer holds only a few hundred frames).
        for l in &listeners {
            while l.read_frame().is_ok() {}
        }
        // Command frames (8 bytes to an actuator id) per bus and id.
        let mut commands = [[0u32; 256]; 2];
        for _ in 0..200 {
            io.write(&goals);
            io.read(clock.now_ns());
            std::thread::sleep(Duration::from_millis(2));
            for (bus, l) in listeners.iter().enumerate() {
                while let Ok(f) = l.read_frame() {
                    if let RxFrame::Data { id, data } = can::rx_frame(&f)
                        && data.len() == codec::COMMAND_LEN
                        && id < 256
                        && id != robot.host_id
                    {
                        commands[bus][id as usize] += 1;
                    }
                }
            }
        }
        let counters = io.counters();
        io.shutdown();
        stop.store(true, Ordering::Relaxed);
        peer.join().expect("virtual robot");
        (commands, counters)
    });
    let _ = std::fs::remove_dir_all(&dir);
    for r in Role::ALL {
        let j = robot.joints[r];
        let (own, other) = (j.bus, 1 - j.bus);
        let id = usize::from(j.id);
        assert!(
            commands[own][id] >= 150,
            "{r:?}: {} commands on bus {own}",
            commands[own][id]
        );
        assert_eq!(
            commands[other][id], 0,
            "{r:?}: commands on the other bus {other}"
        );
    }
    assert_eq!(
        counters.unknown_id + counters.wrong_length,
        0,
        "{counters:?}"
    );
    println!("two buses: {counters:?}");
}

// ------------------------------------------------------------------------------ end to end

/// Processes a test started; killed (and the directory removed) when dropped.
struct Rig {
    children: Vec<(&'static str, Child)>,
    dir: PathBuf,
    prefix: String,
    /// Wall s per clock s of the daemon and the virtual robot (1: real time).
    slowdown: u32,
}

/// `UPRIGHT_CAN_SLOWDOWN` (default 1): see the module docs.
fn slowdown_from_env() -> u32 {
    match std::env::var("UPRIGHT_CAN_SLOWDOWN") {
        Err(_) => 1,
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("UPRIGHT_CAN_SLOWDOWN={v:?}: expected an integer")),
    }
}

impl Rig {
    /// A rig whose processes run in real time.
    fn new(name: &str) -> Rig {
        Rig::slowed(name, 1)
    }

    /// A rig whose daemon and virtual robot run on a clock `slowdown` times slower.
    fn slowed(name: &str, slowdown: u32) -> Rig {
        let id = unique(name);
        let dir = std::env::temp_dir().join(format!("upright-can-test-{id}"));
        std::fs::create_dir_all(&dir).expect("temp dir");
        Rig {
            children: Vec::new(),
            dir,
            prefix: format!("upright-test/{id}/"),
            slowdown,
        }
    }

    fn spawn(&mut self, name: &'static str, program: &str, args: &[&str]) {
        let log = std::fs::File::create(self.dir.join(format!("{name}.log"))).expect("log");
        let child = Command::new(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("start {program}: {e}"));
        self.children.push((name, child));
    }

    fn virtual_robot(&mut self, extra: &[&str]) {
        let mut args = vec![
            "virtual-robot",
            "--robot",
            "wolfgang",
            "--io",
            "can",
            "--bus",
            BUS,
        ];
        let slowdown = self.slowdown.to_string();
        args.extend_from_slice(&["--clock-slowdown", &slowdown]);
        args.extend_from_slice(extra);
        self.spawn("virtual-robot", UPRIGHT, &args);
    }

    /// Starts uprightd with `io = "can"` on vcan0 (the virtual robot must be running). A
    /// real-time rig runs a 100 Hz loop with wide stale/overrun/tracking limits, which is what
    /// a software-emulated guest on shared cores keeps (each fault test still makes its fault
    /// for certain: a silent robot is stale for ever). A slowed rig runs the production
    /// defaults (500 Hz, the default watchdog limits) on its slowed clock.
    fn daemon(&mut self, sections: &str) {
        let config = self.dir.join("uprightd.toml");
        let timing = if self.slowdown == 1 {
            "rate_hz = 100\n[watchdog]\nstale_ms = 1000\nstartup_s = 5\noverrun_streak = 1000\n\
             tracking_error_rad = 1.5\ntracking_s = 5\n\
             [can]\nstartup_timeout_s = 10\nstale_ms = 2000\n"
                .to_string()
        } else {
            format!("clock_slowdown = {}\n[can]\n", self.slowdown)
        };
        let text = format!(
            "[daemon]\nrobot = \"wolfgang\"\nprefix = \"{}\"\nio = \"can\"\n{timing}\
             interfaces = [\"{BUS}\"]\n[recorder]\ndir = \"recorder\"\n{sections}\n",
            self.prefix
        );
        std::fs::write(&config, text).expect("config");
        let config = config.to_string_lossy().into_owned();
        self.spawn("uprightd", UPRIGHTD, &["--config", &config]);
        self.wait_for(
            "the daemon to answer",
            60.0 * f64::from(self.slowdown),
            |_| true,
        );
    }

    fn ctl(&self, args: &[&str]) -> std::process::Output {
        Command::new(UPRIGHTCTL)
            .arg("--prefix")
            .arg(&self.prefix)
            .args(args)
            .stdin(Stdio::null())
            .output()
            .expect("uprightctl")
    }

    fn status(&self) -> Option<Value> {
        let out = self.ctl(&["status", "--json"]);
        out.status
            .success()
            .then(|| serde_json::from_slice(&out.stdout).ok())
            .flatten()
    }

    fn logs(&self) -> String {
        let mut s = String::new();
        for (name, _) in &self.children {
            let text =
                std::fs::read_to_string(self.dir.join(format!("{name}.log"))).unwrap_or_default();
            // candump's is long: its end is enough.
            let lines: Vec<&str> = text.lines().collect();
            let text = lines[lines.len().saturating_sub(30)..].join("\n");
            s.push_str(&format!("--- {name}.log\n{text}\n"));
        }
        s
    }

    fn wait_for(&mut self, what: &str, timeout_s: f64, pred: impl Fn(&Value) -> bool) -> Value {
        let end = Instant::now() + Duration::from_secs_f64(timeout_s);
        let mut last = None;
        while Instant::now() < end {
            let exited = self
                .children
                .iter_mut()
                .find_map(|(name, c)| c.try_wait().ok().flatten().map(|st| (*name, st)));
            if let Some((name, st)) = exited {
                panic!(
                    "{name} exited ({st}) while waiting for {what}\n{}",
                    self.logs()
                );
            }
            if let Some(s) = self.status() {
                if pred(&s) {
                    return s;
                }
                last = Some(s);
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        panic!(
            "timed out after {timeout_s} s waiting for {what}; last status {last:?}\n{}",
            self.logs()
        );
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        // The daemon first (it sends exit-motor-mode), then the rest.
        for (_, c) in self.children.iter_mut().rev() {
            let _ = Command::new("kill")
                .arg("-TERM")
                .arg(c.id().to_string())
                .stderr(Stdio::null())
                .status();
            let end = Instant::now() + Duration::from_secs(10);
            while Instant::now() < end && matches!(c.try_wait(), Ok(None)) {
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

fn cansend(frame: &str) {
    let ok = Command::new("cansend")
        .args([BUS, frame])
        .status()
        .expect("cansend (can-utils) installed")
        .success();
    assert!(ok, "cansend {frame}");
}

/// `candump -L` lines `(t) vcan0 ID#DATA` with an 8-byte payload to `id`.
fn dumped_commands(file: &Path, id: u32) -> usize {
    let text = std::fs::read_to_string(file).unwrap_or_default();
    let want = format!("{BUS} {id:03X}#");
    text.lines()
        .filter_map(|l| l.split_once(&want).map(|(_, data)| data.trim()))
        .filter(|data| data.len() == 16)
        .count()
}

/// SIGTERM to the daemon, then its final `can backend: counters` line (written at shutdown).
fn daemon_counters(rig: &mut Rig) -> String {
    let (_, child) = rig
        .children
        .iter_mut()
        .find(|(n, _)| *n == "uprightd")
        .expect("uprightd running");
    let _ = Command::new("kill")
        .arg("-TERM")
        .arg(child.id().to_string())
        .status();
    let end = Instant::now() + Duration::from_secs(30);
    while Instant::now() < end && matches!(child.try_wait(), Ok(None)) {
        std::thread::sleep(Duration::from_millis(100));
    }
    let log = std::fs::read_to_string(rig.dir.join("uprightd.log")).unwrap_or_default();
    log.lines()
        .find(|l| l.contains("can backend: counters"))
        .unwrap_or_else(|| panic!("no counters line in the daemon's log:\n{log}"))
        .to_string()
}

/// `name: N` out of a `CanCounters` debug line.
fn counter(line: &str, name: &str) -> u64 {
    line.split_once(&format!("{name}: "))
        .and_then(|(_, rest)| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no {name} in {line}"))
}

#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn uprightd_drives_the_virtual_robot_over_can_and_counts_foreign_frames() {
    if !vcan_available("uprightd_drives_the_virtual_robot_over_can") {
        return;
    }
    let _bus = lock();
    let (_, robot) = wolfgang();
    let mut rig = Rig::new("can-interop");
    rig.virtual_robot(&["--fall", "front", "--rate-hz", "200"]);
    rig.daemon("[behaviour]\nauto_stand_up = false\n");
    let s = rig.wait_for("lying front", 60.0, |s| s["lying"] == "front");
    assert_eq!(s["io"], "can", "{s}");
    // candump sees our 8-byte command frames to the configured ids. It captures a number of
    // frames, not a time window: in the emulated guest its own start can take seconds. How many
    // of them are our commands depends on how fast the daemon runs against the virtual robot's
    // own traffic there (3000 frames held 61-97 per actuator in one run, 9 in a loaded one).
    let dump = rig.dir.join("candump.log");
    let out = Command::new("timeout")
        .args(["60", "candump", "-L", "-n", "6000", BUS])
        .stdin(Stdio::null())
        .output()
        .expect("candump (can-utils) installed");
    std::fs::write(&dump, &out.stdout).expect("candump log");
    for role in [Role::RKnee, Role::LHipPitch, Role::HeadPan] {
        let id = u32::from(robot.joints[role].id);
        let n = dumped_commands(&dump, id);
        assert!(
            n > 10,
            "candump: {n} command frames to 0x{id:03X} ({role:?})"
        );
    }
    // Foreign frames: an unknown id, and a wrong-length reply naming a known actuator.
    let errors_before = s["io_errors"].as_u64().expect("io_errors");
    cansend("123#DEAD");
    cansend(&format!(
        "{:03X}#{:02X}0102",
        robot.host_id,
        robot.joints[Role::RKnee].id
    ));
    rig.wait_for("the foreign frames in io_errors", 20.0, |s| {
        s["io_errors"]
            .as_u64()
            .is_some_and(|n| n >= errors_before + 2)
    });
    // By kind, from the daemon's final counters.
    let line = daemon_counters(&mut rig);
    println!("{line}");
    assert_eq!(counter(&line, "unknown_id"), 1, "{line}");
    assert_eq!(counter(&line, "wrong_length"), 1, "{line}");
    assert_eq!(counter(&line, "bus_off"), 0, "{line}");
    assert!(counter(&line, "accepted") > 1000, "{line}");
}

/// At the production rate and watchdog limits, on a clock slowed by `UPRIGHT_CAN_SLOWDOWN`
/// when the guest cannot keep real-time pace (see the module docs).
#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn uprightd_stands_the_virtual_robot_up_over_can() {
    if !vcan_available("uprightd_stands_the_virtual_robot_up_over_can") {
        return;
    }
    let _bus = lock();
    let slowdown = slowdown_from_env();
    let wall = |clock_s: f64| clock_s * f64::from(slowdown);
    let mut rig = Rig::slowed("can-e2e", slowdown);
    rig.virtual_robot(&["--fall", "back", "--rate-hz", "500"]);
    // The real-time settings of config/can.toml: a loop on SCHED_FIFO is not preempted by the
    // virtual robot's physics sharing the guest's two vCPUs (one such stall of 0.93 s once
    // outlasted the stale-data limit of a 20x slowed clock, 0.4 s wall).
    rig.daemon(
        "[behaviour]\nauto_stand_up = false\n[rt]\nfifo_priority = 80\nlock_memory = true\n",
    );
    rig.wait_for("lying back", wall(30.0), |s| s["lying"] == "back");
    let t0 = Instant::now();
    let timeout = wall(20.0).to_string();
    let out = rig.ctl(&["stand-up", "--wait", "--timeout", &timeout]);
    let wall_s = t0.elapsed().as_secs_f64();
    assert!(
        out.status.success(),
        "stand-up --wait failed: {}{}\nstatus {:?}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
        rig.status(),
        rig.logs()
    );
    let s = rig.status().expect("status");
    assert_eq!(s["state"], "standing", "{s}");
    assert!(faults(&s).is_empty(), "{s}");
    assert_eq!(s["loop"]["rate_hz"], 500.0, "{s}");
    assert_eq!(
        s["loop"]["rt_flags"],
        u64::from(RT_MLOCKALL | RT_SCHED_FIFO),
        "{s}"
    );
    println!(
        "stand-up over CAN: time to stand {:.2} s on the daemon clock (slowed {slowdown}x; \
         uprightctl waited {wall_s:.1} s wall), attempt {}, overruns {}, io_errors {}",
        s["last_time_to_stand_s"].as_f64().unwrap_or(f64::NAN),
        s["attempt"],
        s["loop"]["overruns"],
        s["io_errors"]
    );
}

#[test]
#[ignore = "needs a real vcan0: scripts/can-tests.sh runs it in a QEMU guest"]
fn a_virtual_robot_going_silent_latches_the_stale_faults() {
    if !vcan_available("a_virtual_robot_going_silent") {
        return;
    }
    let _bus = lock();
    let mut rig = Rig::new("can-silent");
    rig.virtual_robot(&[
        "--fall",
        "front",
        "--rate-hz",
        "200",
        "--silent-after-s",
        "3",
    ]);
    rig.daemon("[behaviour]\nauto_stand_up = false\n");
    let s = rig.wait_for("the stale faults", 60.0, |s| {
        let f = faults(s);
        f.contains(&"stale-joints".to_string()) || f.contains(&"stale-imu".to_string())
    });
    println!(
        "silent robot: faults {:?}, state {}",
        faults(&s),
        s["state"]
    );
    // Latched: still there a while later.
    std::thread::sleep(Duration::from_millis(500));
    let s = rig.status().expect("status");
    assert!(!faults(&s).is_empty(), "{s}");
}
