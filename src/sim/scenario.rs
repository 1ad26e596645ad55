//! Fall-and-stand-up scenarios and their measurement (paper V-A, DESIGN "Success, as measured").
//!
//! A scenario puts the robot in a lying pose (front, back, left or right side), lets physics
//! settle it for [`ScenarioOptions::settle_s`], then runs the same [`Engine`] as the daemon at the
//! control rate with `StandUp(Auto)`: the engine picks the motion from the IMU. It ends when the
//! robot has stood still long enough to be judged, after 10 s, or early when the attempt is
//! hopeless (it fell back with no re-plan left, the head stayed too low, a leg was out of reach
//! too long: more than a quarter of its length from its target,
//! [`crate::engine::LEG_OUT_OF_REACH_FRACTION`]). A fall back in the squat or rise is followed
//! by the engine's re-plan while [`ScenarioOptions::fall_back_replans`] allows one, within the
//! same 10 s.
//!
//! Success: trunk upright (|fused pitch|, |fused roll| < 20°), base at least 0.8 × the stance
//! trunk height above the ground, only the soles touching, and angular velocity below
//! 0.15 rad/s, with the motion finished, for [`STILL_CONFIRM_S`]. Time to stand: from the
//! command until the start of that stretch, the robot standing with its motion (the rise
//! included) finished and its angular velocity below 0.15 rad/s from then on, as the daemon's
//! supervisor reports it (a trunk that stops turning while the robot still squats has not
//! stood). Clipped at 10 s. Objectives (paper eq. 5–8):
//! S = 0 on success else 100; T = 10 × time to stand (s); P = minimal |fused pitch| reached
//! after the motion started (deg); H = 100 − maximal head height (cm).
//!
//! Units: SI, angles in rad unless a name ends in `_deg`. Not real-time; deterministic: the same
//! model, parameters and options give bit-identical outcomes and traces.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::servo::ServoCommand;
use super::world::{FrameName, SimWorld};
use super::{SimError, SplitMix64, WorldOptions};
use crate::engine::{Command, Direction, Engine, FALL_BACK_REPLANS, Input, State};
use crate::joints::JointArray;
use crate::model::RobotModel;
use crate::motion::{Motion, MotionParams};
use crate::orientation::FusedAngles;
use crate::pose::Pose6;

/// Longest attempt after the command, s (time to stand is clipped here too).
pub const MAX_ATTEMPT_S: f64 = 10.0;
/// How long the robot must stay still and upright to count as standing, s.
pub const STILL_CONFIRM_S: f64 = 1.0;
/// Angular velocity below which the robot counts as still, rad/s.
pub const STILL_RAD_S: f64 = 0.15;
/// Largest |fused pitch| and |fused roll| of an upright trunk, rad (20°).
pub const UPRIGHT_RAD: f64 = 20.0 * core::f64::consts::PI / 180.0;

/// Which way the robot has fallen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fall {
    /// Onto the belly.
    Front,
    /// Onto the back.
    Back,
    /// Onto the left side.
    Left,
    /// Onto the right side.
    Right,
}

impl Fall {
    /// Every fall.
    pub const ALL: [Fall; 4] = [Fall::Front, Fall::Back, Fall::Left, Fall::Right];

    /// Lowercase name.
    pub const fn name(self) -> &'static str {
        match self {
            Fall::Front => "front",
            Fall::Back => "back",
            Fall::Left => "left",
            Fall::Right => "right",
        }
    }

    /// The fall called `name`.
    pub fn from_name(name: &str) -> Option<Fall> {
        Fall::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The base pose of a robot about to lie this way: 0.6 × the stance trunk height up, high
    /// enough that nothing starts inside the ground, with a small tilt drawn from `seed` so
    /// that seeds differ even on flat ground.
    pub fn lying_pose(self, stance_trunk_height_m: f64, seed: u64) -> Isometry3<f64> {
        let mut rng = SplitMix64::new(seed ^ 0xfa11);
        let mut jitter = || (rng.uniform() - 0.5) * 4f64.to_radians();
        let tilt = UnitQuaternion::from_euler_angles(jitter(), jitter(), jitter());
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.6 * stance_trunk_height_m),
            tilt * self.orientation(),
        )
    }

    /// Trunk orientation of a robot lying this way.
    fn orientation(self) -> UnitQuaternion<f64> {
        let half = core::f64::consts::FRAC_PI_2;
        match self {
            Fall::Front => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), half),
            Fall::Back => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -half),
            Fall::Left => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -half),
            Fall::Right => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), half),
        }
    }
}

/// An impulse on the base during the attempt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// Time after the command, s.
    pub at_s: f64,
    /// Impulse in the world frame, N·s.
    pub impulse_n_s: [f64; 3],
}

/// Everything that defines one attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioOptions {
    /// How the robot lies before the command.
    pub fall: Fall,
    /// Physics, terrain, servo and IMU options (the seed lives here).
    pub world: WorldOptions,
    /// Control rate, Hz (the physics step must divide the control period).
    pub control_rate_hz: f64,
    /// Time the fallen robot settles before the command, s.
    pub settle_s: f64,
    /// Pushes during the attempt.
    pub pushes: Vec<Push>,
    /// End hopeless attempts early.
    pub early_termination: bool,
    /// How often the engine may start the stand-up again after falling back in its squat or
    /// rise ([`Engine::set_fall_back_replans`]; default [`FALL_BACK_REPLANS`], 0: the paper's
    /// single attempt). Every re-plan counts in the same 10 s.
    pub fall_back_replans: u8,
}

impl Default for ScenarioOptions {
    fn default() -> Self {
        ScenarioOptions {
            fall: Fall::Front,
            world: WorldOptions::default(),
            control_rate_hz: 500.0,
            settle_s: 1.5,
            pushes: Vec::new(),
            early_termination: true,
            fall_back_replans: FALL_BACK_REPLANS,
        }
    }
}

impl ScenarioOptions {
    /// Domain randomization around the defaults, drawn from `seed`: 0–1 cm terrain, friction
    /// 0.7–1.1, servo strength 0.85–1.05, mass 0.95–1.1, IMU noise, 0–2 ticks command latency.
    pub fn randomized(fall: Fall, seed: u64) -> ScenarioOptions {
        let mut rng = SplitMix64::new(seed ^ 0x7a11_5eed);
        let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.uniform();
        let mut world = WorldOptions {
            seed,
            ..WorldOptions::default()
        };
        world.terrain_amplitude_m = u(0.0, 0.01);
        world.friction = u(0.7, 1.1);
        world.servo_strength_scale = u(0.85, 1.05);
        world.mass_scale = u(0.95, 1.1);
        world.imu.orientation_noise_std_rad = u(0.0, 0.01);
        world.imu.gyro_noise_std_rad_s = u(0.0, 0.02);
        world.command_latency_ticks = u(0.0, 2.99) as u32;
        ScenarioOptions {
            fall,
            world,
            ..ScenarioOptions::default()
        }
    }

    /// Checks the options, naming the first bad one.
    pub fn validate(&self) -> Result<(), SimError> {
        self.world.validate()?;
        let bad = |name: &'static str, value: f64, expected: &'static str| {
            Err(SimError::BadOption {
                name,
                value,
                expected,
            })
        };
        if !(self.control_rate_hz.is_finite() && (10.0..=2000.0).contains(&self.control_rate_hz)) {
            return bad(
                "control_rate_hz",
                self.control_rate_hz,
                "within [10, 2000] Hz",
            );
        }
        let steps = 1.0 / (self.control_rate_hz * self.world.dt_s);
        if (steps - steps.round()).abs() > 1e-6 || steps.round() < 1.0 {
            return bad(
                "control_rate_hz",
                self.control_rate_hz,
                "a control period that is a whole number of physics steps",
            );
        }
        if !(self.settle_s.is_finite() && (0.0..=10.0).contains(&self.settle_s)) {
            return bad("settle_s", self.settle_s, "within [0, 10] s");
        }
        for p in &self.pushes {
            if !(p.at_s.is_finite()
                && p.at_s >= 0.0
                && p.impulse_n_s
                    .iter()
                    .all(|v| v.is_finite() && v.abs() <= 50.0))
            {
                return bad("pushes", p.at_s, "times ≥ 0 s and impulses within ±50 N·s");
            }
        }
        Ok(())
    }
}

/// The paper's objectives (eq. 5–8), each scaled to about [0, 100].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Objectives {
    /// Success: 0 if the robot stood up, else 100.
    pub s: f64,
    /// Time: 10 × time to stand in s (100 at the 10 s clip).
    pub t: f64,
    /// Pitch: the minimal |fused pitch| reached, deg.
    pub p: f64,
    /// Head: 100 − the maximal head height in cm.
    pub h: f64,
}

/// Why an attempt ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reason {
    /// Stood up and stayed still.
    Stood,
    /// The trunk fell back to the ground after rising.
    FellBack,
    /// The head stayed too low after the push-up.
    HeadTooLow,
    /// The IK could not reach the motion's targets for too long.
    IkUnreachable,
    /// The motion ended but the robot was not upright (or not on its soles).
    NotUpright,
    /// Still moving when time ran out.
    Timeout,
    /// The engine refused the stand-up command (e.g. not lying after the fall).
    Rejected,
}

impl Reason {
    /// snake_case name.
    pub const fn name(self) -> &'static str {
        match self {
            Reason::Stood => "stood",
            Reason::FellBack => "fell_back",
            Reason::HeadTooLow => "head_too_low",
            Reason::IkUnreachable => "ik_unreachable",
            Reason::NotUpright => "not_upright",
            Reason::Timeout => "timeout",
            Reason::Rejected => "rejected",
        }
    }
}

/// The result of one attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Whether the robot stood up.
    pub success: bool,
    /// Time from the command until it stood still for good, the motion finished, s (clipped at
    /// 10 s).
    pub time_to_stand_s: f64,
    /// Paper objectives.
    pub objectives: Objectives,
    /// Why it ended.
    pub reason: Reason,
    /// Simulated time including the settling, s.
    pub sim_time_s: f64,
    /// The motion the engine chose.
    pub motion: Option<Motion>,
    /// Control ticks with a self-collision.
    pub self_collision_ticks: u32,
    /// Names of the bodies that touched each other at some tick (sorted by body index).
    pub self_collision_bodies: Vec<String>,
    /// Minimal |fused pitch| after the command, deg.
    pub min_abs_fused_pitch_deg: f64,
    /// Maximal head height, m.
    pub max_head_height_m: f64,
    /// Largest leg IK position error after the command, m.
    pub max_leg_ik_error_m: f64,
    /// Longest stretch with a leg out of reach ([`crate::engine::IkReport::unreachable`]), s.
    pub longest_ik_unreachable_s: f64,
    /// Times the engine started the stand-up again after falling back
    /// ([`ScenarioOptions::fall_back_replans`]): 0 means the first motion decided it.
    pub replans: u8,
    /// Rolls of a side fall's stand-up ([`crate::engine::Output::side_rolls`]; 0 from the front
    /// or back).
    pub side_rolls: u8,
}

/// One control tick of an attempt, for plots and CSV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRow {
    /// Time since the command, s.
    pub t_s: f64,
    /// Motion phase.
    pub phase: &'static str,
    /// Engine state.
    pub state: State,
    /// Joint goals, rad.
    pub goals_rad: JointArray<f64>,
    /// Measured joints, rad.
    pub measured_rad: JointArray<f64>,
    /// Trunk fused pitch, rad.
    pub fused_pitch_rad: f64,
    /// Trunk fused roll, rad.
    pub fused_roll_rad: f64,
    /// Base frame height above z = 0, m.
    pub base_height_m: f64,
    /// Head top height, m.
    pub head_height_m: f64,
    /// Planned right sole in the base frame.
    pub r_sole_target: Pose6,
    /// Planned right hand relative to its shoulder.
    pub r_hand_target: Pose6,
    /// Stabilizer pitch correction, rad.
    pub stabilizer_pitch_rad: f64,
    /// Stabilizer roll correction, rad.
    pub stabilizer_roll_rad: f64,
    /// Larger of the two legs' IK position errors, m.
    pub leg_ik_error_m: f64,
}

/// Runs one attempt. `trace`, if given, receives one row per control tick after the command.
pub fn run(
    model: &RobotModel,
    params: &MotionParams,
    opts: &ScenarioOptions,
    mut trace: Option<&mut Vec<TraceRow>>,
) -> Result<Outcome, SimError> {
    opts.validate()?;
    let mut world = SimWorld::new(model, &opts.world)?;
    let mut engine = Engine::new(model, *params);
    engine.set_fall_back_replans(opts.fall_back_replans);
    let stance = engine.stance_joints();
    world.set_pose(
        opts.fall
            .lying_pose(params.stance.trunk_height_m, opts.world.seed),
        &stance,
    );
    let steps_per_tick = (1.0 / (opts.control_rate_hz * opts.world.dt_s)).round() as usize;
    let period_ns = (1e9 / opts.control_rate_hz).round() as u64;
    let hold = ServoCommand::hold_all(&stance);
    let settle_ticks = (opts.settle_s * opts.control_rate_hz).round() as u64;
    for _ in 0..settle_ticks * steps_per_tick as u64 {
        world.step(&hold);
    }
    let start_ns = settle_ticks * period_ns;
    let input = |world: &SimWorld, t_ns: u64| {
        let imu = world.imu();
        Input {
            t_ns,
            joints_rad: world.joint_positions(),
            imu_orientation: imu.orientation,
            imu_angular_velocity_rad_s: imu.angular_velocity_rad_s,
        }
    };
    engine.tick(&input(&world, start_ns));
    let mut m = Measure::new(params, opts.fall_back_replans);
    if engine.command(Command::StandUp(Direction::Auto)).is_err() {
        return Ok(m.finish(Reason::Rejected, &world, engine.output(), 0.0));
    }
    let max_ticks = (MAX_ATTEMPT_S * opts.control_rate_hz).round() as u64;
    let mut pushes = opts.pushes.clone();
    pushes.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    let mut next_push = 0;
    for tick in 1..=max_ticks {
        let t_s = tick as f64 / opts.control_rate_hz;
        let out = *engine.tick(&input(&world, start_ns + tick * period_ns));
        while let Some(p) = pushes.get(next_push).filter(|p| p.at_s <= t_s) {
            world.push_base(Vector3::from(p.impulse_n_s));
            next_push += 1;
        }
        let commands = ServoCommand::from_engine(&out.goals_rad, out.stiffness);
        for _ in 0..steps_per_tick {
            world.step(&commands);
        }
        let sample = m.observe(&world, t_s, &out);
        if let Some(tr) = trace.as_deref_mut() {
            let targets = engine.plan().map(|p| p.sample(out.motion_time_s));
            tr.push(TraceRow {
                t_s,
                phase: out.phase_name,
                state: out.state,
                goals_rad: out.goals_rad,
                measured_rad: world.joint_positions(),
                fused_pitch_rad: sample.trunk.pitch_rad,
                fused_roll_rad: sample.trunk.roll_rad,
                base_height_m: sample.base_height_m,
                head_height_m: sample.head_height_m,
                r_sole_target: targets
                    .map_or_else(Pose6::default, |t| Pose6::from_isometry(&t.r_sole)),
                r_hand_target: targets
                    .map_or_else(Pose6::default, |t| Pose6::from_isometry(&t.r_hand)),
                stabilizer_pitch_rad: out.stabilizer.pitch.total,
                stabilizer_roll_rad: out.stabilizer.roll.total,
                leg_ik_error_m: out.ik.leg_position_error_m,
            });
        }
        let plan_end = engine.plan().map_or(0.0, |p| p.duration_s());
        if let Some(reason) = m.verdict(t_s, &out, plan_end, opts.early_termination) {
            return Ok(m.finish(reason, &world, &out, t_s));
        }
    }
    Ok(m.finish(Reason::Timeout, &world, engine.output(), MAX_ATTEMPT_S))
}

/// What one tick showed.
#[derive(Debug, Clone, Copy)]
struct Sample {
    trunk: FusedAngles,
    base_height_m: f64,
    head_height_m: f64,
}

/// Running measurement of an attempt.
#[derive(Debug)]
struct Measure {
    stance_height_m: f64,
    min_abs_pitch_rad: f64,
    max_head_m: f64,
    self_collision_ticks: u32,
    /// Bodies in a self-collision at some tick, one bit per body index.
    self_collision_mask: u32,
    /// Start of the current standing-still stretch (every success condition holds), s.
    still_since: Option<f64>,
    unreachable_since: Option<f64>,
    longest_unreachable_s: f64,
    max_leg_ik_error_m: f64,
    has_risen: bool,
    /// The engine's re-plan budget: falling back ends the attempt only once it is spent.
    fall_back_replans: u8,
}

impl Measure {
    fn new(params: &MotionParams, fall_back_replans: u8) -> Measure {
        Measure {
            stance_height_m: params.stance.trunk_height_m,
            min_abs_pitch_rad: f64::INFINITY,
            max_head_m: 0.0,
            self_collision_ticks: 0,
            self_collision_mask: 0,
            still_since: None,
            unreachable_since: None,
            longest_unreachable_s: 0.0,
            max_leg_ik_error_m: 0.0,
            has_risen: false,
            fall_back_replans,
        }
    }

    fn observe(&mut self, world: &SimWorld, t_s: f64, out: &crate::engine::Output) -> Sample {
        let base = world.base_pose();
        let trunk = FusedAngles::from_quaternion(&base.rotation);
        let head_height_m = world.frame_pose(FrameName::HeadTop).translation.z;
        let base_height_m = base.translation.z;
        let (_, omega) = world.base_velocity();
        let contacts = world.contacts();
        if contacts.self_collision {
            self.self_collision_ticks += 1;
            self.self_collision_mask |= contacts.self_collision_mask;
        }
        self.min_abs_pitch_rad = self.min_abs_pitch_rad.min(trunk.pitch_rad.abs());
        self.max_head_m = self.max_head_m.max(head_height_m);
        let upright = trunk.pitch_rad.abs() < UPRIGHT_RAD && trunk.roll_rad.abs() < UPRIGHT_RAD;
        if upright && base_height_m > 0.5 * self.stance_height_m {
            self.has_risen = true;
        }
        let standing = upright
            && base_height_m >= 0.8 * self.stance_height_m
            && contacts.soles_only()
            && omega.norm() < STILL_RAD_S
            && out.state == State::Standing;
        self.still_since = if standing {
            self.still_since.or(Some(t_s))
        } else {
            None
        };
        self.unreachable_since = if out.ik.unreachable {
            self.unreachable_since.or(Some(t_s))
        } else {
            None
        };
        if let Some(since) = self.unreachable_since {
            self.longest_unreachable_s = self.longest_unreachable_s.max(t_s - since);
        }
        // NaN (a failed solve) counts as the largest miss.
        self.max_leg_ik_error_m = if out.ik.leg_position_error_m.is_nan() {
            f64::INFINITY
        } else {
            self.max_leg_ik_error_m.max(out.ik.leg_position_error_m)
        };
        Sample {
            trunk,
            base_height_m,
            head_height_m,
        }
    }

    /// Whether the attempt is decided at `t_s`.
    fn verdict(
        &self,
        t_s: f64,
        out: &crate::engine::Output,
        plan_end_s: f64,
        early: bool,
    ) -> Option<Reason> {
        if self.still_since.is_some_and(|s| t_s - s >= STILL_CONFIRM_S) {
            return Some(Reason::Stood);
        }
        if !early {
            return None;
        }
        let lying = out.lying.is_some() && out.lying != Some(Direction::Auto);
        let replan_left = out.state == State::StandingUp && out.replans < self.fall_back_replans;
        if self.has_risen && lying && !replan_left {
            return Some(Reason::FellBack);
        }
        if self
            .unreachable_since
            .is_some_and(|s| t_s - s >= crate::engine::IK_UNREACHABLE_LIMIT_S)
        {
            return Some(Reason::IkUnreachable);
        }
        // Times after the end of the current plan (a side roll is followed by a second plan).
        let after_motion = out.motion_time_s > plan_end_s + 0.5 && out.state == State::Standing;
        if after_motion && self.max_head_m < 0.5 * self.stance_height_m {
            return Some(Reason::HeadTooLow);
        }
        if out.motion_time_s > plan_end_s + 2.0
            && out.state == State::Standing
            && self.still_since.is_none()
            && lying
        {
            return Some(Reason::NotUpright);
        }
        None
    }

    fn finish(
        &self,
        reason: Reason,
        world: &SimWorld,
        out: &crate::engine::Output,
        t_end_s: f64,
    ) -> Outcome {
        let sim_time_s = world.time_s();
        let self_collision_bodies = (0..world.body_count().min(32))
            .filter(|i| self.self_collision_mask & (1 << i) != 0)
            .filter_map(|i| world.body_name(i).map(str::to_owned))
            .collect();
        let success = reason == Reason::Stood;
        let time_to_stand_s = if success {
            self.still_since.unwrap_or(t_end_s).min(MAX_ATTEMPT_S)
        } else {
            MAX_ATTEMPT_S.min(t_end_s.max(MAX_ATTEMPT_S))
        };
        let min_abs_fused_pitch_deg = if self.min_abs_pitch_rad.is_finite() {
            self.min_abs_pitch_rad.to_degrees()
        } else {
            90.0
        };
        Outcome {
            success,
            time_to_stand_s,
            objectives: Objectives {
                s: if success { 0.0 } else { 100.0 },
                t: 10.0 * time_to_stand_s,
                p: min_abs_fused_pitch_deg,
                h: 100.0 - 100.0 * self.max_head_m,
            },
            reason,
            sim_time_s,
            motion: out.motion,
            self_collision_ticks: self.self_collision_ticks,
            self_collision_bodies,
            min_abs_fused_pitch_deg,
            max_head_height_m: self.max_head_m,
            max_leg_ik_error_m: self.max_leg_ik_error_m,
            longest_ik_unreachable_s: self.longest_unreachable_s,
            replans: out.replans,
            side_rolls: out.side_rolls,
        }
    }
}
