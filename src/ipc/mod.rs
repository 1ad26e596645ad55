//! The daemon's IPC contract over iceoryx2: service names and fixed-size `#[repr(C)]` payloads.
//!
//! Services, under a configurable prefix (default `upright/`):
//!
//! | name | pattern | payload |
//! |---|---|---|
//! | `<prefix>command` | request-response | [`CommandRequest`] → [`CommandReply`] |
//! | `<prefix>status` | publish-subscribe, status rate (default 50 Hz) | [`StatusMsg`] |
//! | `<prefix>telemetry` | publish-subscribe, every tick | [`TelemetryMsg`] |
//!
//! Every enum travels as a raw `u32` and is decoded with `TryFrom`: an unknown value is an
//! error, never trusted. Units: SI, angles in rad, times in ns of the daemon's `CLOCK_MONOTONIC`
//! unless a name says otherwise. Joint arrays are indexed by [`crate::joints::Role`] order.
//!
//! RT contract: the payloads are plain `Copy` data; filling and decoding them allocates nothing.

pub mod client;
pub mod csv;
pub mod server;

use iceoryx2::prelude::ZeroCopySend;

use crate::joints::ROLE_COUNT;

/// Default service-name prefix.
pub const DEFAULT_PREFIX: &str = "upright/";

/// Version of this payload layout; a client and a daemon with different versions refuse to talk.
pub const PROTOCOL_VERSION: u32 = 1;

/// Full service name of `service` under `prefix` (e.g. `upright/` + `command`).
pub fn service_name(prefix: &str, service: &str) -> String {
    format!("{prefix}{service}")
}

/// A fixed-capacity, NUL-padded UTF-8 string for payloads.
#[derive(Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct FixedStr<const N: usize> {
    bytes: [u8; N],
}

impl<const N: usize> FixedStr<N> {
    /// `s`, cut at a character boundary to fit `N` bytes.
    pub fn new(s: &str) -> FixedStr<N> {
        let mut bytes = [0u8; N];
        let mut len = s.len().min(N);
        while !s.is_char_boundary(len) {
            len -= 1;
        }
        bytes[..len].copy_from_slice(&s.as_bytes()[..len]);
        FixedStr { bytes }
    }

    /// The text up to the first NUL (invalid UTF-8 gives the valid prefix).
    pub fn as_str(&self) -> &str {
        let end = self.bytes.iter().position(|&b| b == 0).unwrap_or(N);
        match core::str::from_utf8(&self.bytes[..end]) {
            Ok(s) => s,
            Err(e) => core::str::from_utf8(&self.bytes[..e.valid_up_to()]).unwrap_or(""),
        }
    }
}

impl<const N: usize> Default for FixedStr<N> {
    fn default() -> Self {
        FixedStr { bytes: [0; N] }
    }
}

impl<const N: usize> core::fmt::Debug for FixedStr<N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

/// A fixed-capacity text buffer for `core::fmt::write!` without allocation (text that does not
/// fit is an error and is cut).
#[derive(Debug, Clone, Copy)]
pub struct StackText<const N: usize> {
    bytes: [u8; N],
    len: usize,
}

impl<const N: usize> StackText<N> {
    /// Empty.
    pub const fn new() -> StackText<N> {
        StackText {
            bytes: [0; N],
            len: 0,
        }
    }

    /// The text written so far.
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }

    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

impl<const N: usize> Default for StackText<N> {
    fn default() -> Self {
        StackText::new()
    }
}

impl<const N: usize> core::fmt::Write for StackText<N> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        let slot = self.bytes.get_mut(self.len..end).ok_or(core::fmt::Error)?;
        slot.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Declares a `u32`-coded wire enum with its names and a checked decoder.
macro_rules! wire_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $value:literal => $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u32)]
        pub enum $name {
            $($(#[$vmeta])* $variant = $value),+
        }

        impl $name {
            /// Every value.
            pub const ALL: &'static [$name] = &[$($name::$variant),+];

            /// The lowercase name.
            pub const fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text),+
                }
            }

            /// The value called `name`.
            pub fn from_name(name: &str) -> Option<$name> {
                $name::ALL.iter().copied().find(|v| v.name() == name)
            }
        }

        impl TryFrom<u32> for $name {
            type Error = u32;

            fn try_from(raw: u32) -> Result<$name, u32> {
                match raw {
                    $($value => Ok($name::$variant),)+
                    other => Err(other),
                }
            }
        }

        impl core::fmt::Display for $name {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

wire_enum! {
    /// What a [`CommandRequest`] asks for.
    CommandKind {
        /// Stand up (direction in [`CommandRequest::direction`]).
        StandUp = 1 => "stand-up",
        /// Safe sit-down (the descend motion).
        SitDown = 2 => "sit-down",
        /// Rise from sitting to standing.
        Rise = 3 => "rise",
        /// Hold the current goals with full stiffness.
        Hold = 4 => "hold",
        /// Torque off.
        Limp = 5 => "limp",
        /// Clear latched faults.
        ClearFault = 6 => "clear-fault",
        /// Write the flight recorder to a file now.
        Dump = 7 => "dump",
    }
}

wire_enum! {
    /// Which stand-up motion.
    WireDirection {
        /// Chosen from the IMU.
        Auto = 0 => "auto",
        /// Lying on the belly.
        Front = 1 => "front",
        /// Lying on the back.
        Back = 2 => "back",
        /// Lying on the left side.
        Left = 3 => "left",
        /// Lying on the right side.
        Right = 4 => "right",
    }
}

wire_enum! {
    /// Why a command was rejected ([`ReplyCode::Accepted`] if it was not).
    ReplyCode {
        /// Accepted.
        Accepted = 0 => "accepted",
        /// A motion is running.
        Busy = 1 => "busy",
        /// A fault is latched: clear it first.
        Faulted = 2 => "faulted",
        /// Stand-up (auto) while not lying.
        NotLying = 3 => "not-lying",
        /// Unknown command code.
        UnknownCommand = 4 => "unknown-command",
        /// Unknown direction code.
        UnknownDirection = 5 => "unknown-direction",
        /// No sensor data received yet.
        NoMeasurement = 6 => "no-measurement",
        /// The daemon is shutting down.
        ShuttingDown = 7 => "shutting-down",
        /// Client and daemon payload versions differ.
        VersionMismatch = 8 => "version-mismatch",
        /// The flight recorder is busy writing the previous dump.
        RecorderBusy = 9 => "recorder-busy",
    }
}

wire_enum! {
    /// The daemon's state.
    DaemonState {
        /// Waiting for the first sensor data.
        Starting = 0 => "starting",
        /// Holding the goals with full stiffness.
        Holding = 1 => "holding",
        /// Running a stand-up (or rise) motion.
        StandingUp = 2 => "standing-up",
        /// Standing (the stand-up finished and the trunk is upright).
        Standing = 3 => "standing",
        /// Running the safe sit-down.
        SittingDown = 4 => "sitting-down",
        /// Torque off.
        Limp = 5 => "limp",
        /// Low-stiffness hold after a fault or a failed attempt.
        SafeHold = 6 => "safe-hold",
    }
}

wire_enum! {
    /// How the last stand-up attempt ended.
    AttemptResult {
        /// No attempt yet.
        None = 0 => "none",
        /// Stood up.
        Stood = 1 => "stood",
        /// Fell again during the attempt (will retry if retries remain).
        Fell = 2 => "fell",
        /// Did not get upright in time.
        NotUpright = 3 => "not-upright",
        /// Aborted by a fault or a command.
        Aborted = 4 => "aborted",
        /// Every retry failed: gave up (limp).
        GaveUp = 5 => "gave-up",
    }
}

wire_enum! {
    /// Which stand-up motion runs (or ran last).
    WireMotion {
        /// None.
        None = 0 => "none",
        /// From the belly.
        Front = 1 => "front",
        /// From the back.
        Back = 2 => "back",
        /// From the left side.
        SideLeft = 3 => "side-left",
        /// From the right side.
        SideRight = 4 => "side-right",
        /// Rise from sitting.
        Rise = 5 => "rise",
        /// Sit down.
        Descend = 6 => "descend",
        /// Walk-ready pose.
        Walkready = 7 => "walkready",
    }
}

/// Fault bits of [`StatusMsg::faults`] (latched until `clear-fault`).
pub mod fault {
    /// The IMU data is older than the configured staleness limit.
    pub const STALE_IMU: u32 = 1 << 0;
    /// The joint data is older than the configured staleness limit.
    pub const STALE_JOINTS: u32 = 1 << 1;
    /// A NaN or infinite value in the sensor input.
    pub const NON_FINITE_INPUT: u32 = 1 << 2;
    /// Too many consecutive loop overruns.
    pub const OVERRUNS: u32 = 1 << 3;
    /// The IK could not reach the motion's targets for too long.
    pub const IK_UNREACHABLE: u32 = 1 << 4;
    /// A joint did not follow its goal (stalled, blocked or a frozen encoder).
    pub const JOINT_TRACKING: u32 = 1 << 5;
    /// Every stand-up retry failed.
    pub const GAVE_UP: u32 = 1 << 6;
    /// The hardware backend reported an error (bus, actuator).
    pub const IO: u32 = 1 << 7;

    /// Every bit with its name.
    pub const NAMES: [(u32, &str); 8] = [
        (STALE_IMU, "stale-imu"),
        (STALE_JOINTS, "stale-joints"),
        (NON_FINITE_INPUT, "non-finite-input"),
        (OVERRUNS, "overruns"),
        (IK_UNREACHABLE, "ik-unreachable"),
        (JOINT_TRACKING, "joint-tracking"),
        (GAVE_UP, "gave-up"),
        (IO, "io"),
    ];

    /// The names of the bits set in `faults`.
    pub fn names(faults: u32) -> impl Iterator<Item = &'static str> {
        NAMES
            .into_iter()
            .filter(move |(bit, _)| faults & bit != 0)
            .map(|(_, name)| name)
    }
}

/// A command to the daemon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct CommandRequest {
    /// [`PROTOCOL_VERSION`] of the sender.
    pub version: u32,
    /// [`CommandKind`] code.
    pub command: u32,
    /// [`WireDirection`] code (stand-up only; 0 otherwise).
    pub direction: u32,
    /// Reserved, 0.
    pub reserved: u32,
    /// Client-chosen id, echoed in the reply.
    pub id: u64,
}

impl CommandRequest {
    /// A request for `command` in `direction`.
    pub const fn new(command: CommandKind, direction: WireDirection, id: u64) -> CommandRequest {
        CommandRequest {
            version: PROTOCOL_VERSION,
            command: command as u32,
            direction: direction as u32,
            reserved: 0,
            id,
        }
    }
}

/// The daemon's answer to one [`CommandRequest`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct CommandReply {
    /// [`PROTOCOL_VERSION`] of the daemon.
    pub version: u32,
    /// [`ReplyCode`]: 0 = accepted.
    pub code: u32,
    /// The request's id.
    pub id: u64,
    /// Stand-up attempts counted so far (the attempt this command started, if it did).
    pub attempts: u32,
    /// Latched fault bits at the time of the reply.
    pub faults: u32,
    /// For `dump`: the file the flight recorder is being written to.
    pub path: FixedStr<192>,
}

/// Loop statistics, part of [`StatusMsg`].
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct LoopStatsMsg {
    /// Configured loop rate, Hz.
    pub rate_hz: f64,
    /// Ticks run.
    pub ticks: u64,
    /// Periods skipped because a tick overran.
    pub overruns: u64,
    /// Worst wake-up latency, ns.
    pub worst_latency_ns: u64,
    /// 99th percentile wake-up latency, ns.
    pub p99_latency_ns: u64,
    /// Longest tick (read → publish), ns.
    pub worst_tick_ns: u64,
    /// RT steps in force (`daemon::rt` flag bits).
    pub rt_flags: u32,
    /// RT steps requested by the configuration (same bits).
    pub rt_requested: u32,
}

/// The daemon's status, published at the status rate.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct StatusMsg {
    /// [`PROTOCOL_VERSION`].
    pub version: u32,
    /// [`DaemonState`] code.
    pub state: u32,
    /// Daemon time, ns since the daemon started.
    pub t_ns: u64,
    /// Process id of the daemon.
    pub pid: u32,
    /// [`WireMotion`] code of the running (or last) motion.
    pub motion: u32,
    /// Phase index of the motion.
    pub phase: u32,
    /// Motion progress in [0, 1].
    pub progress: f32,
    /// Phase name.
    pub phase_name: FixedStr<24>,
    /// Robot name.
    pub robot: FixedStr<24>,
    /// Backend name (`sim`, `shm`, `can`).
    pub io: FixedStr<8>,
    /// Latched fault bits ([`fault`]).
    pub faults: u32,
    /// [`AttemptResult`] code of the last attempt.
    pub last_result: u32,
    /// Time to stand of the last successful attempt, s (0 if none).
    pub last_time_to_stand_s: f64,
    /// Attempts of the current (or last) stand-up sequence.
    pub attempt: u32,
    /// Successful stand-ups since start.
    pub stand_ups: u32,
    /// Whether automatic stand-up after a fall is on (0/1).
    pub auto_stand_up: u32,
    /// Lying direction seen now ([`WireDirection`]; 0 = not lying).
    pub lying: u32,
    /// Trunk fused pitch, rad.
    pub fused_pitch_rad: f64,
    /// Trunk fused roll, rad.
    pub fused_roll_rad: f64,
    /// Loop statistics.
    pub stats: LoopStatsMsg,
    /// Transport errors the backend has counted (rejected frames, timeouts, dropped sends;
    /// [`crate::io::RobotIo::error_count`]).
    pub io_errors: u32,
}

/// One tick of telemetry.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct TelemetryMsg {
    /// Daemon time, ns since start.
    pub t_ns: u64,
    /// [`DaemonState`] code.
    pub state: u32,
    /// [`WireMotion`] code.
    pub motion: u32,
    /// Motion phase index.
    pub phase: u32,
    /// Servo stiffness scale in [0, 1] sent with the goals.
    pub stiffness: f32,
    /// Joint goals sent, rad.
    pub goals_rad: [f64; ROLE_COUNT],
    /// Measured joints, rad.
    pub measured_rad: [f64; ROLE_COUNT],
    /// Trunk fused pitch, rad.
    pub fused_pitch_rad: f64,
    /// Trunk fused roll, rad.
    pub fused_roll_rad: f64,
    /// Stabilizer pitch correction (P, D, total), rad.
    pub stabilizer_pitch_rad: [f64; 3],
    /// Stabilizer roll correction (P, D, total), rad.
    pub stabilizer_roll_rad: [f64; 3],
    /// Latched fault bits.
    pub faults: u32,
    /// Tick duration (read → publish of the previous tick), ns.
    pub tick_ns: u32,
}

impl Default for TelemetryMsg {
    fn default() -> Self {
        TelemetryMsg {
            t_ns: 0,
            state: 0,
            motion: 0,
            phase: 0,
            stiffness: 0.0,
            goals_rad: [0.0; ROLE_COUNT],
            measured_rad: [0.0; ROLE_COUNT],
            fused_pitch_rad: 0.0,
            fused_roll_rad: 0.0,
            stabilizer_pitch_rad: [0.0; 3],
            stabilizer_roll_rad: [0.0; 3],
            faults: 0,
            tick_ns: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_codes_are_rejected() {
        assert_eq!(CommandKind::try_from(99), Err(99));
        assert_eq!(CommandKind::try_from(0), Err(0));
        assert_eq!(WireDirection::try_from(5), Err(5));
        for &k in CommandKind::ALL {
            assert_eq!(CommandKind::try_from(k as u32), Ok(k));
            assert_eq!(CommandKind::from_name(k.name()), Some(k));
        }
    }

    #[test]
    fn fixed_str_cuts_at_char_boundaries() {
        let s = FixedStr::<4>::new("aé€");
        assert_eq!(s.as_str(), "aé");
        assert_eq!(FixedStr::<8>::new("front").as_str(), "front");
    }

    #[test]
    fn fault_names() {
        let names: Vec<_> = fault::names(fault::STALE_IMU | fault::GAVE_UP).collect();
        assert_eq!(names, ["stale-imu", "gave-up"]);
    }
}
