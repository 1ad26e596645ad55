//! `upright`: offline tools around the stand-up engine.
//!
//! - `upright trajectory --robot R --motion M`: plans motion M from a lying (or, for rise,
//!   descend and walkready, a zero) pose and prints the joint goals as CSV, one row per tick.
//! - `upright params --robot R --motion M`: the motion's parameters with value, unit, min and max
//!   as JSON (the optimizer's search space).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use nalgebra::{UnitQuaternion, Vector3};
use upright::engine::{Command, Direction, Engine, Input, State};
use upright::joints::Role;
use upright::model::RobotModel;
use upright::motion::{Motion, MotionConfig};

#[derive(Parser)]
#[command(
    name = "upright",
    about = "Stand-up motions for humanoid robots",
    version
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Print a motion's joint goals as CSV (time in s, then the 20 roles in rad).
    Trajectory {
        /// Robot name (a directory under robots/) or a path to a robot directory.
        #[arg(long)]
        robot: String,
        /// front, back, left, right, rise, descend or walkready.
        #[arg(long)]
        motion: String,
        /// Control rate, Hz.
        #[arg(long, default_value_t = 100.0)]
        rate_hz: f64,
    },
    /// Print a motion's parameters (value, unit, min, max) as JSON.
    Params {
        /// Robot name or directory.
        #[arg(long)]
        robot: String,
        /// front, back, left, right, rise, descend, walkready, or all.
        #[arg(long)]
        motion: String,
    },
}

fn robot_dir(robot: &str) -> PathBuf {
    let p = PathBuf::from(robot);
    if p.join("robot.toml").exists() {
        p
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("robots")
            .join(robot)
    }
}

fn load(robot: &str) -> Result<(RobotModel, MotionConfig), String> {
    let dir = robot_dir(robot);
    if !dir.join("robot.toml").exists() {
        return Err(format!(
            "unknown robot {robot:?}: no {}",
            dir.join("robot.toml").display()
        ));
    }
    let model = RobotModel::load(&dir).map_err(|e| e.to_string())?;
    let motions = MotionConfig::load(&dir.join("motions.toml")).map_err(|e| e.to_string())?;
    Ok((model, motions))
}

fn parse_motion(name: &str) -> Result<Motion, String> {
    Motion::from_name(name).ok_or_else(|| {
        let all: Vec<&str> = Motion::ALL.iter().map(|m| m.name()).collect();
        format!(
            "unknown motion {name:?} (expected one of: {})",
            all.join(", ")
        )
    })
}

fn lying(motion: Motion) -> (UnitQuaternion<f64>, Command) {
    let q = |axis: nalgebra::Unit<Vector3<f64>>, a: f64| UnitQuaternion::from_axis_angle(&axis, a);
    let half = core::f64::consts::FRAC_PI_2;
    match motion {
        Motion::Front => (
            q(Vector3::y_axis(), half),
            Command::StandUp(Direction::Front),
        ),
        Motion::Back => (
            q(Vector3::y_axis(), -half),
            Command::StandUp(Direction::Back),
        ),
        Motion::SideLeft => (
            q(Vector3::x_axis(), -half),
            Command::StandUp(Direction::Left),
        ),
        Motion::SideRight => (
            q(Vector3::x_axis(), half),
            Command::StandUp(Direction::Right),
        ),
        Motion::Rise => (UnitQuaternion::identity(), Command::Rise),
        Motion::Descend => (UnitQuaternion::identity(), Command::SitDown),
        Motion::Walkready => (UnitQuaternion::identity(), Command::Walkready),
    }
}

fn trajectory(robot: &str, motion: &str, rate_hz: f64) -> Result<(), String> {
    let motion = parse_motion(motion)?;
    if !(rate_hz.is_finite() && (1.0..=10_000.0).contains(&rate_hz)) {
        return Err(format!("--rate-hz {rate_hz} must be within [1, 10000]"));
    }
    let (model, motions) = load(robot)?;
    let mut engine = Engine::new(&model, motions.params());
    let (trunk, command) = lying(motion);
    let joints = engine.stance_joints();
    let input = |t_ns: u64| Input {
        t_ns,
        joints_rad: joints,
        imu_orientation: trunk * model.kinematics.imu_in_base.rotation,
        imu_angular_velocity_rad_s: Vector3::zeros(),
    };
    engine.tick(&input(0));
    engine
        .command(command)
        .map_err(|e| format!("command refused: {e}"))?;
    let header: Vec<&str> = Role::ALL.iter().map(|r| r.key()).collect();
    println!("t_s,phase,{}", header.join(","));
    let period_ns = (1e9 / rate_hz) as u64;
    let (mut t_ns, mut worst_leg, mut worst_arm) = (0u64, 0.0_f64, 0.0_f64);
    loop {
        let out = *engine.tick(&input(t_ns));
        let row: Vec<String> = out.goals_rad.0.iter().map(|g| format!("{g:.6}")).collect();
        println!(
            "{:.4},{},{}",
            t_ns as f64 * 1e-9,
            out.phase_name,
            row.join(",")
        );
        worst_leg = worst_leg.max(out.ik.leg_position_error_m);
        worst_arm = worst_arm.max(out.ik.arm_position_error_m);
        if !matches!(out.state, State::StandingUp | State::SittingDown) {
            break;
        }
        t_ns += period_ns;
    }
    let duration = engine.plan().map_or(0.0, |p| p.duration_s());
    eprintln!(
        "{}: {} motion, {duration:.2} s; largest IK miss: legs {:.1} mm, arms {:.1} mm",
        model.name,
        motion.name(),
        worst_leg * 1e3,
        worst_arm * 1e3
    );
    Ok(())
}

fn params(robot: &str, motion: &str) -> Result<(), String> {
    let (_, motions) = load(robot)?;
    let sections: Vec<&str> = if motion == "all" {
        upright::motion::SECTIONS.iter().map(|(s, _)| *s).collect()
    } else {
        let m = parse_motion(motion)?;
        let mut s = m.sections().to_vec();
        s.push("stabilizer");
        s
    };
    let list: Vec<serde_json::Value> = motions
        .entries()
        .iter()
        .filter(|e| sections.contains(&e.section))
        .map(|e| {
            serde_json::json!({
                "name": format!("{}.{}", e.section, e.spec.key),
                "section": e.section,
                "key": e.spec.key,
                "value": e.value,
                "unit": e.spec.unit.symbol(),
                "min": e.min,
                "max": e.max,
                "doc": e.spec.doc,
            })
        })
        .collect();
    let json = serde_json::to_string_pretty(&list).map_err(|e| e.to_string())?;
    println!("{json}");
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Trajectory {
            robot,
            motion,
            rate_hz,
        } => trajectory(&robot, &motion, rate_hz),
        Cmd::Params { robot, motion } => params(&robot, &motion),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("upright: error: {e}");
            ExitCode::FAILURE
        }
    }
}
