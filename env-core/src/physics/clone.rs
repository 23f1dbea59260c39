//! Copying a hexapod into a fresh rapier world (resets start from a prepared template).

use rapier3d::prelude::*;

use super::Hexapod;

impl Clone for Hexapod {
    /// A copy in a fresh world: every set is cloned, the pipelines (caches
    /// only) are new. Resetting from a prepared template is such a copy.
    fn clone(&self) -> Self {
        let w = &self.world;
        let world = PhysicsWorld {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            physics_pipeline: PhysicsPipeline::new(),
            collision_pipeline: CollisionPipeline::new(),
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: CCDSolver::new(),
        };
        Hexapod {
            config: self.config.clone(),
            world,
            friction: self.friction.clone(),
            body: self.body,
            body_collider: self.body_collider,
            multibody: self.multibody,
            joints: self.joints,
            feet: self.feet,
            setpoints: self.setpoints,
            gains: self.gains,
            modes: self.modes,
            laws: self.laws,
            torques: self.torques,
            speeds_before_cap: self.speeds_before_cap,
            dt_s: self.dt_s,
            steps: self.steps,
        }
    }
}

impl Hexapod {
    /// Takes the config of `previous`, the hexapod a decoded one replaces (a
    /// saved state holds no config: it is the environment's).
    pub(crate) fn adopt_config(&mut self, previous: &mut Hexapod) {
        std::mem::swap(&mut self.config, &mut previous.config);
    }
}
