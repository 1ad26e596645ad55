//! Simulator speed: simulated seconds per wall second on one core, per robot.
//!
//! Each sample runs 0.5 s of simulated time (250 control ticks of 2 ms) of a robot lying on its
//! belly and starting the front stand-up, so contacts and joint motion are realistic. Divide
//! 0.5 s by the reported time for the real-time factor.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use upright::model::RobotModel;
use upright::motion::MotionConfig;
use upright::sim::{ServoCommand, SimWorld, WorldOptions};

const TICKS: usize = 250;

fn sim_speed(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    for robot in ["wolfgang", "darwin", "sigmaban"] {
        let model = RobotModel::bundled(robot).unwrap();
        let params = MotionConfig::load(&model.dir.join("motions.toml"))
            .unwrap()
            .params();
        let stance = upright::engine::Engine::new(&model, params).stance_joints();
        let lying = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.6 * params.stance.trunk_height_m),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), core::f64::consts::FRAC_PI_2),
        );
        let hold = ServoCommand::hold_all(&stance);
        let settled = || {
            let mut world = SimWorld::new(&model, &WorldOptions::default()).unwrap();
            world.set_pose(lying, &stance);
            for _ in 0..500 {
                world.step(&hold);
            }
            world
        };
        // Arms swing forward while the robot lies: the first part of the front motion.
        let mut reach = stance;
        for (role, delta) in [
            (upright::joints::Role::LShoulderPitch, 1.0),
            (upright::joints::Role::RShoulderPitch, -1.0),
        ] {
            reach[role] = model.limits[role].clamp(stance[role] + delta);
        }
        let moving = ServoCommand::hold_all(&reach);
        group.bench_function(format!("half_second_{robot}"), |b| {
            b.iter_batched_ref(
                settled,
                |w| {
                    for _ in 0..TICKS {
                        w.step(black_box(&moving));
                    }
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, sim_speed);
criterion_main!(benches);
