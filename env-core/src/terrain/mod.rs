//! Terrains as fixed rapier colliders: flat ground (the straight road and the
//! turn pad), stairs, and the paper's course (Figure 1, Table 2).
//!
//! Every terrain is a 40 m square ground slab with its top at z = 0, plus, for
//! stairs, one fixed cuboid per step (a heightfield cannot make vertical
//! risers). [`Terrain::build`] makes a new world holding the terrain, into which
//! [`crate::robot::model::Hexapod::new`] then inserts the robot; [`Terrain`]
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

mod course;
mod stairs;

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

pub use course::CourseConfig;
pub use stairs::{StairsConfig, MAX_STEP_COUNT, MAX_STEP_RISE_M};

use crate::error::Result;
use stairs::{StairsAxis, StairsGeometry};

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

/// What the robot walks on (the `[terrain]` table of a task config, chosen by `kind`).
///
/// Unknown keys are rejected for every kind, `flat` included (serde alone would
/// ignore keys beside the tag of a unit variant). Reading goes through a
/// table and then the variant's own fields ([`TryFrom<toml::Table>`]), so an
/// error names the key at fault (`terrain.step_rise_m: invalid type: ...`):
/// serde's internally tagged enums lose the key's path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    deny_unknown_fields,
    try_from = "toml::Table"
)]
pub enum TerrainConfig {
    /// Flat ground at z = 0: the straight road and the turn pad (`kind = "flat"`).
    Flat,
    /// Stepped ground ahead of the robot, rising along +x from the origin,
    /// centred on y = 0 (`kind = "stairs"`).
    Stairs(StairsConfig),
    /// The paper's Figure 1 / Table 2 course (`kind = "course"`).
    Course(CourseConfig),
}

/// A table that must be empty.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoFields {}

impl TryFrom<toml::Table> for TerrainConfig {
    type Error = String;

    /// Reads the table's fields as a TOML document of their own: the parser's
    /// error then points at the key, which the message names.
    fn try_from(mut table: toml::Table) -> std::result::Result<Self, String> {
        let kind = match table.remove("kind") {
            Some(toml::Value::String(kind)) => kind,
            Some(other) => return Err(format!("terrain.kind: expected a string, got {other}")),
            None => return Err("missing field `kind`".to_owned()),
        };
        let text = toml::to_string(&table).map_err(|e| e.to_string())?;
        let named = |e: toml::de::Error| match e.span().and_then(|span| key_at(&text, span.start)) {
            Some(key) => format!("terrain.{key}: {}", e.message().trim_end()),
            None => e.message().trim_end().to_owned(),
        };
        match kind.as_str() {
            "flat" => toml::from_str::<NoFields>(&text).map(|NoFields {}| TerrainConfig::Flat),
            "stairs" => toml::from_str(&text).map(TerrainConfig::Stairs),
            "course" => toml::from_str(&text).map(TerrainConfig::Course),
            other => {
                return Err(format!(
                    "unknown variant `{other}`, expected one of `flat`, `stairs`, `course`"
                ))
            }
        }
        .map_err(named)
    }
}

/// The dotted key whose value starts at byte `at` of a TOML document
/// (`stairs.step_rise_m` under a `[stairs]` header).
fn key_at(text: &str, at: usize) -> Option<String> {
    let before = text.get(..at)?;
    let line = before.rsplit('\n').next()?;
    let (key, _) = line.split_once('=')?;
    let header = before
        .lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix('[')?.strip_suffix(']'));
    let key = key.trim();
    Some(match header {
        Some(table) => format!("{table}.{key}"),
        None => key.to_owned(),
    })
}

impl TerrainConfig {
    /// Checks every field's range; errors name the field as `prefix.field`
    /// (`terrain.step_rise_m: must be > 0 m and <= 0.1 m (got 0.2)`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        match self {
            TerrainConfig::Flat => Ok(()),
            TerrainConfig::Stairs(stairs) => stairs.validate(prefix),
            TerrainConfig::Course(course) => course.validate(prefix),
        }
    }

    /// The steps' geometry, `None` for flat ground.
    fn stairs_geometry(&self) -> Option<(StairsGeometry, Option<[f64; 2]>)> {
        match self {
            TerrainConfig::Flat => None,
            TerrainConfig::Stairs(stairs) => Some((
                StairsGeometry::new(stairs, [0.0, 0.0], StairsAxis::PlusX),
                stairs.rise_range_m,
            )),
            TerrainConfig::Course(course) => {
                Some((course.stairs_geometry(), course.stairs.rise_range_m))
            }
        }
    }
}

/// The built terrain: its geometry (for analytic heights) and the handles of its step colliders.
///
/// It describes the colliders of the world [`Terrain::build`] returned, and of
/// any world whose collider set was cloned from that one (handles are kept).
#[derive(Clone, Debug)]
pub struct Terrain {
    /// The ground slab's collider.
    ground: ColliderHandle,
    /// The steps, if any.
    stairs: Option<BuiltStairs>,
}

/// Stairs as built: geometry, one collider per step, and the random-rise range.
#[derive(Clone, Debug)]
struct BuiltStairs {
    geometry: StairsGeometry,
    colliders: Vec<ColliderHandle>,
    rise_range_m: Option<[f64; 2]>,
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
        let stairs = config
            .stairs_geometry()
            .map(|(geometry, rise_range_m)| BuiltStairs {
                colliders: geometry.insert_colliders(&mut world, friction),
                geometry,
                rise_range_m,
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

    /// The step colliders, in step order (empty without steps); the last one
    /// carries the landing.
    pub fn step_colliders(&self) -> &[ColliderHandle] {
        self.stairs.as_ref().map_or(&[], |s| &s.colliders)
    }

    /// The ground slab's collider.
    pub fn ground_collider(&self) -> ColliderHandle {
        self.ground
    }

    /// Per-episode randomisation: if the config has `rise_range_m`, draw a new
    /// rise uniformly from it (one `random_range` draw per call) and move/resize
    /// the step colliders in `world` in place (no rebuild), keeping
    /// [`Terrain::height_at`] consistent. No-op otherwise (no draw either).
    ///
    /// `world` must hold this terrain's colliders (the world from
    /// [`Terrain::build`], with or without the robot added, or a clone of its
    /// sets). The steps' broad-phase leaves are refreshed here, so
    /// [`ground_height_by_ray`] sees the new steps at once; the next physics
    /// step picks up the change like any user edit. The robot is not moved:
    /// randomise before placing it, or keep it clear of the steps.
    pub fn randomize(&mut self, world: &mut PhysicsWorld, rng: &mut impl rand::Rng) {
        let Some(stairs) = self.stairs.as_mut() else {
            return;
        };
        let Some([lo, hi]) = stairs.rise_range_m else {
            return;
        };
        stairs.geometry.rise_m = rng.random_range(lo..=hi);
        stairs.geometry.update_colliders(world, &stairs.colliders);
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::SeedableRng;

    const TOLERANCE_M: f64 = 1e-4;

    fn stairs_config() -> TerrainConfig {
        TerrainConfig::Stairs(StairsConfig::default())
    }

    fn course_config() -> TerrainConfig {
        TerrainConfig::Course(CourseConfig::default())
    }

    fn with_range(config: TerrainConfig, range: [f64; 2]) -> TerrainConfig {
        match config {
            TerrainConfig::Stairs(mut s) => {
                s.rise_range_m = Some(range);
                TerrainConfig::Stairs(s)
            }
            TerrainConfig::Course(mut c) => {
                c.stairs.rise_range_m = Some(range);
                TerrainConfig::Course(c)
            }
            TerrainConfig::Flat => TerrainConfig::Flat,
        }
    }

    /// Points along the stairs' axis (at `across` m from their centre line) on
    /// every tread, 1 mm either side of every riser, on the landing and past its end.
    fn probe_offsets(s: &StairsConfig) -> Vec<f64> {
        let mut along = vec![0.0, s.start_m - 1e-3];
        for k in 0..=s.step_count {
            let riser = s.start_m + k as f64 * s.step_tread_m;
            along.extend([riser - 1e-3, riser + 1e-3, riser + s.step_tread_m / 2.0]);
        }
        let end = s.length_m();
        along.extend([end - 1e-3, end + 1e-3, end + 0.5]);
        along
    }

    /// World points over a flight's footprint and beside it.
    fn probe_points(config: &TerrainConfig) -> Vec<(f64, f64)> {
        // The course's stairs rise along +y from (straight_length_m, 0), their
        // left (across > 0) towards -x.
        let (s, course_x0) = match config {
            TerrainConfig::Stairs(s) => (s, None),
            TerrainConfig::Course(c) => (&c.stairs, Some(c.straight_length_m)),
            TerrainConfig::Flat => unreachable!(),
        };
        let half = s.width_m / 2.0;
        let mut points = Vec::new();
        for along in probe_offsets(s) {
            for across in [
                0.0,
                0.3,
                -half + 1e-3,
                half - 1e-3,
                half + 1e-3,
                -half - 0.2,
            ] {
                points.push(match course_x0 {
                    None => (along, across),
                    Some(x0) => (x0 - across, along),
                });
            }
        }
        points
    }

    fn assert_ray_matches_geometry(
        world: &PhysicsWorld,
        terrain: &Terrain,
        config: &TerrainConfig,
    ) {
        for (x, y) in probe_points(config) {
            let exact = terrain.height_at(x, y);
            let by_ray = ground_height_by_ray(world, x, y, 1.0).expect("ground below");
            assert!(
                (by_ray - exact).abs() < TOLERANCE_M,
                "at ({x}, {y}): ray {by_ray}, exact {exact}"
            );
        }
    }

    #[test]
    fn flat_ground_is_at_zero_everywhere() {
        let (world, terrain) = Terrain::build(&TerrainConfig::Flat, 0.7);
        assert!(terrain.step_colliders().is_empty());
        assert_eq!(terrain.step_rise_m(), None);
        assert_eq!(terrain.top_height_m(), None);
        for (x, y) in [(0.0, 0.0), (1.2, 0.4), (-19.9, 19.9)] {
            assert_eq!(terrain.height_at(x, y), 0.0);
            let h = ground_height_by_ray(&world, x, y, 0.5).unwrap();
            assert!(h.abs() < TOLERANCE_M, "{h}");
        }
        assert_eq!(ground_height_by_ray(&world, 25.0, 0.0, 0.5), None);
        assert_eq!(ground_height_by_ray(&world, 0.0, 0.0, 10.5), None);
    }

    #[test]
    fn stairs_height_matches_ray_casts() {
        let config = stairs_config();
        let (world, terrain) = Terrain::build(&config, 0.7);
        assert_ray_matches_geometry(&world, &terrain, &config);
    }

    #[test]
    fn course_height_matches_ray_casts() {
        let config = course_config();
        let (world, terrain) = Terrain::build(&config, 0.7);
        assert_ray_matches_geometry(&world, &terrain, &config);
    }

    #[test]
    fn stairs_geometry_count_rise_tread_top() {
        let (world, terrain) = Terrain::build(&stairs_config(), 0.7);
        assert_eq!(terrain.step_colliders().len(), 8);
        assert_eq!(terrain.step_rise_m(), Some(0.02));
        assert!((terrain.top_height_m().unwrap() - 0.16).abs() < 1e-12);
        for (k, &handle) in terrain.step_colliders().iter().enumerate() {
            let collider = &world.colliders[handle];
            assert_eq!(collider.collision_groups(), terrain_groups());
            assert!((collider.friction() - 0.7).abs() < 1e-6);
            let aabb = collider.compute_aabb();
            let x0 = 0.35 + 0.2 * k as f32;
            // All but the last run 1 mm on into the next step, hidden there.
            let x1 = if k == 7 {
                x0 + 0.2 + 0.5
            } else {
                x0 + 0.2 + 1e-3
            };
            assert!((aabb.mins.x - x0).abs() < 1e-5 && (aabb.maxs.x - x1).abs() < 1e-5);
            assert!((aabb.maxs.z - 0.02 * (k + 1) as f32).abs() < 1e-6);
            assert!((aabb.mins.z + GROUND_THICKNESS_M).abs() < 1e-6);
            assert!((aabb.mins.y + 0.5).abs() < 1e-6 && (aabb.maxs.y - 0.5).abs() < 1e-6);
        }
        // Climbing 1600 mm of treads gains rise * count.
        let gain = terrain.height_at(0.35 + 1.6 + 0.1, 0.0) - terrain.height_at(0.3, 0.0);
        assert!((gain - 0.16).abs() < 1e-12);
    }

    #[test]
    fn course_stairs_run_along_y_centred_on_road_end() {
        let (world, terrain) = Terrain::build(&course_config(), 0.7);
        assert_eq!(terrain.step_colliders().len(), 8);
        for (k, &handle) in terrain.step_colliders().iter().enumerate() {
            let aabb = world.colliders[handle].compute_aabb();
            let y0 = 0.35 + 0.2 * k as f32;
            assert!((aabb.mins.y - y0).abs() < 1e-5, "step {k}: {aabb:?}");
            assert!((aabb.mins.x - 0.7).abs() < 1e-5 && (aabb.maxs.x - 1.7).abs() < 1e-5);
            assert!((aabb.maxs.z - 0.02 * (k + 1) as f32).abs() < 1e-6);
        }
        // The road along +x is flat up to and past the corner.
        for x in [0.0, 0.6, 1.2, 1.5] {
            assert_eq!(terrain.height_at(x, 0.0), 0.0);
            assert!(ground_height_by_ray(&world, x, 0.0, 1.0).unwrap().abs() < TOLERANCE_M);
        }
    }

    #[test]
    fn randomize_draws_rise_in_range_and_moves_colliders() {
        for base in [stairs_config(), course_config()] {
            let config = with_range(base, [0.01, 0.04]);
            let (mut world, mut terrain) = Terrain::build(&config, 0.7);
            let mut rng = StdRng::seed_from_u64(7);
            let mut rises = Vec::new();
            for _ in 0..5 {
                terrain.randomize(&mut world, &mut rng);
                let rise = terrain.step_rise_m().unwrap();
                assert!((0.01..=0.04).contains(&rise), "{rise}");
                let top = terrain.top_height_m().unwrap();
                assert!((top - 8.0 * rise).abs() < 1e-12);
                assert_ray_matches_geometry(&world, &terrain, &config);
                rises.push(rise);
            }
            assert!(rises.windows(2).all(|w| w[0] != w[1]), "{rises:?}");
        }
    }

    #[test]
    fn randomize_is_deterministic_for_a_seed() {
        let config = with_range(stairs_config(), [0.005, 0.03]);
        let run = |seed: u64| {
            let (mut world, mut terrain) = Terrain::build(&config, 0.7);
            let mut rng = StdRng::seed_from_u64(seed);
            (0..4)
                .map(|_| {
                    terrain.randomize(&mut world, &mut rng);
                    let on_top = ground_height_by_ray(&world, 0.35 + 1.7, 0.0, 1.0).unwrap();
                    (terrain.step_rise_m().unwrap(), on_top)
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn randomize_without_range_is_a_no_op() {
        use rand::RngCore;
        for config in [TerrainConfig::Flat, stairs_config(), course_config()] {
            let (mut world, mut terrain) = Terrain::build(&config, 0.7);
            let before: Vec<_> = terrain
                .step_colliders()
                .iter()
                .map(|&h| world.colliders[h].compute_aabb())
                .collect();
            let mut rng = StdRng::seed_from_u64(1);
            terrain.randomize(&mut world, &mut rng);
            assert_eq!(
                terrain.step_rise_m(),
                config.stairs_geometry().map(|g| g.0.rise_m)
            );
            let after: Vec<_> = terrain
                .step_colliders()
                .iter()
                .map(|&h| world.colliders[h].compute_aabb())
                .collect();
            assert_eq!(before, after);
            // No draw was consumed.
            assert_eq!(rng.next_u64(), StdRng::seed_from_u64(1).next_u64());
        }
    }

    #[test]
    fn randomized_steps_collide_after_a_physics_step() {
        // A ball inserted before randomising (as the robot would be) still falls,
        // and comes to rest on the new top of step 3.
        let config = with_range(stairs_config(), [0.05, 0.05]);
        let (mut world, mut terrain) = Terrain::build(&config, 0.7);
        world.gravity = Vector::new(0.0, 0.0, -9.81);
        let x = 0.35 + 0.5;
        let body = RigidBodyBuilder::dynamic().translation(Vector::new(x as Real, 0.0, 0.3));
        let ball = ColliderBuilder::ball(0.02).collision_groups(InteractionGroups::new(
            ROBOT_GROUP,
            TERRAIN_GROUP,
            InteractionTestMode::And,
        ));
        let (handle, _) = world.insert(body, ball);
        terrain.randomize(&mut world, &mut StdRng::seed_from_u64(0));
        // The ray sees the new steps and ignores the ball above them.
        let by_ray = ground_height_by_ray(&world, x, 0.0, 1.0).unwrap();
        assert!((by_ray - 0.15).abs() < TOLERANCE_M, "{by_ray}");
        for _ in 0..120 {
            world.step();
        }
        let z = world.bodies[handle].translation().z as f64;
        assert!((z - 0.02 - 0.15).abs() < 2e-3, "ball at {z}");
        assert!((terrain.height_at(x, 0.0) - 0.15).abs() < 1e-12);
        // Now in the broad phase, the ball is still not terrain.
        let ball_x = world.bodies[handle].translation().x as f64;
        let by_ray = ground_height_by_ray(&world, ball_x, 0.0, 1.0).unwrap();
        assert!((by_ray - 0.15).abs() < TOLERANCE_M, "{by_ray}");
        assert!(world
            .cast_ray(
                &Ray::new(Vector::new(ball_x as Real, 0.0, 1.0), Vector::NEG_Z),
                10.0,
                true,
                QueryFilter::default()
            )
            .is_some_and(|(h, _)| world.colliders[h].parent() == Some(handle)));
    }

    #[test]
    fn validate_names_the_field() {
        let s = StairsConfig {
            step_rise_m: 0.2,
            ..Default::default()
        };
        let message = TerrainConfig::Stairs(s)
            .validate("terrain")
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "terrain.step_rise_m: must be > 0 m and <= 0.1 m (got 0.2)"
        );
        let mut c = CourseConfig::default();
        c.stairs.step_count = 0;
        let message = TerrainConfig::Course(c)
            .validate("terrain")
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "terrain.stairs.step_count: must be in [1, 100] (got 0)"
        );
        assert!(TerrainConfig::Flat.validate("terrain").is_ok());
    }

    fn parse(text: &str) -> std::result::Result<TerrainConfig, toml::de::Error> {
        toml::from_str(text)
    }

    #[test]
    fn toml_round_trip_of_each_kind() {
        let stairs = parse(
            "kind = \"stairs\"\nstart_m = 0.35\nstep_rise_m = 0.02\nstep_tread_m = 0.2\n\
             step_count = 8\nwidth_m = 1.0\ntop_length_m = 0.5\n",
        )
        .unwrap();
        assert_eq!(stairs, stairs_config());
        let course = parse(
            "kind = \"course\"\nstraight_length_m = 1.2\n[stairs]\nstart_m = 0.35\n\
             step_rise_m = 0.02\nstep_tread_m = 0.2\nstep_count = 8\nwidth_m = 1.0\n\
             top_length_m = 0.5\nrise_range_m = [0.01, 0.03]\n",
        )
        .unwrap();
        assert_eq!(course, with_range(course_config(), [0.01, 0.03]));
        assert_eq!(parse("kind = \"flat\"\n").unwrap(), TerrainConfig::Flat);
        for config in [
            TerrainConfig::Flat,
            stairs_config(),
            with_range(stairs_config(), [0.01, 0.02]),
            course_config(),
            with_range(course_config(), [0.015, 0.025]),
        ] {
            let text = toml::to_string(&config).unwrap();
            assert_eq!(parse(&text).unwrap(), config, "{text}");
        }
    }

    #[test]
    fn serde_rejects_unknown_keys_and_kinds() {
        let unknown_kind = parse("kind = \"ramp\"\n").unwrap_err().to_string();
        assert!(unknown_kind.contains("ramp"), "{unknown_kind}");
        let mut text = toml::to_string(&stairs_config()).unwrap();
        text.push_str("step_height_m = 0.02\n");
        let unknown_key = parse(&text).unwrap_err().to_string();
        assert!(unknown_key.contains("step_height_m"), "{unknown_key}");
        let nested = "kind = \"course\"\nstraight_length_m = 1.2\nlength_m = 3.0\n";
        assert!(parse(nested).unwrap_err().to_string().contains("length_m"));
        let mut text = toml::to_string(&course_config()).unwrap();
        text.push_str("extra = 1\n");
        assert!(parse(&text).unwrap_err().to_string().contains("extra"));
        let flat_extra = parse("kind = \"flat\"\nstep_rise_m = 0.02\n")
            .unwrap_err()
            .to_string();
        assert!(flat_extra.contains("step_rise_m"), "{flat_extra}");
        assert!(parse("start_m = 0.35\n").is_err());
    }
}
