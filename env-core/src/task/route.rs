//! The route a task follows: a polyline in the world's (x, y) plane.

use crate::terrain::LayoutChange;

/// A polyline of world (x, y) points in m; a single point means "stay here".
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Route {
    points: Vec<[f64; 2]>,
}

/// Where a point lies relative to the route.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoutePosition {
    /// Arc length in m of the nearest point of the route, from its start.
    pub along_m: f64,
    /// Distance in m from the route.
    pub deviation_m: f64,
    /// The nearest point of the route, world (x, y) in m.
    pub nearest_m: [f64; 2],
}

impl Route {
    /// A route through `points` (at least one).
    pub fn new(points: Vec<[f64; 2]>) -> Self {
        assert!(
            !points.is_empty(),
            "a route needs a point (validated in TaskConfig)"
        );
        Route { points }
    }

    /// The route through `points` laid out as this episode's terrain is
    /// ([`crate::terrain::Terrain::randomize_layout`]): the corner (the second
    /// point) moved `road_shift_m` along the first leg, the later points
    /// turned `turn_rad` about it and moved with it, and the last leg
    /// lengthened by `flight_change_m`. A change of zeros gives `points`
    /// exactly (every step adds or multiplies an exact 0 or 1).
    pub fn laid_out(points: &[[f64; 2]], change: &LayoutChange) -> Self {
        let mut out = points.to_vec();
        if let [a, b, ..] = *points {
            let shift = along(a, b, change.road_shift_m);
            let (sin, cos) = change.turn_rad.sin_cos();
            for (p, q) in out.iter_mut().zip(points).skip(1) {
                let (dx, dy) = (q[0] - b[0], q[1] - b[1]);
                *p = [
                    b[0] + shift[0] + (cos * dx - sin * dy),
                    b[1] + shift[1] + (sin * dx + cos * dy),
                ];
            }
        }
        if let [.., a, b] = *out {
            let more = along(a, b, change.flight_change_m);
            let last = out.len() - 1;
            out[last] = [b[0] + more[0], b[1] + more[1]];
        }
        Route::new(out)
    }

    /// The points, world (x, y) in m.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Arc length in m of each point along the route (the first is 0).
    pub fn vertex_arc_lengths_m(&self) -> Vec<f64> {
        let mut at_m = 0.0;
        let mut lengths = vec![0.0];
        for pair in self.points.windows(2) {
            at_m += (pair[1][0] - pair[0][0]).hypot(pair[1][1] - pair[0][1]);
            lengths.push(at_m);
        }
        lengths
    }

    /// The route's point at arc length `along_m` from its start, world (x, y)
    /// in m: clamped to the route's ends.
    pub fn point_at(&self, along_m: f64) -> [f64; 2] {
        let mut left_m = along_m.max(0.0);
        for pair in self.points.windows(2) {
            let ([ax, ay], [bx, by]) = (pair[0], pair[1]);
            let length = (bx - ax).hypot(by - ay);
            if left_m <= length && length > 0.0 {
                let f = left_m / length;
                return [ax + f * (bx - ax), ay + f * (by - ay)];
            }
            left_m -= length;
        }
        self.points[self.points.len() - 1]
    }

    /// The nearest point of the route to `(x, y)`: its arc length and distance.
    pub fn locate(&self, x: f64, y: f64) -> RoutePosition {
        let first = self.points[0];
        let mut best = RoutePosition {
            along_m: 0.0,
            deviation_m: (x - first[0]).hypot(y - first[1]),
            nearest_m: first,
        };
        let mut start_m = 0.0;
        for pair in self.points.windows(2) {
            let ([ax, ay], [bx, by]) = (pair[0], pair[1]);
            let (dx, dy) = (bx - ax, by - ay);
            let length = dx.hypot(dy);
            if length > 0.0 {
                let s = (((x - ax) * dx + (y - ay) * dy) / length).clamp(0.0, length);
                let (px, py) = (ax + dx * s / length, ay + dy * s / length);
                let deviation = (x - px).hypot(y - py);
                // Ties go to the later segment: at a corner, progress continues.
                if deviation <= best.deviation_m {
                    best = RoutePosition {
                        along_m: start_m + s,
                        deviation_m: deviation,
                        nearest_m: [px, py],
                    };
                }
            }
            start_m += length;
        }
        best
    }
}

/// The vector of length `length_m` along the direction from `a` to `b` (0 if they coincide).
fn along(a: [f64; 2], b: [f64; 2], length_m: f64) -> [f64; 2] {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let norm = dx.hypot(dy);
    if norm == 0.0 {
        return [0.0; 2];
    }
    [dx / norm * length_m, dy / norm * length_m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_route_measures_progress_and_deviation() {
        let route = Route::new(vec![[0.0, 0.0], [3.0, 0.0]]);
        let p = route.locate(1.2, -0.05);
        assert!((p.along_m - 1.2).abs() < 1e-12);
        assert!((p.deviation_m - 0.05).abs() < 1e-12);
        assert_eq!(p.nearest_m, [1.2, 0.0]);
    }

    #[test]
    fn corner_route_continues_past_the_corner() {
        let route = Route::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]);
        let p = route.locate(1.02, 0.5);
        assert!((p.along_m - 1.5).abs() < 1e-12, "{p:?}");
        assert!((p.deviation_m - 0.02).abs() < 1e-12);
    }

    #[test]
    fn laid_out_route_moves_the_corner_and_turns_the_rest() {
        let points = [[0.0, 0.0], [1.14, 0.0], [1.14, 2.6]];
        assert_eq!(
            Route::laid_out(&points, &LayoutChange::default()).points(),
            &points
        );
        let change = LayoutChange {
            road_shift_m: -0.2,
            turn_rad: -std::f64::consts::FRAC_PI_6,
            flight_change_m: 0.4,
        };
        let route = Route::laid_out(&points, &change);
        let [p0, p1, p2] = [0, 1, 2].map(|i| route.points()[i]);
        assert_eq!(p0, [0.0, 0.0]);
        assert!((p1[0] - 0.94).abs() < 1e-12 && p1[1] == 0.0, "{p1:?}");
        // 3.0 m at 60 deg from +x.
        assert!((p2[0] - (0.94 + 1.5)).abs() < 1e-12, "{p2:?}");
        assert!((p2[1] - 3.0 * 0.75f64.sqrt()).abs() < 1e-12, "{p2:?}");
    }

    #[test]
    fn point_at_walks_the_polyline_and_locate_undoes_it() {
        let route = Route::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]);
        assert_eq!(route.point_at(-1.0), [0.0, 0.0]);
        assert_eq!(route.point_at(0.5), [0.5, 0.0]);
        assert_eq!(route.point_at(1.0), [1.0, 0.0]);
        assert_eq!(route.point_at(2.5), [1.0, 1.5]);
        assert_eq!(route.point_at(9.0), [1.0, 2.0]);
        for along in [0.3, 1.2, 2.9] {
            let [x, y] = route.point_at(along);
            assert!((route.locate(x, y).along_m - along).abs() < 1e-12);
        }
        assert_eq!(Route::new(vec![[0.2, 0.1]]).point_at(1.0), [0.2, 0.1]);
    }

    #[test]
    fn single_point_route_is_distance_from_it() {
        let route = Route::new(vec![[0.0, 0.0]]);
        let p = route.locate(0.03, 0.04);
        assert_eq!(p.along_m, 0.0);
        assert!((p.deviation_m - 0.05).abs() < 1e-12);
    }
}
