//! Energy balance (docs/model.md section 2): E - E0 equals the integrated powers.

mod common;

use common::*;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};

/// Largest |residual| and the peak energy over `t_end`, sampled every 1e-4 s.
fn residual_and_peak(model: &Model, t_end: f64) -> (f64, f64) {
    let mut sim = Simulator::new(model, &SolverOptions::default()).unwrap();
    let (ie, ir) = (
        output_index(model, "sol_energy"),
        output_index(model, "sol_energy_residual"),
    );
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    let steps = (t_end / 1e-4).round() as usize;
    for k in 1..=steps {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        peak = peak.max(sim.outputs()[ie]);
        worst = worst.max(sim.outputs()[ir].abs());
    }
    (worst, peak)
}

/// Over 0.05 s the residual stays below `rel` of the peak energy; returns the peak.
fn assert_balances(model: &Model, rel: f64) -> f64 {
    let (worst, peak) = residual_and_peak(model, 0.05);
    println!("worst {worst:e} peak {peak:e}");
    assert!(
        worst < rel * peak,
        "residual {worst:e} J, peak energy {peak:e} J"
    );
    peak
}

fn parametric(v: &mut serde_json::Value) {
    let m = &mut v["meshes"][0];
    m["stiffness_variation"]["harmonics"] =
        serde_json::json!([{ "amp": 0.2, "phase": 0.4 }, { "amp": 0.05, "phase": 1.0 }]);
    m["transmission_error"]["harmonics"] =
        serde_json::json!([{ "amp": 2e-7, "phase": 0.0 }, { "amp": 5e-8, "phase": 2.0 }]);
    v["operating"]["mesh_load"] = 300.0.into();
}

#[test]
fn undamped_parametric_case_conserves_energy() {
    let model = benchmark_with(|v| {
        parametric(v);
        v["rayleigh"] = serde_json::json!({ "alpha": 0.0, "beta": 0.0 });
        v["meshes"][0]["damping"] = 0.0.into();
    });
    let peak = assert_balances(&model, 1e-6);
    assert!(peak > 0.0);
}

#[test]
fn damped_parametric_case_balances() {
    let model = benchmark_with(parametric);
    assert_balances(&model, 1e-6);
}

#[test]
fn impacting_case_balances() {
    let model = benchmark_with(|v| {
        let m = &mut v["meshes"][0];
        m["backlash"] = 2e-7.into();
        m["excitation"]["force_amp"] = 300.0.into();
        v["operating"]["mesh_load"] = 100.0.into();
    });
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.05).unwrap();
    assert!(sim.stats().events > 20, "impacts happen: {:?}", sim.stats());
    assert_balances(&model, 1e-5);
}

#[test]
fn every_power_term_takes_part_in_the_balance() {
    // The balance is only a check if each term is large compared with the residual.
    let model = benchmark_with(parametric);
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.05).unwrap();
    let o = sim.outputs().to_vec();
    let get = |n: &str| o[output_index(&model, n)];
    let residual = get("sol_energy_residual").abs();
    for term in [
        "sol_work_ext",
        "sol_work_param",
        "sol_work_te",
        "sol_diss_struct",
        "sol_diss_mesh",
    ] {
        assert!(
            get(term).abs() > 1e3 * residual,
            "{term} = {:e} vs residual {residual:e}",
            get(term)
        );
    }
}
