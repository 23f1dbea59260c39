//! The robot: leg kinematics (paper eq. 1-4), leg mounts, the rapier3d model.

pub mod kinematics;
pub mod model;
pub mod mount;
