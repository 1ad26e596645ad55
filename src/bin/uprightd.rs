//! `uprightd`: the stand-up daemon, commanded over iceoryx2 (see `upright::daemon`).
//!
//! `uprightd [--config FILE]` runs it (default `config/sim.toml`: the in-process simulator);
//! `uprightd --check-config FILE` validates a configuration and its robot without starting.
//! Exit codes: 0 after a clean shutdown, 1 when the daemon cannot start (e.g. another daemon
//! serves the prefix), 2 for a bad configuration.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use clap::Parser;
use upright::daemon::clock::Clock;
use upright::daemon::config::{DaemonConfig, IoKind};
use upright::daemon::notify::Notifier;
use upright::daemon::recorder::FlightRecorder;
use upright::daemon::rt;
use upright::daemon::runner::{Daemon, LoopSettings};
use upright::daemon::supervisor::Supervisor;
use upright::engine::Engine;
use upright::io::RobotIo;
use upright::io::can::{CanIo, CanRobot};
use upright::io::shm::ShmIo;
use upright::io::sim::{SimIo, SimOptions};
use upright::ipc::server::IpcBridge;
use upright::sim::eval::load_robot;

#[derive(Parser)]
#[command(name = "uprightd", about = "The upright stand-up daemon", version)]
struct Cli {
    /// Configuration file.
    #[arg(long, default_value = "config/sim.toml")]
    config: PathBuf,
    /// Validate FILE (and the robot it names) and exit.
    #[arg(long, value_name = "FILE")]
    check_config: Option<PathBuf>,
}

/// The bundled file if `path` is the default relative path and the working directory lacks it.
fn resolve(path: &Path) -> PathBuf {
    if path.exists() || path.is_absolute() {
        return path.to_path_buf();
    }
    let bundled = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    if bundled.exists() {
        bundled
    } else {
        path.to_path_buf()
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let checking = cli.check_config.is_some();
    let file = resolve(cli.check_config.as_deref().unwrap_or(&cli.config));
    let config = match DaemonConfig::load(&file) {
        Ok(c) => c,
        Err(problems) => {
            eprintln!("uprightd: bad configuration:\n{problems}");
            return ExitCode::from(2);
        }
    };
    let (model, motions) = match load_robot(&config.robot) {
        Ok(r) => r,
        Err(e) => {
            eprintln!(
                "uprightd: bad configuration: {}: daemon.robot = {:?}: {e}",
                file.display(),
                config.robot
            );
            return ExitCode::from(2);
        }
    };
    if config.io == IoKind::Can
        && let Err(problems) = CanRobot::load(&model.dir)
    {
        eprintln!(
            "uprightd: bad configuration: io = \"can\" needs the robot's [can] mapping:\n{problems}"
        );
        return ExitCode::from(2);
    }
    if checking {
        println!(
            "{}: ok (robot {}, {} Hz, prefix {:?}, io {:?})",
            file.display(),
            model.name,
            config.rate_hz,
            config.prefix,
            config.io
        );
        return ExitCode::SUCCESS;
    }
    match run(&config, &model, motions.params()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("uprightd: {e}");
            ExitCode::from(1)
        }
    }
}

fn run(
    config: &DaemonConfig,
    model: &upright::model::RobotModel,
    params: upright::motion::MotionParams,
) -> Result<(), String> {
    let signals = Arc::new(AtomicU32::new(0));
    {
        let mut it = signal_hook::iterator::Signals::new([
            signal_hook::consts::SIGTERM,
            signal_hook::consts::SIGINT,
        ])
        .map_err(|e| format!("cannot install signal handlers: {e}"))?;
        let count = Arc::clone(&signals);
        std::thread::Builder::new()
            .name("upright-signals".into())
            .spawn(move || {
                for _ in it.forever() {
                    count.fetch_add(1, Ordering::Relaxed);
                }
            })
            .map_err(|e| format!("cannot start the signal thread: {e}"))?;
    }
    let ports = IpcBridge::start(&config.prefix).map_err(|e| e.to_string())?;
    let clock = Clock::start_slowed(config.clock_slowdown);
    if clock.slowdown() > 1 {
        eprintln!(
            "uprightd: WARNING: the daemon clock runs {}x slower than real time (daemon.clock_slowdown): a test stand setting, never for a robot",
            clock.slowdown()
        );
    }
    let supervisor = Supervisor::new(model, params, config.behaviour, config.watchdog);
    let stance = Engine::new(model, params).stance_joints();
    let io: Box<dyn RobotIo> = match config.io {
        IoKind::Sim => Box::new(
            SimIo::start(
                model,
                stance,
                params.stance.trunk_height_m,
                SimOptions {
                    fall: config.sim.fall,
                    world: config.sim.world,
                    faults: config.sim.faults,
                },
                clock,
            )
            .map_err(|e| e.to_string())?,
        ),
        IoKind::Can => {
            let robot = CanRobot::load(&model.dir).map_err(|e| e.to_string())?;
            Box::new(CanIo::start(model, &robot, &config.can, clock).map_err(|e| e.to_string())?)
        }
        IoKind::Shm => Box::new(
            ShmIo::start(&config.prefix, config.shm.gains(model), clock)
                .map_err(|e| e.to_string())?,
        ),
    };
    let capacity = (config.recorder.seconds * config.rate_hz).ceil() as usize;
    let recorder = FlightRecorder::start(capacity, &config.recorder.dir)?;
    let rt_status = rt::apply(&config.rt);
    for line in rt_status.describe() {
        eprintln!("uprightd: rt: {line}");
    }
    eprintln!(
        "uprightd: robot {} on {} at {} Hz, prefix {:?}, auto stand-up {}",
        model.name,
        io_name(config.io),
        config.rate_hz,
        config.prefix,
        if config.behaviour.auto_stand_up {
            "on"
        } else {
            "off"
        }
    );
    let mut daemon = Daemon::new(
        supervisor,
        io,
        ports,
        recorder,
        clock,
        LoopSettings {
            rate_hz: config.rate_hz,
            status_rate_hz: config.status_rate_hz,
            dump_on_fault: config.recorder.dump_on_fault,
        },
        rt_status,
        &model.name,
        Notifier::from_env(),
        signals,
    );
    daemon.run();
    let s = daemon.supervisor();
    eprintln!(
        "uprightd: stopped ({}; stand-ups {}, faults 0x{:x})",
        s.state(),
        s.stand_ups(),
        s.faults()
    );
    Ok(())
}

fn io_name(io: IoKind) -> &'static str {
    match io {
        IoKind::Sim => "the simulator",
        IoKind::Can => "SocketCAN",
        IoKind::Shm => "shared memory (<prefix>robot/state, <prefix>robot/goals)",
    }
}
