//! The robot's shadow: a small orthographic height map of the robot seen
//! from the light, which terrain pixels look themselves up in.

use rapier3d::math::Vector;

use super::raster::rasterize;
use super::scene::Tri;

/// Texels per side of the shadow map.
const SIZE: usize = 256;
/// A surface point counts as shadowed when the robot is this much nearer the
/// light, m (keeps feet resting on the ground from shadowing their own contact).
const BIAS_M: f32 = 0.002;

/// A covered box that holds nothing.
const EMPTY: [f32; 4] = [f32::MAX, f32::MIN, f32::MAX, f32::MIN];

/// Heights toward the light of the robot's nearest surfaces, on a square
/// across the light direction centred on the robot.
#[derive(Clone, Debug)]
pub(crate) struct ShadowMap {
    to_light: Vector,
    across: [Vector; 2],
    centre: Vector,
    /// Texels per m.
    scale: f32,
    heights: Vec<f32>,
    /// Texel coordinates `[u_min, u_max, v_min, v_max]` the robot covers
    /// (empty before the first [`Self::draw`]): outside it nothing is shadowed.
    covered: [f32; 4],
}

impl ShadowMap {
    /// A map for a light toward `to_light` (unit) covering `half_extent_m`
    /// either side of its centre.
    pub fn new(to_light: Vector, half_extent_m: f32) -> Self {
        let first = to_light.any_orthonormal_vector();
        ShadowMap {
            to_light,
            across: [first, to_light.cross(first)],
            centre: Vector::ZERO,
            scale: SIZE as f32 / (2.0 * half_extent_m),
            heights: vec![f32::NEG_INFINITY; SIZE * SIZE],
            covered: EMPTY,
        }
    }

    /// `p` as (texel x, texel y, height toward the light in m).
    fn to_map(&self, p: Vector) -> [f32; 3] {
        let d = p - self.centre;
        let half = SIZE as f32 / 2.0;
        [
            half + d.dot(self.across[0]) * self.scale,
            half + d.dot(self.across[1]) * self.scale,
            d.dot(self.to_light),
        ]
    }

    /// Redraws the map around `centre` from `triangles` (faces turned away
    /// from the light are skipped: the robot's meshes are closed).
    pub fn draw(&mut self, centre: Vector, triangles: &[Tri]) {
        self.centre = centre;
        self.heights.fill(f32::NEG_INFINITY);
        self.covered = EMPTY;
        for tri in triangles {
            if tri.normal.dot(self.to_light) <= 0.0 {
                continue;
            }
            let vertices = tri.points.map(|p| self.to_map(p));
            for [u, v, _] in vertices {
                let c = &mut self.covered;
                *c = [c[0].min(u), c[1].max(u), c[2].min(v), c[3].max(v)];
            }
            let heights = &mut self.heights;
            rasterize(vertices, SIZE, SIZE, |col, row, height| {
                let texel = &mut heights[row * SIZE + col];
                *texel = texel.max(height);
            });
        }
    }

    /// How much of the light the robot blocks at world point `p`, in [0, 1]
    /// (2 x 2 texels, bilinearly weighted: soft edges).
    pub fn occlusion(&self, p: Vector) -> f32 {
        let [u, v, height] = self.to_map(p);
        let [u_min, u_max, v_min, v_max] = self.covered;
        if u < u_min - 1.0 || u > u_max + 1.0 || v < v_min - 1.0 || v > v_max + 1.0 {
            return 0.0;
        }
        let (u, v) = (u - 0.5, v - 0.5);
        let limit = SIZE as f32 - 1.0;
        if !(0.0..limit).contains(&u) || !(0.0..limit).contains(&v) {
            return 0.0;
        }
        let (col, row) = (u as usize, v as usize);
        let (fu, fv) = (u - col as f32, v - row as f32);
        let blocked = |c: usize, r: usize| {
            if self.heights[r * SIZE + c] > height + BIAS_M {
                1.0
            } else {
                0.0
            }
        };
        let top = blocked(col, row) * (1.0 - fu) + blocked(col + 1, row) * fu;
        let bottom = blocked(col, row + 1) * (1.0 - fu) + blocked(col + 1, row + 1) * fu;
        top * (1.0 - fv) + bottom * fv
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::Tri;

    #[test]
    fn a_square_overhead_shadows_the_ground_below_only() {
        let up = Vector::Z;
        let mut map = ShadowMap::new(up, 0.5);
        let h = 0.1;
        let corners = [
            Vector::new(-0.1, -0.1, h),
            Vector::new(0.1, -0.1, h),
            Vector::new(0.1, 0.1, h),
            Vector::new(-0.1, 0.1, h),
        ];
        let tri = |points| Tri {
            points,
            normal: up,
            lit: [1.0; 3],
            unlit: [0.5; 3],
            checker: false,
        };
        let square = [
            tri([corners[0], corners[1], corners[2]]),
            tri([corners[0], corners[2], corners[3]]),
        ];
        map.draw(Vector::ZERO, &square);
        assert_eq!(map.occlusion(Vector::new(0.0, 0.0, 0.0)), 1.0);
        assert_eq!(map.occlusion(Vector::new(0.05, -0.05, 0.0)), 1.0);
        assert_eq!(map.occlusion(Vector::new(0.0, 0.0, 0.2)), 0.0, "above it");
        assert_eq!(map.occlusion(Vector::new(0.3, 0.0, 0.0)), 0.0, "beside it");
        assert_eq!(
            map.occlusion(Vector::new(3.0, 0.0, 0.0)),
            0.0,
            "off the map"
        );
    }
}
