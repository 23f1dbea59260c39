//! Many environments stepped in parallel: one rapier world each, a rayon pool,
//! preallocated batch buffers, automatic reset.
//!
//! A batch step reads an `[N, 18]` action slice (row-major) and writes every
//! result into [`VecBuffers`]. An environment whose episode ends is reset in
//! the same step: its row of `obs` is the new episode's first observation,
//! `terminal_obs` keeps the last one, and the per-step arrays (`terms`,
//! `metrics`, `pose`) describe the step that ended the episode. Environment `i`
//! is seeded with `seed + i`, as Gymnasium's vector envs do; results do not
//! depend on the number of threads.
//!
//! That is [`AutoresetMode::SameStep`], the default. With
//! [`AutoresetMode::NextStep`] (Gymnasium's default mode) an ended environment
//! keeps its last state, and its row of `obs` is its last observation; its next
//! step ignores the action and resets it instead (reward 0, neither terminated
//! nor truncated). Each environment draws the same random numbers in either
//! mode, so the episodes are the same, one step apart. `started` marks the
//! environments whose row holds a new episode's start after such a step.
//!
//! Construction resets every environment (seeded with `seed + i`), so it is
//! the first reset: a [`VecEnv::reset`] without a seed, before any step or
//! other reset, keeps those episodes rather than drawing new ones, and what a
//! face reports for its first `reset()` is the same whether it calls it or not. [`info`] names the
//! entries of an environment's `info` and where their values are.
//!
//! Faults stay inside their environment. A physics fault (a non-finite or
//! unphysical state) ends that episode with `physics_error` set and is
//! counted in [`VecEnv::physics_error_counts`]. A Rust panic inside one
//! environment's step or reset is caught there: that environment is reset,
//! the others complete the step, and the step returns [`CoreError::Panic`]
//! naming the environment (counted in [`VecEnv::panic_counts`]).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use rayon::prelude::*;

use crate::env::{Env, EnvConfig, StepBuffers, StepOutcome, NUM_METRICS, NUM_TERMS, POSE_DIM};
use crate::error::{CoreError, Result};
use crate::robot::mount::NUM_LEGS;

pub mod info;
mod snapshot;

/// The batch buffers, row-major `[N, ...]`, overwritten by every step.
#[derive(Clone, Debug, Default)]
pub struct VecBuffers {
    /// Observations `[N, obs_dim]`: after an episode ends, the next episode's first
    /// ([`AutoresetMode::SameStep`]) or the ended one's last (`NextStep`).
    pub obs: Vec<f32>,
    /// Rewards `[N]`.
    pub rewards: Vec<f32>,
    /// Fall or physics fault `[N]`.
    pub terminated: Vec<bool>,
    /// Time limit `[N]`.
    pub truncated: Vec<bool>,
    /// Physics fault `[N]` (implies `terminated`).
    pub physics_error: Vec<bool>,
    /// Entries of this step's action outside [-1, 1], clipped `[N]`.
    pub action_clipped: Vec<u32>,
    /// Reward terms `[N, NUM_TERMS]` of this step.
    pub terms: Vec<f32>,
    /// Metrics `[N, NUM_METRICS]` after this step (the ended episode's, where one ended).
    pub metrics: Vec<f32>,
    /// Body pose `[N, 6]` after this step: x, y, z, roll, pitch, yaw.
    pub pose: Vec<f32>,
    /// Normal force on each foot `[N, 6]` after this step, N.
    pub foot_forces: Vec<f32>,
    /// Last observation of the episode that ended `[N, obs_dim]` (valid where ended).
    pub terminal_obs: Vec<f32>,
    /// Return of the episode that ended `[N]` (valid where ended).
    pub episode_return: Vec<f32>,
    /// Length in steps of the episode that ended `[N]` (valid where ended).
    pub episode_length: Vec<u32>,
    /// [`AutoresetMode::NextStep`]: this step started the environment's next
    /// episode instead of stepping it (its action was ignored); its rows hold
    /// the new start `[N]`. False in `SameStep`, but for a restart left pending
    /// when the mode was switched from `NextStep`.
    pub started: Vec<bool>,
}

impl VecBuffers {
    fn new(num_envs: usize, obs_dim: usize) -> Self {
        VecBuffers {
            obs: vec![0.0; num_envs * obs_dim],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            physics_error: vec![false; num_envs],
            action_clipped: vec![0; num_envs],
            terms: vec![0.0; num_envs * NUM_TERMS],
            metrics: vec![0.0; num_envs * NUM_METRICS],
            pose: vec![0.0; num_envs * POSE_DIM],
            foot_forces: vec![0.0; num_envs * NUM_LEGS],
            terminal_obs: vec![0.0; num_envs * obs_dim],
            episode_return: vec![0.0; num_envs],
            episode_length: vec![0; num_envs],
            started: vec![false; num_envs],
        }
    }
}

/// When an environment whose episode ended starts the next one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AutoresetMode {
    /// In the step that ends the episode: `obs` holds the next episode's first
    /// observation, `terminal_obs` the last one.
    #[default]
    SameStep,
    /// In the environment's next step, which ignores the action: the step that
    /// ends the episode leaves its last observation in `obs`.
    NextStep,
}

/// N environments of one configuration.
pub struct VecEnv {
    envs: Vec<Env>,
    autoreset_mode: AutoresetMode,
    /// [`AutoresetMode::NextStep`]: the episode ended, the next step resets.
    reset_pending: Vec<bool>,
    /// No step or reset since construction: its seeded reset still stands.
    fresh: bool,
    running_return: Vec<f32>,
    physics_errors: Vec<u64>,
    panics: Vec<u64>,
    pool: rayon::ThreadPool,
    obs_dim: usize,
    action_dim: usize,
    buffers: VecBuffers,
}

impl VecEnv {
    /// `num_envs` environments of `config` on a pool of `num_threads` threads
    /// (0 = one per core), environment `i` seeded with `seed + i`.
    pub fn new(config: EnvConfig, num_envs: usize, num_threads: usize, seed: u64) -> Result<Self> {
        if num_envs == 0 {
            return Err(CoreError::config("num_envs", "must be >= 1 (got 0)"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(num_threads)
            .thread_name(|i| format!("hexapod-env-{i}"))
            .build()
            .map_err(|e| CoreError::config("num_threads", e.to_string()))?;
        let first = Env::new(config, seed)?;
        let obs_dim = first.obs_layout().dim();
        let action_dim = first.action_dim();
        let envs = vec![first; num_envs];
        let buffers = VecBuffers::new(num_envs, obs_dim);
        let mut venv = VecEnv {
            envs,
            autoreset_mode: AutoresetMode::default(),
            reset_pending: vec![false; num_envs],
            fresh: false, // set once construction's reset is done
            running_return: vec![0.0; num_envs],
            physics_errors: vec![0; num_envs],
            panics: vec![0; num_envs],
            pool,
            obs_dim,
            action_dim,
            buffers,
        };
        venv.reset(Some(seed))?;
        venv.fresh = true;
        Ok(venv)
    }

    /// Sets when ended episodes restart (see the module docs); an episode that
    /// already ended under [`AutoresetMode::NextStep`] still resets at its next step.
    pub fn set_autoreset_mode(&mut self, mode: AutoresetMode) {
        self.autoreset_mode = mode;
    }

    /// When ended episodes restart.
    pub fn autoreset_mode(&self) -> AutoresetMode {
        self.autoreset_mode
    }

    /// Number of environments.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Threads in the pool.
    pub fn num_threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Length of one observation.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Number of actions per environment (18; 22 with gait modulation).
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// The environments (read only).
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// The buffers of the last step or reset.
    pub fn buffers(&self) -> &VecBuffers {
        &self.buffers
    }

    /// Physics faults of each environment since it was built `[N]`.
    pub fn physics_error_counts(&self) -> &[u64] {
        &self.physics_errors
    }

    /// Panics caught in each environment since it was built `[N]`.
    pub fn panic_counts(&self) -> &[u64] {
        &self.panics
    }

    /// Resets every environment (reseeding environment `i` with `seed + i`
    /// if `seed` is given): `obs`, `pose` and `metrics` then describe the
    /// episodes' starts. The first reset without a seed, before any step or
    /// other reset, keeps the episodes construction started (see the module docs).
    /// Errors: a panic inside one environment ([`CoreError::Panic`]).
    pub fn reset(&mut self, seed: Option<u64>) -> Result<()> {
        if seed.is_none() && std::mem::take(&mut self.fresh) {
            return Ok(());
        }
        self.reset_rows(|i| Reseed::With(seed.map(|s| s.wrapping_add(i as u64))))
    }

    /// Resets every environment, environment `i` reseeded with `seeds[i]` where
    /// that is given and continuing its own random stream where it is `None`
    /// (a list of `None` resets them all, after construction too: only
    /// [`VecEnv::reset`]`(None)` keeps construction's episodes).
    /// Errors: a list of the wrong length (nothing is reset), a panic inside one
    /// environment ([`CoreError::Panic`], the others are reset).
    pub fn reset_each(&mut self, seeds: &[Option<u64>]) -> Result<()> {
        self.check_len("seeds", seeds.len())?;
        self.reset_rows(|i| Reseed::With(seeds[i]))
    }

    /// Resets the environments where `mask` is true (reseeding with `seed + i`);
    /// their rows of `obs`, `pose` and `metrics` then describe the new starts.
    /// Errors: a mask of the wrong length (nothing is reset), a panic inside
    /// one environment ([`CoreError::Panic`], the others are reset).
    pub fn reset_where(&mut self, mask: &[bool], seed: Option<u64>) -> Result<()> {
        self.check_len("reset mask", mask.len())?;
        self.reset_rows(|i| match mask[i] {
            true => Reseed::With(seed.map(|s| s.wrapping_add(i as u64))),
            false => Reseed::Keep,
        })
    }

    /// Sets each environment's curriculum level ([`Env::set_difficulty`]) for
    /// its episodes from its next reset (an autoreset included). Errors: a list
    /// of the wrong length or a level outside [0, 1]; then no level changes.
    pub fn set_difficulty(&mut self, levels: &[f64]) -> Result<()> {
        self.check_len("difficulty levels", levels.len())?;
        for (i, &level) in levels.iter().enumerate() {
            crate::env::check_difficulty(&format!("difficulty[{i}]"), level)?;
        }
        for (env, &level) in self.envs.iter_mut().zip(levels) {
            env.set_difficulty(level)?; // checked above: cannot fail
        }
        Ok(())
    }

    fn check_len(&self, what: &str, len: usize) -> Result<()> {
        if len == self.envs.len() {
            return Ok(());
        }
        Err(CoreError::Action(format!(
            "{what}: expected {} entries, got {len}",
            self.envs.len()
        )))
    }

    /// Resets each environment `i` as `reseed(i)` says.
    fn reset_rows(&mut self, reseed: impl Fn(usize) -> Reseed + Sync) -> Result<()> {
        self.fresh = false;
        let dim = self.obs_dim;
        let b = &mut self.buffers;
        let rows = (
            self.envs.par_iter_mut(),
            b.obs.par_chunks_mut(dim),
            b.pose.par_chunks_mut(POSE_DIM),
            b.foot_forces.par_chunks_mut(NUM_LEGS),
            b.metrics.par_chunks_mut(NUM_METRICS),
            self.running_return.par_iter_mut(),
            self.reset_pending.par_iter_mut(),
        );
        let panicked = Mutex::new(Vec::new());
        self.pool.install(|| {
            rows.into_par_iter().enumerate().for_each(
                |(i, (env, obs, pose, forces, metrics, running, pending))| {
                    if let Reseed::With(seed) = reseed(i) {
                        *pending = false;
                        let result = catch_unwind(AssertUnwindSafe(|| env.reset(seed, obs)));
                        if let Err(payload) = result {
                            record_panic(&panicked, i, payload);
                        }
                        write_start(env, metrics, pose, forces);
                        *running = 0.0;
                    }
                },
            );
        });
        self.report_panics(panicked)
    }

    /// One batch step with `actions` (`[N, action_dim]` row-major). Invalid input
    /// (wrong length, a non-finite entry) is rejected before any environment moves.
    ///
    /// A panic inside one environment is caught there: it is reset (its row
    /// of the buffers then holds its new start, `terminated` and
    /// `physics_error` set), the others take the step, and the result is
    /// [`CoreError::Panic`] naming the first environment that panicked.
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        self.check_actions(actions)?;
        self.fresh = false;
        let dim = self.obs_dim;
        let b = &mut self.buffers;
        let rows = (
            self.envs.par_iter_mut(),
            actions.par_chunks(self.action_dim),
            b.obs.par_chunks_mut(dim),
            b.terminal_obs.par_chunks_mut(dim),
            b.terms.par_chunks_mut(NUM_TERMS),
            b.metrics.par_chunks_mut(NUM_METRICS),
            (
                b.pose.par_chunks_mut(POSE_DIM),
                b.foot_forces.par_chunks_mut(NUM_LEGS),
            ),
            self.running_return.par_iter_mut(),
            (
                b.rewards.par_iter_mut(),
                b.terminated.par_iter_mut(),
                b.truncated.par_iter_mut(),
            ),
            (
                b.physics_error.par_iter_mut(),
                b.episode_return.par_iter_mut(),
                b.episode_length.par_iter_mut(),
            ),
            (
                b.action_clipped.par_iter_mut(),
                self.physics_errors.par_iter_mut(),
                self.reset_pending.par_iter_mut(),
                b.started.par_iter_mut(),
            ),
        );
        let next_step = self.autoreset_mode == AutoresetMode::NextStep;
        let panicked = Mutex::new(Vec::new());
        self.pool.install(|| {
            rows.into_par_iter().enumerate().for_each(
                |(
                    i,
                    (
                        env,
                        action,
                        obs,
                        terminal_obs,
                        terms,
                        metrics,
                        (pose, foot_forces),
                        running,
                        flags,
                        episode,
                        (clipped, fault_count, pending, started),
                    ),
                )| {
                    let (reward, terminated, truncated) = flags;
                    let (physics_error, episode_return, episode_length) = episode;
                    let stepped = catch_unwind(AssertUnwindSafe(|| {
                        *started = std::mem::take(pending);
                        if *started {
                            // NextStep: this step starts the next episode instead.
                            env.reset(None, obs);
                            terms.fill(0.0);
                            write_start(env, metrics, pose, foot_forces);
                            (*reward, *terminated, *truncated) = (0.0, false, false);
                            (*physics_error, *clipped) = (false, 0);
                            return;
                        }
                        let out = StepBuffers {
                            obs: &mut *obs,
                            terms: &mut *terms,
                            metrics: &mut *metrics,
                            pose: &mut *pose,
                            foot_forces: &mut *foot_forces,
                        };
                        let outcome = env.step(action, out).unwrap_or_else(|_| {
                            unreachable!("actions were checked before stepping")
                        });
                        let StepOutcome {
                            reward: r,
                            terminated: term,
                            truncated: trunc,
                            physics_error: fault,
                            action_clipped: n_clipped,
                        } = outcome;
                        *running += r;
                        (*reward, *terminated, *truncated) = (r, term, trunc);
                        (*physics_error, *clipped) = (fault, n_clipped);
                        *fault_count += u64::from(fault);
                        if term || trunc {
                            terminal_obs.copy_from_slice(obs);
                            *episode_return = *running;
                            *episode_length = env.episode_steps() as u32;
                            *running = 0.0;
                            if next_step {
                                *pending = true;
                            } else {
                                env.reset(None, obs);
                            }
                        }
                    }));
                    if let Err(payload) = stepped {
                        record_panic(&panicked, i, payload);
                        (*pending, *started) = (false, false);
                        // The state is suspect: a new episode from the template replaces it.
                        let reset = catch_unwind(AssertUnwindSafe(|| env.reset(None, obs)));
                        if let Err(payload) = reset {
                            record_panic(&panicked, i, payload);
                        }
                        terms.fill(0.0);
                        write_start(env, metrics, pose, foot_forces);
                        terminal_obs.copy_from_slice(obs);
                        (*reward, *terminated, *truncated) = (0.0, true, false);
                        (*physics_error, *clipped) = (true, 0);
                        *episode_return = *running;
                        *episode_length = 0;
                        *running = 0.0;
                    }
                },
            );
        });
        self.report_panics(panicked)
    }

    /// Counts the caught panics; the first (lowest environment index) becomes the error.
    fn report_panics(&mut self, panicked: Mutex<Vec<(usize, String)>>) -> Result<()> {
        let mut panicked = panicked.into_inner().unwrap_or_else(|e| e.into_inner());
        panicked.sort();
        for &(i, _) in &panicked {
            self.panics[i] += 1;
        }
        match panicked.into_iter().next() {
            None => Ok(()),
            Some((env, message)) => Err(CoreError::Panic { env, message }),
        }
    }

    /// Test hook: corrupts environment `i`'s physics state.
    #[doc(hidden)]
    pub fn corrupt_state_for_testing(&mut self, i: usize) {
        self.fresh = false;
        self.envs[i].corrupt_state_for_testing();
    }

    /// Test hook: environment `i` panics at its next step.
    #[doc(hidden)]
    pub fn panic_at_next_step_for_testing(&mut self, i: usize) {
        self.fresh = false;
        self.envs[i].panic_at_next_step_for_testing();
    }

    fn check_actions(&self, actions: &[f32]) -> Result<()> {
        let dim = self.action_dim;
        let expected = self.envs.len() * dim;
        if actions.len() != expected {
            return Err(CoreError::Action(format!(
                "expected {} x {dim} = {expected} values, got {}",
                self.envs.len(),
                actions.len()
            )));
        }
        for (i, (env, row)) in self.envs.iter().zip(actions.chunks(dim)).enumerate() {
            env.check_action(row).map_err(|e| match e {
                CoreError::Action(message) => {
                    CoreError::Action(format!("environment {i}: {message}"))
                }
                other => other,
            })?;
        }
        Ok(())
    }
}

/// What a reset does to one environment.
enum Reseed {
    /// Leaves it as it is.
    Keep,
    /// Starts a new episode, reseeded with the seed if one is given (as `Env::reset`).
    With(Option<u64>),
}

/// Writes the metrics, pose and foot forces of `env`'s new episode's start into
/// its rows (after a reset, a NextStep restart, or a caught panic's reset).
fn write_start(env: &Env, metrics: &mut [f32], pose: &mut [f32], foot_forces: &mut [f32]) {
    metrics.copy_from_slice(env.metrics());
    env.write_pose(pose);
    env.write_foot_forces(foot_forces);
}

/// Notes a caught panic of environment `i` with its message.
fn record_panic(
    panicked: &Mutex<Vec<(usize, String)>>,
    i: usize,
    payload: Box<dyn std::any::Any + Send>,
) {
    let message = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_owned());
    panicked
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push((i, message));
}
