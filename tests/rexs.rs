//! REXS import/export: the shipped paper rig, round trips, the XML form, malformed
//! files and unsupported components, and `gearsweep run` on a `.rexsj`.

use gearsweep::config::{builtin, BuiltinRig, ReliefShape, RigConfig};
use gearsweep::interop::rexs::{self, ImportOptions, RexsError};
use serde_json::{json, Value};

mod common;
use common::gearsweep;

const SPUR_REXSJ: &str = include_str!("../configs/paper-spur.rexsj");

fn import_json(text: &str, opts: &ImportOptions) -> Result<rexs::Import, RexsError> {
    let m = rexs::parse_json(text)?;
    rexs::import_model(&m, "test.rexsj", "REXS JSON", opts)
}

fn strip(mut c: RigConfig) -> RigConfig {
    c.provenance = None;
    c
}

fn roundtrip(cfg: &RigConfig) -> RigConfig {
    let text = rexs::to_json(&rexs::write_model(cfg, None));
    strip(import_json(&text, &ImportOptions::default()).unwrap().config)
}

/// The shipped file as JSON, edited by `f`, imported.
fn edited(f: impl FnOnce(&mut Value)) -> Result<rexs::Import, RexsError> {
    let mut v: Value = serde_json::from_str(SPUR_REXSJ).unwrap();
    f(&mut v);
    import_json(&v.to_string(), &ImportOptions::default())
}

fn component_mut<'a>(v: &'a mut Value, kind: &str, name: &str) -> &'a mut Value {
    v["model"]["components"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| c["type"] == kind && c["name"] == name)
        .unwrap_or_else(|| panic!("no {kind} `{name}`"))
}

fn id_of(v: &Value, kind: &str, name: &str) -> i64 {
    v["model"]["components"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["type"] == kind && c["name"] == name)
        .unwrap()["id"]
        .as_i64()
        .unwrap()
}

fn attr_mut<'a>(c: &'a mut Value, id: &str) -> &'a mut Value {
    c["attributes"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|a| a["id"] == id)
        .unwrap_or_else(|| panic!("no attribute {id}"))
}

#[test]
fn shipped_paper_spur_imports_to_the_json_config() {
    let imp = import_json(SPUR_REXSJ, &ImportOptions::default()).unwrap();
    let prov = imp.config.provenance.clone().unwrap();
    assert_eq!(prov.version, "1.4");
    assert_eq!(prov.format, "REXS JSON");
    assert!(prov.components.contains_key("gears.pinion"));
    assert!(imp.ignored.is_empty());
    assert_eq!(strip(imp.config), builtin(BuiltinRig::PaperSpur));
    // The file on disk through the public entry point gives the same.
    let from_file = rexs::read_file("configs/paper-spur.rexsj", &ImportOptions::default()).unwrap();
    assert_eq!(from_file.config.provenance.unwrap().source_file, "paper-spur.rexsj");
}

#[test]
fn round_trip_is_the_identity() {
    assert_eq!(
        roundtrip(&builtin(BuiltinRig::PaperSpur)),
        builtin(BuiltinRig::PaperSpur)
    );
    assert_eq!(
        roundtrip(&builtin(BuiltinRig::PaperHelical)),
        builtin(BuiltinRig::PaperHelical)
    );
    // Every optional field REXS (standard or custom) holds, set away from its default.
    let mut c = builtin(BuiltinRig::PaperHelical);
    c.gears.pinion.lead_crowning_um = 7.5;
    c.gears.gear.tip_relief.shape = ReliefShape::Parabolic;
    c.gears.pinion.pitch_errors.per_tooth_um = Some((0..c.gears.pinion.teeth).map(|i| 0.1 * i as f64).collect());
    c.gears.pinion.pitch_errors.sinusoidal_peak_to_peak_um = None;
    c.gears.gear.pitch_errors.phase_deg = 33.0;
    c.gears.misalignment.deviation_mrad = 0.3;
    c.gears.misalignment.inclination_mrad = -0.12;
    c.operating.pinion_unbalance_kg_m = 1e-4;
    c.operating.gear_unbalance_kg_m = 2.5e-4;
    c.bearings.gear.as_mut().unwrap().supply_pressure_bar = 1.7;
    c.bearings.pinion.as_mut().unwrap().groove_width_deg = 25.0;
    c.lubricant.density_15c_kg_m3 = 873.3;
    c.material.density_kg_m3 = 7850.0;
    c.shafts.elements_per_shaft = Some(5);
    c.simulation.mesh_periods = 32;
    c.simulation.output_periods = 16;
    c.validate().unwrap();
    assert_eq!(roundtrip(&c), c);
}

#[test]
fn xml_form_imports_identically() {
    let m = rexs::parse_json(SPUR_REXSJ).unwrap();
    let xml = rexs::to_xml(&m);
    let mx = rexs::parse_xml(&xml).unwrap();
    let a = rexs::import_model(&mx, "paper-spur.rexs", "REXS XML", &ImportOptions::default()).unwrap();
    assert_eq!(strip(a.config), builtin(BuiltinRig::PaperSpur));
    // XML as older tools write it: degrees as "°", attributes as text.
    let old = xml.replace("unit=\"deg\"", "unit=\"\u{b0}\"");
    let mo = rexs::parse_xml(&old).unwrap();
    let b = rexs::import_model(&mo, "old.rexs", "REXS XML", &ImportOptions::default()).unwrap();
    assert_eq!(strip(b.config), builtin(BuiltinRig::PaperSpur));
}

#[test]
fn tip_relief_from_the_standard_length_alone() {
    let imp = edited(|v| {
        for name in ["pinion tip relief", "gear tip relief"] {
            for c in v["model"]["components"].as_array_mut().unwrap() {
                if c["type"] == "tip_relief" && c["name"] == name {
                    c["attributes"]
                        .as_array_mut()
                        .unwrap()
                        .retain(|a| a["id"] != "custom_gearsweep_tip_relief_extent_fraction");
                }
            }
        }
    })
    .unwrap();
    let e = imp.config.gears.pinion.tip_relief.extent_fraction;
    assert!((e - 0.2).abs() < 1e-12, "{e}");
    assert!(imp.notes.iter().any(|n| n.contains("tip_relief_datum_length")));
}

#[test]
fn wrong_version_is_refused() {
    let err = edited(|v| v["model"]["version"] = json!("0.9"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("version") && err.contains("0.9"), "{err}");
}

#[test]
fn missing_attribute_names_component_and_attribute() {
    let mut gid = 0;
    let err = edited(|v| {
        gid = id_of(v, "cylindrical_gear", "gear");
        let c = component_mut(v, "cylindrical_gear", "gear");
        c["attributes"]
            .as_array_mut()
            .unwrap()
            .retain(|a| a["id"] != "face_width");
    })
    .unwrap_err()
    .to_string();
    assert!(
        err.contains(&format!("component {gid} (cylindrical_gear)")) && err.contains("`face_width`"),
        "{err}"
    );
    assert!(err.contains("gears.gear.face_width_mm"), "{err}");
}

#[test]
fn wrong_unit_names_component_attribute_and_units() {
    let mut sid = 0;
    let err = edited(|v| {
        sid = id_of(v, "shaft_section", "pinion shaft section");
        let c = component_mut(v, "shaft_section", "pinion shaft section");
        attr_mut(c, "length")["unit"] = json!("m");
    })
    .unwrap_err()
    .to_string();
    assert!(err.contains(&format!("component {sid} (shaft_section)")), "{err}");
    assert!(
        err.contains("`length`") && err.contains("unit `m`") && err.contains("`mm`"),
        "{err}"
    );
}

#[test]
fn reference_to_a_missing_component_is_refused() {
    let err = edited(|v| {
        v["model"]["relations"][0]["refs"][1]["id"] = json!(9999);
    })
    .unwrap_err()
    .to_string();
    assert!(err.contains("9999") && err.contains("relation 1"), "{err}");
}

#[test]
fn conical_section_is_refused_naming_the_section() {
    // Stepped shafts are read (issue 18, tests/rexs_thirdparty.rs); a section whose end
    // diameter differs from its begin (a cone) is not.
    let mut sid = 0;
    let err = edited(|v| {
        sid = id_of(v, "shaft_section", "gear shaft section");
        let c = component_mut(v, "shaft_section", "gear shaft section");
        attr_mut(c, "outer_diameter_end")["floating_point"] = json!(80.0);
    })
    .unwrap_err()
    .to_string();
    assert!(
        err.contains(&format!("component {sid} (shaft_section)")) && err.contains("outer_diameter_end"),
        "{err}"
    );
    assert!(err.contains("conical"), "{err}");
}

#[test]
fn asymmetric_bearings_become_explicit_positions() {
    // A gear shaft bearing moved to 1200 mm: the gear shaft gets explicit positions
    // (noted), the pinion keeps the common spacing.
    let imp = edited(|v| {
        let c = component_mut(v, "slide_bearing", "gear journal bearing 2");
        attr_mut(c, "u_coordinate_on_shaft_inner_side")["floating_point"] = json!(1200.0);
    })
    .unwrap();
    let c = &imp.config;
    assert_eq!(c.shafts.bearing_spacing_mm, 640.0);
    assert_eq!(c.shafts.pinion.bearing_positions_mm, None);
    assert_eq!(c.shafts.gear.bearing_positions_mm, Some([0.0, 1200.0]));
    assert!(
        imp.notes.iter().any(|n| n.contains("shafts.gear.bearing_positions_mm")),
        "{:?}",
        imp.notes
    );
    // Round trips: one shaft explicit is the identity; with both explicit the (then
    // unused) spacing comes back as half the pinion's bearing distance.
    let mut c = builtin(BuiltinRig::PaperSpur);
    c.shafts.gear.bearing_positions_mm = Some([150.0, 1100.0]);
    c.validate().unwrap();
    assert_eq!(roundtrip(&c), c);
    c.shafts.pinion.bearing_positions_mm = Some([340.0, 1280.0]);
    c.shafts.bearing_spacing_mm = 470.0;
    c.validate().unwrap();
    assert_eq!(roundtrip(&c), c);
}

#[test]
fn unsupported_components_are_refused_then_ignored_and_listed() {
    let mut v: Value = serde_json::from_str(SPUR_REXSJ).unwrap();
    let comps = v["model"]["components"].as_array_mut().unwrap();
    comps.push(json!({"id": 901, "type": "rolling_bearing_with_catalog_geometry", "name": "6208", "attributes": []}));
    comps.push(json!({"id": 902, "type": "planetary_stage", "name": "PS", "attributes": []}));
    comps.push(json!({"id": 903, "type": "cylindrical_stage", "name": "second stage",
        "attributes": [{"id": "center_distance", "unit": "mm", "floating_point": 200.0}]}));
    let text = v.to_string();
    let err = import_json(&text, &ImportOptions::default()).unwrap_err().to_string();
    for s in [
        "901 (rolling_bearing_with_catalog_geometry",
        "902 (planetary_stage",
        "903 (cylindrical_stage",
    ] {
        assert!(err.contains(s), "{err}");
    }
    let imp = import_json(
        &text,
        &ImportOptions {
            ignore_unsupported: true,
            ..ImportOptions::default()
        },
    )
    .unwrap();
    assert_eq!(imp.ignored.len(), 3, "{:?}", imp.ignored);
    assert_eq!(imp.config.provenance.as_ref().unwrap().ignored, imp.ignored);
    assert_eq!(strip(imp.config), builtin(BuiltinRig::PaperSpur));
}

#[test]
fn cli_import_writes_config_with_provenance() {
    let dir = std::env::temp_dir().join(format!("gearsweep-rexs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("config.json");
    let (code, _, err) = gearsweep(&["import", "configs/paper-spur.rexsj", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let cfg = gearsweep::config::load(&out).unwrap();
    assert_eq!(cfg.provenance.as_ref().unwrap().source_file, "paper-spur.rexsj");
    assert_eq!(strip(cfg), builtin(BuiltinRig::PaperSpur));
    // And back out as XML, which the CLI reads directly.
    let x = dir.join("rig.rexs");
    let (code, _, err) = gearsweep(&["rexs-export", out.to_str().unwrap(), "--out", x.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = gearsweep(&["geometry", x.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_on_rexsj_matches_run_on_json() {
    let mut outs = Vec::new();
    for cfg in ["configs/paper-spur.json", "configs/paper-spur.rexsj"] {
        let (code, out, err) = gearsweep(&["run", cfg, "--speed-rad-s", "550", "--mesh-periods", "4", "--json"]);
        assert_eq!(code, 0, "{cfg}: {err}");
        let mut v: Value = serde_json::from_str(&out).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        outs.push(v);
    }
    assert_eq!(outs[0], outs[1]);
}
