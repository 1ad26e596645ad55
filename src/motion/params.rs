//! Motion parameters: one typed, `Copy` struct per section of `motions.toml`, in SI units.
//!
//! Each parameter is declared once (key as written in the file, unit, hard bounds) by the
//! [`param_set!`] macro, which generates the struct and its [`ParamSpec`] table. Keys end in their
//! unit (`_s`, `_m`, `_deg`); `_deg` values are converted to rad on load. The file's `min`/`max`
//! per parameter are the optimizer's search space and must lie within the hard bounds declared
//! here (e.g. every duration is strictly positive: a zero-length phase makes setpoints jump).
//!
//! RT contract: the structs are `Copy` and read allocation-free; building them is setup only.

/// The unit a parameter is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Seconds.
    Seconds,
    /// Metres.
    Metres,
    /// Degrees (stored as rad).
    Degrees,
    /// Dimensionless (e.g. a proportional gain in rad/rad).
    One,
}

impl Unit {
    /// The unit as written in `motions.toml`.
    pub const fn symbol(self) -> &'static str {
        match self {
            Unit::Seconds => "s",
            Unit::Metres => "m",
            Unit::Degrees => "deg",
            Unit::One => "1",
        }
    }

    /// File value → SI value.
    pub fn to_si(self, v: f64) -> f64 {
        if self == Unit::Degrees {
            v.to_radians()
        } else {
            v
        }
    }

    /// SI value → file value.
    pub fn from_si(self, v: f64) -> f64 {
        if self == Unit::Degrees {
            v.to_degrees()
        } else {
            v
        }
    }
}

/// One parameter's declaration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Key in `motions.toml`.
    pub key: &'static str,
    /// Unit of the file value.
    pub unit: Unit,
    /// Smallest value any file may allow (file units).
    pub hard_min: f64,
    /// Largest value any file may allow (file units).
    pub hard_max: f64,
    /// What the parameter means.
    pub doc: &'static str,
}

/// A section of `motions.toml` as a typed struct.
pub trait ParamSet: Copy + core::fmt::Debug {
    /// Section name in `motions.toml`.
    const SECTION: &'static str;
    /// Declarations, in field order.
    const SPECS: &'static [ParamSpec];
    /// Builds the struct from SI values in [`Self::SPECS`] order (missing values read as 0).
    fn from_si(values: &[f64]) -> Self;
}

/// Declares a parameter section: `field_in_si = "file_key": Unit [hard_min, hard_max] "doc"`.
macro_rules! param_set {
    ($(#[doc = $sdoc:literal])* $name:ident = $section:literal {
        $($field:ident = $key:literal : $unit:ident [$lo:expr, $hi:expr] $doc:literal),* $(,)?
    }) => {
        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            $(#[doc = $doc] pub $field: f64,)*
        }
        impl ParamSet for $name {
            const SECTION: &'static str = $section;
            const SPECS: &'static [ParamSpec] = &[
                $(ParamSpec { key: $key, unit: Unit::$unit, hard_min: $lo, hard_max: $hi, doc: $doc },)*
            ];
            fn from_si(values: &[f64]) -> Self {
                let mut it = values.iter().copied();
                $name { $($field: it.next().unwrap_or(0.0),)* }
            }
        }
    };
}

/// Shortest phase any file may allow, s.
const MIN_PHASE_S: f64 = 0.01;

param_set! {
    /// The standing pose all motions end in (paper: the four goal-pose parameters) and shared
    /// geometry. Not optimized by default, but bounded like every other parameter.
    Stance = "stance" {
        foot_distance_m = "foot_distance_m": Metres [0.02, 0.5] "lateral distance between the sole frames when standing",
        trunk_height_m = "trunk_height_m": Metres [0.05, 1.0] "height of the base frame above the soles when standing",
        trunk_x_final_m = "trunk_x_final_m": Metres [-0.2, 0.2] "forward offset of the soles relative to the base frame when standing (negated)",
        trunk_pitch_rad = "trunk_pitch_deg": Degrees [-45.0, 45.0] "trunk pitch when standing (positive leans forward)",
        hand_walkready_height_m = "hand_walkready_height_m": Metres [-1.0, 0.5] "hand height relative to the shoulder when standing",
        hand_walkready_pitch_rad = "hand_walkready_pitch_deg": Degrees [-180.0, 180.0] "hand pitch when standing",
        arm_extended_length_m = "arm_extended_length_m": Metres [0.02, 1.0] "hand distance from the shoulder with the arm stretched",
    }
}

param_set! {
    /// Standing up from lying on the belly (paper Fig. 2; bitbots_dynup `calcFrontSplines`).
    Front = "front" {
        time_hands_side_s = "time_hands_side_s": Seconds [MIN_PHASE_S, 5.0] "P0: hands move out to the sides",
        time_hands_rotate_s = "time_hands_rotate_s": Seconds [MIN_PHASE_S, 5.0] "P1: hands rotate",
        time_hands_front_s = "time_hands_front_s": Seconds [MIN_PHASE_S, 5.0] "P2: hands move in front of the head",
        time_foot_close_s = "time_foot_close_s": Seconds [MIN_PHASE_S, 5.0] "P3: legs pulled towards the body",
        time_foot_ground_front_s = "time_foot_ground_front_s": Seconds [MIN_PHASE_S, 5.0] "P4: feet placed under the body",
        time_torso_45_s = "time_torso_45_s": Seconds [MIN_PHASE_S, 5.0] "P5: torso pushed up to about 45°",
        time_to_squat_s = "time_to_squat_s": Seconds [MIN_PHASE_S, 5.0] "P6: into the squat",
        wait_in_squat_front_s = "wait_in_squat_front_s": Seconds [MIN_PHASE_S, 5.0] "P7: settle in the squat (stabilized)",
        arm_side_offset_front_m = "arm_side_offset_front_m": Metres [0.0, 0.5] "lateral hand offset from the shoulder when pushing up",
        hands_pitch_rad = "hands_pitch_deg": Degrees [-90.0, 90.0] "hand angle when placed in front",
        hands_arc = "hands_arc": One [0.0, 1.0] "P0, P2: hand paths bent from the straight line (0) onto the arc about the shoulder (1)",
        hands_through = "hands_through": One [0.0, 1.0] "P0, P1: the hands stop at the side and rotated poses (0) or pass through them (1: at the speed between their neighbours)",
        leg_min_length_front_m = "leg_min_length_front_m": Metres [0.02, 1.0] "shortest base-to-sole distance while the legs are pulled in",
        trunk_x_front_m = "trunk_x_front_m": Metres [-0.3, 0.3] "forward offset of the trunk over the feet in the squat",
        max_leg_angle_rad = "max_leg_angle_deg": Degrees [0.0, 120.0] "leg angle when the feet are put under the body",
        trunk_overshoot_angle_front_rad = "trunk_overshoot_angle_front_deg": Degrees [-60.0, 60.0] "trunk pitch overshoot in the squat",
        head_tilt_rad = "head_tilt_deg": Degrees [-180.0, 180.0] "head tilt goal (URDF convention) until mid-rise",
    }
}

param_set! {
    /// Standing up from lying on the back (paper Fig. 3; bitbots_dynup `calcBackSplines`).
    Back = "back" {
        time_legs_close_s = "time_legs_close_s": Seconds [MIN_PHASE_S, 5.0] "P0: legs pulled in, hands behind the back",
        time_foot_ground_back_s = "time_foot_ground_back_s": Seconds [MIN_PHASE_S, 5.0] "P1: torso pushed up, feet under the body",
        time_full_squat_hands_s = "time_full_squat_hands_s": Seconds [MIN_PHASE_S, 5.0] "P2: arms fully back",
        time_full_squat_legs_s = "time_full_squat_legs_s": Seconds [MIN_PHASE_S, 5.0] "P3: feet to the end angle",
        wait_in_squat_back_s = "wait_in_squat_back_s": Seconds [MIN_PHASE_S, 5.0] "P4: settle in the squat (stabilized)",
        arm_side_offset_back_m = "arm_side_offset_back_m": Metres [0.0, 0.5] "lateral hand offset from the shoulder",
        leg_min_length_back_m = "leg_min_length_back_m": Metres [0.02, 1.0] "base-to-sole distance with the legs pulled in",
        hands_behind_back_x_m = "hands_behind_back_x_m": Metres [0.0, 0.5] "hands behind the shoulders (x)",
        hands_behind_back_z_m = "hands_behind_back_z_m": Metres [0.0, 0.5] "hands below the shoulders (z)",
        trunk_height_back_m = "trunk_height_back_m": Metres [0.0, 0.5] "trunk height while pushing up",
        com_shift_1_m = "com_shift_1_m": Metres [-0.3, 0.3] "centre-of-mass shift while pushing up",
        com_shift_2_m = "com_shift_2_m": Metres [-0.3, 0.3] "centre-of-mass shift in the squat",
        foot_angle_rad = "foot_angle_deg": Degrees [0.0, 135.0] "sole pitch while pushing up",
        trunk_overshoot_angle_back_rad = "trunk_overshoot_angle_back_deg": Degrees [-60.0, 60.0] "trunk pitch overshoot in the squat",
        arms_angle_back_rad = "arms_angle_back_deg": Degrees [0.0, 180.0] "arm angle while pushing up",
        head_tilt_rad = "head_tilt_deg": Degrees [-180.0, 180.0] "head tilt goal (URDF convention) until mid-rise",
    }
}

param_set! {
    /// Lying on a side: roll onto the back (upper leg and arm swing over, the lower hand pushes off
    /// the ground), then the back motion.
    Side = "side" {
        time_tuck_s = "time_tuck_s": Seconds [MIN_PHASE_S, 5.0] "R0: pull the legs in and bring the arms close",
        time_roll_s = "time_roll_s": Seconds [MIN_PHASE_S, 5.0] "R1: swing the upper arm and leg over towards the back",
        wait_roll_s = "wait_roll_s": Seconds [MIN_PHASE_S, 5.0] "R2: settle after the roll, before the front or back motion",
        roll_leg_length_m = "roll_leg_length_m": Metres [0.02, 1.0] "base-to-sole distance while tucked",
        roll_hip_angle_rad = "roll_hip_angle_deg": Degrees [-90.0, 90.0] "legs swung sideways towards the back during the roll",
        roll_arm_reach_m = "roll_arm_reach_m": Metres [0.0, 1.0] "how far the upper arm reaches back over the body",
        roll_push_x_m = "roll_push_x_m": Metres [-1.0, 1.0] "R1: the lower hand, forward of its shoulder (pressing the ground ahead of the belly lifts the front)",
        roll_push_y_m = "roll_push_y_m": Metres [-1.0, 1.0] "R1: the lower hand, outward of its shoulder (towards the ground)",
        roll_push_z_m = "roll_push_z_m": Metres [-1.0, 1.0] "R1: the lower hand, above its shoulder",
    }
}

param_set! {
    /// The final rise from the squat into the standing pose (shared by front and back).
    Rise = "rise" {
        rise_time_s = "rise_time_s": Seconds [MIN_PHASE_S, 10.0] "duration of the rise",
    }
}

param_set! {
    /// Sitting down: the safe posture.
    Descend = "descend" {
        descend_time_s = "descend_time_s": Seconds [MIN_PHASE_S, 10.0] "duration of the descent into the squat",
        leg_min_length_m = "leg_min_length_m": Metres [0.02, 1.0] "base-to-sole distance when seated",
    }
}

param_set! {
    /// Moving from any pose into the standing pose without a stand-up.
    Walkready = "walkready" {
        time_walkready_s = "time_walkready_s": Seconds [MIN_PHASE_S, 10.0] "duration of the move",
    }
}

param_set! {
    /// Trunk stabilizer (paper III-B): PD on fused pitch and fused roll, output in rad.
    Stabilizer = "stabilizer" {
        pitch_kp = "pitch_kp": One [-5.0, 5.0] "proportional gain on the fused pitch error (rad/rad)",
        pitch_kd_s = "pitch_kd_s": Seconds [-1.0, 1.0] "derivative gain on the gyro's fused pitch rate (rad/(rad/s))",
        roll_kp = "roll_kp": One [-5.0, 5.0] "proportional gain on the fused roll error",
        roll_kd_s = "roll_kd_s": Seconds [-1.0, 1.0] "derivative gain on the gyro's fused roll rate",
        max_correction_rad = "max_correction_deg": Degrees [0.0, 45.0] "largest correction of the trunk goal",
    }
}
