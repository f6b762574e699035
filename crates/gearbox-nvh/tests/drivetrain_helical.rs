//! The EV two-stage helical reducer at its static operating point: axial bearing force against
//! the tangential force times tan(helix angle), radial bearing forces against the mesh force's
//! transverse components, and the torque balance through both stages.

mod common;

use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};

/// The shipped reducer without its TE: the TE's rate would add a mesh damping force to the
/// start (the static balance is that of the spring forces).
fn ev() -> Model {
    let path = format!(
        "{}/../../models/ev_two_stage_helical.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for mesh in v["drivetrain"]["meshes"].as_array_mut().unwrap() {
        mesh["transmission_error"] = serde_json::json!({});
    }
    Model::from_json(&v.to_string(), "ev").unwrap_or_else(|e| panic!("{e}"))
}

/// Transverse pressure angle and base helix angle from the normal data (degrees in, rad out).
fn angles(alpha_n: f64, beta: f64) -> (f64, f64) {
    let (an, b) = (alpha_n.to_radians(), beta.to_radians());
    let at = (an.tan() / b.cos()).atan();
    (at, (b.tan() * at.cos()).atan())
}

/// Base radius from normal module, teeth and helix angle.
fn base_radius(m_n: f64, z: f64, alpha_n: f64, beta: f64) -> f64 {
    let (at, _) = angles(alpha_n, beta);
    m_n * z / (2.0 * beta.to_radians().cos()) * at.cos()
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-8 * b.abs().max(1e-9),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn static_mesh_and_bearing_forces_balance() {
    let model = ev();
    let sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let out = |name: &str| sim.outputs()[common::output_index(&model, name)];
    let (f1, f2) = (out("gr_1_mesh_force"), out("gr_2_mesh_force"));
    assert!(f1 > 0.0 && f2 > 0.0, "meshes in compression: {f1}, {f2}");

    // Input shaft: only bearing A is axial; the pinion's thrust is F sin(beta_b), equal to the
    // tangential force F cos(beta_b) cos(alpha_t) times tan(beta) at the reference centre distance.
    let (at1, bb1) = angles(20.0, 25.0);
    let ft1 = f1 * bb1.cos() * at1.cos();
    close(
        out("brg_in_a_force_z"),
        ft1 * 25f64.to_radians().tan(),
        "axial",
    );

    // Radial: the mesh pushes the pinion by -F n; n has the transverse components
    // F cos(beta_b) (sin(alpha_t), cos(alpha_t)) with the intermediate shaft along +x.
    let fx = out("brg_in_a_force_x") + out("brg_in_b_force_x");
    let fy = out("brg_in_a_force_y") + out("brg_in_b_force_y");
    close(fx, -f1 * bb1.cos() * at1.sin(), "radial x");
    close(fy, -ft1, "tangential y");

    // Torques: the output gear carries the load, the intermediate shaft passes it on, and the
    // input torque is the load over the overall ratio.
    let (_, bb2) = angles(20.0, 22.0);
    let t_load = model.spec().operating.load_torque;
    let rb = |m, z, b| base_radius(m, z, 20.0, b);
    close(
        f2 * rb(2.0e-3, 56.0, 22.0) * bb2.cos(),
        t_load,
        "output torque",
    );
    close(
        f1 * rb(1.5e-3, 64.0, 25.0) * bb1.cos(),
        f2 * rb(2.0e-3, 19.0, 22.0) * bb2.cos(),
        "intermediate torque",
    );
    let ratio = (21.0 / 64.0) * (19.0 / 56.0);
    close(
        f1 * rb(1.5e-3, 21.0, 25.0) * bb1.cos(),
        t_load * ratio,
        "input torque",
    );
}

#[test]
fn the_transient_runs_from_the_static_point() {
    // The shipped model as is (with its TE): 2 ms at 10000 rpm, about 7 mesh periods of stage 1.
    let path = format!(
        "{}/../../models/ev_two_stage_helical.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let model = Model::load(std::path::Path::new(&path)).unwrap();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(2e-3).unwrap();
    assert!(sim.outputs().iter().all(|v| v.is_finite()));
    let speed = sim.outputs()[common::output_index(&model, "sh_out_speed")];
    let nominal = 10000.0 * (21.0 / 64.0) * (19.0 / 56.0);
    assert!((speed - nominal).abs() < 0.01 * nominal, "{speed} rpm");
}
