//! The daemon clock: ns since the daemon started, on `CLOCK_MONOTONIC`, optionally slowed.
//!
//! Every stamp in the daemon (sensor samples, telemetry, status) is on this clock, which starts
//! at 1 ns so that 0 can mean "never". The real-time loop's deadlines ([`super::rt::Ticker`])
//! are raw `CLOCK_MONOTONIC`; [`Clock::since_start_ns`] and [`Clock::wall_ns`] convert.
//!
//! A *slowed* clock ([`Clock::start_slowed`], the daemon's `[daemon] clock_slowdown`, the
//! virtual robot's `--clock-slowdown`) runs `slowdown` times slower than real time: one clock
//! second takes `slowdown` wall seconds. It exists for test stands whose simulated robot cannot
//! keep real-time pace (the CAN tests in a software-emulated VM): when the daemon and the
//! virtual robot both run on the same slowed time, every duration they measure (loop period,
//! watchdog limits, motion timing, physics steps) keeps its meaning. Never on a real robot.
//!
//! RT contract: reading the clock allocates nothing, takes no locks, never panics.

use std::time::Duration;

use super::rt::now_ns;

/// The largest slowdown a clock accepts.
pub const MAX_SLOWDOWN: u32 = 100;

/// The daemon clock (cheap to copy: every thread holds its own copy).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Clock {
    /// `CLOCK_MONOTONIC` at the start, minus `slowdown` ns (so that the clock starts at 1).
    epoch_ns: u64,
    /// Wall ns per clock ns (1: real time).
    slowdown: u32,
}

impl Clock {
    /// A real-time clock starting now.
    pub fn start() -> Clock {
        Clock::start_slowed(1)
    }

    /// A clock starting now that runs `slowdown` times slower than real time (clamped to
    /// 1..=[`MAX_SLOWDOWN`]).
    pub fn start_slowed(slowdown: u32) -> Clock {
        let slowdown = slowdown.clamp(1, MAX_SLOWDOWN);
        Clock {
            epoch_ns: now_ns().saturating_sub(u64::from(slowdown)),
            slowdown,
        }
    }

    /// Wall ns per clock ns (1 for real time).
    pub fn slowdown(&self) -> u32 {
        self.slowdown
    }

    /// Now, ns since the start (≥ 1).
    pub fn now_ns(&self) -> u64 {
        self.since_start_ns(now_ns())
    }

    /// A raw `CLOCK_MONOTONIC` time on this clock, ns (saturating at 0 before the start).
    pub fn since_start_ns(&self, monotonic_ns: u64) -> u64 {
        monotonic_ns.saturating_sub(self.epoch_ns) / u64::from(self.slowdown)
    }

    /// The wall time a clock duration takes, ns.
    pub fn wall_ns(&self, clock_ns: u64) -> u64 {
        clock_ns.saturating_mul(u64::from(self.slowdown))
    }

    /// Sleeps until the clock reads `t_ns` (returns at once if it already does). Not for the
    /// real-time loop, which sleeps in [`super::rt::Ticker::wait`].
    pub fn sleep_until(&self, t_ns: u64) {
        let now = self.now_ns();
        if t_ns > now {
            std::thread::sleep(Duration::from_nanos(self.wall_ns(t_ns - now)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_near_one_and_never_goes_back() {
        let c = Clock::start();
        let a = c.now_ns();
        let b = c.now_ns();
        assert!(a >= 1 && b >= a);
        assert_eq!(c.since_start_ns(0), 0);
        assert_eq!(c.slowdown(), 1);
    }

    #[test]
    fn a_slowed_clock_runs_slower_by_its_factor() {
        let c = Clock::start_slowed(10);
        assert_eq!(c.slowdown(), 10);
        assert!(c.now_ns() >= 1);
        // 50 ms of wall time are 5 ms on the clock.
        let t0 = c.since_start_ns(c.epoch_ns + 1_000_000_000);
        let t1 = c.since_start_ns(c.epoch_ns + 1_050_000_000);
        assert_eq!(t1 - t0, 5_000_000);
        assert_eq!(c.wall_ns(2_000_000), 20_000_000);
        let before = now_ns();
        c.sleep_until(c.now_ns() + 1_000_000);
        assert!(
            now_ns() - before >= 10_000_000,
            "1 ms of clock time sleeps 10 ms"
        );
    }

    #[test]
    fn the_slowdown_is_clamped() {
        assert_eq!(Clock::start_slowed(0).slowdown(), 1);
        assert_eq!(Clock::start_slowed(1000).slowdown(), MAX_SLOWDOWN);
    }
}
