//! Every kind of malformed model file is refused with a message naming the field and reason.

use gearbox_nvh::model::{Model, ModelError, BENCHMARK_JSON};
use serde_json::Value;

fn benchmark_value() -> Value {
    serde_json::from_str(BENCHMARK_JSON).unwrap()
}

/// Load a JSON value as a model file and return the error it must produce.
fn refused(v: &Value) -> ModelError {
    Model::from_json(&v.to_string(), "test.json").expect_err("model must be refused")
}

fn assert_field(err: &ModelError, path: &str, words: &str) {
    let hit = err
        .field_errors()
        .iter()
        .any(|e| e.path == path && e.reason.contains(words));
    assert!(hit, "expected `{path}: ...{words}...`, got: {err}");
    let text = err.to_string();
    assert!(
        text.contains("test.json") && text.contains(path),
        "message names file and field: {text}"
    );
}

#[test]
fn the_shipped_benchmark_is_valid() {
    Model::from_json(BENCHMARK_JSON, "benchmark.json").unwrap();
}

#[test]
fn missing_field() {
    let mut v = benchmark_value();
    v["coordinates"][0].as_object_mut().unwrap().remove("kind");
    assert_field(&refused(&v), "coordinates[0]", "missing field `kind`");
}

#[test]
fn unknown_field() {
    let mut v = benchmark_value();
    v["meshes"][0]["stifness"] = 1.0.into();
    assert_field(
        &refused(&v),
        "meshes[0].stifness",
        "unknown field `stifness`",
    );
}

#[test]
fn wrong_type() {
    let mut v = benchmark_value();
    v["springs"][1]["stiffness"] = "stiff".into();
    assert_field(&refused(&v), "springs[1].stiffness", "expected f64");
}

#[test]
fn negative_mass() {
    let mut v = benchmark_value();
    v["coordinates"][1]["mass"] = (-2.4).into();
    assert_field(&refused(&v), "coordinates[1].mass", "greater than zero");
}

#[test]
fn translational_coordinate_without_mass() {
    let mut v = benchmark_value();
    v["coordinates"][2].as_object_mut().unwrap().remove("mass");
    assert_field(&refused(&v), "coordinates[2].mass", "needs `mass`");
}

#[test]
fn negative_stiffness() {
    let mut v = benchmark_value();
    v["springs"][0]["stiffness"] = (-3e8).into();
    assert_field(&refused(&v), "springs[0].stiffness", "must not be negative");
}

#[test]
fn zero_teeth() {
    let mut v = benchmark_value();
    v["meshes"][0]["pinion"]["teeth"] = 0.into();
    assert_field(&refused(&v), "meshes[0].pinion.teeth", "at least 1");
}

#[test]
fn negative_teeth() {
    let mut v = benchmark_value();
    v["meshes"][0]["gear"]["teeth"] = (-67).into();
    assert_field(&refused(&v), "meshes[0].gear.teeth", "invalid value");
}

#[test]
fn non_finite_value_in_the_file() {
    let text = BENCHMARK_JSON.replace("\"mass\": 25.0", "\"mass\": 1e999");
    let err = Model::from_json(&text, "test.json").unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("test.json") && msg.contains("out of range") && msg.contains("line 8"),
        "{msg}"
    );
}

#[test]
fn non_finite_value_set_in_code() {
    let mut spec = Model::benchmark().spec().clone();
    spec.rayleigh.beta = f64::NAN;
    spec.meshes[0].k_mean = f64::INFINITY;
    let err = Model::new(spec, "test.json").unwrap_err();
    assert_field(&err, "rayleigh.beta", "finite");
    assert_field(&err, "meshes[0].k_mean", "finite");
}

#[test]
fn unknown_coordinate() {
    let mut v = benchmark_value();
    v["springs"][2]["to"] = "hsg_pannel".into();
    assert_field(
        &refused(&v),
        "springs[2].to",
        "unknown coordinate `hsg_pannel`",
    );
}

#[test]
fn duplicate_names() {
    let mut v = benchmark_value();
    v["springs"][3]["name"] = "hsg_k34".into();
    assert_field(&refused(&v), "springs[3].name", "duplicate name `hsg_k34`");
}

#[test]
fn name_without_a_model_md_prefix() {
    let mut v = benchmark_value();
    v["coordinates"][3]["name"] = "panel".into();
    v["springs"][2]["to"] = "panel".into();
    v["springs"][3]["from"] = "panel".into();
    v["acoustics"]["radiators"][0]["coordinate"] = "panel".into();
    assert_field(
        &refused(&v),
        "coordinates[3].name",
        "must start with one of",
    );
}

#[test]
fn singular_stiffness_names_the_unsupported_coordinates() {
    let mut v = benchmark_value();
    // Without k4 and k1 the whole chain floats.
    let springs = v["springs"].as_array_mut().unwrap();
    springs.retain(|s| s["to"] != "ground");
    let err = refused(&v);
    let e = &err.field_errors()[0];
    assert_eq!(e.path, "springs");
    assert!(
        e.reason.contains("singular")
            && e.reason.contains("gr_pinion")
            && e.reason.contains("hsg_panel"),
        "{err}"
    );
}

#[test]
fn singular_stiffness_only_names_the_floating_part() {
    let mut v = benchmark_value();
    // Remove the seat-panel and panel-ground springs: the panel alone floats.
    let springs = v["springs"].as_array_mut().unwrap();
    springs.retain(|s| s["name"] != "hsg_k34" && s["name"] != "hsg_k4");
    let err = refused(&v);
    let reason = &err.field_errors()[0].reason;
    assert!(
        reason.contains("hsg_panel") && !reason.contains("gr_pinion"),
        "{reason}"
    );
}

#[test]
fn not_json_reports_line_and_column() {
    let text = "{\n  \"name\": \"x\",\n  \"coordinates\": [ oops ]\n}";
    match Model::from_json(text, "test.json").unwrap_err() {
        ModelError::Syntax {
            line,
            column,
            source,
            ..
        } => {
            assert_eq!((line, column), (3, 20));
            assert_eq!(source, "test.json");
        }
        other => panic!("expected a syntax error, got {other}"),
    }
}

#[test]
fn missing_file() {
    let err = Model::load(std::path::Path::new("/no/such/model.json")).unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }));
    assert!(err.to_string().contains("/no/such/model.json"), "{err}");
}

#[test]
fn stiffness_variation_that_would_make_the_mesh_stiffness_negative() {
    let mut v = benchmark_value();
    v["meshes"][0]["stiffness_variation"]["harmonics"][0]["amp"] = 1.2.into();
    assert_field(
        &refused(&v),
        "meshes[0].stiffness_variation.harmonics",
        "not stay positive",
    );
}

#[test]
fn bearing_exponent_out_of_range() {
    let mut v = benchmark_value();
    v["bearings"] = serde_json::json!([{ "name": "brg_x", "from": "hsg_seat", "to": "ground", "stiffness": 1e7, "exponent": 3.0 }]);
    assert_field(&refused(&v), "bearings[0].exponent", "[1, 2]");
}

#[test]
fn rotational_gear_without_base_radius() {
    let mut v = benchmark_value();
    v["coordinates"][0] =
        serde_json::json!({ "name": "gr_pinion", "kind": "rotational", "inertia": 1e-3 });
    let err = refused(&v);
    assert_field(&err, "meshes[0].pinion.base_radius", "base radius");
}

#[test]
fn all_problems_are_reported_at_once() {
    let mut v = benchmark_value();
    v["coordinates"][0]["mass"] = (-1.0).into();
    v["springs"][0]["stiffness"] = (-1.0).into();
    v["acoustics"]["receivers"][0]["distance"] = 0.0.into();
    let err = refused(&v);
    assert!(err.field_errors().len() >= 3, "{err}");
}

#[test]
fn an_oversized_file_is_refused_before_it_is_read() {
    // A sparse 65 MiB file: over the 64 MiB cap of every input file (model and descriptor).
    let dir = std::env::temp_dir().join(format!("gnvh-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.json");
    std::fs::File::create(&path)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    let err = Model::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("huge.json") && err.contains("more than the 64 MiB"),
        "{err}"
    );
    let err = gearbox_nvh::excitation::descriptor::Descriptor::load(&path)
        .unwrap_err()
        .to_string();
    assert!(err.contains("more than the 64 MiB"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_model_beyond_the_coordinate_cap_is_refused_before_its_matrices_exist() {
    let mut v = benchmark_value();
    let many: Vec<Value> = (0..3201)
        .map(|i| serde_json::json!({ "name": format!("hsg_m{i}"), "kind": "translational", "mass": 1.0 }))
        .collect();
    v["coordinates"] = Value::Array(many);
    assert_field(
        &refused(&v),
        "coordinates",
        "more than the 3200 a model may have",
    );
}

#[test]
fn a_non_physical_magnitude_is_named_not_taken_for_a_rigid_body_mode() {
    for (coord, mass) in [(3, 1e300), (0, 1e-300), (1, 1e12)] {
        let mut v = benchmark_value();
        v["coordinates"][coord]["mass"] = mass.into();
        let err = refused(&v);
        let path = format!("coordinates[{coord}].mass");
        assert_field(&err, &path, "outside the physical range [1e-9, 1e9] kg");
        assert!(!err.to_string().contains("rigid-body"), "{err}");
    }
    let mut v = benchmark_value();
    v["springs"][2]["stiffness"] = 1e300.into();
    assert_field(
        &refused(&v),
        "springs[2].stiffness",
        "outside the physical range",
    );
    let mut v = benchmark_value();
    v["meshes"][0]["k_mean"] = 1e200.into();
    assert_field(
        &refused(&v),
        "meshes[0].k_mean",
        "outside the physical range",
    );
}

#[test]
fn ill_conditioned_matrices_are_named_with_the_extreme_coordinates() {
    // every value in range, but the pinion's k/m is 7e10 times the panel's
    let mut v = benchmark_value();
    v["coordinates"][0]["mass"] = 1e-9.into();
    let err = refused(&v);
    assert_field(&err, "coordinates", "ill-conditioned");
    let text = err.to_string();
    assert!(
        text.contains("from hsg_panel")
            && text.contains("to gr_pinion (stiffness 1.5e9, mass 1e-9"),
        "{text}"
    );
    assert!(!text.contains("rigid-body"), "{text}");
}

#[test]
fn with_parameter_refuses_switch_codes_and_magnitudes_with_the_reason() {
    let m = Model::benchmark();
    for v in [0.5, 1.5, -3.0, 2.0] {
        let err = m.with_parameter("gr_km_source", v).unwrap_err().to_string();
        assert!(
            err.contains(&format!(
                "gr_km_source = {v} is not allowed: the allowed values are 0, 1"
            )),
            "{err}"
        );
    }
    assert_eq!(
        m.with_parameter("gr_km_source", 1.0)
            .unwrap()
            .parameter("gr_km_source"),
        Some(1.0)
    );
    let err = m.with_parameter("sol_method", 1.5).unwrap_err().to_string();
    assert!(err.contains("the allowed values are 0, 1, 2"), "{err}");
    let err = m.with_parameter("sol_rtol", 0.0).unwrap_err().to_string();
    assert!(
        err.contains("sol_rtol = 0 must be greater than zero"),
        "{err}"
    );
    let err = m
        .with_parameter("hsg_panel_mass", 1e300)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("physical range") && !err.contains("rigid-body"),
        "{err}"
    );
}
