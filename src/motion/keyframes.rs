//! The keyframes of every motion, following the paper and bitbots_dynup's `calc*Splines`.
//!
//! Poses are in the plan frames (see [`super::plan`]): `(x, y, z, roll, pitch, yaw)` in m and
//! rad. `d` is the stance foot distance, `L` the extended arm length. Every position a motion
//! reaches comes from a parameter or from the robot's stance, so one definition serves every
//! robot; the parameters in each robot's `motions.toml` scale it.
//!
//! RT contract: allocation-free, never panics; errors are `Copy` spline errors.

use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use super::config::MotionParams;
use super::plan::{Keyframe, PlanBuilder, mirror};
use crate::pose::Pose6;
use crate::spline::SplineError;

/// Time the head takes to reach its goal, s: a rest-to-rest quintic peaks at 15/8 of its mean
/// speed, so a 120° tilt then stays within a 7.5 rad/s servo's no-load speed (0.3 s, bitbots'
/// value, asked Wolfgang's head for 8.7 rad/s on its way back from −80°).
const HEAD_MOVE_S: f64 = 0.35;

fn key() -> Keyframe {
    Keyframe::default()
}

/// Left sole in the right-sole frame when standing.
fn l_in_r(p: &MotionParams) -> Pose6 {
    Pose6::new(0.0, p.stance.foot_distance_m, 0.0, 0.0, 0.0, 0.0)
}

/// The standing pose: trunk, left foot, left hand.
fn stand_keyframe(p: &MotionParams) -> Keyframe {
    let s = &p.stance;
    let trunk = Pose6::new(
        -s.trunk_x_final_m,
        -s.foot_distance_m / 2.0,
        -s.trunk_height_m,
        0.0,
        -s.trunk_pitch_rad,
        0.0,
    );
    let hand = Pose6::new(
        0.0,
        0.0,
        s.hand_walkready_height_m,
        0.0,
        s.hand_walkready_pitch_rad,
        0.0,
    );
    key().feet(trunk, l_in_r(p)).hands(hand)
}

/// Front phases P0–P7 (lying on the belly).
pub fn front(b: &mut PlanBuilder, p: &MotionParams) -> Result<(), SplineError> {
    let (f, s) = (&p.front, &p.stance);
    let (l, af, d, lf) = (
        s.arm_extended_length_m,
        f.arm_side_offset_front_m,
        s.foot_distance_m,
        f.leg_min_length_front_m,
    );
    let (hp, m, a, tx) = (
        f.hands_pitch_rad,
        f.max_leg_angle_rad,
        -f.trunk_overshoot_angle_front_rad,
        f.trunk_x_front_m,
    );
    b.head(0.0, HEAD_MOVE_S, [0.0, f.head_tilt_rad])?;
    // Stretched sideways, the arm's twist about itself (its shoulder pitch) is set by the
    // orientation alone. bitbots' side pose (roll 0) is half a turn from the twist the arm
    // arrives with from a hanging pose, a tie the two arms broke differently; rolled by π/4 it
    // lies 3π/4 from both that twist and the rotated pose, so each arm turns the short way,
    // through the middle of its range and not against the ±π limit.
    let side = Pose6::new(0.0, l, 0.0, FRAC_PI_4, 0.0, FRAC_PI_2);
    let rotated = Pose6::new(0.0, l, 0.0, -FRAC_PI_2, 0.0, FRAC_PI_2);
    let hands_front = Pose6::new(
        0.005 * hp.sin(),
        af,
        l * hp.cos(),
        0.0,
        -FRAC_PI_2 + hp,
        0.0,
    );
    // With `hands_through` > 0 the hands pass through the side and rotated poses at that
    // fraction of the mean rate between the keyframes either side (a Catmull–Rom tangent), so
    // the arm does not stop twice on its way to the front.
    let through = |before: Pose6, after: Pose6, span_s: f64| {
        let (a, b) = (before.to_array(), after.to_array());
        core::array::from_fn(|i| f.hands_through * (b[i] - a[i]) / span_s)
    };
    let start = b.left_hand_pose();
    b.phase(
        "hands_side",
        f.time_hands_side_s,
        false,
        key().hands(side).on_arc(f.hands_arc).passing_at(through(
            start,
            rotated,
            f.time_hands_side_s + f.time_hands_rotate_s,
        )),
    )?;
    b.phase(
        "hands_rotate",
        f.time_hands_rotate_s,
        false,
        key().hands(rotated).passing_at(through(
            side,
            hands_front,
            f.time_hands_rotate_s + f.time_hands_front_s,
        )),
    )?;
    b.phase(
        "hands_front",
        f.time_hands_front_s,
        false,
        key().hands(hands_front).on_arc(f.hands_arc),
    )?;
    let pulled = Pose6::new(-tx, -d / 2.0, -lf, 0.0, 0.0, 0.0);
    b.phase(
        "foot_close",
        f.time_foot_close_s,
        false,
        key().feet(pulled, l_in_r(p)),
    )?;
    let under = Pose6::new(lf * m.sin() - tx, -d / 2.0, -lf * m.cos(), 0.0, -m, 0.0);
    b.phase(
        "foot_ground",
        f.time_foot_ground_front_s,
        false,
        key().feet(under, l_in_r(p)),
    )?;
    // The paper pushes along the trunk's forward axis, (L, af, 0): that points at the ground
    // only while the trunk lies flat, so the shoulders rise by just L·sin(pitch) and a robot
    // whose hips stay high on flat feet (Wolfgang: ≥ 0.19 m) cannot pitch the trunk up at all.
    // The hands instead push straight down for the trunk pitch at which `under` has the soles
    // flat (pitch = m): the shoulders are then L above the hands exactly when the feet are flat.
    // For the paper's m ≈ 72° this is within 18° of the original direction.
    let push = Pose6::new(l * m.sin(), af, -l * m.cos(), 0.0, FRAC_PI_2 - m, 0.0);
    b.phase(
        "torso_45",
        f.time_torso_45_s,
        false,
        key().feet(under, l_in_r(p)).hands(push),
    )?;
    let hands_down = Pose6::new(0.0, af, -l, 0.0, FRAC_PI_2, 0.0);
    let squat = Pose6::new(
        -a.cos() * tx,
        -d / 2.0,
        -a.sin() * tx - a.cos() * lf,
        0.0,
        a,
        0.0,
    );
    b.phase(
        "to_squat",
        f.time_to_squat_s,
        false,
        key().feet(squat, l_in_r(p)).hands(hands_down),
    )?;
    let settle = Pose6::new(-tx, -d / 2.0, -lf, 0.0, -s.trunk_pitch_rad, 0.0);
    b.phase(
        "wait_in_squat",
        f.wait_in_squat_front_s,
        true,
        key().feet(settle, l_in_r(p)).hands(hands_down),
    )
}

/// Back phases P0–P4 (lying on the back).
pub fn back(b: &mut PlanBuilder, p: &MotionParams) -> Result<(), SplineError> {
    let (k, s) = (&p.back, &p.stance);
    let (l, ab, d, lb) = (
        s.arm_extended_length_m,
        k.arm_side_offset_back_m,
        s.foot_distance_m,
        k.leg_min_length_back_m,
    );
    let start = b.now_s();
    b.head(start, HEAD_MOVE_S, [0.0, k.head_tilt_rad])?;
    let behind = Pose6::new(
        -k.hands_behind_back_x_m,
        ab,
        -k.hands_behind_back_z_m,
        0.0,
        FRAC_PI_2,
        0.0,
    );
    let legs_in = Pose6::new(0.0, -d / 2.0, -lb, 0.0, 0.0, 0.0);
    b.phase(
        "legs_close",
        k.time_legs_close_s,
        false,
        key().feet(legs_in, l_in_r(p)).hands(behind),
    )?;
    let arm = k.arms_angle_back_rad;
    let r = l / 2.0_f64.sqrt();
    let push_hand = Pose6::new(-arm.sin() * r, 0.0, -arm.cos() * r, 0.0, arm, 0.0);
    let push_trunk = Pose6::new(
        -k.trunk_height_back_m,
        -d / 2.0,
        -k.com_shift_1_m,
        0.0,
        k.foot_angle_rad,
        0.0,
    );
    b.phase(
        "foot_ground",
        k.time_foot_ground_back_s,
        false,
        key().feet(push_trunk, l_in_r(p)).hands(push_hand),
    )?;
    b.phase(
        "full_squat_hands",
        k.time_full_squat_hands_s,
        false,
        key().hands(Pose6::new(-l, 0.0, 0.0, 0.0, PI, 0.0)),
    )?;
    let squat = Pose6::new(
        -k.com_shift_2_m,
        -d / 2.0,
        -k.trunk_height_back_m,
        0.0,
        -k.trunk_overshoot_angle_back_rad,
        0.0,
    );
    b.phase(
        "full_squat_legs",
        k.time_full_squat_legs_s,
        false,
        key().feet(squat, l_in_r(p)),
    )?;
    let settle = Pose6::new(
        -k.com_shift_2_m,
        -d / 2.0,
        -k.trunk_height_back_m,
        0.0,
        -s.trunk_pitch_rad,
        0.0,
    );
    let hands_down = Pose6::new(0.0, ab, -l, 0.0, FRAC_PI_2, 0.0);
    b.phase(
        "wait_in_squat",
        k.wait_in_squat_back_s,
        true,
        key().feet(settle, l_in_r(p)).hands(hands_down),
    )
}

/// Side phases R0–R2: roll off a side (meant to tip onto the back; the engine then runs the
/// front or back motion for the way the robot really lies). `lying_on_left` selects which arm
/// is on top (the right one when lying on the left side).
pub fn side(b: &mut PlanBuilder, p: &MotionParams, lying_on_left: bool) -> Result<(), SplineError> {
    let (k, s) = (&p.side, &p.stance);
    let (l, d, ll, h) = (
        s.arm_extended_length_m,
        s.foot_distance_m,
        k.roll_leg_length_m,
        k.roll_hip_angle_rad,
    );
    let close = s.arm_extended_length_m * 0.25;
    let hands_in = Pose6::new(0.0, close, -l * 0.8, 0.0, FRAC_PI_2, 0.0);
    let tucked = Pose6::new(0.0, -d / 2.0, -ll, 0.0, 0.0, 0.0);
    b.phase(
        "tuck",
        k.time_tuck_s,
        false,
        key().feet(tucked, l_in_r(p)).hands(hands_in),
    )?;
    // The upper arm reaches back over the body and the legs swing back, moving the mass behind
    // the contact line on the lower side. The lower hand moves to the push pose: pressed into
    // the ground ahead of the belly, it lifts the front, so the trunk turns onto its back even
    // where the lower side lies flat and the shifted mass alone does not tip it (with the hand
    // along the body, Wolfgang failed 8 of 150 left and 19 of 150 right falls; see the README).
    let upper = Pose6::new(-k.roll_arm_reach_m, close, 0.0, 0.0, PI * 0.75, 0.0);
    let along_body = Pose6::new(0.0, close, -l, 0.0, FRAC_PI_2, 0.0);
    let push = Pose6::new(
        k.roll_push_x_m,
        k.roll_push_y_m,
        k.roll_push_z_m,
        0.0,
        FRAC_PI_2,
        0.0,
    );
    let (left, right) = if lying_on_left {
        (push, mirror(upper))
    } else {
        (upper, mirror(push))
    };
    let swung = Pose6::new(-h.sin() * ll, -d / 2.0, -h.cos() * ll, 0.0, 0.0, 0.0);
    b.phase(
        "roll",
        k.time_roll_s,
        false,
        key().feet(swung, l_in_r(p)).hands_each(left, right),
    )?;
    // Both arms back along the body: the next motion starts from the arm pose of a plain fall.
    b.phase(
        "wait_roll",
        k.wait_roll_s,
        false,
        key().feet(swung, l_in_r(p)).hands(along_body),
    )
}

/// The rise into the standing pose (stabilized), with the head returning to zero halfway.
pub fn rise(b: &mut PlanBuilder, p: &MotionParams) -> Result<(), SplineError> {
    let half = b.now_s() + 0.5 * p.rise.rise_time_s;
    b.phase("rise", p.rise.rise_time_s, true, stand_keyframe(p))?;
    b.head(half, HEAD_MOVE_S, [0.0, 0.0])
}

/// Sitting down into the squat (stabilized): the safe posture.
pub fn descend(b: &mut PlanBuilder, p: &MotionParams) -> Result<(), SplineError> {
    let s = &p.stance;
    let seat = Pose6::new(
        -s.trunk_x_final_m,
        -s.foot_distance_m / 2.0,
        -p.descend.leg_min_length_m,
        0.0,
        -s.trunk_pitch_rad,
        0.0,
    );
    let hands = Pose6::new(
        0.0,
        p.front.arm_side_offset_front_m,
        -s.arm_extended_length_m,
        0.0,
        FRAC_PI_2,
        0.0,
    );
    b.head(0.0, HEAD_MOVE_S, [0.0, 0.0])?;
    b.phase(
        "descend",
        p.descend.descend_time_s,
        true,
        key().feet(seat, l_in_r(p)).hands(hands),
    )
}

/// Straight into the standing pose (not stabilized).
pub fn walkready(b: &mut PlanBuilder, p: &MotionParams) -> Result<(), SplineError> {
    b.head(0.0, HEAD_MOVE_S, [0.0, 0.0])?;
    b.phase(
        "walkready",
        p.walkready.time_walkready_s,
        false,
        stand_keyframe(p),
    )
}
