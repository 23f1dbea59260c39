//! [`EnvConfig`]: the robot and the task an environment is made from, and
//! what follows from the pair (control period, episode length, observation
//! layout).

use crate::error::{CoreError, Result};
use crate::robot_config::RobotConfig;
use crate::task::{ObsLayout, ObsOptions, TaskConfig, TaskKind};

/// The robot and the task: everything an environment is made from.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvConfig {
    /// The robot (`configs/robot.toml`).
    pub robot: RobotConfig,
    /// The task (`configs/tasks/<task>.toml`).
    pub task: TaskConfig,
}

impl EnvConfig {
    /// The shipped robot with the shipped configuration of `task`.
    pub fn builtin(task: TaskKind) -> Self {
        EnvConfig {
            robot: RobotConfig::default(),
            task: TaskConfig::builtin(task),
        }
    }

    /// The shipped robot with a task given by name (`"straight"`, ...: the
    /// shipped config) or by a path ending in `.toml` (a task file read now,
    /// see [`TaskConfig::from_file`]). A name that is neither is an error
    /// listing the task names.
    pub fn from_task(task: &str) -> Result<Self> {
        let task = if task.ends_with(".toml") {
            TaskConfig::from_file(task)?
        } else {
            TaskConfig::builtin_named(task)?
        };
        Ok(EnvConfig {
            robot: RobotConfig::default(),
            task,
        })
    }

    /// The shipped task with no reset noise: the paper's experiment, whose
    /// every episode is the same (the default noise makes seeds matter).
    pub fn paper_reproduction(task: TaskKind) -> Self {
        let mut config = Self::builtin(task);
        config.task.reset.joint_noise_rad = 0.0;
        config.task.reset.yaw_noise_rad = 0.0;
        config
    }

    /// Validates both parts, and what one asks of the other.
    pub fn validate(&self) -> Result<()> {
        self.robot.validate()?;
        self.task.validate()?;
        self.check_drawn_physics_steps()?;
        self.check_action_latency()
    }

    /// The servos' latency ends within the control step it delays.
    fn check_action_latency(&self) -> Result<()> {
        let period_s = self.control_dt_s();
        let [_, hi] = self.task.randomization.action_latency_s;
        if hi > period_s {
            return Err(CoreError::config(
                "randomization.action_latency_s",
                format!("{hi} s is longer than the control period {period_s} s"),
            ));
        }
        Ok(())
    }

    /// Each physics step an episode may draw divides the control period.
    fn check_drawn_physics_steps(&self) -> Result<()> {
        let period_s = self.control_dt_s();
        for &dt_s in &self.task.randomization.physics_dt_s {
            let steps = self.physics_steps_per_action(dt_s) as f64;
            if steps < 1.0 || (steps * dt_s - period_s).abs() > 1e-9 * period_s {
                return Err(CoreError::config(
                    "randomization.physics_dt_s",
                    format!(
                        "{dt_s} s does not divide the control period {period_s} s \
                         (physics.dt_s x action_repeat)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Control period in s: `action_repeat` physics steps.
    pub fn control_dt_s(&self) -> f64 {
        self.robot.physics.dt_s * self.task.action_repeat as f64
    }

    /// Physics steps of `dt_s` in one control period (`action_repeat` at the
    /// robot's own step).
    pub fn physics_steps_per_action(&self, dt_s: f64) -> usize {
        (self.control_dt_s() / dt_s).round() as usize
    }

    /// Control steps per episode before truncation.
    pub fn max_episode_steps(&self) -> usize {
        self.task.max_episode_steps(self.robot.physics.dt_s)
    }

    /// The observation layout of this configuration.
    pub fn obs_layout(&self) -> ObsLayout {
        let o = &self.task.observation;
        let points = if o.height_scan {
            o.scan_forward_m.len() * o.scan_lateral_m.len()
        } else {
            0
        };
        ObsLayout::new(&ObsOptions {
            route_offset: o.route_offset,
            scan_points: points,
            modulation: self.task.action.modulation.enabled,
            tracked_speed: o.tracked_speed,
            phase_time_left: o.phase_time_left,
        })
    }

    /// Number of actions: 18 joints, plus 4 with gait modulation.
    pub fn action_dim(&self) -> usize {
        self.task.action_dim()
    }
}
