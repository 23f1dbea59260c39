//! The route a task follows: a polyline in the world's (x, y) plane.

/// A polyline of world (x, y) points in m; a single point means "stay here".
#[derive(Clone, Debug, PartialEq)]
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
    fn single_point_route_is_distance_from_it() {
        let route = Route::new(vec![[0.0, 0.0]]);
        let p = route.locate(0.03, 0.04);
        assert_eq!(p.along_m, 0.0);
        assert!((p.deviation_m - 0.05).abs() < 1e-12);
    }
}
