//! The triangle rasteriser: polygon clipping in view space, then edge
//! functions in fixed point with the top-left fill rule.
//!
//! A pixel belongs to a triangle when its centre is inside, or on an edge that
//! is a top or a left edge (the D3D/OpenGL rule): two triangles sharing an
//! edge cover every pixel along it exactly once, with no gaps and no double
//! writes. Vertices are snapped to 1/256 pixel and every edge test is exact
//! integer arithmetic; each row's run of covered pixels is solved from the
//! three edge functions, so no pixel outside the triangle is visited.

use rapier3d::math::Vector;

/// Sub-pixel precision: vertices snap to 1/2^8 of a pixel.
const SUBPIXEL_BITS: u32 = 8;
const ONE: i64 = 1 << SUBPIXEL_BITS;
const HALF: i64 = ONE / 2;
/// Largest |coordinate| in pixels a vertex may have (edge products then fit
/// an i64 with room to spare); clipping keeps vertices far inside it.
const MAX_COORDINATE_PX: f32 = 1.0e6;

/// A vertex on the image: `[x_px, y_px, value]`; `value` (1 / depth for a
/// perspective camera, height for the light's orthographic view) is
/// interpolated affinely across the triangle.
pub(crate) type ScreenVertex = [f32; 3];

/// Calls `fragment(col, row, value)` for every pixel of the `width` x `height`
/// image whose centre the triangle covers (top-left rule); either winding.
/// Degenerate and non-finite triangles cover nothing.
pub(crate) fn rasterize(
    vertices: [ScreenVertex; 3],
    width: usize,
    height: usize,
    mut fragment: impl FnMut(usize, usize, f32),
) {
    if width == 0
        || height == 0
        || !vertices
            .iter()
            .flatten()
            .all(|c| c.is_finite() && c.abs() <= MAX_COORDINATE_PX)
    {
        return;
    }
    let snap = |c: f32| (c * ONE as f32).round() as i64;
    let mut v = vertices.map(|[x, y, value]| (snap(x), snap(y), value));
    let mut area = orient(v[0], v[1], v[2]);
    if area == 0 {
        return;
    }
    if area < 0 {
        v.swap(1, 2);
        area = -area;
    }

    // Pixel range whose centres (col * ONE + HALF) can be inside.
    let min_x = v.iter().map(|p| p.0).min().unwrap_or(0);
    let max_x = v.iter().map(|p| p.0).max().unwrap_or(0);
    let min_y = v.iter().map(|p| p.1).min().unwrap_or(0);
    let max_y = v.iter().map(|p| p.1).max().unwrap_or(0);
    let first = |min: i64| (min - HALF + ONE - 1).div_euclid(ONE).max(0);
    let last = |max: i64, size: usize| (max - HALF).div_euclid(ONE).min(size as i64 - 1);
    let (col0, col1) = (first(min_x), last(max_x, width));
    let (row0, row1) = (first(min_y), last(max_y, height));
    if col0 > col1 || row0 > row1 {
        return;
    }

    // Edge i is opposite vertex i; inside means every biased edge value >= 0.
    let edges = [(v[1], v[2]), (v[2], v[0]), (v[0], v[1])];
    let bias = edges.map(|(a, b)| if is_top_left(a, b) { 0 } else { -1 });
    let step_x = edges.map(|(a, b)| -(b.1 - a.1) * ONE);
    let step_y = edges.map(|(a, b)| (b.0 - a.0) * ONE);

    // The value's plane, from the snapped positions (so it matches coverage).
    let to_px = |c: i64| c as f64 / ONE as f64;
    let (x0, y0, z0) = (to_px(v[0].0), to_px(v[0].1), f64::from(v[0].2));
    let (dx1, dy1, dz1) = (
        to_px(v[1].0) - x0,
        to_px(v[1].1) - y0,
        f64::from(v[1].2) - z0,
    );
    let (dx2, dy2, dz2) = (
        to_px(v[2].0) - x0,
        to_px(v[2].1) - y0,
        f64::from(v[2].2) - z0,
    );
    let det = dx1 * dy2 - dx2 * dy1;
    let dz_dx = (dz1 * dy2 - dz2 * dy1) / det;
    let dz_dy = (dx1 * dz2 - dx2 * dz1) / det;
    debug_assert!(det > 0.0, "area {area}");

    let start_x = col0 * ONE + HALF;
    let start_y = row0 * ONE + HALF;
    let mut w_row = [0, 1, 2].map(|i| {
        let (a, b) = edges[i];
        (b.0 - a.0) * (start_y - a.1) - (b.1 - a.1) * (start_x - a.0) + bias[i]
    });
    let value0 = z0 + dz_dx * (to_px(start_x) - x0) + dz_dy * (to_px(start_y) - y0);
    let last_k = col1 - col0;
    for row in row0..=row1 {
        // The pixels of this row inside all three edges: a span, found exactly.
        let (mut k0, mut k1) = (0, last_k);
        for i in 0..3 {
            let (w, s) = (w_row[i], step_x[i]);
            if s > 0 {
                if w < 0 {
                    k0 = k0.max((-w + s - 1) / s);
                }
            } else if w < 0 {
                k1 = -1;
            } else if s < 0 {
                k1 = k1.min(w / -s);
            }
        }
        if k0 <= k1 {
            let row_value = (value0 + dz_dy * (row - row0) as f64) as f32;
            let dz_dx = dz_dx as f32;
            for k in k0..=k1 {
                let value = row_value + dz_dx * k as f32;
                fragment((col0 + k) as usize, row as usize, value);
            }
        }
        for i in 0..3 {
            w_row[i] += step_y[i];
        }
    }
}

/// Twice the signed area of (a, b, c): > 0 when c is on the inner side of a -> b.
fn orient(a: (i64, i64, f32), b: (i64, i64, f32), c: (i64, i64, f32)) -> i64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

/// With y down and positive [`orient`], a top edge runs exactly horizontally
/// toward +x (the inside is below it) and a left edge runs upward.
fn is_top_left(a: (i64, i64, f32), b: (i64, i64, f32)) -> bool {
    (a.1 == b.1 && b.0 > a.0) || b.1 < a.1
}

/// A plane in view space: a point v is kept when `normal . v + offset >= 0`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClipPlane {
    pub normal: Vector,
    pub offset: f32,
}

impl ClipPlane {
    fn distance(&self, v: Vector) -> f32 {
        self.normal.dot(v) + self.offset
    }
}

/// Most vertices a triangle clipped by [`MAX_CLIP_PLANES`] planes can have.
pub(crate) const MAX_POLYGON: usize = 3 + MAX_CLIP_PLANES;
/// Most planes [`clip_triangle`] takes.
pub(crate) const MAX_CLIP_PLANES: usize = 5;

/// A convex polygon of at most [`MAX_POLYGON`] vertices.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Polygon {
    pub vertices: [Vector; MAX_POLYGON],
    pub len: usize,
}

impl Polygon {
    pub fn vertices(&self) -> &[Vector] {
        &self.vertices[..self.len]
    }
}

/// The part of triangle `t` on the kept side of every plane (Sutherland-Hodgman).
pub(crate) fn clip_triangle(t: [Vector; 3], planes: &[ClipPlane]) -> Polygon {
    debug_assert!(planes.len() <= MAX_CLIP_PLANES);
    let mut polygon = Polygon {
        vertices: [Vector::ZERO; MAX_POLYGON],
        len: 3,
    };
    polygon.vertices[..3].copy_from_slice(&t);
    for plane in planes {
        let input = polygon;
        let input = input.vertices();
        if input.iter().all(|&v| plane.distance(v) >= 0.0) {
            continue;
        }
        polygon.len = 0;
        for (i, &current) in input.iter().enumerate() {
            let next = input[(i + 1) % input.len()];
            let (dc, dn) = (plane.distance(current), plane.distance(next));
            if dc >= 0.0 {
                polygon.push(current);
            }
            if (dc >= 0.0) != (dn >= 0.0) {
                polygon.push(current + (next - current) * (dc / (dc - dn)));
            }
        }
        if polygon.len < 3 {
            polygon.len = 0;
            break;
        }
    }
    polygon
}

impl Polygon {
    fn push(&mut self, v: Vector) {
        if self.len < MAX_POLYGON {
            self.vertices[self.len] = v;
            self.len += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coverage(triangles: &[[ScreenVertex; 3]], w: usize, h: usize) -> Vec<u32> {
        let mut hits = vec![0; w * h];
        for &t in triangles {
            rasterize(t, w, h, |c, r, _| hits[r * w + c] += 1);
        }
        hits
    }

    #[test]
    fn a_square_on_pixel_centres_covers_its_top_left_pixels_only() {
        // Corners on pixel centres: the top and left rows of centres are on
        // top/left edges (in), the bottom and right ones are not.
        let (a, b, c, d) = (
            [1.5, 1.5, 0.0],
            [5.5, 1.5, 0.0],
            [5.5, 5.5, 0.0],
            [1.5, 5.5, 0.0],
        );
        let hits = coverage(&[[a, b, c], [a, c, d]], 8, 8);
        for r in 0..8 {
            for col in 0..8 {
                let inside = (1..5).contains(&r) && (1..5).contains(&col);
                assert_eq!(hits[r * 8 + col], u32::from(inside), "pixel ({col}, {r})");
            }
        }
    }

    #[test]
    fn triangles_sharing_edges_cover_each_pixel_once() {
        // A fan of triangles around a centre, in both windings, edges through
        // pixel centres and between them.
        let centre = [8.5, 8.5, 0.0];
        let rim: Vec<ScreenVertex> = (0..12)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 12.0;
                [8.5 + 7.0 * a.cos(), 8.5 + 7.0 * a.sin(), 0.0]
            })
            .collect();
        let fan: Vec<_> = (0..12)
            .map(|k| {
                let (p, q) = (rim[k], rim[(k + 1) % 12]);
                if k % 2 == 0 {
                    [centre, p, q]
                } else {
                    [q, p, centre]
                }
            })
            .collect();
        let hits = coverage(&fan, 18, 18);
        assert!(hits.iter().all(|&h| h <= 1), "a pixel drawn twice");
        // Every pixel whose centre is well inside the 12-gon is drawn.
        for r in 0..18 {
            for c in 0..18 {
                let (dx, dy) = (c as f32 + 0.5 - 8.5, r as f32 + 0.5 - 8.5);
                if dx.hypot(dy) < 6.5 {
                    assert_eq!(hits[r * 18 + c], 1, "gap at ({c}, {r})");
                }
            }
        }
    }

    #[test]
    fn values_are_interpolated_affinely() {
        let t = [[0.0, 0.0, 0.0], [10.0, 0.0, 10.0], [0.0, 10.0, 20.0]];
        rasterize(t, 10, 10, |c, r, value| {
            let expected = (c as f32 + 0.5) + 2.0 * (r as f32 + 0.5);
            assert!((value - expected).abs() < 1e-4, "({c}, {r}): {value}");
        });
    }

    #[test]
    fn off_screen_and_degenerate_triangles_draw_nothing() {
        let mut drawn = 0;
        let mut count = |t| rasterize(t, 10, 10, |_, _, _| drawn += 1);
        count([[-5.0, -5.0, 0.0], [-1.0, -5.0, 0.0], [-1.0, -1.0, 0.0]]);
        count([[1.0, 1.0, 0.0], [5.0, 5.0, 0.0], [9.0, 9.0, 0.0]]);
        count([[1.0, 1.0, 0.0], [f32::NAN, 5.0, 0.0], [9.0, 1.0, 0.0]]);
        count([[1.0, 1.0, 0.0], [1e9, 5.0, 0.0], [9.0, 1.0, 0.0]]);
        assert_eq!(drawn, 0);
    }

    #[test]
    fn a_huge_triangle_covers_the_whole_image() {
        let t = [[-5e5, -5e5, 1.0], [5e5, -5e5, 1.0], [0.0, 5e5, 1.0]];
        let hits = coverage(&[t], 64, 48);
        assert!(hits.iter().all(|&h| h == 1));
    }

    #[test]
    fn clipping_keeps_the_part_in_front_of_the_plane() {
        let near = ClipPlane {
            normal: Vector::Z,
            offset: -1.0,
        };
        // One vertex behind z = 1: a quadrilateral remains.
        let t = [
            Vector::new(0.0, 0.0, 0.0),
            Vector::new(1.0, 0.0, 2.0),
            Vector::new(-1.0, 0.0, 2.0),
        ];
        let clipped = clip_triangle(t, &[near]);
        assert_eq!(clipped.len, 4);
        assert!(clipped.vertices().iter().all(|v| v.z >= 1.0 - 1e-6));
        // Wholly behind: nothing; wholly in front: unchanged.
        let behind = t.map(|v| Vector::new(v.x, v.y, v.z - 5.0));
        assert_eq!(clip_triangle(behind, &[near]).len, 0);
        let ahead = t.map(|v| Vector::new(v.x, v.y, v.z + 5.0));
        assert_eq!(clip_triangle(ahead, &[near]).vertices(), &ahead);
    }
}
