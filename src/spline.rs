//! Piecewise quintic splines: the trajectories of a stand-up motion (paper eq. 1–2).
//!
//! A [`Spline`] is one scalar trajectory through up to [`MAX_KNOTS`] [`Knot`]s, each giving time,
//! position, velocity and acceleration. Between two knots a [`Segment`] holds the unique quintic
//! polynomial in `τ = t − t0` that matches position, velocity and acceleration at both ends, so the
//! spline is C2-continuous (position, velocity and acceleration are continuous at every knot).
//! A [`PoseSpline`] bundles six of them for one end-effector pose (x, y, z, roll, pitch, yaw).
//!
//! # Units and frames
//! Times are absolute, in seconds (`_s`), on whatever clock the caller uses (the motion engine uses
//! seconds since the motion started). Values carry the unit of the quantity they describe (m for
//! x, y, z and rad for roll, pitch, yaw, relative to the base frame), velocities that unit per
//! second and accelerations that unit per second squared. This module does not interpret them.
//!
//! # RT contract
//! Everything here is allocation-free (fixed-size arrays, `Copy` types), never panics, never
//! blocks and is deterministic: the same knots and times give bit-identical samples. Building a
//! spline is cheap enough to do inside the tick; [`Spline::push`] fits only the new segment.
//! Sampling is a binary search over at most `MAX_KNOTS − 1` segments and one Horner evaluation.
//!
//! # Failure behaviour
//! Construction returns a small `Copy` [`SplineError`] and leaves the spline unchanged on error:
//! non-finite times or values, a segment whose duration is not strictly positive (no knots are
//! silently skipped, which would make the setpoint jump), or more than [`MAX_KNOTS`] knots.
//! Sampling never fails: outside `[start_s, end_s]` it holds the first or last knot's position,
//! velocity and acceleration, and a NaN time gives the first knot's values, so a spline built from
//! finite knots never returns NaN.

/// Maximum number of knots of one scalar [`Spline`] (so at most `MAX_KNOTS − 1` segments).
pub const MAX_KNOTS: usize = 16;

/// Maximum number of segments of one scalar [`Spline`].
const MAX_SEGMENTS: usize = MAX_KNOTS - 1;

/// One knot of a spline: the value, velocity and acceleration at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    /// Time of the knot, s.
    pub t_s: f64,
    /// Position (value) at the knot, in the trajectory's unit.
    pub pos: f64,
    /// Velocity at the knot, unit/s.
    pub vel: f64,
    /// Acceleration at the knot, unit/s².
    pub acc: f64,
}

impl Knot {
    /// A knot at rest: position `pos` at time `t_s` with zero velocity and acceleration.
    pub const fn rest(t_s: f64, pos: f64) -> Knot {
        Knot {
            t_s,
            pos,
            vel: 0.0,
            acc: 0.0,
        }
    }

    /// Checks that time and values are finite.
    fn validate(&self) -> Result<(), SplineError> {
        if !self.t_s.is_finite() {
            return Err(SplineError::NonFiniteTime);
        }
        if !(self.pos.is_finite() && self.vel.is_finite() && self.acc.is_finite()) {
            return Err(SplineError::NonFiniteValue);
        }
        Ok(())
    }

    /// The knot's values as a sample.
    const fn sample(&self) -> Sample {
        Sample {
            pos: self.pos,
            vel: self.vel,
            acc: self.acc,
        }
    }
}

/// The value of a spline at one time: position, velocity and acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Position, in the trajectory's unit.
    pub pos: f64,
    /// Velocity, unit/s.
    pub vel: f64,
    /// Acceleration, unit/s².
    pub acc: f64,
}

/// Why a spline or segment could not be built. Small and `Copy`: it is produced inside the tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SplineError {
    /// A knot time (or the difference of two knot times) is NaN or infinite.
    #[error("knot time is not finite (NaN or infinite)")]
    NonFiniteTime,
    /// A segment's duration is zero or negative: knots must be at strictly increasing times.
    #[error("segment duration must be > 0 s (knots at equal or decreasing times)")]
    NonPositiveDuration,
    /// A knot position, velocity or acceleration is NaN or infinite, or the fitted polynomial
    /// overflows (values far too large for the segment's duration).
    #[error(
        "knot position, velocity or acceleration is not finite, or the segment polynomial overflows"
    )]
    NonFiniteValue,
    /// More than [`MAX_KNOTS`] knots were given for one spline.
    #[error("too many knots: a spline holds at most {} knots", MAX_KNOTS)]
    TooManyKnots,
    /// No knots were given.
    #[error("a spline needs at least one knot, none were given")]
    Empty,
}

/// One quintic polynomial piece between two knots (paper eq. 1–2).
///
/// Laid out as two cache lines, one per half of the segment: a sample reads one of them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Segment {
    /// Start time, s.
    t0_s: f64,
    /// Middle time `t0 + (t1 − t0)/2`, s: samples up to it use `coeffs`, later ones `end_coeffs`.
    mid_s: f64,
    /// Coefficients `c0..c5` of the polynomial in `τ = t − t0` (τ in s), paper eq. 2.
    coeffs: [f64; 6],
    /// End time, s (the end knot's time, kept exactly rather than recomputed as `t0 + T`).
    t1_s: f64,
    /// The same polynomial expanded about the end, in `σ = t − t1` (σ in s). Used for the second
    /// half of the segment, so that the end knot's values are met to rounding instead of through
    /// the cancellation of large terms (which costs ~1e-8 in acceleration for 10 ms segments).
    end_coeffs: [f64; 6],
}

impl Segment {
    /// Placeholder for unused slots of a [`Spline`]; never sampled.
    const UNUSED: Segment = Segment {
        t0_s: 0.0,
        mid_s: 0.5,
        coeffs: [0.0; 6],
        t1_s: 1.0,
        end_coeffs: [0.0; 6],
    };

    /// Fits the quintic that matches `start` and `end` in position, velocity and acceleration.
    ///
    /// The duration `T = end.t_s − start.t_s` must be finite and strictly positive; all values
    /// must be finite, and so must the resulting coefficients.
    ///
    /// # Errors
    /// [`SplineError::NonFiniteTime`], [`SplineError::NonFiniteValue`] or
    /// [`SplineError::NonPositiveDuration`].
    pub fn new(start: Knot, end: Knot) -> Result<Segment, SplineError> {
        start.validate()?;
        end.validate()?;
        let t = end.t_s - start.t_s;
        if !t.is_finite() {
            return Err(SplineError::NonFiniteTime);
        }
        if t <= 0.0 {
            return Err(SplineError::NonPositiveDuration);
        }
        let coeffs = fit(start.sample(), end.sample(), t);
        // Time reversal u = t1 − t turns the end into a start: velocities change sign, and the
        // coefficients of odd powers change sign back when re-expressed in σ = t − t1 = −u.
        let reversed = fit(
            Sample {
                vel: -end.vel,
                ..end.sample()
            },
            Sample {
                vel: -start.vel,
                ..start.sample()
            },
            t,
        );
        let [k0, k1, k2, k3, k4, k5] = reversed;
        let end_coeffs = [k0, -k1, k2, -k3, k4, -k5];
        if !coeffs
            .iter()
            .chain(end_coeffs.iter())
            .all(|c| c.is_finite())
        {
            return Err(SplineError::NonFiniteValue);
        }
        let segment = Segment {
            t0_s: start.t_s,
            mid_s: start.t_s + 0.5 * t,
            coeffs,
            t1_s: end.t_s,
            end_coeffs,
        };
        // A cheap guard against overflow inside the polynomial.
        let finite = |s: Sample| s.pos.is_finite() && s.vel.is_finite() && s.acc.is_finite();
        if !(finite(horner(&coeffs, t)) && finite(horner(&end_coeffs, -t))) {
            return Err(SplineError::NonFiniteValue);
        }
        Ok(segment)
    }

    /// Samples the segment at absolute time `t_s`.
    ///
    /// Times outside `[t0_s, t1_s]` are clamped to the nearest end (so the result is the
    /// polynomial's value there, not an extrapolation); a NaN time samples the start.
    ///
    /// The first half of the segment is evaluated from the expansion about `t0_s` (the
    /// coefficients of paper eq. 2), the second half from the same polynomial expanded about
    /// `t1_s`, so both knots are met to rounding.
    pub fn sample(&self, t_s: f64) -> Sample {
        // Each half reads only its own cache line (`f64::max` / `min` turn a NaN offset into 0).
        if t_s.is_nan() || t_s <= self.mid_s {
            horner(&self.coeffs, (t_s - self.t0_s).max(0.0))
        } else {
            horner(&self.end_coeffs, (t_s - self.t1_s).min(0.0))
        }
    }

    /// Start time, s.
    pub fn t0_s(&self) -> f64 {
        self.t0_s
    }

    /// End time, s (exactly the end knot's time).
    pub fn t1_s(&self) -> f64 {
        self.t1_s
    }

    /// Duration `t1_s − t0_s`, s.
    pub fn duration_s(&self) -> f64 {
        self.t1_s - self.t0_s
    }

    /// Polynomial coefficients `c0..c5` in `τ = t − t0_s` (paper eq. 2).
    pub fn coeffs(&self) -> [f64; 6] {
        self.coeffs
    }
}

/// Coefficients of the quintic in `τ ∈ [0, T]` that starts at `s0` and ends at `s1` (paper eq. 2).
fn fit(s0: Sample, s1: Sample, t: f64) -> [f64; 6] {
    let (p0, v0, a0) = (s0.pos, s0.vel, s0.acc);
    let (p1, v1, a1) = (s1.pos, s1.vel, s1.acc);
    let d = p1 - p0;
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t3 * t;
    let t5 = t4 * t;
    [
        p0,
        v0,
        a0 / 2.0,
        (20.0 * d - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t2) / (2.0 * t3),
        (-30.0 * d + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t2) / (2.0 * t4),
        (12.0 * d - 6.0 * (v1 + v0) * t + (a1 - a0) * t2) / (2.0 * t5),
    ]
}

/// Position, velocity and acceleration of `Σ c_k x^k` at `x` (Horner's rule).
fn horner(c: &[f64; 6], x: f64) -> Sample {
    let [c0, c1, c2, c3, c4, c5] = *c;
    let pos = c0 + x * (c1 + x * (c2 + x * (c3 + x * (c4 + x * c5))));
    let vel = c1 + x * (2.0 * c2 + x * (3.0 * c3 + x * (4.0 * c4 + x * 5.0 * c5)));
    let acc = 2.0 * c2 + x * (6.0 * c3 + x * (12.0 * c4 + x * 20.0 * c5));
    Sample { pos, vel, acc }
}

/// A scalar piecewise quintic spline through 1 to [`MAX_KNOTS`] knots at strictly increasing
/// times. Fixed-size storage, no allocation.
///
/// Laid out for a sample to touch few cache lines: the knot count and times first (what the
/// search reads), then the segments (one line per sample), then the full knots (read only before
/// the first or after the last knot).
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct Spline {
    /// Number of knots in use, `1..=MAX_KNOTS`.
    len: usize,
    /// Knot times, s (a copy of the knots' `t_s`); only the first `len` are meaningful.
    times_s: [f64; MAX_KNOTS],
    /// Segments; segment `i` joins knots `i` and `i + 1`. Only the first `len − 1` are meaningful.
    segments: [Segment; MAX_SEGMENTS],
    /// Knots; only the first `len` are meaningful.
    knots: [Knot; MAX_KNOTS],
}

impl PartialEq for Spline {
    /// Two splines are equal when their knots in use are equal (unused slots are ignored).
    fn eq(&self, other: &Spline) -> bool {
        self.len == other.len && self.active_knots() == other.active_knots()
    }
}

impl Spline {
    /// A spline with one knot: constant at `first`'s values for all times.
    ///
    /// # Errors
    /// [`SplineError::NonFiniteTime`] or [`SplineError::NonFiniteValue`].
    pub fn new(first: Knot) -> Result<Spline, SplineError> {
        first.validate()?;
        Ok(Spline {
            len: 1,
            times_s: [first.t_s; MAX_KNOTS],
            segments: [Segment::UNUSED; MAX_SEGMENTS],
            knots: [first; MAX_KNOTS],
        })
    }

    /// Appends a knot strictly after the last one and fits only the new segment.
    ///
    /// On error the spline is unchanged.
    ///
    /// # Errors
    /// [`SplineError::NonFiniteTime`], [`SplineError::NonFiniteValue`],
    /// [`SplineError::TooManyKnots`] or [`SplineError::NonPositiveDuration`].
    pub fn push(&mut self, knot: Knot) -> Result<(), SplineError> {
        knot.validate()?;
        if self.len >= MAX_KNOTS {
            return Err(SplineError::TooManyKnots);
        }
        let segment = Segment::new(self.last_knot(), knot)?;
        let (Some(knot_slot), Some(time_slot), Some(segment_slot)) = (
            self.knots.get_mut(self.len),
            self.times_s.get_mut(self.len),
            self.segments.get_mut(self.len - 1),
        ) else {
            return Err(SplineError::TooManyKnots);
        };
        *knot_slot = knot;
        *time_slot = knot.t_s;
        *segment_slot = segment;
        self.len += 1;
        Ok(())
    }

    /// Builds a spline through `knots`, in order.
    ///
    /// # Errors
    /// [`SplineError::Empty`] for no knots, [`SplineError::TooManyKnots`] for more than
    /// [`MAX_KNOTS`], or the first error of [`Spline::new`] / [`Spline::push`].
    pub fn from_knots(knots: &[Knot]) -> Result<Spline, SplineError> {
        let Some((first, rest)) = knots.split_first() else {
            return Err(SplineError::Empty);
        };
        if knots.len() > MAX_KNOTS {
            return Err(SplineError::TooManyKnots);
        }
        let mut spline = Spline::new(*first)?;
        for knot in rest {
            spline.push(*knot)?;
        }
        Ok(spline)
    }

    /// Samples the spline at absolute time `t_s`.
    ///
    /// Before the first knot (or for a NaN time) this is the first knot's position, velocity and
    /// acceleration; at or after the last knot it is the last knot's.
    pub fn sample(&self, t_s: f64) -> Sample {
        self.sample_at(self.locate(t_s), t_s)
    }

    /// Where `t_s` falls among the knots (a binary search over the knot times).
    fn locate(&self, t_s: f64) -> Place {
        let times = self.times_s.get(..self.len).unwrap_or(&self.times_s);
        let (Some(&first_s), Some(&last_s)) = (times.first(), times.last()) else {
            return Place::First;
        };
        if t_s.is_nan() || t_s < first_s {
            return Place::First;
        }
        if t_s >= last_s {
            return Place::Last;
        }
        // first_s <= t_s < last_s: the number of knots at or before t_s is in 1..len.
        match times.partition_point(|&k| k <= t_s).checked_sub(1) {
            Some(i) => Place::Segment(i),
            None => Place::First,
        }
    }

    /// The sample at `t_s`, which lies at `place` on this spline's knot times.
    fn sample_at(&self, place: Place, t_s: f64) -> Sample {
        match place {
            Place::First => self.first_knot().sample(),
            Place::Last => self.last_knot().sample(),
            Place::Segment(i) => self
                .segments
                .get(i)
                .map_or_else(|| self.first_knot().sample(), |segment| segment.sample(t_s)),
        }
    }

    /// Time of the first knot, s.
    pub fn start_s(&self) -> f64 {
        self.first_knot().t_s
    }

    /// Time of the last knot, s.
    pub fn end_s(&self) -> f64 {
        self.last_knot().t_s
    }

    /// Number of knots, `1..=MAX_KNOTS`.
    pub fn knot_count(&self) -> usize {
        self.len
    }

    /// The first knot.
    pub fn first_knot(&self) -> Knot {
        self.knots.first().copied().unwrap_or(Knot::rest(0.0, 0.0))
    }

    /// The last knot.
    pub fn last_knot(&self) -> Knot {
        self.active_knots()
            .last()
            .copied()
            .unwrap_or_else(|| self.first_knot())
    }

    /// The knots in use, in time order.
    pub fn knots(&self) -> &[Knot] {
        self.active_knots()
    }

    /// The knots in use.
    fn active_knots(&self) -> &[Knot] {
        self.knots.get(..self.len).unwrap_or(&self.knots)
    }
}

/// Where a time falls on a spline's knots.
#[derive(Debug, Clone, Copy)]
enum Place {
    /// Before the first knot (or a NaN time).
    First,
    /// At or after the last knot.
    Last,
    /// Within segment `i` (from knot `i` to knot `i + 1`).
    Segment(usize),
}

/// Six scalar splines for one end-effector pose: x, y, z (m), roll, pitch, yaw (rad), relative to
/// the base frame. Roll, pitch and yaw are interpolated per axis (no unwrapping).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSpline {
    /// The six axes, in the order x, y, z, roll, pitch, yaw. They share their knot times (every
    /// knot is pushed onto all six), so one search locates a time on all of them.
    axes: [Spline; 6],
}

impl PoseSpline {
    /// A constant pose `[x, y, z, roll, pitch, yaw]` (m, rad) starting at `t_s`.
    ///
    /// # Errors
    /// [`SplineError::NonFiniteTime`] or [`SplineError::NonFiniteValue`].
    pub fn new(t_s: f64, pose: [f64; 6]) -> Result<PoseSpline, SplineError> {
        let mut axes = [Spline::new(Knot::rest(t_s, 0.0))?; 6];
        for (axis, &value) in axes.iter_mut().zip(pose.iter()) {
            *axis = Spline::new(Knot::rest(t_s, value))?;
        }
        Ok(PoseSpline { axes })
    }

    /// Appends a rest knot (velocity = acceleration = 0) at `t_s` with `pose` on all six axes.
    ///
    /// Either all axes get the knot or, on error, none does.
    ///
    /// # Errors
    /// As [`Spline::push`].
    pub fn push_rest(&mut self, t_s: f64, pose: [f64; 6]) -> Result<(), SplineError> {
        let mut axes = self.axes;
        for (axis, &value) in axes.iter_mut().zip(pose.iter()) {
            axis.push(Knot::rest(t_s, value))?;
        }
        self.axes = axes;
        Ok(())
    }

    /// Appends a knot at `t_s` with `pose` and velocities `velocity` (unit/s) on all six axes
    /// and zero accelerations. Either all axes get the knot or, on error, none does.
    ///
    /// # Errors
    /// As [`Spline::push`].
    pub fn push_moving(
        &mut self,
        t_s: f64,
        pose: [f64; 6],
        velocity: [f64; 6],
    ) -> Result<(), SplineError> {
        let mut axes = self.axes;
        for ((axis, &pos), &vel) in axes.iter_mut().zip(pose.iter()).zip(velocity.iter()) {
            axis.push(Knot {
                t_s,
                pos,
                vel,
                acc: 0.0,
            })?;
        }
        self.axes = axes;
        Ok(())
    }

    /// The last knot of every axis, as `[x, y, z, roll, pitch, yaw]` positions.
    pub fn last_pose(&self) -> [f64; 6] {
        self.axes.map(|axis| axis.last_knot().pos)
    }

    /// The six axes, in the order x, y, z, roll, pitch, yaw.
    pub fn axes(&self) -> &[Spline; 6] {
        &self.axes
    }

    /// Samples all six axes at `t_s`.
    pub fn sample(&self, t_s: f64) -> [Sample; 6] {
        let [x, ..] = &self.axes;
        let place = x.locate(t_s);
        self.axes.map(|axis| axis.sample_at(place, t_s))
    }

    /// Positions of all six axes at `t_s`: `[x, y, z, roll, pitch, yaw]` (m, rad).
    pub fn position(&self, t_s: f64) -> [f64; 6] {
        self.sample(t_s).map(|s| s.pos)
    }

    /// Time of the first knot (the earliest over the axes), s.
    pub fn start_s(&self) -> f64 {
        self.axes
            .iter()
            .map(Spline::start_s)
            .fold(f64::INFINITY, f64::min)
    }

    /// Time of the last knot (the latest over the axes), s.
    pub fn end_s(&self) -> f64 {
        self.axes
            .iter()
            .map(Spline::end_s)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    fn knot_strategy() -> impl Strategy<Value = (f64, f64, f64)> {
        (-10.0..=10.0f64, -10.0..=10.0f64, -10.0..=10.0f64)
    }

    proptest! {
        #[test]
        fn segment_meets_boundary_conditions(
            t0 in -100.0..100.0f64,
            dur in 0.01..=5.0f64,
            (p0, v0, a0) in knot_strategy(),
            (p1, v1, a1) in knot_strategy(),
        ) {
            let start = Knot { t_s: t0, pos: p0, vel: v0, acc: a0 };
            let end = Knot { t_s: t0 + dur, pos: p1, vel: v1, acc: a1 };
            let seg = Segment::new(start, end).unwrap();
            let s0 = seg.sample(seg.t0_s());
            let s1 = seg.sample(seg.t1_s());
            prop_assert!(close(s0.pos, p0, 1e-9) && close(s0.vel, v0, 1e-9) && close(s0.acc, a0, 1e-9));
            prop_assert!(close(s1.pos, p1, 1e-9), "pos {} vs {}", s1.pos, p1);
            prop_assert!(close(s1.vel, v1, 1e-9), "vel {} vs {}", s1.vel, v1);
            prop_assert!(close(s1.acc, a1, 1e-9), "acc {} vs {}", s1.acc, a1);
        }

        #[test]
        fn both_expansions_are_the_same_polynomial(
            dur in 0.01..=5.0f64,
            (p0, v0, a0) in knot_strategy(),
            (p1, v1, a1) in knot_strategy(),
            frac in 0.0..=1.0f64,
        ) {
            let start = Knot { t_s: 0.0, pos: p0, vel: v0, acc: a0 };
            let end = Knot { t_s: dur, pos: p1, vel: v1, acc: a1 };
            let seg = Segment::new(start, end).unwrap();
            let tau = frac * dur;
            let a = horner(&seg.coeffs, tau);
            let b = horner(&seg.end_coeffs, tau - dur);
            // Absolute rounding scales with the largest terms, |Δ|/T² for acceleration.
            let scale = 1.0 + ((p1 - p0).abs() + 20.0 * dur + 20.0 * dur * dur) / (dur * dur);
            prop_assert!(close(a.pos, b.pos, 1e-12 * scale * dur * dur));
            prop_assert!(close(a.vel, b.vel, 1e-12 * scale * dur));
            prop_assert!(close(a.acc, b.acc, 1e-12 * scale), "{} vs {}", a.acc, b.acc);
            // The paper's coefficients alone meet the end knot to the same rounding.
            let at_end = horner(&seg.coeffs(), dur);
            prop_assert!(close(at_end.pos, p1, 1e-9));
            prop_assert!(close(at_end.acc, a1, 1e-12 * scale));
        }

        #[test]
        fn spline_is_c2_at_interior_knots(
            durs in proptest::collection::vec(0.01..=5.0f64, 1..MAX_KNOTS),
            vals in proptest::collection::vec(knot_strategy(), MAX_KNOTS),
        ) {
            let mut knots = [Knot::rest(0.0, 0.0); MAX_KNOTS];
            let mut t = 0.0;
            let n = durs.len() + 1;
            for ((i, k), &(p, v, a)) in knots.iter_mut().enumerate().take(n).zip(vals.iter()) {
                *k = Knot { t_s: t, pos: p, vel: v, acc: a };
                if let Some(d) = durs.get(i) {
                    t += d;
                }
            }
            let spline = Spline::from_knots(&knots[..n]).unwrap();
            prop_assert_eq!(spline.knot_count(), n);
            for (i, knot) in knots.iter().enumerate().take(n - 1).skip(1) {
                let left = spline.segments[i - 1].sample(knot.t_s);
                let right = spline.segments[i].sample(knot.t_s);
                let at = spline.sample(knot.t_s);
                prop_assert!(close(left.pos, right.pos, 1e-9));
                prop_assert!(close(left.vel, right.vel, 1e-9));
                prop_assert!(close(left.acc, right.acc, 1e-9), "acc {} vs {}", left.acc, right.acc);
                prop_assert_eq!(at, knot.sample());
                // Also through the paper's coefficients of the left segment alone.
                let paper = horner(&spline.segments[i - 1].coeffs(), spline.segments[i - 1].duration_s());
                prop_assert!(close(paper.pos, right.pos, 1e-9));
                prop_assert!(close(paper.vel, right.vel, 1e-9));
            }
            // Sampling inside never produces NaN and stays consistent with the segment.
            let mid = 0.5 * (spline.start_s() + spline.end_s());
            prop_assert!(spline.sample(mid).pos.is_finite());
        }

        #[test]
        fn rest_to_rest_is_minimum_jerk(
            t0 in -10.0..10.0f64,
            dur in 0.01..=5.0f64,
            p0 in -10.0..=10.0f64,
            p1 in -10.0..=10.0f64,
            frac in 0.0..=1.0f64,
        ) {
            // The profile is checked at the times the segment holds: its end knot's time and the
            // sample time are rounded sums, so the phase `s` is taken from them (with `t0` far
            // from 0 and a short `dur`, `frac` alone is off by ~1e-13, times a slope up to 38).
            let t1 = t0 + dur;
            let t = t0 + frac * dur;
            let seg = Segment::new(Knot::rest(t0, p0), Knot::rest(t1, p1)).unwrap();
            let s = (t - t0) / (t1 - t0);
            let expected = p0 + (p1 - p0) * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
            let got = seg.sample(t).pos;
            prop_assert!(close(got, expected, 1e-12), "{got} vs {expected}");
        }

        #[test]
        fn sampling_random_times_is_finite(
            durs in proptest::collection::vec(0.01..=5.0f64, 0..MAX_KNOTS),
            t in proptest::num::f64::ANY,
        ) {
            let mut spline = Spline::new(Knot { t_s: 1.0, pos: 2.0, vel: 3.0, acc: -4.0 }).unwrap();
            let mut time = 1.0;
            for (i, d) in durs.iter().enumerate() {
                time += d;
                spline.push(Knot { t_s: time, pos: i as f64, vel: -1.0, acc: 5.0 }).unwrap();
            }
            let s = spline.sample(t);
            prop_assert!(s.pos.is_finite() && s.vel.is_finite() && s.acc.is_finite());
        }
    }

    #[test]
    fn rest_helper_has_zero_derivatives() {
        assert_eq!(
            Knot::rest(1.5, -2.0),
            Knot {
                t_s: 1.5,
                pos: -2.0,
                vel: 0.0,
                acc: 0.0
            }
        );
    }

    #[test]
    fn single_knot_is_constant() {
        let k = Knot {
            t_s: 2.0,
            pos: 1.0,
            vel: 0.5,
            acc: 0.25,
        };
        let s = Spline::new(k).unwrap();
        for t in [
            -1e9,
            0.0,
            2.0,
            3.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(s.sample(t), k.sample());
        }
        assert_eq!(s.start_s(), 2.0);
        assert_eq!(s.end_s(), 2.0);
        assert_eq!(s.knot_count(), 1);
        assert_eq!(s.last_knot(), k);
    }

    #[test]
    fn clamps_before_and_after() {
        let first = Knot {
            t_s: 1.0,
            pos: 0.0,
            vel: 1.0,
            acc: 2.0,
        };
        let last = Knot {
            t_s: 3.0,
            pos: 5.0,
            vel: -1.0,
            acc: 0.5,
        };
        let s = Spline::from_knots(&[first, Knot::rest(2.0, 4.0), last]).unwrap();
        assert_eq!(s.sample(0.0), first.sample());
        assert_eq!(s.sample(1.0), first.sample());
        assert_eq!(s.sample(f64::NEG_INFINITY), first.sample());
        assert_eq!(s.sample(f64::NAN), first.sample());
        assert_eq!(s.sample(3.0), last.sample());
        assert_eq!(s.sample(100.0), last.sample());
        assert_eq!(s.sample(f64::INFINITY), last.sample());
        assert_eq!(s.sample(2.0), Knot::rest(2.0, 4.0).sample());
        assert_eq!(s.start_s(), 1.0);
        assert_eq!(s.end_s(), 3.0);
        assert_eq!(s.last_knot(), last);
        assert_eq!(s.knots().len(), 3);
        // Segment sampling clamps too.
        let seg = Segment::new(first, last).unwrap();
        assert_eq!(seg.sample(-5.0), seg.sample(1.0));
        assert_eq!(seg.sample(f64::NAN), seg.sample(1.0));
        assert_eq!(seg.sample(9.0), seg.sample(3.0));
        assert_eq!(seg.duration_s(), 2.0);
        assert_eq!(seg.coeffs()[0], 0.0);
    }

    #[test]
    fn rest_to_rest_midpoint_and_monotone() {
        let seg = Segment::new(Knot::rest(0.0, 0.0), Knot::rest(2.0, 1.0)).unwrap();
        let mid = seg.sample(1.0);
        assert!(close(mid.pos, 0.5, 1e-15));
        assert!(close(mid.vel, 1.875 / 2.0, 1e-12));
        let mut prev = -1.0;
        for i in 0..=200 {
            let p = seg.sample(f64::from(i) * 0.01).pos;
            assert!(p >= prev);
            prev = p;
        }
    }

    #[test]
    fn bad_durations_are_rejected() {
        let a = Knot::rest(1.0, 0.0);
        assert_eq!(
            Segment::new(a, Knot::rest(1.0, 1.0)),
            Err(SplineError::NonPositiveDuration)
        );
        assert_eq!(
            Segment::new(a, Knot::rest(0.5, 1.0)),
            Err(SplineError::NonPositiveDuration)
        );
        assert_eq!(
            Segment::new(a, Knot::rest(f64::NAN, 1.0)),
            Err(SplineError::NonFiniteTime)
        );
        assert_eq!(
            Segment::new(a, Knot::rest(f64::INFINITY, 1.0)),
            Err(SplineError::NonFiniteTime)
        );
        assert_eq!(
            Segment::new(Knot::rest(f64::NEG_INFINITY, 0.0), a),
            Err(SplineError::NonFiniteTime)
        );
        // Finite times whose difference overflows.
        assert_eq!(
            Segment::new(Knot::rest(-f64::MAX, 0.0), Knot::rest(f64::MAX, 0.0)),
            Err(SplineError::NonFiniteTime)
        );
        let mut s = Spline::new(a).unwrap();
        assert_eq!(
            s.push(Knot::rest(1.0, 2.0)),
            Err(SplineError::NonPositiveDuration)
        );
        assert_eq!(
            s.push(Knot::rest(0.0, 2.0)),
            Err(SplineError::NonPositiveDuration)
        );
        assert_eq!(
            s.push(Knot::rest(f64::NAN, 2.0)),
            Err(SplineError::NonFiniteTime)
        );
        assert_eq!(s.knot_count(), 1);
        assert_eq!(
            Spline::from_knots(&[a, Knot::rest(0.9, 1.0)]),
            Err(SplineError::NonPositiveDuration)
        );
        // A tiny but positive duration is accepted (no epsilon skipping).
        assert!(s.push(Knot::rest(1.0 + 1e-9, 0.0)).is_ok());
    }

    #[test]
    fn bad_values_are_rejected() {
        let a = Knot::rest(0.0, 0.0);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut k = Knot::rest(1.0, 0.0);
            k.pos = bad;
            assert_eq!(Segment::new(a, k), Err(SplineError::NonFiniteValue));
            let mut k = Knot::rest(1.0, 0.0);
            k.vel = bad;
            assert_eq!(Segment::new(k, a), Err(SplineError::NonFiniteValue));
            let mut k = Knot::rest(1.0, 0.0);
            k.acc = bad;
            assert_eq!(Spline::new(k), Err(SplineError::NonFiniteValue));
            assert_eq!(
                Spline::new(Knot::rest(bad, 0.0)),
                Err(SplineError::NonFiniteTime)
            );
            assert_eq!(
                PoseSpline::new(0.0, [0.0, 0.0, bad, 0.0, 0.0, 0.0]),
                Err(SplineError::NonFiniteValue)
            );
        }
        // Coefficients that overflow.
        assert_eq!(
            Segment::new(a, Knot::rest(1e-70, 1e300)),
            Err(SplineError::NonFiniteValue)
        );
    }

    #[test]
    fn too_many_knots_and_empty() {
        let knots: [Knot; MAX_KNOTS + 1] =
            core::array::from_fn(|i| Knot::rest(i as f64, (i % 3) as f64));
        assert_eq!(Spline::from_knots(&knots), Err(SplineError::TooManyKnots));
        assert_eq!(Spline::from_knots(&[]), Err(SplineError::Empty));
        let mut s = Spline::from_knots(&knots[..MAX_KNOTS]).unwrap();
        assert_eq!(s.knot_count(), MAX_KNOTS);
        let before = s;
        assert_eq!(s.push(knots[MAX_KNOTS]), Err(SplineError::TooManyKnots));
        assert_eq!(s, before);
        assert_eq!(s.end_s(), (MAX_KNOTS - 1) as f64);
        // Every segment is used correctly, including the last.
        assert!(close(s.sample(14.5).pos, 0.5 * (2.0 + 0.0), 1e-12));
    }

    #[test]
    fn errors_display_sentences() {
        let cases = [
            (SplineError::NonFiniteTime, "knot time is not finite"),
            (
                SplineError::NonPositiveDuration,
                "segment duration must be > 0 s",
            ),
            (
                SplineError::NonFiniteValue,
                "velocity or acceleration is not finite",
            ),
            (SplineError::TooManyKnots, "at most 16 knots"),
            (SplineError::Empty, "at least one knot"),
        ];
        for (err, text) in cases {
            let shown = err.to_string();
            assert!(shown.contains(text), "{shown:?} lacks {text:?}");
            let as_error: &dyn core::error::Error = &err;
            assert!(as_error.source().is_none());
        }
        assert!(format!("{}", SplineError::TooManyKnots).contains(&MAX_KNOTS.to_string()));
    }

    #[test]
    fn pose_spline_moves_all_axes() {
        let start = [0.0, 0.1, -0.3, 0.0, 0.2, -0.1];
        let goal = [0.1, 0.1, -0.2, 0.5, -0.2, 0.3];
        let mut p = PoseSpline::new(1.0, start).unwrap();
        p.push_rest(2.0, goal).unwrap();
        assert_eq!(p.position(0.0), start);
        assert_eq!(p.position(2.5), goal);
        assert_eq!(p.end_s(), 2.0);
        assert_eq!(p.start_s(), 1.0);
        let mid = p.position(1.5);
        for ((m, s), g) in mid.iter().zip(start).zip(goal) {
            assert!(close(*m, 0.5 * (s + g), 1e-12));
        }
        let samples = p.sample(1.5);
        assert!(close(samples[2].vel, 0.1 * 1.875, 1e-12));
        // A failed push leaves every axis unchanged.
        let before = p;
        assert_eq!(
            p.push_rest(3.0, [0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0]),
            Err(SplineError::NonFiniteValue)
        );
        assert_eq!(p, before);
        assert_eq!(
            p.push_rest(2.0, goal),
            Err(SplineError::NonPositiveDuration)
        );
        assert_eq!(p, before);
    }

    #[test]
    fn a_pose_spline_samples_each_axis_as_the_axis_alone() {
        let mut p = PoseSpline::new(0.5, [0.0, 0.1, -0.3, 0.0, 0.2, -0.1]).unwrap();
        p.push_moving(
            0.9,
            [0.05, 0.2, -0.25, 0.3, 0.0, 0.1],
            [0.2, -0.1, 0.3, 1.0, -0.5, 0.4],
        )
        .unwrap();
        p.push_rest(1.3, [0.1, 0.1, -0.2, 0.5, -0.2, 0.3]).unwrap();
        p.push_rest(2.0, [0.0, 0.0, -0.2, 0.1, 0.1, 0.0]).unwrap();
        for t in [f64::NAN, 0.0, 0.5, 0.6, 0.9, 1.1, 1.3, 1.99, 2.0, 3.0] {
            let together = p.sample(t);
            for (axis, sample) in p.axes().iter().zip(together) {
                assert_eq!(axis.sample(t), sample, "t = {t}");
            }
        }
    }

    #[test]
    fn deterministic() {
        let knots = [
            Knot::rest(0.0, 0.0),
            Knot {
                t_s: 0.3,
                pos: 1.0,
                vel: 0.2,
                acc: -0.1,
            },
            Knot::rest(1.1, -0.4),
        ];
        let a = Spline::from_knots(&knots).unwrap();
        let b = Spline::from_knots(&knots).unwrap();
        for i in 0..120 {
            let t = f64::from(i) * 0.01;
            assert_eq!(a.sample(t).pos.to_bits(), b.sample(t).pos.to_bits());
        }
    }
}
