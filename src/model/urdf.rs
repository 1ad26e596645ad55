//! URDF validation and extraction of the limb chains in product-of-exponentials form.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use super::JointLimits;
use super::file::Description;
use crate::joints::{JointArray, Limb, Role};
use crate::kinematics::{ArmIk, Chain, Kinematics, LegIk, Screw};
use crate::problems::{Problem, Problems, Reader};

pub(super) struct Parsed {
    pub robot: Robot,
    /// As published in the URDF.
    pub limits: JointArray<JointLimits>,
    /// Narrowed to the mirror-common ranges ([`super::mirror`]); the kinematics use these.
    pub motion_limits: JointArray<JointLimits>,
    pub kinematics: Kinematics,
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

fn is_movable(j: &Joint) -> bool {
    matches!(j.joint_type, JointType::Revolute | JointType::Continuous)
}

/// Parses the URDF at `path`, validates it against the description and builds the kinematics.
pub(super) fn build(path: &Path, d: &Description) -> Result<Parsed, Problems> {
    let toml_path = path
        .parent()
        .map(|p| p.join("robot.toml"))
        .unwrap_or_default();
    let mut urdf_rd = Reader::new(path);
    let mut toml_rd = Reader::new(&toml_path);
    let text = std::fs::read_to_string(path).map_err(|e| {
        Problems(vec![Problem {
            file: toml_path.clone(),
            key: "robot.urdf".into(),
            value: path.display().to_string(),
            message: format!("cannot read the URDF: {e}"),
        }])
    })?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| {
        Problems(vec![Problem {
            file: path.to_path_buf(),
            key: "(xml)".into(),
            value: String::new(),
            message: format!("not a valid URDF: {e}"),
        }])
    })?;
    check_links(&mut urdf_rd, &robot);
    check_joints(&mut urdf_rd, &robot, d);
    let tree = Tree::new(&robot);
    let limits = joint_limits(&mut toml_rd, &robot, d);
    let published = limits
        .as_ref()
        .and_then(|l| kinematics(&mut toml_rd, &tree, d, l));
    // The zero-pose axes tell which joints mirror which; where the published ranges are not
    // mirror images, the chains are rebuilt with the common ranges.
    let motion = limits.zip(published).map(|(limits, published)| {
        let common = super::mirror::common_limits(&published, &limits);
        let kinematics = if common == limits {
            Some(published)
        } else {
            kinematics(&mut toml_rd, &tree, d, &common)
        };
        (limits, common, kinematics)
    });
    let mut problems = urdf_rd.take();
    problems.extend(toml_rd.take());
    match motion {
        Some((limits, motion_limits, Some(kinematics))) if problems.is_empty() => Ok(Parsed {
            robot,
            limits,
            motion_limits,
            kinematics,
        }),
        _ => Err(Problems(problems)),
    }
}

fn check_links(rd: &mut Reader, robot: &Robot) {
    let movable_children: Vec<&str> = robot
        .joints
        .iter()
        .filter(|j| is_movable(j))
        .map(|j| j.child.link.as_str())
        .collect();
    for link in &robot.links {
        let mass = link.inertial.mass.value;
        let needs_mass =
            !link.collision.is_empty() || movable_children.contains(&link.name.as_str());
        let key = format!("link {} inertial mass", link.name);
        if !mass.is_finite() || mass < 0.0 || (needs_mass && mass <= 0.0) {
            rd.report(
                &key,
                mass,
                "mass must be > 0 kg for a link that moves or collides",
            );
            continue;
        }
        if mass > 0.0 {
            let i = &link.inertial.inertia;
            let m = Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let ok = m.iter().all(|v| v.is_finite())
                && m.symmetric_eigenvalues().iter().all(|&e| e > 0.0)
                && i.ixx + i.iyy >= i.izz
                && i.iyy + i.izz >= i.ixx
                && i.ixx + i.izz >= i.iyy;
            if !ok {
                rd.report(
                    &format!("link {} inertial inertia", link.name),
                    format!(
                        "[{} {} {} {} {} {}]",
                        i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz
                    ),
                    "inertia must be positive definite and satisfy the triangle inequality",
                );
            }
        }
    }
}

fn check_joints(rd: &mut Reader, robot: &Robot, d: &Description) {
    for j in &robot.joints {
        let key = format!("joint {}", j.name);
        match j.joint_type {
            JointType::Fixed => continue,
            JointType::Revolute | JointType::Continuous => {}
            ref other => {
                rd.report(
                    &key,
                    format!("{other:?}"),
                    "only revolute and fixed joints are supported",
                );
                continue;
            }
        }
        if !d.joint_names.0.contains(&j.name) {
            rd.report(
                &key,
                "",
                "movable joint is not mapped to any role in robot.toml [joints]",
            );
        }
        let a = j.axis.xyz;
        if !(a.iter().all(|v| v.is_finite()) && Vector3::new(a[0], a[1], a[2]).norm() > 1e-9) {
            rd.report(
                &format!("{key} axis"),
                format!("{:?}", a.0),
                "axis must be a finite non-zero vector",
            );
        }
        let l = &j.limit;
        if !(l.lower.is_finite() && l.upper.is_finite()) {
            rd.report(
                &format!("{key} limit"),
                format!("[{}, {}]", l.lower, l.upper),
                "limits must be finite",
            );
        } else if l.lower >= l.upper {
            rd.report(
                &format!("{key} limit"),
                format!("lower {} upper {}", l.lower, l.upper),
                "inverted or empty limits: lower must be below upper",
            );
        }
        if !(l.effort > 0.0 && l.effort.is_finite()) {
            rd.report(
                &format!("{key} limit effort"),
                l.effort,
                "effort must be > 0 N·m",
            );
        }
        if !(l.velocity > 0.0 && l.velocity.is_finite()) {
            rd.report(
                &format!("{key} limit velocity"),
                l.velocity,
                "velocity must be > 0 rad/s",
            );
        }
    }
}

fn joint_limits(
    rd: &mut Reader,
    robot: &Robot,
    d: &Description,
) -> Option<JointArray<JointLimits>> {
    let mut out = JointArray::splat(JointLimits {
        lower_rad: 0.0,
        upper_rad: 0.0,
        effort_nm: 0.0,
        velocity_rad_s: 0.0,
    });
    let mut ok = true;
    for role in Role::ALL {
        let name = &d.joint_names[role];
        match robot.joints.iter().find(|j| &j.name == name) {
            Some(j)
                if is_movable(j)
                    && j.limit.lower.partial_cmp(&j.limit.upper)
                        != Some(std::cmp::Ordering::Less) =>
            {
                ok = false
            }
            Some(j) if is_movable(j) => {
                out[role] = JointLimits {
                    lower_rad: j.limit.lower,
                    upper_rad: j.limit.upper,
                    effort_nm: j.limit.effort,
                    velocity_rad_s: j.limit.velocity,
                };
            }
            Some(_) => {
                rd.report(
                    &format!("joints.{}.urdf", role.key()),
                    name,
                    "URDF joint is not revolute",
                );
                ok = false;
            }
            None => {
                rd.report(
                    &format!("joints.{}.urdf", role.key()),
                    name,
                    "no joint of that name in the URDF",
                );
                ok = false;
            }
        }
    }
    ok.then_some(out)
}

/// The URDF's link tree with every link's pose at q = 0.
struct Tree<'a> {
    parent_joint: HashMap<&'a str, &'a Joint>,
}

impl<'a> Tree<'a> {
    fn new(robot: &'a Robot) -> Tree<'a> {
        Tree {
            parent_joint: robot
                .joints
                .iter()
                .map(|j| (j.child.link.as_str(), j))
                .collect(),
        }
    }

    /// Joints from the root down to `link`, or `None` if `link` is not in the tree (or loops).
    fn path(&self, link: &str) -> Option<Vec<&'a Joint>> {
        let mut out = Vec::new();
        let mut cur = link;
        while let Some(j) = self.parent_joint.get(cur) {
            out.push(*j);
            cur = j.parent.link.as_str();
            if out.len() > self.parent_joint.len() {
                return None;
            }
        }
        out.reverse();
        Some(out)
    }
}

/// Screws and home pose of the chain root → `frame`, checked against `limb`'s roles.
fn chain<const N: usize>(
    rd: &mut Reader,
    tree: &Tree,
    d: &Description,
    limits: &JointArray<JointLimits>,
    limb: Limb,
    frame_key: &str,
    frame: &str,
) -> Option<Chain<N>> {
    let key = format!("frames.{frame_key}");
    let Some(path) = tree.path(frame) else {
        rd.report(
            &key,
            frame,
            "no such link in the URDF (or the link tree has a loop)",
        );
        return None;
    };
    if path.is_empty()
        && !tree.parent_joint.is_empty()
        && tree.parent_joint.values().all(|j| j.parent.link != frame)
    {
        rd.report(&key, frame, "no such link in the URDF");
        return None;
    }
    let movable: Vec<&str> = path
        .iter()
        .filter(|j| is_movable(j))
        .map(|j| j.name.as_str())
        .collect();
    let expected: Vec<&str> = limb
        .roles()
        .iter()
        .map(|r| d.joint_names[*r].as_str())
        .collect();
    if movable != expected {
        rd.report(
            &key,
            frame,
            format!(
                "the chain from the root to this frame moves through joints {movable:?}, but the {} roles map to {expected:?} (in this order)",
                limb.name()
            ),
        );
        return None;
    }
    let mut world = Isometry3::identity();
    let mut screws = Vec::with_capacity(N);
    for j in &path {
        world *= pose(&j.origin);
        if is_movable(j) {
            let a = j.axis.xyz;
            let axis = world.rotation * Vector3::new(a[0], a[1], a[2]).normalize();
            let role = limb.roles().iter().find(|r| d.joint_names[**r] == j.name)?;
            screws.push(Screw {
                axis,
                point: world.translation.vector,
                lower_rad: limits[*role].lower_rad,
                upper_rad: limits[*role].upper_rad,
            });
        }
    }
    Some(Chain {
        screws: screws.try_into().ok()?,
        home: world,
    })
}

fn fixed_frame(
    rd: &mut Reader,
    tree: &Tree,
    frame_key: &str,
    frame: &str,
) -> Option<Isometry3<f64>> {
    let key = format!("frames.{frame_key}");
    let Some(path) = tree.path(frame) else {
        rd.report(&key, frame, "no such link in the URDF");
        return None;
    };
    if path.iter().any(|j| is_movable(j)) {
        rd.report(
            &key,
            frame,
            "the IMU frame must be fixed to the torso (no movable joint above it)",
        );
        return None;
    }
    Some(
        path.iter()
            .fold(Isometry3::identity(), |w, j| w * pose(&j.origin)),
    )
}

/// A small deterministic sequence in [0, 1) for the load-time self-test.
fn unit_sequence(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Round trips through the middle of the joint ranges: the kinematics must handle this chain.
fn self_test<const N: usize>(
    chain: &Chain<N>,
    solve: impl Fn(&Isometry3<f64>) -> crate::kinematics::IkSolution<N>,
    check_orientation: bool,
) -> Result<(), String> {
    let mut seed = 0x5eed_u64;
    for _ in 0..24 {
        let mut q = [0.0; N];
        for (v, s) in q.iter_mut().zip(&chain.screws) {
            let span = s.upper_rad - s.lower_rad;
            *v = s.lower_rad + span * (0.2 + 0.6 * unit_sequence(&mut seed));
        }
        let target = chain.forward(&q);
        let sol = solve(&target);
        let got = chain.forward(&sol.q_rad);
        let dp = (got.translation.vector - target.translation.vector).norm();
        let dr = (got.rotation * target.rotation.inverse()).angle();
        if dp > 1e-6 || (check_orientation && dr > 1e-6) {
            return Err(format!(
                "inverse kinematics does not converge for this chain (q = {q:.3?}: error {:.3} mm, {:.4}°)",
                dp * 1e3,
                dr.to_degrees()
            ));
        }
    }
    Ok(())
}

fn kinematics(
    rd: &mut Reader,
    tree: &Tree,
    d: &Description,
    limits: &JointArray<JointLimits>,
) -> Option<Kinematics> {
    let f = &d.frames;
    let ll = chain::<6>(rd, tree, d, limits, Limb::LeftLeg, "l_sole", &f.l_sole);
    let rl = chain::<6>(rd, tree, d, limits, Limb::RightLeg, "r_sole", &f.r_sole);
    let la = chain::<3>(rd, tree, d, limits, Limb::LeftArm, "l_hand", &f.l_hand);
    let ra = chain::<3>(rd, tree, d, limits, Limb::RightArm, "r_hand", &f.r_hand);
    let head = chain::<2>(rd, tree, d, limits, Limb::Head, "head", &f.head);
    let imu = fixed_frame(rd, tree, "imu", &f.imu);
    let mut legs = [None, None];
    for ((slot, c), (limb, key)) in legs
        .iter_mut()
        .zip([ll, rl])
        .zip([(Limb::LeftLeg, "l_sole"), (Limb::RightLeg, "r_sole")])
    {
        let Some(c) = c else { continue };
        match LegIk::new(c) {
            Ok(ik) => match self_test(&c, |t| ik.solve(t), true) {
                Ok(()) => *slot = Some(ik),
                Err(e) => rd.report(&format!("frames.{key}"), limb.name(), e),
            },
            Err(e) => rd.report(
                &format!("frames.{key}"),
                limb.name(),
                format!("leg chain the IK cannot handle: {e}"),
            ),
        }
    }
    let mut arms = [None, None];
    for ((slot, c), (limb, key)) in arms
        .iter_mut()
        .zip([la, ra])
        .zip([(Limb::LeftArm, "l_hand"), (Limb::RightArm, "r_hand")])
    {
        let Some(c) = c else { continue };
        let ik = ArmIk::new(c);
        match self_test(&c, |t| ik.solve(t), false) {
            Ok(()) => *slot = Some(ik),
            Err(e) => rd.report(&format!("frames.{key}"), limb.name(), e),
        }
    }
    let [left_leg, right_leg] = legs;
    let [left_arm, right_arm] = arms;
    Some(Kinematics {
        left_leg: left_leg?,
        right_leg: right_leg?,
        left_arm: left_arm?,
        right_arm: right_arm?,
        head: head?,
        imu_in_base: imu?,
    })
}
