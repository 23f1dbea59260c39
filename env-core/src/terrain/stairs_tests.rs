//! Tests of the stairs' geometry, colliders and config checks.

use super::*;

fn geometry(axis: StairsAxis) -> StairsGeometry {
    StairsGeometry::new(&StairsConfig::default(), [1.0, -2.0], axis)
}

#[test]
fn defaults_match_table_2() {
    let c = StairsConfig::default();
    assert_eq!(c.step_count as f64 * c.step_tread_m, 1.6);
    assert_eq!(c.step_rise_m, 0.02);
    assert!(c.validate("terrain").is_ok());
}

#[test]
fn height_steps_up_by_one_rise_per_tread() {
    let g = geometry(StairsAxis::PlusX);
    let x0 = 1.0 + 0.35;
    assert_eq!(g.height_at(x0 - 1e-6, -2.0), None);
    for k in 0..8 {
        let mid = x0 + (k as f64 + 0.5) * 0.2;
        let h = g.height_at(mid, -2.0).unwrap();
        assert!((h - 0.02 * (k + 1) as f64).abs() < 1e-12, "step {k}: {h}");
    }
    let landing = x0 + 1.6 + 0.25;
    assert!((g.height_at(landing, -2.0).unwrap() - 0.16).abs() < 1e-12);
    assert_eq!(g.height_at(x0 + 2.1 + 1e-6, -2.0), None);
    assert_eq!(g.height_at(x0 + 0.1, -2.0 + 0.5 + 1e-6), None);
    assert!((g.top_height_m() - 0.16).abs() < 1e-12);
}

#[test]
fn turned_stairs_rise_along_y() {
    let g = geometry(StairsAxis::PlusY);
    let y0 = -2.0 + 0.35;
    assert_eq!(g.height_at(1.0, y0 - 0.01), None);
    assert!((g.height_at(1.0, y0 + 0.01).unwrap() - 0.02).abs() < 1e-12);
    assert!((g.height_at(1.4, y0 + 0.21).unwrap() - 0.04).abs() < 1e-12);
    assert_eq!(g.height_at(1.51, y0 + 0.21), None);
    assert_eq!(g.height_at(0.49, y0 + 0.21), None);
}

#[test]
fn step_boxes_cover_the_treads_and_reach_below_the_ground() {
    let g = geometry(StairsAxis::PlusX);
    let mut along_end = 1.0 + 0.35;
    for k in 0..8 {
        let (c, h) = g.step_box(k);
        assert!((c.x - h.x - along_end as f32).abs() < 1e-6);
        along_end = (c.x + h.x) as f64 - if k < 7 { STEP_OVERLAP_M } else { 0.0 };
        assert!((c.z + h.z - 0.02 * (k + 1) as f32).abs() < 1e-6);
        assert!((c.z - h.z + GROUND_THICKNESS_M).abs() < 1e-6);
        assert!((c.y + 2.0).abs() < 1e-6 && (h.y - 0.5).abs() < 1e-6);
    }
    assert!((along_end - (1.0 + 0.35 + 1.6 + 0.5)).abs() < 1e-6);
}

#[test]
fn validate_names_the_field() {
    let err = |f: fn(&mut StairsConfig)| {
        let mut c = StairsConfig::default();
        f(&mut c);
        c.validate("terrain").unwrap_err().to_string()
    };
    type Change = fn(&mut StairsConfig);
    let cases: [(Change, &str); 12] = [
        (|c| c.start_m = -0.1, "terrain.start_m: must be >= 0"),
        (|c| c.step_rise_m = 0.0, "terrain.step_rise_m: must be > 0"),
        (|c| c.step_rise_m = 0.11, "terrain.step_rise_m: must be > 0"),
        (|c| c.step_rise_m = f64::NAN, "terrain.step_rise_m: must be"),
        (
            |c| c.step_tread_m = 0.0,
            "terrain.step_tread_m: must be > 0",
        ),
        (
            |c| c.step_count = 0,
            "terrain.step_count: must be in [1, 100]",
        ),
        (
            |c| c.step_count = 101,
            "terrain.step_count: must be in [1, 100]",
        ),
        (|c| c.width_m = -1.0, "terrain.width_m: must be > 0"),
        (
            |c| c.top_length_m = -0.5,
            "terrain.top_length_m: must be >= 0",
        ),
        (
            |c| c.rise_range_m = Some([0.0, 0.02]),
            "terrain.rise_range_m: must be > 0",
        ),
        (
            |c| c.rise_range_m = Some([0.03, 0.01]),
            "terrain.rise_range_m: must be [lo, hi] with lo <= hi",
        ),
        (|c| c.step_tread_m = 3.0, "terrain: the stairs end"),
    ];
    for (change, expected) in cases {
        let message = err(change);
        assert!(message.starts_with(expected), "{message}");
    }
    let c = StairsConfig {
        rise_range_m: Some([0.01, 0.1]),
        ..Default::default()
    };
    assert!(c.validate("terrain").is_ok());
}
