//! The real-time loop: one thread, fixed rate, absolute deadlines.
//!
//! Every tick: serve pending commands → read the robot → supervisor (watchdog, state machine,
//! engine) → write the goals → telemetry and flight recorder → status (at the status rate) →
//! systemd watchdog (only while the loop is healthy). Overrun periods are skipped, never caught
//! up ([`Ticker`]). Signals arrive as a counter: the first starts a safe shutdown, the second
//! turns the torque off and ends the loop at once.
//!
//! Units: ns on the daemon clock ([`Clock`]); on a slowed clock the loop's wall period is the
//! period times the slowdown. Wake-up latencies and tick durations are wall ns.
//!
//! RT contract: [`Daemon::tick`] allocates nothing, takes no locks, never blocks and never
//! panics (proved by `tests/no_alloc.rs`, which runs it with real iceoryx2 services and a
//! client commanding it). The loop thread never calls iceoryx2 itself: [`IpcBridge`] does.

use core::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use super::clock::Clock;
use super::notify::Notifier;
use super::recorder::FlightRecorder;
use super::rt::{LoopStats, RtStatus, Ticker, Wake};
use super::supervisor::Supervisor;
use crate::io::RobotIo;
use crate::ipc::server::IpcBridge;
use crate::ipc::{
    CommandKind, CommandReply, CommandRequest, DaemonState, FixedStr, LoopStatsMsg,
    PROTOCOL_VERSION, ReplyCode, StackText, StatusMsg, TelemetryMsg, WireDirection, WireMotion,
};
use crate::joints::ROLE_COUNT;
use crate::motion::Motion;

/// Everything the loop owns.
#[derive(Debug)]
pub struct Daemon<Io: RobotIo> {
    supervisor: Supervisor,
    io: Io,
    ports: IpcBridge,
    recorder: FlightRecorder,
    dump_on_fault: bool,
    clock: Clock,
    /// Loop period in wall time (the clock period times the slowdown), ns.
    wall_period_ns: u64,
    rate_hz: f64,
    status_every: u64,
    ticks: u64,
    stats: LoopStats,
    worst_tick_ns: u64,
    last_tick_ns: u64,
    rt: RtStatus,
    robot: FixedStr<24>,
    notifier: Option<Notifier>,
    watchdog_every: u64,
    signals: Arc<AtomicU32>,
    signals_seen: u32,
    last_state: DaemonState,
    last_faults: u32,
    telemetry: TelemetryMsg,
}

/// Loop settings the daemon needs besides its parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSettings {
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Status rate, Hz.
    pub status_rate_hz: f64,
    /// Write a flight-recorder dump when a fault is latched.
    pub dump_on_fault: bool,
}

const fn wire_motion(m: Option<Motion>) -> WireMotion {
    match m {
        None => WireMotion::None,
        Some(Motion::Front) => WireMotion::Front,
        Some(Motion::Back) => WireMotion::Back,
        Some(Motion::SideLeft) => WireMotion::SideLeft,
        Some(Motion::SideRight) => WireMotion::SideRight,
        Some(Motion::Rise) => WireMotion::Rise,
        Some(Motion::Descend) => WireMotion::Descend,
        Some(Motion::Walkready) => WireMotion::Walkready,
    }
}

impl<Io: RobotIo> Daemon<Io> {
    /// Assembles a daemon from its parts (all set up, none running yet).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        supervisor: Supervisor,
        io: Io,
        ports: IpcBridge,
        recorder: FlightRecorder,
        clock: Clock,
        settings: LoopSettings,
        rt: RtStatus,
        robot: &str,
        notifier: Option<Notifier>,
        signals: Arc<AtomicU32>,
    ) -> Daemon<Io> {
        let wall_period_ns = clock.wall_ns((1e9 / settings.rate_hz).round() as u64);
        let status_every = (settings.rate_hz / settings.status_rate_hz)
            .round()
            .max(1.0) as u64;
        let watchdog_every = notifier
            .as_ref()
            .and_then(Notifier::watchdog_interval)
            .map_or(u64::MAX, |d| {
                ((d.as_nanos() as u64 / 4) / wall_period_ns.max(1)).max(1)
            });
        Daemon {
            supervisor,
            io,
            ports,
            recorder,
            dump_on_fault: settings.dump_on_fault,
            clock,
            wall_period_ns,
            rate_hz: settings.rate_hz,
            status_every,
            ticks: 0,
            stats: LoopStats::new(),
            worst_tick_ns: 0,
            last_tick_ns: 0,
            rt,
            robot: FixedStr::new(robot),
            notifier,
            watchdog_every,
            signals,
            signals_seen: 0,
            last_state: DaemonState::Starting,
            last_faults: 0,
            telemetry: TelemetryMsg::default(),
        }
    }

    /// The state machine.
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
    }

    /// Runs the loop until a shutdown has finished; then torque off and release the backend.
    pub fn run(&mut self) {
        if let Some(n) = &self.notifier {
            let _ = n.ready();
        }
        let mut ticker = Ticker::new(self.wall_period_ns);
        loop {
            let wake = ticker.wait();
            self.tick(&wake);
            if self.supervisor.shutdown_done() {
                break;
            }
        }
        self.io.shutdown();
    }

    /// One tick (see the module docs). `wake` is what the ticker saw.
    pub fn tick(&mut self, wake: &Wake) {
        self.stats.record(wake);
        let now_ns = self.clock.since_start_ns(wake.woke_ns);
        self.handle_signals();
        self.serve_commands();
        let io_failed = self.io.failed();
        let sensors = *self.io.read(now_ns);
        let goals = *self
            .supervisor
            .tick(now_ns, &sensors, self.stats.overrun_streak(), io_failed);
        self.io.write(&goals);
        self.ticks += 1;
        self.fill_telemetry(now_ns, &sensors);
        self.ports.publish_telemetry(&self.telemetry);
        self.recorder.record(&self.telemetry);
        let faults = self.supervisor.faults();
        if faults & !self.last_faults != 0 && self.dump_on_fault {
            let _ = self.recorder.dump();
        }
        if self.ticks.is_multiple_of(self.status_every) {
            self.ports.publish_status(&self.status(now_ns));
        }
        self.notify(faults);
        self.last_faults = faults;
        let tick_ns = super::rt::now_ns().saturating_sub(wake.woke_ns);
        self.last_tick_ns = tick_ns;
        self.worst_tick_ns = self.worst_tick_ns.max(tick_ns);
    }

    fn handle_signals(&mut self) {
        let count = self.signals.load(Ordering::Relaxed);
        if count == self.signals_seen {
            return;
        }
        self.signals_seen = count;
        if count >= 2 {
            self.supervisor.force_limp();
        } else {
            self.supervisor.request_shutdown();
            if let Some(n) = &self.notifier {
                let _ = n.stopping();
            }
        }
    }

    fn serve_commands(&mut self) {
        let Daemon {
            ports,
            supervisor,
            recorder,
            ..
        } = self;
        ports.poll_commands(|req| answer(supervisor, recorder, req));
    }

    fn fill_telemetry(&mut self, now_ns: u64, sensors: &crate::io::RobotState) {
        let out = self.supervisor.engine_output();
        let goals = self.supervisor.goals();
        let t = &mut self.telemetry;
        t.t_ns = now_ns;
        t.state = self.supervisor.state() as u32;
        t.motion = wire_motion(out.motion) as u32;
        t.phase = out.phase as u32;
        t.stiffness = goals.stiffness as f32;
        for k in 0..ROLE_COUNT {
            t.goals_rad[k] = goals.position_rad.0[k];
            t.measured_rad[k] = sensors.joints_rad.0[k];
        }
        t.fused_pitch_rad = out.trunk.pitch_rad;
        t.fused_roll_rad = out.trunk.roll_rad;
        let (p, r) = (out.stabilizer.pitch, out.stabilizer.roll);
        t.stabilizer_pitch_rad = [p.p, p.d, p.total];
        t.stabilizer_roll_rad = [r.p, r.d, r.total];
        t.faults = self.supervisor.faults();
        t.tick_ns = u32::try_from(self.last_tick_ns).unwrap_or(u32::MAX);
    }

    fn status(&self, now_ns: u64) -> StatusMsg {
        let s = &self.supervisor;
        let out = s.engine_output();
        StatusMsg {
            version: PROTOCOL_VERSION,
            state: s.state() as u32,
            t_ns: now_ns,
            pid: std::process::id(),
            motion: wire_motion(out.motion) as u32,
            phase: out.phase as u32,
            progress: out.progress as f32,
            phase_name: FixedStr::new(out.phase_name),
            robot: self.robot,
            io: FixedStr::new(self.io.name()),
            faults: s.faults(),
            last_result: s.last_result() as u32,
            last_time_to_stand_s: s.last_time_to_stand_s(),
            attempt: s.attempts(),
            stand_ups: s.stand_ups(),
            auto_stand_up: u32::from(s.behaviour().auto_stand_up),
            lying: s.lying() as u32,
            fused_pitch_rad: out.trunk.pitch_rad,
            fused_roll_rad: out.trunk.roll_rad,
            stats: LoopStatsMsg {
                rate_hz: self.rate_hz,
                ticks: self.stats.ticks(),
                overruns: self.stats.overruns(),
                worst_latency_ns: self.stats.worst_latency_ns(),
                p99_latency_ns: self.stats.percentile_ns(99.0),
                worst_tick_ns: self.worst_tick_ns,
                rt_flags: self.rt.flags(),
                rt_requested: self.rt.requested_flags(),
            },
            io_errors: self.io.error_count(),
        }
    }

    /// systemd: WATCHDOG=1 while the loop keeps its rate, STATUS= on every state change.
    fn notify(&mut self, faults: u32) {
        let Some(n) = &self.notifier else {
            return;
        };
        let healthy =
            self.stats.overrun_streak() < self.supervisor.watchdog().limits().overrun_streak;
        if healthy && self.ticks.is_multiple_of(self.watchdog_every) {
            let _ = n.watchdog();
        }
        let state = self.supervisor.state();
        if state != self.last_state || faults != self.last_faults {
            self.last_state = state;
            let mut text = StackText::<96>::new();
            let _ = write!(text, "STATUS={}, faults 0x{faults:x}", state.name());
            let _ = n.send(text.as_bytes());
        }
    }
}

/// The reply to one request (codes are checked here: unknown values are rejected).
fn answer(
    supervisor: &mut Supervisor,
    recorder: &mut FlightRecorder,
    req: &CommandRequest,
) -> CommandReply {
    let mut reply = CommandReply {
        version: PROTOCOL_VERSION,
        code: ReplyCode::Accepted as u32,
        id: req.id,
        attempts: 0,
        faults: 0,
        path: FixedStr::default(),
    };
    let code = if req.version != PROTOCOL_VERSION {
        ReplyCode::VersionMismatch
    } else {
        match (
            CommandKind::try_from(req.command),
            WireDirection::try_from(req.direction),
        ) {
            (Err(_), _) => ReplyCode::UnknownCommand,
            (Ok(_), Err(_)) => ReplyCode::UnknownDirection,
            (Ok(CommandKind::Dump), Ok(_)) => match recorder.dump() {
                Ok(path) => {
                    reply.path = path;
                    ReplyCode::Accepted
                }
                Err(_) => ReplyCode::RecorderBusy,
            },
            (Ok(kind), Ok(direction)) => supervisor.command(kind, direction),
        }
    };
    reply.code = code as u32;
    reply.attempts = supervisor.attempts();
    reply.faults = supervisor.faults();
    reply
}
