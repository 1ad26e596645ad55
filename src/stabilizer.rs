//! Trunk stabilizer (paper III-B): PD control of the trunk's fused pitch and fused roll.
//!
//! The goal trunk orientation relative to the support (right) foot comes from the trunk spline;
//! with the foot flat on the ground it is the trunk's goal orientation in the world. It is
//! compared with the IMU's measured trunk orientation in fused angles (no gimbal lock at ±90°);
//! each PD output is added to the goal's fused pitch or roll, and the corrected trunk orientation
//! is turned back into the right sole's pose in the base frame (the trunk keeps its position
//! over the foot). Positive gains correct towards the goal: a trunk leaning further forward than
//! planned makes the feet pitch the trunk back. The D terms act on the measured fused-angle
//! rates from the gyro (derivative on measurement: the goal's own slow change is left to the P
//! terms, and a noisy orientation is never differenced). Angles in rad, rates in rad/s.
//!
//! RT contract: stateless, allocation-free, never panics; a non-finite orientation gives a zero
//! correction, a non-finite angular velocity no D terms.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use crate::motion::Stabilizer as Gains;
use crate::orientation::FusedAngles;
use crate::pd::{Pd, PdGains, PdOutput};

/// What the stabilizer did in one tick (for status and telemetry).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilizerTerms {
    /// Whether the stabilizer acted in this tick.
    pub active: bool,
    /// Goal fused pitch of the trunk, rad.
    pub goal_pitch_rad: f64,
    /// Goal fused roll of the trunk, rad.
    pub goal_roll_rad: f64,
    /// Measured fused pitch of the trunk, rad.
    pub measured_pitch_rad: f64,
    /// Measured fused roll of the trunk, rad.
    pub measured_roll_rad: f64,
    /// Pitch PD terms (correction added to the goal pitch), rad.
    pub pitch: PdOutput,
    /// Roll PD terms, rad.
    pub roll: PdOutput,
}

/// Two PD controllers on fused pitch and roll.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stabilizer {
    pitch: Pd,
    roll: Pd,
}

impl Stabilizer {
    /// A stabilizer with the gains from `motions.toml` `[stabilizer]`.
    pub fn new(g: &Gains) -> Stabilizer {
        let limit = g.max_correction_rad;
        Stabilizer {
            pitch: Pd::new(PdGains {
                kp: g.pitch_kp,
                kd_s: g.pitch_kd_s,
                output_limit: limit,
            }),
            roll: Pd::new(PdGains {
                kp: g.roll_kp,
                kd_s: g.roll_kd_s,
                output_limit: limit,
            }),
        }
    }

    /// Corrects the right sole's goal pose (base frame) given the measured trunk orientation in
    /// the world and the trunk's angular velocity in trunk coordinates, rad/s.
    pub fn correct(
        &self,
        r_sole_goal: &Isometry3<f64>,
        trunk_in_world: &UnitQuaternion<f64>,
        trunk_angular_velocity_rad_s: &Vector3<f64>,
    ) -> (Isometry3<f64>, StabilizerTerms) {
        let trunk_in_sole = r_sole_goal.inverse();
        let goal = FusedAngles::from_quaternion(&trunk_in_sole.rotation);
        let measured = FusedAngles::from_quaternion(trunk_in_world);
        let rates = FusedAngles::rates(trunk_in_world, trunk_angular_velocity_rad_s);
        let pitch = self
            .pitch
            .update(goal.pitch_rad - measured.pitch_rad, -rates.pitch_rad_s);
        let roll = self
            .roll
            .update(goal.roll_rad - measured.roll_rad, -rates.roll_rad_s);
        let corrected = FusedAngles {
            pitch_rad: goal.pitch_rad + pitch.total,
            roll_rad: goal.roll_rad + roll.total,
            ..goal
        };
        let trunk = Isometry3::from_parts(trunk_in_sole.translation, corrected.to_quaternion());
        let terms = StabilizerTerms {
            active: true,
            goal_pitch_rad: goal.pitch_rad,
            goal_roll_rad: goal.roll_rad,
            measured_pitch_rad: measured.pitch_rad,
            measured_roll_rad: measured.roll_rad,
            pitch,
            roll,
        };
        (trunk.inverse(), terms)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;

    fn gains(kp: f64) -> Gains {
        Gains {
            pitch_kp: kp,
            pitch_kd_s: 0.0,
            roll_kp: kp,
            roll_kd_s: 0.0,
            max_correction_rad: 0.5,
        }
    }

    #[test]
    fn zero_error_leaves_the_goal_unchanged() {
        let goal = Isometry3::from_parts(
            Translation3::new(0.0, -0.05, -0.4),
            UnitQuaternion::identity(),
        );
        let s = Stabilizer::new(&gains(0.5));
        let (out, terms) = s.correct(&goal, &UnitQuaternion::identity(), &Vector3::zeros());
        assert!((out.translation.vector - goal.translation.vector).norm() < 1e-12);
        assert!(out.rotation.angle_to(&goal.rotation) < 1e-12);
        assert!(terms.pitch.total.abs() < 1e-12);
    }

    #[test]
    fn leaning_forward_pitches_the_trunk_goal_back() {
        let goal = Isometry3::from_parts(
            Translation3::new(0.0, -0.05, -0.4),
            UnitQuaternion::identity(),
        );
        let s = Stabilizer::new(&gains(0.5));
        let leaning = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.2);
        let (out, terms) = s.correct(&goal, &leaning, &Vector3::zeros());
        assert!((terms.pitch.total + 0.1).abs() < 1e-12, "{terms:?}");
        let trunk = FusedAngles::from_quaternion(&out.inverse().rotation);
        assert!((trunk.pitch_rad + 0.1).abs() < 1e-9);
        assert!(
            (out.inverse().translation.vector - goal.inverse().translation.vector).norm() < 1e-12
        );
    }

    #[test]
    fn correction_is_limited() {
        let goal = Isometry3::identity();
        let s = Stabilizer::new(&gains(100.0));
        let leaning = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.3);
        let (_, terms) = s.correct(&goal, &leaning, &Vector3::zeros());
        assert!((terms.roll.total.abs() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_d_terms_damp_the_gyro_measured_fused_rates() {
        let goal = Isometry3::identity();
        let s = Stabilizer::new(&Gains {
            pitch_kd_s: 0.1,
            roll_kd_s: 0.05,
            ..gains(0.0)
        });
        // Upright, pitching forward at 2 rad/s and rolling right (positive fused roll) at
        // 1 rad/s: the corrections pitch and roll the trunk goal against both.
        let (_, terms) = s.correct(
            &goal,
            &UnitQuaternion::identity(),
            &Vector3::new(1.0, 2.0, 0.0),
        );
        assert!((terms.pitch.d + 0.2).abs() < 1e-12, "{terms:?}");
        assert!((terms.roll.d + 0.05).abs() < 1e-12, "{terms:?}");
        // A bad gyro sample drops the D terms; the P terms (0 here) stay.
        let (_, terms) = s.correct(
            &goal,
            &UnitQuaternion::identity(),
            &Vector3::new(f64::NAN, 0.0, 0.0),
        );
        assert_eq!((terms.pitch.d, terms.roll.d), (0.0, 0.0));
    }
}
