//! Real-time setup and the fixed-rate loop clock of the daemon's control thread.
//!
//! - [`RtSettings`] / [`apply`]: lock memory (`mlockall`), SCHED_FIFO, CPU affinity and timer
//!   slack for the *calling* thread (memory locking is process-wide). Each step is reported in an
//!   [`RtStatus`]; a denied step never aborts, the daemon logs [`RtStatus`]'s lines and runs on.
//! - [`Ticker`]: absolute deadlines `first + k·period` on CLOCK_MONOTONIC, slept to with
//!   `clock_nanosleep(TIMER_ABSTIME)`. An overrun is counted and the missed deadlines are skipped
//!   (the next deadline is the first one in the future): no catch-up bursts, no drift.
//! - [`LoopStats`]: allocation-free wake-up latency histogram, overrun counts and the current
//!   overrun streak for a watchdog.
//!
//! # Units
//! All times are `u64` nanoseconds (`_ns`) on CLOCK_MONOTONIC, as returned by [`now_ns`]. A
//! wake-up latency is "woke − deadline": the delay the scheduler and timer added, not the time
//! the loop body took.
//!
//! # RT contract
//! [`Ticker::wait`], [`now_ns`], [`LoopStats::record`] and [`LoopStats::percentile_ns`] allocate
//! nothing, take no locks and never panic; `wait` blocks only in `clock_nanosleep` (retried on
//! EINTR). [`apply`] and [`RtSettings::validate`] are setup calls: call them once on the loop
//! thread before the first [`Ticker::wait`].
//!
//! # Config
//! [`RtSettings`] carries the daemon's `[rt]` keys: `fifo_priority`, `cpu`, `lock_memory`,
//! `timer_slack_ns`; [`RtSettings::validate`] checks them before [`apply`].
//!
//! # Failure behaviour
//! [`RtSettings::validate`] names the bad field and value ([`RtSettingsError`]). [`apply`] never
//! fails: each step is [`Step::Applied`], [`Step::NotRequested`] or [`Step::Denied`] with the
//! errno (EPERM without `LimitRTPRIO`/CAP_SYS_NICE, ENOMEM/EPERM without `LimitMEMLOCK`, EINVAL
//! for a CPU outside the cgroup's cpuset). The loop then runs with whatever was granted.
//! If `clock_nanosleep` fails with anything but EINTR (it cannot with a valid deadline) `wait`
//! returns at once and reports the latency it measured.

use core::fmt;

use nix::errno::Errno;
use nix::sched::{CpuSet, sched_getaffinity, sched_setaffinity};
use nix::sys::mman::{MlockAllFlags, mlockall};
use nix::sys::prctl::set_timerslack;
use nix::sys::time::TimeSpec;
use nix::time::{ClockId, ClockNanosleepFlags, clock_gettime, clock_nanosleep};
use nix::unistd::Pid;
use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
};

/// Lowest SCHED_FIFO priority.
pub const FIFO_PRIORITY_MIN: u8 = 1;
/// Highest SCHED_FIFO priority (the unit's `LimitRTPRIO=95` caps what an unprivileged daemon gets).
pub const FIFO_PRIORITY_MAX: u8 = 99;

/// [`RtStatus::flags`] bit: `mlockall(MCL_CURRENT | MCL_FUTURE)` applied.
pub const RT_MLOCKALL: u32 = 1 << 0;
/// [`RtStatus::flags`] bit: the loop thread runs SCHED_FIFO.
pub const RT_SCHED_FIFO: u32 = 1 << 1;
/// [`RtStatus::flags`] bit: the loop thread is pinned to one CPU.
pub const RT_AFFINITY: u32 = 1 << 2;
/// [`RtStatus::flags`] bit: the loop thread's timer slack was set.
pub const RT_TIMER_SLACK: u32 = 1 << 3;

const NS_PER_S: u64 = 1_000_000_000;

/// What to ask of the kernel for the loop thread. `Default` asks for nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RtSettings {
    /// SCHED_FIFO priority of the loop thread, `1..=99`; `None` keeps normal scheduling.
    pub fifo_priority: Option<u8>,
    /// CPU index to pin the loop thread to; `None` leaves the affinity alone.
    pub cpu: Option<usize>,
    /// Lock all current and future pages of the process (`mlockall(MCL_CURRENT | MCL_FUTURE)`).
    pub lock_memory: bool,
    /// Timer slack of the loop thread, ns (`prctl(PR_SET_TIMERSLACK)`; the kernel default is
    /// 50 µs for normal threads, `Some(0)` resets to it, SCHED_FIFO threads get none anyway).
    pub timer_slack_ns: Option<u64>,
}

/// A bad [`RtSettings`] field, named with its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RtSettingsError {
    /// `fifo_priority` is outside `1..=99`.
    #[error(
        "rt.fifo_priority = {0}: must be in {FIFO_PRIORITY_MIN}..={FIFO_PRIORITY_MAX} (or unset for normal scheduling)"
    )]
    FifoPriority(u8),
    /// `cpu` is not one of the CPUs this process may run on.
    #[error("rt.cpu = {cpu}: not an available CPU (this process may run on {available} CPUs)")]
    Cpu {
        /// The requested CPU index.
        cpu: usize,
        /// How many CPUs the process's affinity mask allows.
        available: usize,
    },
}

impl RtSettings {
    /// Checks the settings against their ranges and this machine: the priority must be in
    /// `1..=99` and the CPU in the process's affinity mask (so below the number of available
    /// CPUs). Returns the first bad field.
    pub fn validate(&self) -> Result<(), RtSettingsError> {
        let allowed = sched_getaffinity(Pid::from_raw(0)).ok();
        let is_available = |cpu: usize| match &allowed {
            Some(set) => set.is_set(cpu).unwrap_or(false),
            None => cpu < available_parallelism(),
        };
        let available = match &allowed {
            Some(set) => (0..CpuSet::count())
                .filter(|&c| set.is_set(c).unwrap_or(false))
                .count(),
            None => available_parallelism(),
        };
        self.validate_with(is_available, available)
    }

    /// [`Self::validate`] with the available CPUs given (for tests).
    fn validate_with(
        &self,
        is_available: impl Fn(usize) -> bool,
        available: usize,
    ) -> Result<(), RtSettingsError> {
        if let Some(p) = self.fifo_priority
            && !(FIFO_PRIORITY_MIN..=FIFO_PRIORITY_MAX).contains(&p)
        {
            return Err(RtSettingsError::FifoPriority(p));
        }
        if let Some(cpu) = self.cpu
            && !is_available(cpu)
        {
            return Err(RtSettingsError::Cpu { cpu, available });
        }
        Ok(())
    }
}

fn available_parallelism() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Outcome of one real-time setup step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// The settings did not ask for it.
    NotRequested,
    /// The kernel granted it.
    Applied,
    /// The kernel refused it with this errno; the daemon runs on without it.
    Denied(Errno),
}

impl Step {
    fn from_result(requested: bool, result: impl FnOnce() -> Result<(), Errno>) -> Step {
        if !requested {
            return Step::NotRequested;
        }
        match result() {
            Ok(()) => Step::Applied,
            Err(e) => Step::Denied(e),
        }
    }

    /// Whether the step was applied.
    pub fn is_applied(self) -> bool {
        self == Step::Applied
    }
}

/// What [`apply`] achieved, step by step, with the settings it was given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RtStatus {
    /// The settings that were applied.
    pub settings: RtSettings,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)`.
    pub mlockall: Step,
    /// SCHED_FIFO at `settings.fifo_priority` for the calling thread.
    pub sched_fifo: Step,
    /// Calling thread pinned to `settings.cpu`.
    pub affinity: Step,
    /// Calling thread's timer slack set to `settings.timer_slack_ns`.
    pub timer_slack: Step,
}

impl RtStatus {
    /// Bit set of the applied steps: [`RT_MLOCKALL`], [`RT_SCHED_FIFO`], [`RT_AFFINITY`],
    /// [`RT_TIMER_SLACK`].
    pub fn flags(&self) -> u32 {
        self.bits(Step::is_applied)
    }

    /// Bit set of the requested steps (applied or denied), same bits as [`RtStatus::flags`].
    pub fn requested_flags(&self) -> u32 {
        self.bits(|step| step != Step::NotRequested)
    }

    /// Bit set of the steps for which `pick` holds.
    fn bits(&self, pick: impl Fn(Step) -> bool) -> u32 {
        [
            (self.mlockall, RT_MLOCKALL),
            (self.sched_fifo, RT_SCHED_FIFO),
            (self.affinity, RT_AFFINITY),
            (self.timer_slack, RT_TIMER_SLACK),
        ]
        .iter()
        .filter(|(step, _)| pick(*step))
        .fold(0, |flags, (_, bit)| flags | bit)
    }

    /// Whether any requested step was denied.
    pub fn any_denied(&self) -> bool {
        [
            self.mlockall,
            self.sched_fifo,
            self.affinity,
            self.timer_slack,
        ]
        .iter()
        .any(|s| matches!(s, Step::Denied(_)))
    }

    /// One human-readable line per step, in the order [`apply`] runs them, e.g.
    /// `sched_fifo: denied (EPERM): running with normal scheduling`.
    pub fn describe(&self) -> [StepLine; 4] {
        [
            StepLine {
                status: *self,
                which: Which::Mlockall,
            },
            StepLine {
                status: *self,
                which: Which::Affinity,
            },
            StepLine {
                status: *self,
                which: Which::TimerSlack,
            },
            StepLine {
                status: *self,
                which: Which::SchedFifo,
            },
        ]
    }
}

impl fmt::Display for RtStatus {
    /// The four [`RtStatus::describe`] lines, separated by newlines.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c, d] = self.describe();
        write!(f, "{a}\n{b}\n{c}\n{d}")
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Which {
    Mlockall,
    SchedFifo,
    Affinity,
    TimerSlack,
}

/// One line of [`RtStatus::describe`]: formats with `Display`, allocation-free.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepLine {
    status: RtStatus,
    which: Which,
}

impl StepLine {
    /// The step's name: `mlockall`, `sched_fifo`, `affinity` or `timer_slack`.
    pub fn name(&self) -> &'static str {
        match self.which {
            Which::Mlockall => "mlockall",
            Which::SchedFifo => "sched_fifo",
            Which::Affinity => "affinity",
            Which::TimerSlack => "timer_slack",
        }
    }

    /// The step's outcome.
    pub fn step(&self) -> Step {
        match self.which {
            Which::Mlockall => self.status.mlockall,
            Which::SchedFifo => self.status.sched_fifo,
            Which::Affinity => self.status.affinity,
            Which::TimerSlack => self.status.timer_slack,
        }
    }
}

impl fmt::Display for StepLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.status.settings;
        write!(f, "{}: ", self.name())?;
        match (self.step(), self.which) {
            (Step::NotRequested, _) => write!(f, "not requested"),
            (Step::Applied, Which::Mlockall) => write!(f, "applied (current and future pages)"),
            (Step::Applied, Which::SchedFifo) => {
                write!(f, "applied (priority {})", s.fifo_priority.unwrap_or(0))
            }
            (Step::Applied, Which::Affinity) => write!(f, "applied (CPU {})", s.cpu.unwrap_or(0)),
            (Step::Applied, Which::TimerSlack) => {
                write!(f, "applied ({} ns)", s.timer_slack_ns.unwrap_or(0))
            }
            (Step::Denied(e), which) => {
                let consequence = match which {
                    Which::Mlockall => "memory not locked, page faults may delay the loop",
                    Which::SchedFifo => "running with normal scheduling",
                    Which::Affinity => "loop thread not pinned, it may run on any CPU",
                    Which::TimerSlack => "keeping the default timer slack",
                };
                write!(f, "denied ({e:?}): {consequence}")
            }
        }
    }
}

/// Applies `settings` to the calling thread (memory locking to the whole process), in this
/// order: mlockall, affinity, timer slack, SCHED_FIFO. Never fails: a refused step is
/// [`Step::Denied`] and the others are still tried. Call [`RtSettings::validate`] first; an
/// out-of-range priority or CPU is reported here as `Denied(EINVAL)`.
pub fn apply(settings: &RtSettings) -> RtStatus {
    let mlockall = Step::from_result(settings.lock_memory, || {
        mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE)
    });
    let affinity = match settings.cpu {
        None => Step::NotRequested,
        Some(cpu) => Step::from_result(true, || {
            let mut set = CpuSet::new();
            set.set(cpu)?;
            sched_setaffinity(Pid::from_raw(0), &set)
        }),
    };
    let timer_slack = match settings.timer_slack_ns {
        None => Step::NotRequested,
        Some(ns) => Step::from_result(true, || {
            let ns = nix::libc::c_ulong::try_from(ns).map_err(|_| Errno::EINVAL)?;
            set_timerslack(ns)
        }),
    };
    let sched_fifo = match settings.fifo_priority {
        None => Step::NotRequested,
        Some(p) => Step::from_result(true, || set_fifo(p)),
    };
    RtStatus {
        settings: *settings,
        mlockall,
        sched_fifo,
        affinity,
        timer_slack,
    }
}

/// SCHED_FIFO at exactly `priority` for the calling thread (for a real-time policy
/// thread-priority passes a cross-platform value through unscaled).
fn set_fifo(priority: u8) -> Result<(), Errno> {
    if !(FIFO_PRIORITY_MIN..=FIFO_PRIORITY_MAX).contains(&priority) {
        return Err(Errno::EINVAL);
    }
    let value = ThreadPriorityValue::try_from(priority).map_err(|_| Errno::EINVAL)?;
    thread_priority::set_thread_priority_and_policy(
        thread_priority::thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| match e {
        thread_priority::Error::OS(errno) => Errno::from_raw(errno),
        _ => Errno::EINVAL,
    })
}

/// CLOCK_MONOTONIC now, ns. Allocation-free; returns 0 if the clock cannot be read (it always
/// can on Linux).
pub fn now_ns() -> u64 {
    clock_gettime(ClockId::CLOCK_MONOTONIC).map_or(0, timespec_to_ns)
}

fn timespec_to_ns(ts: TimeSpec) -> u64 {
    let s = u64::try_from(ts.tv_sec()).unwrap_or(0);
    let ns = u64::try_from(ts.tv_nsec()).unwrap_or(0);
    s.saturating_mul(NS_PER_S).saturating_add(ns)
}

fn ns_to_timespec(ns: u64) -> TimeSpec {
    // Seconds of a u64 ns count fit any time_t (< 2^35); nanoseconds are < 10^9.
    let s = nix::libc::time_t::try_from(ns / NS_PER_S).unwrap_or(nix::libc::time_t::MAX);
    let sub = nix::libc::c_long::try_from(ns % NS_PER_S).unwrap_or(0);
    TimeSpec::new(s, sub)
}

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (absolute), retrying on EINTR.
fn sleep_until(deadline_ns: u64) {
    let ts = ns_to_timespec(deadline_ns);
    loop {
        match clock_nanosleep(
            ClockId::CLOCK_MONOTONIC,
            ClockNanosleepFlags::TIMER_ABSTIME,
            &ts,
        ) {
            Err(Errno::EINTR) => continue,
            // Ok, or an error that retrying cannot fix: return and let the caller measure.
            _ => return,
        }
    }
}

/// What one [`Ticker::wait`] saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Wake {
    /// The deadline slept to, ns (CLOCK_MONOTONIC, on the ticker's grid).
    pub deadline_ns: u64,
    /// When the thread woke, ns (CLOCK_MONOTONIC).
    pub woke_ns: u64,
    /// `woke_ns − deadline_ns`, ns (0 if the clock read below the deadline).
    pub latency_ns: u64,
    /// Whole periods missed before this wait: deadlines the loop was already past when it
    /// called [`Ticker::wait`], skipped without a tick.
    pub skipped: u32,
}

/// Fixed-rate loop clock on absolute CLOCK_MONOTONIC deadlines `first + k·period`.
///
/// ```no_run
/// use upright::daemon::rt::{LoopStats, Ticker};
/// let mut ticker = Ticker::new(2_000_000); // 500 Hz
/// let mut stats = LoopStats::new();
/// loop {
///     let wake = ticker.wait();
///     stats.record(&wake);
///     // ... one control tick ...
/// #   break;
/// }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ticker {
    period_ns: u64,
    first_ns: u64,
    next_ns: u64,
}

impl Ticker {
    /// A ticker whose first deadline is now + `period_ns` (a period of 0 is taken as 1 ns).
    /// Create it just before the loop: deadlines passed before the first [`Ticker::wait`] count
    /// as skipped.
    pub fn new(period_ns: u64) -> Ticker {
        let period_ns = period_ns.max(1);
        let first_ns = now_ns().saturating_add(period_ns);
        Ticker {
            period_ns,
            first_ns,
            next_ns: first_ns,
        }
    }

    /// The period, ns.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The first deadline of the grid, ns (CLOCK_MONOTONIC).
    pub fn first_deadline_ns(&self) -> u64 {
        self.first_ns
    }

    /// The deadline the next [`Ticker::wait`] sleeps to unless the loop is already past it, ns.
    pub fn next_deadline_ns(&self) -> u64 {
        self.next_ns
    }

    /// Sleeps to the next deadline and returns what happened. If the loop is already past one
    /// or more deadlines they are skipped (counted in [`Wake::skipped`]) and the wait is to the
    /// first deadline in the future, still on the original grid. Allocation-free, never panics.
    pub fn wait(&mut self) -> Wake {
        let (deadline_ns, skipped) = skip_missed(self.next_ns, now_ns(), self.period_ns);
        sleep_until(deadline_ns);
        let woke_ns = now_ns();
        self.next_ns = deadline_ns.saturating_add(self.period_ns);
        Wake {
            deadline_ns,
            woke_ns,
            latency_ns: woke_ns.saturating_sub(deadline_ns),
            skipped,
        }
    }
}

/// The deadline to sleep to and the number of deadlines skipped: `(next, 0)` if `now` is not past
/// `next`, else the first grid point `next + k·period` strictly after `now` and `k`, the number
/// of deadlines missed (saturating at `u32::MAX`).
fn skip_missed(next_ns: u64, now_ns: u64, period_ns: u64) -> (u64, u32) {
    if now_ns <= next_ns {
        return (next_ns, 0);
    }
    let period_ns = period_ns.max(1);
    let missed = ((now_ns - next_ns) / period_ns).saturating_add(1);
    let deadline = next_ns.saturating_add(missed.saturating_mul(period_ns));
    (deadline, u32::try_from(missed).unwrap_or(u32::MAX))
}

/// Sub-buckets per power of two in the [`LoopStats`] histogram (3 bits of mantissa).
const SUB_BITS: u32 = 3;
const SUB: u64 = 1 << SUB_BITS;
/// Latencies at or above this are counted in the overflow bucket, ns (2^30 ns ≈ 1.07 s).
pub const HISTOGRAM_MAX_NS: u64 = 1 << 30;
/// Number of histogram buckets: exact below 16 ns, then 8 per power of two up to
/// [`HISTOGRAM_MAX_NS`], plus one overflow bucket.
pub const HISTOGRAM_BUCKETS: usize = (30 - SUB_BITS as usize + 1) * SUB as usize + 1;
const OVERFLOW: usize = HISTOGRAM_BUCKETS - 1;

/// Histogram bucket of a latency, ns.
fn bucket(latency_ns: u64) -> usize {
    if latency_ns >= HISTOGRAM_MAX_NS {
        return OVERFLOW;
    }
    if latency_ns < 2 * SUB {
        return latency_ns as usize;
    }
    let shift = (63 - latency_ns.leading_zeros()) - SUB_BITS;
    shift as usize * SUB as usize + (latency_ns >> shift) as usize
}

/// Inclusive range `(low, high)` of histogram bucket `index`, ns; the overflow bucket is
/// `(HISTOGRAM_MAX_NS, u64::MAX)`.
pub fn bucket_range_ns(index: usize) -> (u64, u64) {
    if index >= OVERFLOW {
        return (HISTOGRAM_MAX_NS, u64::MAX);
    }
    let i = index as u64;
    if i < 2 * SUB {
        return (i, i);
    }
    let shift = i / SUB - 1;
    let mantissa = i % SUB + SUB;
    (mantissa << shift, ((mantissa + 1) << shift) - 1)
}

/// Wake-up latency statistics of a loop: fixed size (one array, no heap), allocation-free.
///
/// The histogram is log-linear: exact below 16 ns, then 8 buckets per power of two, so a bucket
/// spans at most 1/8 (12.5 %) of its lower edge, up to [`HISTOGRAM_MAX_NS`] (≈ 1.07 s); longer
/// latencies go to an overflow bucket. [`LoopStats::percentile_ns`] returns the upper edge of
/// the bucket holding the percentile, capped at the worst latency seen: it never under-reports
/// and over-reports by at most one bucket (≤ 12.5 %, e.g. ≤ 8 µs at 64 µs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopStats {
    ticks: u64,
    overruns: u64,
    overrun_ticks: u64,
    streak: u32,
    worst_latency_ns: u64,
    histogram: [u64; HISTOGRAM_BUCKETS],
}

impl Default for LoopStats {
    fn default() -> Self {
        Self::new()
    }
}

impl LoopStats {
    /// Empty statistics.
    pub const fn new() -> LoopStats {
        LoopStats {
            ticks: 0,
            overruns: 0,
            overrun_ticks: 0,
            streak: 0,
            worst_latency_ns: 0,
            histogram: [0; HISTOGRAM_BUCKETS],
        }
    }

    /// Counts one wake-up. Allocation-free, never panics (counters saturate).
    pub fn record(&mut self, wake: &Wake) {
        self.ticks = self.ticks.saturating_add(1);
        self.overruns = self.overruns.saturating_add(u64::from(wake.skipped));
        if wake.skipped > 0 {
            self.overrun_ticks = self.overrun_ticks.saturating_add(1);
            self.streak = self.streak.saturating_add(1);
        } else {
            self.streak = 0;
        }
        self.worst_latency_ns = self.worst_latency_ns.max(wake.latency_ns);
        if let Some(count) = self.histogram.get_mut(bucket(wake.latency_ns)) {
            *count = count.saturating_add(1);
        }
    }

    /// Forgets everything recorded.
    pub fn reset(&mut self) {
        *self = LoopStats::new();
    }

    /// Wake-ups recorded.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Periods skipped in all (sum of [`Wake::skipped`]).
    pub fn overruns(&self) -> u64 {
        self.overruns
    }

    /// Wake-ups that skipped at least one period.
    pub fn overrun_ticks(&self) -> u64 {
        self.overrun_ticks
    }

    /// Consecutive wake-ups, up to the latest, that skipped at least one period (0 after a
    /// wake-up on time): a watchdog sits the robot down when this grows.
    pub fn overrun_streak(&self) -> u32 {
        self.streak
    }

    /// Worst wake-up latency recorded, ns (exact).
    pub fn worst_latency_ns(&self) -> u64 {
        self.worst_latency_ns
    }

    /// The histogram's counts; bucket `i` covers [`bucket_range_ns`]`(i)`.
    pub fn histogram(&self) -> &[u64; HISTOGRAM_BUCKETS] {
        &self.histogram
    }

    /// Latency at percentile `p` (in percent, clamped to `0..=100`; NaN is taken as 100), ns: the
    /// upper edge of the bucket holding the `⌈p/100 · ticks⌉`-th smallest latency, capped at the
    /// worst latency (see the type's doc for the resolution). 0 when nothing was recorded.
    pub fn percentile_ns(&self, p: f64) -> u64 {
        if self.ticks == 0 {
            return 0;
        }
        let p = if p.is_nan() {
            100.0
        } else {
            p.clamp(0.0, 100.0)
        };
        let rank = (p * self.ticks as f64 / 100.0).ceil() as u64;
        let rank = rank.clamp(1, self.ticks);
        let mut seen = 0u64;
        for (i, &count) in self.histogram.iter().enumerate() {
            seen = seen.saturating_add(count);
            if seen >= rank {
                return bucket_range_ns(i).1.min(self.worst_latency_ns);
            }
        }
        self.worst_latency_ns
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sleeps `ns` relative (tests only).
    fn sleep_ns(ns: u64) {
        sleep_until(now_ns() + ns);
    }

    #[test]
    fn default_settings_request_nothing() {
        let status = apply(&RtSettings::default());
        assert_eq!(status.flags(), 0);
        assert!(!status.any_denied());
        for line in status.describe() {
            assert_eq!(line.step(), Step::NotRequested);
            assert!(line.to_string().ends_with(": not requested"), "{line}");
        }
    }

    #[test]
    fn validate_names_field_and_value() {
        let ok = RtSettings {
            fifo_priority: Some(80),
            cpu: Some(0),
            lock_memory: true,
            timer_slack_ns: Some(1),
        };
        assert_eq!(ok.validate_with(|c| c < 2, 2), Ok(()));
        for p in [0, 100, 255] {
            let bad = RtSettings {
                fifo_priority: Some(p),
                ..ok
            };
            let err = bad.validate_with(|c| c < 2, 2).unwrap_err();
            assert_eq!(err, RtSettingsError::FifoPriority(p));
            assert!(
                err.to_string().contains(&format!("fifo_priority = {p}")),
                "{err}"
            );
        }
        let bad = RtSettings { cpu: Some(2), ..ok };
        let err = bad.validate_with(|c| c < 2, 2).unwrap_err();
        assert_eq!(
            err,
            RtSettingsError::Cpu {
                cpu: 2,
                available: 2
            }
        );
        assert!(err.to_string().contains("cpu = 2"), "{err}");
        // Against this machine: no CPU index this large exists.
        let huge = RtSettings {
            cpu: Some(1 << 20),
            ..RtSettings::default()
        };
        assert!(matches!(huge.validate(), Err(RtSettingsError::Cpu { cpu, .. }) if cpu == 1 << 20));
        assert_eq!(RtSettings::default().validate(), Ok(()));
    }

    #[test]
    fn status_flags_and_lines() {
        let status = RtStatus {
            settings: RtSettings {
                fifo_priority: Some(80),
                cpu: Some(1),
                lock_memory: true,
                timer_slack_ns: Some(1000),
            },
            mlockall: Step::Applied,
            sched_fifo: Step::Denied(Errno::EPERM),
            affinity: Step::Applied,
            timer_slack: Step::NotRequested,
        };
        assert_eq!(status.flags(), RT_MLOCKALL | RT_AFFINITY);
        assert!(status.any_denied());
        let text = status.to_string();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "mlockall: applied (current and future pages)",
                "affinity: applied (CPU 1)",
                "timer_slack: not requested",
                "sched_fifo: denied (EPERM): running with normal scheduling",
            ]
        );
    }

    #[test]
    fn apply_timer_slack_and_bad_values_never_abort() {
        // Timer slack is per thread and always permitted: it applies to this test thread only.
        let status = apply(&RtSettings {
            timer_slack_ns: Some(1_000),
            ..RtSettings::default()
        });
        assert_eq!(status.timer_slack, Step::Applied);
        assert_eq!(status.flags(), RT_TIMER_SLACK);
        // Out-of-range values are denied with EINVAL, not a panic.
        let status = apply(&RtSettings {
            fifo_priority: Some(0),
            cpu: Some(1 << 20),
            ..RtSettings::default()
        });
        assert_eq!(status.sched_fifo, Step::Denied(Errno::EINVAL));
        assert_eq!(status.affinity, Step::Denied(Errno::EINVAL));
        assert_eq!(status.flags(), 0);
    }

    #[test]
    fn skip_missed_stays_on_grid() {
        // On time or early: no skip.
        assert_eq!(skip_missed(1000, 400, 100), (1000, 0));
        assert_eq!(skip_missed(1000, 1000, 100), (1000, 0));
        // Just past one deadline: skip it, wait for the next.
        assert_eq!(skip_missed(1000, 1001, 100), (1100, 1));
        // Past three (the third exactly): the first strictly in the future.
        assert_eq!(skip_missed(1000, 1200, 100), (1300, 3));
        assert_eq!(skip_missed(1000, 1250, 100), (1300, 3));
        // Saturation instead of overflow.
        assert_eq!(skip_missed(0, u64::MAX, 1), (u64::MAX, u32::MAX));
    }

    #[test]
    fn ticker_skips_overruns_on_the_original_grid() {
        let period = 2_000_000; // 2 ms
        let mut ticker = Ticker::new(period);
        let first = ticker.first_deadline_ns();
        assert_eq!(ticker.next_deadline_ns(), first);
        let on_grid = |t: u64| t >= first && (t - first).is_multiple_of(period);

        let a = ticker.wait();
        assert!(on_grid(a.deadline_ns));
        assert!(a.woke_ns >= a.deadline_ns);
        assert_eq!(a.latency_ns, a.woke_ns - a.deadline_ns);

        // The loop body overruns by three periods.
        sleep_ns(3 * period);
        let before = now_ns();
        let b = ticker.wait();
        assert!(b.skipped >= 2, "{b:?}");
        assert!(on_grid(b.deadline_ns), "{b:?}");
        assert!(
            b.deadline_ns > before,
            "the wait went to a future deadline: {b:?}"
        );
        assert_eq!(
            b.deadline_ns,
            a.deadline_ns + (u64::from(b.skipped) + 1) * period,
            "skipped deadlines are exactly the ones between"
        );
        assert!(ticker.next_deadline_ns() > b.deadline_ns);
        assert!(on_grid(ticker.next_deadline_ns()));

        let mut stats = LoopStats::new();
        stats.record(&a);
        stats.record(&b);
        assert_eq!(stats.ticks(), 2);
        assert_eq!(stats.overruns(), u64::from(b.skipped));
        assert_eq!(stats.overrun_ticks(), 1);
        assert_eq!(stats.overrun_streak(), 1);
    }

    #[test]
    fn buckets_are_contiguous_and_cover_their_values() {
        let mut expected_low = 0;
        for i in 0..OVERFLOW {
            let (low, high) = bucket_range_ns(i);
            assert_eq!(low, expected_low, "bucket {i}");
            assert!(high >= low);
            // Resolution: width at most 1/8 of the lower edge above 16 ns.
            if low >= 16 {
                assert!((high - low + 1) * 8 <= low, "bucket {i}: {low}..={high}");
            }
            assert_eq!(bucket(low), i);
            assert_eq!(bucket(high), i);
            expected_low = high + 1;
        }
        assert_eq!(expected_low, HISTOGRAM_MAX_NS);
        assert_eq!(bucket(HISTOGRAM_MAX_NS), OVERFLOW);
        assert_eq!(bucket(u64::MAX), OVERFLOW);
    }

    fn wake(latency_ns: u64, skipped: u32) -> Wake {
        Wake {
            deadline_ns: 1_000,
            woke_ns: 1_000 + latency_ns,
            latency_ns,
            skipped,
        }
    }

    #[test]
    fn percentiles_of_synthetic_latencies() {
        let mut stats = LoopStats::new();
        assert_eq!(stats.percentile_ns(50.0), 0);
        // 1..=10_000 µs in 1 µs steps: the p-th percentile is p·100 µs.
        for us in 1..=10_000u64 {
            stats.record(&wake(us * 1_000, 0));
        }
        assert_eq!(stats.ticks(), 10_000);
        assert_eq!(stats.worst_latency_ns(), 10_000_000);
        for (p, exact) in [(50.0, 5_000_000u64), (99.0, 9_900_000), (99.9, 9_990_000)] {
            let got = stats.percentile_ns(p);
            assert!(got >= exact, "p{p}: {got} < {exact}");
            assert!(
                got - exact <= exact / 8,
                "p{p}: {got} more than a bucket above {exact}"
            );
            assert_eq!(bucket(got), bucket(exact), "p{p}: same bucket");
        }
        assert_eq!(stats.percentile_ns(100.0), 10_000_000);
        assert_eq!(stats.percentile_ns(f64::NAN), 10_000_000);
        assert_eq!(stats.percentile_ns(0.0), bucket_range_ns(bucket(1_000)).1);
        assert_eq!(stats.percentile_ns(-5.0), stats.percentile_ns(0.0));

        // A bimodal distribution: 990 fast, 10 slow. p99 is fast, p99.9 is slow.
        let mut stats = LoopStats::new();
        for _ in 0..990 {
            stats.record(&wake(10_000, 0));
        }
        for _ in 0..10 {
            stats.record(&wake(5_000_000, 0));
        }
        assert_eq!(bucket(stats.percentile_ns(99.0)), bucket(10_000));
        assert_eq!(stats.percentile_ns(99.9), 5_000_000);
        // Exact values below 16 ns and the overflow bucket.
        let mut stats = LoopStats::new();
        stats.record(&wake(7, 0));
        assert_eq!(stats.percentile_ns(50.0), 7);
        stats.record(&wake(2 * HISTOGRAM_MAX_NS, 0));
        assert_eq!(stats.percentile_ns(100.0), 2 * HISTOGRAM_MAX_NS);
    }

    #[test]
    fn overrun_streak_and_reset() {
        let mut stats = LoopStats::new();
        stats.record(&wake(1_000, 0));
        stats.record(&wake(1_000, 2));
        stats.record(&wake(1_000, 1));
        assert_eq!(stats.overrun_streak(), 2);
        assert_eq!(stats.overruns(), 3);
        assert_eq!(stats.overrun_ticks(), 2);
        stats.record(&wake(1_000, 0));
        assert_eq!(stats.overrun_streak(), 0);
        assert_eq!(stats.overruns(), 3);

        stats.reset();
        assert_eq!(stats, LoopStats::new());
        assert_eq!(stats.ticks(), 0);
        assert_eq!(stats.worst_latency_ns(), 0);
        assert_eq!(stats.percentile_ns(99.0), 0);
        assert!(stats.histogram().iter().all(|&c| c == 0));
    }
}
