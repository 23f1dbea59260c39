//! Frames of known poses, checked against the camera's projection.

use super::*;
use crate::gait::{AnalyticGait, GaitKind, GaitSchedule};
use crate::terrain::{StairsConfig, TerrainConfig};

fn standing(terrain: &TerrainConfig) -> (RobotConfig, Hexapod, Terrain) {
    let config = RobotConfig::default();
    let (world, terrain) = Terrain::build(terrain, config.contact.static_friction);
    let stance = AnalyticGait::new(GaitKind::Stand, &config)
        .joint_targets(0.0)
        .angles;
    let hexapod = Hexapod::new(&config, world, terrain.height_at(0.0, 0.0), &stance).unwrap();
    (config, hexapod, terrain)
}

fn stairs() -> TerrainConfig {
    TerrainConfig::Stairs(StairsConfig::default())
}

fn layer_at(renderer: &Renderer, (x, y): (f32, f32)) -> Layer {
    renderer.layers[y as usize * renderer.config.width_px + x as usize]
}

fn pixel_at(frame: &Frame, (x, y): (f32, f32)) -> [u8; 3] {
    frame.pixel(x as usize, y as usize)
}

fn colour_distance(a: [u8; 3], b: [u8; 3]) -> u32 {
    (0..3).map(|i| a[i].abs_diff(b[i]) as u32).sum()
}

#[test]
fn frame_size_and_type_follow_the_camera_config() {
    let (config, hexapod, terrain) = standing(&TerrainConfig::Flat);
    let camera = CameraConfig {
        width_px: 320,
        height_px: 200,
        ..CameraConfig::default()
    };
    let mut renderer = Renderer::new(camera, &config).unwrap();
    let frame = renderer.render(&hexapod, &terrain);
    assert_eq!(frame.shape(), [200, 320, 3]);
    let bytes: &Vec<u8> = &frame.rgb;
    assert_eq!(bytes.len(), 200 * 320 * 3);
    assert_eq!(renderer.frame_len(), bytes.len());

    let mut reused = vec![0; renderer.frame_len()];
    renderer
        .render_into(&hexapod, &terrain, &mut reused)
        .unwrap();
    assert_eq!(&reused, bytes, "render_into draws the same frame");
    let mut short = vec![0; renderer.frame_len() - 1];
    let err = renderer
        .render_into(&hexapod, &terrain, &mut short)
        .unwrap_err();
    assert_eq!(err.field(), Some("out"), "{err}");
    assert!(err.to_string().contains("192000 bytes"), "{err}");
}

#[test]
fn invalid_camera_values_are_rejected_naming_the_field() {
    let config = RobotConfig::default();
    let bad = [
        (
            CameraConfig {
                distance_m: -1.0,
                ..CameraConfig::default()
            },
            "camera.distance_m",
        ),
        (
            CameraConfig {
                vertical_fov_rad: f64::NAN,
                ..CameraConfig::default()
            },
            "camera.vertical_fov_rad",
        ),
        (
            CameraConfig {
                height_px: 0,
                ..CameraConfig::default()
            },
            "camera.height_px",
        ),
    ];
    for (camera, field) in bad {
        let err = Renderer::new(camera, &config).unwrap_err();
        assert_eq!(err.field(), Some(field), "{err}");
    }
    let mut robot = RobotConfig::default();
    robot.links.radius_m = 0.0;
    let err = Renderer::new(CameraConfig::default(), &robot).unwrap_err();
    assert_eq!(err.field(), Some("links.radius_m"));
}

#[test]
fn the_robot_is_drawn_where_the_camera_projects_it() {
    let (config, hexapod, terrain) = standing(&TerrainConfig::Flat);
    let mut renderer = Renderer::new(CameraConfig::default(), &config).unwrap();
    let frame = renderer.render(&hexapod, &terrain);
    let body = hexapod.body_state().position_m;

    // The body centre: the image centre, a robot pixel, body-coloured.
    let centre = renderer.project(body).unwrap();
    assert!((centre.0 - 320.0).abs() < 0.01 && (centre.1 - 240.0).abs() < 0.01);
    assert_eq!(layer_at(&renderer, centre), Layer::Robot);
    let [r, g, b] = pixel_at(&frame, centre);
    assert!(
        r > 150 && r > g + 50 && g > b,
        "not the body's orange: {r} {g} {b}"
    );

    // Every foot centre is a robot pixel; ground away from the robot is not.
    for foot in hexapod.foot_positions_m() {
        let at = renderer.project(foot).unwrap();
        assert_eq!(layer_at(&renderer, at), Layer::Robot, "foot at {at:?}");
    }
    for offset in [[0.35, -0.35], [-0.3, 0.3], [0.0, -0.35]] {
        let ground = [body[0] + offset[0], body[1] + offset[1], 0.0];
        let at = renderer.project(ground).unwrap();
        assert_eq!(
            layer_at(&renderer, at),
            Layer::Terrain,
            "ground at {ground:?}"
        );
    }

    // The robot's pixels span the box its projected vertices span.
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for p in renderer.robot.iter().flat_map(|t| t.points) {
        let (x, y) = renderer.project([p.x, p.y, p.z].map(f64::from)).unwrap();
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    }
    let width = renderer.config.width_px;
    let robot_pixels: Vec<(usize, usize)> = (0..renderer.layers.len())
        .filter(|&i| renderer.layers[i] == Layer::Robot)
        .map(|i| (i % width, i / width))
        .collect();
    let min_col = robot_pixels.iter().map(|p| p.0).min().unwrap() as f32;
    let max_col = robot_pixels.iter().map(|p| p.0).max().unwrap() as f32;
    let min_row = robot_pixels.iter().map(|p| p.1).min().unwrap() as f32;
    let max_row = robot_pixels.iter().map(|p| p.1).max().unwrap() as f32;
    let close = |pixel: f32, projected: f32| (pixel - projected).abs() <= 3.0;
    assert!(
        close(min_col, lo[0]) && close(max_col + 1.0, hi[0]),
        "columns {min_col}..{max_col} vs {lo:?}..{hi:?}"
    );
    assert!(
        close(min_row, lo[1]) && close(max_row + 1.0, hi[1]),
        "rows {min_row}..{max_row} vs {lo:?}..{hi:?}"
    );
}

#[test]
fn stair_risers_stand_out_from_the_treads() {
    let (config, hexapod, terrain) = standing(&stairs());
    let mut renderer = Renderer::new(CameraConfig::default(), &config).unwrap();
    let frame = renderer.render(&hexapod, &terrain);
    let (flat_config, flat_hexapod, flat_terrain) = standing(&TerrainConfig::Flat);
    let mut flat_renderer = Renderer::new(CameraConfig::default(), &flat_config).unwrap();
    let flat = flat_renderer.render(&flat_hexapod, &flat_terrain);

    let s = StairsConfig::default();
    // Beside the robot (its right feet reach y = -0.19 m), in the middle of a checker tile.
    let y = -0.25;
    for k in 0..3 {
        let x = s.start_m + k as f64 * s.step_tread_m;
        let below = (k as f64) * s.step_rise_m;
        let above = below + s.step_rise_m;
        let before = renderer.project([x - 0.03, y, below]).unwrap();
        let riser = renderer.project([x, y, (below + above) / 2.0]).unwrap();
        let after = renderer.project([x + 0.03, y, above]).unwrap();
        for at in [before, riser, after] {
            assert_eq!(
                layer_at(&renderer, at),
                Layer::Terrain,
                "riser {k} at {at:?}"
            );
        }
        let riser_colour = pixel_at(&frame, riser);
        for tread in [before, after] {
            let d = colour_distance(riser_colour, pixel_at(&frame, tread));
            assert!(d > 30, "riser {k}: {riser_colour:?} vs tread, distance {d}");
        }
        // Without the stairs the same pixel is plain ground.
        let d = colour_distance(riser_colour, pixel_at(&flat, riser));
        assert!(d > 30, "riser {k} vs flat ground: distance {d}");
        // The riser's projected line: rows above and below it differ.
        assert!(
            riser.1 < before.1 && after.1 < riser.1,
            "{before:?} {riser:?} {after:?}"
        );
    }
}

#[test]
fn frames_of_a_walking_robot_differ() {
    let config = RobotConfig::default();
    let (world, terrain) = Terrain::build(&TerrainConfig::Flat, config.contact.static_friction);
    let gait = GaitSchedule::single(GaitKind::Straight, &config);
    let mut hexapod = Hexapod::new(&config, world, 0.0, &gait.initial_pose()).unwrap();
    let camera = CameraConfig {
        width_px: 320,
        height_px: 240,
        ..CameraConfig::default()
    };
    let mut renderer = Renderer::new(camera, &config).unwrap();
    let first = renderer.render(&hexapod, &terrain);
    assert_eq!(first, renderer.render(&hexapod, &terrain), "deterministic");
    let robot_before = renderer.layers.clone();
    for _ in 0..50 {
        let targets = gait.joint_targets(hexapod.time_s());
        hexapod.step(&targets);
    }
    assert!((hexapod.time_s() - 1.0).abs() < 1e-9);
    let second = renderer.render(&hexapod, &terrain);
    let changed = first
        .rgb
        .chunks_exact(3)
        .zip(second.rgb.chunks_exact(3))
        .filter(|(a, b)| colour_distance([a[0], a[1], a[2]], [b[0], b[1], b[2]]) > 10)
        .count();
    let pixels = 320 * 240;
    assert!(
        changed > pixels / 50,
        "{changed} of {pixels} pixels changed"
    );
    let moved = robot_before
        .iter()
        .zip(&renderer.layers)
        .filter(|(a, b)| (**a == Layer::Robot) != (**b == Layer::Robot))
        .count();
    assert!(
        moved > 100,
        "the robot's silhouette changed by {moved} pixels"
    );
}

#[test]
fn the_robot_shadows_the_ground_below_it() {
    let (config, hexapod, terrain) = standing(&TerrainConfig::Flat);
    let mut renderer = Renderer::new(CameraConfig::default(), &config).unwrap();
    renderer.render(&hexapod, &terrain);
    let body = hexapod.body_state().position_m.map(|c| c as f32);
    let body = Vector::new(body[0], body[1], body[2]);
    // Follow the light from the body centre down to the ground.
    let to_light = renderer.light.to_light;
    let under = body - to_light * (body.z / to_light.z);
    assert_eq!(renderer.shadow.occlusion(under), 1.0);
    let far = Vector::new(body.x + 0.6, body.y - 0.6, 0.0);
    assert_eq!(renderer.shadow.occlusion(far), 0.0);
}

#[test]
fn a_camera_below_the_ground_or_looking_up_still_renders() {
    let (config, hexapod, terrain) = standing(&TerrainConfig::Flat);
    for elevation_rad in [-1.5, -0.3, 0.0, 1.5] {
        let camera = CameraConfig {
            elevation_rad,
            width_px: 64,
            height_px: 48,
            ..CameraConfig::default()
        };
        let mut renderer = Renderer::new(camera, &config).unwrap();
        let frame = renderer.render(&hexapod, &terrain);
        assert_eq!(frame.rgb.len(), 64 * 48 * 3);
        let centre = renderer.project(hexapod.body_state().position_m).unwrap();
        assert_eq!(
            layer_at(&renderer, centre),
            Layer::Robot,
            "elevation {elevation_rad}"
        );
    }
}

#[test]
fn turned_and_counted_stairs_are_drawn_where_their_colliders_are() {
    use crate::terrain::CourseConfig;
    use rand::SeedableRng;
    use rapier3d::prelude::PhysicsWorld;
    let mut course = CourseConfig {
        straight_length_range_m: Some([0.8, 1.6]),
        corner_angle_range_rad: Some([1.2, 1.9]),
        ..Default::default()
    };
    course.stairs.step_count_range = Some([4, 10]);
    course.stairs.step_tread_range_m = Some([0.15, 0.25]);
    let config = TerrainConfig::Course(course.clone());
    let (mut world, built) = Terrain::build(&config, 0.7);
    let light = Light::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let steps_of = |terrain: &Terrain, world: &PhysicsWorld| {
        let mut tris = Vec::new();
        scene::terrain_triangles(terrain, world, &light, &mut tris);
        // The ground's face reaches 20 m out; every other triangle is a step's.
        tris.retain(|t| {
            t.points
                .iter()
                .all(|p| p.x.abs() < 19.0 && p.y.abs() < 19.0)
        });
        tris
    };
    let per_box = steps_of(&built, &world).len() / 8;
    for _ in 0..5 {
        let mut terrain = built.clone();
        terrain.randomize_layout(&mut world, &mut rng, 1.0).unwrap();
        let (origin, angle, tread, count) = terrain.stairs_layout().unwrap();
        let tris = steps_of(&terrain, &world);
        assert_eq!(tris.len(), per_box * count);
        let (sin, cos) = angle.sin_cos();
        let s = &course.stairs;
        let end = s.start_m + count as f64 * tread + s.top_length_m;
        for p in tris.iter().flat_map(|t| t.points) {
            let (dx, dy) = (p.x as f64 - origin[0], p.y as f64 - origin[1]);
            let (along, across) = (cos * dx + sin * dy, -sin * dx + cos * dy);
            assert!((s.start_m - 1e-3..=end + 2e-3).contains(&along), "{along}");
            assert!(across.abs() <= s.width_m / 2.0 + 1e-3, "{across}");
            assert!(p.z >= -1e-4 && p.z as f64 <= count as f64 * 0.02 + 1e-4);
        }
    }
}
