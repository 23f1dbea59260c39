//! The terrain curriculum: a level draws each range from its easy end (0) to
//! the whole range (1), level 1 keeps the episodes of a run without one, and
//! the rule moves an environment's level with its episodes' ends.

use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::task::SUCCESS_METRIC;
use env_core::terrain::at_level;
use env_core::vec_env::VecEnv;

/// The drawn rise, step count and tread of `seed`'s first episode at `level`.
fn drawn_stairs(config: &EnvConfig, seed: u64, level: f64) -> (f64, usize, f64) {
    let mut env = Env::new(config.clone(), seed).unwrap();
    env.set_difficulty(level).unwrap();
    let mut obs = vec![0.0; env.obs_layout().dim()];
    env.reset(Some(seed), &mut obs);
    let terrain = env.terrain();
    let (_, _, tread, count) = terrain.stairs_layout().unwrap();
    (terrain.step_rise_m().unwrap(), count, tread)
}

fn stairs_with_ranges() -> EnvConfig {
    let mut config = EnvConfig::from_task("stairs").unwrap();
    let overrides = [
        ("task.terrain.rise_range_m", "[0.01, 0.03]"),
        ("task.terrain.step_count_range", "[2, 10]"),
        ("task.terrain.step_tread_range_m", "[0.15, 0.25]"),
    ];
    let pairs: Vec<(String, toml::Value)> = overrides
        .iter()
        .map(|(k, v)| {
            (
                k.to_string(),
                format!("x = {v}").parse::<toml::Table>().unwrap()["x"].clone(),
            )
        })
        .collect();
    config = config.with_overrides(&pairs).unwrap();
    config
}

#[test]
fn a_level_moves_each_draw_toward_its_easy_end() {
    let config = stairs_with_ranges();
    for seed in 0..6 {
        let full = drawn_stairs(&config, seed, 1.0);
        let easy = drawn_stairs(&config, seed, 0.0);
        let half = drawn_stairs(&config, seed, 0.5);
        // Level 0: the lowest rise, the fewest steps, the longest tread.
        assert_eq!(easy, (0.01, 2, 0.25), "seed {seed}");
        // Level 0.5: halfway from the easy end to the full level's draw.
        assert!(
            (half.0 - (0.01 + 0.5 * (full.0 - 0.01))).abs() < 1e-12,
            "{half:?} {full:?}"
        );
        assert_eq!(half.1, (2.0 + 0.5 * (full.1 as f64 - 2.0)).round() as usize);
        assert!((half.2 - (0.25 + 0.5 * (full.2 - 0.25))).abs() < 1e-12);
    }
    // The full level's draws fill the range: not all at the easy end.
    let rises: Vec<f64> = (0..6).map(|s| drawn_stairs(&config, s, 1.0).0).collect();
    assert!(rises.iter().any(|&r| r > 0.02), "{rises:?}");
}

#[test]
fn level_one_is_bit_for_bit_a_run_without_a_curriculum() {
    assert_eq!(
        at_level(0.123_456_789, 0.01, 1.0).to_bits(),
        0.123_456_789_f64.to_bits()
    );
    for task in ["straight_random", "course_random"] {
        let config = EnvConfig::from_task(task).unwrap();
        let run = |set_level: bool| {
            let mut env = Env::new(config.clone(), 4).unwrap();
            if set_level {
                env.set_difficulty(1.0).unwrap();
            }
            let mut obs = vec![0.0; env.obs_layout().dim()];
            env.reset(Some(4), &mut obs);
            let mut record = StepRecord::new(env.obs_layout().dim());
            let action = vec![0.1; env.action_dim()];
            let mut observations = vec![];
            for _ in 0..100 {
                env.step(&action, record.buffers()).unwrap();
                observations.extend(record.obs.iter().map(|v| v.to_bits()));
            }
            observations
        };
        assert_eq!(run(false), run(true), "{task}");
    }
}

#[test]
fn the_rule_raises_a_succeeding_environment_and_lowers_a_falling_one() {
    // The paper's stairs, which the gait climbs: each success raises the level
    // by the step; a fall (min_height above the standing body) lowers it.
    let mut config = EnvConfig::from_task("stairs").unwrap();
    config.task.curriculum.enabled = true;
    config.task.curriculum.start_level = 0.3;
    config.task.curriculum.step = 0.2;
    let mut fall = config.clone();
    fall.task.termination.min_height_m = 0.5;
    let mut vec = VecEnv::new(config, 1, 1, 0).unwrap();
    let mut falling = VecEnv::new(fall, 1, 1, 0).unwrap();
    assert_eq!(vec.envs()[0].difficulty(), 0.3);
    let zeros = vec![0.0; vec.action_dim()];
    let (mut level, mut ends) = (0.3, 0);
    while ends < 2 {
        vec.step(&zeros).unwrap();
        let b = vec.buffers();
        if b.terminated[0] || b.truncated[0] {
            // SameStep: the next episode has started, at the moved level.
            ends += 1;
            let succeeded = b.metrics[SUCCESS_METRIC] == 1.0;
            level = if succeeded { level + 0.2 } else { level };
            assert!(
                (vec.envs()[0].difficulty() - level).abs() < 1e-12,
                "after end {ends}"
            );
        }
    }
    assert!(
        level > 0.3,
        "the gait climbed the paper's stairs in neither episode"
    );
    falling.step(&zeros).unwrap();
    assert!((falling.envs()[0].difficulty() - 0.1).abs() < 1e-12);
    falling.step(&zeros).unwrap();
    assert_eq!(falling.envs()[0].difficulty(), 0.0);
}

#[test]
fn a_level_set_during_an_episode_is_the_next_ones_whatever_the_rule_says() {
    // A training that rebuilds its environments hands each its level while the
    // construction's episode runs: that episode's end must not move it back.
    let mut config = EnvConfig::from_task("stairs").unwrap();
    config.task.curriculum.enabled = true;
    config.task.curriculum.start_level = 0.3;
    config.task.curriculum.step = 0.2;
    let mut vec = VecEnv::new(config, 1, 1, 0).unwrap();
    vec.set_difficulty(&[0.7]).unwrap();
    assert_eq!(vec.envs()[0].difficulty(), 0.3); // the episode in flight keeps its own
    let zeros = vec![0.0; vec.action_dim()];
    let mut levels = vec![];
    while levels.len() < 2 {
        vec.step(&zeros).unwrap();
        let b = vec.buffers();
        if b.terminated[0] || b.truncated[0] {
            let succeeded = b.metrics[SUCCESS_METRIC] == 1.0;
            levels.push((vec.envs()[0].difficulty(), succeeded));
        }
    }
    // The first end (the gait climbs the paper's stairs: a success) leaves 0.7,
    // not 0.3 + 0.2; the second is the rule's again, from 0.7.
    assert_eq!(levels[0].0, 0.7, "{levels:?}");
    let expected = if levels[1].1 { 0.9 } else { 0.7 };
    assert!((levels[1].0 - expected).abs() < 1e-12, "{levels:?}");
    assert!(
        levels[0].1 && levels[1].1,
        "the gait failed the paper's stairs: {levels:?}"
    );
}

#[test]
fn a_level_outside_zero_to_one_is_refused_and_changes_nothing() {
    let mut vec = VecEnv::new(EnvConfig::from_task("stairs").unwrap(), 2, 1, 0).unwrap();
    vec.set_difficulty(&[0.4, 0.6]).unwrap();
    let error = vec.set_difficulty(&[0.2, 1.5]).unwrap_err().to_string();
    assert!(
        error.contains("difficulty[1]") && error.contains("1.5"),
        "{error}"
    );
    let error = vec.set_difficulty(&[0.2]).unwrap_err().to_string();
    assert!(error.contains("expected 2"), "{error}");
    let levels: Vec<f64> = vec.envs().iter().map(|e| e.next_difficulty()).collect();
    assert_eq!(levels, [0.4, 0.6]);
}

#[test]
fn a_fall_lowers_the_level_only_if_it_came_short_of_the_demotion_progress() {
    // The rule: a fall lowers the level only short of `demote_below_progress`
    // of the way to the goal (legged_gym's "fell early"); success raises it.
    let rule = |demote| env_core::task::CurriculumConfig {
        enabled: true,
        start_level: 0.5,
        step: 0.1,
        demote_below_progress: demote,
        promote_min_gain: 0.0,
    };
    let near_top = 0.8;
    let gain = 0.3;
    assert!((rule(0.5).next_level(0.5, false, true, near_top, gain) - 0.5).abs() < 1e-12);
    assert!((rule(0.5).next_level(0.5, false, true, 0.3, gain) - 0.4).abs() < 1e-12);
    assert!((rule(1.0).next_level(0.5, false, true, near_top, gain) - 0.4).abs() < 1e-12);
    assert!((rule(0.5).next_level(0.5, true, false, 1.0, gain) - 0.6).abs() < 1e-12);
    assert!((rule(0.5).next_level(0.5, false, false, 0.1, gain) - 0.5).abs() < 1e-12);

    // In an environment: a fall at the start is early at any threshold but 0.
    for (demote, level) in [(0.5, 0.1), (0.0, 0.3)] {
        let mut config = EnvConfig::from_task("stairs").unwrap();
        config.task.curriculum = rule(demote);
        config.task.curriculum.start_level = 0.3;
        config.task.curriculum.step = 0.2;
        config.task.termination.min_height_m = 0.5;
        let mut vec = VecEnv::new(config, 1, 1, 0).unwrap();
        vec.step(&vec![0.0; vec.action_dim()]).unwrap();
        assert!(vec.buffers().terminated[0]);
        let after = vec.envs()[0].difficulty();
        assert!((after - level).abs() < 1e-12, "{demote}: {after}");
    }
}

#[test]
fn the_goal_progress_is_the_way_along_the_route_to_the_landing() {
    // The gait climbs the paper's stairs: from about 0 at the start to about 1
    // on the landing's middle when its success ends the episode.
    let config = EnvConfig::paper_reproduction(env_core::task::TaskKind::Stairs);
    let mut env = Env::new(config, 0).unwrap();
    assert!(env.tracker().goal_progress().abs() < 0.02);
    let mut record = StepRecord::new(env.obs_layout().dim());
    let zeros = vec![0.0; env.action_dim()];
    let mut last = 0.0;
    for _ in 0..env.config().max_episode_steps() {
        let outcome = env.step(&zeros, record.buffers()).unwrap();
        let progress = env.tracker().goal_progress();
        if outcome.terminated || outcome.truncated {
            assert_eq!(record.metrics[SUCCESS_METRIC], 1.0);
            assert!((0.8..1.2).contains(&progress), "on the top at {progress}");
            return;
        }
        last = progress;
    }
    panic!("no end; last progress {last}");
}

#[test]
fn a_success_raises_the_level_only_for_the_way_the_episode_covered_itself() {
    // A success from a start near the goal reaches it without the climb: with
    // `promote_min_gain` it keeps its level, one that covered the way rises.
    let rule = env_core::task::CurriculumConfig {
        enabled: true,
        start_level: 0.5,
        step: 0.1,
        demote_below_progress: 0.5,
        promote_min_gain: 0.5,
    };
    assert!((rule.next_level(0.5, true, false, 1.0, 0.2) - 0.5).abs() < 1e-12);
    assert!((rule.next_level(0.5, true, false, 1.0, 0.6) - 0.6).abs() < 1e-12);
    // The default promotes every success, as legged_gym's rule, even one that
    // started on the top and drifted back during its hold.
    let default = env_core::task::CurriculumConfig::default();
    assert!((default.next_level(0.5, true, false, 1.0, 0.0) - 0.6).abs() < 1e-12);
    assert!((default.next_level(0.5, true, false, 1.0, -0.01) - 0.6).abs() < 1e-12);

    // In an environment: the gain is the way covered since the start along
    // the plan (the progress less the start's), and the level after each
    // episode is the rule's for that gain.
    let mut config = EnvConfig::paper_reproduction(env_core::task::TaskKind::Stairs);
    config.task.start.along_plan = true;
    config.task.curriculum = rule.clone();
    let (mut kept, mut raised) = (0, 0);
    for seed in 0..6 {
        let mut env = Env::new(config.clone(), seed).unwrap();
        let mut obs = vec![0.0; env.obs_layout().dim()];
        env.reset(Some(seed), &mut obs);
        let start = env.tracker().goal_progress();
        assert!(env.tracker().goal_gain().abs() < 1e-12, "seed {seed}");
        let mut record = StepRecord::new(env.obs_layout().dim());
        let zeros = vec![0.0; env.action_dim()];
        let mut outcome = env.step(&zeros, record.buffers()).unwrap();
        // A saved state keeps the start: restored into an environment that
        // started elsewhere, the gain is the saved episode's.
        let saved = env.snapshot();
        let mut other = Env::new(config.clone(), seed + 100).unwrap();
        other.reset(Some(seed + 100), &mut obs);
        other.restore(&saved).unwrap();
        assert_eq!(
            other.tracker().goal_gain(),
            env.tracker().goal_gain(),
            "seed {seed}"
        );
        while !(outcome.terminated || outcome.truncated) {
            outcome = env.step(&zeros, record.buffers()).unwrap();
        }
        let (progress, gain) = (env.tracker().goal_progress(), env.tracker().goal_gain());
        assert!((gain - (progress - start)).abs() < 1e-9, "seed {seed}");
        let succeeded = record.metrics[SUCCESS_METRIC] == 1.0;
        let fell = outcome.terminated && !succeeded;
        let expected = rule.next_level(0.5, succeeded, fell, progress, gain);
        assert!(
            (env.next_difficulty() - expected).abs() < 1e-12,
            "seed {seed}: start {start}, progress {progress}, success {succeeded}"
        );
        if succeeded && gain < rule.promote_min_gain {
            kept += 1;
        } else if succeeded {
            raised += 1;
        }
    }
    assert!(kept > 0 && raised > 0, "kept {kept}, raised {raised} of 6");
}
