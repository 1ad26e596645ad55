//! Frame codecs: the MIT mini-cheetah actuator protocol and upright's IMU frames.
//!
//! Pure functions over `(id, bytes)`: no sockets, no allocation, no panics for any input (a
//! proptest feeds them arbitrary frames). The frame layouts are documented in the parent
//! module's header ([`super`]).
//!
//! Encoding clamps every out-of-range value to its range end and counts it (never wraps); a NaN
//! field is never encoded: it is counted and replaced by the last good value of that field
//! (or by 0 clamped into the range before any good value).
//!
//! RT contract: everything here is allocation-free and never panics.

/// Special 8-byte payload: enter motor mode (torque enabled, commands obeyed).
pub const ENTER_MOTOR_MODE: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC];
/// Special 8-byte payload: exit motor mode (torque off; the actuator still replies).
pub const EXIT_MOTOR_MODE: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD];
/// Special 8-byte payload: set the current position as the encoder zero.
pub const SET_ZERO: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE];

/// Length of a command frame, bytes.
pub const COMMAND_LEN: usize = 8;
/// Length of a reply frame, bytes.
pub const REPLY_LEN: usize = 6;
/// Length of each IMU frame, bytes.
pub const IMU_LEN: usize = 8;

/// Quaternion component scale: 1 LSB = 1/32767.
pub const QUAT_LSB: f64 = 1.0 / 32767.0;
/// Angular velocity scale: 1 LSB = 0.001 rad/s (range ±32.767 rad/s).
pub const GYRO_LSB_RAD_S: f64 = 0.001;
/// Specific force scale: 1 LSB = 0.002 m/s² (range ±65.534 m/s², about ±6.7 g).
pub const ACCEL_LSB_M_S2: f64 = 0.002;

/// The value ranges of one actuator type: the MIT protocol maps each field's unsigned integer
/// linearly onto its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorRange {
    /// Position range ±`p_max_rad`, rad (16 bits).
    pub p_max_rad: f64,
    /// Velocity range ±`v_max_rad_s`, rad/s (12 bits).
    pub v_max_rad_s: f64,
    /// Position gain range [0, `kp_max`], N·m/rad (12 bits).
    pub kp_max: f64,
    /// Velocity gain range [0, `kd_max`], N·m·s/rad (12 bits).
    pub kd_max: f64,
    /// Torque range ±`t_max_nm`, N·m (12 bits).
    pub t_max_nm: f64,
}

/// One command to one actuator, in the actuator's own frame (after direction and zero offset).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MitCommand {
    /// Goal position, rad.
    pub position_rad: f64,
    /// Goal velocity, rad/s.
    pub velocity_rad_s: f64,
    /// Position gain, N·m/rad.
    pub kp: f64,
    /// Velocity gain, N·m·s/rad.
    pub kd: f64,
    /// Feed-forward torque, N·m.
    pub torque_nm: f64,
}

impl MitCommand {
    /// Zero gains, zero torque, at `position_rad` (no torque at all).
    pub const fn limp(position_rad: f64) -> MitCommand {
        MitCommand {
            position_rad,
            velocity_rad_s: 0.0,
            kp: 0.0,
            kd: 0.0,
            torque_nm: 0.0,
        }
    }
}

/// One actuator reply, in the actuator's own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MitReply {
    /// The actuator's id (byte 0).
    pub id: u8,
    /// Measured position, rad.
    pub position_rad: f64,
    /// Measured velocity, rad/s.
    pub velocity_rad_s: f64,
    /// Measured torque (from the current), N·m.
    pub torque_nm: f64,
}

/// What a frame received on an actuator id or the host id says, if it is a special frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Special {
    /// `FF…FC`.
    EnterMotorMode,
    /// `FF…FD`.
    ExitMotorMode,
    /// `FF…FE`.
    SetZero,
}

/// Encoding problems seen so far (never reset; wrapping adds).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EncodeCounters {
    /// Values outside their range, clamped to the range end.
    pub clamped: u64,
    /// NaN values replaced by the last good value.
    pub nan: u64,
}

/// Why a received frame was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// The CAN id is neither the host id nor an IMU id, or byte 0 names no known actuator.
    UnknownId,
    /// The payload length is not the layout's.
    WrongLength,
}

/// `x` in `[min, max]` as a `bits`-wide unsigned integer; `x` must not be NaN. Returns the
/// integer and whether `x` had to be clamped.
fn float_to_uint(x: f64, min: f64, max: f64, bits: u32) -> (u32, bool) {
    let top = ((1u32 << bits) - 1) as f64;
    let clamped = !(min..=max).contains(&x);
    let x = x.clamp(min, max);
    let span = max - min;
    let u = if span > 0.0 {
        ((x - min) * top / span).round()
    } else {
        0.0
    };
    // `u` is in [0, top] by construction; the `as` cast saturates anyway.
    (u.clamp(0.0, top) as u32, clamped)
}

/// A `bits`-wide unsigned integer as a value in `[min, max]`.
fn uint_to_float(u: u32, min: f64, max: f64, bits: u32) -> f64 {
    let top = ((1u32 << bits) - 1) as f64;
    f64::from(u) * (max - min) / top + min
}

/// Encodes command frames for one actuator, remembering the last good value of each field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandEncoder {
    /// The actuator's ranges.
    pub range: ActuatorRange,
    last_good: MitCommand,
}

impl CommandEncoder {
    /// An encoder for an actuator with `range` (last good values: zeros).
    pub const fn new(range: ActuatorRange) -> CommandEncoder {
        CommandEncoder {
            range,
            last_good: MitCommand::limp(0.0),
        }
    }

    /// An encoder whose last good values are `last` (e.g. the measured position, limp).
    pub const fn with_last(range: ActuatorRange, last: MitCommand) -> CommandEncoder {
        CommandEncoder {
            range,
            last_good: last,
        }
    }

    /// The 8-byte payload for `cmd`: out-of-range fields clamped and counted, NaN fields
    /// replaced by the last good value and counted.
    pub fn encode(&mut self, cmd: &MitCommand, counters: &mut EncodeCounters) -> [u8; 8] {
        let r = self.range;
        let mut field = |x: f64, last: &mut f64, min: f64, max: f64, bits: u32| -> u32 {
            let x = if x.is_nan() {
                counters.nan = counters.nan.wrapping_add(1);
                *last
            } else {
                x
            };
            let (u, clamped) = float_to_uint(x, min, max, bits);
            if clamped {
                counters.clamped = counters.clamped.wrapping_add(1);
            }
            *last = x.clamp(min, max);
            u
        };
        let mut last = self.last_good;
        let p = field(
            cmd.position_rad,
            &mut last.position_rad,
            -r.p_max_rad,
            r.p_max_rad,
            16,
        );
        let v = field(
            cmd.velocity_rad_s,
            &mut last.velocity_rad_s,
            -r.v_max_rad_s,
            r.v_max_rad_s,
            12,
        );
        let kp = field(cmd.kp, &mut last.kp, 0.0, r.kp_max, 12);
        let kd = field(cmd.kd, &mut last.kd, 0.0, r.kd_max, 12);
        let t = field(
            cmd.torque_nm,
            &mut last.torque_nm,
            -r.t_max_nm,
            r.t_max_nm,
            12,
        );
        self.last_good = last;
        [
            (p >> 8) as u8,
            (p & 0xFF) as u8,
            (v >> 4) as u8,
            (((v & 0xF) << 4) | (kp >> 8)) as u8,
            (kp & 0xFF) as u8,
            (kd >> 4) as u8,
            (((kd & 0xF) << 4) | (t >> 8)) as u8,
            (t & 0xFF) as u8,
        ]
    }
}

/// Whether `data` is one of the special payloads.
pub fn special(data: &[u8]) -> Option<Special> {
    match data {
        [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last] => match last {
            0xFC => Some(Special::EnterMotorMode),
            0xFD => Some(Special::ExitMotorMode),
            0xFE => Some(Special::SetZero),
            _ => None,
        },
        _ => None,
    }
}

/// Decodes an 8-byte command payload (the actuator's side); special frames are commands too
/// for this function, so check [`special`] first.
pub fn decode_command(data: &[u8], range: &ActuatorRange) -> Result<MitCommand, FrameError> {
    let &[b0, b1, b2, b3, b4, b5, b6, b7] = data else {
        return Err(FrameError::WrongLength);
    };
    let (b0, b1, b2, b3, b4, b5, b6, b7) = (
        u32::from(b0),
        u32::from(b1),
        u32::from(b2),
        u32::from(b3),
        u32::from(b4),
        u32::from(b5),
        u32::from(b6),
        u32::from(b7),
    );
    let p = (b0 << 8) | b1;
    let v = (b2 << 4) | (b3 >> 4);
    let kp = ((b3 & 0xF) << 8) | b4;
    let kd = (b5 << 4) | (b6 >> 4);
    let t = ((b6 & 0xF) << 8) | b7;
    Ok(MitCommand {
        position_rad: uint_to_float(p, -range.p_max_rad, range.p_max_rad, 16),
        velocity_rad_s: uint_to_float(v, -range.v_max_rad_s, range.v_max_rad_s, 12),
        kp: uint_to_float(kp, 0.0, range.kp_max, 12),
        kd: uint_to_float(kd, 0.0, range.kd_max, 12),
        torque_nm: uint_to_float(t, -range.t_max_nm, range.t_max_nm, 12),
    })
}

/// Encodes a reply (the actuator's side): values clamped to the ranges (NaN reads as 0) and
/// counted in `counters`.
pub fn encode_reply(
    reply: &MitReply,
    range: &ActuatorRange,
    counters: &mut EncodeCounters,
) -> [u8; 6] {
    let mut field = |x: f64, max: f64, bits: u32| -> u32 {
        let x = if x.is_nan() {
            counters.nan = counters.nan.wrapping_add(1);
            0.0
        } else {
            x
        };
        let (u, clamped) = float_to_uint(x, -max, max, bits);
        if clamped {
            counters.clamped = counters.clamped.wrapping_add(1);
        }
        u
    };
    let p = field(reply.position_rad, range.p_max_rad, 16);
    let v = field(reply.velocity_rad_s, range.v_max_rad_s, 12);
    let t = field(reply.torque_nm, range.t_max_nm, 12);
    [
        reply.id,
        (p >> 8) as u8,
        (p & 0xFF) as u8,
        (v >> 4) as u8,
        (((v & 0xF) << 4) | (t >> 8)) as u8,
        (t & 0xFF) as u8,
    ]
}

/// Splits a reply payload into the actuator id and its raw fields; the id must then be looked
/// up to get the ranges for [`reply_values`].
pub fn decode_reply_raw(data: &[u8]) -> Result<(u8, [u32; 3]), FrameError> {
    let &[id, b1, b2, b3, b4, b5] = data else {
        return Err(FrameError::WrongLength);
    };
    let (b1, b2, b3, b4, b5) = (
        u32::from(b1),
        u32::from(b2),
        u32::from(b3),
        u32::from(b4),
        u32::from(b5),
    );
    Ok((
        id,
        [
            (b1 << 8) | b2,
            (b3 << 4) | (b4 >> 4),
            ((b4 & 0xF) << 8) | b5,
        ],
    ))
}

/// The physical values of a raw reply for an actuator with `range`.
pub fn reply_values(id: u8, raw: [u32; 3], range: &ActuatorRange) -> MitReply {
    let [p, v, t] = raw;
    MitReply {
        id,
        position_rad: uint_to_float(p, -range.p_max_rad, range.p_max_rad, 16),
        velocity_rad_s: uint_to_float(v, -range.v_max_rad_s, range.v_max_rad_s, 12),
        torque_nm: uint_to_float(t, -range.t_max_nm, range.t_max_nm, 12),
    }
}

/// Decodes a reply payload for an actuator with `range` (whatever id byte 0 names).
pub fn decode_reply(data: &[u8], range: &ActuatorRange) -> Result<MitReply, FrameError> {
    let (id, raw) = decode_reply_raw(data)?;
    Ok(reply_values(id, raw, range))
}

/// The CAN ids of the three IMU frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImuIds {
    /// Frame A: orientation quaternion.
    pub quaternion_id: u32,
    /// Frame B: angular velocity + sequence.
    pub gyro_id: u32,
    /// Frame C: specific force + sequence.
    pub accel_id: u32,
}

/// One complete IMU sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Orientation quaternion `[w, x, y, z]` (not renormalized).
    pub quaternion_wxyz: [f64; 4],
    /// Angular velocity in the IMU frame, rad/s.
    pub angular_velocity_rad_s: [f64; 3],
    /// Specific force in the IMU frame, m/s².
    pub acceleration_m_s2: [f64; 3],
    /// The sample's sequence number.
    pub sequence: u16,
}

/// `x / lsb` as an `i16`, clamped (NaN → 0) and counted.
fn to_i16(x: f64, lsb: f64, counters: &mut EncodeCounters) -> i16 {
    if x.is_nan() {
        counters.nan = counters.nan.wrapping_add(1);
        return 0;
    }
    let v = (x / lsb).round();
    if !(-32767.0..=32767.0).contains(&v) {
        counters.clamped = counters.clamped.wrapping_add(1);
    }
    v.clamp(-32767.0, 32767.0) as i16
}

fn i16_at(data: &[u8; 8], i: usize) -> i16 {
    let (lo, hi) = match (data.get(i), data.get(i + 1)) {
        (Some(lo), Some(hi)) => (*lo, *hi),
        _ => (0, 0),
    };
    i16::from_le_bytes([lo, hi])
}

/// Encodes a sample as frames A, B, C (`[id, payload]` in sending order).
pub fn encode_imu(
    sample: &ImuSample,
    ids: &ImuIds,
    counters: &mut EncodeCounters,
) -> [(u32, [u8; 8]); 3] {
    let mut a = [0u8; 8];
    for (i, q) in sample.quaternion_wxyz.iter().enumerate() {
        let v = to_i16(*q, QUAT_LSB, counters).to_le_bytes();
        a[2 * i] = v[0];
        a[2 * i + 1] = v[1];
    }
    let vec3 = |v: &[f64; 3], lsb: f64, counters: &mut EncodeCounters| {
        let mut f = [0u8; 8];
        for (i, x) in v.iter().enumerate() {
            let b = to_i16(*x, lsb, counters).to_le_bytes();
            f[2 * i] = b[0];
            f[2 * i + 1] = b[1];
        }
        let s = sample.sequence.to_le_bytes();
        f[6] = s[0];
        f[7] = s[1];
        f
    };
    let b = vec3(&sample.angular_velocity_rad_s, GYRO_LSB_RAD_S, counters);
    let c = vec3(&sample.acceleration_m_s2, ACCEL_LSB_M_S2, counters);
    [(ids.quaternion_id, a), (ids.gyro_id, b), (ids.accel_id, c)]
}

/// Reassembles IMU samples from frames A, B, C.
///
/// A sample is complete when an A frame, then B and C frames with one sequence number have
/// arrived (B and C in either order, A before both). A B or C with a new sequence number
/// discards the incomplete one (counted as `imu_incomplete`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImuAssembler {
    quaternion: Option<[f64; 4]>,
    gyro: Option<([f64; 3], u16)>,
    accel: Option<([f64; 3], u16)>,
    /// Samples dropped because a part was missing.
    pub incomplete: u64,
}

impl ImuAssembler {
    /// Feeds one frame already known to be on an IMU id; returns a sample when it completes one.
    pub fn push(
        &mut self,
        id: u32,
        data: &[u8],
        ids: &ImuIds,
    ) -> Result<Option<ImuSample>, FrameError> {
        let Ok(d) = <&[u8; 8]>::try_from(data) else {
            return Err(FrameError::WrongLength);
        };
        let vec3 = |lsb: f64| {
            (
                [
                    f64::from(i16_at(d, 0)) * lsb,
                    f64::from(i16_at(d, 2)) * lsb,
                    f64::from(i16_at(d, 4)) * lsb,
                ],
                u16::from_le_bytes([d[6], d[7]]),
            )
        };
        if id == ids.quaternion_id {
            if self.gyro.is_some() || self.accel.is_some() {
                self.incomplete = self.incomplete.wrapping_add(1);
                self.gyro = None;
                self.accel = None;
            }
            self.quaternion = Some([
                f64::from(i16_at(d, 0)) * QUAT_LSB,
                f64::from(i16_at(d, 2)) * QUAT_LSB,
                f64::from(i16_at(d, 4)) * QUAT_LSB,
                f64::from(i16_at(d, 6)) * QUAT_LSB,
            ]);
        } else if id == ids.gyro_id {
            let g = vec3(GYRO_LSB_RAD_S);
            if self.accel.is_some_and(|(_, s)| s != g.1) {
                self.incomplete = self.incomplete.wrapping_add(1);
                self.accel = None;
            }
            self.gyro = Some(g);
        } else if id == ids.accel_id {
            let a = vec3(ACCEL_LSB_M_S2);
            if self.gyro.is_some_and(|(_, s)| s != a.1) {
                self.incomplete = self.incomplete.wrapping_add(1);
                self.gyro = None;
            }
            self.accel = Some(a);
        } else {
            return Err(FrameError::UnknownId);
        }
        if let (Some(q), Some((g, sg)), Some((a, sa))) = (self.quaternion, self.gyro, self.accel)
            && sg == sa
        {
            self.quaternion = None;
            self.gyro = None;
            self.accel = None;
            return Ok(Some(ImuSample {
                quaternion_wxyz: q,
                angular_velocity_rad_s: g,
                acceleration_m_s2: a,
                sequence: sg,
            }));
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const AK80: ActuatorRange = ActuatorRange {
        p_max_rad: 12.5,
        v_max_rad_s: 50.0,
        kp_max: 500.0,
        kd_max: 5.0,
        t_max_nm: 18.0,
    };

    fn step(max: f64, min: f64, bits: u32) -> f64 {
        (max - min) / ((1u32 << bits) - 1) as f64
    }

    fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
        assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tol {tol})");
    }

    fn round_trip(c: MitCommand) -> (MitCommand, EncodeCounters) {
        let mut e = CommandEncoder::new(AK80);
        let mut n = EncodeCounters::default();
        let bytes = e.encode(&c, &mut n);
        (decode_command(&bytes, &AK80).expect("8 bytes"), n)
    }

    #[test]
    fn command_round_trips_over_the_range_and_at_the_ends() {
        let tol = MitCommand {
            position_rad: step(12.5, -12.5, 16) / 2.0 + 1e-12,
            velocity_rad_s: step(50.0, -50.0, 12) / 2.0 + 1e-12,
            kp: step(500.0, 0.0, 12) / 2.0 + 1e-12,
            kd: step(5.0, 0.0, 12) / 2.0 + 1e-12,
            torque_nm: step(18.0, -18.0, 12) / 2.0 + 1e-12,
        };
        for i in 0..=100 {
            let f = f64::from(i) / 100.0;
            let c = MitCommand {
                position_rad: -12.5 + 25.0 * f,
                velocity_rad_s: 50.0 - 100.0 * f,
                kp: 500.0 * f,
                kd: 5.0 * (1.0 - f),
                torque_nm: -18.0 + 36.0 * f,
            };
            let (d, n) = round_trip(c);
            assert_eq!(n, EncodeCounters::default(), "{c:?}");
            assert_close(d.position_rad, c.position_rad, tol.position_rad, "p");
            assert_close(d.velocity_rad_s, c.velocity_rad_s, tol.velocity_rad_s, "v");
            assert_close(d.kp, c.kp, tol.kp, "kp");
            assert_close(d.kd, c.kd, tol.kd, "kd");
            assert_close(d.torque_nm, c.torque_nm, tol.torque_nm, "t");
        }
        // The ends are exact.
        let (d, _) = round_trip(MitCommand {
            position_rad: 12.5,
            velocity_rad_s: -50.0,
            kp: 500.0,
            kd: 0.0,
            torque_nm: 18.0,
        });
        assert_eq!(
            (d.position_rad, d.velocity_rad_s, d.kp, d.kd, d.torque_nm),
            (12.5, -50.0, 500.0, 0.0, 18.0)
        );
    }

    #[test]
    fn standard_mit_bit_layout() {
        let mut e = CommandEncoder::new(AK80);
        let mut n = EncodeCounters::default();
        let b = e.encode(
            &MitCommand {
                position_rad: 12.5,
                velocity_rad_s: 50.0,
                kp: 0.0,
                kd: 5.0,
                torque_nm: -18.0,
            },
            &mut n,
        );
        // p = 0xFFFF, v = 0xFFF, kp = 0, kd = 0xFFF, t = 0.
        assert_eq!(b, [0xFF, 0xFF, 0xFF, 0xF0, 0x00, 0xFF, 0xF0, 0x00]);
    }

    #[test]
    fn out_of_range_is_clamped_and_counted_never_wrapped() {
        let (d, n) = round_trip(MitCommand {
            position_rad: 100.0,
            velocity_rad_s: -1e9,
            kp: -3.0,
            kd: 99.0,
            torque_nm: f64::INFINITY,
        });
        assert_eq!(n.clamped, 5);
        assert_eq!(
            (d.position_rad, d.velocity_rad_s, d.kp, d.kd, d.torque_nm),
            (12.5, -50.0, 0.0, 5.0, 18.0)
        );
        // Just past the top is the top, not zero.
        let (d, n) = round_trip(MitCommand {
            position_rad: 12.5 + 1e-9,
            ..MitCommand::limp(0.0)
        });
        assert_eq!((d.position_rad, n.clamped), (12.5, 1));
    }

    #[test]
    fn nan_is_never_encoded() {
        let mut e = CommandEncoder::new(AK80);
        let mut n = EncodeCounters::default();
        let good = MitCommand {
            position_rad: 1.0,
            velocity_rad_s: 2.0,
            kp: 30.0,
            kd: 1.0,
            torque_nm: 0.5,
        };
        let first = e.encode(&good, &mut n);
        let again = e.encode(
            &MitCommand {
                position_rad: f64::NAN,
                velocity_rad_s: f64::NAN,
                kp: f64::NAN,
                kd: f64::NAN,
                torque_nm: f64::NAN,
            },
            &mut n,
        );
        assert_eq!(first, again, "the last good values are sent");
        assert_eq!(n.nan, 5);
        // Before any good value: 0 clamped into the range.
        let mut fresh = CommandEncoder::new(AK80);
        let b = fresh.encode(&MitCommand::limp(f64::NAN), &mut n);
        let d = decode_command(&b, &AK80).expect("8 bytes");
        assert!(d.position_rad.abs() < 1e-3 && d.kp == 0.0);
    }

    #[test]
    fn reply_round_trips() {
        let mut n = EncodeCounters::default();
        for i in 0..=50 {
            let f = f64::from(i) / 50.0;
            let r = MitReply {
                id: 0x12,
                position_rad: -12.5 + 25.0 * f,
                velocity_rad_s: 50.0 - 100.0 * f,
                torque_nm: -18.0 + 36.0 * f,
            };
            let b = encode_reply(&r, &AK80, &mut n);
            let d = decode_reply(&b, &AK80).expect("6 bytes");
            assert_eq!(d.id, 0x12);
            assert_close(d.position_rad, r.position_rad, step(12.5, -12.5, 16), "p");
            assert_close(
                d.velocity_rad_s,
                r.velocity_rad_s,
                step(50.0, -50.0, 12),
                "v",
            );
            assert_close(d.torque_nm, r.torque_nm, step(18.0, -18.0, 12), "t");
        }
        assert_eq!(n, EncodeCounters::default());
        let b = encode_reply(
            &MitReply {
                id: 1,
                position_rad: 40.0,
                velocity_rad_s: f64::NAN,
                torque_nm: -40.0,
            },
            &AK80,
            &mut n,
        );
        let d = decode_reply(&b, &AK80).expect("6 bytes");
        assert_eq!((d.position_rad, d.torque_nm), (12.5, -18.0));
        assert_eq!((n.clamped, n.nan), (2, 1));
    }

    #[test]
    fn special_frames() {
        assert_eq!(special(&ENTER_MOTOR_MODE), Some(Special::EnterMotorMode));
        assert_eq!(special(&EXIT_MOTOR_MODE), Some(Special::ExitMotorMode));
        assert_eq!(special(&SET_ZERO), Some(Special::SetZero));
        assert_eq!(special(&[0xFF; 7]), None);
        assert_eq!(special(&[0xFF; 8]), None);
    }

    const IDS: ImuIds = ImuIds {
        quaternion_id: 0x60,
        gyro_id: 0x61,
        accel_id: 0x62,
    };

    #[test]
    fn imu_round_trips() {
        let s = ImuSample {
            quaternion_wxyz: [0.9, -0.1, 0.3, -0.3],
            angular_velocity_rad_s: [1.234, -20.0, 0.0],
            acceleration_m_s2: [0.1, -9.81, 60.0],
            sequence: 65535,
        };
        let mut n = EncodeCounters::default();
        let frames = encode_imu(&s, &IDS, &mut n);
        assert_eq!(n, EncodeCounters::default());
        let mut a = ImuAssembler::default();
        let mut out = None;
        for (id, data) in &frames {
            out = a.push(*id, data, &IDS).expect("imu frame");
        }
        let d = out.expect("complete after A, B, C");
        assert_eq!(d.sequence, 65535);
        for i in 0..4 {
            assert_close(d.quaternion_wxyz[i], s.quaternion_wxyz[i], QUAT_LSB, "q");
        }
        for i in 0..3 {
            assert_close(
                d.angular_velocity_rad_s[i],
                s.angular_velocity_rad_s[i],
                GYRO_LSB_RAD_S,
                "gyro",
            );
            assert_close(
                d.acceleration_m_s2[i],
                s.acceleration_m_s2[i],
                ACCEL_LSB_M_S2,
                "accel",
            );
        }
        // Out of range: clamped and counted.
        let big = ImuSample {
            angular_velocity_rad_s: [100.0, f64::NAN, 0.0],
            ..s
        };
        let _ = encode_imu(&big, &IDS, &mut n);
        assert_eq!((n.clamped, n.nan), (1, 1));
    }

    #[test]
    fn imu_parts_with_different_sequences_do_not_combine() {
        let mut n = EncodeCounters::default();
        let s = |seq| ImuSample {
            quaternion_wxyz: [1.0, 0.0, 0.0, 0.0],
            angular_velocity_rad_s: [0.0; 3],
            acceleration_m_s2: [0.0, 0.0, 9.81],
            sequence: seq,
        };
        let f1 = encode_imu(&s(1), &IDS, &mut n);
        let f2 = encode_imu(&s(2), &IDS, &mut n);
        let mut a = ImuAssembler::default();
        assert_eq!(a.push(f1[0].0, &f1[0].1, &IDS), Ok(None));
        assert_eq!(a.push(f1[1].0, &f1[1].1, &IDS), Ok(None));
        assert_eq!(a.push(f2[2].0, &f2[2].1, &IDS), Ok(None));
        assert_eq!(a.incomplete, 1);
        assert_eq!(a.push(0x99, &[0; 8], &IDS), Err(FrameError::UnknownId));
        assert_eq!(
            a.push(IDS.gyro_id, &[0; 7], &IDS),
            Err(FrameError::WrongLength)
        );
    }

    proptest! {
        #[test]
        fn arbitrary_frames_never_panic(id in 0u32..0x800, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
            let command = decode_command(&data, &AK80);
            prop_assert_eq!(command.is_ok(), data.len() == COMMAND_LEN);
            if let Ok(c) = command {
                prop_assert!(c.position_rad.abs() <= 12.5 && c.kp >= 0.0 && c.kp <= 500.0);
            }
            let reply = decode_reply(&data, &AK80);
            prop_assert_eq!(reply.is_ok(), data.len() == REPLY_LEN);
            let mut a = ImuAssembler::default();
            let imu = a.push(id, &data, &IDS);
            let is_imu_id = id == IDS.quaternion_id || id == IDS.gyro_id || id == IDS.accel_id;
            match imu {
                Ok(_) => prop_assert!(is_imu_id && data.len() == IMU_LEN),
                Err(FrameError::WrongLength) => prop_assert!(data.len() != IMU_LEN),
                Err(FrameError::UnknownId) => prop_assert!(!is_imu_id),
            }
            let _ = special(&data);
        }
    }
}
