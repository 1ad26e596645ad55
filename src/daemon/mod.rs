//! uprightd, the stand-up daemon: configuration, real-time loop, state machine, watchdog,
//! flight recorder and systemd integration.
//!
//! - [`config`]: the TOML configuration, validated all at once.
//! - [`rt`]: real-time setup (mlockall, SCHED_FIFO, affinity, timer slack), the absolute-deadline
//!   [`rt::Ticker`] and the wake-up latency statistics.
//! - [`clock`]: the daemon clock every stamp is on.
//! - [`watchdog`] and [`supervisor`]: what is wrong, and what to do about it.
//! - [`recorder`]: the flight recorder.
//! - [`notify`]: `sd_notify` for systemd.
//! - [`runner`]: the loop that ties them to a [`crate::io::RobotIo`] and the IPC ports.

pub mod clock;
pub mod config;
pub mod notify;
pub mod recorder;
pub mod rt;
pub mod runner;
pub mod supervisor;
pub mod watchdog;
