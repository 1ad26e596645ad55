//! `upright`: offline tools around the stand-up engine.
//!
//! - `upright trajectory --robot R --motion M`: plans motion M from a lying (or, for rise,
//!   descend and walkready, a zero) pose and prints the joint goals as CSV, one row per tick
//!   (`--targets`: the plan's joint targets before the servo-speed limit).
//! - `upright params --robot R --motion M`: the motion's parameters with value, unit, min and max
//!   as JSON (the optimizer's search space).
//! - `upright sim --robot R --fall F`: one simulated fall and stand-up, with a summary (or JSON),
//!   optionally a PNG plot and a CSV of every control tick.
//! - `upright eval`: a worker for optimizers, one JSON request per stdin line, one JSON result
//!   per stdout line (protocol in `upright::sim::eval`).
//! - `upright plot FILE --out FILE.png [--title T]`: plots a telemetry CSV (`uprightctl record`,
//!   flight-recorder dumps): leg and arm joints goal against measured, torso fused angles and
//!   stabilizer corrections, daemon states and faults marked.
//! - `upright virtual-robot --robot R --io can --bus vcan0`: a simulated robot behind a
//!   hardware interface (MIT-protocol actuators and a CAN IMU), for testing `uprightd` against
//!   it; `--silent-after-s S` stops it answering after S s (watchdog tests).
//! - `upright virtual-robot --robot R --io shm [--prefix P]`: the same behind the shared-memory
//!   topics `<prefix>robot/state` and `<prefix>robot/goals` (`upright::io::shm`), as a driver
//!   process would serve them.

use std::io::{BufReader, BufWriter, ErrorKind, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use nalgebra::{UnitQuaternion, Vector3};
use upright::engine::{Command, Direction, Engine, Input, State};
use upright::joints::{JointArray, Role};
use upright::model::RobotModel;
use upright::motion::{Motion, MotionConfig};
use upright::sim::eval;
use upright::sim::scenario;

#[derive(Parser)]
#[command(
    name = "upright",
    about = "Stand-up motions for humanoid robots",
    version
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print a motion's joint goals as CSV (time in s, then the 20 roles in rad).
    Trajectory {
        /// Robot name (a directory under robots/) or a path to a robot directory.
        #[arg(long)]
        robot: String,
        /// front, back, left, right, rise, descend or walkready.
        #[arg(long)]
        motion: String,
        /// Control rate, Hz (default: the daemon's and the simulator's). The arm IK tracks
        /// from the previous tick, so the goals depend on the rate.
        #[arg(long, default_value_t = 500.0)]
        rate_hz: f64,
        /// Print the plan's joint targets before the servo-speed limit instead of the goals:
        /// how fast these move is how fast the plan asks the servos to move (the optimizer's
        /// speed guard reads them).
        #[arg(long)]
        targets: bool,
    },
    /// Print a motion's parameters (value, unit, min, max) as JSON.
    Params {
        /// Robot name or directory.
        #[arg(long)]
        robot: String,
        /// front, back, left, right, rise, descend, walkready, or all.
        #[arg(long)]
        motion: String,
    },
    /// Simulate one fall and stand-up; print a summary (or JSON), optionally plot and CSV.
    Sim(SimArgs),
    /// Evaluation worker for optimizers: JSON requests on stdin, JSON results on stdout, one
    /// per line, until EOF.
    Eval,
    /// Plot a telemetry CSV (from `uprightctl record` or a flight-recorder dump) as a PNG.
    Plot(PlotArgs),
    /// Run a simulated robot behind a hardware interface (for testing uprightd against it),
    /// until SIGINT/SIGTERM.
    VirtualRobot(VirtualRobotArgs),
}

#[derive(Args)]
struct VirtualRobotArgs {
    /// Robot name or directory.
    #[arg(long)]
    robot: String,
    /// Interface: can (SocketCAN, see --bus) or shm (iceoryx2 shared memory, see --prefix).
    #[arg(long)]
    io: String,
    /// iceoryx2 service-name prefix for --io shm (the daemon's `[daemon] prefix`).
    #[arg(long, default_value = upright::ipc::DEFAULT_PREFIX)]
    prefix: String,
    /// Seed of the simulator (fall tilt, IMU noise).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// CAN interface(s), one per bus of the robot's [can] mapping (the last serves the rest).
    #[arg(long, default_value = "vcan0")]
    bus: Vec<String>,
    /// How the robot lies at the start: front, back, left, right, or none (standing).
    #[arg(long, default_value = "front")]
    fall: String,
    /// Simulator rate, Hz (also the IMU frame rate).
    #[arg(long, default_value_t = 500.0)]
    rate_hz: f64,
    /// Stop transmitting this many seconds after the controller enabled the actuators
    /// (first enter-motor-mode frame).
    #[arg(long)]
    silent_after_s: Option<f64>,
    /// Run N times slower than real time, on the same slowed clock as a daemon configured with
    /// `[daemon] clock_slowdown = N` (for machines that cannot simulate at real-time pace).
    #[arg(long, default_value_t = 1)]
    clock_slowdown: u32,
}

fn virtual_robot(args: &VirtualRobotArgs) -> Result<(), String> {
    use std::sync::Arc;
    use std::sync::atomic::AtomicBool;
    use upright::daemon::clock::Clock;
    use upright::io::can::{CanRobot, virtual_bus};
    use upright::io::sim::{SimIo, SimOptions};
    use upright::sim::WorldOptions;

    let (model, motions) = load(&args.robot)?;
    let fall = match args.fall.as_str() {
        "none" => None,
        name => Some(
            scenario::Fall::from_name(name)
                .ok_or_else(|| format!("unknown fall {name:?} (front, back, left, right, none)"))?,
        ),
    };
    if !(50.0..=2000.0).contains(&args.rate_hz) {
        return Err(format!("--rate-hz {}: expected 50 to 2000", args.rate_hz));
    }
    let max_slowdown = upright::daemon::clock::MAX_SLOWDOWN;
    if !(1..=max_slowdown).contains(&args.clock_slowdown) {
        return Err(format!(
            "--clock-slowdown {}: expected 1 to {max_slowdown}",
            args.clock_slowdown
        ));
    }
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| format!("cannot install signal handlers: {e}"))?;
    }
    let clock = Clock::start_slowed(args.clock_slowdown);
    let params = motions.params();
    let stance = Engine::new(&model, params).stance_joints();
    let options = SimOptions {
        fall,
        world: WorldOptions {
            dt_s: 1.0 / args.rate_hz,
            seed: args.seed,
            ..WorldOptions::default()
        },
        faults: Default::default(),
    };
    match args.io.as_str() {
        "can" => {
            let robot = CanRobot::load(&model.dir).map_err(|e| e.to_string())?;
            let sim = SimIo::start(&model, stance, params.stance.trunk_height_m, options, clock)
                .map_err(|e| e.to_string())?;
            eprintln!(
                "upright: virtual robot {} on CAN {:?} ({} actuators, IMU at {} Hz)",
                model.name,
                args.bus,
                Role::ALL.len(),
                args.rate_hz
            );
            let stats = virtual_bus::run(
                &robot,
                sim,
                &args.bus,
                virtual_bus::VirtualOptions {
                    imu_period_s: 1.0 / args.rate_hz,
                    silent_after_s: args.silent_after_s,
                },
                clock,
                &stop,
            )?;
            eprintln!("upright: virtual robot stopped: {stats:?}");
            Ok(())
        }
        "shm" => {
            use upright::io::virtual_robot::{self, VirtualBus, VirtualRobotOptions};
            let shm = VirtualRobotOptions {
                bus: VirtualBus::Shm {
                    prefix: args.prefix.clone(),
                },
                fall,
                seed: args.seed,
                dt_s: 1.0 / args.rate_hz,
                silent_after_s: args.silent_after_s,
                clock,
            };
            let report = virtual_robot::run(&model, params, &shm, &stop, || {
                eprintln!(
                    "upright: virtual robot {} on shm prefix {:?} ({}; torque off until the first goal with torque on)",
                    model.name,
                    args.prefix,
                    fall.map_or("standing".to_string(), |f| format!("{} fall", f.name())),
                );
            })?;
            eprintln!("upright: virtual robot stopped: {report:?}");
            Ok(())
        }
        other => Err(format!("unknown --io {other:?} (expected: can, shm)")),
    }
}

fn load(robot: &str) -> Result<(RobotModel, MotionConfig), String> {
    eval::load_robot(robot)
}

fn parse_motion(name: &str) -> Result<Motion, String> {
    Motion::from_name(name).ok_or_else(|| {
        let all: Vec<&str> = Motion::ALL.iter().map(|m| m.name()).collect();
        format!(
            "unknown motion {name:?} (expected one of: {})",
            all.join(", ")
        )
    })
}

fn lying(motion: Motion) -> (UnitQuaternion<f64>, Command) {
    let q = |axis: nalgebra::Unit<Vector3<f64>>, a: f64| UnitQuaternion::from_axis_angle(&axis, a);
    let half = core::f64::consts::FRAC_PI_2;
    match motion {
        Motion::Front => (
            q(Vector3::y_axis(), half),
            Command::StandUp(Direction::Front),
        ),
        Motion::Back => (
            q(Vector3::y_axis(), -half),
            Command::StandUp(Direction::Back),
        ),
        Motion::SideLeft => (
            q(Vector3::x_axis(), -half),
            Command::StandUp(Direction::Left),
        ),
        Motion::SideRight => (
            q(Vector3::x_axis(), half),
            Command::StandUp(Direction::Right),
        ),
        Motion::Rise => (UnitQuaternion::identity(), Command::Rise),
        Motion::Descend => (UnitQuaternion::identity(), Command::SitDown),
        Motion::Walkready => (UnitQuaternion::identity(), Command::Walkready),
    }
}

fn trajectory(robot: &str, motion: &str, rate_hz: f64, targets: bool) -> Result<(), Failure> {
    let motion = parse_motion(motion)?;
    if !(rate_hz.is_finite() && (1.0..=10_000.0).contains(&rate_hz)) {
        return Err(format!("--rate-hz {rate_hz} must be within [1, 10000]").into());
    }
    let (model, motions) = load(robot)?;
    let mut engine = Engine::new(&model, motions.params());
    let (trunk, command) = lying(motion);
    let joints = engine.stance_joints();
    let input = |t_ns: u64, trunk: UnitQuaternion<f64>, joints_rad: JointArray<f64>| Input {
        t_ns,
        joints_rad,
        imu_orientation: trunk * model.kinematics.imu_in_base.rotation,
        imu_angular_velocity_rad_s: Vector3::zeros(),
    };
    engine.tick(&input(0, trunk, joints));
    engine
        .command(command)
        .map_err(|e| format!("command refused: {e}"))?;
    let header: Vec<&str> = Role::ALL.iter().map(|r| r.key()).collect();
    let mut csv = BufWriter::new(std::io::stdout().lock());
    writeln!(csv, "t_s,phase,{}", header.join(",")).map_err(stdout_failure)?;
    let period_ns = (1e9 / rate_hz) as u64;
    let (mut t_ns, mut worst_leg, mut worst_arm) = (0u64, 0.0_f64, 0.0_f64);
    let mut previous = joints;
    let mut previous_planned = joints;
    // The goal, and the planned joint, moving fastest relative to its servo's no-load speed:
    // (ratio, role, speed, t, phase).
    let mut fastest = (0.0_f64, Role::ALL[0], 0.0_f64, 0.0_f64, "");
    let mut fastest_planned = fastest;
    // The goal furthest behind its target (goals are limited to the no-load speed): (lag, role,
    // t, phase).
    let mut behind = (0.0_f64, None, 0.0_f64, "");
    loop {
        let t_s = t_ns as f64 * 1e-9;
        // The trunk lies as it fell, except in stabilized phases: there it is where the plan
        // puts it (the right sole flat on the ground), so that the stabilizer, which corrects
        // only the difference, adds nothing that a real robot on its plan would not see.
        let planned = engine
            .plan()
            .map(|p| p.sample(t_s))
            .filter(|t| t.stabilized)
            .map_or(trunk, |t| t.r_sole.rotation.inverse());
        // The servos follow perfectly: the measured joints are the last goals.
        let out = *engine.tick(&input(t_ns, planned, previous));
        let planned_joints = *engine.planned_joints_rad();
        for r in Role::ALL {
            let no_load_rad_s = model.servos[r].no_load_speed_rad_s;
            for (best, now_rad, before_rad) in [
                (&mut fastest, out.goals_rad[r], previous[r]),
                (&mut fastest_planned, planned_joints[r], previous_planned[r]),
            ] {
                let speed_rad_s = (now_rad - before_rad).abs() * rate_hz;
                if t_ns > 0 && speed_rad_s / no_load_rad_s > best.0 {
                    *best = (
                        speed_rad_s / no_load_rad_s,
                        r,
                        speed_rad_s,
                        t_s,
                        out.phase_name,
                    );
                }
            }
        }
        if out.speed_lag_rad > behind.0 {
            behind = (out.speed_lag_rad, out.speed_lag_joint, t_s, out.phase_name);
        }
        previous = out.goals_rad;
        previous_planned = planned_joints;
        let printed = if targets {
            planned_joints
        } else {
            out.goals_rad
        };
        let row: Vec<String> = printed.0.iter().map(|g| format!("{g:.6}")).collect();
        writeln!(csv, "{t_s:.4},{},{}", out.phase_name, row.join(",")).map_err(stdout_failure)?;
        worst_leg = worst_leg.max(out.ik.leg_position_error_m);
        worst_arm = worst_arm.max(out.ik.arm_position_error_m);
        if !matches!(out.state, State::StandingUp | State::SittingDown) {
            break;
        }
        t_ns += period_ns;
    }
    csv.flush().map_err(stdout_failure)?;
    let duration = engine.plan().map_or(0.0, |p| p.duration_s());
    eprintln!(
        "{}: {} motion, {duration:.2} s; largest IK miss: legs {:.1} mm, arms {:.1} mm",
        model.name,
        motion.name(),
        worst_leg * 1e3,
        worst_arm * 1e3
    );
    for (what, (ratio, role, speed_rad_s, t_s, phase)) in [
        ("fastest goal", fastest),
        (
            "fastest planned joint (before the speed limit)",
            fastest_planned,
        ),
    ] {
        eprintln!(
            "{what}: {} {speed_rad_s:.1} rad/s at {t_s:.3} s ({phase}), {ratio:.2} x its servo's no-load speed",
            role.key(),
        );
    }
    match behind {
        (lag_rad, Some(role), t_s, phase) => eprintln!(
            "largest lag behind the plan: {} {lag_rad:.3} rad at {t_s:.3} s ({phase}): the plan asks \
             more than the servo's no-load speed (the servo cannot follow: a phase too short, or \
             a jump of the IK)",
            role.key()
        ),
        _ => eprintln!("largest lag behind the plan: none (every goal within its servo's speed)"),
    }
    Ok(())
}

fn params(robot: &str, motion: &str) -> Result<(), Failure> {
    let (_, motions) = load(robot)?;
    let sections: Vec<&str> = if motion == "all" {
        upright::motion::SECTIONS.iter().map(|(s, _)| *s).collect()
    } else {
        let m = parse_motion(motion)?;
        let mut s = m.sections().to_vec();
        s.push("stabilizer");
        s
    };
    let list: Vec<serde_json::Value> = motions
        .entries()
        .iter()
        .filter(|e| sections.contains(&e.section))
        .map(|e| {
            serde_json::json!({
                "name": format!("{}.{}", e.section, e.spec.key),
                "section": e.section,
                "key": e.spec.key,
                "value": e.value,
                "unit": e.spec.unit.symbol(),
                "min": e.min,
                "max": e.max,
                "doc": e.spec.doc,
            })
        })
        .collect();
    let json = serde_json::to_string_pretty(&list).map_err(|e| e.to_string())?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{json}").map_err(stdout_failure)?;
    Ok(())
}

/// Options of `upright sim`.
#[derive(Args)]
struct SimArgs {
    /// Robot name (a directory under robots/) or a path to a robot directory.
    #[arg(long)]
    robot: String,
    /// How the robot falls: front, back, left or right.
    #[arg(long)]
    fall: String,
    /// Seed of the terrain, the IMU noise, the fall's small tilt and (with --randomize)
    /// the randomization.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Random terrain amplitude, cm (0 to 5). Default: flat, or with --randomize the
    /// randomized terrain (0 to 1 cm).
    #[arg(long)]
    terrain_cm: Option<f64>,
    /// Servo command latency, simulation steps of 2 ms (0 to 256). Default: none, or with
    /// --randomize the randomized latency (0 to 2).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=i64::from(upright::sim::MAX_LATENCY_TICKS)))]
    latency_ticks: Option<u32>,
    /// Domain randomization drawn from the seed: terrain, friction, servo strength, mass,
    /// IMU noise, command latency.
    #[arg(long)]
    randomize: bool,
    /// Run the attempt to its end (10 s, or standing confirmed) instead of ending hopeless
    /// attempts early (fell back, head too low, IK out of reach, not upright).
    #[arg(long)]
    no_early_termination: bool,
    /// How often the engine may start the stand-up again when the robot falls back in its
    /// squat or rise (0: the paper's single attempt).
    #[arg(long, default_value_t = upright::engine::FALL_BACK_REPLANS, value_parser = clap::value_parser!(u8).range(0..=i64::from(upright::engine::MAX_FALL_BACK_REPLANS)))]
    replans: u8,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    json: bool,
    /// Write a PNG plot of the attempt (end-effector targets, leg joints, torso pitch).
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Write every control tick as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
}

fn sim(a: &SimArgs) -> Result<(), Failure> {
    let fall = eval::parse_fall(&a.fall)?;
    let terrain_cm = a
        .terrain_cm
        .map(eval::check_terrain_cm)
        .transpose()
        .map_err(|e| format!("--{}", e.replace('_', "-")))?;
    let (model, motions) = load(&a.robot)?;
    let opts = eval::scenario_options(
        fall,
        a.seed,
        terrain_cm,
        a.latency_ticks,
        a.randomize,
        !a.no_early_termination,
        a.replans,
    );
    let mut trace = Vec::new();
    let want_trace = a.plot.is_some() || a.csv.is_some();
    let start = Instant::now();
    let outcome = scenario::run(
        &model,
        &motions.params(),
        &opts,
        want_trace.then_some(&mut trace),
    )
    .map_err(|e| e.to_string())?;
    let wall_time_s = start.elapsed().as_secs_f64();
    if let Some(path) = &a.csv {
        write_csv(&trace, path)?;
    }
    let terrain_cm_used = opts.world.terrain_amplitude_m * 100.0;
    if let Some(path) = &a.plot {
        let title = format!(
            "{}: {} fall, seed {}, terrain {terrain_cm_used:.1} cm: {} ({})",
            model.name,
            fall.name(),
            a.seed,
            if outcome.success {
                "stood up"
            } else {
                "failed"
            },
            outcome.reason.name(),
        );
        upright::sim::plot::plot(&trace, &title, path)?;
    }
    let mut out = std::io::stdout().lock();
    if a.json {
        let ratio = outcome.sim_time_s / wall_time_s.max(1e-9);
        let mut m = serde_json::Map::new();
        m.insert("robot".into(), model.name.clone().into());
        m.insert("fall".into(), fall.name().into());
        m.insert("seed".into(), a.seed.into());
        m.insert("randomize".into(), a.randomize.into());
        m.insert("early_termination".into(), (!a.no_early_termination).into());
        m.insert("terrain_cm".into(), serde_json::json!(terrain_cm_used));
        m.extend(eval::outcome_json(&outcome));
        m.insert("wall_time_s".into(), serde_json::json!(wall_time_s));
        m.insert("real_time_factor".into(), serde_json::json!(ratio));
        writeln!(out, "{}", serde_json::Value::Object(m)).map_err(stdout_failure)?;
    } else {
        write_summary(
            &mut out,
            a,
            &model.name,
            fall.name(),
            terrain_cm_used,
            &outcome,
            wall_time_s,
        )
        .map_err(stdout_failure)?;
    }
    Ok(())
}

/// The human summary of one `upright sim` attempt.
fn write_summary(
    out: &mut impl Write,
    a: &SimArgs,
    robot: &str,
    fall: &str,
    terrain_cm_used: f64,
    outcome: &scenario::Outcome,
    wall_time_s: f64,
) -> std::io::Result<()> {
    let o = outcome;
    let ratio = o.sim_time_s / wall_time_s.max(1e-9);
    let verdict = if o.success {
        format!("stood up in {:.2} s", o.time_to_stand_s)
    } else {
        "did not stand up".to_owned()
    };
    writeln!(
        out,
        "{}: {} fall, seed {}{}, terrain {terrain_cm_used:.2} cm: {verdict}",
        robot,
        fall,
        a.seed,
        if a.randomize { ", randomized" } else { "" },
    )?;
    writeln!(
        out,
        "  success {}, reason {}, motion {}",
        o.success,
        o.reason.name(),
        o.motion.map_or("none", |m| m.name())
    )?;
    writeln!(
        out,
        "  time to stand {:.2} s; objectives S {:.1}, T {:.1}, P {:.1}, H {:.1}",
        o.time_to_stand_s, o.objectives.s, o.objectives.t, o.objectives.p, o.objectives.h
    )?;
    writeln!(
        out,
        "  min |fused pitch| {:.1} deg, max head height {:.3} m, self-collision ticks {}",
        o.min_abs_fused_pitch_deg, o.max_head_height_m, o.self_collision_ticks
    )?;
    if !o.self_collision_bodies.is_empty() {
        writeln!(
            out,
            "  bodies that touched each other: {}",
            o.self_collision_bodies.join(", ")
        )?;
    }
    writeln!(
        out,
        "  largest leg IK miss {:.1} mm, longest out of reach {:.2} s",
        1e3 * o.max_leg_ik_error_m,
        o.longest_ik_unreachable_s
    )?;
    if o.side_rolls > 1 {
        writeln!(
            out,
            "  rolled {} times before leaving the side",
            o.side_rolls
        )?;
    }
    if o.replans > 0 {
        writeln!(
            out,
            "  fell back in the squat and started again {} time(s)",
            o.replans
        )?;
    }
    writeln!(
        out,
        "  simulated {:.2} s in {wall_time_s:.2} s wall time ({ratio:.1}x real time)",
        o.sim_time_s
    )?;
    for (what, path) in [("plot", &a.plot), ("csv", &a.csv)] {
        if let Some(p) = path {
            writeln!(out, "  {what}: {}", p.display())?;
        }
    }
    Ok(())
}

fn write_csv(trace: &[scenario::TraceRow], path: &Path) -> Result<(), String> {
    let file = std::fs::File::create(path)
        .map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut w = BufWriter::new(file);
    eval::write_csv(trace, &mut w)
        .and_then(|()| w.flush())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Options of `upright plot`.
#[derive(Args)]
struct PlotArgs {
    /// Telemetry CSV to plot.
    #[arg(value_name = "FILE")]
    input: PathBuf,
    /// The PNG to write.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Plot title. Default: the input's file name and its duration.
    #[arg(long)]
    title: Option<String>,
}

fn plot(a: &PlotArgs) -> Result<(), Failure> {
    let name = a.input.display();
    let file = std::fs::File::open(&a.input).map_err(|e| format!("cannot open {name}: {e}"))?;
    let rows = upright::ipc::csv::read(BufReader::new(file)).map_err(|e| format!("{name}: {e}"))?;
    if rows.is_empty() {
        return Err(format!("{name}: no telemetry rows after the header").into());
    }
    let title = a.title.clone().unwrap_or_else(|| {
        let first = rows.first().map_or(0, |r| r.t_ns);
        let last = rows.last().map_or(0, |r| r.t_ns);
        let file_name = a
            .input
            .file_name()
            .map_or(name.to_string(), |f| f.to_string_lossy().into_owned());
        format!(
            "Telemetry {file_name}: {:.2} s, {} rows",
            last.saturating_sub(first) as f64 * 1e-9,
            rows.len()
        )
    });
    upright::sim::plot::plot_telemetry(&rows, &title, &a.out)?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "plot: {}", a.out.display()).map_err(stdout_failure)?;
    Ok(())
}

fn eval_worker() -> Result<(), Failure> {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    eval::serve(stdin.lock(), stdout.lock()).map_err(|e| io_failure("eval", e))
}

/// Why a subcommand stopped early.
enum Failure {
    /// An error for the user.
    Message(String),
    /// Whoever read stdout closed it (`upright trajectory … | head`): not an error, nothing
    /// more to say.
    StdoutClosed,
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Message(message)
    }
}

/// A failed read or write: a closed stdout pipe ends the command quietly, anything else is an
/// error whose message starts with `what`.
fn io_failure(what: &str, e: std::io::Error) -> Failure {
    match e.kind() {
        ErrorKind::BrokenPipe => Failure::StdoutClosed,
        _ => Failure::Message(format!("{what}: {e}")),
    }
}

/// A failed write to stdout.
fn stdout_failure(e: std::io::Error) -> Failure {
    io_failure("cannot write to stdout", e)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Trajectory {
            robot,
            motion,
            rate_hz,
            targets,
        } => trajectory(&robot, &motion, rate_hz, targets),
        Cmd::Params { robot, motion } => params(&robot, &motion),
        Cmd::Sim(args) => sim(&args),
        Cmd::Eval => eval_worker(),
        Cmd::Plot(args) => plot(&args),
        Cmd::VirtualRobot(args) => virtual_robot(&args).map_err(Failure::from),
    };
    match result {
        Ok(()) | Err(Failure::StdoutClosed) => ExitCode::SUCCESS,
        Err(Failure::Message(e)) => {
            eprintln!("upright: error: {e}");
            ExitCode::FAILURE
        }
    }
}
