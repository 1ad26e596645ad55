//! The servo model: position PD limited by the motor's torque–speed line.
//!
//! Per joint and physics step, from the measured angle `q` and speed `ω` (before the step):
//!
//! 1. Backlash: the position error `e = q_goal − q` loses a dead band of half the total
//!    backlash on each side: `e' = sign(e)·max(|e| − b/2, 0)` (the gear play, as a dead zone).
//! 2. PD: `τ = s·(kp·e' − kd·ω)`, `s` = the command's stiffness in `[0, 1]` (0 = torque off).
//!    Defaults ([`ServoGains::default_for`]): `kp = τ_stall / 0.1 rad` (0.1 rad of error gives
//!    the stall torque, about what a Dynamixel does at its default P gain) and
//!    `kd = τ_stall / ω_no_load`, the back-EMF damping of a voltage-driven DC motor
//!    (MX-64: kp 73 N·m/rad, kd 0.89 N·m·s/rad).
//! 3. Torque–speed limit: a torque that drives the joint in the direction it already moves is
//!    limited by the motor line `τ_max(ω) = τ_stall·(1 − |ω|/ω_no_load)`, clamped ≥ 0, so the
//!    servo can never drive faster than its no-load speed; a torque that brakes (or acts at
//!    rest) is limited by `τ_stall` (the current limit). `τ_stall` includes the world's servo
//!    strength scale.
//!
//! The motor torque is applied explicitly (as equal and opposite torques on the joint's two
//! bodies, which is exactly a generalized force on that joint). Friction is not part of this
//! torque and acts with the torque off too: armature (reflected rotor inertia) and viscous
//! friction go to rapier's multibody as per-DoF armature and implicit damping; Coulomb friction
//! is added explicitly as `−τ_c·tanh(ω / 0.05 rad/s)` ([`Servo::friction_nm`]).
//! Explicit PD is stable here because every joint's inertia is at least its armature:
//! `kd·dt/armature` and `kp·dt²/armature` stay below 0.2 for all bundled servos at 2 ms.

use crate::engine::Stiffness;
use crate::joints::{JointArray, Role};
use crate::model::ServoModel;

/// Speed over which Coulomb friction ramps up to its full value, rad/s.
pub const COULOMB_SMOOTHING_RAD_S: f64 = 0.05;

/// Default position error at which the PD torque reaches the stall torque, rad.
pub const SATURATION_ERROR_RAD: f64 = 0.1;

/// What one servo is told to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoCommand {
    /// Goal angle, rad (URDF convention).
    pub position_rad: f64,
    /// Gain scale in `[0, 1]`: 1 = full position control, 0 = torque off (limp). Values outside
    /// are clamped, NaN counts as 0.
    pub stiffness: f64,
}

impl ServoCommand {
    /// Torque off.
    pub const LIMP: ServoCommand = ServoCommand {
        position_rad: 0.0,
        stiffness: 0.0,
    };

    /// Full-stiffness position control to `position_rad`.
    pub const fn hold(position_rad: f64) -> ServoCommand {
        ServoCommand {
            position_rad,
            stiffness: 1.0,
        }
    }

    /// Full-stiffness commands for every joint.
    pub fn hold_all(goals_rad: &JointArray<f64>) -> JointArray<ServoCommand> {
        let mut out = JointArray::splat(ServoCommand::LIMP);
        for r in Role::ALL {
            out[r] = ServoCommand::hold(goals_rad[r]);
        }
        out
    }

    /// The commands for an engine output (goals with the engine's stiffness).
    pub fn from_engine(
        goals_rad: &JointArray<f64>,
        stiffness: Stiffness,
    ) -> JointArray<ServoCommand> {
        let s = match stiffness {
            Stiffness::Off => 0.0,
            Stiffness::Full => 1.0,
        };
        let mut out = JointArray::splat(ServoCommand::LIMP);
        for r in Role::ALL {
            out[r] = ServoCommand {
                position_rad: goals_rad[r],
                stiffness: s,
            };
        }
        out
    }
}

/// PD gains of one servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Position gain, N·m/rad.
    pub kp_nm_per_rad: f64,
    /// Velocity gain, N·m·s/rad.
    pub kd_nm_s_per_rad: f64,
}

impl ServoGains {
    /// The default gains for `model`: kp = τ_stall / `saturation_error_rad`, kd = τ_stall / ω₀.
    pub fn default_for(model: &ServoModel, saturation_error_rad: f64) -> ServoGains {
        ServoGains {
            kp_nm_per_rad: model.stall_torque_nm / saturation_error_rad,
            kd_nm_s_per_rad: model.stall_torque_nm / model.no_load_speed_rad_s,
        }
    }
}

/// One joint's servo (model, gains, strength and backlash).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// The servo type's physical data.
    pub model: ServoModel,
    /// PD gains at full stiffness.
    pub gains: ServoGains,
    /// Stall torque after the strength scale, N·m.
    pub stall_torque_nm: f64,
    /// Total backlash, rad.
    pub backlash_rad: f64,
}

impl Servo {
    /// A servo of type `model` with default gains, stall torque scaled by `strength_scale`.
    pub fn new(
        model: &ServoModel,
        strength_scale: f64,
        backlash_rad: f64,
        saturation_error_rad: f64,
    ) -> Servo {
        Servo {
            model: *model,
            gains: ServoGains::default_for(model, saturation_error_rad),
            stall_torque_nm: model.stall_torque_nm * strength_scale,
            backlash_rad,
        }
    }

    /// The largest torque the motor can give at `speed_rad_s` in the direction of motion, N·m.
    pub fn driving_limit_nm(&self, speed_rad_s: f64) -> f64 {
        (self.stall_torque_nm * (1.0 - speed_rad_s.abs() / self.model.no_load_speed_rad_s)).max(0.0)
    }

    /// The torque range `(lowest, highest)` available at `speed_rad_s`, N·m.
    pub fn torque_bounds(&self, speed_rad_s: f64) -> (f64, f64) {
        let drive = self.driving_limit_nm(speed_rad_s);
        let brake = self.stall_torque_nm;
        if speed_rad_s > 0.0 {
            (-brake, drive)
        } else if speed_rad_s < 0.0 {
            (-drive, brake)
        } else {
            (-brake, brake)
        }
    }

    /// Coulomb friction torque at `speed_rad_s`, N·m: `−τ_c·tanh(ω / ω_s)`, smoothed over
    /// [`COULOMB_SMOOTHING_RAD_S`] so that it can be applied explicitly.
    pub fn friction_nm(&self, speed_rad_s: f64) -> f64 {
        if !speed_rad_s.is_finite() {
            return 0.0;
        }
        -self.model.coulomb_friction_nm * (speed_rad_s / COULOMB_SMOOTHING_RAD_S).tanh()
    }

    /// The motor torque for `cmd` at angle `q_rad` and speed `speed_rad_s`, N·m (finite).
    pub fn torque(&self, cmd: &ServoCommand, q_rad: f64, speed_rad_s: f64) -> f64 {
        let s = if cmd.stiffness.is_nan() {
            0.0
        } else {
            cmd.stiffness.clamp(0.0, 1.0)
        };
        if s == 0.0 || !cmd.position_rad.is_finite() || !q_rad.is_finite() {
            return 0.0;
        }
        let speed = if speed_rad_s.is_finite() {
            speed_rad_s
        } else {
            0.0
        };
        let e = cmd.position_rad - q_rad;
        let half_play = 0.5 * self.backlash_rad;
        let e = e.signum() * (e.abs() - half_play).max(0.0);
        let tau = s * (self.gains.kp_nm_per_rad * e - self.gains.kd_nm_s_per_rad * speed);
        let (lo, hi) = self.torque_bounds(speed);
        tau.clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::SplitMix64;

    fn mx64() -> ServoModel {
        ServoModel {
            stall_torque_nm: 7.3,
            no_load_speed_rad_s: 8.17,
            gear_ratio: 200.0,
            armature_kg_m2: 0.012,
            coulomb_friction_nm: 0.09,
            viscous_friction_nm_s_rad: 0.0117,
        }
    }

    #[test]
    fn torque_never_exceeds_the_torque_speed_line() {
        let servo = Servo::new(&mx64(), 1.0, 0.0, SATURATION_ERROR_RAD);
        let mut rng = SplitMix64::new(3);
        for _ in 0..100_000 {
            let q = (rng.uniform() - 0.5) * 6.0;
            let goal = (rng.uniform() - 0.5) * 6.0;
            let w = (rng.uniform() - 0.5) * 30.0;
            let cmd = ServoCommand {
                position_rad: goal,
                stiffness: rng.uniform() * 1.2,
            };
            let tau = servo.torque(&cmd, q, w);
            assert!(tau.abs() <= 7.3 + 1e-12);
            if tau * w > 0.0 {
                assert!(
                    tau.abs() <= mx64().torque_limit_nm(w) + 1e-12,
                    "{tau} at {w}"
                );
            }
        }
        // Beyond the no-load speed the motor cannot push further.
        assert_eq!(servo.torque(&ServoCommand::hold(10.0), 0.0, 9.0), 0.0);
        // But it can brake.
        assert!(servo.torque(&ServoCommand::hold(-10.0), 0.0, 9.0) <= -7.0);
    }

    #[test]
    fn limp_backlash_and_gains() {
        let servo = Servo::new(&mx64(), 1.0, 0.02, SATURATION_ERROR_RAD);
        assert_eq!(servo.torque(&ServoCommand::LIMP, 1.0, 0.0), 0.0);
        let nan = ServoCommand {
            position_rad: 1.0,
            stiffness: f64::NAN,
        };
        assert_eq!(servo.torque(&nan, 0.0, 0.0), 0.0);
        // Inside the dead band: no torque.
        assert_eq!(servo.torque(&ServoCommand::hold(0.009), 0.0, 0.0), 0.0);
        // 0.1 rad beyond the dead band: stall torque.
        let t = servo.torque(&ServoCommand::hold(0.11), 0.0, 0.0);
        assert!((t - 7.3).abs() < 1e-9, "{t}");
        // Strength scale.
        let weak = Servo::new(&mx64(), 0.5, 0.0, SATURATION_ERROR_RAD);
        assert!((weak.torque(&ServoCommand::hold(1.0), 0.0, 0.0) - 3.65).abs() < 1e-12);
        // Half stiffness halves the PD torque.
        let half = ServoCommand {
            position_rad: 0.05,
            stiffness: 0.5,
        };
        let t = weak.torque(&half, 0.0, 0.0);
        assert!((t - 0.5 * 73.0 * 0.05).abs() < 1e-9, "{t}");
    }
}
