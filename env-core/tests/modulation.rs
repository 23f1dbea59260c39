//! Gait modulation (PMTG), speed commands and pushes: what each does to a walk,
//! measured in distance, yaw and the reported metrics.

use env_core::env::{Env, EnvConfig, StepOutcome, StepRecord};
use env_core::task::{SpeedKernel, TaskKind, METRICS, REWARD_TERMS};

fn metric(name: &str) -> usize {
    METRICS.iter().position(|m| *m == name).unwrap()
}

fn term(name: &str) -> usize {
    REWARD_TERMS.iter().position(|t| *t == name).unwrap()
}

fn with_modulation(mut config: EnvConfig) -> EnvConfig {
    config.task.action.modulation.enabled = true;
    config
}

/// Every step of an episode under a constant action.
struct Episode {
    records: Vec<StepRecord>,
    outcomes: Vec<StepOutcome>,
}

impl Episode {
    fn last(&self) -> &StepRecord {
        self.records.last().unwrap()
    }
}

/// An episode under one action throughout, of at most `max_steps` steps.
fn run(config: EnvConfig, seed: u64, action: &[f32], max_steps: usize) -> Episode {
    run_changing(config, seed, action, max_steps, action, max_steps)
}

/// An episode of action `first` for `switch_at` steps, then `then`.
fn run_changing(
    config: EnvConfig,
    seed: u64,
    first: &[f32],
    switch_at: usize,
    then: &[f32],
    max_steps: usize,
) -> Episode {
    let mut env = Env::new(config, seed).unwrap();
    let mut episode = Episode {
        records: vec![],
        outcomes: vec![],
    };
    for step in 0..max_steps {
        let mut record = StepRecord::new(env.obs_layout().dim());
        let action = if step < switch_at { first } else { then };
        let outcome = env.step(action, record.buffers()).unwrap();
        episode.records.push(record);
        episode.outcomes.push(outcome);
        if outcome.terminated || outcome.truncated {
            break;
        }
    }
    episode
}

/// The 22-entry action with the joint residual 0 and modulation `m`.
fn modulated(m: [f32; 4]) -> Vec<f32> {
    let mut action = vec![0.0; 22];
    action[18..].copy_from_slice(&m);
    action
}

#[test]
fn the_zero_modulation_is_the_paper_gait_bit_for_bit() {
    // The first 30 s of the course: the straight gait, the switch at 24 s,
    // and the turn's blended start.
    let plain = EnvConfig::paper_reproduction(TaskKind::Course);
    let modulating = with_modulation(plain.clone());
    let steps = 750;
    let a = run(plain.clone(), 0, &[0.0; 18], steps);
    let b = run(modulating.clone(), 0, &[0.0; 22], steps);
    assert_eq!(a.records.len(), steps);
    assert_eq!(b.records.len(), steps);
    let previous = plain.obs_layout().range("previous_action").unwrap();
    let previous_modulated = modulating.obs_layout().range("previous_action").unwrap();
    assert_eq!(previous_modulated.len(), previous.len() + 4);
    for (k, (x, y)) in a.records.iter().zip(&b.records).enumerate() {
        assert_eq!(x.pose, y.pose, "step {k}");
        assert_eq!(x.foot_forces, y.foot_forces, "step {k}");
        assert_eq!(x.terms, y.terms, "step {k}");
        assert_eq!(x.metrics, y.metrics, "step {k}");
        assert_eq!(x.obs[..previous.start], y.obs[..previous.start], "step {k}");
        let in_use = y.obs.len() - 4;
        assert_eq!(
            x.obs[previous.end..],
            y.obs[previous_modulated.end..in_use],
            "step {k}"
        );
        assert_eq!(
            y.obs[in_use..],
            [1.0, 1.0, 1.0, 0.0],
            "step {k}: the paper's factors"
        );
    }
    assert!(b.last().pose[5] > 0.1, "the turn had begun by 30 s");
}

/// Distance along +x and yaw after `steps` of the straight task under `m`.
fn straight_walk(m: [f32; 4], steps: usize) -> (f64, f64) {
    let config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Straight));
    let episode = run(config, 0, &modulated(m), steps);
    assert_eq!(episode.records.len(), steps, "no fall under {m:?}");
    let pose = episode.last().pose;
    (pose[0] as f64, pose[5] as f64)
}

#[test]
fn stride_and_period_change_the_speed_as_the_gait_predicts() {
    // 12 s: 3 periods of the paper's gait, 95 mm a period along +x.
    let steps = 300;
    let (paper, _) = straight_walk([0.0; 4], steps);
    let (long, _) = straight_walk([1.0, 0.0, 0.0, 0.0], steps);
    let (short, _) = straight_walk([-1.0, 0.0, 0.0, 0.0], steps);
    let (fast, _) = straight_walk([0.0, 0.0, -1.0, 0.0], steps);
    let (slow, _) = straight_walk([0.0, 0.0, 1.0, 0.0], steps);
    eprintln!("12 s: paper {paper:.3} m, S x1.5 {long:.3}, S x0.5 {short:.3}, T x0.5 {fast:.3}, T x2 {slow:.3}");
    assert!((0.45..0.7).contains(&paper), "{paper}");
    // Stride factor 1.5 and 0.5: the distance scales with S (within slip).
    assert!((1.3..1.6).contains(&(long / paper)), "{long} vs {paper}");
    assert!((0.4..0.6).contains(&(short / paper)), "{short} vs {paper}");
    // Period factor 0.5 and 2: the clock runs at 2 and 0.5.
    assert!((1.7..2.1).contains(&(fast / paper)), "{fast} vs {paper}");
    assert!((0.4..0.6).contains(&(slow / paper)), "{slow} vs {paper}");
}

#[test]
fn the_turn_steers_left_and_right() {
    let steps = 300;
    let (_, straight) = straight_walk([0.0; 4], steps);
    let (_, left) = straight_walk([0.0, 0.0, 0.0, 1.0], steps);
    let (_, right) = straight_walk([0.0, 0.0, 0.0, -1.0], steps);
    eprintln!("yaw after 12 s: paper {straight:.3}, turn +1 {left:.3}, turn -1 {right:.3} rad");
    assert!(straight.abs() < 0.05, "{straight}");
    assert!(left > 0.3, "turn +1 yaws left: {left}");
    assert!(right < -0.3, "turn -1 yaws right: {right}");
}

#[test]
fn a_higher_lift_raises_the_swinging_feet() {
    let config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Straight));
    let highest_foot = |height: f32| {
        let mut env = Env::new(config.clone(), 0).unwrap();
        let mut record = StepRecord::new(env.obs_layout().dim());
        let mut highest = f64::MIN;
        for _ in 0..100 {
            env.step(&modulated([0.0, height, 0.0, 0.0]), record.buffers())
                .unwrap();
            let feet = env.hexapod().foot_positions_m();
            highest = feet.iter().map(|f| f[2]).fold(highest, f64::max);
        }
        highest
    };
    let (paper, high, low) = (highest_foot(0.0), highest_foot(1.0), highest_foot(-1.0));
    eprintln!("highest foot in 4 s: paper {paper:.4}, H x2 {high:.4}, H x0.5 {low:.4} m");
    assert!(
        high - paper > 0.015,
        "H x2 lifts about 25 mm more: {high} vs {paper}"
    );
    assert!(
        paper - low > 0.008,
        "H x0.5 lifts about 12 mm less: {low} vs {paper}"
    );
}

fn commanded(range: [f64; 2]) -> EnvConfig {
    let mut config = EnvConfig::builtin(TaskKind::Straight);
    config.task.command.forward_speed_m_s = Some(range);
    config.task.reward.speed = 1.0;
    config
}

#[test]
fn the_command_is_drawn_per_episode_observed_and_reported() {
    let config = commanded([0.02375, 0.095]);
    let command_obs = config.obs_layout().range("command").unwrap().start;
    let commands: Vec<f32> = (0..6)
        .map(|seed| {
            let episode = run(config.clone(), seed, &[0.0; 18], 1);
            let record = &episode.records[0];
            let command = record.metrics[metric("command_speed")];
            assert_eq!(record.obs[command_obs], command, "seed {seed}");
            command
        })
        .collect();
    eprintln!("commands of seeds 0-5: {commands:?}");
    assert!(commands.iter().all(|c| (0.02375..=0.095).contains(c)));
    let mut distinct = commands.clone();
    distinct.sort_by(f32::total_cmp);
    distinct.dedup();
    assert_eq!(distinct.len(), commands.len(), "every seed its own command");
    // Without a command: the gait's nominal speed, 95 mm per 2 s stance.
    let plain = run(EnvConfig::builtin(TaskKind::Straight), 0, &[0.0; 18], 1);
    assert!((plain.records[0].obs[command_obs] - 0.0475).abs() < 1e-6);
    assert_eq!(plain.records[0].metrics[metric("command_speed")], 0.0);
}

/// Metres along +x after 24 s of the zero action at command `m_s`, the clock
/// paced by it or not, and the speed error reported.
fn paced_walk(m_s: f64, paced: bool) -> (f64, f32) {
    let mut config = commanded([m_s, m_s]);
    config.task.command.paces_gait = paced;
    config.task.route_m = vec![[0.0, 0.0], [3.0, 0.0]]; // straight_random's: 2 x walks 2.28 m
    let episode = run(config, 0, &[0.0; 18], 600);
    assert_eq!(episode.records.len(), 600, "no fall at {m_s} m/s");
    let last = episode.last();
    (last.pose[0] as f64, last.metrics[metric("speed_error")])
}

#[test]
fn a_clock_paced_by_the_command_walks_it_with_the_papers_stride() {
    let (gait_m, _) = paced_walk(0.0475, false);
    let (slow_m, slow_error) = paced_walk(0.5 * 0.0475, true);
    let (fast_m, fast_error) = paced_walk(2.0 * 0.0475, true);
    let (unpaced_fast_m, unpaced_error) = paced_walk(2.0 * 0.0475, false);
    eprintln!(
        "24 s, the zero action: gait {gait_m:.3} m; paced at 0.5 x {slow_m:.3} (error \
         {slow_error:.3}), 2 x {fast_m:.3} ({fast_error:.3}); 2 x unpaced {unpaced_fast_m:.3} \
         ({unpaced_error:.3})"
    );
    assert!(
        (0.45..0.6).contains(&(slow_m / gait_m)),
        "{slow_m} vs {gait_m}"
    );
    assert!(
        (1.7..2.1).contains(&(fast_m / gait_m)),
        "{fast_m} vs {gait_m}"
    );
    assert!(
        slow_error < 0.1 && fast_error < 0.1,
        "{slow_error}, {fast_error}"
    );
    assert!(
        unpaced_error > 0.4,
        "the paper's clock walks half of 2 x: {unpaced_error}"
    );
    // At the gait's own speed the paced clock is the paper's, bit for bit.
    let mut at_gait = commanded([0.0475, 0.0475]);
    let plain = run(at_gait.clone(), 3, &[0.0; 18], 200);
    at_gait.task.command.paces_gait = true;
    let paced = run(at_gait, 3, &[0.0; 18], 200);
    for (k, (a, b)) in plain.records.iter().zip(&paced.records).enumerate() {
        assert_eq!(a.obs, b.obs, "step {k}");
    }
}

#[test]
fn on_course_pays_each_second_within_the_bounds_that_success_judges() {
    // straight_random's gait, paced by the command: it tracks the speed, and the
    // pushes and the slope take some walks off the road or off heading.
    let mut config = EnvConfig::from_task("straight_random").unwrap();
    config.task.command.paces_gait = true;
    config.task.reward.on_course = 2.0;
    let (max_off_m, tolerance_rad) = (
        config.task.success.max_deviation_m,
        config.task.success.heading_tolerance_rad,
    );
    let dt_s = config.control_dt_s() as f32;
    let (mut succeeded, mut failed) = (vec![], vec![]);
    for seed in 0..10 {
        let episode = run(config.clone(), seed, &[0.0; 22], 600);
        let mut paid_s = 0.0;
        for r in &episode.records {
            let (off_m, yaw) = (r.metrics[metric("deviation")], r.metrics[metric("yaw")]);
            let near_a_bound = (off_m - max_off_m as f32).abs() < 1e-4
                || (yaw.abs() - tolerance_rad as f32).abs() < 1e-4;
            let within = off_m <= max_off_m as f32 && yaw.abs() <= tolerance_rad as f32;
            let paid = r.terms[term("on_course")];
            if !near_a_bound {
                let expected = if within { 2.0 * dt_s } else { 0.0 };
                assert!(
                    (paid - expected).abs() < 1e-6,
                    "seed {seed}: {paid} at {off_m} m, {yaw} rad"
                );
            }
            paid_s += paid as f64 / 2.0;
        }
        match episode.last().metrics[metric("success")] == 1.0 {
            true => succeeded.push(paid_s),
            false => failed.push(paid_s),
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    eprintln!("seconds on course of 24: successes {succeeded:.1?}, failures {failed:.1?}");
    assert!(
        !succeeded.is_empty() && !failed.is_empty(),
        "{succeeded:?} {failed:?}"
    );
    // A walk that ends off the road or off heading has left the bounds for a while.
    assert!(
        mean(&failed) < mean(&succeeded) - 2.0,
        "{failed:?} vs {succeeded:?}"
    );
    // Off by default (straight_random's task file pays 1 per s): other tasks' returns unchanged.
    let plain = run(EnvConfig::from_task("straight").unwrap(), 0, &[0.0; 18], 50);
    assert!(plain
        .records
        .iter()
        .all(|r| r.terms[term("on_course")] == 0.0));
}

#[test]
fn the_speed_reward_tracks_the_command_not_the_distance() {
    // The gait walks at about 47.5 mm/s: a command there pays nearly the most,
    // a command of twice that pays little; progress pays nothing.
    let mut at_gait = commanded([0.0475, 0.0475]);
    at_gait.task.reward.progress = 0.0;
    let mut at_double = at_gait.clone();
    at_double.task.command.forward_speed_m_s = Some([0.095, 0.095]);
    let a = run(at_gait, 0, &[0.0; 18], 600);
    let b = run(at_double, 0, &[0.0; 18], 600);
    let paid = |e: &Episode| {
        e.records[100..]
            .iter()
            .map(|r| r.terms[term("speed")] as f64)
            .sum::<f64>()
    };
    let (pa, pb) = (paid(&a), paid(&b));
    let (ea, eb) = (
        a.last().metrics[metric("speed_error")],
        b.last().metrics[metric("speed_error")],
    );
    eprintln!("speed reward over 4-24 s: command 47.5 mm/s {pa:.2}, 95 mm/s {pb:.2}; RMS errors {ea:.3}, {eb:.3}");
    assert!(
        pa > 0.8 * 20.0 * 1.0,
        "near the most, 1 per s over 20 s: {pa}"
    );
    assert!(pb < 0.2 * pa, "{pb} vs {pa}");
    assert!(ea < 0.1, "the gait tracks its own speed within 10 %: {ea}");
    assert!((0.4..0.6).contains(&eb), "half the command: {eb}");
    let speed = a.last().metrics[metric("speed")];
    assert!((0.04..0.055).contains(&speed), "{speed}");
    assert!(a.records.iter().all(|r| r.terms[term("progress")] == 0.0));
    // Success with a command: the speed tracked within 10 % (RMS), not a distance.
    assert!(a.outcomes.last().unwrap().truncated);
    assert_eq!(a.last().metrics[metric("success")], 1.0);
    assert_eq!(b.last().metrics[metric("success")], 0.0);
}

#[test]
fn the_laplacian_kernel_and_a_precision_half_charge_the_last_percent_that_the_gaussian_does_not() {
    // The same walk (the gait, a command 10 % above its speed) under both
    // kernels: the action is the same, so is the trajectory; only the pay differs.
    let mut gaussian = commanded([0.05225, 0.05225]);
    gaussian.task.reward.progress = 0.0;
    let mut laplacian = gaussian.clone();
    laplacian.task.command.speed_kernel = SpeedKernel::Laplacian;
    laplacian.task.command.speed_tolerance = 0.15;
    // ... and the Gaussian with a narrow half (`speed_precision`).
    let mut precise = gaussian.clone();
    precise.task.command.speed_precision = 0.07;
    let g = run(gaussian, 0, &[0.0; 18], 600);
    let l = run(laplacian, 0, &[0.0; 18], 600);
    let p = run(precise, 0, &[0.0; 18], 600);
    let dt = 0.04;
    let mut paid = [0.0; 3];
    for (k, ((rg, rl), rp)) in g
        .records
        .iter()
        .zip(&l.records)
        .zip(&p.records)
        .enumerate()
        .skip(100)
    {
        assert_eq!(rg.pose, rl.pose, "step {k}");
        assert_eq!(rg.pose, rp.pose, "step {k}");
        let speed = rg.metrics[metric("speed")] as f64;
        let error = speed / 0.05225 - 1.0;
        let expected = [
            (-(error / 0.25).powi(2)).exp(),
            (-(error / 0.15).abs()).exp(),
            0.5 * (-(error / 0.25).powi(2)).exp() + 0.5 * (-(error / 0.07).powi(2)).exp(),
        ];
        for (i, r) in [rg, rl, rp].into_iter().enumerate() {
            let pay = r.terms[term("speed")] as f64 / dt;
            assert!(
                (pay - expected[i]).abs() < 1e-4,
                "step {k}: {pay} vs {expected:?}"
            );
            paid[i] += pay / 500.0;
        }
    }
    eprintln!(
        "mean pay at a 10 % slow walk: gaussian 0.25 {:.3}, laplacian 0.15 {:.3}, \
         gaussian 0.25 with precision 0.07 {:.3}",
        paid[0], paid[1], paid[2]
    );
    assert!(paid[2] < 0.55, "the narrow half does: {}", paid[2]);
    assert!(
        paid[0] > 0.75,
        "the Gaussian barely minds 10 %: {}",
        paid[0]
    );
    assert!(paid[1] < 0.65, "the Laplacian does: {}", paid[1]);
}

#[test]
fn a_reference_speed_charges_the_energy_per_commanded_metre() {
    // The same walk (the gait) under three commands: with a reference speed of
    // the gait's, each J costs reference / command, so twice the command pays
    // half per J; without one, every J costs the same. The walk is the same.
    for (command, scale) in [(0.095, 0.5), (0.0475, 1.0), (0.02375, 2.0)] {
        let mut plain = commanded([command, command]);
        plain.task.reward.energy = 0.6;
        let mut per_metre = plain.clone();
        per_metre.task.reward.energy_reference_speed_m_s = 0.0475;
        let a = run(plain, 0, &[0.0; 18], 150);
        let b = run(per_metre, 0, &[0.0; 18], 150);
        for (k, (ra, rb)) in a.records.iter().zip(&b.records).enumerate() {
            assert_eq!(ra.pose, rb.pose, "step {k}");
            let (ea, eb) = (ra.terms[term("energy")], rb.terms[term("energy")]);
            assert!(ea < 0.0 || k == 0, "step {k}: the gait does work: {ea}");
            assert!(
                (eb - scale * ea).abs() <= 1e-6 * ea.abs(),
                "step {k}: {eb} vs {scale} x {ea}"
            );
        }
    }
}

#[test]
fn pushes_move_the_walk_off_the_road_follow_the_seed_and_are_off_by_default() {
    // Pushes alone, over the 24 s episode: stronger than straight_random's
    // 0.4 m/s, so that four seeds tell them from the walk's own drift.
    let plain = EnvConfig::builtin(TaskKind::Straight);
    let mut pushed = plain.clone();
    pushed.task.randomization.push_speed_m_s = 0.6;
    pushed.task.randomization.push_yaw_rate_rad_s = 2.0;
    pushed.task.randomization.push_interval_s = 3.0;
    let off_road = |e: &Episode| e.last().metrics[metric("deviation")] as f64;
    let quiet: Vec<Episode> = (0..4)
        .map(|seed| run(plain.clone(), seed, &[0.0; 18], 600))
        .collect();
    let shoved: Vec<Episode> = (0..4)
        .map(|seed| run(pushed.clone(), seed, &[0.0; 18], 600))
        .collect();
    let mean = |es: &[Episode]| es.iter().map(off_road).sum::<f64>() / es.len() as f64;
    let (dq, dp) = (mean(&quiet), mean(&shoved));
    eprintln!(
        "final deviation, seeds 0-3: no pushes {:?}, pushed {:?}",
        quiet.iter().map(off_road).collect::<Vec<_>>(),
        shoved.iter().map(off_road).collect::<Vec<_>>()
    );
    assert!(
        dp > dq + 0.02,
        "pushes leave the open-loop gait off the road: {dp} vs {dq}"
    );
    // Until the first push at 3 s an episode is the unpushed one.
    let (a, q) = (&shoved[0], &quiet[0]);
    for k in 0..74 {
        assert_eq!(q.records[k].pose, a.records[k].pose, "step {k}");
    }
    assert_ne!(q.records[80].pose, a.records[80].pose);
    let poses = |e: &Episode| e.records.iter().map(|r| r.pose).collect::<Vec<_>>();
    let again = run(pushed, 0, &[0.0; 18], 600);
    assert_eq!(poses(a), poses(&again), "same seed, same pushes");
    assert_ne!(poses(a), poses(&shoved[1]), "another seed, other pushes");
}

#[test]
fn a_slope_is_tilted_gravity_and_the_robot_feels_it() {
    let mut sloped = EnvConfig::paper_reproduction(TaskKind::Straight);
    sloped.task.randomization.slope_rad = 0.15;
    let gravity = sloped.obs_layout().range("projected_gravity").unwrap();
    let level = run(
        EnvConfig::paper_reproduction(TaskKind::Straight),
        0,
        &[0.0; 18],
        300,
    );
    let mut drift = vec![];
    for seed in 0..4 {
        let e = run(sloped.clone(), seed, &[0.0; 18], 300);
        let g = &e.records[0].obs[gravity.clone()];
        let tilt = (g[0] * g[0] + g[1] * g[1]).sqrt();
        let [x, y] = [
            e.last().pose[0] - level.last().pose[0],
            e.last().pose[1] - level.last().pose[1],
        ];
        eprintln!("seed {seed}: gravity seen {g:?} (tilt {tilt:.3}), end {x:+.3}, {y:+.3} m from the level walk's");
        assert!(tilt < 0.15 + 0.02, "{tilt}");
        drift.push((tilt, (x * x + y * y).sqrt()));
    }
    let tilts: Vec<f32> = drift.iter().map(|d| d.0).collect();
    assert!(
        tilts.iter().any(|&t| t > 0.03),
        "some seed draws a real slope: {tilts:?}"
    );
    assert!(
        drift.iter().any(|d| d.0 > 0.03 && d.1 > 0.01),
        "and walks elsewhere: {drift:?}"
    );
    let g0 = &level.records[0].obs[gravity];
    assert!(
        g0[2] < -0.999,
        "level ground: gravity straight down in the body {g0:?}"
    );
}

#[test]
fn bad_modulation_and_command_settings_are_named() {
    let mut absolute = with_modulation(EnvConfig::builtin(TaskKind::Straight));
    absolute.task.action.mode = env_core::task::ActionMode::JointAbsolute;
    let err = absolute.validate().unwrap_err();
    assert_eq!(err.field(), Some("action.modulation.enabled"), "{err}");
    let mut no_one = with_modulation(EnvConfig::builtin(TaskKind::Straight));
    no_one.task.action.modulation.stride_scale = [1.2, 1.5];
    let err = no_one.validate().unwrap_err();
    assert_eq!(err.field(), Some("action.modulation.stride_scale"), "{err}");
    let zero = commanded([0.0, 0.05]);
    let err = zero.validate().unwrap_err();
    assert_eq!(err.field(), Some("command.forward_speed_m_s"), "{err}");
    let mut unpaced = EnvConfig::builtin(TaskKind::Straight);
    unpaced.task.command.paces_gait = true;
    let err = unpaced.validate().unwrap_err();
    assert_eq!(err.field(), Some("command.paces_gait"), "{err}");
    let mut behind = EnvConfig::builtin(TaskKind::Straight);
    behind.task.reward.heading_lookahead_m = -0.3;
    let err = behind.validate().unwrap_err();
    assert_eq!(err.field(), Some("reward.heading_lookahead_m"), "{err}");
    let mut env = Env::new(with_modulation(EnvConfig::builtin(TaskKind::Straight)), 0).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    let err = env.step(&[0.0; 18], record.buffers()).unwrap_err();
    assert!(err.to_string().contains("expected 22 values"), "{err}");
}

#[test]
fn a_push_changes_the_body_velocity_by_its_size() {
    let mut env = Env::new(EnvConfig::paper_reproduction(TaskKind::Straight), 0).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    env.step(&[0.0; 18], record.buffers()).unwrap();
    let before = env.hexapod().body_state().linvel_m_s;
    let mut pushed = env.clone();
    pushed.push_body_for_testing([0.0, 0.2, 0.0]);
    pushed.step(&[0.0; 18], record.buffers()).unwrap();
    env.step(&[0.0; 18], record.buffers()).unwrap();
    let (a, b) = (env.hexapod().body_state(), pushed.hexapod().body_state());
    let moved_m = b.position_m[1] - a.position_m[1];
    eprintln!(
        "velocity before {before:?}, unpushed {:?}, pushed {:?}; moved {moved_m} m further",
        a.linvel_m_s, b.linvel_m_s
    );
    // The 0.2 m/s push moves the body sideways during the 40 ms step (2.7 mm, a
    // third of 0.2 x 0.04 m: the feet's friction and the legs arrest it), and the
    // step ends with the body still moving that way (0.021 m/s more: the state
    // the next step starts from).
    assert!(
        moved_m > 0.002,
        "the push carried through the step: {moved_m} m"
    );
    assert!(
        b.linvel_m_s[1] - a.linvel_m_s[1] > 0.01,
        "{:?} vs {:?}",
        a.linvel_m_s,
        b.linvel_m_s
    );
}

#[test]
fn the_factors_in_use_lag_the_action_and_tame_its_noise() {
    let config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Straight));
    let in_use = config.obs_layout().range("gait_modulation").unwrap();
    // A step of the stride action to +1 (x1.5): 63 % of the way in 0.5 s.
    let episode = run(config.clone(), 0, &modulated([1.0, 0.0, 0.0, 0.0]), 25);
    let stride = |k: usize| episode.records[k].obs[in_use.start] as f64;
    let rate = 1.0 - (-0.04f64 / 0.5).exp();
    assert!(
        (stride(0) - (1.0 + 0.5 * rate)).abs() < 1e-6,
        "{}",
        stride(0)
    );
    let after_12_steps = 1.0 + 0.5 * (1.0 - (1.0 - rate).powi(12));
    assert!((stride(11) - after_12_steps).abs() < 1e-6, "{}", stride(11));
    assert_eq!(
        episode.records[24].obs[in_use.start + 3],
        0.0,
        "no turn asked"
    );
    // Noise on the 4 modulation actions: with the lag, a fraction of the
    // energy it costs when the factors follow each step's action at once.
    let noisy_energy = |time_constant_s: f64| {
        let mut c = config.clone();
        c.task.action.modulation.time_constant_s = time_constant_s;
        noise_energy(c, &[18, 19, 20, 21])
    };
    let (at_once, lagged) = (noisy_energy(0.0), noisy_energy(0.5));
    eprintln!(
        "6 s of noise (std 0.37) on the modulation: {at_once:.1} J at once, {lagged:.1} J lagged"
    );
    assert!(lagged < 0.3 * at_once, "{lagged} vs {at_once}");
}

#[test]
fn the_tracked_speed_counts_whole_gait_periods_at_any_period_factor() {
    // At a period factor of 1.5 one gait period lasts 6 s: a window of 4 s of
    // the episode's time would read the walk's own swing within a period as a
    // change of speed; a window of 4 s of the gait's clock reads it steady.
    let config = with_modulation(commanded([0.03, 0.03]));
    let slow = run(config, 0, &modulated([0.0, 0.0, 0.5, 0.0]), 600);
    let speeds: Vec<f64> = slow.records[300..]
        .iter()
        .map(|r| r.metrics[metric("speed")] as f64)
        .collect();
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    let swing = speeds.iter().map(|v| (v - mean).abs()).fold(0.0, f64::max) / mean;
    let error = slow.last().metrics[metric("speed_error")];
    eprintln!("period x1.5, 12-24 s: tracked speed {mean:.4} m/s, swing +/-{swing:.3}, RMS error {error:.3}");
    assert!(
        (0.028..0.035).contains(&mean),
        "two thirds of 47.5 mm/s: {mean}"
    );
    assert!(swing < 0.05, "steady within 5 %: {swing}");
}

#[test]
fn a_phase_that_ends_modulated_hands_over_without_slamming_the_servos() {
    // The course's walk at period x1.3 ends 4.6 of its periods in, mid-stride,
    // when the turn starts at 24 s. Jumping from there to the turn's start
    // pose drove the joints at the servos' 6 rad/s; from the real pose, each
    // leg holds until its first swing and blends in, as the paper's own does.
    let config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Course));
    let speeds = config.obs_layout().range("joint_velocities").unwrap();
    let fastest = |e: &Episode, steps: std::ops::Range<usize>| {
        e.records[steps]
            .iter()
            .flat_map(|r| r.obs[speeds.clone()].iter())
            .fold(0.0f32, |m, w| m.max(w.abs()))
    };
    for period in [0.3, -0.4] {
        let episode = run(config.clone(), 0, &modulated([0.0, 0.0, period, 0.0]), 700);
        assert_eq!(episode.records.len(), 700, "period {period}: no fall");
        let (walking, switching) = (fastest(&episode, 500..600), fastest(&episode, 600..700));
        eprintln!("period {period}: fastest joint {walking} rad/s walking, {switching} after");
        assert!(
            switching < 1.5 * walking.max(1.0),
            "period {period}: {switching} rad/s after the switch, {walking} before"
        );
    }
}

#[test]
fn a_tripod_left_in_the_air_by_a_modulated_phase_lands_before_the_other_lifts() {
    // At twice the period (and the lift), the course's walk reaches 24 s with
    // tripod B mid-swing. The turn lifts tripod A first; had B held in the air
    // meanwhile, no foot would bear the body: it fell 4 cm and ended the
    // episode within 0.5 s (a course policy fell there in 14 of 100 episodes).
    let config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Course));
    let layout = config.obs_layout();
    let (height, contacts) = (
        layout.range("height").unwrap(),
        layout.range("foot_contacts").unwrap(),
    );
    for period in [1.0, 0.8, 0.5] {
        // The paper's gait to 21.6 s, then the clock slowed: 24 s falls mid-stride.
        let (paper, slowed) = (modulated([0.0; 4]), modulated([0.0, 1.0, period, 0.0]));
        let episode = run_changing(config.clone(), 0, &paper, 540, &slowed, 700);
        let lowest = |steps: std::ops::Range<usize>| {
            episode.records[steps]
                .iter()
                .map(|r| r.obs[height.start])
                .fold(f32::INFINITY, f32::min)
        };
        let fewest_feet = episode.records[600..]
            .iter()
            .map(|r| r.obs[contacts.clone()].iter().filter(|&&c| c > 0.5).count())
            .min()
            .unwrap_or(0);
        let (walking, switching) = (lowest(500..600), lowest(600..episode.records.len()));
        eprintln!(
            "period +{period}: body at least {walking:.4} m walking, {switching:.4} m after the \
             switch, {fewest_feet} feet down at the fewest"
        );
        assert_eq!(episode.records.len(), 700, "period +{period}: no fall");
        assert!(
            switching > walking - 0.01,
            "period +{period}: the body sank to {switching} m after the switch (from {walking})"
        );
        assert!(
            fewest_feet >= 3,
            "period +{period}: {fewest_feet} feet down"
        );
    }
}

#[test]
fn a_heading_lookahead_pays_a_walk_for_turning_back_to_the_road() {
    // straight_random's floor and pushes, the gait steering left throughout:
    // it leaves the road, and with a lookahead the heading term counts that.
    let mut config = EnvConfig::from_task("straight_random").unwrap();
    config.task.reward.heading = 1.0;
    let mut aiming = config.clone();
    aiming.task.reward.heading_lookahead_m = 0.3;
    let left = modulated([0.0, 0.0, 0.0, 1.0]);
    let (plain, aimed) = (
        run(config.clone(), 7, &left, 300),
        run(aiming, 7, &left, 300),
    );
    let poses = |e: &Episode| e.records.iter().map(|r| r.pose).collect::<Vec<_>>();
    assert_eq!(
        poses(&plain),
        poses(&aimed),
        "a reward term does not move the robot"
    );
    // Each step pays the change in |heading error + atan(road's left offset / 0.3 m)|,
    // both read from the observation.
    let layout = config.obs_layout();
    let (command, offset) = (
        layout.range("command").unwrap(),
        layout.range("route_offset").unwrap(),
    );
    let aim = |r: &StepRecord| {
        let heading_error = r.obs[command.start + 1] as f64;
        heading_error + (r.obs[offset.start + 1] as f64).atan2(0.3)
    };
    for k in 1..aimed.records.len() {
        let (before, now) = (&aimed.records[k - 1], &aimed.records[k]);
        let paid = now.terms[term("heading")] as f64;
        let expected = aim(before).abs() - aim(now).abs();
        assert!(
            (paid - expected).abs() < 1e-5,
            "step {k}: {paid} vs {expected}"
        );
    }
    let sum = |e: &Episode| {
        e.records
            .iter()
            .map(|r| r.terms[term("heading")] as f64)
            .sum::<f64>()
    };
    let (turned, left_road) = (sum(&plain), sum(&aimed));
    let off_road = aimed.last().metrics[metric("deviation")];
    eprintln!("heading term over 12 s: {turned} plain, {left_road} aimed; {off_road} m off");
    assert!(off_road > 0.05, "the walk left the road: {off_road} m");
    assert!(left_road < turned - 0.1, "{left_road} vs {turned}");
}

/// Energy in J over 6 s (150 steps) of `config` from seed 0 under noise on
/// the `noisy` actions: uniform in [-0.64, 0.64] (std 0.37), the others 0.
fn noise_energy(config: EnvConfig, noisy: &[usize]) -> f64 {
    let mut env = Env::new(config, 0).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    let mut state = 12345u64;
    for _ in 0..150 {
        let mut action = vec![0.0f32; 22];
        for &k in noisy {
            // A small LCG: reproducible without a dependency.
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            action[k] = ((state >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 1.28;
        }
        env.step(&action, record.buffers()).unwrap();
    }
    record.metrics[metric("energy")] as f64
}

/// [`noise_energy`] on the straight task's stride, lift and turn, per step or not.
fn shape_noise_energy(per_step: bool) -> f64 {
    let mut config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Straight));
    config.task.action.modulation.per_step = per_step;
    noise_energy(config, &[18, 19, 21])
}

#[test]
fn modulation_per_step_does_not_pay_for_a_restless_stride() {
    let (live, per_step) = (shape_noise_energy(false), shape_noise_energy(true));
    let config = with_modulation(EnvConfig::paper_reproduction(TaskKind::Straight));
    let gait = run(config, 0, &[0.0; 22], 150).last().metrics[metric("energy")] as f64;
    eprintln!(
        "6 s of noise on stride, lift and turn: {live:.2} J live, {per_step:.2} J per step; \
         the gait {gait:.2} J"
    );
    assert!(live > 2.0 * gait, "{live} vs the gait's {gait}");
    assert!(per_step < 1.3 * gait, "{per_step} vs the gait's {gait}");
}

#[test]
fn modulation_per_step_walks_a_held_stride_and_turn_as_far_a_step_later() {
    let live = with_modulation(EnvConfig::paper_reproduction(TaskKind::Straight));
    let mut per_step = live.clone();
    per_step.task.action.modulation.per_step = true;
    let walk = |config: &EnvConfig, m: [f32; 4]| {
        let episode = run(config.clone(), 0, &modulated(m), 300);
        assert_eq!(episode.records.len(), 300, "no fall under {m:?}");
        episode
    };
    let (zero_live, zero_per_step) = (walk(&live, [0.0; 4]), walk(&per_step, [0.0; 4]));
    for (k, (x, y)) in zero_live
        .records
        .iter()
        .zip(&zero_per_step.records)
        .enumerate()
    {
        assert_eq!(x.pose, y.pose, "step {k}: the zero action is the gait");
        assert_eq!(x.metrics, y.metrics, "step {k}");
    }
    // 12 s, 6 steps of each tripod: the first step is the one lifted off with
    // the factors at their lag's start, so per step walks about a step less.
    let along = |config: &EnvConfig| walk(config, [1.0, 0.0, 0.0, 0.0]).last().pose[0];
    let yaw = |config: &EnvConfig| walk(config, [0.0, 0.0, 0.0, 1.0]).last().pose[5];
    let (x_live, x_step) = (along(&live), along(&per_step));
    let (yaw_live, yaw_step) = (yaw(&live), yaw(&per_step));
    eprintln!(
        "12 s at stride x1.5: {x_live:.3} m live, {x_step:.3} m per step; \
         turn +1: {yaw_live:.3} rad live, {yaw_step:.3} per step"
    );
    assert!(
        (0.85..1.02).contains(&(x_step / x_live)),
        "{x_step} vs {x_live}"
    );
    assert!(
        (0.65..0.95).contains(&(yaw_step / yaw_live)),
        "{yaw_step} vs {yaw_live}"
    );
}
