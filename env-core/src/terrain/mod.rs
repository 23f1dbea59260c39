//! Terrains as fixed rapier colliders: flat ground (the straight road and the
//! turn pad), stairs, and the paper's course (Figure 1, Table 2).
//!
//! Every terrain is a 40 m square ground slab with its top at z = 0, plus, for
//! stairs, one fixed cuboid per step (a heightfield cannot make vertical
//! risers). [`Terrain::build`] makes a new world holding the terrain, into which
//! [`crate::physics::Hexapod::new`] then inserts the robot; [`Terrain`]
//! keeps the geometry, so [`Terrain::height_at`] is exact and needs no world,
//! while [`ground_height_by_ray`] asks the colliders themselves.
//!
//! ```
//! use env_core::terrain::{ground_height_by_ray, StairsConfig, Terrain, TerrainConfig};
//! let (world, terrain) = Terrain::build(&TerrainConfig::Stairs(StairsConfig::default()), 0.7);
//! let on_step_two = (0.35 + 0.3, 0.0);
//! assert!((terrain.height_at(on_step_two.0, on_step_two.1) - 0.04).abs() < 1e-12);
//! let by_ray = ground_height_by_ray(&world, on_step_two.0, on_step_two.1, 1.0).unwrap();
//! assert!((by_ray - 0.04).abs() < 1e-4);
//! ```

mod config;
mod course;
mod layout;
mod stairs;
#[cfg(test)]
mod tests;

use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::prelude::*;

pub use config::TerrainConfig;
pub use course::CourseConfig;
pub(crate) use layout::uniform;
pub use layout::{at_level, LayoutChange};
pub use stairs::{StairsConfig, MAX_STEP_COUNT, MAX_STEP_RISE_M};

use layout::LayoutRanges;
use stairs::StairsGeometry;

/// Collision group of every robot collider (body and feet).
pub const ROBOT_GROUP: Group = Group::GROUP_1;
/// Collision group of every terrain collider.
pub const TERRAIN_GROUP: Group = Group::GROUP_2;

/// Half extent in m of the flat ground square: room for any 80 s walk.
const GROUND_HALF_SIZE_M: Real = 20.0;
/// Ground slab thickness in m (thick, so no foot can tunnel through).
const GROUND_THICKNESS_M: Real = 0.2;
/// Longest ray, in m, that [`ground_height_by_ray`] casts.
const RAY_LENGTH_M: Real = 10.0;

/// Terrain colliders are in [`TERRAIN_GROUP`] and collide with the robot only.
fn terrain_groups() -> InteractionGroups {
    InteractionGroups::new(TERRAIN_GROUP, ROBOT_GROUP, InteractionTestMode::And)
}

/// The built terrain: its geometry (for analytic heights) and the handles of its step colliders.
///
/// It describes the colliders of the world [`Terrain::build`] returned, and of
/// any world whose collider set was cloned from that one (handles are kept).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Terrain {
    /// The ground slab's collider.
    ground: ColliderHandle,
    /// The steps, if any.
    stairs: Option<BuiltStairs>,
}

/// Stairs as built: geometry, one collider per step (as many as any episode
/// has: those beyond this episode's count are parked), and the random ranges.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct BuiltStairs {
    geometry: StairsGeometry,
    colliders: Vec<ColliderHandle>,
    rise_range_m: Option<[f64; 2]>,
    layout: LayoutRanges,
}

impl Terrain {
    /// A new world holding this terrain (flat ground everywhere plus the steps).
    /// `friction` is the Coulomb coefficient.
    ///
    /// `config` should have passed [`TerrainConfig::validate`]. The world's scene
    /// queries work at once: this runs rapier's collision detection once (the
    /// world holds only fixed colliders, so that changes nothing else). The
    /// world keeps rapier's default gravity and time step; the robot's builder
    /// sets both.
    pub fn build(config: &TerrainConfig, friction: f64) -> (PhysicsWorld, Terrain) {
        debug_assert!(config.validate("terrain").is_ok(), "{config:?}");
        let mut world = PhysicsWorld::default();
        let ground = insert_ground(&mut world, friction);
        let n = config.max_step_count();
        let stairs = config
            .stairs_geometry()
            .map(|(geometry, rise_range_m, layout)| BuiltStairs {
                colliders: geometry.insert_colliders(&mut world, friction, n),
                geometry,
                rise_range_m,
                layout,
            });
        world.detect_collisions(&(), &());
        (world, Terrain { ground, stairs })
    }

    /// Exact ground height in m at world (x, y): the top of whatever step is
    /// there, 0 on flat ground. Within rounding (about 1e-6 m) of a riser or a
    /// side edge, either side's height may come out.
    ///
    /// Beyond the ground square (|x| or |y| > 20 m) there is nothing, yet this
    /// still returns 0.
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.stairs
            .as_ref()
            .and_then(|s| s.geometry.height_at(x, y))
            .unwrap_or(0.0)
    }

    /// The rise in m currently built (None for terrain without steps).
    pub fn step_rise_m(&self) -> Option<f64> {
        self.stairs.as_ref().map(|s| s.geometry.rise_m)
    }

    /// Height in m of the top of the stepped section (rise * count), None without steps.
    pub fn top_height_m(&self) -> Option<f64> {
        self.stairs.as_ref().map(|s| s.geometry.top_height_m())
    }

    /// World (x, y) in m of this episode's landing's middle, None without steps.
    pub fn landing_middle_m(&self) -> Option<[f64; 2]> {
        self.stairs.as_ref().map(|s| s.geometry.landing_middle_m())
    }

    /// This episode's step colliders, in step order (empty without steps);
    /// the last one carries the landing. Parked ones (beyond a drawn step
    /// count) are not listed.
    pub fn step_colliders(&self) -> &[ColliderHandle] {
        self.stairs
            .as_ref()
            .map_or(&[], |s| &s.colliders[..s.geometry.count])
    }

    /// This episode's stairs: origin (x, y) in m, direction of rise in rad
    /// from +x, tread in m and step count; None without steps.
    pub fn stairs_layout(&self) -> Option<([f64; 2], f64, f64, usize)> {
        self.stairs.as_ref().map(|s| {
            let g = &s.geometry;
            (g.origin_m, g.rise_direction_rad(), g.tread_m, g.count)
        })
    }

    /// The ground slab's collider.
    pub fn ground_collider(&self) -> ColliderHandle {
        self.ground
    }

    /// Per-episode randomisation: if the config has `rise_range_m`, draw a new
    /// rise uniformly from it (one `random_range` draw per call, none if lo ==
    /// hi) and move/resize
    /// the step colliders in `world` in place (no rebuild), keeping
    /// [`Terrain::height_at`] consistent. No-op otherwise (no draw either).
    ///
    /// `world` must hold this terrain's colliders (the world from
    /// [`Terrain::build`], with or without the robot added, or a clone of its
    /// sets). The steps' broad-phase leaves are refreshed here, so
    /// [`ground_height_by_ray`] sees the new steps at once; the next physics
    /// step picks up the change like any user edit. The robot is not moved:
    /// randomise before placing it, or keep it clear of the steps.
    ///
    /// At a curriculum `level` below 1 the rise moves toward the range's low
    /// end ([`at_level`]).
    pub fn randomize(&mut self, world: &mut PhysicsWorld, rng: &mut impl rand::Rng, level: f64) {
        let Some(stairs) = self.stairs.as_mut() else {
            return;
        };
        let Some([lo, hi]) = stairs.rise_range_m else {
            return;
        };
        stairs.geometry.rise_m = at_level(uniform(rng, [lo, hi]), lo, level);
        stairs.geometry.update_colliders(world, &stairs.colliders);
    }

    /// Per-episode layout: if the config has any of `straight_length_range_m`,
    /// `corner_angle_range_rad`, `stairs.step_count_range` or
    /// `stairs.step_tread_range_m`, draws them (in that order, each only if
    /// set and lo < hi) and moves the step colliders in `world` there, as
    /// [`Terrain::randomize`] does. Returns how the layout changed, for the
    /// task's route and headings; None (and no draw) without such ranges.
    ///
    /// Call it on the configured layout, once per episode (after a reset's clone).
    pub fn randomize_layout(
        &mut self,
        world: &mut PhysicsWorld,
        rng: &mut impl rand::Rng,
        level: f64,
    ) -> Option<LayoutChange> {
        let stairs = self.stairs.as_mut().filter(|s| s.layout.is_active())?;
        let change = stairs.layout.draw(&mut stairs.geometry, rng, level);
        stairs.geometry.update_colliders(world, &stairs.colliders);
        Some(change)
    }
}

/// The ground slab, its top face at z = 0.
fn insert_ground(world: &mut PhysicsWorld, friction: f64) -> ColliderHandle {
    let half = GROUND_THICKNESS_M / 2.0;
    let collider = ColliderBuilder::cuboid(GROUND_HALF_SIZE_M, GROUND_HALF_SIZE_M, half)
        .translation(Vector::new(0.0, 0.0, -half))
        .friction(friction as Real)
        .collision_groups(terrain_groups());
    world.insert(RigidBodyBuilder::fixed(), collider).1
}

/// A new world holding flat ground whose top face is at z = 0
/// ([`Terrain::build`] of [`TerrainConfig::Flat`]).
///
/// The ground's friction coefficient equals the foot's and is combined by
/// `Average`, so the foot's value (set per contact by the friction hook) is
/// what applies.
pub fn flat_ground(friction: f64) -> PhysicsWorld {
    Terrain::build(&TerrainConfig::Flat, friction).0
}

/// Ground height in m below (x, y) by a downward ray cast against terrain
/// colliders only (members of [`TERRAIN_GROUP`]), starting at `from_z` m;
/// None if nothing is hit within 10 m.
///
/// Start above the terrain: a ray starting inside a step reports `from_z`.
/// The cast uses rapier's broad-phase tree, which [`Terrain::build`],
/// [`Terrain::randomize`] and every physics step keep current. A caller that
/// moves or resizes terrain colliders itself must, before casting, either step
/// the world or refresh each changed collider's leaf with
/// `world.broad_phase.set_aabb(&params, handle, collider.compute_broad_phase_aabb(&params, &world.bodies))`.
/// (`world.detect_collisions` also refreshes it, but in a world holding a
/// newly inserted robot it would keep the robot out of rapier's islands.)
pub fn ground_height_by_ray(world: &PhysicsWorld, x: f64, y: f64, from_z: f64) -> Option<f64> {
    let origin = Vector::new(x as Real, y as Real, from_z as Real);
    let ray = Ray::new(origin, Vector::NEG_Z);
    // Pass colliders whose membership meets TERRAIN_GROUP and whose filter lets the robot in.
    let query = InteractionGroups::new(ROBOT_GROUP, TERRAIN_GROUP, InteractionTestMode::And);
    let filter = QueryFilter::default().groups(query);
    world
        .cast_ray(&ray, RAY_LENGTH_M, true, filter)
        .map(|(_, toi)| (origin.z - toi) as f64)
}

/// How far `shape` at `pose` (world frame) can move straight down before it
/// touches a terrain collider, m (0 if it touches or penetrates one already);
/// None if it meets nothing within `max_m`. The same scene query as
/// [`ground_height_by_ray`], with the same need for current terrain leaves.
pub fn drop_to_terrain_m(
    world: &PhysicsWorld,
    shape: &dyn Shape,
    pose: &Pose,
    max_m: f64,
) -> Option<f64> {
    let query = InteractionGroups::new(ROBOT_GROUP, TERRAIN_GROUP, InteractionTestMode::And);
    let filter = QueryFilter::default().groups(query);
    let options = ShapeCastOptions {
        max_time_of_impact: max_m as Real,
        stop_at_penetration: true,
        ..Default::default()
    };
    world
        .cast_shape(pose, Vector::NEG_Z, shape, options, filter)
        .map(|(_, hit)| hit.time_of_impact as f64)
}
