//! Gear trains that cannot work are refused with the field and the reason: conflicting ratios,
//! tooth counts that disagree with the base radii, a locked torque-driven train, an output that
//! does not turn, matrix elements that are not symmetric positive semi-definite.

use gearbox_nvh::model::{Model, ModelError};
use serde_json::{json, Value};

/// Two torsional coordinates in a 20/60 mesh, torque-driven.
fn train() -> Value {
    json!({
        "name": "Train",
        "coordinates": [
            { "name": "sh_in", "kind": "rotational", "inertia": 1.0e-4 },
            { "name": "sh_out", "kind": "rotational", "inertia": 1.0e-3 }
        ],
        "meshes": [{
            "name": "gr",
            "pinion": { "coordinate": "sh_in", "teeth": 20, "base_radius": 0.02 },
            "gear": { "coordinate": "sh_out", "teeth": 60, "base_radius": 0.06 },
            "k_mean": 3.0e8
        }],
        "operating": { "drive": "torque", "drive_torque": 1.0, "load_torque": 3.0 }
    })
}

fn refused(v: &Value) -> ModelError {
    Model::from_json(&v.to_string(), "train.json").expect_err("model must be refused")
}

fn assert_field(err: &ModelError, path: &str, words: &str) {
    let hit = err
        .field_errors()
        .iter()
        .any(|e| e.path.starts_with(path) && e.reason.contains(words));
    assert!(hit, "expected `{path}: ...{words}...`, got: {err}");
}

#[test]
fn the_valid_train_loads() {
    Model::from_json(&train().to_string(), "train.json").unwrap();
}

#[test]
fn a_mesh_between_coordinates_a_shaft_also_joins_cannot_turn() {
    let mut v = train();
    v["springs"] =
        json!([{ "name": "sh_link", "from": "sh_in", "to": "sh_out", "stiffness": 1e5 }]);
    assert_field(
        &refused(&v),
        "meshes[0]",
        "cannot turn: conflicting speed ratios",
    );
}

#[test]
fn tooth_counts_must_agree_with_the_base_radii() {
    let mut v = train();
    v["meshes"][0]["gear"]["teeth"] = 59.into();
    assert_field(
        &refused(&v),
        "meshes[0].gear.teeth",
        "disagree with the kinematics",
    );
}

#[test]
fn a_locked_train_cannot_be_torque_driven() {
    let mut v = train();
    v["springs"] =
        json!([{ "name": "sh_lock", "from": "sh_out", "to": "ground", "stiffness": 1e4 }]);
    assert_field(&refused(&v), "operating.drive", "locked");
}

#[test]
fn the_output_must_be_a_rotational_coordinate_that_turns() {
    let mut v = train();
    v["coordinates"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "name": "sh_idle", "kind": "rotational", "inertia": 1e-4 }));
    v["springs"] =
        json!([{ "name": "sh_idle_k", "from": "sh_idle", "to": "ground", "stiffness": 1e4 }]);
    v["operating"]["output"] = "sh_idle".into();
    assert_field(
        &refused(&v),
        "operating.output",
        "does not turn with the input",
    );
    v["operating"]["output"] = "sh_nowhere".into();
    assert_field(&refused(&v), "operating.output", "unknown coordinate");
}

#[test]
fn matrix_elements_must_be_symmetric_positive_semi_definite() {
    let mut v = train();
    v["matrices"] = json!([{ "name": "sh_k", "coordinates": ["sh_in", "sh_out"],
        "stiffness": [[1.0e4, -2.0e4], [-1.0e4, 1.0e4]] }]);
    assert_field(
        &refused(&v),
        "matrices[0].stiffness[1][0]",
        "must be symmetric",
    );
    v["matrices"][0]["stiffness"] = json!([[1.0e4, -2.0e4], [-2.0e4, 1.0e4]]);
    assert_field(
        &refused(&v),
        "matrices[0].stiffness",
        "positive semi-definite",
    );
    v["matrices"][0]["stiffness"] = json!([[1.0e4, -1.0e4]]);
    assert_field(
        &refused(&v),
        "matrices[0].stiffness",
        "must be a 2 x 2 matrix",
    );
    v["matrices"][0]["stiffness"] = json!([[1.0e4, -1.0e4], [-1.0e4, 1.0e4]]);
    v["matrices"][0]["coordinates"] = json!(["sh_in", "sh_in"]);
    assert_field(&refused(&v), "matrices[0].coordinates[1]", "appears twice");
}

#[test]
fn a_matrix_element_between_the_shafts_acts_like_a_spring() {
    // A 1 x 1 torsional matrix to ground on the gear under speed drive: the same modes as the
    // equal scalar spring.
    let mut a = train();
    a["operating"] = json!({ "drive": "speed" });
    a["springs"] = json!([{ "name": "sh_k", "from": "sh_out", "to": "ground", "stiffness": 5e3 }]);
    let mut b = train();
    b["operating"] = json!({ "drive": "speed" });
    b["matrices"] = json!([{ "name": "sh_k", "coordinates": ["sh_out", "ground"],
        "stiffness": [[5e3, -5e3], [-5e3, 5e3]] }]);
    let ka = Model::from_json(&a.to_string(), "a")
        .unwrap()
        .structure()
        .k_total();
    let kb = Model::from_json(&b.to_string(), "b")
        .unwrap()
        .structure()
        .k_total();
    assert_eq!(ka, kb);
}
