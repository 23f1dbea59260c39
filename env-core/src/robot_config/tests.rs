//! Tests of the robot config: defaults, and every error names its field.

use super::*;

fn repo_config_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/robot.toml")
}

fn default_toml() -> String {
    std::fs::read_to_string(repo_config_path()).unwrap()
}

#[test]
fn defaults_are_valid() {
    RobotConfig::default().validate().unwrap();
}

#[test]
fn defaults_are_the_shipped_file() {
    // Default parses the compiled-in copy: the same bytes as the file on disk.
    assert_eq!(DEFAULT_ROBOT_TOML, default_toml());
    let loaded = RobotConfig::load(repo_config_path()).unwrap();
    assert_eq!(loaded, RobotConfig::default());
}

#[test]
fn total_mass_is_small_robot() {
    let m = RobotConfig::default().total_mass_kg();
    assert!((1.5..3.0).contains(&m), "mass {m} kg");
}

fn error_of(edit: (&str, &str)) -> CoreError {
    let text = default_toml().replacen(edit.0, edit.1, 1);
    assert_ne!(text, default_toml(), "edit {edit:?} did not apply");
    RobotConfig::from_toml_str(&text, "robot.toml").unwrap_err()
}

#[test]
fn negative_length_names_field_and_range() {
    let err = error_of(("l2_m = 0.070", "l2_m = -0.01"));
    assert_eq!(
        err.to_string(),
        "robot.toml: leg.l2_m: must be > 0 m (got -0.01)"
    );
}

#[test]
fn unknown_key_is_rejected_with_its_name() {
    let err = error_of(("[servo]", "[servo]\nstifness_nm_per_rad = 3.0"));
    let msg = err.to_string();
    assert!(msg.starts_with("robot.toml:"), "{msg}");
    assert!(msg.contains("stifness_nm_per_rad"), "{msg}");
}

#[test]
fn wrong_type_is_rejected() {
    let err = error_of(("torque_limit_nm = 2.0", "torque_limit_nm = \"strong\""));
    assert!(err.to_string().contains("torque_limit_nm"), "{err}");
}

#[test]
fn unreachable_stance_is_rejected() {
    let err = error_of((
        "foot_nominal_m = [0.096, 0.0, -0.077]",
        "foot_nominal_m = [0.3, 0.0, -0.077]",
    ));
    assert_eq!(err.field(), Some("gait.straight.foot_nominal_m"), "{err}");
}

#[test]
fn out_of_range_friction_is_rejected() {
    let err = error_of(("static_friction = 0.7", "static_friction = -0.2"));
    assert_eq!(
        err.to_string(),
        "robot.toml: contact.static_friction: must be in [0, 2] (got -0.2)"
    );
}

#[test]
fn kinetic_above_static_friction_is_rejected() {
    let err = error_of(("kinetic_friction = 0.55", "kinetic_friction = 0.9"));
    assert_eq!(
        err.to_string(),
        "robot.toml: contact.kinetic_friction: must be in [0, 0.7] (got 0.9)"
    );
}

#[test]
fn too_long_stride_is_rejected() {
    let err = error_of(("stride_length_m = 0.095", "stride_length_m = 0.4"));
    assert_eq!(err.field(), Some("gait.straight.stride_length_m"), "{err}");
}

#[test]
fn a_body_too_tall_to_stand_is_rejected() {
    let err = error_of(("size_m = [0.32, 0.15, 0.05]", "size_m = [0.32, 0.15, 0.2]"));
    assert_eq!(err.field(), Some("body.size_m.z"), "{err}");
}

#[test]
fn a_leg_on_the_wrong_side_is_rejected() {
    let err = error_of((
        "position_m = [0.0, -0.085, 0.0]",
        "position_m = [0.0, 0.085, 0.0]",
    ));
    assert_eq!(err.field(), Some("mounts[1].position_m"), "{err}");
}

#[test]
fn a_hip_swing_beyond_the_limits_names_the_hip_amplitude() {
    let err = error_of((
        "hip_amplitude_rad = 0.5235987755982988",
        "hip_amplitude_rad = 1.5",
    ));
    assert_eq!(err.field(), Some("gait.turn.hip_amplitude_rad"), "{err}");
}

#[test]
fn huge_dt_is_rejected() {
    let err = error_of(("dt_s = 0.02", "dt_s = 0.5"));
    assert_eq!(
        err.to_string(),
        "robot.toml: physics.dt_s: must be in [0.0001, 0.02] (got 0.5)"
    );
}

#[test]
fn tiny_masses_and_thin_links_are_rejected_with_the_reason() {
    let err = error_of(("coxa_mass_kg = 0.06", "coxa_mass_kg = 1e-9"));
    assert_eq!(err.field(), Some("links.coxa_mass_kg"), "{err}");
    assert!(err.to_string().contains("must be >= 0.001 kg (got 0.000000001): lighter or thinner links have too little inertia"), "{err}");
    let err = error_of(("mass_kg = 1.2", "mass_kg = 1e-12"));
    assert_eq!(err.field(), Some("body.mass_kg"), "{err}");
    let err = error_of(("radius_m = 0.01", "radius_m = 1e-5"));
    assert_eq!(err.field(), Some("links.radius_m"), "{err}");
    let err = error_of(("length_unit_m = 0.1", "length_unit_m = 10.0"));
    assert_eq!(
        err.to_string(),
        "robot.toml: physics.length_unit_m: must be in [0.001, 1] (got 10)"
    );
}

#[test]
fn empty_and_malformed_files_are_parse_errors() {
    for text in ["", "leg = [", "[leg]\nl1_m = 0.03"] {
        let err = RobotConfig::from_toml_str(text, "x.toml").unwrap_err();
        assert!(matches!(err, CoreError::Parse { .. }), "{text:?}: {err}");
    }
}

#[test]
fn missing_file_is_io_error() {
    let err = RobotConfig::load("/nonexistent/robot.toml").unwrap_err();
    assert!(matches!(err, CoreError::Io { .. }), "{err}");
}
