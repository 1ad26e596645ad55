//! End-to-end tests of the shared-memory backend on the host: `upright virtual-robot --io shm`
//! (the simulator on the driver's side of `<prefix>robot/state` and `<prefix>robot/goals`) and
//! `uprightd` with `io = "shm"` on the same unique prefix, commanded by the real `uprightctl`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::daemon::{Daemon, VirtualRobot, faults, place, serial, state};

/// A virtual robot lying as `fall` says (extra `args` after it) and a daemon on its prefix.
fn start(name: &str, fall: &str, args: &[&str], sections: &str) -> (VirtualRobot, Daemon) {
    let (prefix, dir) = place(name);
    let mut robot_args = vec![
        "--robot", "wolfgang", "--io", "shm", "--prefix", &prefix, "--fall", fall,
    ];
    robot_args.extend_from_slice(args);
    let robot = VirtualRobot::start(&dir, &robot_args);
    let daemon = Daemon::start_in(prefix.clone(), dir, "io = \"shm\"", sections);
    (robot, daemon)
}

#[test]
fn a_commanded_stand_up_over_shm_succeeds() {
    let _serial = serial();
    let (mut robot, d) = start(
        "shm-stand",
        "back",
        &[],
        "[behaviour]\nauto_stand_up = false\n",
    );
    let s = d.wait_for("the fall to settle", 15.0, |s| {
        s["lying"] == "back" && s["time_s"].as_f64() > Some(1.5)
    });
    assert_eq!(s["io"], "shm", "{s}");
    assert!(faults(&s).is_empty(), "{s}\n{}", d.log());
    let out = d.ctl(&["stand-up", "--wait", "--timeout", "30"]);
    let text = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        // Its report (longest gap between states) goes to the log.
        robot.terminate(5.0);
    }
    assert!(
        out.status.success(),
        "stand-up --wait failed: {}{}\ndaemon:\n{}\nrobot:\n{}",
        text,
        String::from_utf8_lossy(&out.stderr),
        d.log(),
        robot.log()
    );
    assert!(text.contains("stood up in"), "{text}");
    let s = d.status().expect("status");
    assert_eq!(state(&s), "standing", "{s}");
    assert!(faults(&s).is_empty(), "{s}");
    let t = s["last_time_to_stand_s"].as_f64().expect("time to stand");
    eprintln!("shm: stood up in {t:.2} s");
    assert!(t > 1.0 && t < 20.0, "time to stand {t} s");
    assert!(
        d.log().contains("shm: first robot state received"),
        "{}",
        d.log()
    );
    // The robot exits cleanly on SIGTERM and saw the daemon's goals with torque on.
    assert_eq!(robot.terminate(10.0), Some(0), "{}", robot.log());
    let log = robot.log();
    assert!(log.contains("torque_was_on: true"), "{log}");
    assert!(log.contains("wrong_version: 0"), "{log}");
}

#[test]
fn a_silent_virtual_robot_latches_stale_joints_and_imu() {
    let _serial = serial();
    let (robot, d) = start(
        "shm-silent",
        "none",
        &["--silent-after-s", "2"],
        "[behaviour]\nauto_stand_up = false\n",
    );
    let s = d.wait_for("the stale faults", 15.0, |s| {
        let f = faults(s);
        f.contains(&"stale-joints".to_string()) && f.contains(&"stale-imu".to_string())
    });
    assert!(
        matches!(state(&s), "sitting-down" | "safe-hold" | "limp"),
        "reaction: {s}"
    );
    // Latched: still there a while later.
    std::thread::sleep(std::time::Duration::from_millis(500));
    let s = d.status().expect("status");
    let f = faults(&s);
    assert!(
        f.contains(&"stale-joints".to_string()) && f.contains(&"stale-imu".to_string()),
        "{s}\nrobot:\n{}",
        robot.log()
    );
}
