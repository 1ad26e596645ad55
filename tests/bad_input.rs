//! Bad robot files and bad parameters are rejected with messages naming file, key and value,
//! every problem at once (one test per kind of mistake).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::fs;
use std::path::{Path, PathBuf};

use upright::model::RobotModel;
use upright::motion::{MotionConfig, OverrideError};

/// A scratch copy of a bundled robot, edited by `edit(robot.toml, robot.urdf)`.
fn broken_robot(name: &str, edit: impl Fn(String, String) -> (String, String)) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/wolfgang");
    let dir = std::env::temp_dir().join(format!("upright-bad-{name}-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    let toml = fs::read_to_string(src.join("robot.toml")).unwrap();
    let urdf = fs::read_to_string(src.join("robot.urdf")).unwrap();
    let (toml, urdf) = edit(toml, urdf);
    fs::write(dir.join("robot.toml"), toml).unwrap();
    fs::write(dir.join("robot.urdf"), urdf).unwrap();
    dir
}

fn load_err(dir: &Path) -> String {
    let e = RobotModel::load(dir).expect_err("must be rejected");
    let msg = e.to_string();
    fs::remove_dir_all(dir).ok();
    msg
}

#[test]
fn unknown_keys_are_named() {
    let dir = broken_robot("unknown", |t, u| {
        (
            t.replace("[frames]", "[frames]\nl_toe = \"x\"\n") + "\n[extra]\na = 1\n",
            u,
        )
    });
    let msg = load_err(&dir);
    assert!(
        msg.contains("robot.toml: frames.l_toe = \"x\": unknown key"),
        "{msg}"
    );
    assert!(msg.contains("robot.toml: extra"), "{msg}");
    assert!(msg.contains("2 problem(s)"), "both reported at once: {msg}");
}

#[test]
fn missing_roles_are_named() {
    let dir = broken_robot("missing", |t, u| {
        let t: String = t
            .lines()
            .filter(|l| !l.starts_with("l_knee ") && !l.starts_with("head_tilt "))
            .collect::<Vec<_>>()
            .join("\n");
        (t, u)
    });
    let msg = load_err(&dir);
    assert!(msg.contains("joints.l_knee: missing role"), "{msg}");
    assert!(msg.contains("joints.head_tilt: missing role"), "{msg}");
}

#[test]
fn unknown_urdf_joint_is_named() {
    let dir = broken_robot("joint", |t, u| {
        (t.replace("urdf = \"LKnee\"", "urdf = \"LKneeX\""), u)
    });
    let msg = load_err(&dir);
    assert!(
        msg.contains("joints.l_knee.urdf = LKneeX: no joint of that name in the URDF"),
        "{msg}"
    );
}

#[test]
fn inverted_limits_are_named() {
    let dir = broken_robot("limits", |t, u| {
        let i = u.find("<joint name=\"LKnee\"").unwrap();
        let j = i + u[i..].find("<limit").unwrap();
        let k = j + u[j..].find("/>").unwrap();
        let u = format!(
            "{}<limit lower=\"2.8\" upper=\"-0.2\" effort=\"11.7\" velocity=\"4.82\"{}",
            &u[..j],
            &u[k..]
        );
        (t, u)
    });
    let msg = load_err(&dir);
    assert!(
        msg.contains("robot.urdf: joint LKnee limit = lower 2.8 upper -0.2: inverted"),
        "{msg}"
    );
}

#[test]
fn non_positive_masses_are_named() {
    let dir = broken_robot("mass", |t, u| {
        let i = u.find("<link name=\"l_shank\"").unwrap();
        let j = i + u[i..].find("<mass value=\"").unwrap() + "<mass value=\"".len();
        let k = j + u[j..].find('"').unwrap();
        (t, format!("{}-0.1{}", &u[..j], &u[k..]))
    });
    let msg = load_err(&dir);
    assert!(
        msg.contains("link l_shank inertial mass = -0.1: mass must be > 0 kg"),
        "{msg}"
    );
}

#[test]
fn leg_chain_the_ik_cannot_handle_is_named() {
    // Tilt the knee axis by 20°: hip pitch, knee and ankle pitch are no longer parallel.
    let dir = broken_robot("chain", |t, u| {
        let i = u.find("<joint name=\"LKnee\"").unwrap();
        let j = i + u[i..].find("<axis xyz=\"").unwrap() + "<axis xyz=\"".len();
        let k = j + u[j..].find('"').unwrap();
        (t, format!("{}0 0.94 0.34{}", &u[..j], &u[k..]))
    });
    let msg = load_err(&dir);
    assert!(
        msg.contains("frames.l_sole = left_leg: leg chain the IK cannot handle"),
        "{msg}"
    );
    assert!(msg.contains("must be parallel"), "{msg}");
}

#[test]
fn bad_servo_values_are_named() {
    let dir = broken_robot("servo", |t, u| {
        (
            t.replacen("stall_torque_nm = ", "stall_torque_nm = -", 1),
            u,
        )
    });
    let msg = load_err(&dir);
    assert!(
        msg.contains("stall_torque_nm = -") && msg.contains("must be > 0"),
        "{msg}"
    );
}

#[test]
fn malformed_files_are_named() {
    let dir = broken_robot("syntax", |t, u| (t.replace("[robot]", "[robot"), u));
    let msg = load_err(&dir);
    assert!(
        msg.contains("robot.toml: (syntax)") && msg.contains("not valid TOML"),
        "{msg}"
    );
    let dir = broken_robot("xml", |t, u| (t, u.replace("</robot>", "")));
    let msg = load_err(&dir);
    assert!(msg.contains("robot.urdf: (xml): not a valid URDF"), "{msg}");
}

/// `text` with the line defining `key` replaced by `line` (whatever its current value).
fn with_line(text: &str, key: &str, line: &str) -> String {
    let prefix = format!("{key} = ");
    assert!(
        text.lines().any(|l| l.starts_with(&prefix)),
        "no {key} in the file"
    );
    text.lines()
        .map(|l| if l.starts_with(&prefix) { line } else { l })
        .collect::<Vec<_>>()
        .join("\n")
}

fn wolfgang_motions() -> (PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/wolfgang/motions.toml");
    let text = fs::read_to_string(&path).unwrap();
    (path, text)
}

#[test]
fn zero_durations_are_rejected() {
    let (path, text) = wolfgang_motions();
    let bad = with_line(
        &text,
        "time_foot_close_s",
        "time_foot_close_s = { value = 0.0, unit = \"s\", min = 0.0, max = 1.0 }",
    );
    assert_ne!(bad, text);
    let msg = MotionConfig::parse(&path, &bad).unwrap_err().to_string();
    assert!(
        msg.contains("front.time_foot_close_s = min 0, max 1: bounds must lie within [0.01, 5] s"),
        "{msg}"
    );
}

#[test]
fn parameter_mistakes_are_all_reported() {
    let (path, text) = wolfgang_motions();
    let bad = with_line(
        &text,
        "rise_time_s",
        "rise_time_s = { value = 3.5, unit = \"s\", min = 0.1, max = 2.0 }",
    );
    let bad = with_line(
        &bad,
        "hands_pitch_deg",
        "hands_pitch_deg = { value = -45.0, unit = \"rad\", min = -90.0, max = 0.0 }",
    )
    .replace(
        "[walkready]",
        "[walkready]\nbogus_s = { value = 1, unit = \"s\", min = 0, max = 2 }",
    );
    let msg = MotionConfig::parse(&path, &bad).unwrap_err().to_string();
    assert!(
        msg.contains("rise.rise_time_s.value = 3.5: outside its own range [0.1, 2]"),
        "{msg}"
    );
    assert!(
        msg.contains("front.hands_pitch_deg.unit = rad: wrong unit: expected \"deg\""),
        "{msg}"
    );
    assert!(msg.contains("walkready.bogus_s"), "{msg}");
    assert!(msg.contains("3 problem(s)"), "{msg}");
}

#[test]
fn overrides_are_checked() {
    let (path, text) = wolfgang_motions();
    let mut cfg = MotionConfig::parse(&path, &text).unwrap();
    assert!(matches!(
        cfg.set("front", "time_to_squat_s", 7.0),
        Err(OverrideError::OutOfRange { .. })
    ));
    assert!(matches!(
        cfg.set("front", "time_to_squat_s", f64::NAN),
        Err(OverrideError::OutOfRange { .. })
    ));
    assert!(matches!(
        cfg.set("front", "nope", 1.0),
        Err(OverrideError::Unknown(_))
    ));
    cfg.set("front", "time_to_squat_s", 0.5).unwrap();
    assert!((cfg.params().front.time_to_squat_s - 0.5).abs() < 1e-12);
    cfg.set("front", "hands_pitch_deg", -45.0).unwrap();
    assert!((cfg.params().front.hands_pitch_rad + 45f64.to_radians()).abs() < 1e-12);
}
