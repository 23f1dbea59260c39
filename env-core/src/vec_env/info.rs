//! What an environment's `info` holds, entry by entry, and where each entry's
//! values are in the batch buffers.
//!
//! The Python faces turn this one layout into Gymnasium's shapes: a dict per
//! environment (`HexapodEnv`, SB3's `VecEnv`) or one column per key
//! (Gymnasium's `VectorEnv`). Keeping the names and their order here means the
//! faces cannot disagree about them.

use crate::task::{METRICS, REWARD_TERMS};

/// The info names of the pose's first five columns. The sixth, the yaw, is the
/// `yaw` metric instead: the same heading, unwrapped, so it is not repeated.
pub const POSE_INFO_KEYS: [&str; 5] = ["x_position", "y_position", "z_position", "roll", "pitch"];

/// Where one info entry's values are, per environment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InfoSource {
    /// Column `j` of the pose `[N, 6]`, a float.
    Pose(usize),
    /// Column `j` of the weighted reward terms `[N, NUM_TERMS]`, a float.
    Term(usize),
    /// Column `j` of the metrics `[N, NUM_METRICS]`, a float.
    Metric(usize),
    /// The physics-fault flag `[N]`, a bool.
    PhysicsError,
    /// The count of clipped action entries `[N]`, an integer.
    ActionClipped,
    /// The row of foot normal forces `[N, 6]`, legs 1-6, N: an array.
    FootForces,
}

/// One info entry: its key and where its values are.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InfoKey {
    /// The key, as in `info[name]`.
    pub name: String,
    /// Where its values are.
    pub source: InfoSource,
}

impl InfoKey {
    fn new(name: impl Into<String>, source: InfoSource) -> Self {
        InfoKey {
            name: name.into(),
            source,
        }
    }
}

/// Every entry of a step's info, in order: the pose, the reward terms
/// (`reward_<term>`), the metrics, `physics_error`, `action_clipped`, `foot_forces`.
pub fn step_info_keys() -> Vec<InfoKey> {
    let terms = REWARD_TERMS
        .iter()
        .enumerate()
        .map(|(j, term)| InfoKey::new(format!("reward_{term}"), InfoSource::Term(j)));
    let mut keys = pose_keys();
    keys.extend(terms);
    keys.extend(metric_keys());
    keys.push(InfoKey::new("physics_error", InfoSource::PhysicsError));
    keys.push(InfoKey::new("action_clipped", InfoSource::ActionClipped));
    keys.push(InfoKey::new("foot_forces", InfoSource::FootForces));
    keys
}

/// The entries of an episode start's info (after a reset): the pose and the metrics.
pub fn start_info_keys() -> Vec<InfoKey> {
    let mut keys = pose_keys();
    keys.extend(metric_keys());
    keys
}

fn pose_keys() -> Vec<InfoKey> {
    POSE_INFO_KEYS
        .iter()
        .enumerate()
        .map(|(j, name)| InfoKey::new(*name, InfoSource::Pose(j)))
        .collect()
}

fn metric_keys() -> impl Iterator<Item = InfoKey> {
    METRICS
        .iter()
        .enumerate()
        .map(|(j, name)| InfoKey::new(*name, InfoSource::Metric(j)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{NUM_METRICS, NUM_TERMS};
    use crate::task::SUCCESS_METRIC;

    #[test]
    fn a_start_info_is_the_step_infos_pose_and_metrics() {
        let at_start =
            |k: &InfoKey| matches!(k.source, InfoSource::Pose(_) | InfoSource::Metric(_));
        let step: Vec<_> = step_info_keys().into_iter().filter(at_start).collect();
        assert_eq!(step, start_info_keys());
        assert_eq!(METRICS[SUCCESS_METRIC], "success");
    }

    #[test]
    fn info_keys_are_unique_and_the_height_term_is_not_the_image_height() {
        let keys = step_info_keys();
        let mut names: Vec<_> = keys.iter().map(|k| k.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), keys.len());
        assert!(names.contains(&"reward_height"));
        assert_eq!(keys.len(), 5 + NUM_TERMS + NUM_METRICS + 3);
    }
}
