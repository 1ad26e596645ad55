//! A PD controller for the stabilizer's fused pitch and fused roll loops (paper section III-B).
//!
//! `output = clamp(kp·e + kd_s·de/dt, −output_limit, +output_limit)`, where `e` is the error
//! (goal − measured) and `de/dt` a backward difference between consecutive updates.
//!
//! # Units
//! The error is in whatever unit the loop uses (rad for fused angles); `kp` is unitless (output
//! unit per error unit), `kd_s` is in seconds (output unit per error unit per second), `dt_s` in
//! seconds, and `output_limit` in the output unit (rad in the stabilizer).
//!
//! # RT contract
//! `Copy` state, no allocation, no panics, no blocking, deterministic.
//!
//! # Failure behaviour
//! The output is always finite and within ±`output_limit`:
//! * the derivative term is 0 on the first update after [`Pd::new`] or [`Pd::reset`] (no
//!   derivative kick), and whenever `dt_s` is not finite or ≤ 0 (the error is still remembered,
//!   so the next good step differentiates from it);
//! * a non-finite error gives an all-zero [`PdOutput`] and leaves the state unchanged;
//! * bad gains never produce NaN: if a term or the sum is not finite the output is all zero, and
//!   a negative or NaN `output_limit` acts as 0 (the output is always 0).

/// Gains and output limit of a [`Pd`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// Proportional gain (output unit per error unit).
    pub kp: f64,
    /// Derivative gain, s (output unit per error unit per second).
    pub kd_s: f64,
    /// The output is clamped to ±`output_limit` (output unit, rad for the stabilizer); ≥ 0.
    pub output_limit: f64,
}

/// One update's result: both terms (before clamping) and the clamped total.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PdOutput {
    /// Proportional term `kp·e`.
    pub p: f64,
    /// Derivative term `kd_s·de/dt` (0 when no derivative could be formed).
    pub d: f64,
    /// `p + d`, clamped to ±`output_limit`.
    pub total: f64,
}

/// A PD controller with no-kick start. See the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd {
    /// Gains in use.
    gains: PdGains,
    /// Error of the previous accepted update, `None` right after `new`/`reset`.
    last_error: Option<f64>,
}

impl Pd {
    /// A controller with `gains` and no history.
    pub fn new(gains: PdGains) -> Pd {
        Pd {
            gains,
            last_error: None,
        }
    }

    /// Forgets the previous error: the next update has no derivative term.
    pub fn reset(&mut self) {
        self.last_error = None;
    }

    /// The gains in use.
    pub fn gains(&self) -> PdGains {
        self.gains
    }

    /// Replaces the gains, keeping the error history.
    pub fn set_gains(&mut self, gains: PdGains) {
        self.gains = gains;
    }

    /// Feeds the error `error` measured `dt_s` seconds after the previous update and returns the
    /// control output.
    pub fn update(&mut self, error: f64, dt_s: f64) -> PdOutput {
        if !error.is_finite() {
            return PdOutput::default();
        }
        let p = self.gains.kp * error;
        let d = match self.last_error {
            Some(previous) if dt_s.is_finite() && dt_s > 0.0 => {
                self.gains.kd_s * ((error - previous) / dt_s)
            }
            _ => 0.0,
        };
        self.last_error = Some(error);
        let sum = p + d;
        if !(p.is_finite() && d.is_finite() && sum.is_finite()) {
            return PdOutput::default();
        }
        // NaN or negative limits act as 0.
        let limit = if self.gains.output_limit >= 0.0 {
            self.gains.output_limit
        } else {
            0.0
        };
        let total = if sum > limit {
            limit
        } else if sum < -limit {
            -limit
        } else {
            sum
        };
        PdOutput { p, d, total }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const GAINS: PdGains = PdGains {
        kp: 2.0,
        kd_s: 0.5,
        output_limit: 1.0,
    };

    #[test]
    fn first_update_has_no_derivative_kick() {
        let mut pd = Pd::new(GAINS);
        let out = pd.update(0.3, 0.002);
        assert_eq!(
            out,
            PdOutput {
                p: 0.6,
                d: 0.0,
                total: 0.6
            }
        );
    }

    #[test]
    fn derivative_is_backward_difference() {
        let mut pd = Pd::new(GAINS);
        pd.update(0.1, 0.01);
        let out = pd.update(0.2, 0.01);
        assert!((out.p - 0.4).abs() < 1e-15);
        assert!((out.d - 0.5 * 10.0).abs() < 1e-12);
        assert_eq!(out.total, 1.0); // clamped
        let out = pd.update(0.2, 0.01);
        assert_eq!(out.d, 0.0);
        assert!((out.total - 0.4).abs() < 1e-15);
    }

    #[test]
    fn reset_removes_history() {
        let mut pd = Pd::new(GAINS);
        pd.update(0.1, 0.01);
        pd.reset();
        assert_eq!(pd, Pd::new(GAINS));
        assert_eq!(pd.update(-0.2, 0.01).d, 0.0);
    }

    #[test]
    fn bad_dt_gives_no_derivative() {
        for dt in [0.0, -0.01, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut pd = Pd::new(GAINS);
            pd.update(0.1, 0.01);
            let out = pd.update(0.3, dt);
            assert_eq!(out.d, 0.0, "dt {dt}");
            assert!((out.total - 0.6).abs() < 1e-15);
            // The error was remembered: the next good step differentiates from 0.3.
            let out = pd.update(0.3, 0.01);
            assert_eq!(out.d, 0.0);
        }
    }

    #[test]
    fn non_finite_error_gives_zero_and_keeps_state() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut pd = Pd::new(GAINS);
            pd.update(0.1, 0.01);
            let before = pd;
            assert_eq!(pd.update(bad, 0.01), PdOutput::default());
            assert_eq!(pd, before);
            let out = pd.update(0.1, 0.01);
            assert_eq!(out.d, 0.0);
        }
        let mut fresh = Pd::new(GAINS);
        assert_eq!(fresh.update(f64::NAN, 0.01), PdOutput::default());
        assert_eq!(fresh, Pd::new(GAINS));
    }

    #[test]
    fn clamps_symmetrically() {
        let mut pd = Pd::new(GAINS);
        assert_eq!(pd.update(5.0, 0.01).total, 1.0);
        pd.reset();
        assert_eq!(pd.update(-5.0, 0.01).total, -1.0);
    }

    #[test]
    fn bad_gains_never_give_nan() {
        for gains in [
            PdGains {
                kp: f64::NAN,
                ..GAINS
            },
            PdGains {
                kd_s: f64::INFINITY,
                ..GAINS
            },
            PdGains {
                output_limit: f64::NAN,
                ..GAINS
            },
            PdGains {
                output_limit: -1.0,
                ..GAINS
            },
            PdGains {
                kp: f64::MAX,
                kd_s: f64::MAX,
                output_limit: f64::INFINITY,
            },
        ] {
            let mut pd = Pd::new(gains);
            for (e, dt) in [(0.5, 0.01), (1.0, 1e-300), (-1.0, 0.01)] {
                let out = pd.update(e, dt);
                assert!(out.p.is_finite() && out.d.is_finite() && out.total.is_finite());
                assert!(
                    out.total.abs() <= gains.output_limit.max(0.0) || gains.output_limit.is_nan()
                );
            }
        }
        let mut pd = Pd::new(PdGains {
            output_limit: f64::NAN,
            ..GAINS
        });
        assert_eq!(pd.update(0.3, 0.01).total, 0.0);
    }

    #[test]
    fn gains_accessors() {
        let mut pd = Pd::new(GAINS);
        assert_eq!(pd.gains(), GAINS);
        let g = PdGains { kp: 1.0, ..GAINS };
        pd.set_gains(g);
        assert_eq!(pd.gains(), g);
    }

    proptest! {
        #[test]
        fn output_is_always_finite_and_bounded(
            kp in -100.0..100.0f64,
            kd in -10.0..10.0f64,
            limit in 0.0..2.0f64,
            steps in proptest::collection::vec(
                (proptest::num::f64::ANY, proptest::num::f64::ANY), 1..50),
        ) {
            let mut pd = Pd::new(PdGains { kp, kd_s: kd, output_limit: limit });
            for (e, dt) in steps {
                let out = pd.update(e, dt);
                prop_assert!(out.total.is_finite() && out.total.abs() <= limit);
                prop_assert!(out.p.is_finite() && out.d.is_finite());
            }
        }
    }
}
