//! The daemon's TOML configuration (`config/sim.toml`, `config/uprightd.toml`).
//!
//! Every section and key is optional and has a default (see the bundled files for all of them
//! with comments); unknown sections and keys, wrong types and out-of-range values are all
//! reported at once, naming the file, the dotted key and the value.
//!
//! Units: as the key names say (`_hz`, `_s`, `_ms`, `_ns`, `_m`, `_rad`).
//!
//! RT contract: setup only; allocates freely.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use crate::daemon::rt::RtSettings;
use crate::daemon::supervisor::Behaviour;
use crate::daemon::watchdog::WatchdogLimits;
use crate::io::shm::{JointGainOverride, ShmSettings};
use crate::io::sim::SimFaults;
use crate::joints::Role;
use crate::problems::{Problems, Reader, join};
use crate::sim::WorldOptions;
use crate::sim::scenario::Fall;

/// Which backend talks to the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IoKind {
    /// The in-process simulator.
    Sim,
    /// SocketCAN (`[can]`, and the robot's `robot.toml` `[can]` mapping).
    Can,
    /// A driver process over shared memory (`[shm]`, see `crate::io::shm`).
    Shm,
}

/// Simulator backend settings (`[sim]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// How the robot lies at the start (`"none"` = standing).
    pub fall: Option<Fall>,
    /// Physics options (seed, terrain, friction, …).
    pub world: WorldOptions,
    /// Injected faults (`[sim.faults]`), for tests.
    pub faults: SimFaults,
}

/// Flight recorder settings (`[recorder]`).
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderSettings {
    /// Seconds of telemetry kept (default 10).
    pub seconds: f64,
    /// Where dumps are written (default `/var/lib/upright`, relative paths from the config
    /// file's directory).
    pub dir: PathBuf,
    /// Write a dump when a fault is latched (default on).
    pub dump_on_fault: bool,
}

/// The whole daemon configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct DaemonConfig {
    /// The file it came from.
    pub file: PathBuf,
    /// Robot: a bundled name (`wolfgang`, `darwin`, `sigmaban`) or a directory.
    pub robot: String,
    /// Loop rate, Hz (default 500).
    pub rate_hz: f64,
    /// Status publishing rate, Hz (default 50).
    pub status_rate_hz: f64,
    /// iceoryx2 service-name prefix (default `upright/`).
    pub prefix: String,
    /// Backend.
    pub io: IoKind,
    /// The daemon clock runs this many times slower than real time (default 1). Only for a
    /// test stand whose virtual robot cannot keep real-time pace, which must then run with the
    /// same `--clock-slowdown` (see [`crate::daemon::clock`]). Never on a robot.
    pub clock_slowdown: u32,
    /// Real-time settings (`[rt]`).
    pub rt: RtSettings,
    /// State machine settings (`[behaviour]`).
    pub behaviour: Behaviour,
    /// Watchdog limits (`[watchdog]`).
    pub watchdog: WatchdogLimits,
    /// Flight recorder (`[recorder]`).
    pub recorder: RecorderSettings,
    /// Simulator (`[sim]`, used when `io = "sim"`).
    pub sim: SimSettings,
    /// SocketCAN (`[can]`, used when `io = "can"`).
    pub can: crate::io::can::CanSettings,
    /// Shared-memory backend (`[shm]`, used when `io = "shm"`).
    pub shm: ShmSettings,
}

const TOP: &[&str] = &[
    "daemon",
    "rt",
    "behaviour",
    "watchdog",
    "recorder",
    "sim",
    "can",
    "shm",
];
const DAEMON: &[&str] = &[
    "robot",
    "rate_hz",
    "status_rate_hz",
    "prefix",
    "io",
    "clock_slowdown",
];
const RT: &[&str] = &["fifo_priority", "cpu", "lock_memory", "timer_slack_ns"];
const BEHAVIOUR: &[&str] = &[
    "auto_stand_up",
    "max_retries",
    "retry_slowdown",
    "retry_pause_s",
    "lying_confirm_s",
    "standing_confirm_s",
    "attempt_timeout_s",
    "safe_hold_stiffness",
    "shutdown_timeout_s",
    "fall_back_replans",
];
const WATCHDOG: &[&str] = &[
    "stale_ms",
    "startup_s",
    "overrun_streak",
    "ik_unreachable_s",
    "tracking_error_rad",
    "tracking_s",
];
const RECORDER: &[&str] = &["seconds", "dir", "dump_on_fault"];
const SIM: &[&str] = &[
    "fall",
    "seed",
    "terrain_amplitude_m",
    "friction",
    "servo_strength_scale",
    "command_latency_ticks",
    "faults",
];
const SHM: &[&str] = &["kp_nm_per_rad", "kd_nm_s_per_rad", "joints"];
const SHM_JOINT: &[&str] = &["kp_nm_per_rad", "kd_nm_s_per_rad"];
/// Largest gain accepted in `[shm]` (N·m/rad or N·m·s/rad).
const SHM_MAX_GAIN: f64 = 10_000.0;
const FAULTS: &[&str] = &[
    "stale_imu_at_s",
    "nan_imu_at_s",
    "freeze_joint",
    "freeze_joint_at_s",
    "silent_at_s",
];

/// Typed access to optional keys of one section, recording every problem.
struct Section<'a> {
    reader: &'a mut Reader,
    table: Table,
    path: &'static str,
}

impl Section<'_> {
    fn key(&self, key: &str) -> String {
        join(self.path, key)
    }

    fn number(&mut self, key: &str, min: f64, max: f64, default: f64) -> f64 {
        if !self.table.contains_key(key) {
            return default;
        }
        match self.reader.number(&self.table, self.path, key) {
            Some(v) if (min..=max).contains(&v) => v,
            Some(v) => {
                let k = self.key(key);
                self.reader
                    .report(&k, v, format!("out of range (expected {min} to {max})"));
                default
            }
            None => default,
        }
    }

    fn optional_number(&mut self, key: &str, min: f64, max: f64) -> Option<f64> {
        self.table
            .contains_key(key)
            .then(|| self.number(key, min, max, min))
    }

    fn integer(&mut self, key: &str, min: i64, max: i64, default: i64) -> i64 {
        match self.table.get(key) {
            None => default,
            Some(Value::Integer(i)) if (min..=max).contains(i) => *i,
            Some(v) => {
                let k = self.key(key);
                self.reader
                    .report(&k, v, format!("expected an integer from {min} to {max}"));
                default
            }
        }
    }

    fn boolean(&mut self, key: &str, default: bool) -> bool {
        match self.table.get(key) {
            None => default,
            Some(Value::Boolean(b)) => *b,
            Some(v) => {
                let k = self.key(key);
                self.reader.report(&k, v, "expected true or false");
                default
            }
        }
    }

    fn string(&mut self, key: &str, default: &str) -> String {
        if !self.table.contains_key(key) {
            return default.to_string();
        }
        self.reader
            .string(&self.table, self.path, key)
            .unwrap_or_else(|| default.to_string())
    }

    fn choice<T: Copy>(&mut self, key: &str, default: T, options: &[(&str, T)]) -> T {
        if !self.table.contains_key(key) {
            return default;
        }
        let Some(s) = self.reader.string(&self.table, self.path, key) else {
            return default;
        };
        match options.iter().find(|(name, _)| *name == s) {
            Some((_, v)) => *v,
            None => {
                let names: Vec<_> = options.iter().map(|(n, _)| *n).collect();
                let k = self.key(key);
                self.reader.report(
                    &k,
                    format!("{s:?}"),
                    format!("expected one of: {}", names.join(", ")),
                );
                default
            }
        }
    }
}

impl DaemonConfig {
    /// Reads and validates `file`.
    pub fn load(file: &Path) -> Result<DaemonConfig, Problems> {
        let mut reader = Reader::new(file);
        let Some(top) = reader.parse_file() else {
            return Err(Problems(reader.take()));
        };
        DaemonConfig::from_table(file, reader, &top)
    }

    /// Parses `text` as if read from `file`.
    pub fn parse(file: &Path, text: &str) -> Result<DaemonConfig, Problems> {
        let mut reader = Reader::new(file);
        let Some(top) = reader.parse_str(text) else {
            return Err(Problems(reader.take()));
        };
        DaemonConfig::from_table(file, reader, &top)
    }

    fn from_table(file: &Path, mut reader: Reader, top: &Table) -> Result<DaemonConfig, Problems> {
        reader.unknown_keys(top, "", TOP);
        let section = |reader: &mut Reader, name: &'static str, keys: &[&str]| -> Table {
            match top.get(name) {
                None => Table::new(),
                Some(Value::Table(t)) => {
                    reader.unknown_keys(t, name, keys);
                    t.clone()
                }
                Some(v) => {
                    reader.report(name, v, "expected a table");
                    Table::new()
                }
            }
        };
        let tables = [
            section(&mut reader, "daemon", DAEMON),
            section(&mut reader, "rt", RT),
            section(&mut reader, "behaviour", BEHAVIOUR),
            section(&mut reader, "watchdog", WATCHDOG),
            section(&mut reader, "recorder", RECORDER),
            section(&mut reader, "sim", SIM),
            section(&mut reader, "shm", SHM),
        ];
        let [daemon, rt, behaviour, watchdog, recorder, sim, shm] = tables;
        let base_dir = file.parent().unwrap_or(Path::new("."));

        let mut s = Section {
            reader: &mut reader,
            table: daemon,
            path: "daemon",
        };
        let robot = s.string("robot", "wolfgang");
        let rate_hz = s.number("rate_hz", 50.0, 2000.0, 500.0);
        let status_rate_hz = s.number("status_rate_hz", 1.0, 500.0, 50.0);
        let prefix = s.string("prefix", crate::ipc::DEFAULT_PREFIX);
        if prefix.is_empty() || prefix.len() > 64 || prefix.contains(char::is_whitespace) {
            s.reader.report(
                "daemon.prefix",
                format!("{prefix:?}"),
                "expected 1 to 64 characters without spaces",
            );
        }
        let io = s.choice(
            "io",
            IoKind::Sim,
            &[
                ("sim", IoKind::Sim),
                ("can", IoKind::Can),
                ("shm", IoKind::Shm),
            ],
        );
        let clock_slowdown = s.integer(
            "clock_slowdown",
            1,
            i64::from(crate::daemon::clock::MAX_SLOWDOWN),
            1,
        ) as u32;
        let can = crate::io::can::config::read_daemon_section(&mut reader, top.get("can"));

        let mut s = Section {
            reader: &mut reader,
            table: rt,
            path: "rt",
        };
        let priority = s.integer("fifo_priority", 0, 99, 0);
        let cpu = s.integer("cpu", -1, 1023, -1);
        let rt = RtSettings {
            fifo_priority: (priority > 0).then_some(priority as u8),
            cpu: (cpu >= 0).then_some(cpu as usize),
            lock_memory: s.boolean("lock_memory", false),
            timer_slack_ns: s
                .table
                .contains_key("timer_slack_ns")
                .then(|| s.integer("timer_slack_ns", 1, 1_000_000_000, 1) as u64),
        };

        let d = Behaviour::default();
        let mut s = Section {
            reader: &mut reader,
            table: behaviour,
            path: "behaviour",
        };
        let behaviour = Behaviour {
            auto_stand_up: s.boolean("auto_stand_up", d.auto_stand_up),
            max_retries: s.integer("max_retries", 0, 10, i64::from(d.max_retries)) as u32,
            retry_slowdown: s.number("retry_slowdown", 0.0, 1.0, d.retry_slowdown),
            retry_pause_s: s.number("retry_pause_s", 0.0, 10.0, d.retry_pause_s),
            lying_confirm_s: s.number("lying_confirm_s", 0.0, 10.0, d.lying_confirm_s),
            standing_confirm_s: s.number("standing_confirm_s", 0.0, 10.0, d.standing_confirm_s),
            attempt_timeout_s: s.number("attempt_timeout_s", 1.0, 60.0, d.attempt_timeout_s),
            safe_hold_stiffness: s.number("safe_hold_stiffness", 0.0, 1.0, d.safe_hold_stiffness),
            shutdown_timeout_s: s.number("shutdown_timeout_s", 0.1, 60.0, d.shutdown_timeout_s),
            fall_back_replans: s.integer(
                "fall_back_replans",
                0,
                i64::from(crate::engine::MAX_FALL_BACK_REPLANS),
                i64::from(d.fall_back_replans),
            ) as u8,
        };

        let d = WatchdogLimits::default();
        let mut s = Section {
            reader: &mut reader,
            table: watchdog,
            path: "watchdog",
        };
        let watchdog = WatchdogLimits {
            stale_s: s.number("stale_ms", 1.0, 1000.0, d.stale_s * 1e3) * 1e-3,
            startup_s: s.number("startup_s", 0.1, 60.0, d.startup_s),
            overrun_streak: s.integer("overrun_streak", 1, 10_000, i64::from(d.overrun_streak))
                as u32,
            ik_unreachable_s: s.number("ik_unreachable_s", 0.01, 10.0, d.ik_unreachable_s),
            tracking_error_rad: s.number("tracking_error_rad", 0.05, 3.2, d.tracking_error_rad),
            tracking_s: s.number("tracking_s", 0.01, 10.0, d.tracking_s),
        };

        let mut s = Section {
            reader: &mut reader,
            table: recorder,
            path: "recorder",
        };
        let recorder = RecorderSettings {
            seconds: s.number("seconds", 1.0, 120.0, 10.0),
            dir: base_dir.join(s.string("dir", "/var/lib/upright")),
            dump_on_fault: s.boolean("dump_on_fault", true),
        };

        let mut s = Section {
            reader: &mut reader,
            table: sim,
            path: "sim",
        };
        let fall = s.choice(
            "fall",
            Some(Fall::Front),
            &[
                ("front", Some(Fall::Front)),
                ("back", Some(Fall::Back)),
                ("left", Some(Fall::Left)),
                ("right", Some(Fall::Right)),
                ("none", None),
            ],
        );
        let dw = WorldOptions::default();
        let world = WorldOptions {
            seed: s.integer("seed", 0, i64::MAX, 0) as u64,
            terrain_amplitude_m: s.number("terrain_amplitude_m", 0.0, 0.05, 0.0),
            friction: s.number("friction", 0.1, 2.0, dw.friction),
            servo_strength_scale: s.number("servo_strength_scale", 0.2, 2.0, 1.0),
            command_latency_ticks: s.integer("command_latency_ticks", 0, 100, 0) as u32,
            dt_s: 1.0 / rate_hz,
            ..dw
        };
        let faults_table = match s.table.get("faults") {
            None => Table::new(),
            Some(Value::Table(t)) => {
                s.reader.unknown_keys(t, "sim.faults", FAULTS);
                t.clone()
            }
            Some(v) => {
                s.reader.report("sim.faults", v, "expected a table");
                Table::new()
            }
        };
        let mut f = Section {
            reader: &mut reader,
            table: faults_table,
            path: "sim.faults",
        };
        let freeze_role = if f.table.contains_key("freeze_joint") {
            let name = f.string("freeze_joint", "");
            let role = Role::from_key(&name);
            if role.is_none() {
                f.reader.report(
                    "sim.faults.freeze_joint",
                    format!("{name:?}"),
                    "unknown joint role (e.g. \"l_knee\")",
                );
            }
            role
        } else {
            None
        };
        let faults = SimFaults {
            stale_imu_at_s: f.optional_number("stale_imu_at_s", 0.0, 3600.0),
            nan_imu_at_s: f.optional_number("nan_imu_at_s", 0.0, 3600.0),
            freeze_joint: freeze_role.map(|r| (r, f.number("freeze_joint_at_s", 0.0, 3600.0, 0.0))),
            silent_at_s: f.optional_number("silent_at_s", 0.0, 3600.0),
        };

        let shm = read_shm(&mut reader, &shm);

        if let Err(e) = rt.validate() {
            reader.report("rt", "", e.to_string());
        }
        let problems = reader.take();
        if !problems.is_empty() {
            return Err(Problems(problems));
        }
        Ok(DaemonConfig {
            file: file.to_path_buf(),
            robot,
            rate_hz,
            status_rate_hz,
            prefix,
            io,
            clock_slowdown,
            rt,
            behaviour,
            watchdog,
            recorder,
            sim: SimSettings {
                fall,
                world,
                faults,
            },
            can,
            shm,
        })
    }
}

/// An optional gain `key` of `table` at `path`: a number from 0 to [`SHM_MAX_GAIN`].
fn shm_gain(reader: &mut Reader, table: &Table, path: &str, key: &str) -> Option<f64> {
    if !table.contains_key(key) {
        return None;
    }
    let v = reader.non_negative(table, path, key)?;
    if v <= SHM_MAX_GAIN {
        Some(v)
    } else {
        reader.report(
            &join(path, key),
            v,
            format!("out of range (expected 0 to {SHM_MAX_GAIN})"),
        );
        None
    }
}

/// The `[shm]` table: gains for every joint, and per-joint overrides in `[shm.joints]`.
fn read_shm(reader: &mut Reader, table: &Table) -> ShmSettings {
    let mut shm = ShmSettings {
        kp_nm_per_rad: shm_gain(reader, table, "shm", "kp_nm_per_rad"),
        kd_nm_s_per_rad: shm_gain(reader, table, "shm", "kd_nm_s_per_rad"),
        ..ShmSettings::default()
    };
    match table.get("joints") {
        None => {}
        Some(Value::Table(joints)) => {
            for (name, value) in joints {
                let path = join("shm.joints", name);
                let Some(role) = Role::from_key(name) else {
                    reader.report(&path, "", "unknown joint role (e.g. \"l_knee\")");
                    continue;
                };
                let Value::Table(t) = value else {
                    reader.report(
                        &path,
                        value,
                        "expected a table { kp_nm_per_rad = .., kd_nm_s_per_rad = .. }",
                    );
                    continue;
                };
                reader.unknown_keys(t, &path, SHM_JOINT);
                shm.joints[role] = JointGainOverride {
                    kp_nm_per_rad: shm_gain(reader, t, &path, "kp_nm_per_rad"),
                    kd_nm_s_per_rad: shm_gain(reader, t, &path, "kd_nm_s_per_rad"),
                };
            }
        }
        Some(v) => reader.report("shm.joints", v, "expected a table"),
    }
    shm
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<DaemonConfig, Problems> {
        DaemonConfig::parse(Path::new("test.toml"), text)
    }

    #[test]
    fn empty_file_gives_the_defaults() {
        let c = parse("").expect("defaults");
        assert_eq!(c.rate_hz, 500.0);
        assert_eq!(c.prefix, "upright/");
        assert_eq!(c.behaviour, Behaviour::default());
        assert_eq!(c.sim.fall, Some(Fall::Front));
        assert_eq!(c.clock_slowdown, 1);
        let slowed = parse("[daemon]\nclock_slowdown = 20\n").expect("valid");
        assert_eq!(slowed.clock_slowdown, 20);
    }

    #[test]
    fn the_shm_section_is_read_and_checked_at_once() {
        let c = parse(
            "[daemon]\nio = \"shm\"\n[shm]\nkp_nm_per_rad = 30\n[shm.joints]\nl_knee = { kp_nm_per_rad = 60.0, kd_nm_s_per_rad = 1.5 }\n",
        )
        .expect("valid");
        assert_eq!(c.io, IoKind::Shm);
        assert_eq!(c.shm.kp_nm_per_rad, Some(30.0));
        assert_eq!(c.shm.kd_nm_s_per_rad, None);
        assert_eq!(c.shm.joints[Role::LKnee].kp_nm_per_rad, Some(60.0));
        assert_eq!(c.shm.joints[Role::LKnee].kd_nm_s_per_rad, Some(1.5));
        assert_eq!(c.shm.joints[Role::RKnee], JointGainOverride::default());
        let e = parse(
            "[shm]\nkp_nm_per_rad = -1\nkd = 2\n[shm.joints]\nelbow = { kp_nm_per_rad = 1 }\nr_knee = { kd_nm_s_per_rad = 1e9, x = 1 }\nl_knee = 3\n",
        )
        .expect_err("bad [shm]");
        let text = e.to_string();
        for needle in [
            "shm.kp_nm_per_rad",
            "shm.kd",
            "shm.joints.elbow",
            "shm.joints.r_knee.kd_nm_s_per_rad",
            "shm.joints.r_knee.x",
            "shm.joints.l_knee",
        ] {
            assert!(text.contains(needle), "{needle} missing in:\n{text}");
        }
        assert_eq!(e.0.len(), 6, "{text}");
    }

    #[test]
    fn every_problem_is_named() {
        let e = parse(
            "[daemon]\nrate_hz = 5\nspeed = 3\nclock_slowdown = 0\n[behaviour]\nmax_retries = -1\nfall_back_replans = 4\n[sim]\nfall = \"up\"\n[sim.faults]\nfreeze_joint = \"elbow\"\n[extra]\n",
        )
        .expect_err("bad config");
        let text = e.to_string();
        for needle in [
            "daemon.rate_hz",
            "daemon.speed",
            "daemon.clock_slowdown",
            "behaviour.max_retries",
            "behaviour.fall_back_replans",
            "sim.fall",
            "\"up\"",
            "sim.faults.freeze_joint",
            "extra",
        ] {
            assert!(text.contains(needle), "{needle} missing in:\n{text}");
        }
        assert_eq!(e.0.len(), 8, "{text}");
    }
}
