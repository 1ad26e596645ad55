//! The bundled robot models are faithful to the published kinematics: every joint's position and
//! axis at q = 0 within 1 mm and 0.5° of the facts in `tests/fixtures/<robot>_joints.csv`, limits
//! as published, and forward kinematics of the named frames consistent with the URDF.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use nalgebra::Vector3;
use upright::joints::{Limb, Role};
use upright::kinematics::Screw;

struct Fact {
    role: Role,
    urdf: String,
    pos: Vector3<f64>,
    axis: Vector3<f64>,
    lower: f64,
    upper: f64,
}

fn facts(robot: &str) -> Vec<Fact> {
    let path = format!(
        "{}/tests/fixtures/{robot}_joints.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |i: usize| c[i].trim().parse::<f64>().unwrap();
            Fact {
                role: Role::from_key(c[0]).unwrap(),
                urdf: c[1].to_string(),
                pos: Vector3::new(f(2), f(3), f(4)),
                axis: Vector3::new(f(5), f(6), f(7)),
                lower: f(8),
                upper: f(9),
            }
        })
        .collect()
}

fn screw(model: &upright::model::RobotModel, role: Role) -> Screw {
    let k = &model.kinematics;
    for (limb, screws) in [
        (Limb::LeftLeg, &k.left_leg.chain().screws[..]),
        (Limb::RightLeg, &k.right_leg.chain().screws[..]),
        (Limb::LeftArm, &k.left_arm.chain().screws[..]),
        (Limb::RightArm, &k.right_arm.chain().screws[..]),
        (Limb::Head, &k.head.screws[..]),
    ] {
        if let Some(i) = limb.roles().iter().position(|r| *r == role) {
            return screws[i];
        }
    }
    unreachable!()
}

#[test]
fn joints_match_the_published_kinematics() {
    for robot in common::ROBOTS {
        let (model, _) = common::load(robot);
        let facts = facts(robot);
        assert_eq!(facts.len(), 20, "{robot}");
        for f in facts {
            let s = screw(&model, f.role);
            assert_eq!(model.joint_names[f.role], f.urdf, "{robot} {:?}", f.role);
            // The axis line must pass within 1 mm of the published joint position.
            let offset = f.pos - s.point;
            let dist = (offset - s.axis * s.axis.dot(&offset)).norm();
            let along = s.axis.dot(&offset).abs();
            assert!(
                dist < 1e-3 && along < 1e-3,
                "{robot} {:?}: {:.2} mm off",
                f.role,
                dist.max(along) * 1e3
            );
            let angle = s.axis.angle(&f.axis.normalize());
            assert!(
                angle.to_degrees() < 0.5,
                "{robot} {:?}: axis {:.2}° off",
                f.role,
                angle.to_degrees()
            );
            let published = model.limits[f.role];
            assert!(
                (published.lower_rad - f.lower).abs() < 1e-3
                    && (published.upper_rad - f.upper).abs() < 1e-3,
                "{robot} {:?} limits",
                f.role
            );
        }
    }
}

/// The engine and the IK plan within mirror-image ranges: each left/right pair gets the range
/// both sides have, never more than published. Wolfgang's and Sigmaban's published ranges
/// already mirror; Darwin's do not (its right shoulder roll stops at −0.68 rad, the mirror image
/// of the left one's range at −0.77 rad).
#[test]
fn the_engine_plans_within_mirror_image_joint_ranges() {
    let pairs = [
        (Limb::LeftLeg, Limb::RightLeg),
        (Limb::LeftArm, Limb::RightArm),
    ];
    for robot in common::ROBOTS {
        let (model, _) = common::load(robot);
        for role in Role::ALL {
            let (motion, published) = (model.motion_limits[role], model.limits[role]);
            assert!(
                motion.lower_rad >= published.lower_rad
                    && motion.upper_rad <= published.upper_rad
                    && motion.lower_rad < motion.upper_rad,
                "{robot} {role:?}: {motion:?} not within {published:?}"
            );
            let s = screw(&model, role);
            assert_eq!(
                (s.lower_rad, s.upper_rad),
                (motion.lower_rad, motion.upper_rad),
                "{robot} {role:?}: the IK's range"
            );
        }
        for (left, right) in pairs {
            for (&l, &r) in left.roles().iter().zip(right.roles()) {
                let (ml, mr) = (model.motion_limits[l], model.motion_limits[r]);
                let same = (ml.lower_rad, ml.upper_rad) == (mr.lower_rad, mr.upper_rad);
                let opposite = (ml.lower_rad, ml.upper_rad) == (-mr.upper_rad, -mr.lower_rad);
                assert!(same || opposite, "{robot}: {l:?} {ml:?} and {r:?} {mr:?}");
            }
        }
        if robot != "darwin" {
            assert_eq!(model.motion_limits, model.limits, "{robot}");
        }
    }
    let (darwin, _) = common::load("darwin");
    assert_eq!(darwin.limits[Role::LShoulderRoll].upper_rad, 0.77);
    assert_eq!(darwin.motion_limits[Role::LShoulderRoll].upper_rad, 0.68);
    assert_eq!(darwin.motion_limits[Role::RShoulderRoll].lower_rad, -0.68);
}

#[test]
fn standing_pose_puts_flat_feet_below_the_trunk() {
    for robot in common::ROBOTS {
        let (model, motions) = common::load(robot);
        let engine = upright::engine::Engine::new(&model, motions.params());
        let q = engine.stance_joints();
        let f = model.kinematics.frames(&q);
        let p = motions.params();
        // The stance keyframe: each sole at (−trunk_x_final, ±d/2, −trunk_height) in the base
        // frame, pitched by −trunk_pitch (a trunk leaning forward over flat feet).
        let flat = nalgebra::UnitQuaternion::from_euler_angles(0.0, -p.stance.trunk_pitch_rad, 0.0);
        for sole in [f.left_sole, f.right_sole] {
            assert!(
                (sole.translation.z + p.stance.trunk_height_m).abs() < 1e-6,
                "{robot}"
            );
            assert!(
                (sole.translation.x + p.stance.trunk_x_final_m).abs() < 1e-6,
                "{robot}: sole at x = {}",
                sole.translation.x
            );
            assert!(
                sole.rotation.angle_to(&flat) < 1e-6,
                "{robot}: sole not flat under the trunk's pitch"
            );
        }
        let d = (f.left_sole.translation.vector - f.right_sole.translation.vector).norm();
        assert!(
            (d - p.stance.foot_distance_m).abs() < 1e-6,
            "{robot}: feet {d} apart"
        );
        assert!(f.head.translation.z > 0.0, "{robot}: head below the base");
    }
}

#[test]
fn masses_are_those_of_the_real_robots() {
    for (robot, kg) in [("wolfgang", 7.117), ("darwin", 2.925), ("sigmaban", 5.240)] {
        let (model, _) = common::load(robot);
        assert!(
            (model.mass_kg() - kg).abs() < 0.01,
            "{robot}: {} kg",
            model.mass_kg()
        );
    }
}
