//! The core of `hexapod-gym`, written in Rust: the hexapod of Liu et al. (2020),
//! "Motion Simulation of Bionic Hexapod Robot Based on ADAMS/MATLAB
//! Co-simulation" (J. Phys.: Conf. Ser. 1601 062032), simulated with rapier3d.
//!
//! The pieces, bottom up:
//! - [`robot::kinematics`]: one leg's forward and inverse kinematics, eq. (1)-(4);
//! - [`robot::mount`]: where the six legs sit on the body and their frames;
//! - [`gait`]: the straight (eq. 5-7) and turning (eq. 8) gaits as pure
//!   functions of time, giving 18 joint targets;
//! - [`gait::GaitSchedule`]: the walking plan of Table 2, gait after gait;
//! - [`robot_config`]: [`RobotConfig`], every physical number, checked against the gaits;
//! - [`physics`]: the rapier3d multibody with 18 position servos;
//! - [`terrain`]: flat road and pad, stairs, the paper's course;
//! - [`walk`]: the paper's experiment, the analytic gait on flat ground;
//! - [`task`]: routes, reward terms, metrics, success, the observation layout;
//! - [`mod@env`]: one environment (reset, step, residual actions on the gait),
//!   and its whole state as bytes ([`env::Env::snapshot`], [`env::Env::restore`]);
//! - [`vec_env`]: many environments on a rayon pool, with preallocated
//!   buffers and autoreset; results do not depend on the thread count.
//! - [`render`]: headless software rendering of the robot on its terrain
//!   into RGB frames (no GPU, no display).
//!
//! All numbers come from [`RobotConfig`] (`configs/robot.toml`) and
//! [`task::TaskConfig`] (`configs/tasks/*.toml`); [`env::EnvConfig::with_overrides`]
//! changes any of them by key.
//!
//! # Threads
//! rayon pools do not survive `fork()`: create a [`vec_env::VecEnv`] in the
//! process that steps it (one `VecEnv` is already parallel; a process pool of
//! them only oversubscribes the cores).
//!
//! ```no_run
//! use env_core::{gait::GaitKind, RobotConfig, Walk};
//! let config = RobotConfig::load("configs/robot.toml")?;
//! let mut walk = Walk::on_flat_ground(&config, GaitKind::Straight)?;
//! walk.run_for(24.0);
//! println!("{:?}", walk.summary().displacement_m);
//! # Ok::<(), env_core::CoreError>(())
//! ```

#![warn(missing_docs)]

pub mod env;
pub mod error;
pub mod gait;
mod overrides;
pub mod physics;
pub mod render;
pub mod robot;
pub mod robot_config;
pub mod task;
pub mod terrain;
mod validate;
pub mod vec_env;
pub mod walk;

pub use error::{CoreError, Result, StateProblem};
pub use overrides::SHORTHANDS;
pub use robot_config::RobotConfig;
pub use walk::{Walk, WalkSummary};
