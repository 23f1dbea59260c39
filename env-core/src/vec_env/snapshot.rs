//! Saved states of some of a vector env's environments: [`VecEnv::snapshot`]
//! and [`VecEnv::restore`] (the state's contents: `env::snapshot`).

use super::{VecEnv, NUM_LEGS, NUM_METRICS, POSE_DIM};
use crate::env::Bookkeeping;
use crate::error::{CoreError, Result, StateProblem};

impl VecEnv {
    /// The states of the environments at `indices`, in that order: each
    /// environment's whole state with this vector env's bookkeeping of it (a
    /// pending NextStep reset, the running return).
    ///
    /// Errors: an index out of range ([`StateProblem::Indices`]).
    pub fn snapshot(&self, indices: &[usize]) -> Result<Vec<Vec<u8>>> {
        self.check_indices(indices)?;
        Ok(indices
            .iter()
            .map(|&i| {
                self.envs[i].snapshot_with(Bookkeeping {
                    reset_pending: self.reset_pending[i],
                    running_return: self.running_return[i],
                })
            })
            .collect())
    }

    /// Restores `states[k]` into the environment `indices[k]` (a state from any
    /// environment of this configuration, this vector env's or another's, in
    /// this process or another); the other environments are untouched. The
    /// restored rows of the buffers (`obs`, `metrics`, `pose`, `foot_forces`)
    /// then hold the restored state's last observation and readings.
    ///
    /// Every state is decoded and checked first: an error (an index out of
    /// range or twice, as many states as indices, a refused state naming its
    /// position) leaves every environment as it was.
    pub fn restore(&mut self, indices: &[usize], states: &[&[u8]]) -> Result<()> {
        self.check_indices(indices)?;
        if states.len() != indices.len() {
            return Err(CoreError::State {
                problem: StateProblem::Indices,
                detail: format!(
                    "{} states for {} indices (one state per index)",
                    states.len(),
                    indices.len()
                ),
            });
        }
        let mut seen = vec![false; self.envs.len()];
        for &i in indices {
            if std::mem::replace(&mut seen[i], true) {
                return Err(CoreError::State {
                    problem: StateProblem::Indices,
                    detail: format!("environment {i} is named twice"),
                });
            }
        }
        let decoded = indices
            .iter()
            .zip(states)
            .enumerate()
            .map(|(k, (&i, bytes))| {
                self.envs[i].decode_state(bytes).map_err(|e| match e {
                    CoreError::State { problem, detail } => CoreError::State {
                        problem,
                        detail: format!("state {k} (for environment {i}): {detail}"),
                    },
                    other => other,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        self.fresh = false;
        let dim = self.obs_dim;
        for (&i, state) in indices.iter().zip(decoded) {
            let env = &mut self.envs[i];
            let bookkeeping = env.apply_state(state);
            self.reset_pending[i] = bookkeeping.reset_pending;
            self.running_return[i] = bookkeeping.running_return;
            let b = &mut self.buffers;
            b.obs[i * dim..(i + 1) * dim].copy_from_slice(env.last_observation());
            b.metrics[i * NUM_METRICS..(i + 1) * NUM_METRICS].copy_from_slice(env.metrics());
            env.write_pose(&mut b.pose[i * POSE_DIM..(i + 1) * POSE_DIM]);
            env.write_foot_forces(&mut b.foot_forces[i * NUM_LEGS..(i + 1) * NUM_LEGS]);
        }
        Ok(())
    }

    fn check_indices(&self, indices: &[usize]) -> Result<()> {
        match indices.iter().find(|&&i| i >= self.envs.len()) {
            None => Ok(()),
            Some(i) => Err(CoreError::State {
                problem: StateProblem::Indices,
                detail: format!(
                    "environment {i} out of range: this vector env has {}",
                    self.envs.len()
                ),
            }),
        }
    }
}
