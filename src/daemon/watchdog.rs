//! The watchdog: detects the conditions under which the robot must not go on moving.
//!
//! Checked every tick, each a bit of [`crate::ipc::fault`]: stale IMU or joint data (older than
//! [`WatchdogLimits::stale_s`], or never received within [`WatchdogLimits::startup_s`]), NaN or
//! infinite sensor values, a streak of loop overruns, a leg out of reach for too long during a
//! motion ([`crate::engine::IkReport::unreachable`]: more than a quarter of its length from its
//! target), a leg joint not following its goal (stalled, blocked, or a frozen encoder: the
//! measured angle stays more than [`WatchdogLimits::tracking_error_rad`] from the goal for
//! [`WatchdogLimits::tracking_s`] while the servos are stiff), and a failed backend. What to do
//! about a fault is the supervisor's business; the watchdog only reports.
//!
//! Units: s and rad in the limits, ns on the daemon clock in the checks.
//!
//! RT contract: [`Watchdog::check`] allocates nothing, takes no locks, never panics.

use crate::io::RobotState;
use crate::ipc::fault;
use crate::joints::{JointArray, Limb, Role};

/// Thresholds of the watchdog (`[watchdog]` in the daemon configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WatchdogLimits {
    /// Sensor data older than this is stale, s (default 0.02).
    pub stale_s: f64,
    /// The first sensor data must arrive within this time after start, s (default 2).
    pub startup_s: f64,
    /// Consecutive ticks that overran before it is a fault (default 10).
    pub overrun_streak: u32,
    /// Time the IK may stay out of reach during a motion, s (default
    /// [`crate::engine::IK_UNREACHABLE_LIMIT_S`], 1.0).
    pub ik_unreachable_s: f64,
    /// Goal–measurement difference that counts as not following, rad (default 0.6).
    pub tracking_error_rad: f64,
    /// Time a joint may not follow before it is a fault, s (default 0.4).
    pub tracking_s: f64,
}

impl Default for WatchdogLimits {
    fn default() -> Self {
        WatchdogLimits {
            stale_s: 0.02,
            startup_s: 2.0,
            overrun_streak: 10,
            ik_unreachable_s: crate::engine::IK_UNREACHABLE_LIMIT_S,
            tracking_error_rad: 0.6,
            tracking_s: 0.4,
        }
    }
}

/// What the watchdog looks at in one tick, besides the sensor state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickFacts<'a> {
    /// Daemon clock, ns since start.
    pub now_ns: u64,
    /// Consecutive overrunning ticks so far.
    pub overrun_streak: u32,
    /// Whether the backend has failed.
    pub io_failed: bool,
    /// Whether a motion is running (IK and tracking checks apply).
    pub moving: bool,
    /// Whether the IK missed its targets this tick.
    pub ik_unreachable: bool,
    /// The goals sent in the previous tick, with their stiffness scale.
    pub goals_rad: &'a JointArray<f64>,
    /// Stiffness scale of those goals.
    pub stiffness: f64,
}

/// Running state of the watchdog's timed checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Watchdog {
    limits: WatchdogLimits,
    ik_unreachable_since_ns: Option<u64>,
    tracking_since_ns: Option<u64>,
    worst_tracking: Option<(Role, f64)>,
}

fn ns(s: f64) -> u64 {
    (s * 1e9) as u64
}

impl Watchdog {
    /// A watchdog with `limits`.
    pub fn new(limits: WatchdogLimits) -> Watchdog {
        Watchdog {
            limits,
            ik_unreachable_since_ns: None,
            tracking_since_ns: None,
            worst_tracking: None,
        }
    }

    /// The limits in force.
    pub fn limits(&self) -> &WatchdogLimits {
        &self.limits
    }

    /// The joint that did not follow and by how much, rad, when [`fault::JOINT_TRACKING`] was
    /// last raised.
    pub fn worst_tracking(&self) -> Option<(Role, f64)> {
        self.worst_tracking
    }

    /// The fault bits this tick shows.
    pub fn check(&mut self, state: &RobotState, facts: &TickFacts<'_>) -> u32 {
        let mut faults = 0;
        let stale = ns(self.limits.stale_s);
        let fresh = |stamp_ns: u64| {
            if stamp_ns == 0 {
                facts.now_ns < ns(self.limits.startup_s)
            } else {
                facts.now_ns.saturating_sub(stamp_ns) <= stale
            }
        };
        if !fresh(state.imu_t_ns) {
            faults |= fault::STALE_IMU;
        }
        if !fresh(state.joints_t_ns) {
            faults |= fault::STALE_JOINTS;
        }
        if !state.is_finite() {
            faults |= fault::NON_FINITE_INPUT;
        }
        if facts.overrun_streak >= self.limits.overrun_streak {
            faults |= fault::OVERRUNS;
        }
        if facts.io_failed {
            faults |= fault::IO;
        }
        self.ik_unreachable_since_ns = if facts.moving && facts.ik_unreachable {
            self.ik_unreachable_since_ns.or(Some(facts.now_ns))
        } else {
            None
        };
        if self
            .ik_unreachable_since_ns
            .is_some_and(|t| facts.now_ns - t >= ns(self.limits.ik_unreachable_s))
        {
            faults |= fault::IK_UNREACHABLE;
        }
        let worst = worst_tracking(state, facts.goals_rad);
        let lagging = facts.stiffness >= 0.99
            && state.joints_t_ns != 0
            && worst.is_some_and(|(_, e)| e > self.limits.tracking_error_rad);
        self.tracking_since_ns = if lagging {
            self.tracking_since_ns.or(Some(facts.now_ns))
        } else {
            None
        };
        if self
            .tracking_since_ns
            .is_some_and(|t| facts.now_ns - t >= ns(self.limits.tracking_s))
        {
            faults |= fault::JOINT_TRACKING;
            self.worst_tracking = worst;
        }
        faults
    }
}

/// The leg joint farthest from its goal (NaN measurements are the NaN check's business). Arms
/// and head are left out: they swing freely and fast in the push-up phases and may lag far
/// behind their goals without harm, while the legs carry the robot.
fn worst_tracking(state: &RobotState, goals_rad: &JointArray<f64>) -> Option<(Role, f64)> {
    let mut worst: Option<(Role, f64)> = None;
    for &r in Limb::LeftLeg.roles().iter().chain(Limb::RightLeg.roles()) {
        let e = (state.joints_rad[r] - goals_rad[r]).abs();
        if e.is_finite() && worst.is_none_or(|(_, w)| e > w) {
            worst = Some((r, e));
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh_state(now_ns: u64) -> RobotState {
        RobotState {
            joints_t_ns: now_ns,
            imu_t_ns: now_ns,
            ..RobotState::default()
        }
    }

    fn facts(now_ns: u64, goals: &JointArray<f64>) -> TickFacts<'_> {
        TickFacts {
            now_ns,
            overrun_streak: 0,
            io_failed: false,
            moving: true,
            ik_unreachable: false,
            goals_rad: goals,
            stiffness: 1.0,
        }
    }

    #[test]
    fn healthy_input_raises_nothing() {
        let goals = JointArray::splat(0.0);
        let mut w = Watchdog::new(WatchdogLimits::default());
        for k in 1..100u64 {
            let now = k * 2_000_000;
            assert_eq!(w.check(&fresh_state(now), &facts(now, &goals)), 0);
        }
    }

    #[test]
    fn stale_imu_is_reported_after_the_limit() {
        let goals = JointArray::splat(0.0);
        let mut w = Watchdog::new(WatchdogLimits::default());
        let mut s = fresh_state(1_000_000_000);
        assert_eq!(w.check(&s, &facts(1_019_000_000, &goals)), 0);
        s.joints_t_ns = 1_021_000_000;
        assert_eq!(w.check(&s, &facts(1_021_000_000, &goals)), fault::STALE_IMU);
    }

    #[test]
    fn no_data_is_stale_only_after_startup() {
        let goals = JointArray::splat(0.0);
        let mut w = Watchdog::new(WatchdogLimits::default());
        let s = RobotState::default();
        assert_eq!(w.check(&s, &facts(1_000_000_000, &goals)), 0);
        assert_eq!(
            w.check(&s, &facts(2_100_000_000, &goals)),
            fault::STALE_IMU | fault::STALE_JOINTS
        );
    }

    #[test]
    fn nan_is_reported_at_once() {
        let goals = JointArray::splat(0.0);
        let mut w = Watchdog::new(WatchdogLimits::default());
        let mut s = fresh_state(5);
        s.joints_rad[Role::RKnee] = f64::NAN;
        assert_eq!(w.check(&s, &facts(5, &goals)), fault::NON_FINITE_INPUT);
    }

    #[test]
    fn a_joint_that_does_not_follow_is_reported_after_its_time() {
        let mut goals = JointArray::splat(0.0);
        goals[Role::LKnee] = 1.0;
        let mut w = Watchdog::new(WatchdogLimits::default());
        let mut raised_at = None;
        for k in 1..400u64 {
            let now = k * 2_000_000;
            if w.check(&fresh_state(now), &facts(now, &goals)) & fault::JOINT_TRACKING != 0 {
                raised_at = raised_at.or(Some(now));
            }
        }
        assert_eq!(raised_at, Some(2_000_000 + 400_000_000));
        assert_eq!(w.worst_tracking().map(|(r, _)| r), Some(Role::LKnee));
    }

    #[test]
    fn a_limp_robot_is_not_a_tracking_fault() {
        let mut goals = JointArray::splat(0.0);
        goals[Role::LKnee] = 1.0;
        let mut w = Watchdog::new(WatchdogLimits::default());
        for k in 1..400u64 {
            let now = k * 2_000_000;
            let f = TickFacts {
                stiffness: 0.0,
                ..facts(now, &goals)
            };
            assert_eq!(w.check(&fresh_state(now), &f), 0);
        }
    }

    #[test]
    fn overrun_streaks_and_ik_are_reported() {
        let goals = JointArray::splat(0.0);
        let mut w = Watchdog::new(WatchdogLimits::default());
        let f = TickFacts {
            overrun_streak: 10,
            ..facts(7, &goals)
        };
        assert_eq!(w.check(&fresh_state(7), &f), fault::OVERRUNS);
        // Unreachable from the first tick (2 ms) on: a fault once the limit has passed, not before.
        let limit_ticks = (WatchdogLimits::default().ik_unreachable_s / 0.002).round() as u64;
        let mut raised_at = None;
        for k in 1..=limit_ticks + 50 {
            let now = k * 2_000_000;
            let f = TickFacts {
                ik_unreachable: true,
                ..facts(now, &goals)
            };
            let raised = w.check(&fresh_state(now), &f);
            if raised != 0 && raised_at.is_none() {
                assert_eq!(raised, fault::IK_UNREACHABLE);
                raised_at = Some(k);
            }
        }
        assert_eq!(raised_at, Some(limit_ticks + 1));
    }
}
