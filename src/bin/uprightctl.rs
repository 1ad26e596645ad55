//! `uprightctl`: commands and inspects a running `uprightd` over iceoryx2.
//!
//! Exit codes: 0 success; 1 no daemon (or an IPC error); 2 bad usage; 3 command rejected
//! (the reason is printed); 4 the stand-up failed (`--wait`); 5 timed out (`--wait`).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use upright::ipc::client::DaemonClient;
use upright::ipc::{
    AttemptResult, CommandKind, DaemonState, ReplyCode, StatusMsg, WireDirection, WireMotion, csv,
    fault,
};

#[derive(Parser)]
#[command(name = "uprightctl", about = "Command and inspect uprightd", version)]
struct Cli {
    /// Service-name prefix of the daemon.
    #[arg(long, global = true, env = "UPRIGHT_PREFIX", default_value = upright::ipc::DEFAULT_PREFIX)]
    prefix: String,
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print the daemon's status.
    Status {
        /// As JSON.
        #[arg(long)]
        json: bool,
        /// Keep printing (twice a second) until interrupted.
        #[arg(long)]
        watch: bool,
    },
    /// Stand up.
    StandUp {
        /// auto (from the IMU), front, back, left or right.
        #[arg(long, default_value = "auto")]
        direction: String,
        /// Wait for the result: exit 0 when standing, non-zero with the reason otherwise.
        #[arg(long)]
        wait: bool,
        /// Longest wait, s.
        #[arg(long, default_value_t = 60.0)]
        timeout: f64,
    },
    /// Safe sit-down.
    SitDown,
    /// Rise from sitting to standing.
    Rise {
        /// Wait for the result (as for stand-up).
        #[arg(long)]
        wait: bool,
        /// Longest wait, s.
        #[arg(long, default_value_t = 60.0)]
        timeout: f64,
    },
    /// Hold the current goals.
    Hold,
    /// Torque off.
    Limp,
    /// Clear latched faults.
    ClearFault,
    /// Record telemetry to CSV.
    Record {
        /// Duration, s.
        #[arg(long)]
        seconds: f64,
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write the flight recorder (the last seconds of telemetry) to a CSV file.
    Dump {
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
}

/// A failure with its exit code.
struct Failure(u8, String);

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(code, message)) => {
            eprintln!("uprightctl: {message}");
            ExitCode::from(code)
        }
    }
}

fn ipc(e: upright::ipc::server::IpcError) -> Failure {
    Failure(1, e.to_string())
}

const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

fn run(cli: &Cli) -> Result<(), Failure> {
    let mut client = DaemonClient::connect(&cli.prefix).map_err(ipc)?;
    match &cli.command {
        Cmd::Status { json, watch } => loop {
            let s = client.status(REPLY_TIMEOUT).map_err(ipc)?;
            println!(
                "{}",
                if *json {
                    status_json(&s)
                } else {
                    status_text(&s)
                }
            );
            if !watch {
                return Ok(());
            }
            std::thread::sleep(Duration::from_millis(500));
        },
        Cmd::StandUp {
            direction,
            wait,
            timeout,
        } => {
            let dir = WireDirection::from_name(direction).ok_or_else(|| {
                Failure(
                    2,
                    format!("unknown direction {direction:?} (auto, front, back, left, right)"),
                )
            })?;
            command_and_wait(&mut client, CommandKind::StandUp, dir, *wait, *timeout)
        }
        Cmd::Rise { wait, timeout } => command_and_wait(
            &mut client,
            CommandKind::Rise,
            WireDirection::Auto,
            *wait,
            *timeout,
        ),
        Cmd::SitDown => simple(&mut client, CommandKind::SitDown),
        Cmd::Hold => simple(&mut client, CommandKind::Hold),
        Cmd::Limp => simple(&mut client, CommandKind::Limp),
        Cmd::ClearFault => simple(&mut client, CommandKind::ClearFault),
        Cmd::Record { seconds, out } => record(&client, *seconds, out),
        Cmd::Dump { out } => dump(&mut client, out),
    }
}

fn send(
    client: &mut DaemonClient,
    kind: CommandKind,
    dir: WireDirection,
) -> Result<upright::ipc::CommandReply, Failure> {
    let reply = client.request(kind, dir, REPLY_TIMEOUT).map_err(ipc)?;
    match ReplyCode::try_from(reply.code) {
        Ok(ReplyCode::Accepted) => Ok(reply),
        Ok(code) => Err(Failure(
            3,
            format!("{kind} rejected: {code}{}", faults_suffix(reply.faults)),
        )),
        Err(raw) => Err(Failure(
            3,
            format!("{kind} rejected with unknown code {raw}"),
        )),
    }
}

fn faults_suffix(faults: u32) -> String {
    if faults == 0 {
        String::new()
    } else {
        format!(
            " (faults: {})",
            fault::names(faults).collect::<Vec<_>>().join(", ")
        )
    }
}

fn simple(client: &mut DaemonClient, kind: CommandKind) -> Result<(), Failure> {
    send(client, kind, WireDirection::Auto)?;
    println!("{kind}: accepted");
    Ok(())
}

fn command_and_wait(
    client: &mut DaemonClient,
    kind: CommandKind,
    dir: WireDirection,
    wait: bool,
    timeout_s: f64,
) -> Result<(), Failure> {
    let before = client.status(REPLY_TIMEOUT).map_err(ipc)?;
    send(client, kind, dir)?;
    if !wait {
        println!("{kind}: accepted");
        return Ok(());
    }
    let deadline = Instant::now() + Duration::from_secs_f64(timeout_s.max(0.0));
    loop {
        let s = client.status(REPLY_TIMEOUT).map_err(ipc)?;
        let result = AttemptResult::try_from(s.last_result).unwrap_or(AttemptResult::None);
        if s.stand_ups > before.stand_ups && s.state == DaemonState::Standing as u32 {
            println!(
                "stood up in {:.2} s ({} attempt{})",
                s.last_time_to_stand_s,
                s.attempt,
                if s.attempt == 1 { "" } else { "s" }
            );
            return Ok(());
        }
        if result == AttemptResult::GaveUp || s.faults != 0 || result == AttemptResult::Aborted {
            return Err(Failure(
                4,
                format!(
                    "{kind} failed: {result} after {} attempt(s), state {}{}",
                    s.attempt,
                    state_name(s.state),
                    faults_suffix(s.faults)
                ),
            ));
        }
        if Instant::now() >= deadline {
            return Err(Failure(
                5,
                format!(
                    "{kind}: not standing after {timeout_s} s (state {})",
                    state_name(s.state)
                ),
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn state_name(raw: u32) -> &'static str {
    DaemonState::try_from(raw).map_or("?", |s| s.name())
}

fn status_text(s: &StatusMsg) -> String {
    let motion = WireMotion::try_from(s.motion).map_or("?", |m| m.name());
    let result = AttemptResult::try_from(s.last_result).map_or("?", |m| m.name());
    let faults: Vec<_> = fault::names(s.faults).collect();
    format!(
        "uprightd (pid {}) robot {} io {}: {}\n  motion {motion} phase {} ({}) progress {:.0}%\n  last result {result}, time to stand {:.2} s, attempt {}, stand-ups {}\n  trunk pitch {:.1}° roll {:.1}°, auto stand-up {}\n  faults: {}\n  loop {} Hz: {} ticks, {} overruns, wake-up latency p99 {:.0} µs, worst {:.0} µs, worst tick {:.0} µs, rt 0x{:x} of 0x{:x}",
        s.pid,
        s.robot.as_str(),
        s.io.as_str(),
        state_name(s.state),
        s.phase,
        s.phase_name.as_str(),
        100.0 * s.progress,
        s.last_time_to_stand_s,
        s.attempt,
        s.stand_ups,
        s.fused_pitch_rad.to_degrees(),
        s.fused_roll_rad.to_degrees(),
        if s.auto_stand_up != 0 { "on" } else { "off" },
        if faults.is_empty() {
            "none".to_string()
        } else {
            faults.join(", ")
        },
        s.stats.rate_hz,
        s.stats.ticks,
        s.stats.overruns,
        s.stats.p99_latency_ns as f64 * 1e-3,
        s.stats.worst_latency_ns as f64 * 1e-3,
        s.stats.worst_tick_ns as f64 * 1e-3,
        s.stats.rt_flags,
        s.stats.rt_requested,
    )
}

fn status_json(s: &StatusMsg) -> String {
    let v = serde_json::json!({
        "pid": s.pid,
        "robot": s.robot.as_str(),
        "io": s.io.as_str(),
        "state": state_name(s.state),
        "motion": WireMotion::try_from(s.motion).map_or("?", |m| m.name()),
        "phase": s.phase,
        "phase_name": s.phase_name.as_str(),
        "progress": s.progress,
        "last_result": AttemptResult::try_from(s.last_result).map_or("?", |m| m.name()),
        "last_time_to_stand_s": s.last_time_to_stand_s,
        "attempt": s.attempt,
        "stand_ups": s.stand_ups,
        "auto_stand_up": s.auto_stand_up != 0,
        "lying": WireDirection::try_from(s.lying).map_or("?", |d| if d == WireDirection::Auto { "no" } else { d.name() }),
        "fused_pitch_rad": s.fused_pitch_rad,
        "fused_roll_rad": s.fused_roll_rad,
        "faults": fault::names(s.faults).collect::<Vec<_>>(),
        "fault_bits": s.faults,
        "time_s": s.t_ns as f64 * 1e-9,
        "loop": {
            "rate_hz": s.stats.rate_hz,
            "ticks": s.stats.ticks,
            "overruns": s.stats.overruns,
            "worst_latency_us": s.stats.worst_latency_ns as f64 * 1e-3,
            "p99_latency_us": s.stats.p99_latency_ns as f64 * 1e-3,
            "worst_tick_us": s.stats.worst_tick_ns as f64 * 1e-3,
            "rt_flags": s.stats.rt_flags,
            "rt_requested": s.stats.rt_requested,
        },
        "io_errors": s.io_errors,
    });
    v.to_string()
}

fn record(client: &DaemonClient, seconds: f64, out: &Path) -> Result<(), Failure> {
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(Failure(2, format!("--seconds {seconds}: must be > 0")));
    }
    let stream = client.telemetry().map_err(ipc)?;
    let mut rows = Vec::new();
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    while Instant::now() < end {
        stream.drain(&mut rows).map_err(ipc)?;
        std::thread::sleep(Duration::from_millis(10));
    }
    stream.drain(&mut rows).map_err(ipc)?;
    write_csv(out, &rows)?;
    println!("recorded {} ticks to {}", rows.len(), out.display());
    Ok(())
}

fn write_csv(out: &Path, rows: &[upright::ipc::TelemetryMsg]) -> Result<(), Failure> {
    let io = |e: std::io::Error| Failure(1, format!("{}: {e}", out.display()));
    let mut w = BufWriter::new(std::fs::File::create(out).map_err(io)?);
    csv::write_header(&mut w).map_err(io)?;
    for r in rows {
        csv::write_row(&mut w, r).map_err(io)?;
    }
    w.flush().map_err(io)
}

fn dump(client: &mut DaemonClient, out: &Path) -> Result<(), Failure> {
    let reply = send(client, CommandKind::Dump, WireDirection::Auto)?;
    let path = PathBuf::from(reply.path.as_str());
    let deadline = Instant::now() + Duration::from_secs(10);
    while !path.exists() {
        if Instant::now() >= deadline {
            return Err(Failure(
                5,
                format!("the daemon did not finish writing {}", path.display()),
            ));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    std::fs::copy(&path, out).map_err(|e| {
        Failure(
            1,
            format!("copy {} to {}: {e}", path.display(), out.display()),
        )
    })?;
    println!(
        "flight recorder written to {} (daemon copy {})",
        out.display(),
        path.display()
    );
    Ok(())
}
