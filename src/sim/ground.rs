//! The ground of a [`super::SimWorld`]: a flat box whose top is z = 0, or, if
//! `terrain_amplitude_m > 0`, a 4 m × 4 m height
//! field with 5 cm cells whose vertex heights are uniform in `[0, amplitude]`, one value per
//! 2 × 2 vertex block, centred on the origin up to a seeded offset within one block, so that
//! the block pattern under the robot differs from seed to seed, with the box as a floor
//! [`FLOOR_BELOW_TERRAIN_M`] below it.
//!
//! Units: m, world frame (z up). Built once per world; not real-time.

use rapier3d::math::Vector;
use rapier3d::parry::shape::HeightFieldFlags;
use rapier3d::parry::utils::Array2;
use rapier3d::prelude::{ColliderBuilder, ColliderSet, InteractionGroups};

use super::{SplitMix64, WorldOptions};

/// Cell size of the random terrain, m.
pub const TERRAIN_CELL_M: f64 = 0.05;
/// Side of a block of the random terrain (2 × 2 vertices share one height), m.
pub const TERRAIN_BLOCK_M: f64 = 2.0 * TERRAIN_CELL_M;
/// Side of the random terrain, m.
pub const TERRAIN_SIZE_M: f64 = 4.0;
/// With terrain, the flat box's top lies this far below z = 0 (the terrain's lowest height):
/// at z = 0 it touched every body that rested on a low block a second time, and each contact
/// costs the solver one LU solve per direction (Wolfgang lying on 1 cm terrain: 77 solver
/// contacts, 24 of them with the box). It still catches a body that leaves the height field, m.
pub const FLOOR_BELOW_TERRAIN_M: f64 = 0.02;

/// Inserts the ground of `opts` into `colliders`, in collision `groups`, each collider tagged
/// with `tag` (its `user_data`).
pub(super) fn insert_ground(
    colliders: &mut ColliderSet,
    opts: &WorldOptions,
    groups: InteractionGroups,
    tag: u128,
) {
    let friction = opts.friction as f32;
    let flat_top_m = if opts.terrain_amplitude_m > 0.0 {
        -FLOOR_BELOW_TERRAIN_M
    } else {
        0.0
    };
    let flat = ColliderBuilder::cuboid(50.0, 50.0, 0.5)
        .translation(Vector::new(0.0, 0.0, (flat_top_m - 0.5) as f32))
        .friction(friction)
        .restitution(0.0)
        .collision_groups(groups)
        .user_data(tag)
        .build();
    colliders.insert(flat);
    if opts.terrain_amplitude_m > 0.0 {
        let (heights, (dx, dy)) = terrain(opts.seed, opts.terrain_amplitude_m);
        let size = TERRAIN_SIZE_M as f32;
        let terrain = ColliderBuilder::heightfield_with_flags(
            heights,
            Vector::new(size, 1.0, size),
            HeightFieldFlags::FIX_INTERNAL_EDGES,
        )
        // The height field's up axis is its local y: turn it to world z.
        .rotation(Vector::new(core::f32::consts::FRAC_PI_2, 0.0, 0.0))
        .translation(Vector::new(dx as f32, dy as f32, 0.0))
        .friction(friction)
        .restitution(0.0)
        .collision_groups(groups)
        .user_data(tag)
        .build();
        colliders.insert(terrain);
    }
}

/// The random terrain of `seed`: vertex heights (row = local x, column = local z, which the
/// collider turns into world y), m, uniform in `[0, amplitude_m]` with one value per 2 × 2
/// vertex block, and the height field's offset from the origin in world x and y, m, uniform
/// within one block.
///
/// Without the offset every seed laid the same plateau/slope pattern under the robot, and it is
/// not symmetric about the origin (a block's plateau lies on one side of a vertex line, its slope
/// on the other): Darwin's falls to the right and to the left met systematically different
/// ground: with mirror-image motions they stood up in 32 and 49 of 50 seeds (42 and 40 with the
/// offset).
fn terrain(seed: u64, amplitude_m: f64) -> (Array2<f32>, (f64, f64)) {
    let cells = (TERRAIN_SIZE_M / TERRAIN_CELL_M).round() as usize;
    let blocks = cells / 2 + 1;
    let mut rng = SplitMix64::stream(seed, 0x007E_55A1);
    let block_heights: Vec<f32> = (0..blocks * blocks)
        .map(|_| (rng.uniform() * amplitude_m) as f32)
        .collect();
    let heights = Array2::from_fn(cells + 1, cells + 1, |i, j| {
        block_heights
            .get((i / 2) * blocks + j / 2)
            .copied()
            .unwrap_or(0.0)
    });
    let offset_m = (
        rng.uniform() * TERRAIN_BLOCK_M,
        rng.uniform() * TERRAIN_BLOCK_M,
    );
    (heights, offset_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The block pattern under the robot changes with the seed: over 400 seeds the offsets fill
    /// the block evenly in x and in y (each quarter gets 15–35 % of them).
    #[test]
    fn the_terrain_block_pattern_moves_with_the_seed() {
        let block_m = TERRAIN_BLOCK_M;
        let mut per_quarter = [[0u32; 4]; 2];
        for seed in 0..400 {
            let (_, (dx, dy)) = terrain(seed, 0.01);
            for (axis, offset_m) in [dx, dy].into_iter().enumerate() {
                assert!(
                    (0.0..block_m).contains(&offset_m),
                    "seed {seed}: offset {offset_m} m"
                );
                per_quarter[axis][(offset_m / block_m * 4.0) as usize] += 1;
            }
        }
        for counts in per_quarter {
            assert!(
                counts.iter().all(|&n| (60..=140).contains(&n)),
                "{counts:?}"
            );
        }
    }
}
