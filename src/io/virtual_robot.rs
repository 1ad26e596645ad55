//! The virtual robot: the simulator on the far side of a robot bus, standing in for the real
//! robot and its driver so that `uprightd` with a hardware backend can be run and tested on a
//! host (`upright virtual-robot`).
//!
//! A [`SimIo`] steps the physics at its clock's pace (one [`VirtualRobotOptions::dt_s`] step per
//! `dt_s` on [`VirtualRobotOptions::clock`]: real time unless slowed); every new state it measures is published on the bus, and every goal
//! received on the bus is fed into [`SimIo::write`]. Torque is off from the start until the first goal with torque enable
//! (the robot lies limp as dropped). With [`VirtualRobotOptions::silent_after_s`] the robot
//! stops publishing at that time (the simulator keeps running), for the watchdog's tests.
//!
//! Buses ([`VirtualBus`]): `shm` ([`crate::io::shm`]: it is the driver, publishing
//! `<prefix>robot/state` and subscribing to `<prefix>robot/goals`). A bus is a [`RobotSide`];
//! adding one is a variant of [`VirtualBus`] and an arm in [`open_bus`].
//!
//! Units: SI, angles in rad, times in s for options.
//!
//! RT contract: none; this is a test tool (the simulator allocates). It polls the bus every
//! [`POLL`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::shm::{BusCounters, ShmDriver};
use super::sim::{SimFaults, SimIo, SimOptions};
use super::{JointGoals, RobotIo, RobotState};
use crate::daemon::clock::Clock;
use crate::engine::Engine;
use crate::joints::JointArray;
use crate::model::RobotModel;
use crate::motion::MotionParams;
use crate::sim::WorldOptions;
use crate::sim::scenario::Fall;

/// How often the virtual robot polls the simulator and the bus.
pub const POLL: Duration = Duration::from_micros(250);

/// A gap between two published states longer than this is logged, ns.
const GAP_WARNING_NS: u64 = 50_000_000;

/// Which bus the virtual robot serves.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VirtualBus {
    /// The iceoryx2 topics of [`crate::io::shm`] under this prefix.
    Shm {
        /// Service-name prefix (the daemon's `[daemon] prefix`).
        prefix: String,
    },
    // The CAN backend adds `Can { interface }` here (`--io can --bus vcan0`).
}

/// What the virtual robot does.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualRobotOptions {
    /// The bus.
    pub bus: VirtualBus,
    /// Lying this way at the start, or standing if `None`.
    pub fall: Option<Fall>,
    /// Seed of the simulator (fall tilt, IMU noise).
    pub seed: u64,
    /// Physics step (and publishing period), s (0.002 at 500 Hz).
    pub dt_s: f64,
    /// Stop publishing state this long after the start, s.
    pub silent_after_s: Option<f64>,
    /// The clock the simulator paces itself on (real time, or slowed like the daemon's).
    pub clock: Clock,
}

/// The robot's end of a bus.
pub trait RobotSide {
    /// Publishes one measured state.
    fn publish(&mut self, state: &RobotState) -> Result<(), String>;
    /// The newest goals received since the last call, if any.
    fn receive(&mut self) -> Result<Option<JointGoals>, String>;
    /// Counters of the goals received.
    fn counters(&self) -> BusCounters;
}

/// The shm bus's robot end: a [`ShmDriver`].
#[derive(Debug)]
struct ShmSide(ShmDriver);

impl RobotSide for ShmSide {
    fn publish(&mut self, state: &RobotState) -> Result<(), String> {
        self.0.publish(state).map(|_| ()).map_err(|e| e.to_string())
    }

    fn receive(&mut self) -> Result<Option<JointGoals>, String> {
        let msg = self.0.receive_goals().map_err(|e| e.to_string())?;
        // receive_goals only returns goals that decode.
        Ok(msg.and_then(|m| m.to_goals().ok()))
    }

    fn counters(&self) -> BusCounters {
        self.0.counters()
    }
}

/// Opens the robot's end of `bus`.
pub fn open_bus(bus: &VirtualBus) -> Result<Box<dyn RobotSide>, String> {
    match bus {
        VirtualBus::Shm { prefix } => Ok(Box::new(ShmSide(
            ShmDriver::open(prefix).map_err(|e| e.to_string())?,
        ))),
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VirtualRobotReport {
    /// States published.
    pub states_published: u64,
    /// Goals fed to the simulator.
    pub goals_applied: u64,
    /// Whether a goal with torque on arrived.
    pub torque_was_on: bool,
    /// The bus's goal counters (wrong versions, duplicates, lost).
    pub goals: BusCounters,
    /// Longest time between two published states, ns (the simulator or this thread kept off
    /// the CPU shows here: the daemon's watchdog sees at least this).
    pub max_gap_ns: u64,
}

/// Runs the virtual robot `model` (with `params`' stance) until `stop` is set. `on_ready` is
/// called once the bus is open and the simulator runs.
pub fn run(
    model: &RobotModel,
    params: MotionParams,
    options: &VirtualRobotOptions,
    stop: &AtomicBool,
    on_ready: impl FnOnce(),
) -> Result<VirtualRobotReport, String> {
    if let Some(s) = options.silent_after_s
        && !(s.is_finite() && s >= 0.0)
    {
        return Err(format!("silent after {s} s: expected a time >= 0"));
    }
    let mut side = open_bus(&options.bus)?;
    let stance = Engine::new(model, params).stance_joints();
    let clock = options.clock;
    let mut sim = SimIo::start(
        model,
        stance,
        params.stance.trunk_height_m,
        SimOptions {
            fall: options.fall,
            world: WorldOptions {
                seed: options.seed,
                dt_s: options.dt_s,
                ..WorldOptions::default()
            },
            faults: SimFaults {
                silent_at_s: options.silent_after_s,
                ..SimFaults::default()
            },
        },
        clock,
    )
    .map_err(|e| e.to_string())?;
    // Torque off until the daemon turns it on.
    sim.write(&JointGoals {
        position_rad: stance,
        velocity_rad_s: JointArray::splat(0.0),
        stiffness: 0.0,
    });
    on_ready();
    let mut report = VirtualRobotReport::default();
    let mut last_stamp = 0;
    let mut last_published_ns = 0;
    let result = loop {
        if stop.load(Ordering::Relaxed) {
            break Ok(());
        }
        if sim.failed() {
            break Err("the simulator thread failed".to_string());
        }
        let state = *sim.read(clock.now_ns());
        if state.joints_t_ns != 0 && state.joints_t_ns != last_stamp {
            let now = clock.now_ns();
            if last_published_ns != 0 {
                let gap_ns = now.saturating_sub(last_published_ns);
                report.max_gap_ns = report.max_gap_ns.max(gap_ns);
                if gap_ns > GAP_WARNING_NS {
                    eprintln!(
                        "upright: virtual robot: no new state for {:.0} ms at {:.2} s (the simulator fell behind real time or was kept off the CPU)",
                        gap_ns as f64 * 1e-6,
                        now as f64 * 1e-9
                    );
                }
            }
            last_published_ns = now;
            last_stamp = state.joints_t_ns;
            if let Err(e) = side.publish(&state) {
                break Err(e);
            }
            report.states_published += 1;
        }
        match side.receive() {
            Ok(Some(goals)) => {
                report.torque_was_on |= goals.stiffness > 0.0;
                sim.write(&goals);
                report.goals_applied += 1;
            }
            Ok(None) => {}
            Err(e) => break Err(e),
        }
        std::thread::sleep(POLL);
    };
    sim.shutdown();
    report.goals = side.counters();
    result.map(|()| report)
}
