//! The robot's body plan, built from its URDF before rapier sees it.
//!
//! The URDF tree is walked depth-first from its root link (the base frame, torso). Every link
//! reached through a revolute (or continuous) joint becomes a body whose frame is the URDF link
//! frame; a link reached through a fixed joint is merged into its parent's body (its mass, if
//! any, is added; its frame and colliders keep their offset). Each body keeps its joint (frame
//! in the parent body, axis, limits), its merged mass properties, its primitive colliders, its
//! pose at q = 0, its limb (the subtree hanging off the torso) and its depth in the tree: what
//! [`super::SimWorld::new`] needs to build the multibody and to choose the self-collision pairs
//! ([`may_collide`], [`overlap_at_zero`]).
//!
//! Units: m, kg, kg·m², rad; frames as in the URDF. Built once per world; not real-time.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rapier3d::parry::query::intersection_test;
use rapier3d::parry::shape::SharedShape;

use super::SimError;
use super::convert::pose_f32;
use super::world::MAX_BODIES;
use crate::model::RobotModel;

/// A URDF link: the body it belongs to and its frame in that body.
#[derive(Debug, Clone)]
pub(super) struct Frame {
    pub(super) name: String,
    pub(super) body: usize,
    pub(super) offset: Isometry3<f64>,
}

/// Mass properties in a body frame, f64.
#[derive(Debug, Clone, Copy)]
pub(super) struct Inertial {
    pub(super) mass: f64,
    pub(super) com: Vector3<f64>,
    pub(super) inertia: Matrix3<f64>,
}

impl Inertial {
    const ZERO: Inertial = Inertial {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// `self + other`, both about their own CoM in the same frame; result about the joint CoM.
    fn add(&self, other: &Inertial) -> Inertial {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Inertial::ZERO;
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |i: &Inertial| {
            let d = i.com - com;
            i.inertia + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * i.mass
        };
        Inertial {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }
}

fn iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// A primitive collision shape and its pose in the link frame.
fn shape_of(
    geometry: &urdf_rs::Geometry,
    robot: &str,
    link: &str,
) -> Result<(SharedShape, Isometry3<f64>), SimError> {
    // parry's cylinders are along y, URDF's along z.
    let z_from_y = Isometry3::rotation(Vector3::x() * core::f64::consts::FRAC_PI_2);
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let bad = || {
        SimError::urdf(
            robot,
            format!("link `{link}`: collision geometry with a non-positive size"),
        )
    };
    match geometry {
        urdf_rs::Geometry::Box { size } => {
            if !size.iter().all(|&s| positive(s)) {
                return Err(bad());
            }
            Ok((
                SharedShape::cuboid(
                    (size[0] * 0.5) as f32,
                    (size[1] * 0.5) as f32,
                    (size[2] * 0.5) as f32,
                ),
                Isometry3::identity(),
            ))
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            if !positive(*radius) || !positive(*length) {
                return Err(bad());
            }
            Ok((
                SharedShape::cylinder((length * 0.5) as f32, *radius as f32),
                z_from_y,
            ))
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            if !positive(*radius) || !positive(*length) {
                return Err(bad());
            }
            Ok((
                SharedShape::capsule_z((length * 0.5) as f32, *radius as f32),
                Isometry3::identity(),
            ))
        }
        urdf_rs::Geometry::Sphere { radius } => {
            if !positive(*radius) {
                return Err(bad());
            }
            Ok((SharedShape::ball(*radius as f32), Isometry3::identity()))
        }
        urdf_rs::Geometry::Mesh { filename, .. } => Err(SimError::urdf(
            robot,
            format!("link `{link}`: mesh collision `{filename}` (only primitives)"),
        )),
    }
}

/// The tree of bodies built from the URDF, before rapier sees it.
pub(super) struct Plan {
    /// Per body: name, parent body, joint frame in the parent body, axis, limits, URDF joint.
    pub(super) bodies: Vec<PlannedBody>,
    pub(super) frames: Vec<Frame>,
}

pub(super) struct PlannedBody {
    pub(super) name: String,
    pub(super) parent: Option<usize>,
    pub(super) joint_in_parent: Isometry3<f64>,
    pub(super) axis: Vector3<f64>,
    pub(super) limits: Option<(f64, f64)>,
    pub(super) joint_name: String,
    pub(super) inertial: Inertial,
    pub(super) shapes: Vec<(SharedShape, Isometry3<f64>)>,
    pub(super) world_at_zero: Isometry3<f64>,
    limb: usize,
    depth: usize,
}

/// A link still to visit: name, (owning body, offset in it) of its parent, joint index.
type Pending = (String, Option<(usize, Isometry3<f64>)>, Option<usize>);

pub(super) fn plan(model: &RobotModel, mass_scale: f64) -> Result<Plan, SimError> {
    let urdf = &model.urdf;
    let robot = model.name.as_str();
    let err = |what: String| SimError::urdf(robot, what);
    let link_index = |name: &str| urdf.links.iter().position(|l| l.name == name);
    let roots: Vec<&urdf_rs::Link> = urdf
        .links
        .iter()
        .filter(|l| !urdf.joints.iter().any(|j| j.child.link == l.name))
        .collect();
    let [root] = roots.as_slice() else {
        return Err(err(format!(
            "expected exactly one root link, found {}",
            roots.len()
        )));
    };

    let mut bodies: Vec<PlannedBody> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    // Depth-first, children in URDF joint order: (link, owning body, offset in that body).
    let mut stack: Vec<Pending> = vec![(root.name.clone(), None, None)];
    while let Some((link_name, owner, via_joint)) = stack.pop() {
        let Some(li) = link_index(&link_name) else {
            return Err(err(format!(
                "joint child link `{link_name}` does not exist"
            )));
        };
        let Some(link) = urdf.links.get(li) else {
            return Err(err(format!("link `{link_name}` missing")));
        };
        let (body, offset) = match (owner, via_joint.and_then(|j| urdf.joints.get(j))) {
            (Some((b, off)), Some(j)) if matches!(j.joint_type, urdf_rs::JointType::Fixed) => {
                (b, off * iso(&j.origin))
            }
            (Some((b, off)), Some(j)) => {
                let limits = match j.joint_type {
                    urdf_rs::JointType::Revolute => {
                        if j.limit.lower.partial_cmp(&j.limit.upper)
                            == Some(core::cmp::Ordering::Greater)
                            || j.limit.lower.is_nan()
                            || j.limit.upper.is_nan()
                        {
                            return Err(err(format!("joint `{}`: lower > upper", j.name)));
                        }
                        Some((j.limit.lower, j.limit.upper))
                    }
                    urdf_rs::JointType::Continuous => None,
                    _ => {
                        return Err(err(format!(
                            "joint `{}`: type {:?} is not supported (revolute, continuous, fixed)",
                            j.name, j.joint_type
                        )));
                    }
                };
                if link.inertial.mass.value <= 0.0 {
                    return Err(err(format!(
                        "link `{}` moves (joint `{}`) but has no mass",
                        link.name, j.name
                    )));
                }
                let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
                if a.norm().is_nan() || a.norm() <= 1e-9 {
                    return Err(err(format!("joint `{}`: zero axis", j.name)));
                }
                let joint_in_parent = off * iso(&j.origin);
                let Some(parent) = bodies.get(b) else {
                    return Err(err(format!("link `{}`: parent body missing", link.name)));
                };
                let world_at_zero = parent.world_at_zero * joint_in_parent;
                let depth = parent.depth + 1;
                let limb = if parent.parent.is_none() {
                    bodies.len()
                } else {
                    parent.limb
                };
                bodies.push(PlannedBody {
                    name: link.name.clone(),
                    parent: Some(b),
                    joint_in_parent,
                    axis: a.normalize(),
                    limits,
                    joint_name: j.name.clone(),
                    inertial: Inertial::ZERO,
                    shapes: Vec::new(),
                    world_at_zero,
                    limb,
                    depth,
                });
                (bodies.len() - 1, Isometry3::identity())
            }
            _ => {
                if link.inertial.mass.value <= 0.0 {
                    return Err(err(format!("root link `{}` has no mass", link.name)));
                }
                bodies.push(PlannedBody {
                    name: link.name.clone(),
                    parent: None,
                    joint_in_parent: Isometry3::identity(),
                    axis: Vector3::x(),
                    limits: None,
                    joint_name: String::new(),
                    inertial: Inertial::ZERO,
                    shapes: Vec::new(),
                    world_at_zero: Isometry3::identity(),
                    limb: 0,
                    depth: 0,
                });
                (0, Isometry3::identity())
            }
        };
        if bodies.len() > MAX_BODIES {
            return Err(err(format!(
                "more than {MAX_BODIES} moving links are not supported"
            )));
        }
        frames.push(Frame {
            name: link.name.clone(),
            body,
            offset,
        });
        let Some(pb) = bodies.get_mut(body) else {
            return Err(err(format!("link `{}`: body missing", link.name)));
        };
        // Mass, in the body frame.
        let m = link.inertial.mass.value;
        if m > 0.0 {
            let i = &link.inertial.inertia;
            let local = Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let at = offset * iso(&link.inertial.origin);
            let r = at.rotation.to_rotation_matrix();
            let own = Inertial {
                mass: m * mass_scale,
                com: at.translation.vector,
                inertia: r.matrix() * local * r.matrix().transpose() * mass_scale,
            };
            pb.inertial = pb.inertial.add(&own);
        }
        for c in &link.collision {
            let (shape, fix) = shape_of(&c.geometry, robot, &link.name)?;
            pb.shapes.push((shape, offset * iso(&c.origin) * fix));
        }
        // Children, pushed in reverse so that they pop in URDF order.
        let offset_here = offset;
        for (ji, j) in urdf.joints.iter().enumerate().rev() {
            if j.parent.link == link.name {
                stack.push((j.child.link.clone(), Some((body, offset_here)), Some(ji)));
            }
        }
    }
    if frames.len() != urdf.links.len() {
        return Err(err(format!(
            "{} of {} links are not connected to the root `{}`",
            urdf.links.len() - frames.len(),
            urdf.links.len(),
            root.name
        )));
    }
    Ok(Plan { bodies, frames })
}

/// Whether bodies `a` and `b` may collide (before the overlap check).
pub(super) fn may_collide(bodies: &[PlannedBody], a: usize, b: usize) -> bool {
    let (Some(pa), Some(pb)) = (bodies.get(a), bodies.get(b)) else {
        return false;
    };
    // Different limbs (the root is limb 0 and alone in it).
    if pa.limb == pb.limb {
        return false;
    }
    // Tree distance ≥ 4.
    let (mut x, mut y) = (a, b);
    let (mut dx, mut dy) = (pa.depth, pb.depth);
    let mut dist = 0;
    while x != y {
        if dx >= dy {
            x = bodies.get(x).and_then(|p| p.parent).unwrap_or(0);
            dx = dx.saturating_sub(1);
        } else {
            y = bodies.get(y).and_then(|p| p.parent).unwrap_or(0);
            dy = dy.saturating_sub(1);
        }
        dist += 1;
    }
    dist >= 4
}

pub(super) fn overlap_at_zero(bodies: &[PlannedBody], a: usize, b: usize) -> bool {
    let (Some(pa), Some(pb)) = (bodies.get(a), bodies.get(b)) else {
        return true;
    };
    pa.shapes.iter().any(|(sa, la)| {
        pb.shapes.iter().any(|(sb, lb)| {
            let wa = pose_f32(&(pa.world_at_zero * la));
            let wb = pose_f32(&(pb.world_at_zero * lb));
            intersection_test(&wa, sa.as_ref(), &wb, sb.as_ref())
                .map(|r| r.intersecting)
                .unwrap_or(true)
        })
    })
}
