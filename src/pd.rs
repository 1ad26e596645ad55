//! A PD controller for the stabilizer's fused pitch and fused roll loops (paper section III-B).
//!
//! `output = clamp(kp·e + kd_s·ė, −output_limit, +output_limit)`, where `e` is the error
//! (goal − measured) and `ė` its rate. The caller supplies the rate from a rate sensor (the
//! stabilizer: the gyro) instead of a difference of consecutive errors: a backward difference of
//! an orientation sampled at 500 Hz multiplies its noise by 1/dt (0.01 rad of noise becomes
//! 5 rad/s), which made the D term unusable on a noisy IMU.
//!
//! # Units
//! The error is in whatever unit the loop uses (rad for fused angles), its rate in that unit per
//! second; `kp` is unitless (output unit per error unit), `kd_s` is in seconds (output unit per
//! error unit per second), and `output_limit` in the output unit (rad in the stabilizer).
//!
//! # RT contract
//! Stateless (`Copy` gains only), no allocation, no panics, no blocking, deterministic.
//!
//! # Failure behaviour
//! The output is always finite and within ±`output_limit`:
//! * a non-finite error gives an all-zero [`PdOutput`];
//! * a non-finite rate gives no derivative term (the P term still acts);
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
    /// Derivative term `kd_s·ė` (0 when the rate is not finite).
    pub d: f64,
    /// `p + d`, clamped to ±`output_limit`.
    pub total: f64,
}

/// A PD controller on a measured error rate. See the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd {
    /// Gains in use.
    gains: PdGains,
}

impl Pd {
    /// A controller with `gains`.
    pub fn new(gains: PdGains) -> Pd {
        Pd { gains }
    }

    /// The control output for the error `error` changing at `error_rate` per second.
    pub fn update(&self, error: f64, error_rate: f64) -> PdOutput {
        if !error.is_finite() {
            return PdOutput::default();
        }
        let p = self.gains.kp * error;
        let d = if error_rate.is_finite() {
            self.gains.kd_s * error_rate
        } else {
            0.0
        };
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
    fn both_terms_add_and_the_sum_is_clamped() {
        let pd = Pd::new(GAINS);
        let out = pd.update(0.1, -0.4);
        assert!((out.p - 0.2).abs() < 1e-15);
        assert!((out.d + 0.2).abs() < 1e-15);
        assert!(out.total.abs() < 1e-15);
        let out = pd.update(0.2, 2.0);
        assert!((out.p - 0.4).abs() < 1e-15 && (out.d - 1.0).abs() < 1e-15);
        assert_eq!(out.total, 1.0);
        assert_eq!(pd.update(-5.0, 0.0).total, -1.0);
    }

    #[test]
    fn a_bad_rate_drops_only_the_derivative_term() {
        let pd = Pd::new(GAINS);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let out = pd.update(0.3, bad);
            assert_eq!(out.d, 0.0, "rate {bad}");
            assert!((out.total - 0.6).abs() < 1e-15);
        }
    }

    #[test]
    fn a_bad_error_gives_zero() {
        let pd = Pd::new(GAINS);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(pd.update(bad, 0.1), PdOutput::default());
        }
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
            let pd = Pd::new(gains);
            for (e, rate) in [(0.5, 0.1), (1.0, 1e300), (-1.0, -3.0)] {
                let out = pd.update(e, rate);
                assert!(out.p.is_finite() && out.d.is_finite() && out.total.is_finite());
                assert!(
                    out.total.abs() <= gains.output_limit.max(0.0) || gains.output_limit.is_nan()
                );
            }
        }
        let pd = Pd::new(PdGains {
            output_limit: f64::NAN,
            ..GAINS
        });
        assert_eq!(pd.update(0.3, 0.1).total, 0.0);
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
            let pd = Pd::new(PdGains { kp, kd_s: kd, output_limit: limit });
            for (e, rate) in steps {
                let out = pd.update(e, rate);
                prop_assert!(out.total.is_finite() && out.total.abs() <= limit);
                prop_assert!(out.p.is_finite() && out.d.is_finite());
            }
        }
    }
}
