//! CAN configuration: the robot's `[can]` section in `robot.toml` (which actuator is which
//! joint) and the daemon's `[can]` section (which interfaces, which timeouts).
//!
//! Both are parsed with [`Reader`], so every problem is reported at once, naming the file, the
//! dotted key and the value. See the parent module's header for the keys.
//!
//! RT contract: setup only; allocates freely.

use std::collections::BTreeMap;
use std::path::Path;

use toml::{Table, Value};

use super::codec::{ActuatorRange, ImuIds};
use crate::joints::{JointArray, ROLE_COUNT, Role};
use crate::problems::{Problems, Reader, join};

/// One actuator type (`[can.actuator_models.<name>]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorModel {
    /// The protocol's value ranges.
    pub range: ActuatorRange,
    /// Position gain at stiffness 1, N·m/rad (≤ `kp_max`).
    pub kp: f64,
    /// Velocity gain at stiffness 1, N·m·s/rad (≤ `kd_max`).
    pub kd: f64,
}

/// One joint's actuator (`[can.joints.<role>]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanJoint {
    /// Actuator id: the command frames' CAN id and the replies' byte 0 (1–255).
    pub id: u8,
    /// Index into the daemon's `[can] interfaces`.
    pub bus: usize,
    /// +1 or −1: actuator angle = direction × (joint angle − zero offset).
    pub direction: f64,
    /// Joint angle at the actuator's zero, rad.
    pub zero_offset_rad: f64,
    /// The actuator type.
    pub model: ActuatorModel,
}

impl CanJoint {
    /// Joint angle (URDF convention) → actuator angle, rad.
    pub fn to_actuator_rad(&self, joint_rad: f64) -> f64 {
        self.direction * (joint_rad - self.zero_offset_rad)
    }

    /// Actuator angle → joint angle, rad.
    pub fn to_joint_rad(&self, actuator_rad: f64) -> f64 {
        self.direction * actuator_rad + self.zero_offset_rad
    }
}

/// The IMU's frames (`[can.imu]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CanImu {
    /// Index into the daemon's `[can] interfaces`.
    pub bus: usize,
    /// The three frames' ids.
    pub ids: ImuIds,
}

/// The robot's whole `[can]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct CanRobot {
    /// CAN id the actuators reply on (the host's id, default 0).
    pub host_id: u32,
    /// Every joint's actuator.
    pub joints: JointArray<CanJoint>,
    /// The IMU.
    pub imu: CanImu,
}

impl CanRobot {
    /// Reads `[can]` from `robot_dir/robot.toml` (the model loader has already validated it,
    /// but this reports every problem again when used alone).
    pub fn load(robot_dir: &Path) -> Result<CanRobot, Problems> {
        let file = robot_dir.join("robot.toml");
        let mut rd = Reader::new(&file);
        let Some(root) = rd.parse_file() else {
            return Err(Problems(rd.take()));
        };
        let Some(section) = root.get("can") else {
            rd.report("can", "", "missing section: this robot has no CAN mapping");
            return Err(Problems(rd.take()));
        };
        match read_robot_section(&mut rd, section) {
            Some(c) if rd.is_clean() => Ok(c),
            _ => Err(Problems(rd.take())),
        }
    }

    /// The number of buses the mapping uses (highest index + 1).
    pub fn bus_count(&self) -> usize {
        self.joints
            .0
            .iter()
            .map(|j| j.bus)
            .chain([self.imu.bus])
            .max()
            .unwrap_or(0)
            + 1
    }
}

const MODEL_KEYS: [&str; 7] = [
    "p_max_rad",
    "v_max_rad_s",
    "kp_max",
    "kd_max",
    "t_max_nm",
    "kp",
    "kd",
];
/// Highest `bus` index (see [`super::MAX_BUSES`]).
const MAX_BUS_INDEX: i64 = super::MAX_BUSES as i64 - 1;

const JOINT_KEYS: [&str; 5] = ["id", "bus", "model", "direction", "zero_offset_rad"];
const IMU_KEYS: [&str; 4] = ["bus", "quaternion_id", "gyro_id", "accel_id"];

fn integer(rd: &mut Reader, t: &Table, path: &str, key: &str, min: i64, max: i64) -> Option<i64> {
    match t.get(key) {
        Some(Value::Integer(i)) if (min..=max).contains(i) => Some(*i),
        Some(v) => {
            rd.report(
                &join(path, key),
                v,
                format!("expected an integer from {min} to {max}"),
            );
            None
        }
        None => {
            rd.report(&join(path, key), "", "missing key");
            None
        }
    }
}

fn optional_integer(
    rd: &mut Reader,
    t: &Table,
    path: &str,
    key: &str,
    (min, max, default): (i64, i64, i64),
) -> Option<i64> {
    if t.contains_key(key) {
        integer(rd, t, path, key, min, max)
    } else {
        Some(default)
    }
}

/// Reads and validates a robot's `[can]` section (`section` is its value), reporting every
/// problem into `rd`. The model loader calls this for every `robot.toml` that has one.
pub fn read_robot_section(rd: &mut Reader, section: &Value) -> Option<CanRobot> {
    let Some(root) = section.as_table() else {
        rd.report("can", section, "expected a table");
        return None;
    };
    rd.unknown_keys(
        root,
        "can",
        &["host_id", "actuator_models", "joints", "imu"],
    );
    let host_id = optional_integer(rd, root, "can", "host_id", (0, 0x7FF, 0));
    let mut models = BTreeMap::new();
    if let Some(t) = rd.table(root, "can", "actuator_models") {
        for (name, v) in t {
            let path = join("can.actuator_models", name);
            let Some(m) = v.as_table() else {
                rd.report(&path, v, "expected a table describing an actuator type");
                continue;
            };
            rd.unknown_keys(m, &path, &MODEL_KEYS);
            let vals = (
                rd.positive(m, &path, "p_max_rad"),
                rd.positive(m, &path, "v_max_rad_s"),
                rd.positive(m, &path, "kp_max"),
                rd.positive(m, &path, "kd_max"),
                rd.positive(m, &path, "t_max_nm"),
                rd.non_negative(m, &path, "kp"),
                rd.non_negative(m, &path, "kd"),
            );
            let (Some(p), Some(v), Some(kp_max), Some(kd_max), Some(t), Some(kp), Some(kd)) = vals
            else {
                continue;
            };
            if kp > kp_max {
                rd.report(
                    &join(&path, "kp"),
                    kp,
                    format!("must be ≤ kp_max ({kp_max})"),
                );
            }
            if kd > kd_max {
                rd.report(
                    &join(&path, "kd"),
                    kd,
                    format!("must be ≤ kd_max ({kd_max})"),
                );
            }
            models.insert(
                name.clone(),
                ActuatorModel {
                    range: ActuatorRange {
                        p_max_rad: p,
                        v_max_rad_s: v,
                        kp_max,
                        kd_max,
                        t_max_nm: t,
                    },
                    kp,
                    kd,
                },
            );
        }
    }
    let imu = rd.table(root, "can", "imu").and_then(|t| {
        rd.unknown_keys(t, "can.imu", &IMU_KEYS);
        let bus = optional_integer(rd, t, "can.imu", "bus", (0, MAX_BUS_INDEX, 0));
        let q = integer(rd, t, "can.imu", "quaternion_id", 0, 0x7FF);
        let g = integer(rd, t, "can.imu", "gyro_id", 0, 0x7FF);
        let a = integer(rd, t, "can.imu", "accel_id", 0, 0x7FF);
        Some(CanImu {
            bus: bus? as usize,
            ids: ImuIds {
                quaternion_id: q? as u32,
                gyro_id: g? as u32,
                accel_id: a? as u32,
            },
        })
    });
    let mut joints: [Option<CanJoint>; ROLE_COUNT] = [None; ROLE_COUNT];
    if let Some(t) = rd.table(root, "can", "joints") {
        let role_keys: Vec<&str> = Role::ALL.iter().map(|r| r.key()).collect();
        rd.unknown_keys(t, "can.joints", &role_keys);
        for role in Role::ALL {
            let path = join("can.joints", role.key());
            let Some(entry) = t.get(role.key()) else {
                rd.report(
                    &path,
                    "",
                    "missing role: every one of the 20 roles needs an actuator",
                );
                continue;
            };
            let Some(e) = entry.as_table() else {
                rd.report(
                    &path,
                    entry,
                    "expected { id = <1-255>, model = \"<type>\", ... }",
                );
                continue;
            };
            rd.unknown_keys(e, &path, &JOINT_KEYS);
            let id = integer(rd, e, &path, "id", 1, 255);
            let bus = optional_integer(rd, e, &path, "bus", (0, MAX_BUS_INDEX, 0));
            let direction = match e.get("direction") {
                None => Some(1.0),
                Some(Value::Integer(1)) => Some(1.0),
                Some(Value::Integer(-1)) => Some(-1.0),
                Some(v) => {
                    rd.report(&join(&path, "direction"), v, "expected 1 or -1");
                    None
                }
            };
            let zero = if e.contains_key("zero_offset_rad") {
                rd.number(e, &path, "zero_offset_rad")
            } else {
                Some(0.0)
            };
            let model = rd.string(e, &path, "model").and_then(|m| {
                let found = models.get(&m).copied();
                if found.is_none() {
                    rd.report(
                        &join(&path, "model"),
                        &m,
                        "no such type in [can.actuator_models]",
                    );
                }
                found
            });
            if let (Some(id), Some(bus), Some(direction), Some(zero_offset_rad), Some(model)) =
                (id, bus, direction, zero, model)
            {
                joints[role.index()] = Some(CanJoint {
                    id: id as u8,
                    bus: bus as usize,
                    direction,
                    zero_offset_rad,
                    model,
                });
            }
        }
    }
    // Ids must be unique per bus and differ from the host id.
    let host = host_id.map(|h| h as u32);
    let mut seen: BTreeMap<(usize, u32), String> = BTreeMap::new();
    let mut claim = |rd: &mut Reader, bus: usize, id: u32, key: String| {
        if host == Some(id) {
            rd.report(&key, format!("0x{id:x}"), "same CAN id as can.host_id");
        } else if let Some(prev) = seen.insert((bus, id), key.clone()) {
            rd.report(
                &key,
                format!("0x{id:x}"),
                format!("same CAN id on bus {bus} as {prev}"),
            );
        }
    };
    if let Some(imu) = imu {
        for (k, id) in [
            ("quaternion_id", imu.ids.quaternion_id),
            ("gyro_id", imu.ids.gyro_id),
            ("accel_id", imu.ids.accel_id),
        ] {
            claim(rd, imu.bus, id, join("can.imu", k));
        }
    }
    for (role, j) in Role::ALL.iter().zip(&joints) {
        if let Some(j) = j {
            claim(
                rd,
                j.bus,
                u32::from(j.id),
                join(&join("can.joints", role.key()), "id"),
            );
        }
    }
    let joints: Vec<CanJoint> = joints.into_iter().collect::<Option<_>>()?;
    Some(CanRobot {
        host_id: host_id? as u32,
        joints: JointArray(joints.try_into().ok()?),
        imu: imu?,
    })
}

/// The daemon's `[can]` section (used when `io = "can"`).
#[derive(Debug, Clone, PartialEq)]
pub struct CanSettings {
    /// SocketCAN interfaces; the robot's `bus = N` is `interfaces[N]` (default `["can0"]`).
    pub interfaces: Vec<String>,
    /// How long start-up waits for every actuator's first reply, s (default 2).
    pub startup_timeout_s: f64,
    /// An actuator or the IMU silent this long counts as a timeout, ms (default 50).
    pub stale_ms: f64,
}

impl Default for CanSettings {
    fn default() -> Self {
        CanSettings {
            interfaces: vec!["can0".into()],
            startup_timeout_s: 2.0,
            stale_ms: 50.0,
        }
    }
}

/// The daemon `[can]` keys.
pub const DAEMON_KEYS: &[&str] = &["interfaces", "startup_timeout_s", "stale_ms"];

/// Reads the daemon's `[can]` section (absent = defaults), reporting every problem into `rd`.
pub fn read_daemon_section(rd: &mut Reader, section: Option<&Value>) -> CanSettings {
    let mut s = CanSettings::default();
    let Some(section) = section else { return s };
    let Some(t) = section.as_table() else {
        rd.report("can", section, "expected a table");
        return s;
    };
    rd.unknown_keys(t, "can", DAEMON_KEYS);
    match t.get("interfaces") {
        None => {}
        Some(Value::Array(a))
            if !a.is_empty()
                && a.iter()
                    .all(|v| v.as_str().is_some_and(|n| !n.is_empty() && n.len() < 16)) =>
        {
            s.interfaces = a
                .iter()
                .filter_map(|v| v.as_str().map(String::from))
                .collect();
        }
        Some(v) => rd.report(
            "can.interfaces",
            v,
            "expected a non-empty list of interface names (e.g. [\"can0\"])",
        ),
    }
    for (key, min, max, slot) in [
        ("startup_timeout_s", 0.01, 60.0, &mut s.startup_timeout_s),
        ("stale_ms", 1.0, 10_000.0, &mut s.stale_ms),
    ] {
        if t.contains_key(key)
            && let Some(v) = rd.number(t, "can", key)
        {
            if (min..=max).contains(&v) {
                *slot = v;
            } else {
                rd.report(
                    &join("can", key),
                    v,
                    format!("out of range (expected {min} to {max})"),
                );
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wolfgang_has_a_complete_mapping() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/wolfgang");
        let c = CanRobot::load(&dir).expect("wolfgang [can]");
        assert_eq!(c.bus_count(), 1);
        let j = c.joints[Role::RKnee];
        let q = 0.7;
        assert!((j.to_joint_rad(j.to_actuator_rad(q)) - q).abs() < 1e-12);
    }

    #[test]
    fn every_problem_is_named() {
        let text = r#"
[can]
host_id = 5000
extra = 1
[can.actuator_models.m]
p_max_rad = 12.5
v_max_rad_s = -1
kp_max = 10
kd_max = 1
t_max_nm = 5
kp = 20
kd = 0.5
[can.imu]
quaternion_id = 0x60
gyro_id = 0x60
accel_id = 0x62
[can.joints]
r_knee = { id = 300, model = "m" }
l_knee = { id = 2, model = "nope", direction = 2 }
"#;
        let mut rd = Reader::new(Path::new("robot.toml"));
        let root = rd.parse_str(text).expect("toml");
        let r = read_robot_section(&mut rd, &root["can"]);
        assert!(r.is_none());
        let msg = Problems(rd.take()).to_string();
        for needle in [
            "can.host_id = 5000",
            "can.extra",
            "can.actuator_models.m.v_max_rad_s",
            "can.imu.gyro_id",
            "can.joints.r_knee.id = 300",
            "can.joints.l_knee.model = nope",
            "can.joints.l_knee.direction = 2",
            "can.joints.head_pan: missing role",
        ] {
            assert!(msg.contains(needle), "{needle} missing in:\n{msg}");
        }
    }

    #[test]
    fn daemon_section() {
        let mut rd = Reader::new(Path::new("d.toml"));
        let root = rd
            .parse_str("[can]\ninterfaces = [\"vcan0\", \"vcan1\"]\nstale_ms = 20\n")
            .expect("toml");
        let s = read_daemon_section(&mut rd, root.get("can"));
        assert!(rd.is_clean());
        assert_eq!(s.interfaces, ["vcan0", "vcan1"]);
        assert_eq!(s.stale_ms, 20.0);
        let root = rd
            .parse_str("[can]\ninterfaces = []\nstale_ms = 0\nfoo = 1\n")
            .expect("toml");
        read_daemon_section(&mut rd, root.get("can"));
        assert_eq!(rd.take().len(), 3);
    }
}
