//! Placing the robot anywhere on its terrain: a pose at a world point, the
//! drop that brings its lowest collider onto the ground, and its clock.

use rapier3d::prelude::*;

use super::{Hexapod, LegAngles, NUM_JOINTS};
use crate::terrain::drop_to_terrain_m;

impl Hexapod {
    /// Puts the robot at rest: body centre at world `position_m` facing
    /// `yaw_rad` (level), legs at `angles`, clock at zero. Nothing checks the
    /// terrain: [`Self::drop_to_terrain_m`] says how far it is.
    pub fn set_pose_at(&mut self, angles: &LegAngles, position_m: [f64; 3], yaw_rad: f64) {
        let [x, y, z] = position_m.map(|c| c as Real);
        let pose = Pose::from_parts(
            Vector::new(x, y, z),
            Rotation::from_rotation_z(yaw_rad as Real),
        );
        self.world.bodies[self.body].set_position(pose, true);
        self.multibody_mut().generalized_velocity_mut().fill(0.0);
        self.pose_legs(angles);
        self.modes = [super::ServoMode::Track; NUM_JOINTS];
        self.laws = [(0.0, 0.0); NUM_JOINTS];
        self.torques = [0.0; NUM_JOINTS];
        self.speeds_before_cap = [0.0; NUM_JOINTS];
        self.steps = 0;
    }

    /// How far the whole robot, as posed, can move straight down before its
    /// first collider (body, a link's capsule or a foot) touches the terrain,
    /// m: 0 if one touches or penetrates it already, None if none meets it
    /// within `max_m`. Read from the bodies' poses, so current right after
    /// [`Self::set_pose_at`], before any step.
    pub fn drop_to_terrain_m(&self, max_m: f64) -> Option<f64> {
        let bodies = &self.world.bodies;
        let links = self.link_bodies();
        std::iter::once(self.body)
            .chain(links.into_iter().flatten())
            .flat_map(|handle| {
                let body = &bodies[handle];
                let pose = *body.position();
                body.colliders().iter().map(move |&c| (pose, c))
            })
            .filter_map(|(body_pose, c)| {
                let collider = &self.world.colliders[c];
                let local = collider.position_wrt_parent().copied().unwrap_or_default();
                let pose = body_pose * local;
                drop_to_terrain_m(&self.world, collider.shape(), &pose, max_m)
            })
            .reduce(f64::min)
    }

    /// Sets the clock to `steps` physics steps ([`Self::time_s`] = steps x
    /// dt): a robot placed where a plan has it at that time goes on from there.
    pub fn set_clock_steps(&mut self, steps: u64) {
        self.steps = steps;
    }
}
