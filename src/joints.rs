//! The fixed set of 20 joint roles shared by every robot, and arrays indexed by role.
//!
//! Every robot upright drives has the same 20-DoF layout: head pan/tilt; per arm shoulder pitch,
//! shoulder roll, elbow; per leg hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.
//! Each robot maps roles to its own URDF joints in `robot.toml`. Angles in a [`JointArray`] are in
//! rad, in the URDF joint's own convention (axis and zero as the URDF defines them).
//!
//! RT contract: everything here is `Copy`, fixed-size and allocation-free.

use core::ops::{Index, IndexMut};

/// Number of joint roles.
pub const ROLE_COUNT: usize = 20;

/// A joint's role in the 20-DoF humanoid layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Role {
    /// Head yaw.
    HeadPan = 0,
    /// Head pitch.
    HeadTilt,
    /// Left shoulder pitch (arm swings forward/back).
    LShoulderPitch,
    /// Left shoulder roll (arm moves sideways).
    LShoulderRoll,
    /// Left elbow.
    LElbow,
    /// Right shoulder pitch.
    RShoulderPitch,
    /// Right shoulder roll.
    RShoulderRoll,
    /// Right elbow.
    RElbow,
    /// Left hip yaw.
    LHipYaw,
    /// Left hip roll.
    LHipRoll,
    /// Left hip pitch.
    LHipPitch,
    /// Left knee.
    LKnee,
    /// Left ankle pitch.
    LAnklePitch,
    /// Left ankle roll.
    LAnkleRoll,
    /// Right hip yaw.
    RHipYaw,
    /// Right hip roll.
    RHipRoll,
    /// Right hip pitch.
    RHipPitch,
    /// Right knee.
    RKnee,
    /// Right ankle pitch.
    RAnklePitch,
    /// Right ankle roll.
    RAnkleRoll,
}

impl Role {
    /// All roles in index order.
    pub const ALL: [Role; ROLE_COUNT] = [
        Role::HeadPan,
        Role::HeadTilt,
        Role::LShoulderPitch,
        Role::LShoulderRoll,
        Role::LElbow,
        Role::RShoulderPitch,
        Role::RShoulderRoll,
        Role::RElbow,
        Role::LHipYaw,
        Role::LHipRoll,
        Role::LHipPitch,
        Role::LKnee,
        Role::LAnklePitch,
        Role::LAnkleRoll,
        Role::RHipYaw,
        Role::RHipRoll,
        Role::RHipPitch,
        Role::RKnee,
        Role::RAnklePitch,
        Role::RAnkleRoll,
    ];

    /// Index of this role in a [`JointArray`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The snake_case key used for this role in `robot.toml`.
    pub const fn key(self) -> &'static str {
        match self {
            Role::HeadPan => "head_pan",
            Role::HeadTilt => "head_tilt",
            Role::LShoulderPitch => "l_shoulder_pitch",
            Role::LShoulderRoll => "l_shoulder_roll",
            Role::LElbow => "l_elbow",
            Role::RShoulderPitch => "r_shoulder_pitch",
            Role::RShoulderRoll => "r_shoulder_roll",
            Role::RElbow => "r_elbow",
            Role::LHipYaw => "l_hip_yaw",
            Role::LHipRoll => "l_hip_roll",
            Role::LHipPitch => "l_hip_pitch",
            Role::LKnee => "l_knee",
            Role::LAnklePitch => "l_ankle_pitch",
            Role::LAnkleRoll => "l_ankle_roll",
            Role::RHipYaw => "r_hip_yaw",
            Role::RHipRoll => "r_hip_roll",
            Role::RHipPitch => "r_hip_pitch",
            Role::RKnee => "r_knee",
            Role::RAnklePitch => "r_ankle_pitch",
            Role::RAnkleRoll => "r_ankle_roll",
        }
    }

    /// The role whose `robot.toml` key is `key`.
    pub fn from_key(key: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|r| r.key() == key)
    }
}

/// One of the five kinematic chains hanging off the torso.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Limb {
    /// Left leg: hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll.
    LeftLeg,
    /// Right leg.
    RightLeg,
    /// Left arm: shoulder pitch, shoulder roll, elbow.
    LeftArm,
    /// Right arm.
    RightArm,
    /// Head: pan, tilt.
    Head,
}

impl Limb {
    /// The four limbs that carry an end-effector spline.
    pub const END_EFFECTORS: [Limb; 4] =
        [Limb::LeftLeg, Limb::RightLeg, Limb::LeftArm, Limb::RightArm];

    /// The roles of this limb, from the torso outwards.
    pub const fn roles(self) -> &'static [Role] {
        match self {
            Limb::LeftLeg => &[
                Role::LHipYaw,
                Role::LHipRoll,
                Role::LHipPitch,
                Role::LKnee,
                Role::LAnklePitch,
                Role::LAnkleRoll,
            ],
            Limb::RightLeg => &[
                Role::RHipYaw,
                Role::RHipRoll,
                Role::RHipPitch,
                Role::RKnee,
                Role::RAnklePitch,
                Role::RAnkleRoll,
            ],
            Limb::LeftArm => &[Role::LShoulderPitch, Role::LShoulderRoll, Role::LElbow],
            Limb::RightArm => &[Role::RShoulderPitch, Role::RShoulderRoll, Role::RElbow],
            Limb::Head => &[Role::HeadPan, Role::HeadTilt],
        }
    }

    /// A short lowercase name, for messages and file keys.
    pub const fn name(self) -> &'static str {
        match self {
            Limb::LeftLeg => "left_leg",
            Limb::RightLeg => "right_leg",
            Limb::LeftArm => "left_arm",
            Limb::RightArm => "right_arm",
            Limb::Head => "head",
        }
    }
}

/// A value per joint role.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointArray<T>(pub [T; ROLE_COUNT]);

impl<T: Copy> JointArray<T> {
    /// Every role set to `value`.
    pub const fn splat(value: T) -> Self {
        JointArray([value; ROLE_COUNT])
    }

    /// Iterate `(role, value)` pairs in role order.
    pub fn iter(&self) -> impl Iterator<Item = (Role, T)> + '_ {
        Role::ALL.into_iter().zip(self.0.iter().copied())
    }
}

impl<T> Index<Role> for JointArray<T> {
    type Output = T;
    #[allow(clippy::indexing_slicing)] // Role::index() < ROLE_COUNT for every variant.
    fn index(&self, role: Role) -> &T {
        &self.0[role.index()]
    }
}

impl<T> IndexMut<Role> for JointArray<T> {
    #[allow(clippy::indexing_slicing)] // Role::index() < ROLE_COUNT for every variant.
    fn index_mut(&mut self, role: Role) -> &mut T {
        &mut self.0[role.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn role_order_matches_index() {
        for (i, r) in Role::ALL.iter().enumerate() {
            assert_eq!(r.index(), i);
            assert_eq!(Role::from_key(r.key()), Some(*r));
        }
    }

    #[test]
    fn limbs_cover_every_role_once() {
        let mut seen = [0u8; ROLE_COUNT];
        for limb in [
            Limb::LeftLeg,
            Limb::RightLeg,
            Limb::LeftArm,
            Limb::RightArm,
            Limb::Head,
        ] {
            for r in limb.roles() {
                seen[r.index()] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }
}
