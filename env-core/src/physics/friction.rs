//! The feet's friction: a physics hook that picks the Coulomb coefficient from
//! the slip speed (paper Table 1, blended as ADAMS does).

use rapier3d::prelude::*;

use crate::robot_config::RobotConfig;

/// Static/kinetic Coulomb friction chosen from the slip speed, blended as ADAMS does.
///
/// A rapier [`PhysicsHooks`]: the feet's and links' colliders ask for it with
/// `ActiveHooks::MODIFY_SOLVER_CONTACTS`. Public for other joint models to see
/// the same contacts (`examples/compare_joint_models.rs`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SlipFriction {
    static_mu: Real,
    kinetic_mu: Real,
    stiction_speed: Real,
    friction_speed: Real,
}

impl SlipFriction {
    /// The hook of `config.contact` (paper Table 1).
    pub fn new(config: &RobotConfig) -> Self {
        let contact = &config.contact;
        SlipFriction {
            static_mu: contact.static_friction as Real,
            kinetic_mu: contact.kinetic_friction as Real,
            stiction_speed: contact.stiction_velocity_m_s as Real,
            friction_speed: contact.friction_velocity_m_s as Real,
        }
    }

    /// Static up to the stiction speed, kinetic from the friction speed, linear between.
    pub fn coefficient(&self, slip_speed: Real) -> Real {
        let blend =
            (slip_speed - self.stiction_speed) / (self.friction_speed - self.stiction_speed);
        self.static_mu + (self.kinetic_mu - self.static_mu) * blend.clamp(0.0, 1.0)
    }
}

impl PhysicsHooks for SlipFriction {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let slip = slip_speed(context);
        if let Some(manifold) = context.rigid_mut() {
            *manifold.friction = self.coefficient(slip);
        }
    }
}

/// Tangential speed between the two bodies at the manifold's first contact.
pub(super) fn slip_speed(context: &ContactModificationContext) -> Real {
    let Some(manifold) = context.rigid() else {
        return 0.0;
    };
    let Some(contact) = manifold.solver_contacts.first() else {
        return 0.0;
    };
    let velocity = |handle: Option<RigidBodyHandle>, point: Vector| {
        handle.map_or(Vector::ZERO, |h| context.bodies[h].velocity_at_point(point))
    };
    let relative = velocity(context.rigid_body1, contact.anchor1)
        - velocity(context.rigid_body2, contact.anchor2);
    let normal = *manifold.normal;
    (relative - normal * relative.dot(normal)).length()
}
