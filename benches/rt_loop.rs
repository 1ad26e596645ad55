//! Wake-up latency of the daemon's loop clock: a 500 Hz [`Ticker`] (absolute deadlines,
//! `clock_nanosleep`) run for `UPRIGHT_BENCH_SECONDS` (default 10) twice, first with normal
//! scheduling, then with SCHED_FIFO priority 80 and `mlockall` applied by [`rt::apply`], each on
//! a fresh thread. Prints p50 / p99 / p99.9 / max latency (woke − deadline) in µs, ticks and
//! skipped periods per run, and says so when a real-time step is denied.
//!
//! A latency distribution, not a throughput, so no criterion. Percentiles are upper bucket edges
//! (≤ 12.5 % high, see `LoopStats`); max is exact. Without `--bench` (as a test target) it runs
//! a few ticks only, as a smoke test.
//!
//! `cargo bench --bench rt_loop`, or `UPRIGHT_BENCH_SECONDS=60 cargo bench --bench rt_loop`.
//! Run as root (or with `ulimit -r 95 -l unlimited`) to get SCHED_FIFO.
#![allow(missing_docs)]

use upright::daemon::rt::{self, LoopStats, RtSettings, RtStatus, Step, Ticker};

/// 500 Hz.
const PERIOD_NS: u64 = 2_000_000;
const DEFAULT_SECONDS: f64 = 10.0;
/// Ticks per run when run as a test rather than a bench.
const SMOKE_TICKS: u64 = 25;

fn main() {
    let bench_mode = std::env::args().any(|a| a == "--bench");
    let ticks = if bench_mode {
        let seconds = match std::env::var("UPRIGHT_BENCH_SECONDS") {
            Err(_) => DEFAULT_SECONDS,
            Ok(v) => match v.trim().parse::<f64>() {
                Ok(s) if s.is_finite() && s > 0.0 => s,
                _ => {
                    eprintln!(
                        "UPRIGHT_BENCH_SECONDS = {v:?}: expected a positive number of seconds"
                    );
                    std::process::exit(2);
                }
            },
        };
        ((seconds * 1e9 / PERIOD_NS as f64).round() as u64).max(1)
    } else {
        SMOKE_TICKS
    };
    println!(
        "rt_loop: {} Hz ticker, {ticks} ticks ({:.1} s) per run, latency = woke - deadline",
        1_000_000_000 / PERIOD_NS,
        ticks as f64 * PERIOD_NS as f64 * 1e-9
    );
    run("normal scheduling", RtSettings::default(), ticks);
    run(
        "SCHED_FIFO 80 + mlockall",
        RtSettings {
            fifo_priority: Some(80),
            lock_memory: true,
            ..RtSettings::default()
        },
        ticks,
    );
}

fn run(label: &str, settings: RtSettings, ticks: u64) {
    let worker = std::thread::Builder::new()
        .name("rt_loop".into())
        .spawn(move || {
            let status = rt::apply(&settings);
            let mut stats = LoopStats::new();
            let mut ticker = Ticker::new(PERIOD_NS);
            for _ in 0..ticks {
                let wake = ticker.wait();
                stats.record(&wake);
            }
            (status, stats)
        });
    let joined = match worker {
        Ok(handle) => handle.join(),
        Err(e) => {
            eprintln!("{label}: cannot spawn the loop thread: {e}");
            std::process::exit(1);
        }
    };
    let Ok((status, stats)) = joined else {
        eprintln!("{label}: the loop thread panicked");
        std::process::exit(1);
    };
    report(label, &status, &stats);
}

fn report(label: &str, status: &RtStatus, stats: &LoopStats) {
    let us = |ns: u64| ns as f64 * 1e-3;
    println!(
        "{label:<26} p50 {:>8.1} µs  p99 {:>8.1} µs  p99.9 {:>8.1} µs  max {:>8.1} µs  ticks {}  overruns {} (in {} ticks)",
        us(stats.percentile_ns(50.0)),
        us(stats.percentile_ns(99.0)),
        us(stats.percentile_ns(99.9)),
        us(stats.worst_latency_ns()),
        stats.ticks(),
        stats.overruns(),
        stats.overrun_ticks(),
    );
    for line in status.describe() {
        if line.step() != Step::NotRequested {
            println!("{:<26} {line}", "");
        }
    }
    if matches!(status.sched_fifo, Step::Denied(_)) {
        println!(
            "{:<26} SCHED_FIFO was denied: these numbers are for normal scheduling",
            ""
        );
    }
}
