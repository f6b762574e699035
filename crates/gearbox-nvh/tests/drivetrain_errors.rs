//! Bad drivetrain input is refused with the field path and the reason.

use gearbox_nvh::model::Model;
use serde_json::{json, Value};

/// Two rigid shafts with a spur pair 20/40, module 2 mm, at the reference centre distance.
fn base() -> Value {
    let rigid = json!({ "mass": 2.0, "polar_inertia": 1e-3, "diametral_inertia": 2e-3 });
    let brg = |name: &str, node: &str| {
        json!({ "name": name, "node": node,
                "stiffness": { "x": 1e8, "y": 1e8, "z": 1e8, "rx": 1e5, "ry": 1e5 } })
    };
    json!({
        "name": "Pair",
        "drivetrain": {
            "shafts": [
                { "name": "sh_a", "rigid": rigid },
                { "name": "sh_b", "x": 0.06, "rigid": rigid }
            ],
            "gears": [
                { "name": "g_a", "node": "sh_a", "teeth": 20 },
                { "name": "g_b", "node": "sh_b", "teeth": 40 }
            ],
            "meshes": [
                { "name": "gr", "pinion": "g_a", "gear": "g_b", "normal_module": 0.002, "face_width": 0.02 }
            ],
            "bearings": [brg("brg_a", "sh_a"), brg("brg_b", "sh_b")]
        },
        "operating": { "input": "sh_a", "output": "sh_b", "load_torque": 10.0 }
    })
}

fn refused(v: &Value) -> Vec<(String, String)> {
    match Model::from_json(&v.to_string(), "test") {
        Ok(_) => panic!("accepted: {v}"),
        Err(e) => e
            .field_errors()
            .iter()
            .map(|f| (f.path.clone(), f.reason.clone()))
            .collect(),
    }
}

/// The edit makes the model fail at `path` with a reason containing `word`.
fn expect(edit: impl FnOnce(&mut Value), path: &str, word: &str) {
    let mut v = base();
    edit(&mut v);
    let errors = refused(&v);
    assert!(
        errors.iter().any(|(p, r)| p == path && r.contains(word)),
        "expected `{path}` ({word}), got {errors:?}"
    );
}

#[test]
fn the_base_model_is_valid() {
    Model::from_json(&base().to_string(), "test").unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_mesh_between_gears_on_one_shaft() {
    expect(
        |v| v["drivetrain"]["gears"][1]["node"] = "sh_a".into(),
        "drivetrain.meshes[0].gear",
        "same shaft",
    );
}

#[test]
fn unknown_names() {
    expect(
        |v| v["drivetrain"]["gears"][0]["node"] = "sh_x".into(),
        "drivetrain.gears[0].node",
        "unknown shaft node",
    );
    expect(
        |v| v["drivetrain"]["bearings"][0]["node"] = "sh_q".into(),
        "drivetrain.bearings[0].node",
        "unknown",
    );
    expect(
        |v| v["drivetrain"]["bearings"][0]["housing"] = "hsg_q".into(),
        "drivetrain.bearings[0].housing",
        "unknown housing",
    );
    expect(
        |v| v["drivetrain"]["meshes"][0]["gear"] = "g_c".into(),
        "drivetrain.meshes[0].gear",
        "unknown gear",
    );
    expect(
        |v| v["operating"]["output"] = "sh_c".into(),
        "operating.output",
        "unknown shaft",
    );
}

#[test]
fn unknown_fields_name_their_path() {
    expect(
        |v| v["drivetrain"]["meshes"][0]["helix"] = 20.0.into(),
        "drivetrain.meshes[0].helix",
        "unknown field `helix`",
    );
}

#[test]
fn non_positive_dimensions() {
    expect(
        |v| v["drivetrain"]["meshes"][0]["normal_module"] = 0.0.into(),
        "drivetrain.meshes[0].normal_module",
        "greater than zero",
    );
    expect(
        |v| v["drivetrain"]["meshes"][0]["face_width"] = (-0.01).into(),
        "drivetrain.meshes[0].face_width",
        "greater than zero",
    );
    expect(
        |v| v["drivetrain"]["meshes"][0]["helix_angle"] = 50.0.into(),
        "drivetrain.meshes[0].helix_angle",
        "[0, 45)",
    );
    expect(
        |v| v["drivetrain"]["shafts"][0]["rigid"]["mass"] = 0.0.into(),
        "drivetrain.shafts[0].rigid.mass",
        "greater than zero",
    );
    let beam = json!({
        "name": "sh_a",
        "material": { "youngs_modulus": 2.1e11, "density": 7850.0 },
        "nodes": [{ "name": "sh_a", "z": 0.0 }, { "name": "sh_a_b", "z": 0.1 }],
        "elements": [{ "from": "sh_a", "to": "sh_a_b", "outer_diameter": 0.0 }]
    });
    expect(
        |v| v["drivetrain"]["shafts"][0] = beam.clone(),
        "drivetrain.shafts[0].elements[0].outer_diameter",
        "greater than zero",
    );
    let mut hollow = beam;
    hollow["elements"][0]["outer_diameter"] = 0.03.into();
    hollow["elements"][0]["inner_diameter"] = 0.04.into();
    expect(
        |v| v["drivetrain"]["shafts"][0] = hollow,
        "drivetrain.shafts[0].elements[0].inner_diameter",
        "smaller",
    );
}

#[test]
fn centre_distance_that_does_not_fit_the_gears() {
    expect(
        |v| v["drivetrain"]["shafts"][1]["x"] = 0.07.into(),
        "drivetrain.meshes[0].gear",
        "apart",
    );
}

#[test]
fn internal_mesh_with_inconsistent_teeth() {
    let ring = |v: &mut Value, teeth: u32, x: f64| {
        v["drivetrain"]["gears"][1]["internal"] = true.into();
        v["drivetrain"]["gears"][1]["teeth"] = teeth.into();
        v["drivetrain"]["shafts"][1]["x"] = x.into();
    };
    expect(
        |v| ring(v, 18, 0.002),
        "drivetrain.meshes[0].gear",
        "internal mesh",
    );
    expect(
        |v| {
            ring(v, 60, 0.04);
            v["drivetrain"]["meshes"][0]["pinion"] = "g_b".into();
            v["drivetrain"]["meshes"][0]["gear"] = "g_a".into();
        },
        "drivetrain.meshes[0].pinion",
        "external",
    );
    // A valid ring: 60 internal teeth around the 20-tooth pinion, 40 mm off its axis.
    let mut v = base();
    ring(&mut v, 60, 0.04);
    Model::from_json(&v.to_string(), "ring").unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn conflicting_ratios_in_a_loop_of_three_external_meshes() {
    // Three shafts meshing pairwise: each external mesh reverses the sense, so A -> B -> C
    // and A -> C disagree.
    let mut v = base();
    let m = 0.002;
    let (x, y) = (6.0 * m, (900.0f64 - 36.0).sqrt() * m);
    let dt = &mut v["drivetrain"];
    dt["gears"][1]["teeth"] = 30.into();
    dt["shafts"][1]["x"] = (25.0 * m).into();
    dt["shafts"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "name": "sh_c", "x": x, "y": y,
        "rigid": { "mass": 2.0, "polar_inertia": 1e-3, "diametral_inertia": 2e-3 } }));
    dt["gears"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "name": "g_c", "node": "sh_c", "teeth": 40 }));
    let mesh = |name: &str, p: &str, g: &str| json!({ "name": name, "pinion": p, "gear": g, "normal_module": m, "face_width": 0.02 });
    dt["meshes"]
        .as_array_mut()
        .unwrap()
        .push(mesh("gr_bc", "g_b", "g_c"));
    dt["meshes"]
        .as_array_mut()
        .unwrap()
        .push(mesh("gr_ac", "g_a", "g_c"));
    dt["bearings"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "name": "brg_c", "node": "sh_c",
        "stiffness": { "x": 1e8, "y": 1e8, "z": 1e8, "rx": 1e5, "ry": 1e5 } }));
    let errors = refused(&v);
    assert!(
        errors
            .iter()
            .any(|(p, r)| p.starts_with("drivetrain.meshes[")
                && r.contains("conflicting speed ratios")),
        "{errors:?}"
    );
}

#[test]
fn bearing_matrix_must_be_symmetric_and_psd() {
    let matrix = |k: Vec<Vec<f64>>| {
        move |v: &mut Value| {
            let b = &mut v["drivetrain"]["bearings"][0];
            b.as_object_mut().unwrap().remove("stiffness");
            b["matrix"] = json!({ "stiffness": k });
        }
    };
    let mut k: Vec<Vec<f64>> = (0..5)
        .map(|i| (0..5).map(|j| if i == j { 1e8 } else { 0.0 }).collect())
        .collect();
    k[0][1] = 1e6;
    expect(
        matrix(k.clone()),
        "drivetrain.bearings[0].matrix.stiffness",
        "symmetric",
    );
    k[1][0] = 1e6;
    // Symmetric and positive definite: accepted.
    let mut v = base();
    matrix(k.clone())(&mut v);
    Model::from_json(&v.to_string(), "matrix").unwrap_or_else(|e| panic!("{e}"));
    k[0][1] = 2e8;
    k[1][0] = 2e8;
    expect(
        matrix(k),
        "drivetrain.bearings[0].matrix.stiffness",
        "positive semi-definite",
    );
}

fn planetary(edit: impl FnOnce(&mut Value)) -> Vec<(String, String)> {
    let path = format!(
        "{}/../../models/planetary_4p.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v["drivetrain"]["planetary"][0]);
    refused(&v)
}

fn has(errors: &[(String, String)], path: &str, word: &str) {
    assert!(
        errors.iter().any(|(p, r)| p == path && r.contains(word)),
        "expected `{path}` ({word}), got {errors:?}"
    );
}

#[test]
fn planet_count_that_does_not_fit_the_ring() {
    let e = planetary(|st| st["planets"]["count"] = 7.into());
    has(&e, "drivetrain.planetary[0].planets.count", "do not fit");
    // Eight planets satisfy the assembly condition (120 / 8) but their tips overlap.
    let e = planetary(|st| st["planets"]["count"] = 8.into());
    has(&e, "drivetrain.planetary[0].planets.count", "overlap");
    let e = planetary(|st| st["planets"]["angles"] = json!([0.0, 90.0, 180.0, 271.0]));
    has(
        &e,
        "drivetrain.planetary[0].planets.angles[3]",
        "cannot be assembled",
    );
}

#[test]
fn ring_teeth_inconsistent_with_sun_and_planets() {
    let e = planetary(|st| st["ring"]["teeth"] = 86.into());
    has(
        &e,
        "drivetrain.planetary[0].ring.teeth",
        "ring = sun + 2 planet",
    );
}

#[test]
fn fixed_and_free_members_must_match_their_shafts() {
    let e = planetary(|st| st["ring"]["shaft"] = "sh_out".into());
    has(&e, "drivetrain.planetary[0].ring.shaft", "fixed");
    let e = planetary(|st| {
        st["carrier"].as_object_mut().unwrap().remove("shaft");
    });
    has(&e, "drivetrain.planetary[0].carrier.shaft", "missing");
}

#[test]
fn a_locked_planetary_stage_cannot_turn() {
    // Sun and carrier on the input shaft with the ring fixed: the Willis equation
    // (w_s - w_c) / (w_r - w_c) = -z_r / z_s then forces every member to stand still.
    let e = planetary(|st| st["carrier"]["shaft"] = "sh_in".into());
    assert!(
        e.iter().any(|(_, r)| r.contains("cannot turn")),
        "expected a refusal naming the locked train, got {e:?}"
    );
}

/// Found by the `model_json` fuzz target: a beam node refused for a negative inertia used to
/// make its element look the node up and panic; now the node's error is the answer.
#[test]
fn an_element_on_a_refused_node_reports_the_node() {
    let text = include_str!("../../../models/ev_two_stage_helical.json");
    let mut v: Value = serde_json::from_str(text).unwrap();
    v["drivetrain"]["shafts"][2]["nodes"][0]["diametral_inertia"] = (-0.012).into();
    let errors = refused(&v);
    assert!(
        errors.iter().any(
            |(p, r)| p == "drivetrain.shafts[2].nodes[0].diametral_inertia"
                && r.contains("below zero")
        ),
        "{errors:?}"
    );
}
