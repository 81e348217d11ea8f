//! Config loading and validation: every rule gives an error naming its key.

use gearsweep::config::{builtin, from_json_str, BuiltinRig, ConfigError};
use serde_json::Value;

fn spur() -> Value {
    serde_json::from_str(BuiltinRig::PaperSpur.json()).unwrap()
}

/// Applies `edit` to the paper spur config and returns the error's key and text.
fn reject(edit: impl FnOnce(&mut Value)) -> (String, String) {
    let mut v = spur();
    edit(&mut v);
    match from_json_str(&v.to_string()) {
        Ok(_) => panic!("config accepted"),
        Err(e) => (e.key().to_string(), e.to_string()),
    }
}

#[test]
fn shipped_configs_are_valid() {
    for rig in [BuiltinRig::PaperSpur, BuiltinRig::PaperHelical] {
        let c = builtin(rig);
        c.validate().unwrap();
    }
    for f in ["configs/paper-spur.json", "configs/paper-helical.json"] {
        gearsweep::config::load(f).unwrap();
    }
}

#[test]
fn unknown_key_is_named() {
    let (key, msg) = reject(|v| v["gears"]["pinion"]["teeth_count"] = 26.into());
    assert_eq!(key, "gears.pinion.teeth_count");
    assert!(msg.contains("teeth_count"), "{msg}");
}

#[test]
fn missing_key_is_named() {
    let (key, msg) = reject(|v| {
        v["bearings"]["gear"]
            .as_object_mut()
            .unwrap()
            .remove("radial_clearance_um");
    });
    assert_eq!(key, "bearings.gear");
    assert!(msg.contains("radial_clearance_um"), "{msg}");
}

#[test]
fn wrong_type_is_named() {
    let (key, _) = reject(|v| v["gears"]["pinion"]["teeth"] = "many".into());
    assert_eq!(key, "gears.pinion.teeth");
}

#[test]
fn sizes_must_be_positive() {
    for (path, val) in [
        (&["gears", "pinion", "face_width_mm"][..], 0.0),
        (&["gears", "normal_module_mm"][..], -4.0),
        (&["bearings", "pinion", "radial_clearance_um"][..], 0.0),
        (&["bearings", "gear", "length_mm"][..], -1.0),
        (&["shafts", "pinion", "outer_diameter_mm"][..], 0.0),
        (&["material", "young_modulus_mpa"][..], 0.0),
        (&["operating", "torque_n_m"][..], -1.0),
    ] {
        let (key, msg) = reject(|v| {
            let mut p = &mut *v;
            for k in path {
                p = &mut p[*k];
            }
            *p = val.into();
        });
        assert_eq!(key, path.join("."), "{msg}");
        assert!(msg.contains("must be"), "{msg}");
    }
}

#[test]
fn helix_angle_out_of_range() {
    let (key, msg) = reject(|v| v["gears"]["helix_angle_deg"] = 50.0.into());
    assert_eq!(key, "gears.helix_angle_deg");
    assert!(msg.contains("[0, 45]"), "{msg}");
}

#[test]
fn undercut_pinion_is_refused() {
    // z = 8 with x = −0.3: far below ISO's undercut limit z_min ≈ 2(h_fP − x − ρ(1−sin α))/sin²α.
    let (key, msg) = reject(|v| {
        v["gears"]["pinion"]["teeth"] = 8.into();
        v["gears"]["pinion"]["profile_shift"] = (-0.3).into();
        v["gears"]["pinion"]["pitch_errors"] = serde_json::json!({});
    });
    assert_eq!(key, "gears.pinion.profile_shift");
    assert!(msg.contains("undercut"), "{msg}");
}

#[test]
fn pointed_teeth_are_refused() {
    // A large positive shift with a full addendum makes the tip land beyond the point.
    let (key, msg) = reject(|v| {
        v["gears"]["pinion"]["profile_shift"] = 1.2.into();
        v["gears"]["pinion"]["addendum_coefficient"] = 1.5.into();
    });
    assert_eq!(key, "gears.pinion.addendum_coefficient");
    assert!(msg.contains("pointed"), "{msg}");
}

#[test]
fn contact_ratio_below_one_is_refused() {
    // Short addenda pulled apart: the path of contact shrinks below one base pitch.
    let (key, msg) = reject(|v| {
        v["gears"]["pinion"]["addendum_coefficient"] = 0.3.into();
        v["gears"]["gear"]["addendum_coefficient"] = 0.3.into();
    });
    assert_eq!(key, "gears.centre_distance_mm");
    assert!(msg.contains("contact ratio"), "{msg}");
}

#[test]
fn pitch_error_list_needs_one_value_per_tooth() {
    let (key, msg) = reject(|v| v["gears"]["pinion"]["pitch_errors"] = serde_json::json!({"per_tooth_um": [1.0, 2.0]}));
    assert_eq!(key, "gears.pinion.pitch_errors.per_tooth_um");
    assert!(msg.contains("26"), "{msg}");
}

#[test]
fn nan_is_refused() {
    // JSON has no NaN; a huge literal overflows to inf in serde_json and must be refused.
    let mut text = spur().to_string();
    text = text.replace("\"torque_n_m\":1540.0", "\"torque_n_m\":1e400");
    let e = from_json_str(&text).unwrap_err();
    assert!(
        matches!(e, ConfigError::Parse { .. } | ConfigError::Invalid { .. }),
        "{e}"
    );
    assert!(e.key().starts_with("operating"), "{e}");
}

#[test]
fn bearings_must_sit_on_the_shafts() {
    let (key, msg) = reject(|v| v["shafts"]["bearing_spacing_mm"] = 700.0.into());
    assert_eq!(key, "shafts.bearing_spacing_mm");
    assert!(msg.contains("outside"), "{msg}");
}

#[test]
fn gauge_outside_the_face_is_refused() {
    let (key, _) = reject(|v| v["gears"]["gauges"][0]["position_mm"] = 30.0.into());
    assert_eq!(key, "gears.gauges[0].position_mm");
}

#[test]
fn explicit_bearing_positions_are_checked() {
    // Off the shaft, reversed, or closer than one bearing length: each names its element.
    let (k, m) = reject(|v| v["shafts"]["pinion"]["bearing_positions_mm"] = serde_json::json!([-5.0, 900.0]));
    assert_eq!(k, "shafts.pinion.bearing_positions_mm[0]", "{m}");
    assert!(m.contains("[0, 1280]"), "{m}");
    let (k, m) = reject(|v| v["shafts"]["gear"]["bearing_positions_mm"] = serde_json::json!([100.0, 1500.0]));
    assert_eq!(k, "shafts.gear.bearing_positions_mm[1]", "{m}");
    let (k, m) = reject(|v| v["shafts"]["pinion"]["bearing_positions_mm"] = serde_json::json!([900.0, 300.0]));
    assert_eq!(k, "shafts.pinion.bearing_positions_mm[1]", "{m}");
    assert!(m.contains("bearings.pinion.length_mm"), "{m}");
    let (k, _) = reject(|v| v["shafts"]["pinion"]["bearing_positions_mm"] = serde_json::json!([300.0, 330.0]));
    assert_eq!(k, "shafts.pinion.bearing_positions_mm[1]");
    let (k, m) = reject(|v| v["shafts"]["pinion"]["bearing_positions_mm"] = serde_json::json!([300.0]));
    assert!(k.starts_with("shafts.pinion.bearing_positions_mm"), "{k}: {m}");
    // Explicit positions lift the spacing's own range check for that shaft.
    let mut v = spur();
    v["shafts"]["bearing_spacing_mm"] = serde_json::json!(700.0);
    assert!(from_json_str(&v.to_string()).is_err());
    v["shafts"]["pinion"]["bearing_positions_mm"] = serde_json::json!([100.0, 1200.0]);
    v["shafts"]["gear"]["bearing_positions_mm"] = serde_json::json!([100.0, 1200.0]);
    from_json_str(&v.to_string()).unwrap();
}

#[test]
fn newton_iteration_limit_is_checked() {
    // One iteration can never converge (the contact set is confirmed by a second one).
    for n in [0, 1, 1001] {
        let (key, msg) = reject(|v| v["simulation"]["max_newton_iterations"] = n.into());
        assert_eq!(key, "simulation.max_newton_iterations", "{msg}");
        assert!(msg.contains(&n.to_string()) && msg.contains("[2, 1000]"), "{msg}");
    }
}
