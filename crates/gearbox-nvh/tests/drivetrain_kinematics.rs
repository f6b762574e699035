//! Speed ratios of the shipped drivetrain models against the tooth counts: the generic ratio
//! chain (`Structure::ratio`) and the transient's shaft speed outputs at the start.

mod common;

use gearbox_nvh::model::Model;
use gearbox_nvh::transient::Simulator;
use gearbox_nvh::transient::SolverOptions;

fn load(file: &str) -> Model {
    let path = format!("{}/../../models/{file}", env!("CARGO_MANIFEST_DIR"));
    Model::load(std::path::Path::new(&path)).unwrap_or_else(|e| panic!("{e}"))
}

/// Ratio of `name` from the structure (1 for the held input).
fn ratio(model: &Model, name: &str) -> f64 {
    let s = model.structure();
    if s.held.as_deref() == Some(name) {
        return 1.0;
    }
    s.ratio[s
        .index_of(name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))]
}

fn start_speed(model: &Model, name: &str) -> f64 {
    let sim = Simulator::new(model, &SolverOptions::default()).unwrap();
    sim.outputs()[common::output_index(model, &format!("{name}_speed"))]
}

fn check(model: &Model, output: &str, expected_ratio: f64) {
    let speed = model.spec().operating.speed_rpm;
    let r = ratio(model, output);
    assert!(
        (r - expected_ratio).abs() <= 1e-12 * expected_ratio,
        "ratio {r} vs {expected_ratio}"
    );
    let out = start_speed(model, output);
    let expected = speed * expected_ratio;
    assert!(
        (out - expected).abs() <= 1e-12 * expected,
        "output speed {out} rpm vs {expected} rpm"
    );
    let input = start_speed(model, "sh_in");
    assert!((input - speed).abs() <= 1e-12 * speed, "input {input} rpm");
}

#[test]
fn two_stage_output_turns_at_the_product_of_tooth_ratios() {
    let model = load("ev_two_stage_helical.json");
    check(&model, "sh_out", (21.0 / 64.0) * (19.0 / 56.0));
    // The intermediate shaft turns positively too (its torsion is counted in its own sense).
    let mid = ratio(&model, "sh_mid");
    assert!((mid - 21.0 / 64.0).abs() <= 1e-12, "{mid}");
}

#[test]
fn planetary_carrier_turns_at_sun_over_sun_plus_ring() {
    let model = load("planetary_4p.json");
    check(&model, "sh_out", 36.0 / (36.0 + 84.0));
    // Planets spin backwards relative to the carrier: -(z_s / z_p) (w_s - w_c) + w_c.
    let c = 36.0 / 120.0;
    let planet = c - 36.0 / 24.0 * (1.0 - c);
    for k in 1..=4 {
        let r = ratio(&model, &format!("pg_p{k}"));
        assert!((r - planet).abs() <= 1e-12, "planet {k}: {r} vs {planet}");
    }
}
