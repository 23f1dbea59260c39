//! Terrains as fixed rapier colliders. Only flat ground so far; the road, the
//! turn pad, the stairs and the paper's course build on the same groups.

use rapier3d::prelude::*;

/// Collision group of every robot collider (body and feet).
pub const ROBOT_GROUP: Group = Group::GROUP_1;
/// Collision group of every terrain collider.
pub const TERRAIN_GROUP: Group = Group::GROUP_2;

/// Half extent in m of the flat ground square: room for any 80 s walk.
const GROUND_HALF_SIZE_M: Real = 20.0;
/// Ground slab thickness in m (thick, so no foot can tunnel through).
const GROUND_THICKNESS_M: Real = 0.2;

/// A new world holding flat ground whose top face is at z = 0.
///
/// The ground's friction coefficient equals the foot's and is combined by
/// `Average`, so the foot's value (set per contact by the friction hook) is
/// what applies.
pub fn flat_ground(friction: f64) -> PhysicsWorld {
    let mut world = PhysicsWorld::default();
    let half = GROUND_THICKNESS_M / 2.0;
    let collider = ColliderBuilder::cuboid(GROUND_HALF_SIZE_M, GROUND_HALF_SIZE_M, half)
        .translation(Vector::new(0.0, 0.0, -half))
        .friction(friction as Real)
        .collision_groups(InteractionGroups::new(
            TERRAIN_GROUP,
            ROBOT_GROUP,
            InteractionTestMode::And,
        ));
    world.insert(RigidBodyBuilder::fixed(), collider);
    world
}
