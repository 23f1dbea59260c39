//! Tests of the terrains: heights against ray casts, randomisation, the TOML.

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

fn assert_ray_matches_geometry(world: &PhysicsWorld, terrain: &Terrain, config: &TerrainConfig) {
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
            terrain.randomize(&mut world, &mut rng, 1.0);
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
                terrain.randomize(&mut world, &mut rng, 1.0);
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
        terrain.randomize(&mut world, &mut rng, 1.0);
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
    terrain.randomize(&mut world, &mut StdRng::seed_from_u64(0), 1.0);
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
