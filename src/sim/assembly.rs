//! Building a robot's rapier multibody from its body plan: the integration settings, the
//! bodies with their colliders and collision filters, the multibody joints, and the binding of
//! the model's joint roles to joints and servos. [`super::world::SimWorld::new`] puts these
//! together; the world module's header says what is built and why.
//!
//! Units: SI, rapier's f32 at the boundary ([`super::convert`]). Not real-time: runs once per
//! world and allocates.

use nalgebra::Vector3;
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::{
    ColliderBuilder, GenericJointBuilder, Group, InteractionGroups, InteractionTestMode,
    JointAxesMask, JointAxis, MassProperties, MultibodyJointHandle, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle,
};

use super::body_plan::{Plan, PlannedBody, may_collide, overlap_at_zero};
use super::convert::{pose_f32, rot_f32, vec_f32};
use super::servo::Servo;
use super::{SimError, WorldOptions};
use crate::joints::{JointArray, ROLE_COUNT, Role};
use crate::model::RobotModel;

/// Standard gravity, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;
/// The ground's collision-group bit (the robot's bodies take one bit each below it).
pub(super) const GROUND_BIT: u32 = 1 << 31;

/// A rigid body of the robot.
#[derive(Debug, Clone)]
pub(super) struct Body {
    pub(super) name: String,
    pub(super) handle: RigidBodyHandle,
    pub(super) parent: Option<usize>,
}

/// The multibody joint of one role.
#[derive(Debug, Clone, Copy)]
pub(super) struct JointSlot {
    /// Link index in the multibody.
    pub(super) link: usize,
    /// Index of the joint's degree of freedom in the multibody.
    pub(super) dof: usize,
    /// Body the joint moves, and its parent body (indices into the body plan).
    pub(super) child: usize,
    pub(super) parent: usize,
    /// Joint axis in the child body's frame.
    pub(super) axis: Vector3<f64>,
}

/// One role as built: its joint, the servo driving it and the joint's limits, rad.
#[derive(Debug, Clone, Copy)]
pub(super) struct BoundJoint {
    pub(super) slot: JointSlot,
    pub(super) servo: Servo,
    pub(super) limits_rad: (f64, f64),
}

/// An empty rapier world with gravity and `opts`' integration settings.
pub(super) fn physics_world(opts: &WorldOptions) -> PhysicsWorld {
    let mut physics = PhysicsWorld::new();
    physics.gravity = Vector::new(0.0, 0.0, -GRAVITY_M_S2 as f32);
    let p = &mut physics.integration_parameters;
    p.dt = (opts.dt_s / f64::from(opts.substeps)) as f32;
    p.num_solver_iterations = opts.solver_iterations as usize;
    // rapier's contact recycling keeps a pair's contact points while its relative pose drifts
    // less than ~5 cm (a speed-up meant for resting stacks). A foot standing on the height
    // field then chattered between stale and fresh points: Darwin, standing after its
    // stand-up, kept |ω| at 0.05–0.3 rad/s until its attempts timed out (3 front and 2 back
    // timeouts in seeds 0–49 on 1 cm terrain, none with fresh contacts every step).
    p.contact_recycling = false;
    p.normalized_prediction_distance = opts.contact_prediction_m as f32;
    physics
}

/// Per body, the bodies it may collide with, one bit each (see the world module's header).
fn collision_filters(bodies: &[PlannedBody]) -> Vec<u32> {
    let n = bodies.len();
    let mut allowed = vec![0u32; n];
    for a in 0..n {
        for b in (a + 1)..n {
            if may_collide(bodies, a, b) && !overlap_at_zero(bodies, a, b) {
                if let Some(m) = allowed.get_mut(a) {
                    *m |= 1 << b;
                }
                if let Some(m) = allowed.get_mut(b) {
                    *m |= 1 << a;
                }
            }
        }
    }
    allowed
}

/// Inserts every planned body at its q = 0 pose, with its URDF mass properties (no sleeping:
/// motor targets set through a link do not wake a body) and its colliders (friction
/// `opts.friction`, no restitution, tagged with the body index).
pub(super) fn insert_bodies(
    physics: &mut PhysicsWorld,
    model: &RobotModel,
    plan: &Plan,
    opts: &WorldOptions,
) -> Result<Vec<Body>, SimError> {
    let allowed = collision_filters(&plan.bodies);
    let friction = opts.friction as f32;
    let mut bodies = Vec::with_capacity(plan.bodies.len());
    for (i, pb) in plan.bodies.iter().enumerate() {
        let inertial = &pb.inertial;
        if inertial.mass.is_nan() || inertial.mass <= 0.0 {
            return Err(SimError::urdf(
                &model.name,
                format!("body `{}` has no mass", pb.name),
            ));
        }
        let m = &inertial.inertia;
        let column = |c: usize| Vector::new(m[(0, c)] as f32, m[(1, c)] as f32, m[(2, c)] as f32);
        let inertia = rapier3d::math::Matrix::from_cols(column(0), column(1), column(2));
        let mprops = MassProperties::with_inertia_matrix(
            vec_f32(&inertial.com),
            inertial.mass as f32,
            inertia,
        );
        let rb = RigidBodyBuilder::dynamic()
            .pose(pose_f32(&pb.world_at_zero))
            .additional_mass_properties(mprops)
            .can_sleep(false)
            .build();
        let handle = physics.bodies.insert(rb);
        let groups = InteractionGroups::new(
            Group::from(1u32 << i),
            Group::from(GROUND_BIT | allowed.get(i).copied().unwrap_or(0)),
            InteractionTestMode::And,
        );
        for (shape, local) in &pb.shapes {
            let collider = ColliderBuilder::new(shape.clone())
                .position(pose_f32(local))
                .density(0.0)
                .friction(friction)
                .restitution(0.0)
                .collision_groups(groups)
                .user_data(i as u128)
                .build();
            physics
                .colliders
                .insert_with_parent(collider, handle, &mut physics.bodies);
        }
        bodies.push(Body {
            name: pb.name.clone(),
            handle,
            parent: pb.parent,
        });
    }
    Ok(bodies)
}

/// Joins every body to its parent by a revolute multibody joint (URDF axis and limits, no
/// contacts between the two), parents first as the plan is depth-first. Per body: its joint
/// (`None` for the root).
pub(super) fn insert_joints(
    physics: &mut PhysicsWorld,
    model: &RobotModel,
    plan: &Plan,
    bodies: &[Body],
) -> Result<Vec<Option<MultibodyJointHandle>>, SimError> {
    let mut handles = vec![None; plan.bodies.len()];
    for ((pb, body), slot) in plan.bodies.iter().zip(bodies).zip(handles.iter_mut()) {
        let Some(parent) = pb.parent else { continue };
        let Some(parent_body) = bodies.get(parent) else {
            return Err(SimError::urdf(
                &model.name,
                format!("body `{}`: parent missing", pb.name),
            ));
        };
        let x_to_axis = Rotation::from_rotation_arc(Vector::X, vec_f32(&pb.axis));
        let frame1 = Pose::from_parts(
            vec_f32(&pb.joint_in_parent.translation.vector),
            (rot_f32(&pb.joint_in_parent.rotation) * x_to_axis).normalize(),
        );
        let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
            .local_frame1(frame1)
            .local_frame2(Pose::from_rotation(x_to_axis))
            .contacts_enabled(false);
        if let Some((lo, hi)) = pb.limits {
            builder = builder.limits(JointAxis::AngX, [lo as f32, hi as f32]);
        }
        let joint =
            physics
                .multibody_joints
                .insert(parent_body.handle, body.handle, builder.build(), true);
        let Some(joint) = joint else {
            return Err(SimError::urdf(
                &model.name,
                format!(
                    "joint `{}` could not be added to the multibody",
                    pb.joint_name
                ),
            ));
        };
        *slot = Some(joint);
    }
    Ok(handles)
}

/// Finds each role's joint (by the model's joint names), sets its servo's armature and viscous
/// friction in the multibody and builds the servo (`opts`' strength scale, backlash and
/// saturation error).
pub(super) fn bind_roles(
    physics: &mut PhysicsWorld,
    model: &RobotModel,
    plan: &Plan,
    joints: &[Option<MultibodyJointHandle>],
    opts: &WorldOptions,
) -> Result<JointArray<BoundJoint>, SimError> {
    let bind = |r: Role, physics: &mut PhysicsWorld| {
        let name = &model.joint_names[r];
        let missing = || {
            SimError::urdf(
                &model.name,
                format!("role `{}`: joint `{name}` missing", r.key()),
            )
        };
        let Some(child) = plan.bodies.iter().position(|b| &b.joint_name == name) else {
            return Err(SimError::urdf(
                &model.name,
                format!(
                    "role `{}`: joint `{name}` is not a revolute joint of the tree",
                    r.key()
                ),
            ));
        };
        let (Some(pb), Some(Some(handle))) = (plan.bodies.get(child), joints.get(child)) else {
            return Err(missing());
        };
        let Some((mb, link)) = physics.multibody_joints.get_mut(*handle) else {
            return Err(missing());
        };
        let Some(dof) = mb.link(link).map(|l| l.assembly_id()) else {
            return Err(missing());
        };
        let servo = &model.servos[r];
        if let Some(a) = mb.armature_mut().get_mut(dof) {
            *a = servo.armature_kg_m2 as f32;
        }
        if let Some(d) = mb.damping_mut().get_mut(dof) {
            *d = servo.viscous_friction_nm_s_rad as f32;
        }
        Ok(BoundJoint {
            slot: JointSlot {
                link,
                dof,
                child,
                parent: pb.parent.unwrap_or(0),
                axis: pb.axis,
            },
            servo: Servo::new(
                servo,
                opts.servo_strength_scale,
                opts.backlash_rad,
                opts.saturation_error_rad,
            ),
            limits_rad: pb.limits.unwrap_or((f64::NEG_INFINITY, f64::INFINITY)),
        })
    };
    let bound = Role::ALL
        .into_iter()
        .map(|r| bind(r, physics))
        .collect::<Result<Vec<_>, _>>()?;
    let bound: [BoundJoint; ROLE_COUNT] = bound
        .try_into()
        .map_err(|_| SimError::urdf(&model.name, "a joint role was not bound"))?;
    Ok(JointArray(bound))
}
