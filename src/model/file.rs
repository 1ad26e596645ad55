//! `robot.toml`: role → URDF joint map, servo types, named frames.

use std::collections::BTreeMap;
use std::path::Path;

use toml::Table;

use crate::joints::{JointArray, ROLE_COUNT, Role};
use crate::problems::{Problems, Reader, join};

/// A servo type's physical model (per joint, after mapping).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoModel {
    /// Stall torque at the supply voltage, N·m.
    pub stall_torque_nm: f64,
    /// No-load output speed, rad/s.
    pub no_load_speed_rad_s: f64,
    /// Gear ratio (motor turns per output turn).
    pub gear_ratio: f64,
    /// Rotor inertia reflected to the output, kg·m².
    pub armature_kg_m2: f64,
    /// Coulomb friction at the output, N·m.
    pub coulomb_friction_nm: f64,
    /// Viscous friction at the output, N·m·s/rad.
    pub viscous_friction_nm_s_rad: f64,
}

impl ServoModel {
    /// Torque available at output speed `speed_rad_s` on the torque–speed line, N·m (≥ 0).
    pub fn torque_limit_nm(&self, speed_rad_s: f64) -> f64 {
        (self.stall_torque_nm * (1.0 - speed_rad_s.abs() / self.no_load_speed_rad_s)).max(0.0)
    }
}

/// Frames the engine needs, as URDF link names (`robot.toml` `[frames]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameNames {
    /// Left sole.
    pub l_sole: String,
    /// Right sole.
    pub r_sole: String,
    /// Left hand contact point.
    pub l_hand: String,
    /// Right hand contact point.
    pub r_hand: String,
    /// Top of the head.
    pub head: String,
    /// IMU mount.
    pub imu: String,
}

/// The contents of `robot.toml`.
#[derive(Debug, Clone)]
pub(super) struct Description {
    pub name: String,
    pub urdf_file: String,
    pub frames: FrameNames,
    pub joint_names: JointArray<String>,
    pub servos: JointArray<ServoModel>,
}

const FRAME_KEYS: [&str; 6] = ["l_sole", "r_sole", "l_hand", "r_hand", "head", "imu"];
const SERVO_KEYS: [&str; 7] = [
    "model",
    "stall_torque_nm",
    "no_load_speed_rad_s",
    "gear_ratio",
    "armature_kg_m2",
    "coulomb_friction_nm",
    "viscous_friction_nm_s_rad",
];

/// Reads and validates `robot.toml`, reporting every problem.
pub(super) fn read(path: &Path) -> Result<Description, Problems> {
    let mut rd = Reader::new(path);
    let Some(root) = rd.parse_file() else {
        return Err(Problems(rd.take()));
    };
    let d = describe(&mut rd, &root);
    match d {
        Some(d) if rd.is_clean() => Ok(d),
        _ => Err(Problems(rd.take())),
    }
}

fn describe(rd: &mut Reader, root: &Table) -> Option<Description> {
    rd.unknown_keys(root, "", &["robot", "frames", "joints", "servos", "can"]);
    // The optional CAN mapping (for `io = "can"`) is validated with everything else.
    if let Some(can) = root.get("can") {
        crate::io::can::config::read_robot_section(rd, can);
    }
    let robot = rd.table(root, "", "robot");
    let (name, urdf_file) = match robot {
        Some(t) => {
            rd.unknown_keys(t, "robot", &["name", "urdf"]);
            (rd.string(t, "robot", "name"), rd.string(t, "robot", "urdf"))
        }
        None => (None, None),
    };
    let frames = rd.table(root, "", "frames").and_then(|t| frames(rd, t));
    let servo_types = rd
        .table(root, "", "servos")
        .map(|t| servo_types(rd, t))
        .unwrap_or_default();
    let joints = rd
        .table(root, "", "joints")
        .and_then(|t| joints(rd, t, &servo_types));
    let (joint_names, servos) = joints?;
    Some(Description {
        name: name?,
        urdf_file: urdf_file?,
        frames: frames?,
        joint_names,
        servos,
    })
}

fn frames(rd: &mut Reader, t: &Table) -> Option<FrameNames> {
    rd.unknown_keys(t, "frames", &FRAME_KEYS);
    let mut get = |k: &str| rd.string(t, "frames", k);
    let (l_sole, r_sole, l_hand, r_hand, head, imu) = (
        get("l_sole"),
        get("r_sole"),
        get("l_hand"),
        get("r_hand"),
        get("head"),
        get("imu"),
    );
    Some(FrameNames {
        l_sole: l_sole?,
        r_sole: r_sole?,
        l_hand: l_hand?,
        r_hand: r_hand?,
        head: head?,
        imu: imu?,
    })
}

fn servo_types(rd: &mut Reader, t: &Table) -> BTreeMap<String, ServoModel> {
    let mut out = BTreeMap::new();
    for (name, v) in t {
        let path = join("servos", name);
        let Some(s) = v.as_table() else {
            rd.report(&path, v, "expected a table describing a servo type");
            continue;
        };
        rd.unknown_keys(s, &path, &SERVO_KEYS);
        rd.string(s, &path, "model");
        let model = (
            rd.positive(s, &path, "stall_torque_nm"),
            rd.positive(s, &path, "no_load_speed_rad_s"),
            rd.positive(s, &path, "gear_ratio"),
            rd.non_negative(s, &path, "armature_kg_m2"),
            rd.non_negative(s, &path, "coulomb_friction_nm"),
            rd.non_negative(s, &path, "viscous_friction_nm_s_rad"),
        );
        if let (Some(a), Some(b), Some(c), Some(d), Some(e), Some(f)) = model {
            out.insert(
                name.clone(),
                ServoModel {
                    stall_torque_nm: a,
                    no_load_speed_rad_s: b,
                    gear_ratio: c,
                    armature_kg_m2: d,
                    coulomb_friction_nm: e,
                    viscous_friction_nm_s_rad: f,
                },
            );
        }
    }
    out
}

fn joints(
    rd: &mut Reader,
    t: &Table,
    servo_types: &BTreeMap<String, ServoModel>,
) -> Option<(JointArray<String>, JointArray<ServoModel>)> {
    let role_keys: Vec<&str> = Role::ALL.iter().map(|r| r.key()).collect();
    rd.unknown_keys(t, "joints", &role_keys);
    let mut names: [Option<String>; ROLE_COUNT] = Default::default();
    let mut servos: [Option<ServoModel>; ROLE_COUNT] = [None; ROLE_COUNT];
    for role in Role::ALL {
        let path = join("joints", role.key());
        let Some(entry) = t.get(role.key()) else {
            rd.report(
                &path,
                "",
                "missing role: every one of the 20 roles must be mapped to a URDF joint",
            );
            continue;
        };
        let Some(entry) = entry.as_table() else {
            rd.report(
                &path,
                entry,
                "expected { urdf = \"<joint>\", servo = \"<type>\" }",
            );
            continue;
        };
        rd.unknown_keys(entry, &path, &["urdf", "servo"]);
        let urdf = rd.string(entry, &path, "urdf");
        if let Some(servo) = rd.string(entry, &path, "servo") {
            match servo_types.get(&servo) {
                Some(m) => servos[role.index()] = Some(*m),
                None => rd.report(
                    &join(&path, "servo"),
                    &servo,
                    "no such servo type in [servos]",
                ),
            }
        }
        names[role.index()] = urdf;
    }
    let mut dup = BTreeMap::new();
    for (role, name) in Role::ALL.iter().zip(&names) {
        if let Some(n) = name
            && let Some(prev) = dup.insert(n.clone(), *role)
        {
            rd.report(
                &join(&join("joints", role.key()), "urdf"),
                n,
                format!("already mapped to role {}", prev.key()),
            );
        }
    }
    let names: Vec<String> = names.into_iter().collect::<Option<_>>()?;
    let servos: Vec<ServoModel> = servos.into_iter().collect::<Option<_>>()?;
    Some((
        JointArray(names.try_into().ok()?),
        JointArray(servos.try_into().ok()?),
    ))
}
