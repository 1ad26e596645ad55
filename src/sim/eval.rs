//! Running scenarios for people and optimizers: robot loading (cached per worker), the
//! `upright eval` JSON-lines protocol, and the JSON and CSV reports of `upright sim`.
//!
//! # `upright eval` protocol
//!
//! One JSON request per line on stdin, one JSON result per line on stdout (flushed after each
//! line); blank lines are skipped, every other line gets exactly one answer, and the worker keeps
//! serving after bad lines until EOF. A request:
//!
//! ```json
//! {"id": 7, "robot": "wolfgang", "fall": "front",
//!  "params": {"front.time_to_squat_s": 0.6}, "seeds": [1, 2, 3],
//!  "terrain_cm": 1.0, "randomize": false, "early_termination": true, "replans": 1,
//!  "latency_ticks": 2}
//! ```
//!
//! - `id`: any JSON value, echoed (`null` if absent or if the line is not JSON).
//! - `robot` (required): a directory name under `robots/` or a path to a robot directory.
//! - `fall` (required; `motion` is accepted as a synonym): `front`, `back`, `left` or `right`,
//!   or `side`: both side falls, left then right for every seed (the side roll serves both, so
//!   a search for it should score both; each repetition then names its `fall`).
//! - `params`: overrides as `"section.key": value` in the units of `motions.toml`, checked
//!   against the parameter's `[min, max]` ([`MotionConfig::set`]).
//! - `seeds`: non-negative integers, 1 to [`MAX_SEEDS`] of them (default `[0]`); one repetition
//!   per seed.
//! - `terrain_cm`: random terrain amplitude, 0 to [`MAX_TERRAIN_CM`] cm (default 1.0; it also
//!   overrides the terrain drawn by `randomize`).
//! - `randomize`: domain randomization drawn from each seed ([`ScenarioOptions::randomized`]).
//! - `latency_ticks`: servo command latency in simulation steps (2 ms each by default), 0 to
//!   [`MAX_LATENCY_TICKS`] (default 0; it also overrides the latency drawn by `randomize`).
//! - `early_termination`: end hopeless attempts early (default true).
//! - `replans`: how often the engine may start the stand-up again after falling back in its
//!   squat or rise, 0 to [`MAX_FALL_BACK_REPLANS`] (default [`FALL_BACK_REPLANS`]; 0 gives the
//!   paper's single attempt, which is what an optimizer should score).
//!
//! A result: `{"id", "ok": true, "robot", "fall", "repetitions": [{"seed", "fall", "success",
//! "time_to_stand_s", "objectives": {"s", "t", "p", "h"}, "reason", "motion",
//! "self_collision_ticks", "self_collision_bodies", "min_abs_fused_pitch_deg", "max_head_height_m",
//! "max_leg_ik_error_m", "longest_ik_unreachable_s", "replans", "side_rolls", "sim_time_s",
//! "wall_time_s"}, …], "mean": {"s", "t", "p", "h"}, "success_rate", "wall_time_s"}`, or
//! `{"id", "ok": false, "error": "…"}` with a message naming the field and value.
//!
//! Not real-time: everything here allocates.

use std::collections::BTreeMap;
use std::io::{self, BufRead, Write};
use std::path::PathBuf;
use std::time::Instant;

use serde_json::{Map, Value, json};

use super::scenario::{self, Fall, Outcome, ScenarioOptions, TraceRow};
use super::{MAX_LATENCY_TICKS, WorldOptions};
use crate::engine::{FALL_BACK_REPLANS, MAX_FALL_BACK_REPLANS, State};
use crate::joints::Role;
use crate::model::RobotModel;
use crate::motion::MotionConfig;
use crate::pose::Pose6;

/// Default terrain amplitude of an `eval` request, cm (the paper's uneven ground).
pub const DEFAULT_TERRAIN_CM: f64 = 1.0;
/// Largest accepted terrain amplitude, cm.
pub const MAX_TERRAIN_CM: f64 = 5.0;
/// Most seeds in one `eval` request.
pub const MAX_SEEDS: usize = 1000;

/// The fields an `eval` request may have.
const REQUEST_FIELDS: [&str; 11] = [
    "id",
    "robot",
    "fall",
    "motion",
    "params",
    "seeds",
    "terrain_cm",
    "randomize",
    "early_termination",
    "replans",
    "latency_ticks",
];

/// The directory of robot `robot`: `robot` itself if it holds a `robot.toml`, else
/// `robots/<robot>` in this crate.
pub fn robot_dir(robot: &str) -> PathBuf {
    let p = PathBuf::from(robot);
    if p.join("robot.toml").exists() {
        p
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("robots")
            .join(robot)
    }
}

/// Loads a robot (name or directory, see [`robot_dir`]) and its `motions.toml`.
pub fn load_robot(robot: &str) -> Result<(RobotModel, MotionConfig), String> {
    let dir = robot_dir(robot);
    if robot.is_empty() || !dir.join("robot.toml").exists() {
        return Err(format!(
            "unknown robot {robot:?}: no {}",
            dir.join("robot.toml").display()
        ));
    }
    let model = RobotModel::load(&dir).map_err(|e| e.to_string())?;
    let motions = MotionConfig::load(&dir.join("motions.toml")).map_err(|e| e.to_string())?;
    Ok((model, motions))
}

/// Robots loaded so far, by the name they were asked for (one worker process keeps one).
#[derive(Debug, Default)]
pub struct RobotCache {
    robots: BTreeMap<String, (RobotModel, MotionConfig)>,
}

impl RobotCache {
    /// An empty cache.
    pub fn new() -> RobotCache {
        RobotCache::default()
    }

    /// The robot called `robot`, loaded on first use. Failed loads are not cached.
    pub fn get(&mut self, robot: &str) -> Result<&(RobotModel, MotionConfig), String> {
        if !self.robots.contains_key(robot) {
            let loaded = load_robot(robot)?;
            self.robots.insert(robot.to_owned(), loaded);
        }
        self.robots
            .get(robot)
            .ok_or_else(|| format!("robot {robot:?} vanished from the cache"))
    }

    /// How many robots are loaded.
    pub fn len(&self) -> usize {
        self.robots.len()
    }

    /// Whether no robot is loaded yet.
    pub fn is_empty(&self) -> bool {
        self.robots.is_empty()
    }
}

/// The fall called `name`, or a message listing the valid names.
pub fn parse_fall(name: &str) -> Result<Fall, String> {
    Fall::from_name(name).ok_or_else(|| {
        let all: Vec<&str> = Fall::ALL.iter().map(|f| f.name()).collect();
        format!(
            "unknown fall {name:?} (expected one of: {})",
            all.join(", ")
        )
    })
}

/// Name of the request fall that stands for both side falls.
pub const BOTH_SIDES: &str = "side";

/// The falls a request's `fall` names: one fall, or both sides for [`BOTH_SIDES`].
fn parse_falls(name: &str) -> Result<Vec<Fall>, String> {
    if name == BOTH_SIDES {
        return Ok(vec![Fall::Left, Fall::Right]);
    }
    parse_fall(name)
        .map(|fall| vec![fall])
        .map_err(|e| format!("{e}, or {BOTH_SIDES:?} for both sides"))
}

/// Checks a terrain amplitude in cm.
pub fn check_terrain_cm(terrain_cm: f64) -> Result<f64, String> {
    if terrain_cm.is_finite() && (0.0..=MAX_TERRAIN_CM).contains(&terrain_cm) {
        Ok(terrain_cm)
    } else {
        Err(format!(
            "terrain_cm = {terrain_cm} is outside [0, {MAX_TERRAIN_CM}] cm"
        ))
    }
}

/// The options of one attempt: the defaults (or, with `randomize`, the domain randomization
/// drawn from `seed`), with the given seed, terrain amplitude (if any, in cm), command latency
/// (if any, in simulation steps), early termination and re-plans after falling back.
pub fn scenario_options(
    fall: Fall,
    seed: u64,
    terrain_cm: Option<f64>,
    latency_ticks: Option<u32>,
    randomize: bool,
    early_termination: bool,
    fall_back_replans: u8,
) -> ScenarioOptions {
    let mut opts = if randomize {
        ScenarioOptions::randomized(fall, seed)
    } else {
        ScenarioOptions {
            fall,
            world: WorldOptions {
                seed,
                ..WorldOptions::default()
            },
            ..ScenarioOptions::default()
        }
    };
    if let Some(cm) = terrain_cm {
        opts.world.terrain_amplitude_m = cm / 100.0;
    }
    if let Some(ticks) = latency_ticks {
        opts.world.command_latency_ticks = ticks;
    }
    opts.early_termination = early_termination;
    opts.fall_back_replans = fall_back_replans;
    opts
}

/// The outcome of one attempt as JSON (`success`, `time_to_stand_s`, `objectives`, `reason`,
/// `motion`, `self_collision_ticks`, `self_collision_bodies`, `min_abs_fused_pitch_deg`, `max_head_height_m`,
/// `max_leg_ik_error_m`, `longest_ik_unreachable_s`, `replans`, `side_rolls`, `sim_time_s`).
/// Non-finite numbers become `null`.
pub fn outcome_json(o: &Outcome) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("success".into(), json!(o.success));
    m.insert("time_to_stand_s".into(), json!(o.time_to_stand_s));
    m.insert(
        "objectives".into(),
        json!({
            "s": o.objectives.s,
            "t": o.objectives.t,
            "p": o.objectives.p,
            "h": o.objectives.h,
        }),
    );
    m.insert("reason".into(), json!(o.reason.name()));
    m.insert("motion".into(), json!(o.motion.map(|m| m.name())));
    m.insert("self_collision_ticks".into(), json!(o.self_collision_ticks));
    m.insert(
        "self_collision_bodies".into(),
        json!(o.self_collision_bodies),
    );
    m.insert(
        "min_abs_fused_pitch_deg".into(),
        json!(o.min_abs_fused_pitch_deg),
    );
    m.insert("max_head_height_m".into(), json!(o.max_head_height_m));
    m.insert("max_leg_ik_error_m".into(), json!(o.max_leg_ik_error_m));
    m.insert(
        "longest_ik_unreachable_s".into(),
        json!(o.longest_ik_unreachable_s),
    );
    m.insert("replans".into(), json!(o.replans));
    m.insert("side_rolls".into(), json!(o.side_rolls));
    m.insert("sim_time_s".into(), json!(o.sim_time_s));
    m
}

/// snake_case name of an engine state (CSV).
pub fn state_name(state: State) -> &'static str {
    match state {
        State::Holding => "holding",
        State::StandingUp => "standing_up",
        State::Standing => "standing",
        State::SittingDown => "sitting_down",
        State::Limp => "limp",
    }
}

/// Writes a trace as CSV: a header naming every column with its unit, then one row per control
/// tick. Numbers are written in Rust's shortest round-trip form, so equal traces give equal
/// files.
pub fn write_csv<W: Write>(trace: &[TraceRow], w: &mut W) -> io::Result<()> {
    let mut header: Vec<String> = [
        "t_s",
        "phase",
        "state",
        "fused_pitch_rad",
        "fused_roll_rad",
        "base_height_m",
        "head_height_m",
        "stabilizer_pitch_rad",
        "stabilizer_roll_rad",
        "leg_ik_error_m",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    for prefix in ["r_sole_target", "r_hand_target"] {
        for field in ["x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"] {
            header.push(format!("{prefix}_{field}"));
        }
    }
    for kind in ["goal", "measured"] {
        for role in Role::ALL {
            header.push(format!("{kind}_{}_rad", role.key()));
        }
    }
    writeln!(w, "{}", header.join(","))?;
    let pose = |p: &Pose6| {
        format!(
            "{},{},{},{},{},{}",
            p.x_m, p.y_m, p.z_m, p.roll_rad, p.pitch_rad, p.yaw_rad
        )
    };
    for r in trace {
        write!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.t_s,
            r.phase,
            state_name(r.state),
            r.fused_pitch_rad,
            r.fused_roll_rad,
            r.base_height_m,
            r.head_height_m,
            r.stabilizer_pitch_rad,
            r.stabilizer_roll_rad,
            r.leg_ik_error_m,
            pose(&r.r_sole_target),
            pose(&r.r_hand_target),
        )?;
        for q in r.goals_rad.0.iter().chain(r.measured_rad.0.iter()) {
            write!(w, ",{q}")?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// One parsed `eval` request.
#[derive(Debug, Clone, PartialEq)]
struct Request {
    robot: String,
    /// The request's `fall` as given (a fall's name or [`BOTH_SIDES`]).
    fall_name: String,
    /// Every seed runs each of these falls.
    falls: Vec<Fall>,
    params: Vec<(String, String, f64)>,
    seeds: Vec<u64>,
    terrain_cm: f64,
    latency_ticks: Option<u32>,
    randomize: bool,
    early_termination: bool,
    replans: u8,
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn parse_request(obj: &Map<String, Value>) -> Result<Request, String> {
    if let Some(k) = obj.keys().find(|k| !REQUEST_FIELDS.contains(&k.as_str())) {
        return Err(format!(
            "unknown field {k:?} (expected: {})",
            REQUEST_FIELDS.join(", ")
        ));
    }
    let string = |name: &str| -> Result<Option<&str>, String> {
        match obj.get(name) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(format!(
                "{name}: expected a string, got {}: {v}",
                type_name(v)
            )),
        }
    };
    let boolean = |name: &str, default: bool| -> Result<bool, String> {
        match obj.get(name) {
            None => Ok(default),
            Some(Value::Bool(b)) => Ok(*b),
            Some(v) => Err(format!("{name}: expected true or false, got {v}")),
        }
    };
    // An optional integer in [0, max].
    let bounded = |name: &str, max: u32| -> Result<Option<u32>, String> {
        obj.get(name)
            .map(|v| {
                v.as_u64()
                    .and_then(|n| u32::try_from(n).ok())
                    .filter(|n| *n <= max)
                    .ok_or_else(|| format!("{name}: expected an integer from 0 to {max}, got {v}"))
            })
            .transpose()
    };
    let robot = string("robot")?
        .ok_or("missing field \"robot\" (e.g. \"wolfgang\")")?
        .to_owned();
    let (fall_name, falls) = match (string("fall")?, string("motion")?) {
        (Some(f), Some(m)) if f != m => {
            return Err(format!(
                "fall {f:?} and motion {m:?} disagree: give one of them"
            ));
        }
        (Some(f), _) | (None, Some(f)) => (
            f.to_owned(),
            parse_falls(f).map_err(|e| format!("fall: {e}"))?,
        ),
        (None, None) => {
            return Err("missing field \"fall\" (front, back, left, right or side)".into());
        }
    };
    let params = match obj.get("params") {
        None | Some(Value::Null) => Vec::new(),
        Some(Value::Object(p)) => {
            let mut out = Vec::with_capacity(p.len());
            for (name, v) in p {
                let (section, key) = name.split_once('.').ok_or_else(|| {
                    format!(
                        "params: {name:?} is not \"section.key\" (e.g. \"front.time_to_squat_s\")"
                    )
                })?;
                let value = v.as_f64().ok_or_else(|| {
                    format!("params: {name} must be a number, got {}: {v}", type_name(v))
                })?;
                out.push((section.to_owned(), key.to_owned(), value));
            }
            out
        }
        Some(v) => {
            return Err(format!(
                "params: expected an object {{\"section.key\": value}}, got {}: {v}",
                type_name(v)
            ));
        }
    };
    let seeds = match obj.get("seeds") {
        None => vec![0],
        Some(Value::Array(a)) => {
            if a.is_empty() || a.len() > MAX_SEEDS {
                return Err(format!(
                    "seeds: expected 1 to {MAX_SEEDS} seeds, got {}",
                    a.len()
                ));
            }
            a.iter()
                .map(|s| {
                    s.as_u64().ok_or_else(|| {
                        format!("seeds: {s} is not a non-negative integer below 2^64")
                    })
                })
                .collect::<Result<Vec<u64>, String>>()?
        }
        Some(v) => {
            return Err(format!(
                "seeds: expected an array of non-negative integers, got {}: {v}",
                type_name(v)
            ));
        }
    };
    let terrain_cm = match obj.get("terrain_cm") {
        None => DEFAULT_TERRAIN_CM,
        Some(v) => {
            let cm = v.as_f64().ok_or_else(|| {
                format!("terrain_cm: expected a number, got {}: {v}", type_name(v))
            })?;
            check_terrain_cm(cm)?
        }
    };
    let replans = bounded("replans", u32::from(MAX_FALL_BACK_REPLANS))?
        .map_or(FALL_BACK_REPLANS, |n| n as u8);
    let latency_ticks = bounded("latency_ticks", MAX_LATENCY_TICKS)?;
    Ok(Request {
        robot,
        fall_name,
        falls,
        params,
        seeds,
        terrain_cm,
        latency_ticks,
        randomize: boolean("randomize", false)?,
        early_termination: boolean("early_termination", true)?,
        replans,
    })
}

fn evaluate(req: &Request, cache: &mut RobotCache) -> Result<Map<String, Value>, String> {
    let (model, motions) = cache.get(&req.robot).map_err(|e| format!("robot: {e}"))?;
    let mut motions = motions.clone();
    for (section, key, value) in &req.params {
        motions
            .set(section, key, *value)
            .map_err(|e| format!("params: {e}"))?;
    }
    let params = motions.params();
    let start = Instant::now();
    let runs = req
        .seeds
        .iter()
        .flat_map(|&seed| req.falls.iter().map(move |&fall| (seed, fall)));
    let mut reps = Vec::with_capacity(req.seeds.len() * req.falls.len());
    let (mut sum, mut successes) = ([0.0; 4], 0usize);
    for (seed, fall) in runs {
        let opts = scenario_options(
            fall,
            seed,
            Some(req.terrain_cm),
            req.latency_ticks,
            req.randomize,
            req.early_termination,
            req.replans,
        );
        let t0 = Instant::now();
        let o = scenario::run(model, &params, &opts, None)
            .map_err(|e| format!("simulation ({} fall, seed {seed}): {e}", fall.name()))?;
        let mut rep = Map::new();
        rep.insert("seed".into(), json!(seed));
        rep.insert("fall".into(), json!(fall.name()));
        rep.extend(outcome_json(&o));
        rep.insert("wall_time_s".into(), json!(t0.elapsed().as_secs_f64()));
        reps.push(Value::Object(rep));
        let ob = o.objectives;
        for (acc, v) in sum.iter_mut().zip([ob.s, ob.t, ob.p, ob.h]) {
            *acc += v;
        }
        successes += usize::from(o.success);
    }
    let n = reps.len() as f64;
    let mut m = Map::new();
    m.insert("ok".into(), json!(true));
    m.insert("robot".into(), json!(req.robot));
    m.insert("fall".into(), json!(req.fall_name));
    m.insert("repetitions".into(), Value::Array(reps));
    m.insert(
        "mean".into(),
        json!({"s": sum[0] / n, "t": sum[1] / n, "p": sum[2] / n, "h": sum[3] / n}),
    );
    m.insert("success_rate".into(), json!(successes as f64 / n));
    m.insert("wall_time_s".into(), json!(start.elapsed().as_secs_f64()));
    Ok(m)
}

/// Answers one request line (see the module docs): a result object with `"ok": true`, or an
/// error object with `"ok": false` and `"error"`. Never panics on bad input.
pub fn handle(line: &str, cache: &mut RobotCache) -> Value {
    let fail = |id: Value, error: String| json!({"id": id, "ok": false, "error": error});
    let parsed: Value = match serde_json::from_str(line) {
        Ok(v) => v,
        Err(e) => return fail(Value::Null, format!("malformed JSON: {e}")),
    };
    let Value::Object(obj) = parsed else {
        return fail(
            Value::Null,
            format!("expected a JSON object, got {}", type_name(&parsed)),
        );
    };
    let id = obj.get("id").cloned().unwrap_or(Value::Null);
    match parse_request(&obj).and_then(|req| evaluate(&req, cache)) {
        Ok(result) => {
            let mut out = Map::new();
            out.insert("id".into(), id);
            out.extend(result);
            Value::Object(out)
        }
        Err(e) => fail(id, e),
    }
}

/// Serves requests from `input` until EOF, one answer line per non-blank line on `output`,
/// flushed after each. Returns only on I/O errors or EOF.
pub fn serve<R: BufRead, W: Write>(input: R, mut output: W) -> io::Result<()> {
    let mut cache = RobotCache::new();
    for line in input.split(b'\n') {
        let line = line?;
        let text = String::from_utf8_lossy(&line);
        if text.trim().is_empty() {
            continue;
        }
        let answer = handle(&text, &mut cache);
        writeln!(output, "{answer}")?;
        output.flush()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

    use super::*;

    fn error_of(line: &str) -> String {
        let v = handle(line, &mut RobotCache::new());
        assert_eq!(v["ok"], json!(false), "{v}");
        v["error"].as_str().unwrap().to_owned()
    }

    #[test]
    fn malformed_json_is_an_error_line() {
        let e = error_of("{\"robot\": ");
        assert!(e.starts_with("malformed JSON"), "{e}");
        let e = error_of("[1, 2]");
        assert!(e.contains("expected a JSON object"), "{e}");
    }

    #[test]
    fn errors_name_field_and_value() {
        let id = handle(
            r#"{"id": {"run": 3}, "robot": "nope", "fall": "front"}"#,
            &mut RobotCache::new(),
        );
        assert_eq!(id["id"], json!({"run": 3}));
        assert!(id["error"].as_str().unwrap().contains("\"nope\""), "{id}");
        let e = error_of(r#"{"robot": "wolfgang", "fall": "sideways"}"#);
        assert!(
            e.contains("\"sideways\"") && e.contains("front") && e.contains("\"side\""),
            "{e}"
        );
        let e = error_of(r#"{"robot": "wolfgang", "fall": "front", "seeds": [1, -2]}"#);
        assert!(e.contains("seeds") && e.contains("-2"), "{e}");
        let e = error_of(r#"{"robot": "wolfgang", "fall": "front", "seeds": []}"#);
        assert!(e.contains("seeds"), "{e}");
        let e = error_of(r#"{"robot": "wolfgang", "fall": "front", "terrain_cm": 7}"#);
        assert!(e.contains("terrain_cm") && e.contains('7'), "{e}");
        for bad in ["4", "-1", "1.5", "\"one\""] {
            let e = error_of(&format!(
                r#"{{"robot": "wolfgang", "fall": "front", "replans": {bad}}}"#
            ));
            assert!(e.contains("replans") && e.contains(bad), "{e}");
        }
        for bad in ["257", "-1", "0.5", "true"] {
            let e = error_of(&format!(
                r#"{{"robot": "wolfgang", "fall": "front", "latency_ticks": {bad}}}"#
            ));
            assert!(e.contains("latency_ticks") && e.contains(bad), "{e}");
        }
        let e = error_of(r#"{"robot": "wolfgang", "fall": "front", "sede": [1]}"#);
        assert!(e.contains("\"sede\""), "{e}");
        let e = error_of(r#"{"fall": "front"}"#);
        assert!(e.contains("robot"), "{e}");
        let e = error_of(r#"{"robot": "wolfgang", "fall": "front", "params": {"x": 1}}"#);
        assert!(e.contains("\"x\""), "{e}");
    }

    #[test]
    fn bad_params_are_refused_before_simulating() {
        let mut cache = RobotCache::new();
        let v = handle(
            r#"{"id": 1, "robot": "wolfgang", "fall": "front", "params": {"front.no_such_key": 1}}"#,
            &mut cache,
        );
        let e = v["error"].as_str().unwrap();
        assert!(e.contains("front.no_such_key"), "{e}");
        let v = handle(
            r#"{"id": 2, "robot": "wolfgang", "fall": "front", "params": {"stance.trunk_height_m": 1e6}}"#,
            &mut cache,
        );
        let e = v["error"].as_str().unwrap();
        assert!(e.contains("1000000") && e.contains("outside"), "{e}");
        assert_eq!(cache.len(), 1, "the robot is loaded once");
    }

    #[test]
    fn serve_skips_blank_lines_and_answers_the_rest() {
        let input = b"\n{oops\n  \n[]\n";
        let mut out = Vec::new();
        serve(&input[..], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        for l in lines {
            let v: Value = serde_json::from_str(l).unwrap();
            assert_eq!(v["ok"], json!(false));
        }
    }

    #[test]
    fn a_side_request_runs_both_sides_and_a_fall_runs_itself() {
        let parse = |line: &str| {
            let Value::Object(obj) = serde_json::from_str(line).unwrap() else {
                unreachable!()
            };
            parse_request(&obj).unwrap()
        };
        let both = parse(r#"{"robot": "wolfgang", "fall": "side", "seeds": [3]}"#);
        assert_eq!(both.falls, vec![Fall::Left, Fall::Right]);
        assert_eq!(both.fall_name, "side");
        let one = parse(r#"{"robot": "wolfgang", "motion": "right"}"#);
        assert_eq!(one.falls, vec![Fall::Right]);
        assert_eq!(one.fall_name, "right");
    }

    #[test]
    fn options_follow_the_request() {
        let o = scenario_options(Fall::Back, 9, Some(2.0), Some(4), false, false, 0);
        assert_eq!(o.fall, Fall::Back);
        assert_eq!(o.world.seed, 9);
        assert!((o.world.terrain_amplitude_m - 0.02).abs() < 1e-12);
        assert_eq!(o.world.command_latency_ticks, 4);
        assert!(!o.early_termination);
        assert_eq!(o.fall_back_replans, 0);
        let r = scenario_options(Fall::Left, 4, None, None, true, true, FALL_BACK_REPLANS);
        assert_eq!(r, ScenarioOptions::randomized(Fall::Left, 4));
        // Seed 7's randomization draws 2 ticks; the request's latency replaces it.
        let l = scenario_options(Fall::Left, 7, None, Some(0), true, true, FALL_BACK_REPLANS);
        assert_eq!(
            ScenarioOptions::randomized(Fall::Left, 7)
                .world
                .command_latency_ticks,
            2
        );
        assert_eq!(l.world.command_latency_ticks, 0);
        assert!(check_terrain_cm(-0.1).is_err() && check_terrain_cm(f64::NAN).is_err());
    }
}
