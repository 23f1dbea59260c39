//! Per-episode layout of a flight of stairs: the course's corner (road length
//! and turn angle), the number of steps and their tread, drawn from ranges.
//!
//! Only ranges that are set draw, in a fixed order (road length, corner angle,
//! step count, tread), and a range with lo == hi gives lo without a draw: a
//! config without these ranges, or with each collapsed, keeps its episodes.

use std::f64::consts::FRAC_PI_2;

use rand::Rng;

use super::stairs::{StairsConfig, StairsGeometry};
use super::CourseConfig;

/// The layout draws a terrain config asks for (besides the rise).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct LayoutRanges {
    straight_length_m: Option<[f64; 2]>,
    corner_angle_rad: Option<[f64; 2]>,
    step_count: Option<[usize; 2]>,
    step_tread_m: Option<[f64; 2]>,
}

/// How this episode's layout differs from the configured one, for the task's
/// route and headings (all 0 when nothing was drawn).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LayoutChange {
    /// How much longer the road before the corner is, m: the corner and
    /// everything after it moves this far along the road.
    pub road_shift_m: f64,
    /// How far the stairs are turned counter-clockwise about the corner from
    /// the configured direction, rad (drawn angle - pi/2).
    pub turn_rad: f64,
    /// How much longer the flight is (first riser to the landing's end), m.
    pub flight_change_m: f64,
}

impl LayoutRanges {
    /// The stairs task's ranges: step count and tread.
    pub(super) fn of_stairs(stairs: &StairsConfig) -> Self {
        LayoutRanges {
            step_count: stairs.step_count_range,
            step_tread_m: stairs.step_tread_range_m,
            ..Default::default()
        }
    }

    /// The course's ranges: the corner's, then the stairs'.
    pub(super) fn of_course(course: &CourseConfig) -> Self {
        LayoutRanges {
            straight_length_m: course.straight_length_range_m,
            corner_angle_rad: course.corner_angle_range_rad,
            ..Self::of_stairs(&course.stairs)
        }
    }

    /// Whether any range is set (else [`Self::draw`] is never called).
    pub(super) fn is_active(&self) -> bool {
        *self != Self::default()
    }

    /// Draws this episode's layout into `geometry` (as configured on entry)
    /// and says how it changed. The course's stairs rise along +y from the
    /// corner `(road length, 0)`: the drawn angle turns them by angle - pi/2.
    ///
    /// At a curriculum `level` below 1 each draw moves toward its range's easy
    /// end ([`at_level`]): the configured road length and the paper's right
    /// angle (each clamped into its range), the fewest steps, the longest tread.
    pub(super) fn draw(
        &self,
        geometry: &mut StairsGeometry,
        rng: &mut impl Rng,
        level: f64,
    ) -> LayoutChange {
        let length_before = geometry.flight_length_m();
        let mut change = LayoutChange::default();
        if let Some(range) = self.straight_length_m {
            let easy = geometry.origin_m[0].clamp(range[0], range[1]);
            let road = at_level(uniform(rng, range), easy, level);
            change.road_shift_m = road - geometry.origin_m[0];
            geometry.origin_m[0] = road;
        }
        if let Some(range) = self.corner_angle_rad {
            let easy = FRAC_PI_2.clamp(range[0], range[1]);
            change.turn_rad = at_level(uniform(rng, range), easy, level) - FRAC_PI_2;
            geometry.turn_rad = change.turn_rad;
        }
        if let Some([lo, hi]) = self.step_count {
            let count = if lo < hi {
                rng.random_range(lo..=hi)
            } else {
                lo
            };
            geometry.count = at_level(count as f64, lo as f64, level).round() as usize;
        }
        if let Some(range) = self.step_tread_m {
            geometry.tread_m = at_level(uniform(rng, range), range[1], level);
        }
        change.flight_change_m = geometry.flight_length_m() - length_before;
        change
    }
}

/// A value drawn from a range, moved toward the range's `easy` end at a
/// curriculum `level` in [0, 1]: `easy + level * (drawn - easy)`, so that level
/// 0 gives the easy end and the draws fill the range as the level rises. Level
/// 1 (the default, and every evaluation) gives `drawn` itself, bit for bit, so
/// a run without a curriculum keeps its episodes. The random draw is made at
/// every level: the stream stays the same.
pub fn at_level(drawn: f64, easy: f64, level: f64) -> f64 {
    if level >= 1.0 {
        drawn
    } else {
        easy + level * (drawn - easy)
    }
}

/// A uniform draw from `[lo, hi]`; lo, without a draw, if lo >= hi.
pub(crate) fn uniform(rng: &mut impl Rng, [lo, hi]: [f64; 2]) -> f64 {
    if lo < hi {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}
