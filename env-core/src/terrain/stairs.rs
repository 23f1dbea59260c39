//! Stepped ground: its configuration, its exact geometry and its step colliders.
//!
//! A flight of `step_count` steps runs along one world axis (+x for the stairs
//! task, +y in the course). Along that axis, measured from the stairs' origin,
//! step k (0-based) covers `[start_m + k * tread, start_m + (k + 1) * tread]`
//! and its top is at `(k + 1) * rise`; the last step continues for
//! `top_length_m` as the landing, at the top height `step_count * rise`.
//! Across the axis the stairs are `width_m` wide, centred on the origin.

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::{terrain_groups, GROUND_HALF_SIZE_M, GROUND_THICKNESS_M};
use crate::error::{CoreError, Result};
use crate::validate::{field_name, require_non_negative, require_positive};

/// Largest step rise in m that a config may ask for (5x the paper's 20 mm).
pub const MAX_STEP_RISE_M: f64 = 0.1;
/// Largest number of steps in one flight.
pub const MAX_STEP_COUNT: usize = 100;

/// Length in m by which each step's box runs on into the next one (hidden there).
const STEP_OVERLAP_M: f64 = 1e-3;

/// A flight of steps (paper section 4, Table 2: "climb 1600 mm, steps up to 20 mm").
///
/// `start_m`, `step_tread_m` and `top_length_m` are measured along the direction
/// the stairs rise, `width_m` across it. The defaults below are those of
/// `StairsConfig::default()`; the task files set every field (`configs/tasks/
/// stairs.toml` puts the first riser at 0.3 m, `course.toml` at 0.25 m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StairsConfig {
    /// Distance in m from the stairs' origin to the first riser, >= 0 (default
    /// `0.35`: clear of the standing robot, whose feet reach 0.21 m ahead).
    pub start_m: f64,
    /// Rise of every step in m, in (0, 0.1] (default `0.02`, the paper's "up to 20 mm").
    pub step_rise_m: f64,
    /// Tread depth in m, > 0 (default `0.2`).
    pub step_tread_m: f64,
    /// Number of steps, in [1, 100] (default `8`: 8 x 0.2 m = Table 2's 1600 mm).
    pub step_count: usize,
    /// Width in m across the direction of travel, > 0 (default `1.0`).
    pub width_m: f64,
    /// Length in m of the flat landing after the last step, >= 0 (default `0.5`).
    pub top_length_m: f64,
    /// Per-episode random rise `[lo, hi]` in m, each in (0, 0.1], lo <= hi, drawn
    /// uniformly by [`super::Terrain::randomize`] (default: absent, the rise stays
    /// `step_rise_m`). The terrain is built with `step_rise_m` until the first draw.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rise_range_m: Option<[f64; 2]>,
    /// Per-episode random number of steps `[lo, hi]`, integers in [1, 100],
    /// lo <= hi, drawn uniformly by [`super::Terrain::randomize_layout`]
    /// (default: absent, `step_count` steps). `hi` step colliders are built;
    /// those beyond the drawn count lie parked under the ground.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_count_range: Option<[usize; 2]>,
    /// Per-episode random tread `[lo, hi]` in m, each > 0, lo <= hi, drawn
    /// uniformly by [`super::Terrain::randomize_layout`] (default: absent,
    /// `step_tread_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_tread_range_m: Option<[f64; 2]>,
}

impl Default for StairsConfig {
    fn default() -> Self {
        StairsConfig {
            start_m: 0.35,
            step_rise_m: 0.02,
            step_tread_m: 0.2,
            step_count: 8,
            width_m: 1.0,
            top_length_m: 0.5,
            rise_range_m: None,
            step_count_range: None,
            step_tread_range_m: None,
        }
    }
}

impl StairsConfig {
    /// Checks every field's range; errors name the field as `prefix.field`.
    ///
    /// Also checks that stairs whose origin lies on the ground's centre line fit
    /// on the 40 m ground square.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let field = |name: &str| field_name(prefix, name);
        require_non_negative(&field("start_m"), self.start_m, "m")?;
        require_rise(&field("step_rise_m"), self.step_rise_m)?;
        require_positive(&field("step_tread_m"), self.step_tread_m, "m")?;
        if !(1..=MAX_STEP_COUNT).contains(&self.step_count) {
            return Err(CoreError::config(
                field("step_count"),
                format!("must be in [1, {MAX_STEP_COUNT}] (got {})", self.step_count),
            ));
        }
        require_positive(&field("width_m"), self.width_m, "m")?;
        require_non_negative(&field("top_length_m"), self.top_length_m, "m")?;
        if let Some([lo, hi]) = self.rise_range_m {
            let name = field("rise_range_m");
            require_rise(&name, lo)?;
            require_rise(&name, hi)?;
            require_ordered(&name, lo, hi)?;
        }
        if let Some([lo, hi]) = self.step_count_range {
            let name = field("step_count_range");
            if lo < 1 || hi > MAX_STEP_COUNT {
                return Err(CoreError::config(
                    name,
                    format!("must be integers in [1, {MAX_STEP_COUNT}] (got [{lo}, {hi}])"),
                ));
            }
            require_ordered(&name, lo as f64, hi as f64)?;
        }
        if let Some([lo, hi]) = self.step_tread_range_m {
            let name = field("step_tread_range_m");
            require_positive(&name, lo, "m")?;
            require_positive(&name, hi, "m")?;
            require_ordered(&name, lo, hi)?;
        }
        let end = self.longest_m();
        if end > GROUND_HALF_SIZE_M as f64 {
            return Err(CoreError::config(
                whole(prefix),
                format!(
                    "the stairs end {end} m from their origin \
                     (start_m + step_count * step_tread_m + top_length_m), \
                     beyond the ground's {GROUND_HALF_SIZE_M} m half size"
                ),
            ));
        }
        if self.width_m / 2.0 > GROUND_HALF_SIZE_M as f64 {
            return Err(CoreError::config(
                field("width_m"),
                format!(
                    "must be <= {} m, the ground's size (got {})",
                    2.0 * GROUND_HALF_SIZE_M,
                    self.width_m
                ),
            ));
        }
        Ok(())
    }

    /// Distance in m from the stairs' origin to the far end of the landing.
    #[cfg(test)]
    pub(crate) fn length_m(&self) -> f64 {
        self.start_m + self.step_count as f64 * self.step_tread_m + self.top_length_m
    }

    /// The most steps any episode has (`step_count_range`'s hi, or `step_count`).
    pub(crate) fn max_step_count(&self) -> usize {
        self.step_count_range
            .map_or(self.step_count, |[_, hi]| hi.max(self.step_count))
    }

    /// [`Self::length_m`] of the longest flight any episode draws.
    pub(crate) fn longest_m(&self) -> f64 {
        let tread = self
            .step_tread_range_m
            .map_or(self.step_tread_m, |[_, hi]| hi);
        let tread = tread.max(self.step_tread_m);
        self.start_m + self.max_step_count() as f64 * tread + self.top_length_m
    }
}

/// Err unless the range `[lo, hi]` has lo <= hi.
pub(crate) fn require_ordered(field: &str, lo: f64, hi: f64) -> Result<()> {
    if lo <= hi {
        return Ok(());
    }
    Err(CoreError::config(
        field,
        format!("must be [lo, hi] with lo <= hi (got [{lo}, {hi}])"),
    ))
}

/// The name of the whole stairs section in errors about several fields.
pub(crate) fn whole(prefix: &str) -> String {
    if prefix.is_empty() {
        "stairs".to_owned()
    } else {
        prefix.to_owned()
    }
}

/// Err unless `value` is a rise in (0, [`MAX_STEP_RISE_M`]] m.
fn require_rise(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 && value <= MAX_STEP_RISE_M {
        return Ok(());
    }
    Err(CoreError::config(
        field,
        format!("must be > 0 m and <= {MAX_STEP_RISE_M} m (got {value})"),
    ))
}

/// The world axis along which a flight of stairs rises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub(crate) enum StairsAxis {
    /// Rising along +x, the width along y (the stairs task).
    PlusX,
    /// Rising along +y, the width along x (the course, after the left turn):
    /// the `PlusX` stairs turned 90 deg about z.
    PlusY,
}

/// The exact shape of one flight of stairs in the world.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct StairsGeometry {
    /// World (x, y) in m from which `start_m` is measured; the width is centred on it.
    pub origin_m: [f64; 2],
    pub axis: StairsAxis,
    pub start_m: f64,
    pub tread_m: f64,
    pub count: usize,
    pub width_m: f64,
    pub top_length_m: f64,
    /// The rise currently built, m.
    pub rise_m: f64,
    /// The flight turned counter-clockwise about `origin_m` from `axis`, rad
    /// (0 as built; a randomised corner angle turns it).
    pub turn_rad: f64,
}

impl StairsGeometry {
    /// The geometry of `config` placed at `origin_m`, rising along `axis`.
    pub fn new(config: &StairsConfig, origin_m: [f64; 2], axis: StairsAxis) -> Self {
        StairsGeometry {
            origin_m,
            axis,
            start_m: config.start_m,
            tread_m: config.step_tread_m,
            count: config.step_count,
            width_m: config.width_m,
            top_length_m: config.top_length_m,
            rise_m: config.step_rise_m,
            turn_rad: 0.0,
        }
    }

    /// Distance in m from the first riser to the landing's far end.
    pub fn flight_length_m(&self) -> f64 {
        self.count as f64 * self.tread_m + self.top_length_m
    }

    /// Height in m of the landing, `count * rise`.
    pub fn top_height_m(&self) -> f64 {
        self.count as f64 * self.rise_m
    }

    /// Direction in which the flight rises, rad from +x (its axis, turned).
    pub fn rise_direction_rad(&self) -> f64 {
        let base = match self.axis {
            StairsAxis::PlusX => 0.0,
            StairsAxis::PlusY => std::f64::consts::FRAC_PI_2,
        };
        base + self.turn_rad
    }

    /// World (x, y) in m of the landing's middle: where a climb ends.
    pub fn landing_middle_m(&self) -> [f64; 2] {
        let along = self.start_m + self.count as f64 * self.tread_m + self.top_length_m / 2.0;
        let (sin, cos) = self.rise_direction_rad().sin_cos();
        [
            self.origin_m[0] + along * cos,
            self.origin_m[1] + along * sin,
        ]
    }

    /// (along, across) in m: world (x, y) in the stairs' own frame.
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        // Undo the turn first; at no turn this is exact (x 1, + 0).
        let (sin, cos) = self.turn_rad.sin_cos();
        let (ex, ey) = (x - self.origin_m[0], y - self.origin_m[1]);
        let (dx, dy) = (cos * ex + sin * ey, -sin * ex + cos * ey);
        match self.axis {
            StairsAxis::PlusX => (dx, dy),
            StairsAxis::PlusY => (dy, -dx),
        }
    }

    /// Top in m of the stairs at world (x, y), `None` off their footprint.
    ///
    /// Within rounding (about 1e-6 m) of a riser or an edge either side's
    /// height may come out, as from a ray cast against the f32 colliders.
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        let (along, across) = self.local(x, y);
        let s = along - self.start_m;
        let length = self.count as f64 * self.tread_m + self.top_length_m;
        if self.count == 0 || across.abs() > self.width_m / 2.0 || s < 0.0 || s > length {
            return None;
        }
        let k = ((s / self.tread_m).floor() as usize).min(self.count - 1);
        Some((k + 1) as f64 * self.rise_m)
    }

    /// Pose and half extents of step k's box: it spans the tread (the last step
    /// also the landing) and reaches from the bottom of the ground slab up to
    /// `(k + 1) * rise`, so every box is at least the slab's thickness deep and
    /// no foot can tunnel through it.
    ///
    /// All but the last box run [`STEP_OVERLAP_M`] on into the next, taller
    /// box, where they are hidden: in f32, abutting boxes could leave a hair's
    /// gap at a riser through which a ray would reach the ground below.
    fn step_box(&self, k: usize) -> (Vector, Vector) {
        if k >= self.count {
            return self.parked_box();
        }
        let s0 = self.start_m + k as f64 * self.tread_m;
        let mut s1 = s0 + self.tread_m;
        if k + 1 == self.count {
            s1 += self.top_length_m;
        } else {
            s1 += STEP_OVERLAP_M.min(self.tread_m / 2.0);
        }
        let top = (k + 1) as f64 * self.rise_m;
        let bottom = -(GROUND_THICKNESS_M as f64);
        let centre_along = (s0 + s1) / 2.0;
        let half_along = (s1 - s0) / 2.0;
        let half_across = self.width_m / 2.0;
        let centre_z = (top + bottom) / 2.0;
        let half_z = (top - bottom) / 2.0;
        let [ox, oy] = self.origin_m;
        let (centre, half) = match self.axis {
            StairsAxis::PlusX => ([centre_along, 0.0], [half_along, half_across, half_z]),
            StairsAxis::PlusY => ([0.0, centre_along], [half_across, half_along, half_z]),
        };
        // Turned about the origin; at no turn this is exact (x 1, - 0).
        let (sin, cos) = self.turn_rad.sin_cos();
        let [cx, cy] = centre;
        let centre = [
            ox + (cos * cx - sin * cy),
            oy + (sin * cx + cos * cy),
            centre_z,
        ];
        (to_vector(centre), to_vector(half))
    }

    /// A step collider not in use this episode: a 1 mm cube 1 m below the
    /// ground slab, which neither a foot nor a downward ray from above reaches.
    fn parked_box(&self) -> (Vector, Vector) {
        let [ox, oy] = self.origin_m;
        let z = -(GROUND_THICKNESS_M as f64) - 1.0;
        (to_vector([ox, oy, z]), to_vector([5e-4; 3]))
    }

    /// The boxes' rotation: the turn about z (identity at no turn).
    fn rotation(&self) -> Rotation {
        Rotation::from_rotation_z(self.turn_rad as Real)
    }

    /// `n` fixed cuboid colliders, standalone (no parent body, which rapier
    /// treats as fixed), inserted into `world`: one per step, then parked ones
    /// (for episodes with more steps); handles in step order.
    pub fn insert_colliders(
        &self,
        world: &mut PhysicsWorld,
        friction: f64,
        n: usize,
    ) -> Vec<ColliderHandle> {
        debug_assert!(n >= self.count && self.turn_rad == 0.0);
        (0..n)
            .map(|k| {
                let (centre, half) = self.step_box(k);
                let collider = ColliderBuilder::cuboid(half.x, half.y, half.z)
                    .translation(centre)
                    .friction(friction as Real)
                    .collision_groups(terrain_groups());
                world.insert_collider(collider, None)
            })
            .collect()
    }

    /// Moves and resizes the step colliders `handles` (from
    /// [`Self::insert_colliders`]) to this geometry, and refreshes their leaves
    /// in the broad phase so scene queries see them at once.
    /// Steps beyond `count` are parked.
    pub fn update_colliders(&self, world: &mut PhysicsWorld, handles: &[ColliderHandle]) {
        debug_assert!(handles.len() >= self.count);
        let PhysicsWorld {
            integration_parameters,
            broad_phase,
            bodies,
            colliders,
            ..
        } = world;
        for (k, &handle) in handles.iter().enumerate() {
            let Some(collider) = colliders.get_mut(handle) else {
                debug_assert!(false, "step collider {handle:?} is not in this world");
                continue;
            };
            let (centre, half) = self.step_box(k);
            collider.set_shape(SharedShape::cuboid(half.x, half.y, half.z));
            collider.set_position(Pose::from_parts(centre, self.rotation()));
            let aabb = collider.compute_broad_phase_aabb(integration_parameters, bodies);
            broad_phase.set_aabb(integration_parameters, handle, aabb);
        }
    }
}

fn to_vector(a: [f64; 3]) -> Vector {
    Vector::new(a[0] as Real, a[1] as Real, a[2] as Real)
}

#[cfg(test)]
#[path = "stairs_tests.rs"]
mod tests;
