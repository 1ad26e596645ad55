//! The IMU model: orientation, angular velocity and specific force of the IMU frame, with
//! Gaussian noise and a latency in ticks.
//!
//! Frames: the orientation is the IMU frame in the world (z up); the angular velocity (rad/s)
//! and the linear acceleration (specific force, m/s²: +9.81 along the IMU's up axis at rest)
//! are in the IMU frame. Noise: independent Gaussian per axis and tick; orientation noise is a
//! random small rotation (rotation vector with that std per axis) applied in the world frame.
//! Latency `n`: the reading of tick `k` is the (noisy) truth of tick `k − n`; until `n` ticks
//! have passed since [`Imu::reset`], the oldest truth is repeated.

use nalgebra::{UnitQuaternion, Vector3};

use super::{SimError, SplitMix64};

/// Largest supported IMU latency, ticks.
pub const MAX_IMU_LATENCY_TICKS: u32 = 256;

/// IMU noise and latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuOptions {
    /// Std of the orientation noise per axis, rad. Default 0.
    pub orientation_noise_std_rad: f64,
    /// Std of the gyro noise per axis, rad/s. Default 0.
    pub gyro_noise_std_rad_s: f64,
    /// Std of the accelerometer noise per axis, m/s². Default 0.
    pub accel_noise_std_m_s2: f64,
    /// Latency, ticks. Default 0.
    pub latency_ticks: u32,
}

impl Default for ImuOptions {
    fn default() -> Self {
        ImuOptions {
            orientation_noise_std_rad: 0.0,
            gyro_noise_std_rad_s: 0.0,
            accel_noise_std_m_s2: 0.0,
            latency_ticks: 0,
        }
    }
}

impl ImuOptions {
    /// Checks every option.
    pub fn validate(&self) -> Result<(), SimError> {
        let check = |name: &'static str, v: f64, max: f64| {
            if v.is_finite() && (0.0..=max).contains(&v) {
                Ok(())
            } else {
                Err(SimError::BadOption {
                    name,
                    value: v,
                    expected: "a standard deviation ≥ 0 (at most 1 rad, 10 rad/s, 50 m/s²)",
                })
            }
        };
        check(
            "imu.orientation_noise_std_rad",
            self.orientation_noise_std_rad,
            1.0,
        )?;
        check("imu.gyro_noise_std_rad_s", self.gyro_noise_std_rad_s, 10.0)?;
        check("imu.accel_noise_std_m_s2", self.accel_noise_std_m_s2, 50.0)?;
        if self.latency_ticks > MAX_IMU_LATENCY_TICKS {
            return Err(SimError::BadOption {
                name: "imu.latency_ticks",
                value: f64::from(self.latency_ticks),
                expected: "0 to 256 ticks",
            });
        }
        Ok(())
    }
}

/// One IMU sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuReading {
    /// IMU frame orientation in the world.
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity in the IMU frame, rad/s.
    pub angular_velocity_rad_s: Vector3<f64>,
    /// Specific force (acceleration minus gravity) in the IMU frame, m/s².
    pub linear_acceleration_m_s2: Vector3<f64>,
}

impl ImuReading {
    /// At rest, level.
    pub fn level() -> ImuReading {
        ImuReading {
            orientation: UnitQuaternion::identity(),
            angular_velocity_rad_s: Vector3::zeros(),
            linear_acceleration_m_s2: Vector3::new(0.0, 0.0, 9.81),
        }
    }
}

/// The IMU: a noise source and a delay line.
#[derive(Debug, Clone)]
pub struct Imu {
    options: ImuOptions,
    rng: SplitMix64,
    ring: Vec<ImuReading>,
    head: usize,
}

impl Imu {
    /// An IMU with `options`, noise seeded by `seed`, reading `initial` until the first push.
    pub fn new(options: &ImuOptions, seed: u64, initial: ImuReading) -> Imu {
        let len = options.latency_ticks as usize + 1;
        let mut imu = Imu {
            options: *options,
            rng: SplitMix64::stream(seed, 0x1_u64),
            ring: vec![initial; len],
            head: 0,
        };
        imu.reset(initial);
        imu
    }

    /// Fills the delay line with `truth` (noisy), e.g. after teleporting the robot.
    pub fn reset(&mut self, truth: ImuReading) {
        for i in 0..self.ring.len() {
            let noisy = self.noisy(&truth);
            if let Some(slot) = self.ring.get_mut(i) {
                *slot = noisy;
            }
        }
        self.head = 0;
    }

    /// Records this tick's truth.
    pub fn push(&mut self, truth: ImuReading) {
        let noisy = self.noisy(&truth);
        self.head = (self.head + 1) % self.ring.len();
        if let Some(slot) = self.ring.get_mut(self.head) {
            *slot = noisy;
        }
    }

    /// The reading the robot sees now (delayed by the latency).
    pub fn reading(&self) -> ImuReading {
        // The oldest entry of the ring is `latency` pushes old.
        let oldest = (self.head + 1) % self.ring.len();
        self.ring
            .get(oldest)
            .copied()
            .unwrap_or_else(ImuReading::level)
    }

    fn gaussian3(&mut self, std: f64) -> Vector3<f64> {
        if std == 0.0 {
            return Vector3::zeros();
        }
        Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal()) * std
    }

    fn noisy(&mut self, truth: &ImuReading) -> ImuReading {
        let o = self.options;
        let d = self.gaussian3(o.orientation_noise_std_rad);
        ImuReading {
            orientation: UnitQuaternion::from_scaled_axis(d) * truth.orientation,
            angular_velocity_rad_s: truth.angular_velocity_rad_s
                + self.gaussian3(o.gyro_noise_std_rad_s),
            linear_acceleration_m_s2: truth.linear_acceleration_m_s2
                + self.gaussian3(o.accel_noise_std_m_s2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(w: f64) -> ImuReading {
        ImuReading {
            angular_velocity_rad_s: Vector3::new(w, 0.0, 0.0),
            ..ImuReading::level()
        }
    }

    #[test]
    fn latency_delays_by_ticks() {
        let opts = ImuOptions {
            latency_ticks: 3,
            ..ImuOptions::default()
        };
        let mut imu = Imu::new(&opts, 1, at(0.0));
        for k in 1..=10 {
            imu.push(at(f64::from(k)));
            let expect = (k - 3).max(0);
            assert_eq!(imu.reading().angular_velocity_rad_s.x, f64::from(expect));
        }
        let mut now = Imu::new(&ImuOptions::default(), 1, at(0.0));
        now.push(at(5.0));
        assert_eq!(now.reading().angular_velocity_rad_s.x, 5.0);
    }

    #[test]
    fn noise_is_seeded_and_has_the_asked_std() {
        let opts = ImuOptions {
            gyro_noise_std_rad_s: 0.1,
            orientation_noise_std_rad: 0.01,
            ..ImuOptions::default()
        };
        let mut a = Imu::new(&opts, 9, at(0.0));
        let mut b = Imu::new(&opts, 9, at(0.0));
        let mut s2 = 0.0;
        let n = 5000;
        for _ in 0..n {
            a.push(at(0.0));
            b.push(at(0.0));
            assert_eq!(a.reading(), b.reading());
            s2 += a.reading().angular_velocity_rad_s.y.powi(2);
            assert!(a.reading().orientation.angle() < 0.1);
        }
        let std = (s2 / f64::from(n)).sqrt();
        assert!((std - 0.1).abs() < 0.01, "{std}");
        assert!(
            ImuOptions {
                latency_ticks: 1000,
                ..opts
            }
            .validate()
            .is_err()
        );
    }
}
