//! Robot description: `robots/<robot>/robot.toml` + `robot.urdf`, loaded and validated together.
//!
//! `robot.toml` maps the 20 joint [`Role`]s to URDF joints and servo types, names the frames the
//! engine uses (soles, hands, head top, IMU) and describes each servo type. The URDF gives the
//! kinematics (joint origins, axes, limits), masses, inertias and primitive collision shapes.
//! Loading reports *every* problem at once, each naming file, key and value: unknown or missing
//! keys, missing roles, unknown URDF joints or links, inverted limits, non-positive masses,
//! invalid inertias, and limb chains the kinematics cannot handle.
//!
//! Units: SI (m, kg, s, rad, N·m). RT contract: setup only (allocates, reads files); the
//! [`Kinematics`] and limit arrays it produces are `Copy` and used allocation-free in the tick.

mod file;
pub mod mirror;
mod urdf;

use std::path::{Path, PathBuf};

pub use file::{FrameNames, ServoModel};

use crate::joints::{JointArray, Role};
use crate::kinematics::Kinematics;
use crate::problems::Problems;

/// Limits of one joint, from the URDF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest angle, rad.
    pub lower_rad: f64,
    /// Highest angle, rad.
    pub upper_rad: f64,
    /// Largest torque, N·m.
    pub effort_nm: f64,
    /// Largest speed, rad/s.
    pub velocity_rad_s: f64,
}

impl JointLimits {
    /// `angle_rad` clamped into the range; NaN becomes the middle of the range.
    pub fn clamp(&self, angle_rad: f64) -> f64 {
        if angle_rad.is_nan() {
            0.5 * (self.lower_rad + self.upper_rad)
        } else {
            angle_rad.min(self.upper_rad).max(self.lower_rad)
        }
    }
}

/// A loaded, validated robot.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// Robot name (its directory name).
    pub name: String,
    /// The robot's directory.
    pub dir: PathBuf,
    /// The parsed URDF (the simulator builds its world from it).
    pub urdf: urdf_rs::Robot,
    /// URDF joint name per role.
    pub joint_names: JointArray<String>,
    /// Limits per role, as published in the URDF: the physical bounds (the simulator's joints,
    /// the bus backends' last clamp).
    pub limits: JointArray<JointLimits>,
    /// Limits per role that the engine and the IK plan within: the published ones, narrowed so
    /// that each left/right joint pair has mirror-image ranges ([`mirror`]). Equal to
    /// [`RobotModel::limits`] for a robot whose published ranges already mirror.
    pub motion_limits: JointArray<JointLimits>,
    /// Servo model per role.
    pub servos: JointArray<ServoModel>,
    /// Limb solvers and fixed frames.
    pub kinematics: Kinematics,
    /// URDF links of the named frames.
    pub frames: FrameNames,
}

/// Where the bundled robots live, relative to the crate root.
pub const ROBOTS_DIR: &str = "robots";

impl RobotModel {
    /// Loads `robots/<name>/` from the crate's bundled models.
    pub fn bundled(name: &str) -> Result<RobotModel, Problems> {
        RobotModel::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(ROBOTS_DIR)
                .join(name),
        )
    }

    /// Loads and validates the robot in directory `dir` (`robot.toml` + the URDF it names).
    pub fn load(dir: &Path) -> Result<RobotModel, Problems> {
        let description = file::read(&dir.join("robot.toml"))?;
        let urdf_path = dir.join(&description.urdf_file);
        let urdf::Parsed {
            robot,
            limits,
            motion_limits,
            kinematics,
        } = urdf::build(&urdf_path, &description)?;
        Ok(RobotModel {
            name: description.name,
            dir: dir.to_path_buf(),
            urdf: robot,
            joint_names: description.joint_names,
            limits,
            motion_limits,
            servos: description.servos,
            kinematics,
            frames: description.frames,
        })
    }

    /// `q` with every joint clamped to its motion limits and NaN replaced by the range middle.
    pub fn clamp(&self, q: &JointArray<f64>) -> JointArray<f64> {
        let mut out = *q;
        for r in Role::ALL {
            out[r] = self.motion_limits[r].clamp(q[r]);
        }
        out
    }

    /// Total mass from the URDF, kg.
    pub fn mass_kg(&self) -> f64 {
        self.urdf.links.iter().map(|l| l.inertial.mass.value).sum()
    }
}
