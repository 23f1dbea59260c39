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
            if lo > hi {
                return Err(CoreError::config(
                    name,
                    format!("must be [lo, hi] with lo <= hi (got [{lo}, {hi}])"),
                ));
            }
        }
        let end = self.length_m();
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
    pub(crate) fn length_m(&self) -> f64 {
        self.start_m + self.step_count as f64 * self.step_tread_m + self.top_length_m
    }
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StairsAxis {
    /// Rising along +x, the width along y (the stairs task).
    PlusX,
    /// Rising along +y, the width along x (the course, after the left turn):
    /// the `PlusX` stairs turned 90 deg about z.
    PlusY,
}

/// The exact shape of one flight of stairs in the world.
#[derive(Clone, Debug, PartialEq)]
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
        }
    }

    /// Height in m of the landing, `count * rise`.
    pub fn top_height_m(&self) -> f64 {
        self.count as f64 * self.rise_m
    }

    /// (along, across) in m: world (x, y) in the stairs' own frame.
    fn local(&self, x: f64, y: f64) -> (f64, f64) {
        let dx = x - self.origin_m[0];
        let dy = y - self.origin_m[1];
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
            StairsAxis::PlusX => (
                [ox + centre_along, oy, centre_z],
                [half_along, half_across, half_z],
            ),
            StairsAxis::PlusY => (
                [ox, oy + centre_along, centre_z],
                [half_across, half_along, half_z],
            ),
        };
        let v = |a: [f64; 3]| Vector::new(a[0] as Real, a[1] as Real, a[2] as Real);
        (v(centre), v(half))
    }

    /// One fixed cuboid collider per step, standalone (no parent body, which
    /// rapier treats as fixed), inserted into `world`; handles in step order.
    pub fn insert_colliders(&self, world: &mut PhysicsWorld, friction: f64) -> Vec<ColliderHandle> {
        (0..self.count)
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
    pub fn update_colliders(&self, world: &mut PhysicsWorld, handles: &[ColliderHandle]) {
        debug_assert_eq!(handles.len(), self.count);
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
            collider.set_translation(centre);
            let aabb = collider.compute_broad_phase_aabb(integration_parameters, bodies);
            broad_phase.set_aabb(integration_parameters, handle, aabb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry(axis: StairsAxis) -> StairsGeometry {
        StairsGeometry::new(&StairsConfig::default(), [1.0, -2.0], axis)
    }

    #[test]
    fn defaults_match_table_2() {
        let c = StairsConfig::default();
        assert_eq!(c.step_count as f64 * c.step_tread_m, 1.6);
        assert_eq!(c.step_rise_m, 0.02);
        assert!(c.validate("terrain").is_ok());
    }

    #[test]
    fn height_steps_up_by_one_rise_per_tread() {
        let g = geometry(StairsAxis::PlusX);
        let x0 = 1.0 + 0.35;
        assert_eq!(g.height_at(x0 - 1e-6, -2.0), None);
        for k in 0..8 {
            let mid = x0 + (k as f64 + 0.5) * 0.2;
            let h = g.height_at(mid, -2.0).unwrap();
            assert!((h - 0.02 * (k + 1) as f64).abs() < 1e-12, "step {k}: {h}");
        }
        let landing = x0 + 1.6 + 0.25;
        assert!((g.height_at(landing, -2.0).unwrap() - 0.16).abs() < 1e-12);
        assert_eq!(g.height_at(x0 + 2.1 + 1e-6, -2.0), None);
        assert_eq!(g.height_at(x0 + 0.1, -2.0 + 0.5 + 1e-6), None);
        assert!((g.top_height_m() - 0.16).abs() < 1e-12);
    }

    #[test]
    fn turned_stairs_rise_along_y() {
        let g = geometry(StairsAxis::PlusY);
        let y0 = -2.0 + 0.35;
        assert_eq!(g.height_at(1.0, y0 - 0.01), None);
        assert!((g.height_at(1.0, y0 + 0.01).unwrap() - 0.02).abs() < 1e-12);
        assert!((g.height_at(1.4, y0 + 0.21).unwrap() - 0.04).abs() < 1e-12);
        assert_eq!(g.height_at(1.51, y0 + 0.21), None);
        assert_eq!(g.height_at(0.49, y0 + 0.21), None);
    }

    #[test]
    fn step_boxes_cover_the_treads_and_reach_below_the_ground() {
        let g = geometry(StairsAxis::PlusX);
        let mut along_end = 1.0 + 0.35;
        for k in 0..8 {
            let (c, h) = g.step_box(k);
            assert!((c.x - h.x - along_end as f32).abs() < 1e-6);
            along_end = (c.x + h.x) as f64 - if k < 7 { STEP_OVERLAP_M } else { 0.0 };
            assert!((c.z + h.z - 0.02 * (k + 1) as f32).abs() < 1e-6);
            assert!((c.z - h.z + GROUND_THICKNESS_M).abs() < 1e-6);
            assert!((c.y + 2.0).abs() < 1e-6 && (h.y - 0.5).abs() < 1e-6);
        }
        assert!((along_end - (1.0 + 0.35 + 1.6 + 0.5)).abs() < 1e-6);
    }

    #[test]
    fn validate_names_the_field() {
        let err = |f: fn(&mut StairsConfig)| {
            let mut c = StairsConfig::default();
            f(&mut c);
            c.validate("terrain").unwrap_err().to_string()
        };
        type Change = fn(&mut StairsConfig);
        let cases: [(Change, &str); 12] = [
            (|c| c.start_m = -0.1, "terrain.start_m: must be >= 0"),
            (|c| c.step_rise_m = 0.0, "terrain.step_rise_m: must be > 0"),
            (|c| c.step_rise_m = 0.11, "terrain.step_rise_m: must be > 0"),
            (|c| c.step_rise_m = f64::NAN, "terrain.step_rise_m: must be"),
            (
                |c| c.step_tread_m = 0.0,
                "terrain.step_tread_m: must be > 0",
            ),
            (
                |c| c.step_count = 0,
                "terrain.step_count: must be in [1, 100]",
            ),
            (
                |c| c.step_count = 101,
                "terrain.step_count: must be in [1, 100]",
            ),
            (|c| c.width_m = -1.0, "terrain.width_m: must be > 0"),
            (
                |c| c.top_length_m = -0.5,
                "terrain.top_length_m: must be >= 0",
            ),
            (
                |c| c.rise_range_m = Some([0.0, 0.02]),
                "terrain.rise_range_m: must be > 0",
            ),
            (
                |c| c.rise_range_m = Some([0.03, 0.01]),
                "terrain.rise_range_m: must be [lo, hi] with lo <= hi",
            ),
            (|c| c.step_tread_m = 3.0, "terrain: the stairs end"),
        ];
        for (change, expected) in cases {
            let message = err(change);
            assert!(message.starts_with(expected), "{message}");
        }
        let c = StairsConfig {
            rise_range_m: Some([0.01, 0.1]),
            ..Default::default()
        };
        assert!(c.validate("terrain").is_ok());
    }
}
