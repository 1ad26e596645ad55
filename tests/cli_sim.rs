//! The `upright sim` and `upright eval` command lines, run as a user or an optimizer would.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::Value;

fn upright() -> Command {
    Command::new(env!("CARGO_BIN_EXE_upright"))
}

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("upright-cli-sim-{}-{name}", std::process::id()))
}

/// `upright eval` fed `requests`, one per line, until its stdin closes.
fn eval(requests: &[&str]) -> std::process::Output {
    let mut child = upright()
        .arg("eval")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    for r in requests {
        writeln!(stdin, "{r}").unwrap();
    }
    drop(stdin);
    child.wait_with_output().unwrap()
}

#[test]
fn eval_answers_good_malformed_and_out_of_range_lines_and_keeps_serving() {
    let out = eval(&[
        r#"{"id": "good", "robot": "wolfgang", "fall": "front", "seeds": [1], "terrain_cm": 0}"#,
        r#"{"id": "broken", "robot": "#,
        r#"{"id": 3, "robot": "wolfgang", "fall": "front", "params": {"front.time_to_squat_s": 99}}"#,
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    let stdout = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    assert_eq!(lines.len(), 3, "one answer per request:\n{stdout}");

    let good = &lines[0];
    assert_eq!(good["id"], "good");
    assert_eq!(good["ok"], true, "{good}");
    let reps = good["repetitions"].as_array().unwrap();
    assert_eq!(reps.len(), 1);
    let rep = &reps[0];
    assert_eq!(rep["seed"], 1);
    assert!(rep["success"].is_boolean(), "{rep}");
    assert!(rep["reason"].is_string(), "{rep}");
    assert!(rep["time_to_stand_s"].is_number(), "{rep}");
    assert!(rep["sim_time_s"].as_f64().unwrap() > 0.0, "{rep}");
    assert!(rep["self_collision_ticks"].is_u64(), "{rep}");
    for key in ["s", "t", "p", "h"] {
        assert!(rep["objectives"][key].is_number(), "{key}: {rep}");
        assert_eq!(
            rep["objectives"][key], good["mean"][key],
            "one seed: mean = it"
        );
    }
    let rate = good["success_rate"].as_f64().unwrap();
    assert!(rate == 0.0 || rate == 1.0, "{good}");
    assert!(good["wall_time_s"].as_f64().unwrap() > 0.0);

    let malformed = &lines[1];
    assert_eq!(malformed["ok"], false);
    assert!(malformed["id"].is_null());
    let e = malformed["error"].as_str().unwrap();
    assert!(e.contains("malformed JSON"), "{e}");

    let out_of_range = &lines[2];
    assert_eq!(out_of_range["id"], 3);
    assert_eq!(out_of_range["ok"], false);
    let e = out_of_range["error"].as_str().unwrap();
    assert!(
        e.contains("front.time_to_squat_s") && e.contains("99") && e.contains("outside"),
        "{e}"
    );
}

#[test]
fn sim_json_has_the_required_keys_and_writes_plot_and_csv() {
    let (png, csv) = (scratch("plot.png"), scratch("trace.csv"));
    let out = upright()
        .args([
            "sim", "--robot", "wolfgang", "--fall", "front", "--seed", "2",
        ])
        .args(["--terrain-cm", "0.5", "--json", "--plot"])
        .arg(&png)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "one JSON object:\n{stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "success",
        "time_to_stand_s",
        "objectives",
        "reason",
        "sim_time_s",
        "wall_time_s",
        "robot",
        "fall",
        "seed",
        "motion",
        "self_collision_ticks",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    for key in ["s", "t", "p", "h"] {
        assert!(v["objectives"][key].is_number(), "{key}: {v}");
    }
    assert_eq!(v["robot"], "wolfgang");
    assert_eq!(v["fall"], "front");
    assert_eq!(v["seed"], 2);
    assert!((v["terrain_cm"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    // A front fall has no roll off a side.
    assert_eq!(v["side_rolls"], 0, "{v}");

    let image = std::fs::read(&png).unwrap();
    assert!(image.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    let trace = std::fs::read_to_string(&csv).unwrap();
    let mut rows = trace.lines();
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t_s");
    assert!(header.contains(&"goal_r_knee_rad") && header.contains(&"measured_r_knee_rad"));
    let body: Vec<&str> = rows.collect();
    assert!(!body.is_empty());
    assert!(body.iter().all(|r| r.split(',').count() == header.len()));
    std::fs::remove_file(&png).ok();
    std::fs::remove_file(&csv).ok();
}

#[test]
fn sim_refuses_unknown_robot_fall_and_terrain_clearly() {
    for (args, needle) in [
        (
            ["--robot", "nope", "--fall", "front"],
            "unknown robot \"nope\"",
        ),
        (
            ["--robot", "wolfgang", "--fall", "up"],
            "unknown fall \"up\"",
        ),
    ] {
        let out = upright().arg("sim").args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?} must fail");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}: nothing on stdout");
    }
    let out = upright()
        .args([
            "sim",
            "--robot",
            "wolfgang",
            "--fall",
            "back",
            "--terrain-cm",
            "9",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--terrain-cm = 9"), "{stderr}");
}

/// What `upright trajectory` reports on stderr: the fastest goal's and the fastest planned
/// joint's multiple of its servo's no-load speed (with their lines), and the line on the largest
/// lag behind the plan.
struct SpeedReport {
    goal_ratio: f64,
    goal_line: String,
    planned_ratio: f64,
    planned_line: String,
    lag_line: String,
}

fn speed_report(robot: &std::path::Path) -> SpeedReport {
    let out = upright()
        .args(["trajectory", "--motion", "descend", "--robot"])
        .arg(robot)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stderr}");
    let line = |prefix: &str| {
        stderr
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("no line starting {prefix:?} in {stderr}"))
            .to_owned()
    };
    let ratio = |line: &str| {
        line.split(" x its servo")
            .next()
            .and_then(|s| s.rsplit(' ').next())
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("no ratio in {line}"))
    };
    let goal_line = line("fastest goal: ");
    let planned_line = line("fastest planned joint (before the speed limit): ");
    SpeedReport {
        goal_ratio: ratio(&goal_line),
        planned_ratio: ratio(&planned_line),
        goal_line,
        planned_line,
        lag_line: line("largest lag behind the plan: "),
    }
}

/// The fastest joint of a `upright trajectory` CSV among the columns whose name contains
/// `among`, as a multiple of its servo's no-load speed (`no_load_rad_s` by column name).
fn fastest_in_csv(csv: &str, among: &str, no_load_rad_s: &dyn Fn(&str) -> f64) -> f64 {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let mut fastest = 0.0_f64;
    for pair in rows.windows(2) {
        let dt_s = pair[1][0].parse::<f64>().unwrap() - pair[0][0].parse::<f64>().unwrap();
        for (j, name) in header.iter().enumerate().skip(2) {
            if name.contains(among) {
                let dq = pair[1][j].parse::<f64>().unwrap() - pair[0][j].parse::<f64>().unwrap();
                fastest = fastest.max(dq.abs() / dt_s / no_load_rad_s(name));
            }
        }
    }
    fastest
}

/// The lag in rad of a "largest lag behind the plan" line (0 for "none").
fn lag_rad(line: &str) -> f64 {
    if line.contains(": none") {
        return 0.0;
    }
    line.split(" rad at")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no lag in {line}"))
}

#[test]
fn trajectory_limits_goals_to_the_servos_and_reports_the_lag() {
    let bundled = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/wolfgang");
    let report = speed_report(&bundled);
    assert!(
        report.goal_ratio > 0.1 && report.goal_ratio <= 1.0 + 1e-9,
        "{}",
        report.goal_line
    );
    assert!(
        report.planned_ratio >= report.goal_ratio - 1e-9,
        "{}",
        report.planned_line
    );
    // Wolfgang's hand goal leaves the straight arm's reach near the end: the elbow straightens
    // at its servo's speed and trails by 0.04 rad for a few ticks.
    let bundled_lag_rad = lag_rad(&report.lag_line);
    assert!(bundled_lag_rad < 0.1, "{}", report.lag_line);
    // The same sit-down in a tenth of the time: the knees would need 4.5 x their servos' speed.
    // The goals move at exactly that speed, and fall behind the plan; the plan's own joints
    // (`--targets`) move at the 4.5 x.
    let fast = scratch("fast-descend");
    std::fs::create_dir_all(&fast).unwrap();
    for f in ["robot.urdf", "robot.toml", "motions.toml"] {
        std::fs::copy(bundled.join(f), fast.join(f)).unwrap();
    }
    let motions = std::fs::read_to_string(fast.join("motions.toml")).unwrap();
    let edited = motions.replace(
        "descend_time_s = { value = 1.0,",
        "descend_time_s = { value = 0.1,",
    );
    assert_ne!(motions, edited, "descend_time_s not found");
    std::fs::write(fast.join("motions.toml"), edited).unwrap();
    let fast_report = speed_report(&fast);
    let csv = |targets: bool| {
        let mut cmd = upright();
        cmd.args(["trajectory", "--motion", "descend", "--robot"])
            .arg(&fast);
        if targets {
            cmd.arg("--targets");
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let (goals_csv, targets_csv) = (csv(false), csv(true));
    let model = upright::model::RobotModel::load(&fast).unwrap();
    std::fs::remove_dir_all(&fast).unwrap();
    assert!(
        (fast_report.goal_ratio - 1.0).abs() < 1e-3,
        "{}",
        fast_report.goal_line
    );
    let planned = &fast_report.planned_line;
    assert!(fast_report.planned_ratio > 4.0, "{planned}");
    let lag = &fast_report.lag_line;
    assert!(
        lag_rad(lag) > 0.3 && lag_rad(lag) > 5.0 * bundled_lag_rad,
        "{lag}"
    );
    assert!(lag.contains("cannot follow"), "{lag}");
    // The CSVs: the goals never exceed the servos' speed (to the 6 printed digits); the
    // targets reach the reported multiple, and the knees' 4.5 x.
    let no_load_rad_s = |name: &str| {
        let role = upright::joints::Role::ALL
            .into_iter()
            .find(|r| r.key() == name)
            .unwrap_or_else(|| panic!("column {name} is no joint"));
        model.servos[role].no_load_speed_rad_s
    };
    let goal_ratio = fastest_in_csv(&goals_csv, "", &no_load_rad_s);
    assert!(goal_ratio < 1.0 + 1e-3, "goals at {goal_ratio} x");
    let target_ratio = fastest_in_csv(&targets_csv, "", &no_load_rad_s);
    assert!(
        (target_ratio - fast_report.planned_ratio).abs() < 0.01,
        "targets at {target_ratio} x, reported {planned}"
    );
    let knee_ratio = fastest_in_csv(&targets_csv, "knee", &no_load_rad_s);
    assert!(
        (4.0..5.0).contains(&knee_ratio),
        "knee targets at {knee_ratio} x"
    );
}

/// `upright trajectory … | head -1`: the reader closes the pipe after the first line, and the
/// command ends quietly with success instead of panicking on the failed write.
#[test]
fn trajectory_into_a_closed_pipe_ends_quietly() {
    let mut child = upright()
        .args(["trajectory", "--robot", "wolfgang", "--motion", "front"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut start = [0u8; 64];
    std::io::Read::read_exact(&mut stdout, &mut start).unwrap();
    assert!(start.starts_with(b"t_s,phase,"));
    // The CSV (~0.5 MB) is far larger than a pipe's buffer, so later writes find it closed.
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
}
