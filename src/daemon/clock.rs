//! The daemon clock: ns since the daemon started, on `CLOCK_MONOTONIC`.
//!
//! Every stamp in the daemon (sensor samples, telemetry, status) is on this clock, which starts
//! at 1 ns so that 0 can mean "never". The real-time loop's deadlines ([`super::rt::Ticker`])
//! are raw `CLOCK_MONOTONIC`; [`Clock::since_start_ns`] converts.
//!
//! RT contract: reading the clock allocates nothing, takes no locks, never panics.

use super::rt::now_ns;

/// The daemon clock (cheap to copy: every thread holds its own copy).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Clock {
    /// `CLOCK_MONOTONIC` at the start, minus 1 ns.
    epoch_ns: u64,
}

impl Clock {
    /// A clock starting now.
    pub fn start() -> Clock {
        Clock {
            epoch_ns: now_ns().saturating_sub(1),
        }
    }

    /// Now, ns since the start (≥ 1).
    pub fn now_ns(&self) -> u64 {
        self.since_start_ns(now_ns())
    }

    /// A raw `CLOCK_MONOTONIC` time on this clock, ns (saturating at 0 before the start).
    pub fn since_start_ns(&self, monotonic_ns: u64) -> u64 {
        monotonic_ns.saturating_sub(self.epoch_ns)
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
    }
}
