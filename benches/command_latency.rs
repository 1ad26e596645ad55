//! Command → first new goal latency of a running `uprightd` (simulator backend), measured by a
//! client over real iceoryx2: the time from sending a command to (a) its reply and (b) the
//! first telemetry sample whose goals show the command's effect (stiffness toggled by `limp` /
//! `hold`). Prints the median, p99 and worst over `UPRIGHT_BENCH_COMMANDS` commands (default
//! 200).
//!
//! `cargo bench --bench command_latency` (run as root to let the daemon use SCHED_FIFO: set
//! `UPRIGHT_BENCH_FIFO=80`). Not a criterion bench: a latency distribution across processes.
#![allow(clippy::expect_used, clippy::panic)]

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use upright::ipc::client::DaemonClient;
use upright::ipc::{CommandKind, ReplyCode, WireDirection};

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p / 100.0) * (sorted.len() - 1) as f64).round() as usize;
    sorted[k.min(sorted.len() - 1)]
}

fn report(name: &str, mut v: Vec<f64>) {
    v.sort_by(f64::total_cmp);
    println!(
        "{name}: median {:.0} µs, p99 {:.0} µs, max {:.0} µs ({} commands)",
        percentile(&v, 50.0),
        percentile(&v, 99.0),
        v.last().copied().unwrap_or(f64::NAN),
        v.len()
    );
}

fn main() {
    // `cargo bench --no-run` builds this; `cargo test --benches` runs it with --test-ish args.
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let commands: usize = std::env::var("UPRIGHT_BENCH_COMMANDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let fifo: u8 = std::env::var("UPRIGHT_BENCH_FIFO")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!("upright-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let prefix = format!("upright-bench/{}/", std::process::id());
    let config = dir.join("bench.toml");
    std::fs::write(
        &config,
        format!(
            "[daemon]\nprefix = \"{prefix}\"\n[rt]\nfifo_priority = {fifo}\nlock_memory = {}\n[behaviour]\nauto_stand_up = false\n[recorder]\ndir = \"rec\"\n[sim]\nfall = \"none\"\n",
            fifo > 0
        ),
    )
    .expect("config");
    let mut daemon = Command::new(env!("CARGO_BIN_EXE_uprightd"))
        .arg("--config")
        .arg(&config)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start uprightd");
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut client = loop {
        if let Ok(c) = DaemonClient::connect(&prefix)
            && c.status(Duration::from_millis(200)).is_ok()
        {
            break c;
        }
        assert!(Instant::now() < deadline, "uprightd did not start");
        std::thread::sleep(Duration::from_millis(50));
    };
    let telemetry = client.telemetry().expect("telemetry");
    let mut rows = Vec::new();
    let mut reply_us = Vec::new();
    let mut goal_us = Vec::new();
    for k in 0..commands {
        let (kind, want_stiff) = if k % 2 == 0 {
            (CommandKind::Limp, false)
        } else {
            (CommandKind::Hold, true)
        };
        std::thread::sleep(Duration::from_millis(20));
        rows.clear();
        let _ = telemetry.drain(&mut rows);
        rows.clear();
        let t0 = Instant::now();
        let reply = client
            .request(kind, WireDirection::Auto, Duration::from_secs(2))
            .expect("reply");
        reply_us.push(t0.elapsed().as_secs_f64() * 1e6);
        assert_eq!(reply.code, ReplyCode::Accepted as u32);
        let end = t0 + Duration::from_secs(1);
        'wait: while Instant::now() < end {
            let _ = telemetry.drain(&mut rows);
            for r in &rows {
                if (r.stiffness > 0.0) == want_stiff {
                    goal_us.push(t0.elapsed().as_secs_f64() * 1e6);
                    break 'wait;
                }
            }
            rows.clear();
            std::hint::spin_loop();
        }
    }
    let status = client.status(Duration::from_secs(1)).expect("status");
    let _ = Command::new("kill")
        .args(["-TERM", &daemon.id().to_string()])
        .status();
    let _ = daemon.wait();
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "uprightd at 500 Hz, SCHED_FIFO {} (rt flags 0x{:x}); the IPC thread polls every {} µs",
        if fifo > 0 { "requested" } else { "off" },
        status.stats.rt_flags,
        upright::ipc::server::IPC_POLL.as_micros()
    );
    report("command → reply", reply_us);
    report("command → first new goal (telemetry)", goal_us);
    println!(
        "loop: p99 wake-up latency {:.0} µs, worst {:.0} µs, worst tick {:.0} µs, overruns {}",
        status.stats.p99_latency_ns as f64 * 1e-3,
        status.stats.worst_latency_ns as f64 * 1e-3,
        status.stats.worst_tick_ns as f64 * 1e-3,
        status.stats.overruns
    );
}
