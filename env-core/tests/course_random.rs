//! `course_random`: the course's geometry drawn per episode from the seed
//! (corner position and angle, step count, rise, tread), the step colliders,
//! the route and the headings laid out as drawn, and the paper's course back
//! when every range is collapsed to its values.

use std::f64::consts::FRAC_PI_2;

use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::task::TaskConfig;
use env_core::terrain::{ground_height_by_ray, TerrainConfig};

/// This episode's draw: stairs origin, angle, tread, count, rise, route, headings.
#[derive(Debug, PartialEq)]
struct Draw {
    origin_m: [f64; 2],
    angle_rad: f64,
    tread_m: f64,
    count: usize,
    rise_m: f64,
    route_m: Vec<[f64; 2]>,
    headings_rad: Vec<f64>,
}

fn draw_of(env: &Env) -> Draw {
    let (origin_m, angle_rad, tread_m, count) = env.terrain().stairs_layout().unwrap();
    Draw {
        origin_m,
        angle_rad,
        tread_m,
        count,
        rise_m: env.terrain().step_rise_m().unwrap(),
        route_m: env.tracker().route().points().to_vec(),
        headings_rad: env.tracker().headings().to_vec(),
    }
}

fn course_random(seed: u64) -> Env {
    Env::new(EnvConfig::from_task("course_random").unwrap(), seed).unwrap()
}

#[test]
fn draws_follow_the_seed_and_differ_between_seeds() {
    let a = draw_of(&course_random(10_000));
    assert_eq!(a, draw_of(&course_random(10_000)));
    let b = draw_of(&course_random(10_001));
    assert_ne!(a.origin_m, b.origin_m);
    assert_ne!(a.angle_rad, b.angle_rad);
    assert_ne!(a.tread_m, b.tread_m);
    assert_ne!(a.rise_m, b.rise_m);
    // A reset with the same seed draws the same again; the next episode does not.
    let mut env = course_random(10_000);
    let mut obs = vec![0.0; env.obs_layout().dim()];
    env.reset(None, &mut obs);
    assert_ne!(draw_of(&env), a);
    env.reset(Some(10_000), &mut obs);
    assert_eq!(draw_of(&env), a);
    // Every draw within its range, over 40 seeds, and the counts vary.
    let draws: Vec<Draw> = (0..40).map(|s| draw_of(&course_random(s))).collect();
    for d in &draws {
        assert!(
            (0.8..=1.6).contains(&d.origin_m[0]) && d.origin_m[1] == 0.0,
            "{d:?}"
        );
        assert!((70f64.to_radians()..=110f64.to_radians()).contains(&d.angle_rad));
        assert!((4..=10).contains(&d.count) && (0.15..=0.25).contains(&d.tread_m));
        assert!((0.015..=0.025).contains(&d.rise_m), "{d:?}");
    }
    let counts: std::collections::BTreeSet<usize> = draws.iter().map(|d| d.count).collect();
    assert!(counts.len() >= 5, "{counts:?}");
}

#[test]
fn step_colliders_are_where_the_draw_says() {
    for seed in [3, 10_000, 10_042] {
        let env = course_random(seed);
        let d = draw_of(&env);
        let (sin, cos) = d.angle_rad.sin_cos();
        let world = env.hexapod().world();
        // At `along` m from the corner along the drawn direction, `across` m to its left.
        let height = |along: f64, across: f64| {
            let x = d.origin_m[0] + cos * along - sin * across;
            let y = d.origin_m[1] + sin * along + cos * across;
            let by_ray = ground_height_by_ray(world, x, y, 1.0).unwrap();
            assert!(
                (by_ray - env.terrain().height_at(x, y)).abs() < 1e-4,
                "{x} {y}"
            );
            by_ray
        };
        let start = 0.45;
        for across in [-0.3, 0.0, 0.3] {
            assert!(
                height(start - 0.02, across).abs() < 1e-4,
                "seed {seed}: before the flight"
            );
            for k in 0..d.count {
                let along = start + (k as f64 + 0.5) * d.tread_m;
                let expected = (k + 1) as f64 * d.rise_m;
                let h = height(along, across);
                assert!(
                    (h - expected).abs() < 1e-4,
                    "seed {seed} step {k}: {h} vs {expected}"
                );
            }
            let top = d.count as f64 * d.rise_m;
            let landing = start + d.count as f64 * d.tread_m + 0.25;
            assert!(
                (height(landing, across) - top).abs() < 1e-4,
                "seed {seed}: landing"
            );
            // Past the landing: the ground (no parked step shows there).
            assert!(
                height(landing + 0.3, across).abs() < 1e-4,
                "seed {seed}: past it"
            );
        }
        // Beside the 0.8 m wide flight: the ground.
        assert!(height(start + 0.5 * d.tread_m, 0.45).abs() < 1e-4);
        assert!(height(start + 0.5 * d.tread_m, -0.45).abs() < 1e-4);
        assert_eq!(env.terrain().step_colliders().len(), d.count);
        let top = env.terrain().top_height_m().unwrap();
        assert!((top - d.count as f64 * d.rise_m).abs() < 1e-15);
    }
}

#[test]
fn route_and_headings_follow_the_draw() {
    for seed in [3, 10_000, 10_042] {
        let d = draw_of(&course_random(seed));
        // course.toml's route corner is 0.06 m short of the terrain's corner.
        let corner = d.route_m[1];
        assert!((corner[0] - (d.origin_m[0] - 0.06)).abs() < 1e-12, "{d:?}");
        assert_eq!(d.route_m[0], [0.0, 0.0]);
        assert_eq!(corner[1], 0.0);
        let (dx, dy) = (d.route_m[2][0] - corner[0], d.route_m[2][1] - corner[1]);
        assert!((dy.atan2(dx) - d.angle_rad).abs() < 1e-12, "{d:?}");
        // course.toml's 2.6 m, longer or shorter as the flight (8 x 0.2 m + 0.5 m) is.
        let flight = d.count as f64 * d.tread_m + 0.5;
        assert!((dx.hypot(dy) - (2.6 + flight - 2.1)).abs() < 1e-12, "{d:?}");
        assert_eq!(d.headings_rad[0], 0.0);
        for h in &d.headings_rad[1..] {
            assert!((h - d.angle_rad).abs() < 1e-12, "{d:?}");
        }
    }
}

/// Each phase's command, m/s (None: no command in that phase).
fn commands_of(env: &Env) -> Vec<Option<f64>> {
    (0..3).map(|p| env.tracker().command_in(p)).collect()
}

#[test]
fn the_paced_command_is_the_route_each_phase_walks_over_its_time() {
    // The paper's course: 1.14 m to the route's corner in 24 s is the gait's
    // 47.5 mm/s; the climb, from the corner to the landing's middle (0.25 m
    // + 8 x 0.2 m + 0.25 m = 2.1 m along the route) in 44 s, nearly so.
    let mut paced = EnvConfig::from_task("course").unwrap();
    paced.task.command.paced_by_route = true;
    let commands = commands_of(&Env::new(paced, 0).unwrap());
    assert!(
        (commands[0].unwrap() - 1.14 / 24.0).abs() < 1e-12,
        "{commands:?}"
    );
    assert_eq!(commands[1], None, "a turn in place has no command");
    assert!(
        (commands[2].unwrap() - 2.1 / 44.0).abs() < 1e-12,
        "{commands:?}"
    );
    // The drawn course: the route's corner over 24 s, then the drawn flight's
    // landing over 44 s; observed in the phase and reported as a metric.
    for seed in [3, 10_000, 10_042] {
        let mut env = course_random(seed);
        let d = draw_of(&env);
        let commands = commands_of(&env);
        let corner_m = d.route_m[1][0];
        assert!(
            (commands[0].unwrap() - corner_m / 24.0).abs() < 1e-12,
            "{d:?}"
        );
        let climb_m = 0.45 + d.count as f64 * d.tread_m + 0.25;
        // The landing's middle projected on the route: the route's corner is
        // 0.06 m short of the stairs' origin, so the climb is cos(angle) less or more.
        let along_m = climb_m + 0.06 * d.angle_rad.cos();
        assert!(
            (commands[2].unwrap() - along_m / 44.0).abs() < 1e-9,
            "{commands:?} {d:?}"
        );
        let command_obs = env.obs_layout().range("command").unwrap().start;
        let mut record = StepRecord::new(env.obs_layout().dim());
        env.step(&vec![0.0; env.action_dim()], record.buffers())
            .unwrap();
        assert_eq!(record.obs[command_obs], commands[0].unwrap() as f32);
        assert_eq!(record.metrics[7], commands[0].unwrap() as f32);
    }
    // Over 100 seeds: within what the stride and period modulation reach
    // (about 0.6-1.5 x the gait's speed), and spread across it.
    let walks: Vec<f64> = (10_000..10_100)
        .flat_map(|seed| {
            let c = commands_of(&course_random(seed));
            [c[0].unwrap(), c[2].unwrap()]
        })
        .map(|c| c / 0.0475)
        .collect();
    let (lo, hi) = walks
        .iter()
        .fold((f64::MAX, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    eprintln!("paced commands over seeds 10000-10099: {lo:.2}-{hi:.2} x the gait's speed");
    assert!(lo > 0.55 && hi < 1.6 && hi - lo > 0.6, "{lo} {hi}");
}

/// `course_random` with every range collapsed to the paper's value and the
/// rest as in `course` (stairs' start and width; no modulation, route offset,
/// tracked speed or paced command; course's progress and speed weights).
fn collapsed_course_random() -> EnvConfig {
    let mut config = EnvConfig::from_task("course_random").unwrap();
    let TerrainConfig::Course(course) = &mut config.task.terrain else {
        panic!("course_random's terrain is a course");
    };
    course.straight_length_range_m = Some([1.2, 1.2]);
    course.corner_angle_range_rad = Some([FRAC_PI_2, FRAC_PI_2]);
    course.stairs.step_count_range = Some([8, 8]);
    course.stairs.step_tread_range_m = Some([0.2, 0.2]);
    course.stairs.rise_range_m = Some([0.02, 0.02]);
    course.stairs.start_m = 0.25;
    course.stairs.width_m = 1.0;
    config.task.action.modulation.enabled = false;
    config.task.observation.route_offset = false;
    config.task.observation.tracked_speed = false;
    config.task.observation.phase_time_left = false;
    config.task.command.paced_by_route = false;
    config.task.reward.progress = 10.0;
    config.task.reward.speed = 0.0;
    config
}

#[test]
fn collapsed_ranges_reproduce_the_course_bit_for_bit() {
    let course = EnvConfig::from_task("course").unwrap();
    let collapsed = collapsed_course_random();
    assert_ne!(course.task, collapsed.task, "the ranges are set");
    for seed in [0, 10_000] {
        let mut a = Env::new(course.clone(), seed).unwrap();
        let mut b = Env::new(collapsed.clone(), seed).unwrap();
        assert_eq!(draw_of(&a), draw_of(&b));
        let mut ra = StepRecord::new(a.obs_layout().dim());
        let mut rb = StepRecord::new(b.obs_layout().dim());
        let action = vec![0.0; a.action_dim()];
        // Across the turn's start at 24 s (step 600) and up the first steps.
        for step in 0..1400 {
            let oa = a.step(&action, ra.buffers()).unwrap();
            let ob = b.step(&action, rb.buffers()).unwrap();
            assert_eq!(oa.reward.to_bits(), ob.reward.to_bits(), "step {step}");
            assert_eq!(ra.pose, rb.pose, "step {step}");
            assert_eq!(ra.metrics, rb.metrics, "step {step}");
            assert_eq!(ra.obs, rb.obs, "step {step}");
        }
        assert!(ra.metrics[3] > 0.03, "climbed: {:?}", ra.metrics);
    }
}

/// The error of `course_random` with `table` appended (a changed key).
fn error_with(table: &str) -> String {
    let text = format!("extends = \"course_random\"\n{table}");
    TaskConfig::from_toml_str(&text, "task.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_ranges_are_errors_naming_the_key() {
    let cases = [
        (
            "[terrain]\nstraight_length_range_m = [1.6, 0.8]\n",
            "terrain.straight_length_range_m: must be [lo, hi] with lo <= hi",
        ),
        (
            "[terrain]\nstraight_length_range_m = [-0.1, 0.8]\n",
            "terrain.straight_length_range_m: must be > 0",
        ),
        (
            "[terrain]\ncorner_angle_range_rad = [-0.1, 1.0]\n",
            "terrain.corner_angle_range_rad: must be in [0, 3.14",
        ),
        (
            "[terrain]\ncorner_angle_range_rad = [2.0, 1.0]\n",
            "terrain.corner_angle_range_rad: must be [lo, hi] with lo <= hi",
        ),
        (
            "[terrain.stairs]\nstep_count_range = [4.5, 8]\n",
            "terrain.stairs.step_count_range: invalid type: floating point",
        ),
        (
            "[terrain.stairs]\nstep_count_range = [-1, 8]\n",
            "terrain.stairs.step_count_range: invalid value",
        ),
        (
            "[terrain.stairs]\nstep_count_range = [0, 8]\n",
            "terrain.stairs.step_count_range: must be integers in [1, 100]",
        ),
        (
            "[terrain.stairs]\nstep_count_range = [9, 4]\n",
            "terrain.stairs.step_count_range: must be [lo, hi] with lo <= hi",
        ),
        (
            "[terrain.stairs]\nstep_tread_range_m = [0.0, 0.2]\n",
            "terrain.stairs.step_tread_range_m: must be > 0",
        ),
        (
            "[terrain.stairs]\nstep_tread_range_m = [0.3, 0.2]\n",
            "terrain.stairs.step_tread_range_m: must be [lo, hi] with lo <= hi",
        ),
        (
            "[terrain.stairs]\nrise_range_m = [0.03, 0.02]\n",
            "terrain.stairs.rise_range_m: must be [lo, hi] with lo <= hi",
        ),
        (
            "[[phases]]\ngait = \"straight\"\nduration_s = 80.0\nheading_rad = 0.0\n",
            "terrain.corner_angle_range_rad: needs a route_m of 3 or more points",
        ),
        (
            "[command]\nforward_speed_m_s = [0.03, 0.06]\n",
            "command.paced_by_route: paces the command by the route: it cannot be set with",
        ),
        (
            "[command]\nspeed_kernel = \"cauchy\"\n",
            "command.speed_kernel: unknown variant `cauchy`, expected `gaussian` or `laplacian`",
        ),
        (
            "[command]\nspeed_precision = 0.5\n",
            "command.speed_precision: must be in [0.01, 0.25]",
        ),
    ];
    for (table, expected) in cases {
        let message = error_with(table);
        assert!(message.contains(expected), "{table}: {message}");
    }
}
