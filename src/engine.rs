//! The per-tick pipeline and state machine: measured joints + IMU in, 20 joint goals out.
//!
//! Pipeline while a motion runs: spline targets at t → stabilizer (stabilized phases only) →
//! leg and arm IK → head goals → limits → servo speed limit. States: holding, standing up (which motion, which
//! phase), standing, sitting down, limp. Commands are checked against the current state when
//! given ([`Engine::command`]) and take effect at the next tick, which plans the motion from the
//! robot's *measured* pose. The engine picks front/back/side from the IMU for `StandUp(Auto)`;
//! a side roll goes on with the motion for the way the robot lies after it, and a front or back
//! stand-up that finds the robot lying again in its squat or rise starts over at once
//! ([`Engine::set_fall_back_replans`]).
//!
//! Frames and units: joint angles in rad (URDF convention); the IMU orientation is the IMU frame
//! in the world (z up); angular velocity in rad/s in the IMU frame; time in ns of any monotonic
//! clock.
//!
//! RT contract: [`Engine::tick`] and [`Engine::command`] are pure (no IO, no clock), allocate
//! nothing, take no locks and never panic. Goals are always finite and within joint limits, and
//! in a running motion move at most at their servos' no-load speed; a non-finite input freezes
//! the goals and is reported in [`Output::input_fault`].

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use crate::joints::{JointArray, Limb, Role};
use crate::kinematics::{IkSolution, Kinematics, gather, scatter};
use crate::model::{JointLimits, RobotModel};
use crate::motion::{Motion, MotionParams, MotionPlan, StartPose, Targets};
use crate::orientation::FusedAngles;
use crate::spline::SplineError;
use crate::stabilizer::{Stabilizer, StabilizerTerms};

/// Fused pitch or roll beyond which the robot counts as lying, rad (45°, as bitbots' HCM).
pub const LYING_THRESHOLD_RAD: f64 = core::f64::consts::FRAC_PI_4;
/// A leg is out of reach when its IK misses the target by more than this fraction of the leg's
/// length (the sole's distance from the base frame at the zero pose; Wolfgang 0.43 m → 0.11 m).
/// The IK then executes its closest solution, within limits, which is what bitbots' approximate
/// solver did too: its own real-robot back motion (rc21 values) asks for feet up to 121 mm out
/// of reach for 0.7 s and 33 mm during the balanced squat, and it stands up in the simulator. A
/// miss of a quarter leg means the plan is not this robot's (wrong robot file, wrong motions).
pub const LEG_OUT_OF_REACH_FRACTION: f64 = 0.25;
/// How long a leg may stay out of reach in a running motion before the attempt is broken, s:
/// the simulator then ends the attempt, the daemon's watchdog raises a fault (its default). One
/// limit for both, so that a motion that passes in simulation does not trip the daemon.
pub const IK_UNREACHABLE_LIMIT_S: f64 = 1.0;
/// Rolls a side stand-up may add when the robot still lies on a side after a roll.
pub const EXTRA_SIDE_ROLLS: u8 = 2;
/// Default number of times a stand-up starts its motion again when the robot lies once more
/// in a stabilized phase (the squat or the rise: the push did not carry the trunk over the
/// feet). See [`Engine::set_fall_back_replans`].
pub const FALL_BACK_REPLANS: u8 = 1;
/// Most re-plans a configuration may ask for (the simulator's `--replans`, eval's `replans`,
/// the daemon's `fall_back_replans`): each costs a whole motion, and three fill a 10 s attempt.
pub const MAX_FALL_BACK_REPLANS: u8 = 3;

/// Measurements for one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input {
    /// Monotonic time, ns.
    pub t_ns: u64,
    /// Measured joint angles, rad.
    pub joints_rad: JointArray<f64>,
    /// IMU frame orientation in the world.
    pub imu_orientation: UnitQuaternion<f64>,
    /// IMU angular velocity in the IMU frame, rad/s.
    pub imu_angular_velocity_rad_s: Vector3<f64>,
}

/// Which way to stand up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Direction {
    /// Pick from the IMU.
    Auto = 0,
    /// Lying on the belly.
    Front,
    /// Lying on the back.
    Back,
    /// Lying on the left side.
    Left,
    /// Lying on the right side.
    Right,
}

/// A request to the engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Stand up from the ground.
    StandUp(Direction),
    /// Sit down into the squat.
    SitDown,
    /// Rise from the squat into the standing pose.
    Rise,
    /// Move straight into the standing pose.
    Walkready,
    /// Hold the current goals.
    Hold,
    /// Torque off: follow the measured joints.
    Limp,
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// A motion is running; hold, limp or sit down first.
    Busy,
    /// `StandUp(Auto)` while the IMU says the robot is not lying.
    NotLying,
    /// No valid measurement has arrived yet.
    NoMeasurement,
}

impl core::fmt::Display for Rejection {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "Rejection::{self:?}")
    }
}

/// The engine's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    /// Holding fixed goals with full stiffness.
    Holding = 0,
    /// Running a stand-up, rise or walkready motion.
    StandingUp,
    /// The last stand-up motion has finished: holding the standing pose.
    Standing,
    /// Running the sit-down motion.
    SittingDown,
    /// Torque off.
    Limp,
}

/// How stiff the servos should be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Stiffness {
    /// Torque off.
    Off = 0,
    /// Full position control.
    Full,
}

/// How well the IK met this tick's targets.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IkReport {
    /// Larger of the two legs' position errors, m.
    pub leg_position_error_m: f64,
    /// Larger of the two legs' orientation errors, rad.
    pub leg_orientation_error_rad: f64,
    /// Larger of the two arms' position errors, m (arms are best effort: not a fault).
    pub arm_position_error_m: f64,
    /// Whether a leg missed its target by more than [`LEG_OUT_OF_REACH_FRACTION`] of its length
    /// (or the solve was not finite).
    pub unreachable: bool,
}

/// A fault the engine itself detected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EngineFault {
    /// A motion could not be planned from the measured pose.
    Plan(SplineError),
}

/// Everything one tick produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// Joint goals, rad, finite and within limits.
    pub goals_rad: JointArray<f64>,
    /// Servo stiffness to apply with the goals.
    pub stiffness: Stiffness,
    /// Engine state.
    pub state: State,
    /// The running (or last) motion.
    pub motion: Option<Motion>,
    /// Index of the current phase within the motion.
    pub phase: usize,
    /// Name of the current phase (empty when no motion runs).
    pub phase_name: &'static str,
    /// Motion progress, 0–1.
    pub progress: f64,
    /// Time since the motion started, s.
    pub motion_time_s: f64,
    /// Measured trunk orientation in fused angles.
    pub trunk: FusedAngles,
    /// What the IMU says the robot is lying on, if anything.
    pub lying: Option<Direction>,
    /// Stabilizer terms of this tick.
    pub stabilizer: StabilizerTerms,
    /// IK quality of this tick.
    pub ik: IkReport,
    /// How far the goal furthest behind its target lags, rad: goals move at most at their
    /// servos' no-load speed, so a phase too short for the servos (or an IK branch change)
    /// shows here rather than as a jump. 0 when every goal is on its target.
    pub speed_lag_rad: f64,
    /// The joint of [`Output::speed_lag_rad`] (`None` without lag).
    pub speed_lag_joint: Option<Role>,
    /// Whether this tick's input had a non-finite value (goals were frozen).
    pub input_fault: bool,
    /// A fault raised by the engine this tick.
    pub fault: Option<EngineFault>,
    /// Times the current (or last) stand-up started its motion again after the robot fell
    /// back in a stabilized phase ([`Engine::set_fall_back_replans`]).
    pub replans: u8,
    /// Rolls the current (or last) stand-up made: 0 from the front or back, 1 for a side fall
    /// that the first roll took off its side, up to 1 + [`EXTRA_SIDE_ROLLS`].
    pub side_rolls: u8,
}

/// The stand-up engine of one robot.
#[derive(Debug, Clone)]
pub struct Engine {
    kinematics: Kinematics,
    /// Goals stay within these: [`RobotModel::motion_limits`] (mirror-image ranges).
    limits: JointArray<JointLimits>,
    /// Each joint's servo no-load speed, rad/s: no goal moves faster.
    no_load_speed_rad_s: JointArray<f64>,
    /// Leg IK miss beyond which a leg is out of reach, m ([`LEG_OUT_OF_REACH_FRACTION`]).
    leg_out_of_reach_m: f64,
    params: MotionParams,
    stabilizer: Stabilizer,
    plan: Option<MotionPlan>,
    plan_start_ns: u64,
    pending: Option<Command>,
    last_t_ns: Option<u64>,
    last_trunk: Option<FusedAngles>,
    /// The IK's solution of the last tick before the speed limit, rad: the next tick's IK
    /// starts from it (starting from the speed-limited goals fed the limit back into the IK,
    /// and the goals of a joint held back by it reversed from tick to tick).
    ik_seed_rad: JointArray<f64>,
    /// Wall time per plan time (≥ 1: a retry runs its motion slower).
    time_scale: f64,
    /// The time scale of the running plan (fixed when it started).
    plan_time_scale: f64,
    /// Rolls the running side stand-up may still add ([`EXTRA_SIDE_ROLLS`]).
    side_rolls_left: u8,
    /// Re-plans a stand-up may make after falling back ([`FALL_BACK_REPLANS`]).
    fall_back_replans: u8,
    out: Output,
}

/// Which way the robot lies, from its trunk's fused angles (pitch first, as bitbots' HCM).
pub fn lying_direction(trunk: &FusedAngles) -> Option<Direction> {
    if trunk.pitch_rad > LYING_THRESHOLD_RAD {
        Some(Direction::Front)
    } else if trunk.pitch_rad < -LYING_THRESHOLD_RAD {
        Some(Direction::Back)
    } else if trunk.roll_rad > LYING_THRESHOLD_RAD {
        Some(Direction::Right)
    } else if trunk.roll_rad < -LYING_THRESHOLD_RAD {
        Some(Direction::Left)
    } else {
        None
    }
}

fn finite_input(input: &Input) -> bool {
    input.joints_rad.0.iter().all(|v| v.is_finite())
        && input.imu_orientation.coords.iter().all(|v| v.is_finite())
        && input
            .imu_angular_velocity_rad_s
            .iter()
            .all(|v| v.is_finite())
}

impl Engine {
    /// An engine for `model` with motion parameters `params`, holding (no goals yet: the first
    /// tick holds the measured pose).
    pub fn new(model: &RobotModel, params: MotionParams) -> Engine {
        let zero = JointArray::splat(0.0);
        Engine {
            kinematics: model.kinematics,
            limits: model.motion_limits,
            no_load_speed_rad_s: JointArray(model.servos.0.map(|s| s.no_load_speed_rad_s)),
            leg_out_of_reach_m: LEG_OUT_OF_REACH_FRACTION
                * model
                    .kinematics
                    .right_leg
                    .forward(&[0.0; 6])
                    .translation
                    .vector
                    .norm(),
            params,
            stabilizer: Stabilizer::new(&params.stabilizer),
            plan: None,
            plan_start_ns: 0,
            pending: None,
            last_t_ns: None,
            last_trunk: None,
            ik_seed_rad: model.clamp(&zero),
            time_scale: 1.0,
            plan_time_scale: 1.0,
            side_rolls_left: EXTRA_SIDE_ROLLS,
            fall_back_replans: FALL_BACK_REPLANS,
            out: Output {
                goals_rad: model.clamp(&zero),
                stiffness: Stiffness::Full,
                state: State::Holding,
                motion: None,
                phase: 0,
                phase_name: "",
                progress: 0.0,
                motion_time_s: 0.0,
                trunk: FusedAngles::from_quaternion(&UnitQuaternion::identity()),
                lying: None,
                stabilizer: StabilizerTerms::default(),
                ik: IkReport::default(),
                speed_lag_rad: 0.0,
                speed_lag_joint: None,
                input_fault: false,
                fault: None,
                replans: 0,
                side_rolls: 0,
            },
        }
    }

    /// Joint angles of the standing pose (the end of walkready), with every knee bent the
    /// natural way: a sensible initial pose for simulations and tests. Setup helper, not RT.
    pub fn stance_joints(&self) -> JointArray<f64> {
        let zero = self.clamp(&JointArray::splat(0.0));
        let start = StartPose::from_joints(&self.kinematics, &zero);
        let Ok(plan) = Motion::Walkready.plan(&start, &self.params) else {
            return zero;
        };
        let targets = plan.sample(plan.duration_s());
        let k = &self.kinematics;
        let mut q = zero;
        let legs = [
            (
                Limb::LeftLeg,
                k.left_leg.solve(&(targets.r_sole * targets.l_sole_in_r)),
            ),
            (Limb::RightLeg, k.right_leg.solve(&targets.r_sole)),
        ];
        for (limb, sol) in legs {
            scatter(limb, &sol.q_rad, &mut q);
        }
        let arms = [
            (
                Limb::LeftArm,
                k.left_arm.solve(&k.left_arm.from_shoulder(&targets.l_hand)),
            ),
            (
                Limb::RightArm,
                k.right_arm
                    .solve(&k.right_arm.from_shoulder(&targets.r_hand)),
            ),
        ];
        for (limb, sol) in arms {
            scatter(limb, &sol.q_rad, &mut q);
        }
        scatter(Limb::Head, &targets.head_rad, &mut q);
        self.clamp(&q)
    }

    /// The output of the last tick.
    pub fn output(&self) -> &Output {
        &self.out
    }

    /// The current motion plan, if a motion runs or has run.
    pub fn plan(&self) -> Option<&MotionPlan> {
        self.plan.as_ref()
    }

    /// The last tick's joint targets before the servo-speed limit, rad: the IK's solution of
    /// the plan, within the joint limits (the goals are these, each moved at most at its
    /// servo's no-load speed; outside motions they are the goals). How fast these move is how
    /// fast the plan asks the servos to move.
    pub fn planned_joints_rad(&self) -> &JointArray<f64> {
        &self.ik_seed_rad
    }

    /// Replaces the motion parameters (takes effect with the next planned motion).
    pub fn set_params(&mut self, params: MotionParams) {
        self.params = params;
        self.stabilizer = Stabilizer::new(&params.stabilizer);
    }

    /// Slows the motions planned from now on: every phase takes `scale` times its planned
    /// duration (clamped to [1, 4]; NaN counts as 1). Retries use this, as Rhoban and B-Human do.
    pub fn set_time_scale(&mut self, scale: f64) {
        self.time_scale = if scale.is_nan() {
            1.0
        } else {
            scale.clamp(1.0, 4.0)
        };
    }

    /// How often a stand-up may start its motion again when the robot lies once more in one of
    /// its stabilized phases (default [`FALL_BACK_REPLANS`]; 0: never, the attempt goes on to
    /// its end, as the paper's single attempts and the optimizer's). The new motion is the one
    /// for the way the robot lies then, planned from the measured pose at once: faster than the
    /// daemon's retry after an attempt has failed.
    pub fn set_fall_back_replans(&mut self, replans: u8) {
        self.fall_back_replans = replans;
    }

    /// Requests `cmd`; it takes effect at the next tick. Safety commands (hold, limp, sit down)
    /// are always accepted.
    pub fn command(&mut self, cmd: Command) -> Result<(), Rejection> {
        let moving = matches!(self.out.state, State::StandingUp | State::SittingDown);
        match cmd {
            Command::Hold | Command::Limp | Command::SitDown => {}
            Command::StandUp(dir) => {
                if moving {
                    return Err(Rejection::Busy);
                }
                if self.last_trunk.is_none() {
                    return Err(Rejection::NoMeasurement);
                }
                if dir == Direction::Auto && self.out.lying.is_none() {
                    return Err(Rejection::NotLying);
                }
            }
            Command::Rise | Command::Walkready => {
                if moving {
                    return Err(Rejection::Busy);
                }
                if self.last_trunk.is_none() {
                    return Err(Rejection::NoMeasurement);
                }
            }
        }
        if matches!(cmd, Command::StandUp(_)) {
            self.side_rolls_left = EXTRA_SIDE_ROLLS;
            self.out.replans = 0;
            self.out.side_rolls = 0;
        }
        self.pending = Some(cmd);
        Ok(())
    }

    /// One control tick.
    pub fn tick(&mut self, input: &Input) -> &Output {
        self.out.fault = None;
        self.out.stabilizer = StabilizerTerms::default();
        if !finite_input(input) {
            self.out.input_fault = true;
            return &self.out;
        }
        self.out.input_fault = false;
        let dt_s = self
            .last_t_ns
            .map_or(0.0, |t| input.t_ns.saturating_sub(t) as f64 * 1e-9);
        self.last_t_ns = Some(input.t_ns);
        let trunk_in_world = input.imu_orientation * self.kinematics.imu_in_base.rotation.inverse();
        let trunk = FusedAngles::from_quaternion(&trunk_in_world);
        let first = self.last_trunk.is_none();
        self.last_trunk = Some(trunk);
        self.out.trunk = trunk;
        self.out.lying = lying_direction(&trunk);
        if first {
            self.out.goals_rad = self.clamp(&input.joints_rad);
            self.ik_seed_rad = self.out.goals_rad;
        }
        if let Some(cmd) = self.pending.take() {
            self.apply(cmd, input);
        }
        match self.out.state {
            State::StandingUp | State::SittingDown | State::Standing => {
                self.follow_plan(input, &trunk_in_world, dt_s)
            }
            State::Limp => self.out.goals_rad = self.clamp(&input.joints_rad),
            State::Holding => {}
        }
        &self.out
    }

    fn apply(&mut self, cmd: Command, input: &Input) {
        let motion = match cmd {
            Command::Hold => {
                self.enter(State::Holding, None);
                return;
            }
            Command::Limp => {
                self.enter(State::Limp, None);
                self.out.stiffness = Stiffness::Off;
                return;
            }
            Command::SitDown => Motion::Descend,
            Command::Rise => Motion::Rise,
            Command::Walkready => Motion::Walkready,
            Command::StandUp(dir) => match (dir, self.out.lying) {
                (Direction::Front, _) | (Direction::Auto, Some(Direction::Front)) => Motion::Front,
                (Direction::Back, _) | (Direction::Auto, Some(Direction::Back)) => Motion::Back,
                (Direction::Left, _) | (Direction::Auto, Some(Direction::Left)) => Motion::SideLeft,
                (Direction::Right, _) | (Direction::Auto, Some(Direction::Right)) => {
                    Motion::SideRight
                }
                (Direction::Auto, Some(Direction::Auto) | None) => {
                    self.enter(State::Holding, None);
                    return;
                }
            },
        };
        match motion.plan(
            &StartPose::from_joints(&self.kinematics, &input.joints_rad),
            &self.params,
        ) {
            Ok(plan) => {
                self.plan = Some(plan);
                self.out.goals_rad = self.clamp(&input.joints_rad);
                self.ik_seed_rad = self.out.goals_rad;
                self.plan_start_ns = input.t_ns;
                self.plan_time_scale = self.time_scale;
                if matches!(motion, Motion::SideLeft | Motion::SideRight) {
                    self.out.side_rolls = self.out.side_rolls.saturating_add(1);
                }
                let state = if motion == Motion::Descend {
                    State::SittingDown
                } else {
                    State::StandingUp
                };
                self.enter(state, Some(motion));
            }
            Err(e) => {
                self.out.fault = Some(EngineFault::Plan(e));
                self.enter(State::Holding, None);
            }
        }
    }

    fn enter(&mut self, state: State, motion: Option<Motion>) {
        self.out.state = state;
        self.out.stiffness = Stiffness::Full;
        if motion.is_some() || state == State::Limp {
            self.out.motion = motion;
            self.out.progress = 0.0;
            self.out.motion_time_s = 0.0;
            self.out.phase = 0;
            self.out.phase_name = "";
        }
    }

    fn follow_plan(&mut self, input: &Input, trunk_in_world: &UnitQuaternion<f64>, dt_s: f64) {
        let Some(plan) = self.plan.as_ref() else {
            return;
        };
        let duration = plan.duration_s();
        let t = input.t_ns.saturating_sub(self.plan_start_ns) as f64 * 1e-9 / self.plan_time_scale;
        let targets = plan.sample(t);
        if let Some(lying) = self.fell_back_in_stand_up(&targets) {
            self.out.replans += 1;
            self.apply(Command::StandUp(lying), input);
            return;
        }
        self.out.phase = targets.phase;
        self.out.phase_name = plan.phases().get(targets.phase).map_or("", |p| p.name);
        self.out.motion_time_s = t;
        self.out.progress = if duration > 0.0 {
            (t / duration).min(1.0)
        } else {
            1.0
        };
        let r_sole = if targets.stabilized {
            let trunk_rate =
                self.kinematics.imu_in_base.rotation * input.imu_angular_velocity_rad_s;
            let (corrected, terms) =
                self.stabilizer
                    .correct(&targets.r_sole, trunk_in_world, &trunk_rate);
            self.out.stabilizer = terms;
            corrected
        } else {
            targets.r_sole
        };
        // Equivalent IK solutions are resolved towards the IK's last solution, so that the
        // goals stay continuous (a motion starts from the measured pose with the measured
        // branch); the targets moved by one tick since, usually one Newton step away.
        let (mut goals, ik) = self.solve_targets(&r_sole, &targets, &self.ik_seed_rad);
        self.ik_seed_rad = goals;
        // Every goal follows its target at most at its servo's no-load speed: where the IK
        // crosses a singularity it turns the joint, it does not make it jump.
        self.out.speed_lag_rad = 0.0;
        self.out.speed_lag_joint = None;
        for r in Role::ALL {
            let step = self.no_load_speed_rad_s[r] * dt_s;
            let from = self.out.goals_rad[r];
            let target = goals[r];
            goals[r] = target.min(from + step).max(from - step);
            let lag = (target - goals[r]).abs();
            if lag > self.out.speed_lag_rad {
                self.out.speed_lag_rad = lag;
                self.out.speed_lag_joint = Some(r);
            }
        }
        self.out.goals_rad = goals;
        self.out.ik = ik;
        if t >= duration && self.out.state != State::Standing {
            match self.out.motion {
                Some(Motion::SideLeft | Motion::SideRight) => self.after_roll(input),
                _ if self.out.state == State::SittingDown => self.out.state = State::Holding,
                _ => self.out.state = State::Standing,
            }
        }
    }

    /// How the robot lies if a front or back stand-up with re-plans left finds it lying again
    /// in a stabilized phase (the squat or the rise, where the trunk should be over the feet).
    fn fell_back_in_stand_up(&self, targets: &Targets) -> Option<Direction> {
        let replan = targets.stabilized
            && self.out.state == State::StandingUp
            && matches!(self.out.motion, Some(Motion::Front | Motion::Back))
            && self.out.replans < self.fall_back_replans;
        self.out.lying.filter(|_| replan)
    }

    /// A side motion is only the roll: the stand-up goes on with the motion for the way the
    /// robot lies now, planned from the measured joints at the same time scale: front or back,
    /// another roll while it still lies on a side (at most [`EXTRA_SIDE_ROLLS`] more), then the
    /// back motion.
    fn after_roll(&mut self, input: &Input) {
        let next = match self.out.lying {
            Some(Direction::Front) => Direction::Front,
            Some(side @ (Direction::Left | Direction::Right)) if self.side_rolls_left > 0 => {
                self.side_rolls_left -= 1;
                side
            }
            _ => Direction::Back,
        };
        self.apply(Command::StandUp(next), input);
    }

    /// Joint goals for `targets` with the right sole at `r_sole` (base frame); among equivalent
    /// IK solutions those nearest `reference` are taken.
    fn solve_targets(
        &self,
        r_sole: &Isometry3<f64>,
        targets: &Targets,
        reference: &JointArray<f64>,
    ) -> (JointArray<f64>, IkReport) {
        let k = &self.kinematics;
        let ll = k.left_leg.solve_near(
            &(r_sole * targets.l_sole_in_r),
            &gather(Limb::LeftLeg, reference),
        );
        let rl = k
            .right_leg
            .solve_near(r_sole, &gather(Limb::RightLeg, reference));
        let la = k.left_arm.solve_near(
            &k.left_arm.from_shoulder(&targets.l_hand),
            &gather(Limb::LeftArm, reference),
        );
        let ra = k.right_arm.solve_near(
            &k.right_arm.from_shoulder(&targets.r_hand),
            &gather(Limb::RightArm, reference),
        );
        let mut goals = *reference;
        scatter(Limb::LeftLeg, &ll.q_rad, &mut goals);
        scatter(Limb::RightLeg, &rl.q_rad, &mut goals);
        scatter(Limb::LeftArm, &la.q_rad, &mut goals);
        scatter(Limb::RightArm, &ra.q_rad, &mut goals);
        scatter(Limb::Head, &targets.head_rad, &mut goals);
        let report = ik_report(&ll, &rl, &la, &ra, self.leg_out_of_reach_m);
        (self.clamp(&goals), report)
    }

    fn clamp(&self, q: &JointArray<f64>) -> JointArray<f64> {
        let mut out = *q;
        for r in Role::ALL {
            out[r] = self.limits[r].clamp(q[r]);
        }
        out
    }
}

fn ik_report(
    ll: &IkSolution<6>,
    rl: &IkSolution<6>,
    la: &IkSolution<3>,
    ra: &IkSolution<3>,
    leg_out_of_reach_m: f64,
) -> IkReport {
    let leg_position_error_m = ll.position_error_m.max(rl.position_error_m);
    let arm_position_error_m = la.position_error_m.max(ra.position_error_m);
    IkReport {
        leg_position_error_m,
        leg_orientation_error_rad: ll.orientation_error_rad.max(rl.orientation_error_rad),
        arm_position_error_m,
        // NaN counts as unreachable.
        unreachable: leg_position_error_m.is_nan() || leg_position_error_m > leg_out_of_reach_m,
    }
}
