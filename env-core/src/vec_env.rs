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

use rayon::prelude::*;

use crate::env::{
    Env, EnvConfig, StepBuffers, StepOutcome, ACTION_DIM, NUM_METRICS, NUM_TERMS, POSE_DIM,
};
use crate::error::{CoreError, Result};
use crate::robot::mount::NUM_LEGS;

/// The batch buffers, row-major `[N, ...]`, overwritten by every step.
#[derive(Clone, Debug, Default)]
pub struct VecBuffers {
    /// Observations `[N, obs_dim]`: after an episode ends, the next episode's first.
    pub obs: Vec<f32>,
    /// Rewards `[N]`.
    pub rewards: Vec<f32>,
    /// Fall or physics fault `[N]`.
    pub terminated: Vec<bool>,
    /// Time limit `[N]`.
    pub truncated: Vec<bool>,
    /// Physics fault `[N]` (implies `terminated`).
    pub physics_error: Vec<bool>,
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
}

impl VecBuffers {
    fn new(num_envs: usize, obs_dim: usize) -> Self {
        VecBuffers {
            obs: vec![0.0; num_envs * obs_dim],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            physics_error: vec![false; num_envs],
            terms: vec![0.0; num_envs * NUM_TERMS],
            metrics: vec![0.0; num_envs * NUM_METRICS],
            pose: vec![0.0; num_envs * POSE_DIM],
            foot_forces: vec![0.0; num_envs * NUM_LEGS],
            terminal_obs: vec![0.0; num_envs * obs_dim],
            episode_return: vec![0.0; num_envs],
            episode_length: vec![0; num_envs],
        }
    }
}

/// N environments of one configuration.
pub struct VecEnv {
    envs: Vec<Env>,
    running_return: Vec<f32>,
    pool: rayon::ThreadPool,
    obs_dim: usize,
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
        let envs = vec![first; num_envs];
        let buffers = VecBuffers::new(num_envs, obs_dim);
        let mut venv = VecEnv {
            envs,
            running_return: vec![0.0; num_envs],
            pool,
            obs_dim,
            buffers,
        };
        venv.reset(Some(seed));
        Ok(venv)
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

    /// The environments (read only).
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// The buffers of the last step or reset.
    pub fn buffers(&self) -> &VecBuffers {
        &self.buffers
    }

    /// Resets every environment (reseeding environment `i` with `seed + i`
    /// if `seed` is given): `obs`, `pose` and `metrics` then describe the
    /// episodes' starts.
    pub fn reset(&mut self, seed: Option<u64>) {
        let mask = vec![true; self.envs.len()];
        self.reset_where(&mask, seed)
            .expect("a full mask has the right length");
    }

    /// Resets the environments where `mask` is true (reseeding with `seed + i`);
    /// their rows of `obs`, `pose` and `metrics` then describe the new starts.
    pub fn reset_where(&mut self, mask: &[bool], seed: Option<u64>) -> Result<()> {
        if mask.len() != self.envs.len() {
            return Err(CoreError::Action(format!(
                "reset mask: expected {} entries, got {}",
                self.envs.len(),
                mask.len()
            )));
        }
        let dim = self.obs_dim;
        let b = &mut self.buffers;
        let rows = (
            self.envs.par_iter_mut(),
            b.obs.par_chunks_mut(dim),
            b.pose.par_chunks_mut(POSE_DIM),
            b.foot_forces.par_chunks_mut(NUM_LEGS),
            b.metrics.par_chunks_mut(NUM_METRICS),
            self.running_return.par_iter_mut(),
            mask.par_iter(),
        );
        self.pool.install(|| {
            rows.into_par_iter().enumerate().for_each(
                |(i, (env, obs, pose, forces, metrics, running, &reset))| {
                    if reset {
                        env.reset(seed.map(|s| s.wrapping_add(i as u64)), obs);
                        env.write_pose(pose);
                        env.write_foot_forces(forces);
                        metrics.copy_from_slice(env.metrics());
                        *running = 0.0;
                    }
                },
            );
        });
        Ok(())
    }

    /// One batch step with `actions` (`[N, 18]` row-major). Invalid input
    /// (wrong length, a non-finite entry) is rejected before any environment moves.
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        self.check_actions(actions)?;
        let dim = self.obs_dim;
        let b = &mut self.buffers;
        let rows = (
            self.envs.par_iter_mut(),
            actions.par_chunks(ACTION_DIM),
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
        );
        self.pool.install(|| {
            rows.into_par_iter().for_each(
                |(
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
                )| {
                    let (reward, terminated, truncated) = flags;
                    let (physics_error, episode_return, episode_length) = episode;
                    let out = StepBuffers {
                        obs: &mut *obs,
                        terms,
                        metrics,
                        pose,
                        foot_forces,
                    };
                    let outcome = env
                        .step(action, out)
                        .unwrap_or_else(|_| unreachable!("actions were checked before stepping"));
                    let StepOutcome {
                        reward: r,
                        terminated: term,
                        truncated: trunc,
                        physics_error: fault,
                    } = outcome;
                    *running += r;
                    (*reward, *terminated, *truncated, *physics_error) = (r, term, trunc, fault);
                    if term || trunc {
                        terminal_obs.copy_from_slice(obs);
                        *episode_return = *running;
                        *episode_length = env.episode_steps() as u32;
                        *running = 0.0;
                        env.reset(None, obs);
                    }
                },
            );
        });
        Ok(())
    }

    /// Test hook: corrupts environment `i`'s physics state.
    #[doc(hidden)]
    pub fn corrupt_state_for_testing(&mut self, i: usize) {
        self.envs[i].corrupt_state_for_testing();
    }

    fn check_actions(&self, actions: &[f32]) -> Result<()> {
        let expected = self.envs.len() * ACTION_DIM;
        if actions.len() != expected {
            return Err(CoreError::Action(format!(
                "expected {} x {ACTION_DIM} = {expected} values, got {}",
                self.envs.len(),
                actions.len()
            )));
        }
        for (i, row) in actions.chunks(ACTION_DIM).enumerate() {
            Env::check_action(row)
                .map_err(|e| CoreError::Action(format!("environment {i}: {e}")))?;
        }
        Ok(())
    }
}
