//! Telemetry as CSV: the format of `uprightctl record`, of flight-recorder dumps, and the input
//! of `upright plot`.
//!
//! One header line, then one row per tick: `t_s, state, motion, phase, stiffness, faults,
//! tick_us, fused_pitch_rad, fused_roll_rad, stab_pitch_p_rad, stab_pitch_d_rad, stab_pitch_rad,
//! stab_roll_p_rad, stab_roll_d_rad, stab_roll_rad`, then `goal_<role>_rad` and
//! `measured_<role>_rad` for every joint role. States and motions are written by name.
//!
//! Not real-time (formats strings).

use std::io::{self, BufRead, Write};

use super::{DaemonState, TelemetryMsg, WireMotion};
use crate::joints::{ROLE_COUNT, Role};

const FIXED: [&str; 15] = [
    "t_s",
    "state",
    "motion",
    "phase",
    "stiffness",
    "faults",
    "tick_us",
    "fused_pitch_rad",
    "fused_roll_rad",
    "stab_pitch_p_rad",
    "stab_pitch_d_rad",
    "stab_pitch_rad",
    "stab_roll_p_rad",
    "stab_roll_d_rad",
    "stab_roll_rad",
];

/// Writes the header line.
pub fn write_header(out: &mut impl Write) -> io::Result<()> {
    let mut cols: Vec<String> = FIXED.iter().map(|s| s.to_string()).collect();
    cols.extend(Role::ALL.iter().map(|r| format!("goal_{}_rad", r.key())));
    cols.extend(
        Role::ALL
            .iter()
            .map(|r| format!("measured_{}_rad", r.key())),
    );
    writeln!(out, "{}", cols.join(","))
}

/// Writes one row.
pub fn write_row(out: &mut impl Write, m: &TelemetryMsg) -> io::Result<()> {
    let state = DaemonState::try_from(m.state).map_or("?", |s| s.name());
    let motion = WireMotion::try_from(m.motion).map_or("?", |s| s.name());
    write!(
        out,
        "{:.6},{state},{motion},{},{:.3},{},{:.1},{:.6},{:.6}",
        m.t_ns as f64 * 1e-9,
        m.phase,
        m.stiffness,
        m.faults,
        f64::from(m.tick_ns) * 1e-3,
        m.fused_pitch_rad,
        m.fused_roll_rad
    )?;
    for v in m.stabilizer_pitch_rad.iter().chain(&m.stabilizer_roll_rad) {
        write!(out, ",{v:.6}")?;
    }
    for v in m.goals_rad.iter().chain(&m.measured_rad) {
        write!(out, ",{v:.6}")?;
    }
    writeln!(out)
}

/// Reads a telemetry CSV back (for plots). Errors name the line.
pub fn read(input: impl BufRead) -> Result<Vec<TelemetryMsg>, String> {
    let mut lines = input.lines();
    let header = lines
        .next()
        .ok_or("empty file: expected a telemetry CSV header")?
        .map_err(|e| e.to_string())?;
    let expected = FIXED.len() + 2 * ROLE_COUNT;
    let cols = header.split(',').count();
    if !header.starts_with("t_s,state,") || cols != expected {
        return Err(format!(
            "line 1: not an upright telemetry CSV header ({cols} columns, expected {expected} starting with t_s,state)"
        ));
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let line = line.map_err(|e| e.to_string())?;
        if line.trim().is_empty() {
            continue;
        }
        rows.push(parse_row(&line).map_err(|e| format!("line {}: {e}", i + 2))?);
    }
    Ok(rows)
}

fn parse_row(line: &str) -> Result<TelemetryMsg, String> {
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != FIXED.len() + 2 * ROLE_COUNT {
        return Err(format!(
            "{} columns, expected {}",
            f.len(),
            FIXED.len() + 2 * ROLE_COUNT
        ));
    }
    let num = |i: usize| -> Result<f64, String> {
        f[i].parse::<f64>().map_err(|_| {
            format!(
                "column {} ({}): not a number: {:?}",
                i + 1,
                FIXED.get(i).unwrap_or(&"joint"),
                f[i]
            )
        })
    };
    let mut m = TelemetryMsg {
        t_ns: (num(0)? * 1e9).round() as u64,
        state: DaemonState::from_name(f[1]).map_or(u32::MAX, |s| s as u32),
        motion: WireMotion::from_name(f[2]).map_or(u32::MAX, |s| s as u32),
        phase: num(3)? as u32,
        stiffness: num(4)? as f32,
        faults: num(5)? as u32,
        tick_ns: (num(6)? * 1e3) as u32,
        fused_pitch_rad: num(7)?,
        fused_roll_rad: num(8)?,
        ..TelemetryMsg::default()
    };
    for k in 0..3 {
        m.stabilizer_pitch_rad[k] = num(9 + k)?;
        m.stabilizer_roll_rad[k] = num(12 + k)?;
    }
    for k in 0..ROLE_COUNT {
        m.goals_rad[k] = num(FIXED.len() + k)?;
        m.measured_rad[k] = num(FIXED.len() + ROLE_COUNT + k)?;
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let mut m = TelemetryMsg {
            t_ns: 1_234_000_000,
            state: DaemonState::StandingUp as u32,
            motion: WireMotion::Front as u32,
            phase: 3,
            stiffness: 1.0,
            faults: 5,
            tick_ns: 12_000,
            fused_pitch_rad: 0.5,
            fused_roll_rad: -0.25,
            ..TelemetryMsg::default()
        };
        m.goals_rad[4] = 1.5;
        m.measured_rad[7] = -0.75;
        let mut buf = Vec::new();
        write_header(&mut buf).expect("header");
        write_row(&mut buf, &m).expect("row");
        let back = read(buf.as_slice()).expect("read");
        assert_eq!(back, vec![m]);
    }

    #[test]
    fn bad_input_names_the_line() {
        let mut buf = Vec::new();
        write_header(&mut buf).expect("header");
        buf.extend_from_slice(b"1,2,3\n");
        let e = read(buf.as_slice()).expect_err("short row");
        assert!(e.starts_with("line 2:"), "{e}");
        assert!(read(&b"a,b\n"[..]).expect_err("header").contains("line 1"));
    }
}
