//! [`SimWorld`]: the rapier world of one robot on the ground.
//!
//! Building (the parts in `assembly`): the bodies come from the URDF's body plan
//! (`body_plan`: one body per link reached through a revolute joint, fixed-joint children merged
//! into their parent). They form one reduced-coordinate multibody, the torso its free-floating
//! root. Each revolute joint becomes a multibody joint with the URDF limits and with contacts
//! between its two bodies disabled; the servo of its role drives it ([`super::servo`]), rapier adds
//! the servo's armature to the mass matrix and its viscous friction as implicit joint damping;
//! Coulomb friction is a smoothed explicit torque (rapier's per-DoF dry-friction constraints cost
//! one 26×26 LU solve each per step), and a joint's limit constraint, which costs the same, is
//! armed only in the steps that begin with the joint beyond its range (the only steps in which it
//! acts). The URDF `<dynamics>` values are not used. "Touching" means the contact solver applied a
//! positive normal impulse in that step. The ground is [`super::ground`]'s.
//!
//! Self-collisions: two bodies collide when they belong to different limbs (the subtrees
//! hanging off the torso; the torso counts as its own), are at least four joints apart in the
//! tree (so never jointed neighbours, nor the torso against the thigh or forearm), and their
//! colliders do not already overlap at q = 0. That keeps forearm–thigh, arm–arm, leg–leg,
//! hand–head and torso–shank contacts and drops the ones inside a limb and the torso–thigh one,
//! which crude boxes would make jam in a deep squat (Wolfgang's torso box stopped its hip at
//! −95° of the −158° the real hip flexes). Filtering uses one collision-group bit per body (at
//! most [`MAX_BODIES`]).

use nalgebra::{Isometry3, Vector3};
use rapier3d::math::Vector;
use rapier3d::prelude::{
    ColliderHandle, Group, InteractionGroups, InteractionTestMode, JointAxesMask, JointAxis,
    MultibodyIndex, PhysicsWorld,
};

pub use super::assembly::GRAVITY_M_S2;
use super::assembly::{
    Body, GROUND_BIT, JointSlot, bind_roles, insert_bodies, insert_joints, physics_world,
};
use super::body_plan::{Frame, plan};
use super::convert::{pose_f32, pose_f64, vec_f32, vec_f64};
use super::ground::insert_ground;
use super::imu::{Imu, ImuReading};
use super::servo::{Servo, ServoCommand};
use super::{SimError, WorldOptions};
use crate::joints::{JointArray, Role};
use crate::model::RobotModel;

/// Largest number of bodies (one collision-group bit each, one bit for the ground).
pub const MAX_BODIES: usize = 31;

const GROUND_TAG: u128 = u128::MAX;

/// The named frames of `robot.toml`'s `[frames]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum FrameName {
    /// Left sole.
    LSole = 0,
    /// Right sole.
    RSole,
    /// Left hand.
    LHand,
    /// Right hand.
    RHand,
    /// Top of the head.
    HeadTop,
    /// IMU.
    Imu,
}

impl FrameName {
    /// All frames, in index order.
    pub const ALL: [FrameName; 6] = [
        FrameName::LSole,
        FrameName::RSole,
        FrameName::LHand,
        FrameName::RHand,
        FrameName::HeadTop,
        FrameName::Imu,
    ];

    /// The key in `robot.toml`'s `[frames]`.
    pub const fn key(self) -> &'static str {
        match self {
            FrameName::LSole => "l_sole",
            FrameName::RSole => "r_sole",
            FrameName::LHand => "l_hand",
            FrameName::RHand => "r_hand",
            FrameName::HeadTop => "head",
            FrameName::Imu => "imu",
        }
    }
}

/// Who touched what during the last [`SimWorld::step`] (any of its sub-steps).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Contacts {
    /// Bodies touching the ground, one bit per body index ([`SimWorld::body_name`]).
    pub ground_mask: u32,
    /// Whether any body other than the two sole bodies touches the ground.
    pub non_sole_ground: bool,
    /// Whether at least one sole body touches the ground.
    pub sole_ground: bool,
    /// Whether two bodies that may collide (non-adjacent, different limbs) touched.
    pub self_collision: bool,
    /// Number of touching robot–robot collider pairs (largest over the sub-steps).
    pub self_collision_pairs: u32,
    /// Bodies in a self-collision, one bit per body index.
    pub self_collision_mask: u32,
}

impl Contacts {
    /// Whether body `index` touches the ground.
    pub fn touches_ground(&self, index: usize) -> bool {
        index < 32 && self.ground_mask & (1 << index) != 0
    }

    /// Whether the robot touches the ground with its soles only (and at least one of them).
    pub fn soles_only(&self) -> bool {
        self.sole_ground && !self.non_sole_ground
    }
}

/// The rapier world of one robot: build with [`SimWorld::new`], place with
/// [`SimWorld::set_pose`], advance with [`SimWorld::step`].
pub struct SimWorld {
    robot: String,
    options: WorldOptions,
    physics: PhysicsWorld,
    multibody: MultibodyIndex,
    bodies: Vec<Body>,
    frames: Vec<Frame>,
    named: [usize; 6],
    sole_mask: u32,
    joints: JointArray<JointSlot>,
    servos: JointArray<Servo>,
    limits: JointArray<(f64, f64)>,
    queue: Vec<JointArray<ServoCommand>>,
    queue_head: usize,
    torques: JointArray<f64>,
    contacts: Contacts,
    imu: Imu,
    imu_truth: ImuReading,
    imu_velocity: Vector3<f64>,
    push_force: Vector3<f64>,
    steps: u64,
}

impl core::fmt::Debug for SimWorld {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SimWorld")
            .field("robot", &self.robot)
            .field("options", &self.options)
            .field("bodies", &self.bodies.len())
            .field("time_s", &self.time_s())
            .finish_non_exhaustive()
    }
}

/// Link names of `robot.toml`'s `[frames]`, in [`FrameName`] order.
fn frame_links(model: &RobotModel) -> [String; 6] {
    let f = &model.frames;
    [&f.l_sole, &f.r_sole, &f.l_hand, &f.r_hand, &f.head, &f.imu].map(String::clone)
}

impl SimWorld {
    /// Builds the world of `model` with `opts`, the robot standing at q = 0 with its base
    /// frame at the world origin (call [`SimWorld::set_pose`] next).
    pub fn new(model: &RobotModel, opts: &WorldOptions) -> Result<SimWorld, SimError> {
        opts.validate()?;
        let names = frame_links(model);
        let plan = plan(model, opts.mass_scale)?;
        let mut physics = physics_world(opts);
        let bodies = insert_bodies(&mut physics, model, &plan, opts)?;
        let joint_handles = insert_joints(&mut physics, model, &plan, &bodies)?;
        let Some(root) = bodies.first() else {
            return Err(SimError::urdf(&model.name, "no bodies"));
        };
        let Some(multibody) = physics
            .multibody_joints
            .rigid_body_link(root.handle)
            .map(|l| l.multibody)
        else {
            return Err(SimError::urdf(&model.name, "the robot has no joints"));
        };
        let bound = bind_roles(&mut physics, model, &plan, &joint_handles, opts)?;

        // Named frames and the sole bodies.
        let mut named = [0usize; 6];
        for (slot, link) in named.iter_mut().zip(names.iter()) {
            let Some(fi) = plan.frames.iter().position(|f| &f.name == link) else {
                return Err(SimError::Frames {
                    path: model.dir.join("robot.toml"),
                    what: format!("link `{link}` is not in the URDF"),
                });
            };
            *slot = fi;
        }
        let body_of = |f: FrameName| {
            named
                .get(f as usize)
                .and_then(|&i| plan.frames.get(i))
                .map_or(0, |fr| fr.body)
        };
        let sole_mask = (1u32 << body_of(FrameName::LSole)) | (1u32 << body_of(FrameName::RSole));

        let ground_groups = InteractionGroups::new(
            Group::from(GROUND_BIT),
            Group::from(!GROUND_BIT),
            InteractionTestMode::And,
        );
        insert_ground(&mut physics.colliders, opts, ground_groups, GROUND_TAG);

        let latency = opts.command_latency_ticks as usize + 1;
        let imu = Imu::new(&opts.imu, opts.seed, ImuReading::level());
        let mut world = SimWorld {
            robot: model.name.clone(),
            options: *opts,
            physics,
            multibody,
            bodies,
            frames: plan.frames,
            named,
            sole_mask,
            joints: JointArray(bound.0.map(|b| b.slot)),
            servos: JointArray(bound.0.map(|b| b.servo)),
            limits: JointArray(bound.0.map(|b| b.limits_rad)),
            queue: vec![JointArray::splat(ServoCommand::LIMP); latency],
            queue_head: 0,
            torques: JointArray::splat(0.0),
            contacts: Contacts::default(),
            imu,
            imu_truth: ImuReading::level(),
            imu_velocity: Vector3::zeros(),
            push_force: Vector3::zeros(),
            steps: 0,
        };
        world.set_pose(Isometry3::identity(), &JointArray::splat(0.0));
        Ok(world)
    }

    /// Puts the robot into a pose: base frame `base` in the world and joint angles `q` (clamped
    /// into the joint limits), every velocity zero. Servo commands still queued (latency) become
    /// "hold `q`"; the IMU delay line is refilled with the new pose. Time keeps running.
    pub fn set_pose(&mut self, base: Isometry3<f64>, q: &JointArray<f64>) {
        let mut target = *q;
        for r in Role::ALL {
            let (lo, hi) = self.limits[r];
            let v = if q[r].is_finite() { q[r] } else { 0.0 };
            target[r] = v.clamp(lo, hi);
        }
        let current = self.joint_positions();
        let root = self.bodies.first().map(|b| b.handle);
        let p = &mut self.physics;
        if let Some(mb) = p.multibody_joints.get_multibody_mut(self.multibody) {
            let mut disp = vec![0.0f32; mb.ndofs()];
            for r in Role::ALL {
                let j = &self.joints[r];
                if let Some(d) = disp.get_mut(j.dof) {
                    *d = (target[r] - current[r]) as f32;
                }
            }
            mb.apply_displacements(&disp);
            mb.generalized_velocity_mut().fill(0.0);
            if let Some(rb) = root.and_then(|h| p.bodies.get_mut(h)) {
                rb.set_position(pose_f32(&base), true);
            }
            mb.forward_kinematics(&p.bodies, true);
            mb.update_rigid_bodies(&mut p.bodies, true);
        }
        for b in &self.bodies {
            if let Some(rb) = p.bodies.get_mut(b.handle) {
                rb.set_linvel(Vector::ZERO, true);
                rb.set_angvel(Vector::ZERO, true);
                rb.reset_forces(true);
                rb.reset_torques(true);
            }
        }
        let hold = ServoCommand::hold_all(&self.joint_positions());
        for slot in &mut self.queue {
            *slot = hold;
        }
        self.torques = JointArray::splat(0.0);
        self.contacts = Contacts::default();
        self.imu_velocity = Vector3::zeros();
        self.push_force = Vector3::zeros();
        self.imu_truth = self.imu_now(Vector3::zeros());
        self.imu.reset(self.imu_truth);
    }

    /// Adds an impulse (N·s, world frame) to the base, spread over the next [`SimWorld::step`].
    pub fn push_base(&mut self, impulse_n_s: Vector3<f64>) {
        self.push_force += impulse_n_s / self.options.dt_s;
    }

    /// Advances one control tick (`dt_s`): the servos follow `commands` (after the command
    /// latency), the physics runs its sub-steps, the IMU samples.
    pub fn step(&mut self, commands: &JointArray<ServoCommand>) {
        // Latency queue: write the newest, read the oldest.
        let len = self.queue.len();
        self.queue_head = (self.queue_head + 1) % len;
        if let Some(slot) = self.queue.get_mut(self.queue_head) {
            *slot = *commands;
        }
        let active = self
            .queue
            .get((self.queue_head + 1) % len)
            .copied()
            .unwrap_or(*commands);

        let mut contacts = Contacts::default();
        for _ in 0..self.options.substeps {
            self.apply_servos(&active);
            self.arm_joint_limits();
            self.physics.step();
            self.scan_contacts(&mut contacts);
        }
        self.contacts = contacts;
        self.push_force = Vector3::zeros();
        self.steps += 1;

        let truth = self.imu_now(self.imu_velocity);
        self.imu_velocity = self.imu_point_velocity();
        self.imu_truth = truth;
        self.imu.push(truth);
    }

    fn apply_servos(&mut self, commands: &JointArray<ServoCommand>) {
        let q = self.joint_positions();
        let w = self.joint_velocities();
        for r in Role::ALL {
            self.torques[r] = self.servos[r].torque(&commands[r], q[r], w[r]);
        }
        let p = &mut self.physics;
        for (i, b) in self.bodies.iter().enumerate() {
            if let Some(rb) = p.bodies.get_mut(b.handle) {
                rb.reset_torques(false);
                rb.reset_forces(false);
                if i == 0 && self.push_force != Vector3::zeros() {
                    rb.add_force(vec_f32(&self.push_force), false);
                }
            }
        }
        for r in Role::ALL {
            let j = &self.joints[r];
            let tau = self.torques[r] + self.servos[r].friction_nm(w[r]);
            let (Some(child), Some(parent)) = (self.bodies.get(j.child), self.bodies.get(j.parent))
            else {
                continue;
            };
            let Some(rot) = p.bodies.get(child.handle).map(|rb| rb.position().rotation) else {
                continue;
            };
            let torque = rot * vec_f32(&(j.axis * tau));
            if let Some(rb) = p.bodies.get_mut(child.handle) {
                rb.add_torque(torque, false);
            }
            if let Some(rb) = p.bodies.get_mut(parent.handle) {
                rb.add_torque(-torque, false);
            }
        }
    }

    /// Gives a joint its limit constraint only while it is beyond its range. rapier builds one
    /// for every limited joint in every step, each with a 26×26 LU solve, but one whose joint
    /// lies within its range has zero impulse bounds and does nothing; the same test on the
    /// same coordinates, made here just before the step, leaves the results bit-identical.
    fn arm_joint_limits(&mut self) {
        let Some(mb) = self
            .physics
            .multibody_joints
            .get_multibody_mut(self.multibody)
        else {
            return;
        };
        for r in Role::ALL {
            if let Some(link) = mb.link_mut(self.joints[r].link) {
                let angle_rad = link.joint.coords()[JointAxis::AngX as usize];
                let data = &mut link.joint.data;
                let range = data.limits[JointAxis::AngX as usize];
                let beyond = angle_rad < range.min || range.max < angle_rad;
                data.limit_axes.set(JointAxesMask::ANG_X, beyond);
            }
        }
    }

    fn scan_contacts(&self, acc: &mut Contacts) {
        let p = &self.physics;
        let mut pairs = 0u32;
        for pair in p.narrow_phase.contact_pairs() {
            if !pair.has_any_active_contact() {
                continue;
            }
            // Touching = the solver pushed: robust against recycled (stale) contact points.
            let touching = pair
                .solver_manifolds()
                .iter()
                .any(|m| m.points.iter().any(|c| c.data.impulse > 0.0));
            if !touching {
                continue;
            }
            let (Some(c1), Some(c2)) = (
                p.colliders.get(pair.collider1),
                p.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let (a, b) = (c1.user_data, c2.user_data);
            match (a == GROUND_TAG, b == GROUND_TAG) {
                (true, true) => {}
                (true, false) | (false, true) => {
                    let body = if a == GROUND_TAG { b } else { a };
                    if body < 32 {
                        acc.ground_mask |= 1 << body;
                    }
                }
                (false, false) => {
                    pairs += 1;
                    if a < 32 && b < 32 {
                        acc.self_collision_mask |= (1 << a) | (1 << b);
                    }
                }
            }
        }
        acc.self_collision_pairs = acc.self_collision_pairs.max(pairs);
        acc.self_collision |= pairs > 0;
        acc.sole_ground = acc.ground_mask & self.sole_mask != 0;
        acc.non_sole_ground = acc.ground_mask & !self.sole_mask != 0;
    }

    /// World position and velocity helpers for the IMU.
    fn imu_point_velocity(&self) -> Vector3<f64> {
        let Some((body, offset)) = self.frame_body(FrameName::Imu) else {
            return Vector3::zeros();
        };
        let Some(rb) = self
            .bodies
            .get(body)
            .and_then(|b| self.physics.bodies.get(b.handle))
        else {
            return Vector3::zeros();
        };
        let pose = pose_f64(rb.position()) * offset;
        let com = vec_f64(rb.center_of_mass());
        let w = vec_f64(rb.angvel());
        vec_f64(rb.linvel()) + w.cross(&(pose.translation.vector - com))
    }

    fn imu_now(&self, v_prev: Vector3<f64>) -> ImuReading {
        let Some((body, offset)) = self.frame_body(FrameName::Imu) else {
            return ImuReading::level();
        };
        let Some(rb) = self
            .bodies
            .get(body)
            .and_then(|b| self.physics.bodies.get(b.handle))
        else {
            return ImuReading::level();
        };
        let pose = pose_f64(rb.position()) * offset;
        let w_world = vec_f64(rb.angvel());
        let v = self.imu_point_velocity();
        let a_world = (v - v_prev) / self.options.dt_s;
        let specific = a_world + Vector3::new(0.0, 0.0, GRAVITY_M_S2);
        let inv = pose.rotation.inverse();
        ImuReading {
            orientation: pose.rotation,
            angular_velocity_rad_s: inv * w_world,
            linear_acceleration_m_s2: inv * specific,
        }
    }

    fn frame_body(&self, f: FrameName) -> Option<(usize, Isometry3<f64>)> {
        let fi = *self.named.get(f as usize)?;
        let fr = self.frames.get(fi)?;
        Some((fr.body, fr.offset))
    }

    /// Measured joint angles, rad.
    pub fn joint_positions(&self) -> JointArray<f64> {
        let mut q = JointArray::splat(0.0);
        if let Some(mb) = self.physics.multibody_joints.get_multibody(self.multibody) {
            for r in Role::ALL {
                if let Some(l) = mb.link(self.joints[r].link) {
                    q[r] = f64::from(l.joint().coords()[3]);
                }
            }
        }
        q
    }

    /// Measured joint speeds, rad/s.
    pub fn joint_velocities(&self) -> JointArray<f64> {
        let mut w = JointArray::splat(0.0);
        if let Some(mb) = self.physics.multibody_joints.get_multibody(self.multibody) {
            let v = mb.generalized_velocity();
            for r in Role::ALL {
                if let Some(x) = v.get(self.joints[r].dof) {
                    w[r] = f64::from(*x);
                }
            }
        }
        w
    }

    /// Motor torque each servo applied in the last physics step, N·m (without friction).
    pub fn servo_torques(&self) -> JointArray<f64> {
        self.torques
    }

    /// The servo of every joint.
    pub fn servos(&self) -> &JointArray<Servo> {
        &self.servos
    }

    /// The base (root link, torso) frame in the world.
    pub fn base_pose(&self) -> Isometry3<f64> {
        self.body_pose(0).unwrap_or_else(Isometry3::identity)
    }

    /// Linear velocity of the base frame's origin and angular velocity of the base, both in the
    /// world frame (m/s, rad/s).
    pub fn base_velocity(&self) -> (Vector3<f64>, Vector3<f64>) {
        let Some(rb) = self
            .bodies
            .first()
            .and_then(|b| self.physics.bodies.get(b.handle))
        else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let origin = vec_f64(rb.position().translation);
        let com = vec_f64(rb.center_of_mass());
        let w = vec_f64(rb.angvel());
        (vec_f64(rb.linvel()) + w.cross(&(origin - com)), w)
    }

    fn body_pose(&self, body: usize) -> Option<Isometry3<f64>> {
        let b = self.bodies.get(body)?;
        self.physics
            .bodies
            .get(b.handle)
            .map(|rb| pose_f64(rb.position()))
    }

    /// The frame of URDF link `name` in the world, if the link exists.
    pub fn link_pose(&self, name: &str) -> Option<Isometry3<f64>> {
        let f = self.frames.iter().find(|f| f.name == name)?;
        Some(self.body_pose(f.body)? * f.offset)
    }

    /// A named frame (soles, hands, head top, IMU) in the world.
    pub fn frame_pose(&self, frame: FrameName) -> Isometry3<f64> {
        self.frame_body(frame)
            .and_then(|(b, off)| Some(self.body_pose(b)? * off))
            .unwrap_or_else(Isometry3::identity)
    }

    /// Contacts during the last [`SimWorld::step`].
    pub fn contacts(&self) -> Contacts {
        self.contacts
    }

    /// Names of the bodies touching the ground in the last step (allocates; for reports).
    pub fn ground_contact_names(&self) -> Vec<&str> {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(i, _)| self.contacts.touches_ground(*i))
            .map(|(_, b)| b.name.as_str())
            .collect()
    }

    /// Names of the bodies in a self-collision in the last step (allocates; for reports).
    pub fn self_collision_names(&self) -> Vec<&str> {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(i, _)| *i < 32 && self.contacts.self_collision_mask & (1 << i) != 0)
            .map(|(_, b)| b.name.as_str())
            .collect()
    }

    /// Number of rigid bodies.
    pub fn body_count(&self) -> usize {
        self.bodies.len()
    }

    /// Name (URDF link) of body `index` (0 = the base).
    pub fn body_name(&self, index: usize) -> Option<&str> {
        self.bodies.get(index).map(|b| b.name.as_str())
    }

    /// Parent body of body `index`.
    pub fn body_parent(&self, index: usize) -> Option<usize> {
        self.bodies.get(index).and_then(|b| b.parent)
    }

    /// Whether bodies `a` and `b` can collide with each other.
    pub fn can_self_collide(&self, a: usize, b: usize) -> bool {
        let groups = |i: usize| {
            self.bodies
                .get(i)
                .and_then(|b| self.physics.bodies.get(b.handle))
                .and_then(|rb| rb.colliders().first().copied())
                .and_then(|c: ColliderHandle| self.physics.colliders.get(c))
                .map(|c| c.collision_groups())
        };
        match (groups(a), groups(b)) {
            (Some(ga), Some(gb)) => a != b && ga.test(gb),
            _ => false,
        }
    }

    /// The IMU reading the robot sees now (noise and latency applied).
    pub fn imu(&self) -> ImuReading {
        self.imu.reading()
    }

    /// The true IMU values of the last step.
    pub fn imu_truth(&self) -> ImuReading {
        self.imu_truth
    }

    /// Simulated time since [`SimWorld::new`], s.
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.options.dt_s
    }

    /// The options the world was built with.
    pub fn options(&self) -> &WorldOptions {
        &self.options
    }

    /// The robot's name.
    pub fn robot(&self) -> &str {
        &self.robot
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Engine;
    use crate::motion::MotionConfig;
    use crate::orientation::FusedAngles;
    use nalgebra::{Translation3, UnitQuaternion};

    const ROBOTS: [&str; 3] = ["wolfgang", "darwin", "sigmaban"];

    struct Setup {
        model: RobotModel,
        stance: JointArray<f64>,
        trunk_height_m: f64,
    }

    fn setup(name: &str) -> Setup {
        let model = RobotModel::bundled(name).unwrap();
        let params = MotionConfig::load(&model.dir.join("motions.toml"))
            .unwrap()
            .params();
        let stance = Engine::new(&model, params).stance_joints();
        Setup {
            model,
            stance,
            trunk_height_m: params.stance.trunk_height_m,
        }
    }

    /// Base pose that puts the left sole flat at height `h` over the origin for joints `q`.
    fn standing_base(world: &mut SimWorld, q: &JointArray<f64>, h: f64) -> Isometry3<f64> {
        world.set_pose(Isometry3::identity(), q);
        let sole = world.frame_pose(FrameName::LSole);
        let r = world.frame_pose(FrameName::RSole);
        let mid = Isometry3::from_parts(
            Translation3::from((sole.translation.vector + r.translation.vector) * 0.5),
            sole.rotation,
        );
        Isometry3::translation(0.0, 0.0, h) * mid.inverse()
    }

    fn tilt_rad(pose: &Isometry3<f64>) -> f64 {
        (pose.rotation * Vector3::z())
            .dot(&Vector3::z())
            .clamp(-1.0, 1.0)
            .acos()
    }

    fn stand(name: &str, opts: &WorldOptions) -> (SimWorld, Setup) {
        let s = setup(name);
        let mut world = SimWorld::new(&s.model, opts).unwrap();
        let base = standing_base(&mut world, &s.stance, 0.05);
        world.set_pose(base, &s.stance);
        (world, s)
    }

    #[test]
    fn holds_the_standing_pose_for_two_seconds() {
        for name in ROBOTS {
            let (mut world, s) = stand(name, &WorldOptions::default());
            let cmd = ServoCommand::hold_all(&s.stance);
            let mut min_h = f64::INFINITY;
            let mut max_tilt: f64 = 0.0;
            for _ in 0..1000 {
                world.step(&cmd);
                let base = world.base_pose();
                min_h = min_h.min(base.translation.z);
                max_tilt = max_tilt.max(tilt_rad(&base));
            }
            let c = world.contacts();
            println!(
                "{name}: min trunk height {min_h:.3} m (stance {:.3}), max tilt {:.1} deg, ground: {:?}",
                s.trunk_height_m,
                max_tilt.to_degrees(),
                world.ground_contact_names()
            );
            assert!(min_h > 0.8 * s.trunk_height_m, "{name}: fell to {min_h}");
            assert!(max_tilt < 20f64.to_radians(), "{name}: tilted {max_tilt}");
            assert!(c.soles_only(), "{name}: {:?}", world.ground_contact_names());
            // The stance arm poses put the hands a few mm into the (wide) thigh boxes of
            // Wolfgang and Darwin, so arms may rest against thighs: reported, not asserted here
            // (see `self_collisions_are_detected`).
            if c.self_collision {
                println!(
                    "{name}: standing self-contact {:?}",
                    world.self_collision_names()
                );
            }
            let err = world
                .joint_positions()
                .iter()
                .map(|(r, q)| (q - s.stance[r]).abs())
                .fold(0.0, f64::max);
            assert!(err < 0.1, "{name}: joint error {err}");
            assert!((world.time_s() - 2.0).abs() < 1e-9);
        }
    }

    #[test]
    fn limp_robot_collapses() {
        for name in ROBOTS {
            let (mut world, s) = stand(name, &WorldOptions::default());
            let limp = JointArray::splat(ServoCommand::LIMP);
            for _ in 0..1000 {
                world.step(&limp);
            }
            let base = world.base_pose();
            let h = base.translation.z;
            println!(
                "{name}: limp height {h:.3}, tilt {:.0} deg",
                tilt_rad(&base).to_degrees()
            );
            assert!(
                h < 0.6 * s.trunk_height_m || tilt_rad(&base) > 45f64.to_radians(),
                "{name}: still up at {h}"
            );
            assert!(world.servo_torques().iter().all(|(_, t)| t == 0.0));
        }
    }

    #[test]
    fn servo_never_beats_its_torque_speed_line() {
        let (mut world, s) = stand("wolfgang", &WorldOptions::default());
        let mut cmd = ServoCommand::hold_all(&s.stance);
        cmd[Role::HeadPan] = ServoCommand::hold(2.0);
        cmd[Role::LElbow] = ServoCommand::hold(s.model.limits[Role::LElbow].upper_rad);
        let w0 = s.model.servos[Role::HeadPan].no_load_speed_rad_s;
        let mut max_w: f64 = 0.0;
        for _ in 0..300 {
            let w = world.joint_velocities();
            world.step(&cmd);
            let tau = world.servo_torques();
            for r in Role::ALL {
                let servo = &world.servos()[r];
                assert!(tau[r].abs() <= servo.stall_torque_nm + 1e-9);
                if tau[r] * w[r] > 0.0 {
                    let limit = servo.model.torque_limit_nm(w[r]);
                    assert!(tau[r].abs() <= limit + 1e-9, "{r:?}: {} > {limit}", tau[r]);
                }
            }
            max_w = max_w.max(world.joint_velocities()[Role::HeadPan].abs());
        }
        println!("head pan: max speed {max_w:.2} rad/s, no-load {w0}");
        assert!(max_w <= w0 * 1.01, "{max_w}");
        assert!(max_w > 0.5 * w0, "{max_w}");
        assert!((world.joint_positions()[Role::HeadPan] - 2.0).abs() < 0.05);
    }

    fn run_scenario(opts: &WorldOptions) -> Vec<u64> {
        let (mut world, s) = stand("wolfgang", opts);
        let mut trace = Vec::new();
        for k in 0..400 {
            let mut cmd = ServoCommand::hold_all(&s.stance);
            let t = f64::from(k) * 0.002;
            cmd[Role::LShoulderPitch] = ServoCommand::hold((6.0 * t).sin());
            cmd[Role::RKnee] = ServoCommand::hold(s.stance[Role::RKnee] + 0.3 * (4.0 * t).sin());
            if k == 100 {
                world.push_base(Vector3::new(1.0, 0.5, 0.0));
            }
            world.step(&cmd);
            let b = world.base_pose();
            trace.extend(world.joint_positions().0.iter().map(|q| q.to_bits()));
            trace.extend(world.joint_velocities().0.iter().map(|q| q.to_bits()));
            trace.extend(b.translation.vector.iter().map(|x| x.to_bits()));
            trace.extend(b.rotation.coords.iter().map(|x| x.to_bits()));
            let imu = world.imu();
            trace.extend(imu.orientation.coords.iter().map(|x| x.to_bits()));
            trace.extend(imu.linear_acceleration_m_s2.iter().map(|x| x.to_bits()));
            trace.push(u64::from(world.contacts().ground_mask));
        }
        trace
    }

    #[test]
    fn joints_driven_past_their_limits_stop_at_them() {
        let (mut world, s) = stand("wolfgang", &WorldOptions::default());
        let mut cmd = ServoCommand::hold_all(&s.stance);
        let pushed = [
            (Role::LElbow, s.model.limits[Role::LElbow].upper_rad, 1.0),
            (Role::RElbow, s.model.limits[Role::RElbow].lower_rad, -1.0),
            (
                Role::HeadTilt,
                s.model.limits[Role::HeadTilt].lower_rad,
                -1.0,
            ),
        ];
        for &(r, limit_rad, side) in &pushed {
            cmd[r] = ServoCommand::hold(limit_rad + side);
        }
        let mut worst_rad: JointArray<f64> = JointArray::splat(0.0);
        for _ in 0..500 {
            world.step(&cmd);
            let q = world.joint_positions();
            for &(r, limit_rad, side) in &pushed {
                worst_rad[r] = worst_rad[r].max(side * (q[r] - limit_rad));
            }
        }
        let q = world.joint_positions();
        for &(r, limit_rad, side) in &pushed {
            println!(
                "{r:?}: at {:.4} rad, limit {limit_rad:.4}, worst overshoot {:.4} rad",
                q[r], worst_rad[r]
            );
            assert!(
                worst_rad[r] < 0.02,
                "{r:?} went {} rad past its limit",
                worst_rad[r]
            );
            assert!(
                side * (q[r] - limit_rad) > -0.02,
                "{r:?} stopped short of its limit at {}",
                q[r]
            );
        }
    }

    #[test]
    fn same_options_and_seed_give_bit_identical_runs() {
        let opts = WorldOptions {
            terrain_amplitude_m: 0.01,
            seed: 42,
            imu: crate::sim::ImuOptions {
                gyro_noise_std_rad_s: 0.01,
                accel_noise_std_m_s2: 0.1,
                orientation_noise_std_rad: 0.002,
                latency_ticks: 2,
            },
            command_latency_ticks: 3,
            backlash_rad: 0.005,
            ..WorldOptions::default()
        };
        let a = run_scenario(&opts);
        let b = run_scenario(&opts);
        assert!(a == b, "two identical runs differ");
        let c = run_scenario(&WorldOptions { seed: 43, ..opts });
        assert!(a != c, "the seed changes nothing");
    }

    #[test]
    fn lying_on_the_belly_settles_front_down() {
        for name in ROBOTS {
            let s = setup(name);
            let mut world = SimWorld::new(&s.model, &WorldOptions::default()).unwrap();
            let base = Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.6 * s.trunk_height_m),
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), core::f64::consts::FRAC_PI_2),
            );
            // Knees bent further than standing, so that the feet stay off the ground.
            let mut q = s.stance;
            for knee in [Role::LKnee, Role::RKnee] {
                q[knee] += 0.8 * s.stance[knee].signum();
            }
            world.set_pose(base, &q);
            let cmd = ServoCommand::hold_all(&world.joint_positions());
            for _ in 0..1000 {
                world.step(&cmd);
            }
            let fused = FusedAngles::from_quaternion(&world.imu().orientation);
            let c = world.contacts();
            println!(
                "{name}: belly: fused pitch {:.1} deg, roll {:.1} deg, ground: {:?}",
                fused.pitch_rad.to_degrees(),
                fused.roll_rad.to_degrees(),
                world.ground_contact_names()
            );
            assert!(fused.pitch_rad > 60f64.to_radians(), "{name}");
            assert!(fused.roll_rad.abs() < 20f64.to_radians(), "{name}");
            assert!(c.non_sole_ground && !c.sole_ground, "{name}");
            let (v, w) = world.base_velocity();
            assert!(v.norm() < 0.05 && w.norm() < 0.2, "{name}: still moving");
        }
    }

    #[test]
    fn self_collision_pairs_are_the_ones_that_matter() {
        let s = setup("wolfgang");
        let world = SimWorld::new(&s.model, &WorldOptions::default()).unwrap();
        let idx = |n: &str| {
            (0..world.body_count())
                .find(|&i| world.body_name(i) == Some(n))
                .unwrap()
        };
        assert!(world.can_self_collide(idx("l_forearm"), idx("l_thigh")));
        assert!(world.can_self_collide(idx("l_foot"), idx("r_foot")));
        assert!(world.can_self_collide(idx("l_shank"), idx("torso")));
        assert!(!world.can_self_collide(idx("l_thigh"), idx("torso")));
        assert!(!world.can_self_collide(idx("l_thigh"), idx("l_shank")));
        assert!(!world.can_self_collide(idx("torso"), idx("l_pelvis")));
        assert!(!world.can_self_collide(idx("l_thigh"), idx("l_foot")));
        assert_eq!(world.body_count(), 21);
        assert_eq!(world.body_parent(0), None);
    }

    #[test]
    fn self_collisions_are_detected() {
        let s = setup("wolfgang");
        let mut world = SimWorld::new(&s.model, &WorldOptions::default()).unwrap();
        // Standing: nothing touches (the forearms hang just outside the thighs).
        let q = s.stance;
        let base = standing_base(&mut world, &q, 0.01);
        world.set_pose(base, &q);
        let mut cmd = ServoCommand::hold_all(&q);
        for _ in 0..500 {
            world.step(&cmd);
            assert!(
                !world.contacts().self_collision,
                "{:?}",
                world.self_collision_names()
            );
        }
        assert!(world.contacts().soles_only());
        // Swing the left arm inwards against the thigh.
        cmd[Role::LShoulderRoll] =
            ServoCommand::hold(s.model.limits[Role::LShoulderRoll].upper_rad);
        let mut seen = 0u32;
        for _ in 0..500 {
            world.step(&cmd);
            let c = world.contacts();
            if c.self_collision {
                seen |= c.self_collision_mask;
                assert!(c.self_collision_pairs > 0);
            }
        }
        let idx = |n: &str| {
            (0..world.body_count())
                .find(|&i| world.body_name(i) == Some(n))
                .unwrap()
        };
        let arm = (1 << idx("l_forearm")) | (1 << idx("l_upper_arm"));
        assert!(seen & arm != 0, "no arm self-collision: {seen:b}");
        assert!(
            seen & (1 << idx("l_thigh")) != 0,
            "not against the thigh: {seen:b}"
        );
    }

    #[test]
    fn frames_and_imu_at_rest() {
        let (mut world, s) = stand("sigmaban", &WorldOptions::default());
        let cmd = ServoCommand::hold_all(&s.stance);
        for _ in 0..500 {
            world.step(&cmd);
        }
        let l = world.frame_pose(FrameName::LSole);
        let r = world.frame_pose(FrameName::RSole);
        assert!(l.translation.z.abs() < 0.01 && r.translation.z.abs() < 0.01);
        assert!(l.translation.y > r.translation.y);
        let head = world.frame_pose(FrameName::HeadTop);
        assert!(head.translation.z > world.base_pose().translation.z);
        let imu = world.imu();
        assert!((imu.linear_acceleration_m_s2.norm() - GRAVITY_M_S2).abs() < 0.5);
        assert!(imu.angular_velocity_rad_s.norm() < 0.15);
        assert_eq!(world.link_pose("l_sole"), Some(l));
        assert!(world.link_pose("no_such_link").is_none());
    }

    #[test]
    fn a_role_bound_to_a_joint_outside_the_tree_is_refused_by_name() {
        let mut s = setup("wolfgang");
        s.model.joint_names[Role::LKnee] = "no_such_joint".into();
        let e = SimWorld::new(&s.model, &WorldOptions::default()).unwrap_err();
        let message = e.to_string();
        assert!(
            message.contains("role `l_knee`") && message.contains("`no_such_joint`"),
            "{message}"
        );
    }

    #[test]
    fn a_mesh_or_empty_collision_shape_is_refused_naming_the_link() {
        let shapes = [
            urdf_rs::Geometry::Mesh {
                filename: "shank.stl".into(),
                scale: None,
            },
            urdf_rs::Geometry::Box {
                size: urdf_rs::Vec3([0.05, 0.0, 0.1]),
            },
            urdf_rs::Geometry::Sphere { radius: f64::NAN },
        ];
        for (shape, expected) in shapes.into_iter().zip([
            "mesh collision `shank.stl`",
            "non-positive size",
            "non-positive size",
        ]) {
            let mut s = setup("wolfgang");
            let link = s
                .model
                .urdf
                .links
                .iter_mut()
                .find(|l| !l.collision.is_empty())
                .unwrap();
            let name = link.name.clone();
            link.collision[0].geometry = shape;
            let message = SimWorld::new(&s.model, &WorldOptions::default())
                .unwrap_err()
                .to_string();
            assert!(
                message.starts_with("URDF of robot `wolfgang`: ")
                    && message.contains(&format!("link `{name}`"))
                    && message.contains(expected),
                "{message}"
            );
        }
    }

    #[test]
    fn bad_options_are_refused() {
        let s = setup("darwin");
        let bad = WorldOptions {
            dt_s: -1.0,
            ..WorldOptions::default()
        };
        let e = SimWorld::new(&s.model, &bad).unwrap_err();
        assert!(e.to_string().contains("dt_s"), "{e}");
        let bad = WorldOptions {
            friction: f64::NAN,
            ..WorldOptions::default()
        };
        assert!(SimWorld::new(&s.model, &bad).is_err());
    }

    #[test]
    fn stands_on_random_terrain() {
        let opts = WorldOptions {
            terrain_amplitude_m: 0.01,
            seed: 7,
            ..WorldOptions::default()
        };
        let (mut world, s) = stand("darwin", &opts);
        let cmd = ServoCommand::hold_all(&s.stance);
        for _ in 0..1000 {
            world.step(&cmd);
        }
        let base = world.base_pose();
        assert!(base.translation.z > 0.8 * s.trunk_height_m);
        assert!(tilt_rad(&base) < 20f64.to_radians());
    }
}
