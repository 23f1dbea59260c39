//! A saved tracker (`env/snapshot.rs`) holds this episode's bookkeeping, not
//! its config: that is the environment's, whose hash the state carries.

use std::sync::LazyLock;

use super::{TaskConfig, TaskKind, TaskTracker};

/// The config a decoded tracker holds until [`TaskTracker::adopt_config`].
pub(super) fn unsaved_config() -> TaskConfig {
    static PLACEHOLDER: LazyLock<TaskConfig> =
        LazyLock::new(|| TaskConfig::builtin(TaskKind::Straight));
    PLACEHOLDER.clone()
}

impl TaskTracker {
    /// Takes the config of `previous`, the tracker a decoded one replaces
    /// (the config is not saved: it is the environment's).
    pub(crate) fn adopt_config(&mut self, previous: &mut TaskTracker) {
        std::mem::swap(&mut self.config, &mut previous.config);
    }
}
