//! End-to-end tests of `uprightd`: the real daemon process with the simulator backend, talked
//! to over real iceoryx2 by the real `uprightctl` (and, for malformed requests, the client
//! library). Each test uses its own service prefix and temporary directory and kills and
//! removes what it started, also when it fails.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::process::Command;
use std::time::{Duration, Instant};

use upright::ipc::client::DaemonClient;
use upright::ipc::{CommandKind, CommandRequest, PROTOCOL_VERSION, ReplyCode, WireDirection};

mod common;

use common::daemon::{Daemon, UPRIGHTCTL, UPRIGHTD, faults, serial, state, unique, write_config};

#[test]
fn a_fallen_robot_stands_up_by_itself() {
    let _serial = serial();
    // From the back: Wolfgang's front motion is still fragile against the loop's timing jitter
    // (see the README's success table); this test is about the daemon's automatic stand-up.
    let d = Daemon::start("auto", "", "[sim]\nfall = \"back\"\n");
    let s = d.wait_for("an automatic stand-up", 30.0, |s| state(s) == "standing");
    assert_eq!(s["stand_ups"], 1, "{s}");
    assert_eq!(s["last_result"], "stood", "{s}");
    let t = s["last_time_to_stand_s"].as_f64().expect("time to stand");
    assert!(t > 1.0 && t < 20.0, "time to stand {t} s");
    assert!(faults(&s).is_empty(), "{s}");
}

#[test]
fn a_commanded_stand_up_with_wait_succeeds_and_status_has_its_fields() {
    let _serial = serial();
    let d = Daemon::start(
        "wait",
        "",
        "[behaviour]\nauto_stand_up = false\n[sim]\nfall = \"back\"\n",
    );
    let s = d.wait_for("the fall to settle", 10.0, |s| {
        s["lying"] == "back" && s["time_s"].as_f64() > Some(1.5)
    });
    for key in [
        "pid",
        "robot",
        "io",
        "state",
        "motion",
        "phase",
        "phase_name",
        "progress",
        "last_result",
        "last_time_to_stand_s",
        "attempt",
        "stand_ups",
        "auto_stand_up",
        "lying",
        "faults",
        "fused_pitch_rad",
        "fused_roll_rad",
        "loop",
    ] {
        assert!(s.get(key).is_some(), "status lacks {key}: {s}");
    }
    for key in [
        "rate_hz",
        "ticks",
        "overruns",
        "worst_latency_us",
        "p99_latency_us",
        "rt_flags",
    ] {
        assert!(s["loop"].get(key).is_some(), "status.loop lacks {key}: {s}");
    }
    assert_eq!(s["robot"], "wolfgang");
    assert_eq!(s["io"], "sim");
    assert_eq!(s["auto_stand_up"], false);
    assert_eq!(s["loop"]["rate_hz"], 500.0);
    let out = d.ctl(&["stand-up", "--wait", "--timeout", "30"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "stand-up --wait failed: {}{}\n{}",
        text,
        String::from_utf8_lossy(&out.stderr),
        d.log()
    );
    assert!(text.contains("stood up in"), "{text}");
    let s = d.status().expect("status");
    assert_eq!(state(&s), "standing");
}

#[test]
fn sigterm_during_a_stand_up_ends_limp_with_exit_0() {
    let _serial = serial();
    let mut d = Daemon::start("term", "", "[sim]\nfall = \"front\"\n");
    d.wait_for("the stand-up to run", 20.0, |s| {
        state(s) == "standing-up" && s["progress"].as_f64() > Some(0.2)
    });
    d.signal("-TERM");
    let code = d.wait_exit(10.0);
    assert_eq!(code, Some(0), "log:\n{}", d.log());
    let log = d.log();
    assert!(log.contains("stopped (limp"), "log:\n{log}");
}

#[test]
fn sigterm_while_standing_sits_down_first() {
    let _serial = serial();
    let mut d = Daemon::start("term-standing", "", "[sim]\nfall = \"none\"\n");
    d.wait_for("holding", 10.0, |s| state(s) == "holding");
    std::thread::sleep(Duration::from_millis(500));
    d.signal("-TERM");
    let s = d.wait_for("the sit-down", 5.0, |s| state(s) == "sitting-down");
    assert_eq!(s["motion"], "descend");
    let code = d.wait_exit(10.0);
    assert_eq!(code, Some(0), "log:\n{}", d.log());
    assert!(d.log().contains("stopped (limp"), "log:\n{}", d.log());
}

#[test]
fn a_stale_imu_latches_a_fault_and_sits_down() {
    let _serial = serial();
    let d = Daemon::start(
        "stale",
        "",
        "[sim]\nfall = \"none\"\n[sim.faults]\nstale_imu_at_s = 2.0\n",
    );
    let s = d.wait_for("the stale-imu fault", 15.0, |s| {
        faults(s).contains(&"stale-imu".to_string())
    });
    assert!(
        matches!(state(&s), "sitting-down" | "safe-hold"),
        "reaction: {s}"
    );
    assert_eq!(s["motion"], "descend", "an upright robot sits down: {s}");
    // Latched: still there a while later, and stand-up is refused.
    std::thread::sleep(Duration::from_millis(500));
    let s = d.status().expect("status");
    assert!(faults(&s).contains(&"stale-imu".to_string()), "{s}");
    let out = d.ctl(&["stand-up", "--direction", "front"]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stderr).contains("faulted"));
}

#[test]
fn a_nan_imu_latches_a_fault_and_holds_softly_when_lying() {
    let _serial = serial();
    let d = Daemon::start(
        "nan",
        "",
        "[behaviour]\nauto_stand_up = false\n[sim]\nfall = \"front\"\n[sim.faults]\nnan_imu_at_s = 2.0\n",
    );
    let s = d.wait_for("the non-finite-input fault", 15.0, |s| {
        faults(s).contains(&"non-finite-input".to_string())
    });
    assert_eq!(state(&s), "safe-hold", "{s}");
    assert!(
        s["fused_pitch_rad"].as_f64().is_some_and(f64::is_finite),
        "{s}"
    );
    // Clearing does not help while the IMU still reads NaN: the fault comes back.
    assert!(d.ctl(&["clear-fault"]).status.success());
    std::thread::sleep(Duration::from_millis(300));
    let s = d.status().expect("status");
    assert!(faults(&s).contains(&"non-finite-input".to_string()), "{s}");
}

#[test]
fn a_frozen_joint_during_a_stand_up_latches_a_tracking_fault() {
    let _serial = serial();
    let d = Daemon::start(
        "frozen",
        "",
        "[sim]\nfall = \"front\"\n[sim.faults]\nfreeze_joint = \"r_knee\"\nfreeze_joint_at_s = 3.5\n",
    );
    let s = d.wait_for("the joint-tracking fault", 20.0, |s| {
        faults(s).contains(&"joint-tracking".to_string())
    });
    assert!(
        matches!(state(&s), "safe-hold" | "sitting-down"),
        "reaction: {s}"
    );
    // The fault wrote a flight-recorder dump (by the writer thread, soon after), a valid
    // telemetry CSV whose last rows show the fault.
    let end = Instant::now() + Duration::from_secs(5);
    let dump = loop {
        let found = std::fs::read_dir(d.dir.join("recorder"))
            .expect("recorder dir")
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|x| x == "csv"));
        match found {
            Some(p) => break p,
            None if Instant::now() < end => std::thread::sleep(Duration::from_millis(50)),
            None => panic!("no flight-recorder dump after the fault"),
        }
    };
    let rows = upright::ipc::csv::read(std::io::BufReader::new(
        std::fs::File::open(&dump).expect("dump"),
    ))
    .expect("valid CSV");
    assert!(rows.len() > 500, "{} rows", rows.len());
    let last = rows.last().expect("rows");
    assert_ne!(
        last.faults & upright::ipc::fault::JOINT_TRACKING,
        0,
        "{last:?}"
    );
}

#[test]
fn unknown_and_busy_commands_are_rejected_with_their_reason() {
    let _serial = serial();
    let d = Daemon::start(
        "reject",
        "",
        "[behaviour]\nauto_stand_up = false\n[sim]\nfall = \"front\"\n",
    );
    d.wait_for("lying", 10.0, |s| {
        s["lying"] == "front" && s["time_s"].as_f64() > Some(1.5)
    });
    let mut c = DaemonClient::connect(&d.prefix).expect("connect");
    let raw = |command: u32, direction: u32| CommandRequest {
        version: PROTOCOL_VERSION,
        command,
        direction,
        reserved: 0,
        id: 77,
    };
    let r = c
        .request_raw(raw(99, 0), Duration::from_secs(2))
        .expect("reply");
    assert_eq!(r.code, ReplyCode::UnknownCommand as u32);
    assert_eq!(r.id, 77);
    let r = c
        .request_raw(raw(CommandKind::StandUp as u32, 42), Duration::from_secs(2))
        .expect("reply");
    assert_eq!(r.code, ReplyCode::UnknownDirection as u32);
    let mut old = raw(CommandKind::Hold as u32, 0);
    old.version = PROTOCOL_VERSION + 1;
    let r = c.request_raw(old, Duration::from_secs(2)).expect("reply");
    assert_eq!(r.code, ReplyCode::VersionMismatch as u32);
    let r = c
        .request(
            CommandKind::StandUp,
            WireDirection::Auto,
            Duration::from_secs(2),
        )
        .expect("reply");
    assert_eq!(r.code, ReplyCode::Accepted as u32);
    let out = d.ctl(&["stand-up"]);
    assert_eq!(out.status.code(), Some(3), "{out:?}");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("busy"),
        "{out:?}"
    );
}

#[test]
fn a_second_daemon_on_the_same_prefix_refuses_to_start() {
    let _serial = serial();
    let d = Daemon::start("second", "", "[sim]\nfall = \"none\"\n");
    let config = write_config(&d.dir, &d.prefix, "", "[sim]\nfall = \"none\"\n");
    let out = Command::new(UPRIGHTD)
        .arg("--config")
        .arg(&config)
        .output()
        .expect("second uprightd");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("another uprightd already serves the prefix"),
        "{err}"
    );
    assert!(d.status().is_some(), "the first daemon still answers");
}

#[test]
fn a_bad_config_is_rejected_naming_the_key() {
    let _serial = serial();
    let dir = std::env::temp_dir().join(format!("uprightd-test-{}", unique("badcfg")));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[daemon]\nrate_hz = 5000\n[behaviour]\nretries = 3\n",
    )
    .expect("write");
    for flag in ["--check-config", "--config"] {
        let out = Command::new(UPRIGHTD)
            .arg(flag)
            .arg(&file)
            .output()
            .expect("uprightd");
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("daemon.rate_hz") && err.contains("5000"),
            "{err}"
        );
        assert!(err.contains("behaviour.retries"), "{err}");
        assert!(err.contains("bad.toml"), "{err}");
    }
    let good = Command::new(UPRIGHTD)
        .args([
            "--check-config",
            concat!(env!("CARGO_MANIFEST_DIR"), "/config/sim.toml"),
        ])
        .output()
        .expect("uprightd");
    assert!(good.status.success(), "{good:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn uprightctl_without_a_daemon_says_so() {
    let _serial = serial();
    let out = Command::new(UPRIGHTCTL)
        .args([
            "--prefix",
            &format!("upright-test/{}/", unique("nobody")),
            "status",
        ])
        .output()
        .expect("uprightctl");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no uprightd is running"), "{err}");
}

#[test]
fn record_and_dump_write_telemetry_csv() {
    let _serial = serial();
    let d = Daemon::start("record", "", "[sim]\nfall = \"none\"\n");
    let rec = d.dir.join("rec.csv");
    let out = d.ctl(&[
        "record",
        "--seconds",
        "0.5",
        "--out",
        rec.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{out:?}");
    let rows = upright::ipc::csv::read(std::io::BufReader::new(
        std::fs::File::open(&rec).expect("csv"),
    ))
    .expect("valid CSV");
    // 0.5 s at 500 Hz, with slack for the subscription's start.
    assert!(
        rows.len() >= 150 && rows.len() <= 300,
        "{} rows",
        rows.len()
    );
    let dump = d.dir.join("dump.csv");
    let out = d.ctl(&["dump", "--out", dump.to_str().expect("path")]);
    assert!(out.status.success(), "{out:?}");
    let rows = upright::ipc::csv::read(std::io::BufReader::new(
        std::fs::File::open(&dump).expect("csv"),
    ))
    .expect("valid CSV");
    assert!(rows.len() > 100, "{} rows", rows.len());
    assert!(
        rows.windows(2).all(|w| w[1].t_ns > w[0].t_ns),
        "dump rows in time order"
    );
}
