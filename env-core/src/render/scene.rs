//! What is drawn: the robot and the terrain as flat-shaded world-space
//! triangles, read from the rapier world each frame; colours and the light.

use rapier3d::math::{Rotation, Vector};
use rapier3d::prelude::PhysicsWorld;

use crate::physics::Hexapod;
use crate::robot::mount::NUM_LEGS;
use crate::robot_config::RobotConfig;
use crate::terrain::Terrain;

/// Linear RGB in [0, 1].
pub(crate) type Rgb = [f32; 3];

/// Robot body (orange, so it stands out from every terrain colour).
pub(crate) const BODY: Rgb = [0.95, 0.50, 0.12];
/// The plate on the body's front half, marking where the robot faces.
const HEAD: Rgb = [0.18, 0.18, 0.22];
/// Legs of the tripod {1, 3, 5} and of the tripod {2, 4, 6}.
const TRIPOD_COLOURS: [Rgb; 2] = [[0.16, 0.38, 0.85], [0.10, 0.62, 0.62]];
/// Feet.
const FOOT: Rgb = [0.12, 0.12, 0.14];
/// Ground slab (a checker of this, lighter and darker).
const GROUND: Rgb = [0.70, 0.72, 0.74];
/// Steps, alternating so that neighbouring treads read apart.
const STEPS: [Rgb; 2] = [[0.86, 0.72, 0.52], [0.78, 0.62, 0.44]];

/// Sphere tessellation of the feet.
const FOOT_SEGMENTS: usize = 8;
const FOOT_RINGS: usize = 5;

/// One directional light (the sun) and a sky fill, Lambert shading.
#[derive(Clone, Debug)]
pub(crate) struct Light {
    /// Unit vector toward the light.
    pub to_light: Vector,
    /// Share of the base colour every face gets (sky light).
    pub ambient: f32,
    /// Share a face facing the light head-on adds.
    pub diffuse: f32,
}

impl Default for Light {
    fn default() -> Self {
        Light {
            to_light: Vector::new(0.45, -0.75, 1.0).normalize(),
            ambient: 0.42,
            diffuse: 0.62,
        }
    }
}

impl Light {
    /// Colour of a face with unit `normal`: lit, and in the robot's shadow.
    fn shade(&self, base: Rgb, normal: Vector) -> (Rgb, Rgb) {
        // Sky light comes from above: faces looking up get a little more.
        let ambient = self.ambient * (0.8 + 0.2 * normal.z);
        let direct = self.diffuse * normal.dot(self.to_light).max(0.0);
        let lit = base.map(|c| (c * (ambient + direct)).min(1.0));
        let unlit = base.map(|c| c * ambient);
        (lit, unlit)
    }
}

/// A flat-shaded triangle in the world frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tri {
    pub points: [Vector; 3],
    /// Unit outward normal (back faces are culled with it).
    pub normal: Vector,
    /// Colour in full light.
    pub lit: Rgb,
    /// Colour in the robot's shadow (terrain only).
    pub unlit: Rgb,
    /// Whether the ground checker is drawn on it (terrain faces looking up).
    pub checker: bool,
}

/// Adds the faces of a box with unit `axes`, `half` extents along them.
fn push_box(
    out: &mut Vec<Tri>,
    centre: Vector,
    axes: [Vector; 3],
    half: [f32; 3],
    base: Rgb,
    light: &Light,
    checker_on_top: bool,
) {
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        for sign in [-1.0, 1.0] {
            let normal = axes[i] * sign;
            let face = centre + normal * half[i];
            let (u, v) = (axes[j] * half[j], axes[k] * half[k]);
            let corners = [face - u - v, face + u - v, face + u + v, face - u + v];
            let (lit, unlit) = light.shade(base, normal);
            let checker = checker_on_top && normal.z > 0.99;
            let face = Tri {
                points: [corners[0]; 3],
                normal,
                lit,
                unlit,
                checker,
            };
            push_quad(out, corners, face);
        }
    }
}

/// Adds a low-polygon sphere.
fn push_sphere(out: &mut Vec<Tri>, centre: Vector, radius: f32, base: Rgb, light: &Light) {
    let point = |ring: usize, segment: usize| {
        let polar = std::f32::consts::PI * ring as f32 / FOOT_RINGS as f32;
        let azimuth = std::f32::consts::TAU * segment as f32 / FOOT_SEGMENTS as f32;
        centre
            + Vector::new(
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            ) * radius
    };
    for ring in 0..FOOT_RINGS {
        for segment in 0..FOOT_SEGMENTS {
            let (a, b) = (point(ring, segment), point(ring, segment + 1));
            let (c, d) = (point(ring + 1, segment + 1), point(ring + 1, segment));
            let mut add = |points: [Vector; 3]| {
                let middle = (points[0] + points[1] + points[2]) / 3.0;
                let normal = (middle - centre).normalize();
                let (lit, unlit) = light.shade(base, normal);
                out.push(Tri {
                    points,
                    normal,
                    lit,
                    unlit,
                    checker: false,
                });
            };
            // The quads at the poles collapse to triangles.
            if ring > 0 {
                add([a, b, c]);
            }
            if ring + 1 < FOOT_RINGS {
                add([a, c, d]);
            }
        }
    }
}

/// The robot's dimensions, from its config.
#[derive(Clone, Debug)]
pub(crate) struct RobotShape {
    body_half_m: [f32; 3],
    link_half_width_m: f32,
    foot_radius_m: f32,
    lengths_m: [f32; 3],
    /// Per leg, in the links' own frames: the outward axis the links run
    /// along and the axis of the hip and knee (the links' flat side).
    leg_axes: [[Vector; 2]; NUM_LEGS],
    /// Farthest any part of the robot reaches from the body centre, m.
    pub reach_m: f32,
}

impl RobotShape {
    pub fn new(config: &RobotConfig) -> Self {
        let to_vector = |v: [f64; 3]| Vector::new(v[0] as f32, v[1] as f32, v[2] as f32);
        let leg_axes = std::array::from_fn(|leg| {
            let outward = to_vector(config.mounts[leg].leg_axes(leg)[0]);
            [outward, outward.cross(Vector::Z).normalize()]
        });
        let leg = &config.leg;
        let lengths_m = [leg.l1_m, leg.l2_m, leg.l3_m].map(|l| l as f32);
        let mount_reach = config
            .mounts
            .iter()
            .map(|m| to_vector(m.position_m).length())
            .fold(0.0, f32::max);
        let body_reach = to_vector(config.body.size_m).length() / 2.0;
        let leg_reach = mount_reach + lengths_m.iter().sum::<f32>();
        RobotShape {
            body_half_m: config.body.size_m.map(|s| s as f32 / 2.0),
            link_half_width_m: config.links.collision_radius_m as f32,
            foot_radius_m: config.links.foot_radius_m as f32,
            lengths_m,
            leg_axes,
            reach_m: body_reach.max(leg_reach) + config.links.foot_radius_m as f32,
        }
    }
}

/// Replaces `out` with the robot's triangles: body, 18 links, six feet.
pub(crate) fn robot_triangles(
    shape: &RobotShape,
    hexapod: &Hexapod,
    light: &Light,
    out: &mut Vec<Tri>,
) {
    out.clear();
    let state = hexapod.body_state();
    let [x, y, z, w] = state.rotation_xyzw.map(|c| c as f32);
    let rotation = Rotation::from_xyzw(x, y, z, w).normalize();
    let centre = to_vector(state.position_m);
    let axes = [Vector::X, Vector::Y, Vector::Z].map(|a| rotation * a);
    push_box(out, centre, axes, shape.body_half_m, BODY, light, false);
    let [hx, hy, hz] = shape.body_half_m;
    let head_half = [0.35 * hx, 0.7 * hy, 0.06 * hz];
    let head_centre = rotation * Vector::new(0.55 * hx, 0.0, hz + head_half[2]);
    push_box(
        out,
        centre + head_centre,
        axes,
        head_half,
        HEAD,
        light,
        false,
    );

    let world = hexapod.world();
    let width = shape.link_half_width_m;
    for (leg, links) in hexapod.link_bodies().iter().enumerate() {
        let [outward, side] = shape.leg_axes[leg];
        let colour = TRIPOD_COLOURS[leg % 2];
        for (j, &handle) in links.iter().enumerate() {
            let pose = world.bodies[handle].position();
            let along = pose.rotation * outward;
            let across = pose.rotation * side;
            let half_length = shape.lengths_m[j] / 2.0 + width / 2.0;
            let middle = pose.translation + along * (shape.lengths_m[j] / 2.0);
            let axes = [along, across, along.cross(across)];
            push_box(
                out,
                middle,
                axes,
                [half_length, width, width],
                colour,
                light,
                false,
            );
        }
    }
    for foot in hexapod.foot_positions_m() {
        push_sphere(out, to_vector(foot), shape.foot_radius_m, FOOT, light);
    }
}

/// Replaces `out` with the terrain's triangles: every step box, then the
/// ground slab's top face, read from the colliders in `world`.
///
/// Upright step boxes are drawn from the ground's top up only: the rest of
/// them is buried, and drawing it would only cost time.
pub(crate) fn terrain_triangles(
    terrain: &Terrain,
    world: &PhysicsWorld,
    light: &Light,
    out: &mut Vec<Tri>,
) {
    out.clear();
    let ground = world
        .colliders
        .get(terrain.ground_collider())
        .and_then(|c| Some((c.position(), c.shape().as_cuboid()?.half_extents)));
    let ground_top = ground.map(|(pose, half)| (*pose * Vector::new(0.0, 0.0, half.z)).z);
    for (k, &handle) in terrain.step_colliders().iter().enumerate() {
        let Some(collider) = world.colliders.get(handle) else {
            continue;
        };
        let Some(cuboid) = collider.shape().as_cuboid() else {
            continue;
        };
        let pose = collider.position();
        let axes = [Vector::X, Vector::Y, Vector::Z].map(|a| pose.rotation * a);
        let mut centre = pose.translation;
        let mut half = cuboid.half_extents.to_array();
        if let Some(ground_top) = ground_top {
            let (top, bottom) = (centre.z + half[2], centre.z - half[2]);
            if axes[2].z > 0.9999 && bottom < ground_top && top > ground_top {
                centre.z = (top + ground_top) / 2.0;
                half[2] = (top - ground_top) / 2.0;
            }
        }
        let base = STEPS[k % 2];
        push_box(out, centre, axes, half, base, light, true);
    }
    let Some((pose, h)) = ground else {
        return;
    };
    let corner = |sx: f32, sy: f32| *pose * Vector::new(sx * h.x, sy * h.y, h.z);
    let corners = [
        corner(-1.0, -1.0),
        corner(1.0, -1.0),
        corner(1.0, 1.0),
        corner(-1.0, 1.0),
    ];
    let normal = pose.rotation * Vector::Z;
    let (lit, unlit) = light.shade(GROUND, normal);
    let face = Tri {
        points: [corners[0]; 3],
        normal,
        lit,
        unlit,
        checker: true,
    };
    push_quad(out, corners, face);
}

/// The quad `corners` (in order around it) as two triangles shaded like `face`.
fn push_quad(out: &mut Vec<Tri>, corners: [Vector; 4], face: Tri) {
    for points in [
        [corners[0], corners[1], corners[2]],
        [corners[0], corners[2], corners[3]],
    ] {
        out.push(Tri { points, ..face });
    }
}

fn to_vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_has_twelve_outward_triangles() {
        let mut out = Vec::new();
        let axes = [Vector::X, Vector::Y, Vector::Z];
        let centre = Vector::new(1.0, 2.0, 3.0);
        push_box(
            &mut out,
            centre,
            axes,
            [0.1, 0.2, 0.3],
            BODY,
            &Light::default(),
            true,
        );
        assert_eq!(out.len(), 12);
        for tri in &out {
            let middle = (tri.points[0] + tri.points[1] + tri.points[2]) / 3.0;
            assert!(tri.normal.dot(middle - centre) > 0.0, "{tri:?}");
            let edge_normal = (tri.points[1] - tri.points[0]).cross(tri.points[2] - tri.points[0]);
            assert!(edge_normal.cross(tri.normal).length() < 1e-5, "flat");
            assert_eq!(tri.checker, tri.normal.z > 0.99);
        }
    }

    #[test]
    fn a_sphere_stays_on_its_radius() {
        let mut out = Vec::new();
        let centre = Vector::new(0.0, 0.0, 1.0);
        push_sphere(&mut out, centre, 0.5, FOOT, &Light::default());
        assert_eq!(out.len(), 2 * FOOT_SEGMENTS * (FOOT_RINGS - 1));
        for tri in &out {
            for p in tri.points {
                assert!(((p - centre).length() - 0.5).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn faces_toward_the_light_are_brighter() {
        let light = Light::default();
        let (toward, shadowed) = light.shade(GROUND, light.to_light);
        let (away, away_shadowed) = light.shade(GROUND, -light.to_light);
        assert!(toward[0] > away[0]);
        assert!(shadowed[0] < toward[0]);
        assert_eq!(
            away, away_shadowed,
            "a face turned away has no light to lose"
        );
    }
}
