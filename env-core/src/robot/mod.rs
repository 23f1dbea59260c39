//! The robot as a mechanism: leg kinematics (paper eq. 1-4) and the six leg
//! mounts. Pure geometry, no physics: the rapier3d model is [`crate::physics`],
//! the robot's numbers [`crate::robot_config`].

pub mod kinematics;
pub mod mount;

/// Joint angles of the six legs, `[alpha, beta, gamma]` per leg, rad, legs 1..6.
pub type LegAngles = [kinematics::JointAngles; mount::NUM_LEGS];
