//! The `upright plot` command line on telemetry CSVs written as the daemon writes them.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use upright::ipc::{DaemonState, TelemetryMsg, WireMotion, csv, fault};
use upright::joints::{ROLE_COUNT, Role};

fn upright() -> Command {
    Command::new(env!("CARGO_BIN_EXE_upright"))
}

/// A temp directory of its own for one test, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("upright-cli-plot-{}-{test}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the scratch dir");
        Scratch(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

/// 2 s at 500 Hz: holding, a front stand-up (sine-wave joints, measured lagging the goals,
/// the trunk rising from 90° pitch, two phases), a tracking fault into safe-hold, then limp.
fn synthetic_telemetry() -> Vec<TelemetryMsg> {
    let start_ns = 7_000_000_000u64;
    (0..1000u64)
        .map(|i| {
            let t = i as f64 * 0.002;
            let (state, motion, phase) = match t {
                t if t < 0.3 => (DaemonState::Holding, WireMotion::None, 0),
                t if t < 0.9 => (DaemonState::StandingUp, WireMotion::Front, 0),
                t if t < 1.5 => (DaemonState::StandingUp, WireMotion::Front, 1),
                t if t < 1.8 => (DaemonState::SafeHold, WireMotion::Front, 1),
                _ => (DaemonState::Limp, WireMotion::None, 0),
            };
            let mut m = TelemetryMsg {
                t_ns: start_ns + i * 2_000_000,
                state: state as u32,
                motion: motion as u32,
                phase,
                stiffness: if state == DaemonState::Limp { 0.0 } else { 1.0 },
                faults: if t >= 1.5 { fault::JOINT_TRACKING } else { 0 },
                tick_ns: 40_000,
                fused_pitch_rad: 1.5 * (1.0 - (t / 1.5).min(1.0)),
                fused_roll_rad: 0.05 * (7.0 * t).sin(),
                stabilizer_pitch_rad: [0.0; 3],
                stabilizer_roll_rad: [0.0; 3],
                ..TelemetryMsg::default()
            };
            m.stabilizer_pitch_rad[2] = 0.04 * (5.0 * t).sin();
            m.stabilizer_roll_rad[2] = -0.02 * (5.0 * t).cos();
            for k in 0..ROLE_COUNT {
                let w = 3.0 + k as f64 * 0.1;
                m.goals_rad[k] = 0.8 * (w * t).sin();
                m.measured_rad[k] = 0.75 * (w * (t - 0.03)).sin();
            }
            // The knee bends (negative in this convention): a distinct curve.
            m.goals_rad[Role::RKnee.index()] -= 1.0;
            m.measured_rad[Role::RKnee.index()] -= 1.0;
            m
        })
        .collect()
}

fn write_csv(path: &Path, rows: &[TelemetryMsg]) {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).expect("create the CSV"));
    csv::write_header(&mut out).expect("header");
    for r in rows {
        csv::write_row(&mut out, r).expect("row");
    }
    out.flush().expect("flush");
}

fn plot(input: &Path, png: &Path, title: Option<&str>) -> Output {
    let mut cmd = upright();
    cmd.arg("plot").arg(input).arg("--out").arg(png);
    if let Some(t) = title {
        cmd.args(["--title", t]);
    }
    cmd.output().expect("run upright plot")
}

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(
        bytes.len() > 33,
        "too short for a PNG: {} bytes",
        bytes.len()
    );
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "the first chunk is not IHDR");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    assert_eq!(be(8), 13, "IHDR length");
    (be(16), be(20))
}

#[test]
fn plot_writes_a_png_of_a_telemetry_recording() {
    let dir = Scratch::new("good");
    let (input, png) = (dir.path("telemetry.csv"), dir.path("telemetry.png"));
    write_csv(&input, &synthetic_telemetry());
    let out = plot(&input, &png, Some("synthetic front stand-up"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    let (w, h) = png_size(&std::fs::read(&png).expect("the PNG was written"));
    assert!(
        (800..=4000).contains(&w) && (600..=4000).contains(&h),
        "implausible size {w}x{h}"
    );
    // The default title (file name and duration) works too.
    let png2 = dir.path("default-title.png");
    let out = plot(&input, &png2, None);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(png_size(&std::fs::read(&png2).expect("PNG")), (w, h));
}

#[test]
fn plot_refuses_malformed_and_empty_csvs_naming_file_and_line() {
    let dir = Scratch::new("bad");
    let png = dir.path("out.png");

    let input = dir.path("malformed.csv");
    write_csv(&input, &synthetic_telemetry()[..3]);
    let mut text = std::fs::read_to_string(&input).expect("read back");
    text.push_str("0.010000,holding,none,0,not-a-number\n");
    std::fs::write(&input, text).expect("write");
    let out = plot(&input, &png, None);
    assert!(!out.status.success(), "a malformed CSV must fail");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("malformed.csv") && stderr.contains("line 5"),
        "names the file and line: {stderr}"
    );
    assert!(!png.exists(), "no PNG from a malformed CSV");

    let input = dir.path("header-only.csv");
    write_csv(&input, &[]);
    let out = plot(&input, &png, None);
    assert!(!out.status.success(), "an empty recording must fail");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("header-only.csv") && stderr.contains("no telemetry rows"),
        "{stderr}"
    );

    let out = plot(&dir.path("missing.csv"), &png, None);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("missing.csv"), "{stderr}");
}
