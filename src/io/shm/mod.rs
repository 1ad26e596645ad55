//! The shared-memory backend (`io = "shm"`): for robots whose bus is driven by another process
//! (e.g. a Dynamixel driver), talking to the daemon over two iceoryx2 publish-subscribe topics.
//!
//! | topic | publisher → subscriber | payload | rate |
//! |---|---|---|---|
//! | `<prefix>robot/state` | driver → daemon | [`RobotStateMsg`] | every bus cycle |
//! | `<prefix>robot/goals` | daemon → driver | [`JointGoalsMsg`] | every tick (500 Hz) |
//!
//! `<prefix>` is `[daemon] prefix`. Both topics keep no history (a late subscriber never gets an
//! old sample that would look fresh) and allow one publisher; [`ShmDriver`] is the driver's
//! side in Rust, and `docs/shm.md` describes the layout for drivers in other languages.
//!
//! Why a thread: iceoryx2 0.10 allocates a small control block for every loaned or received
//! sample, so the loop cannot touch the ports. As in [`crate::ipc::server::IpcBridge`], the
//! shm thread (`upright-shm`) owns the node and both ports and polls them every
//! [`IPC_POLL`]; the loop exchanges `Copy` values with it through two preallocated lock-free
//! queues. The thread decodes every state sample with a [`StateReceiver`], stamping it with its
//! arrival time on the daemon clock, and publishes the newest goals it has.
//!
//! Units and frames: SI, angles in rad in the URDF joints' convention, joint arrays in
//! [`crate::joints::Role::ALL`] order, quaternions `[w, x, y, z]` IMU → world (z up). The
//! state's `t_ns` is the driver's `CLOCK_MONOTONIC`; freshness is judged by the arrival time.
//!
//! Config keys (`[shm]`): `kp_nm_per_rad`, `kd_nm_s_per_rad` (full-stiffness gains of every
//! joint; default per joint from the robot's servo model: stall torque / 0.1 rad and stall
//! torque / no-load speed), and `[shm.joints] <role> = { kp_nm_per_rad = .., kd_nm_s_per_rad =
//! .. }` per joint. The goals carry the stiffness scale times these gains; torque is on while
//! the scale is > 0.
//!
//! RT contract: [`ShmIo::read`] and [`ShmIo::write`] allocate nothing, take no locks, never
//! block and never panic.
//!
//! Failure behaviour: no, stale, duplicate or wrong-version state leaves the stamps where they
//! were, so the watchdog latches `stale-joints` / `stale-imu` (or never sees a first sample);
//! wrong versions are counted ([`ShmCounters`], [`RobotIo::error_count`]) and logged once. A
//! dead shm thread makes [`RobotIo::failed`] true (the `io` fault).

pub mod payload;

pub use payload::{
    BusCounters, GoalsReceiver, JointGoalsMsg, QUATERNION_NORM_TOLERANCE, Rejected, RobotStateMsg,
    SHM_VERSION, StateReceiver, VALID_IMU, VALID_JOINTS,
};

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_queue::ArrayQueue;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use super::{IoError, JointGoals, RobotIo, RobotState};
use crate::daemon::clock::Clock;
use crate::daemon::rt::now_ns;
use crate::ipc::server::{IPC_POLL, IpcError, node, service};
use crate::joints::JointArray;
use crate::model::RobotModel;
use crate::sim::{SATURATION_ERROR_RAD, ServoGains};

/// The robot-state topic under the prefix.
pub const STATE_SERVICE: &str = "robot/state";
/// The joint-goal topic under the prefix.
pub const GOALS_SERVICE: &str = "robot/goals";
/// Samples a subscriber of either topic buffers (more are dropped, oldest first).
pub const BUS_BUFFER: usize = 16;

/// Queue depth between the loop and the shm thread (a few ticks).
const QUEUE_DEPTH: usize = 8;

/// One joint's gain overrides (`[shm.joints] <role> = { .. }`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointGainOverride {
    /// Position gain at full stiffness, N·m/rad.
    pub kp_nm_per_rad: Option<f64>,
    /// Velocity gain at full stiffness, N·m·s/rad.
    pub kd_nm_s_per_rad: Option<f64>,
}

/// Shared-memory backend settings (`[shm]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShmSettings {
    /// Position gain of every joint at full stiffness, N·m/rad (default: per servo model).
    pub kp_nm_per_rad: Option<f64>,
    /// Velocity gain of every joint at full stiffness, N·m·s/rad (default: per servo model).
    pub kd_nm_s_per_rad: Option<f64>,
    /// Per-joint overrides, which win over the two above.
    pub joints: JointArray<JointGainOverride>,
}

impl Default for ShmSettings {
    fn default() -> Self {
        ShmSettings {
            kp_nm_per_rad: None,
            kd_nm_s_per_rad: None,
            joints: JointArray::splat(JointGainOverride::default()),
        }
    }
}

impl ShmSettings {
    /// The full-stiffness gains of every joint of `model`: per-joint override, else the `[shm]`
    /// value, else the servo model's default ([`ServoGains::default_for`]).
    pub fn gains(&self, model: &RobotModel) -> JointArray<ServoGains> {
        let mut out = JointArray::splat(ServoGains {
            kp_nm_per_rad: 0.0,
            kd_nm_s_per_rad: 0.0,
        });
        for (role, o) in self.joints.iter() {
            let d = ServoGains::default_for(&model.servos[role], SATURATION_ERROR_RAD);
            out[role] = ServoGains {
                kp_nm_per_rad: o
                    .kp_nm_per_rad
                    .or(self.kp_nm_per_rad)
                    .unwrap_or(d.kp_nm_per_rad),
                kd_nm_s_per_rad: o
                    .kd_nm_s_per_rad
                    .or(self.kd_nm_s_per_rad)
                    .unwrap_or(d.kd_nm_s_per_rad),
            };
        }
        out
    }
}

type BusService<T> =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>;

/// Opens (or creates) the bus topic `<prefix><name>` carrying `T`, with the settings both
/// sides use (`what` names it in errors).
fn bus_service<T: core::fmt::Debug + iceoryx2::prelude::ZeroCopySend>(
    node: &Node<ipc::Service>,
    prefix: &str,
    name: &str,
    what: &'static str,
) -> Result<BusService<T>, IpcError> {
    node.service_builder(&service(prefix, name)?)
        .publish_subscribe::<T>()
        .max_publishers(1)
        .history_size(0)
        .subscriber_max_buffer_size(BUS_BUFFER)
        .open_or_create()
        .map_err(|e| IpcError::iceoryx(what, e))
}

/// `<prefix>robot/state`.
fn state_service(
    node: &Node<ipc::Service>,
    prefix: &str,
) -> Result<BusService<RobotStateMsg>, IpcError> {
    bus_service(node, prefix, STATE_SERVICE, "robot-state service")
}

/// `<prefix>robot/goals`.
fn goals_service(
    node: &Node<ipc::Service>,
    prefix: &str,
) -> Result<BusService<JointGoalsMsg>, IpcError> {
    bus_service(node, prefix, GOALS_SERVICE, "joint-goal service")
}

/// What the shm backend has seen so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ShmCounters {
    /// Robot-state samples, by fate.
    pub state: BusCounters,
    /// Errors receiving from the robot-state topic.
    pub receive_errors: u64,
    /// Goal samples published.
    pub goals_sent: u64,
    /// Goal samples that could not be published.
    pub send_errors: u64,
}

/// Counters written by the shm thread, read by anyone.
#[derive(Debug, Default)]
struct AtomicCounters {
    accepted: AtomicU64,
    wrong_version: AtomicU64,
    duplicates: AtomicU64,
    lost: AtomicU64,
    restarts: AtomicU64,
    receive_errors: AtomicU64,
    goals_sent: AtomicU64,
    send_errors: AtomicU64,
    /// Wrong versions + receive and send errors, for [`RobotIo::error_count`].
    errors: AtomicU32,
}

impl AtomicCounters {
    fn store(&self, c: &ShmCounters) {
        let r = Ordering::Relaxed;
        self.accepted.store(c.state.accepted, r);
        self.wrong_version.store(c.state.wrong_version, r);
        self.duplicates.store(c.state.duplicates, r);
        self.lost.store(c.state.lost, r);
        self.restarts.store(c.state.restarts, r);
        self.receive_errors.store(c.receive_errors, r);
        self.goals_sent.store(c.goals_sent, r);
        self.send_errors.store(c.send_errors, r);
        let errors = c.state.wrong_version + c.receive_errors + c.send_errors;
        self.errors
            .store(u32::try_from(errors).unwrap_or(u32::MAX), r);
    }

    fn load(&self) -> ShmCounters {
        let r = Ordering::Relaxed;
        ShmCounters {
            state: BusCounters {
                accepted: self.accepted.load(r),
                wrong_version: self.wrong_version.load(r),
                duplicates: self.duplicates.load(r),
                lost: self.lost.load(r),
                restarts: self.restarts.load(r),
                invalid: 0,
            },
            receive_errors: self.receive_errors.load(r),
            goals_sent: self.goals_sent.load(r),
            send_errors: self.send_errors.load(r),
        }
    }
}

/// What the loop and the shm thread share.
#[derive(Debug)]
struct Shared {
    states: ArrayQueue<RobotState>,
    goals: ArrayQueue<JointGoalsMsg>,
    stop: AtomicBool,
    /// The thread ended by itself (panicked).
    failed: AtomicBool,
    counters: AtomicCounters,
}

/// The daemon's ports (owned by the shm thread).
#[derive(Debug)]
struct DaemonSide {
    state: Subscriber<ipc::Service, RobotStateMsg, ()>,
    goals: Publisher<ipc::Service, JointGoalsMsg, ()>,
    /// Kept last: ports must drop before their node.
    _node: Node<ipc::Service>,
}

impl DaemonSide {
    fn open(prefix: &str) -> Result<DaemonSide, IpcError> {
        let node = node("uprightd-shm")?;
        let state = state_service(&node, prefix)?
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("robot-state subscriber", e))?;
        let goals = goals_service(&node, prefix)?
            .publisher_builder()
            .create()
            .map_err(|e| {
                IpcError::iceoryx(
                    "joint-goal publisher (is another uprightd publishing goals on this prefix?)",
                    e,
                )
            })?;
        Ok(DaemonSide {
            state,
            goals,
            _node: node,
        })
    }
}

/// The shared-memory backend. See the module docs.
#[derive(Debug)]
pub struct ShmIo {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    gains: JointArray<ServoGains>,
    latest: RobotState,
    seq: u64,
}

impl ShmIo {
    /// Opens the topics under `prefix` and starts the shm thread; goals carry `gains` (full
    /// stiffness, per joint) times the stiffness scale. Arrival stamps are on `clock`.
    pub fn start(
        prefix: &str,
        gains: JointArray<ServoGains>,
        clock: Clock,
    ) -> Result<ShmIo, IoError> {
        let setup = |message: String| IoError::Setup {
            backend: "shm",
            message,
        };
        for (role, g) in gains.iter() {
            let ok = |v: f64| v.is_finite() && v >= 0.0;
            if !ok(g.kp_nm_per_rad) || !ok(g.kd_nm_s_per_rad) {
                return Err(setup(format!(
                    "{}: gains must be finite and >= 0 (kp {}, kd {})",
                    role.key(),
                    g.kp_nm_per_rad,
                    g.kd_nm_s_per_rad
                )));
            }
        }
        let shared = Arc::new(Shared {
            states: ArrayQueue::new(QUEUE_DEPTH),
            goals: ArrayQueue::new(QUEUE_DEPTH),
            stop: AtomicBool::new(false),
            failed: AtomicBool::new(false),
            counters: AtomicCounters::default(),
        });
        let (ready_tx, ready_rx) = mpsc::channel();
        let thread = {
            let shared = Arc::clone(&shared);
            let prefix = prefix.to_string();
            std::thread::Builder::new()
                .name("upright-shm".into())
                .spawn(move || match DaemonSide::open(&prefix) {
                    Ok(ports) => {
                        let _ = ready_tx.send(Ok(()));
                        let outcome =
                            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                                serve(&ports, &shared, clock)
                            }));
                        if outcome.is_err() {
                            shared.failed.store(true, Ordering::Relaxed);
                        }
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                    }
                })
                .map_err(|e| setup(format!("cannot start the shm thread: {e}")))?
        };
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(ShmIo {
                shared,
                thread: Some(thread),
                gains,
                latest: RobotState::default(),
                seq: 0,
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(setup(e.to_string()))
            }
            Err(_) => Err(setup("the shm thread ended at once".into())),
        }
    }

    /// What the backend has received and sent so far (not RT: a few atomic loads).
    pub fn counters(&self) -> ShmCounters {
        self.shared.counters.load()
    }

    /// The full-stiffness gains the goals are scaled from.
    pub fn gains(&self) -> &JointArray<ServoGains> {
        &self.gains
    }
}

impl RobotIo for ShmIo {
    fn name(&self) -> &'static str {
        "shm"
    }

    fn read(&mut self, _now_ns: u64) -> &RobotState {
        while let Some(s) = self.shared.states.pop() {
            self.latest = s;
        }
        &self.latest
    }

    fn write(&mut self, goals: &JointGoals) {
        self.seq += 1;
        let msg = JointGoalsMsg::from_goals(goals, &self.gains, self.seq, now_ns());
        self.shared.goals.force_push(msg);
    }

    fn failed(&self) -> bool {
        self.shared.failed.load(Ordering::Relaxed)
    }

    fn error_count(&self) -> u32 {
        self.shared.counters.errors.load(Ordering::Relaxed)
    }

    fn shutdown(&mut self) {
        self.write(&JointGoals {
            position_rad: self.latest.joints_rad,
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.0,
        });
        // Two polls of the shm thread: the torque-off goals are out.
        std::thread::sleep(IPC_POLL * 4 + Duration::from_millis(5));
        self.stop_thread();
    }
}

impl ShmIo {
    fn stop_thread(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take()
            && t.join().is_err()
        {
            self.shared.failed.store(true, Ordering::Relaxed);
        }
    }
}

impl Drop for ShmIo {
    fn drop(&mut self) {
        self.stop_thread();
    }
}

/// The shm thread: decodes state samples, publishes the newest goals.
fn serve(ports: &DaemonSide, shared: &Shared, clock: Clock) {
    let mut receiver = StateReceiver::new();
    let mut counters = ShmCounters::default();
    let mut logged_version = false;
    let mut logged_error = false;
    let mut logged_first = false;
    while !shared.stop.load(Ordering::Relaxed) {
        let mut updated = false;
        loop {
            match ports.state.receive() {
                Ok(Some(sample)) => {
                    let msg = *sample.payload();
                    drop(sample);
                    match receiver.accept(&msg, clock.now_ns()) {
                        Ok(()) => updated = true,
                        Err(Rejected::WrongVersion(v)) if !logged_version => {
                            logged_version = true;
                            eprintln!(
                                "uprightd: shm: ignoring robot-state samples of version {v} (this daemon speaks version {SHM_VERSION}); counting them"
                            );
                        }
                        Err(_) => {}
                    }
                }
                Ok(None) => break,
                Err(e) => {
                    counters.receive_errors += 1;
                    if !logged_error {
                        logged_error = true;
                        eprintln!("uprightd: shm: receiving robot state: {e:?}");
                    }
                    break;
                }
            }
        }
        if updated {
            shared.states.force_push(*receiver.state());
            if !logged_first {
                logged_first = true;
                eprintln!("uprightd: shm: first robot state received");
            }
        }
        let mut newest = None;
        while let Some(g) = shared.goals.pop() {
            newest = Some(g);
        }
        if let Some(g) = newest {
            let sent = ports
                .goals
                .loan_uninit()
                .map(|s| s.write_payload(g).send().is_ok())
                .unwrap_or(false);
            if sent {
                counters.goals_sent += 1;
            } else {
                counters.send_errors += 1;
            }
        }
        counters.state = receiver.counters();
        shared.counters.store(&counters);
        std::thread::sleep(IPC_POLL);
    }
}

/// The driver's side of the bus: publishes [`RobotStateMsg`]s and receives [`JointGoalsMsg`]s.
/// Not real-time (iceoryx2 allocates per sample): a driver calls it from its bus thread.
///
/// ```no_run
/// use upright::io::shm::{RobotStateMsg, ShmDriver, VALID_IMU, VALID_JOINTS};
/// let mut driver = ShmDriver::open("upright/")?;
/// loop {
///     // ... read the servos and the IMU ...
///     let mut state = RobotStateMsg::default();
///     state.valid = VALID_JOINTS | VALID_IMU;
///     state.position_rad[0] = 0.1; // head_pan, rad
///     driver.publish_state(state)?; // seq and t_ns filled in
///     if let Some(goals) = driver.receive_goals()? {
///         for k in 0..goals.position_rad.len() {
///             let _ = (goals.torque_enable[k], goals.position_rad[k], goals.kp_nm_per_rad[k]);
///             // ... write them to servo k ...
///         }
///     }
///     # break;
/// }
/// # Ok::<(), upright::ipc::server::IpcError>(())
/// ```
#[derive(Debug)]
pub struct ShmDriver {
    state: Publisher<ipc::Service, RobotStateMsg, ()>,
    goals: Subscriber<ipc::Service, JointGoalsMsg, ()>,
    receiver: GoalsReceiver,
    seq: u64,
    /// Kept last: ports must drop before their node.
    _node: Node<ipc::Service>,
}

impl ShmDriver {
    /// Opens the topics under `prefix` (creating them if no daemon has yet).
    pub fn open(prefix: &str) -> Result<ShmDriver, IpcError> {
        let node = node(&format!("upright-driver-{}", std::process::id()))?;
        let state = state_service(&node, prefix)?
            .publisher_builder()
            .create()
            .map_err(|e| {
                IpcError::iceoryx(
                    "robot-state publisher (is another driver publishing on this prefix?)",
                    e,
                )
            })?;
        let goals = goals_service(&node, prefix)?
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::iceoryx("joint-goal subscriber", e))?;
        Ok(ShmDriver {
            state,
            goals,
            receiver: GoalsReceiver::default(),
            seq: 0,
            _node: node,
        })
    }

    /// Publishes `msg` with the next sequence number, stamped now (`CLOCK_MONOTONIC`) unless
    /// its `t_ns` is set, and [`SHM_VERSION`]; returns the sequence number.
    pub fn publish_state(&mut self, mut msg: RobotStateMsg) -> Result<u64, IpcError> {
        self.seq += 1;
        msg.version = SHM_VERSION;
        msg.seq = self.seq;
        if msg.t_ns == 0 {
            msg.t_ns = now_ns();
        }
        let sample = self
            .state
            .loan_uninit()
            .map_err(|e| IpcError::iceoryx("loan a robot-state sample", e))?;
        sample
            .write_payload(msg)
            .send()
            .map_err(|e| IpcError::iceoryx("send the robot state", e))?;
        Ok(self.seq)
    }

    /// Publishes a complete sample (joints and IMU) of `state`.
    pub fn publish(&mut self, state: &RobotState) -> Result<u64, IpcError> {
        self.publish_state(RobotStateMsg::from_state(state, 0, now_ns()))
    }

    /// The newest valid goals received since the last call (older ones, duplicates, wrong
    /// versions and non-finite goals are skipped and counted).
    pub fn receive_goals(&mut self) -> Result<Option<JointGoalsMsg>, IpcError> {
        let mut newest = None;
        loop {
            match self.goals.receive() {
                Ok(Some(sample)) => {
                    let msg = *sample.payload();
                    if self.receiver.accept(&msg).is_ok() {
                        newest = Some(msg);
                    }
                }
                Ok(None) => return Ok(newest),
                Err(e) => return Err(IpcError::iceoryx("receive joint goals", e)),
            }
        }
    }

    /// What was received so far.
    pub fn counters(&self) -> BusCounters {
        self.receiver.counters()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joints::Role;

    #[test]
    fn gains_come_from_the_joint_then_the_section_then_the_servo_model() {
        let model = RobotModel::bundled("wolfgang").expect("model");
        let mut s = ShmSettings::default();
        let d = s.gains(&model);
        let knee = ServoGains::default_for(&model.servos[Role::LKnee], SATURATION_ERROR_RAD);
        assert_eq!(d[Role::LKnee], knee);
        s.kp_nm_per_rad = Some(30.0);
        s.joints[Role::LKnee].kp_nm_per_rad = Some(60.0);
        s.joints[Role::LKnee].kd_nm_s_per_rad = Some(2.0);
        let g = s.gains(&model);
        assert_eq!(g[Role::RKnee].kp_nm_per_rad, 30.0);
        assert_eq!(
            g[Role::RKnee].kd_nm_s_per_rad,
            d[Role::RKnee].kd_nm_s_per_rad
        );
        assert_eq!(
            g[Role::LKnee],
            ServoGains {
                kp_nm_per_rad: 60.0,
                kd_nm_s_per_rad: 2.0
            }
        );
    }

    /// Over real iceoryx2: wrong-version samples are counted and never reach the loop; a good
    /// sample does, stamped on arrival; the goals come out with the scaled gains.
    #[test]
    fn the_shm_thread_counts_wrong_versions_and_forwards_good_samples() {
        let prefix = format!("upright-test/shm-unit-{}/", std::process::id());
        let clock = Clock::start();
        let gains = JointArray::splat(ServoGains {
            kp_nm_per_rad: 10.0,
            kd_nm_s_per_rad: 0.1,
        });
        let mut io = ShmIo::start(&prefix, gains, clock).expect("start");
        let mut driver = ShmDriver::open(&prefix).expect("driver");
        let raw = state_service(&driver._node, &prefix)
            .expect("service")
            .publisher_builder()
            .create();
        // One publisher only: the driver holds it.
        assert!(raw.is_err(), "a second state publisher was allowed");
        let mut bad = RobotStateMsg {
            valid: VALID_JOINTS | VALID_IMU,
            ..RobotStateMsg::default()
        };
        bad.version = SHM_VERSION + 1;
        // publish_state sets the version: send the bad one through the driver's port directly.
        let sample = driver.state.loan_uninit().expect("loan");
        sample.write_payload(bad).send().expect("send");
        let wait = |io: &ShmIo, pred: &dyn Fn(&ShmCounters) -> bool| {
            for _ in 0..2000 {
                if pred(&io.counters()) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            panic!("timed out: {:?}", io.counters());
        };
        wait(&io, &|c| c.state.wrong_version == 1);
        assert_eq!(io.read(clock.now_ns()).joints_t_ns, 0, "ignored");
        assert_eq!(io.error_count(), 1);
        let mut good = RobotStateMsg {
            valid: VALID_JOINTS | VALID_IMU,
            ..RobotStateMsg::default()
        };
        good.position_rad[Role::LKnee.index()] = 0.5;
        let before = clock.now_ns();
        driver.publish_state(good).expect("publish");
        wait(&io, &|c| c.state.accepted == 1);
        let s = *io.read(clock.now_ns());
        assert!(s.joints_t_ns >= before && s.imu_t_ns >= before, "{s:?}");
        assert_eq!(s.joints_rad[Role::LKnee], 0.5);
        io.write(&JointGoals {
            position_rad: JointArray::splat(0.25),
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.5,
        });
        let mut got = None;
        for _ in 0..2000 {
            got = driver.receive_goals().expect("receive");
            if got.is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let g = got.expect("goals arrived");
        assert_eq!((g.version, g.seq, g.stiffness), (SHM_VERSION, 1, 0.5));
        assert!(g.kp_nm_per_rad.iter().all(|&k| k == 5.0));
        assert!(g.torque_enable.iter().all(|&t| t == 1));
        io.shutdown();
        let last = driver
            .receive_goals()
            .expect("receive")
            .expect("torque-off goals");
        assert!(!last.any_torque(), "shutdown sends torque off");
    }
}
