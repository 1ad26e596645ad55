//! The in-process simulator backend (`io = "sim"`): the daemon's default, so that a fresh
//! checkout runs it without a robot.
//!
//! A simulator thread steps a [`SimWorld`] at the daemon clock's pace (one
//! [`WorldOptions::dt_s`] step per `dt_s` on the clock: real time, or slower on a slowed
//! clock), applies the newest goals it has received and publishes the robot's state, stamped
//! on the daemon clock, after every step. The loop and the simulator
//! exchange values through two bounded lock-free queues (preallocated; a full queue drops its
//! oldest value), so neither waits for the other.
//!
//! Faults for tests ([`SimFaults`]), at times after the simulator's start: the IMU going stale
//! (its last sample is repeated with its old stamp), a NaN in the IMU orientation, a frozen
//! joint encoder (one joint's reading stops changing while the joint moves on), and the whole
//! robot going silent (no more samples).
//!
//! Units: SI, angles in rad, times in s for options and ns on the daemon clock for stamps.
//!
//! RT contract: [`SimIo::read`] and [`SimIo::write`] (the loop's side) allocate nothing, take no
//! locks, never block. The simulator thread is not real-time (rapier allocates).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_queue::ArrayQueue;
use nalgebra::{Isometry3, Quaternion, Unit};

use super::{IoError, JointGoals, RobotIo, RobotState};
use crate::daemon::clock::Clock;
use crate::joints::{JointArray, Role};
use crate::model::RobotModel;
use crate::sim::scenario::Fall;
use crate::sim::{FrameName, ServoCommand, SimWorld, WorldOptions};

/// Faults the simulator injects, for tests of the watchdog.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimFaults {
    /// From this time on, the IMU sample and its stamp stop changing, s.
    pub stale_imu_at_s: Option<f64>,
    /// From this time on, the IMU orientation reads NaN, s.
    pub nan_imu_at_s: Option<f64>,
    /// This joint's reading freezes from this time on, s.
    pub freeze_joint: Option<(Role, f64)>,
    /// From this time on, no samples at all, s.
    pub silent_at_s: Option<f64>,
}

/// What the simulated robot does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Lying this way at the start (dropped from a little height), or standing if `None`.
    pub fall: Option<Fall>,
    /// Physics, terrain, servo and IMU options.
    pub world: WorldOptions,
    /// Injected faults.
    pub faults: SimFaults,
}

/// The simulator backend. See the module docs.
#[derive(Debug)]
pub struct SimIo {
    states: Arc<ArrayQueue<RobotState>>,
    goals: Arc<ArrayQueue<JointGoals>>,
    stop: Arc<AtomicBool>,
    failed: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    latest: RobotState,
}

/// Height of the soles above the ground when the robot starts standing, m.
const STANDING_CLEARANCE_M: f64 = 0.005;

/// Queue depth between the loop and the simulator (a few ticks).
const QUEUE_DEPTH: usize = 8;

impl SimIo {
    /// Starts the simulator thread for `model` with `params`' stance (the standing pose and
    /// the lying pose's height), on `clock`.
    pub fn start(
        model: &RobotModel,
        stance_rad: JointArray<f64>,
        stance_trunk_height_m: f64,
        options: SimOptions,
        clock: Clock,
    ) -> Result<SimIo, IoError> {
        options.world.validate().map_err(|e| IoError::Setup {
            backend: "sim",
            message: e.to_string(),
        })?;
        let mut world = SimWorld::new(model, &options.world).map_err(|e| IoError::Setup {
            backend: "sim",
            message: e.to_string(),
        })?;
        let base = match options.fall {
            Some(fall) => fall.lying_pose(stance_trunk_height_m, options.world.seed),
            None => {
                world.set_pose(Isometry3::identity(), &stance_rad);
                let sole_z = world.frame_pose(FrameName::LSole).translation.z;
                Isometry3::translation(0.0, 0.0, STANDING_CLEARANCE_M - sole_z)
            }
        };
        world.set_pose(base, &stance_rad);
        let states = Arc::new(ArrayQueue::new(QUEUE_DEPTH));
        let goals = Arc::new(ArrayQueue::new(QUEUE_DEPTH));
        let stop = Arc::new(AtomicBool::new(false));
        let failed = Arc::new(AtomicBool::new(false));
        let mut sim = Simulator {
            world,
            faults: options.faults,
            commands: ServoCommand::hold_all(&stance_rad),
            clock,
            states: Arc::clone(&states),
            goals: Arc::clone(&goals),
            stop: Arc::clone(&stop),
            frozen_value: None,
            stale_imu: None,
        };
        let thread = std::thread::Builder::new()
            .name("upright-sim".into())
            .spawn(move || sim.run())
            .map_err(|e| IoError::Setup {
                backend: "sim",
                message: format!("cannot start the simulator thread: {e}"),
            })?;
        Ok(SimIo {
            states,
            goals,
            stop,
            failed,
            thread: Some(thread),
            latest: RobotState::default(),
        })
    }
}

impl RobotIo for SimIo {
    fn name(&self) -> &'static str {
        "sim"
    }

    fn read(&mut self, _now_ns: u64) -> &RobotState {
        while let Some(s) = self.states.pop() {
            self.latest = s;
        }
        &self.latest
    }

    fn write(&mut self, goals: &JointGoals) {
        self.goals.force_push(*goals);
    }

    fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    fn shutdown(&mut self) {
        self.goals.force_push(JointGoals {
            position_rad: self.latest.joints_rad,
            velocity_rad_s: JointArray::splat(0.0),
            stiffness: 0.0,
        });
        std::thread::sleep(Duration::from_millis(10));
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take()
            && t.join().is_err()
        {
            self.failed.store(true, Ordering::Relaxed);
        }
    }
}

impl Drop for SimIo {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The simulator thread's state.
struct Simulator {
    world: SimWorld,
    faults: SimFaults,
    commands: JointArray<ServoCommand>,
    clock: Clock,
    states: Arc<ArrayQueue<RobotState>>,
    goals: Arc<ArrayQueue<JointGoals>>,
    stop: Arc<AtomicBool>,
    frozen_value: Option<f64>,
    stale_imu: Option<RobotState>,
}

impl Simulator {
    fn run(&mut self) {
        let dt_ns = (self.world.options().dt_s * 1e9) as u64;
        let start_ns = self.clock.now_ns();
        let mut step: u64 = 0;
        while !self.stop.load(Ordering::Relaxed) {
            while let Some(g) = self.goals.pop() {
                for r in Role::ALL {
                    self.commands[r] = ServoCommand {
                        position_rad: g.position_rad[r],
                        stiffness: g.stiffness,
                    };
                }
            }
            self.world.step(&self.commands);
            step += 1;
            let sim_s = step as f64 * dt_ns as f64 * 1e-9;
            let now = self.clock.now_ns();
            if !self.faults.silent_at_s.is_some_and(|t| sim_s >= t) {
                let state = self.measure(now, sim_s);
                self.states.force_push(state);
            }
            self.clock.sleep_until(start_ns + step * dt_ns);
        }
    }

    fn measure(&mut self, now_ns: u64, sim_s: f64) -> RobotState {
        let imu = self.world.imu();
        let mut s = RobotState {
            joints_t_ns: now_ns,
            joints_rad: self.world.joint_positions(),
            joint_velocities_rad_s: self.world.joint_velocities(),
            joint_efforts_nm: self.world.servo_torques(),
            imu_t_ns: now_ns,
            imu_orientation: imu.orientation,
            imu_angular_velocity_rad_s: imu.angular_velocity_rad_s,
            imu_acceleration_m_s2: imu.linear_acceleration_m_s2,
        };
        if let Some((role, at)) = self.faults.freeze_joint
            && sim_s >= at
        {
            let v = *self.frozen_value.get_or_insert(s.joints_rad[role]);
            s.joints_rad[role] = v;
        }
        if self.faults.nan_imu_at_s.is_some_and(|t| sim_s >= t) {
            s.imu_orientation = Unit::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
        }
        if self.faults.stale_imu_at_s.is_some_and(|t| sim_s >= t) {
            let old = *self.stale_imu.get_or_insert(s);
            s.imu_t_ns = old.imu_t_ns;
            s.imu_orientation = old.imu_orientation;
            s.imu_angular_velocity_rad_s = old.imu_angular_velocity_rad_s;
            s.imu_acceleration_m_s2 = old.imu_acceleration_m_s2;
        }
        s
    }
}

impl core::fmt::Debug for Simulator {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Simulator").finish_non_exhaustive()
    }
}
