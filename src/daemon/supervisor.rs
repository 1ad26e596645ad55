//! The daemon's state machine around the [`Engine`]: lying and standing detection, automatic
//! stand-up, retries (slower each time), giving up, fault reactions, commands and shutdown.
//!
//! - Lying: the engine's fused-angle test (pitch beyond ±45° → front/back, roll beyond ±45° →
//!   side) held for [`Behaviour::lying_confirm_s`]. With `auto_stand_up` on and no fault latched
//!   that starts a stand-up.
//! - An attempt succeeds when the motion has ended and the trunk is upright (|fused pitch|,
//!   |fused roll| < 20°) and calm (|ω| < 0.3 rad/s) for [`Behaviour::standing_confirm_s`]; the
//!   time to stand runs from the first attempt's start to the first upright-and-calm tick. It
//!   fails when the trunk, after having risen, lies again (fell), when it is not upright
//!   [`NOT_UPRIGHT_AFTER_S`] after the motion ended, or after [`Behaviour::attempt_timeout_s`].
//!   A failed attempt holds with low stiffness for [`Behaviour::retry_pause_s`], then retries
//!   up to [`Behaviour::max_retries`] times, each with its motion `1 + k·retry_slowdown` times
//!   slower; then it gives up: limp, fault [`fault::GAVE_UP`] latched.
//! - Faults (from the [`Watchdog`]) are latched and reacted to in the same tick: an upright
//!   robot sits down (the descend motion), anything else holds with low stiffness. While a fault
//!   is latched, stand-up and rise are rejected; `clear-fault` clears the latch.
//! - Sensor values that are NaN are replaced by the last good ones before the engine sees them,
//!   so that a reaction can still be planned; goals are checked finite and clamped to the joint
//!   limits as the very last step, so that nothing else can reach a bus.
//!
//! Units: SI, angles in rad, time in ns on the daemon clock.
//!
//! RT contract: [`Supervisor::tick`] and [`Supervisor::command`] allocate nothing, take no
//! locks, never panic.

use crate::daemon::watchdog::{TickFacts, Watchdog, WatchdogLimits};
use crate::engine::{self, Command, Direction, Engine, Input, Rejection, State, Stiffness};
use crate::io::{JointGoals, RobotState};
use crate::ipc::{AttemptResult, CommandKind, DaemonState, ReplyCode, WireDirection, fault};
use crate::joints::{JointArray, Role};
use crate::model::{JointLimits, RobotModel};
use crate::motion::{Motion, MotionParams};

/// Largest |fused pitch| and |fused roll| of an upright trunk, rad (20°).
pub const UPRIGHT_RAD: f64 = 20.0 * core::f64::consts::PI / 180.0;
/// Angular velocity below which an upright trunk counts as calm, rad/s.
pub const CALM_RAD_S: f64 = 0.3;
/// Time after the motion's end by which the trunk must be upright, s.
pub const NOT_UPRIGHT_AFTER_S: f64 = 2.0;
/// Time a shutdown holds with low stiffness before torque goes off, s.
pub const SHUTDOWN_HOLD_S: f64 = 0.5;

/// Behaviour settings (`[behaviour]` in the daemon configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Behaviour {
    /// Stand up by itself after a fall (default on).
    pub auto_stand_up: bool,
    /// Retries after a failed attempt (default 2).
    pub max_retries: u32,
    /// Each retry is `1 + k·retry_slowdown` times slower (default 0.25).
    pub retry_slowdown: f64,
    /// Low-stiffness pause between attempts, s (default 1.0).
    pub retry_pause_s: f64,
    /// Time the robot must lie before an automatic stand-up, s (default 1.0: a fall has
    /// settled by then).
    pub lying_confirm_s: f64,
    /// Time the robot must be upright and calm to count as standing, s (default 0.5).
    pub standing_confirm_s: f64,
    /// Longest attempt, s (default 15; RoboCup removes a robot after 20 s).
    pub attempt_timeout_s: f64,
    /// Stiffness scale of the low-stiffness hold, in [0, 1] (default 0.3).
    pub safe_hold_stiffness: f64,
    /// Longest safe shutdown (sit down, then limp), s (default 6).
    pub shutdown_timeout_s: f64,
    /// Fresh plans of a stand-up from the measured pose when the robot lies again in its squat
    /// or rise, within the same attempt (default [`engine::FALL_BACK_REPLANS`]; 0: the attempt
    /// runs to its end, then the retries above apply).
    pub fall_back_replans: u8,
}

impl Default for Behaviour {
    fn default() -> Self {
        Behaviour {
            auto_stand_up: true,
            max_retries: 2,
            retry_slowdown: 0.25,
            retry_pause_s: 1.0,
            lying_confirm_s: 1.0,
            standing_confirm_s: 0.5,
            attempt_timeout_s: 15.0,
            safe_hold_stiffness: 0.3,
            shutdown_timeout_s: 6.0,
            fall_back_replans: engine::FALL_BACK_REPLANS,
        }
    }
}

/// A stand-up sequence in progress (first attempt and retries).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sequence {
    /// What was asked for (retries repeat it).
    command: Command,
    /// Start of the first attempt, ns.
    started_ns: u64,
    /// Start of the current attempt, ns.
    attempt_started_ns: u64,
    /// Whether the trunk has been upright during this attempt.
    risen: bool,
    /// Start of the current upright-and-calm stretch, ns.
    upright_since_ns: Option<u64>,
    /// When the current attempt's motion ended, ns.
    motion_ended_ns: Option<u64>,
    /// Retry pause: the next attempt starts at this time, ns.
    retry_at_ns: Option<u64>,
}

/// Progress of a requested shutdown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shutdown {
    /// Running normally.
    No,
    /// Finishing safely since this time, ns.
    Since(u64),
    /// Torque is off: the loop may exit.
    Done,
}

/// The daemon's state machine. See the module docs.
#[derive(Debug, Clone)]
pub struct Supervisor {
    engine: Engine,
    behaviour: Behaviour,
    watchdog: Watchdog,
    limits: JointArray<JointLimits>,
    state: DaemonState,
    faults: u32,
    /// Last sensor values that were finite.
    last_good: RobotState,
    has_good: bool,
    goals: JointGoals,
    lying_since_ns: Option<u64>,
    sequence: Option<Sequence>,
    attempts: u32,
    last_result: AttemptResult,
    last_time_to_stand_s: f64,
    stand_ups: u32,
    /// State to enter when the running hold/sit-down ends (SafeHold after a fault).
    hold_until_ns: Option<u64>,
    shutdown: Shutdown,
    now_ns: u64,
    /// Whether the engine has seen a measurement (its trunk angles are real).
    engine_ticked: bool,
}

/// The engine's motion for a stand-up direction.
const fn engine_direction(d: WireDirection) -> Direction {
    match d {
        WireDirection::Auto => Direction::Auto,
        WireDirection::Front => Direction::Front,
        WireDirection::Back => Direction::Back,
        WireDirection::Left => Direction::Left,
        WireDirection::Right => Direction::Right,
    }
}

fn ns(s: f64) -> u64 {
    (s.max(0.0) * 1e9) as u64
}

impl Supervisor {
    /// A supervisor for `model` with motion parameters `params`.
    pub fn new(
        model: &RobotModel,
        params: MotionParams,
        behaviour: Behaviour,
        limits: WatchdogLimits,
    ) -> Supervisor {
        let mut engine = Engine::new(model, params);
        engine.set_fall_back_replans(behaviour.fall_back_replans);
        let stance = engine.stance_joints();
        Supervisor {
            engine,
            behaviour,
            watchdog: Watchdog::new(limits),
            limits: model.limits,
            state: DaemonState::Starting,
            faults: 0,
            last_good: RobotState::default(),
            has_good: false,
            goals: JointGoals {
                position_rad: stance,
                velocity_rad_s: JointArray::splat(0.0),
                stiffness: 0.0,
            },
            lying_since_ns: None,
            sequence: None,
            attempts: 0,
            last_result: AttemptResult::None,
            last_time_to_stand_s: 0.0,
            stand_ups: 0,
            hold_until_ns: None,
            shutdown: Shutdown::No,
            now_ns: 0,
            engine_ticked: false,
        }
    }

    /// The daemon state.
    pub fn state(&self) -> DaemonState {
        self.state
    }

    /// Latched fault bits.
    pub fn faults(&self) -> u32 {
        self.faults
    }

    /// The goals of the last tick (finite, within limits).
    pub fn goals(&self) -> &JointGoals {
        &self.goals
    }

    /// The engine's last output (motion, phase, trunk angles, stabilizer terms).
    pub fn engine_output(&self) -> &engine::Output {
        self.engine.output()
    }

    /// The watchdog (its limits and last findings).
    pub fn watchdog(&self) -> &Watchdog {
        &self.watchdog
    }

    /// Behaviour settings in force.
    pub fn behaviour(&self) -> &Behaviour {
        &self.behaviour
    }

    /// How the last attempt ended.
    pub fn last_result(&self) -> AttemptResult {
        self.last_result
    }

    /// Time to stand of the last successful stand-up, s (0 before the first).
    pub fn last_time_to_stand_s(&self) -> f64 {
        self.last_time_to_stand_s
    }

    /// Attempts of the current or last sequence.
    pub fn attempts(&self) -> u32 {
        self.attempts
    }

    /// Successful stand-ups since start.
    pub fn stand_ups(&self) -> u32 {
        self.stand_ups
    }

    /// Whether a shutdown has finished (torque off): the loop may exit.
    pub fn shutdown_done(&self) -> bool {
        self.shutdown == Shutdown::Done
    }

    /// Whether a shutdown has been requested.
    pub fn shutting_down(&self) -> bool {
        self.shutdown != Shutdown::No
    }

    /// Starts a safe shutdown: an upright robot sits down, then torque goes off; anything else
    /// holds with low stiffness for [`SHUTDOWN_HOLD_S`], then torque goes off.
    pub fn request_shutdown(&mut self) {
        if self.shutdown != Shutdown::No {
            return;
        }
        self.shutdown = Shutdown::Since(self.now_ns);
        self.abort_sequence();
        if self.upright_and_idle() {
            self.sit_down();
        } else if self.state != DaemonState::Limp {
            self.safe_hold(Some(self.now_ns + ns(SHUTDOWN_HOLD_S)));
        }
    }

    /// Torque off now (second signal, or the shutdown timed out).
    pub fn force_limp(&mut self) {
        self.abort_sequence();
        self.enter_limp();
        self.shutdown = Shutdown::Done;
    }

    /// Handles a command code from a client; it takes effect with the next tick.
    pub fn command(&mut self, kind: CommandKind, direction: WireDirection) -> ReplyCode {
        if self.shutdown != Shutdown::No {
            return ReplyCode::ShuttingDown;
        }
        let starts_motion = matches!(kind, CommandKind::StandUp | CommandKind::Rise);
        if starts_motion && self.faults != 0 {
            return ReplyCode::Faulted;
        }
        if starts_motion && self.state == DaemonState::Starting {
            return ReplyCode::NoMeasurement;
        }
        match kind {
            CommandKind::StandUp | CommandKind::Rise => {
                let cmd = if kind == CommandKind::Rise {
                    Command::Rise
                } else {
                    Command::StandUp(engine_direction(direction))
                };
                if self.sequence.is_some() || self.state == DaemonState::SittingDown {
                    return ReplyCode::Busy;
                }
                match self.engine.command(cmd) {
                    Ok(()) => {
                        self.begin_sequence(cmd);
                        ReplyCode::Accepted
                    }
                    Err(Rejection::Busy) => ReplyCode::Busy,
                    Err(Rejection::NotLying) => ReplyCode::NotLying,
                    Err(Rejection::NoMeasurement) => ReplyCode::NoMeasurement,
                }
            }
            CommandKind::SitDown => {
                self.abort_sequence();
                self.sit_down();
                ReplyCode::Accepted
            }
            CommandKind::Hold => {
                self.abort_sequence();
                let _ = self.engine.command(Command::Hold);
                self.hold_until_ns = None;
                self.state = DaemonState::Holding;
                ReplyCode::Accepted
            }
            CommandKind::Limp => {
                self.abort_sequence();
                self.enter_limp();
                ReplyCode::Accepted
            }
            CommandKind::ClearFault => {
                self.faults = 0;
                ReplyCode::Accepted
            }
            // The flight recorder belongs to the loop, not to the state machine.
            CommandKind::Dump => ReplyCode::Accepted,
        }
    }

    /// One control tick: sensor state in, goals out (see [`Supervisor::goals`]).
    pub fn tick(
        &mut self,
        now_ns: u64,
        sensors: &RobotState,
        overrun_streak: u32,
        io_failed: bool,
    ) -> &JointGoals {
        self.now_ns = now_ns;
        let moving = matches!(
            self.state,
            DaemonState::StandingUp | DaemonState::SittingDown
        );
        let facts = TickFacts {
            now_ns,
            overrun_streak,
            io_failed,
            moving,
            ik_unreachable: self.engine.output().ik.unreachable,
            goals_rad: &self.goals.position_rad,
            stiffness: self.goals.stiffness,
        };
        let found = self.watchdog.check(sensors, &facts);
        self.take_good(sensors);
        if !self.has_good {
            // Nothing measured yet: torque stays off.
            self.goals.stiffness = 0.0;
            return &self.goals;
        }
        if self.state == DaemonState::Starting {
            self.state = DaemonState::Holding;
        }
        let input = Input {
            t_ns: now_ns,
            joints_rad: self.last_good.joints_rad,
            imu_orientation: self.last_good.imu_orientation,
            imu_angular_velocity_rad_s: self.last_good.imu_angular_velocity_rad_s,
        };
        let new_faults = found & !self.faults;
        self.faults |= found;
        // React before the engine's tick, so that this tick's goals already are the reaction.
        if new_faults != 0 && self.shutdown == Shutdown::No {
            self.react_to_fault();
        }
        let out = *self.engine.tick(&input);
        self.engine_ticked = true;
        self.follow_engine(&out, now_ns);
        self.lying_since_ns = match out.lying {
            Some(_) => self.lying_since_ns.or(Some(now_ns)),
            None => None,
        };
        self.run_sequence(&out, now_ns);
        self.auto_stand_up(now_ns);
        self.run_shutdown(now_ns);
        self.write_goals(&out);
        &self.goals
    }

    fn take_good(&mut self, s: &RobotState) {
        if s.joints_t_ns == 0 || s.imu_t_ns == 0 {
            return;
        }
        let joints_ok = s.joints_rad.0.iter().all(|v| v.is_finite());
        let imu_ok = s.imu_orientation.coords.iter().all(|v| v.is_finite())
            && s.imu_angular_velocity_rad_s.iter().all(|v| v.is_finite());
        if !self.has_good {
            if !(joints_ok && imu_ok) {
                return;
            }
            self.has_good = true;
        }
        if joints_ok {
            self.last_good.joints_rad = s.joints_rad;
            self.last_good.joints_t_ns = s.joints_t_ns;
        }
        if imu_ok {
            self.last_good.imu_orientation = s.imu_orientation;
            self.last_good.imu_angular_velocity_rad_s = s.imu_angular_velocity_rad_s;
            self.last_good.imu_t_ns = s.imu_t_ns;
        }
    }

    /// Mirrors the engine's state changes (a motion ending) into the daemon state.
    fn follow_engine(&mut self, out: &engine::Output, now_ns: u64) {
        match (self.state, out.state) {
            (DaemonState::SittingDown, State::Holding) => {
                self.state = if self.faults != 0 {
                    DaemonState::SafeHold
                } else {
                    DaemonState::Holding
                };
            }
            (DaemonState::SafeHold, _) if self.hold_until_ns.is_some_and(|t| now_ns >= t) => {
                self.hold_until_ns = None;
                if self.shutdown != Shutdown::No {
                    self.enter_limp();
                }
            }
            _ => {}
        }
    }

    fn begin_sequence(&mut self, command: Command) {
        self.attempts = 1;
        self.engine.set_time_scale(1.0);
        self.sequence = Some(Sequence {
            command,
            started_ns: self.now_ns,
            attempt_started_ns: self.now_ns,
            risen: false,
            upright_since_ns: None,
            motion_ended_ns: None,
            retry_at_ns: None,
        });
        self.hold_until_ns = None;
        self.state = DaemonState::StandingUp;
    }

    fn abort_sequence(&mut self) {
        if self.sequence.take().is_some() {
            self.last_result = AttemptResult::Aborted;
        }
    }

    fn run_sequence(&mut self, out: &engine::Output, now_ns: u64) {
        let Some(mut seq) = self.sequence else {
            return;
        };
        if let Some(at) = seq.retry_at_ns {
            if now_ns >= at {
                self.retry(seq, now_ns);
            }
            return;
        }
        let upright =
            out.trunk.pitch_rad.abs() < UPRIGHT_RAD && out.trunk.roll_rad.abs() < UPRIGHT_RAD;
        let calm = self.last_good.imu_angular_velocity_rad_s.norm() < CALM_RAD_S;
        seq.risen |= upright;
        if out.state == State::Standing {
            seq.motion_ended_ns = seq.motion_ended_ns.or(Some(now_ns));
            seq.upright_since_ns = if upright && calm {
                seq.upright_since_ns.or(Some(now_ns))
            } else {
                None
            };
        }
        let attempt_s = (now_ns - seq.attempt_started_ns) as f64 * 1e-9;
        let failure = if seq.risen && out.lying.is_some() {
            Some(AttemptResult::Fell)
        } else if seq
            .motion_ended_ns
            .is_some_and(|t| now_ns - t >= ns(NOT_UPRIGHT_AFTER_S))
            && seq.upright_since_ns.is_none()
            || attempt_s > self.behaviour.attempt_timeout_s
        {
            Some(AttemptResult::NotUpright)
        } else {
            None
        };
        if let Some(since) = seq
            .upright_since_ns
            .filter(|&t| now_ns - t >= ns(self.behaviour.standing_confirm_s))
        {
            self.sequence = None;
            self.last_result = AttemptResult::Stood;
            self.last_time_to_stand_s = (since - seq.started_ns) as f64 * 1e-9;
            self.stand_ups += 1;
            self.state = DaemonState::Standing;
            return;
        }
        match failure {
            Some(result) if self.attempts <= self.behaviour.max_retries => {
                self.last_result = result;
                let _ = self.engine.command(Command::Hold);
                self.state = DaemonState::SafeHold;
                seq.retry_at_ns = Some(now_ns + ns(self.behaviour.retry_pause_s));
                self.sequence = Some(seq);
            }
            Some(_) => {
                self.sequence = None;
                self.last_result = AttemptResult::GaveUp;
                self.faults |= fault::GAVE_UP;
                self.enter_limp();
            }
            None => self.sequence = Some(seq),
        }
    }

    fn retry(&mut self, mut seq: Sequence, now_ns: u64) {
        let scale = 1.0 + f64::from(self.attempts) * self.behaviour.retry_slowdown;
        self.engine.set_time_scale(scale);
        // A retry of an automatic stand-up re-reads the direction from the IMU.
        let cmd = match seq.command {
            Command::StandUp(_) if self.engine.output().lying.is_some() => {
                Command::StandUp(Direction::Auto)
            }
            other => other,
        };
        if self.engine.command(cmd).is_err() {
            self.sequence = None;
            self.last_result = AttemptResult::GaveUp;
            self.faults |= fault::GAVE_UP;
            self.enter_limp();
            return;
        }
        self.attempts += 1;
        seq.attempt_started_ns = now_ns;
        seq.risen = false;
        seq.upright_since_ns = None;
        seq.motion_ended_ns = None;
        seq.retry_at_ns = None;
        self.sequence = Some(seq);
        self.state = DaemonState::StandingUp;
    }

    fn auto_stand_up(&mut self, now_ns: u64) {
        let idle = match self.state {
            DaemonState::Holding | DaemonState::Standing => true,
            DaemonState::SafeHold => self.hold_until_ns.is_none(),
            _ => false,
        };
        let lying_long = self
            .lying_since_ns
            .is_some_and(|t| now_ns - t >= ns(self.behaviour.lying_confirm_s));
        if self.behaviour.auto_stand_up
            && idle
            && lying_long
            && self.faults == 0
            && self.sequence.is_none()
            && self.shutdown == Shutdown::No
            && self
                .engine
                .command(Command::StandUp(Direction::Auto))
                .is_ok()
        {
            self.begin_sequence(Command::StandUp(Direction::Auto));
        }
    }

    fn run_shutdown(&mut self, now_ns: u64) {
        let Shutdown::Since(t) = self.shutdown else {
            return;
        };
        let timed_out = now_ns - t >= ns(self.behaviour.shutdown_timeout_s);
        let settled = matches!(self.state, DaemonState::Holding | DaemonState::SafeHold)
            && self.hold_until_ns.is_none();
        if timed_out || settled || self.state == DaemonState::Limp {
            self.enter_limp();
            self.shutdown = Shutdown::Done;
        }
    }

    fn react_to_fault(&mut self) {
        self.abort_sequence();
        match self.state {
            _ if self.upright_and_idle() => self.sit_down(),
            DaemonState::Limp | DaemonState::SittingDown => {}
            _ => self.safe_hold(None),
        }
    }

    /// Whether the robot stands upright and no motion runs (so it can sit down safely).
    fn upright_and_idle(&self) -> bool {
        let trunk = self.engine.output().trunk;
        matches!(self.state, DaemonState::Standing | DaemonState::Holding)
            && self.engine_ticked
            && trunk.pitch_rad.abs() < UPRIGHT_RAD
            && trunk.roll_rad.abs() < UPRIGHT_RAD
    }

    fn sit_down(&mut self) {
        if self.engine.command(Command::SitDown).is_ok() {
            self.state = DaemonState::SittingDown;
        }
    }

    fn safe_hold(&mut self, until_ns: Option<u64>) {
        let _ = self.engine.command(Command::Hold);
        self.hold_until_ns = until_ns;
        self.state = DaemonState::SafeHold;
    }

    fn enter_limp(&mut self) {
        let _ = self.engine.command(Command::Limp);
        self.hold_until_ns = None;
        self.state = DaemonState::Limp;
    }

    /// The goals for this tick: the engine's, made finite and clamped to the joint limits.
    fn write_goals(&mut self, out: &engine::Output) {
        let stiffness = match self.state {
            DaemonState::Limp | DaemonState::Starting => 0.0,
            DaemonState::SafeHold => self.behaviour.safe_hold_stiffness,
            _ => match out.stiffness {
                Stiffness::Off => 0.0,
                Stiffness::Full => 1.0,
            },
        };
        let previous = self.goals.position_rad;
        for r in Role::ALL {
            let goal = if out.goals_rad[r].is_finite() {
                out.goals_rad[r]
            } else {
                previous[r]
            };
            self.goals.position_rad[r] = self.limits[r].clamp(goal);
            self.goals.velocity_rad_s[r] = 0.0;
        }
        self.goals.stiffness = stiffness;
    }

    /// The lying direction now, as a wire code.
    pub fn lying(&self) -> WireDirection {
        match self.engine.output().lying {
            Some(Direction::Front) => WireDirection::Front,
            Some(Direction::Back) => WireDirection::Back,
            Some(Direction::Left) => WireDirection::Left,
            Some(Direction::Right) => WireDirection::Right,
            Some(Direction::Auto) | None => WireDirection::Auto,
        }
    }

    /// The running (or last) motion, if any.
    pub fn motion(&self) -> Option<Motion> {
        self.engine.output().motion
    }
}
