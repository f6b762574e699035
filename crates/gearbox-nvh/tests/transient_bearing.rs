//! Bearings with radial clearance and a Hertzian law, and the solver's error reporting.

mod common;

use common::{benchmark_with, output_index};
use gearbox_nvh::transient::{Input, Simulator, SolverOptions};

const KB: f64 = 3e11; // N/m^1.5
const CLEARANCE: f64 = 1e-7;
const F0: f64 = 300.0;

fn clearance_model() -> gearbox_nvh::model::Model {
    benchmark_with(|v| {
        let springs = v["springs"].as_array_mut().unwrap();
        springs.retain(|s| s["name"] != "brg_k1");
        v["bearings"] = serde_json::json!([{ "name": "brg_p", "from": "gr_pinion", "to": "ground",
            "stiffness": KB, "clearance": CLEARANCE, "exponent": 1.5 }]);
        v["meshes"][0]["excitation"]["force_amp"] = 0.0.into();
        v["operating"]["mesh_load"] = F0.into();
    })
}

#[test]
fn hertzian_bearing_closes_its_clearance_and_carries_the_load() {
    let model = clearance_model();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.set_initial_state(&[0.0; 4], &[0.0; 4]).unwrap();
    let ib = output_index(&model, "brg_p_force");
    assert_eq!(sim.outputs()[ib], 0.0, "inside the clearance");
    sim.advance_to(0.3).unwrap();
    let (t_ev, elem) = sim.last_event().expect("the clearance closes");
    assert_eq!(elem, 1, "element index: bearings follow the meshes");
    assert!(t_ev > 0.0 && t_ev < 0.3);
    let o = sim.outputs();
    let u = o[output_index(&model, "gr_pinion_u")];
    let fb = o[ib];
    let fm = o[output_index(&model, "gr_mesh_force")];
    assert!(u > CLEARANCE);
    assert!(
        (fb - KB * (u - CLEARANCE).powf(1.5)).abs() < 1e-9 * fb,
        "law F = k d^n: {fb} at {u:e}"
    );
    // Static equilibrium of the pinion: load in, mesh force and bearing force out.
    assert!(
        (F0 - fm - fb).abs() < 1e-6 * F0,
        "F0 {F0} = mesh {fm} + bearing {fb}"
    );
    let ir = output_index(&model, "sol_energy_residual");
    let ie = output_index(&model, "sol_diss_struct");
    assert!(
        o[ir].abs() < 1e-6 * o[ie],
        "residual {} vs dissipated {}",
        o[ir],
        o[ie]
    );
}

#[test]
fn errors_name_the_input_or_the_time() {
    let model = clearance_model();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(1e-3).unwrap();
    let e = sim.try_set_input(Input::Speed, f64::NAN).unwrap_err();
    assert!(
        e.reason.contains("op_speed") && e.reason.contains("not finite"),
        "{}",
        e.reason
    );
    let e = sim.try_set_input(Input::KmExt(0), -1.0).unwrap_err();
    assert!(e.reason.contains("gr_km_ext"), "{}", e.reason);
    assert!(sim.try_set_input(Input::TeExt(3), 0.0).is_err());
    let e = sim
        .try_set_input_derivative(Input::Speed, 3, 1.0)
        .unwrap_err();
    assert!(
        e.reason.contains("op_speed") && e.reason.contains("order 3"),
        "{}",
        e.reason
    );
    let e = sim.advance_to(0.5e-3).unwrap_err();
    assert_eq!(e.time, 1e-3);
    assert!(e.reason.contains("cannot advance"));
    // Rounding-level stop times behind the current one are accepted.
    sim.advance_to(1e-3 - 1e-17).unwrap();
    sim.set_input(Input::MeshLoad, f64::INFINITY);
    let e = sim.advance_to(2e-3).unwrap_err();
    assert!(e.reason.contains("op_mesh_load"), "{}", e.reason);
    let bad = SolverOptions {
        rtol: 0.0,
        ..SolverOptions::default()
    };
    let e = Simulator::new(&model, &bad).unwrap_err();
    assert!(e.reason.contains("rtol"), "{}", e.reason);
}

#[test]
fn output_derivatives_follow_the_state() {
    let model = clearance_model();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.01).unwrap();
    let o = sim.outputs().to_vec();
    let iu = output_index(&model, "hsg_panel_u");
    assert_eq!(
        sim.output_derivative(iu, 1),
        Some(o[output_index(&model, "hsg_panel_v")])
    );
    assert_eq!(
        sim.output_derivative(iu, 2),
        Some(o[output_index(&model, "hsg_panel_a")])
    );
    let id = output_index(&model, "gr_dte");
    let d = sim.output_derivative(id, 1).unwrap();
    let vd = o[output_index(&model, "gr_pinion_v")] - o[output_index(&model, "gr_gear_v")];
    assert!((d - vd).abs() <= 1e-15 * vd.abs().max(1e-30));
    assert_eq!(sim.output_derivative(output_index(&model, "ac_p"), 1), None);
}
