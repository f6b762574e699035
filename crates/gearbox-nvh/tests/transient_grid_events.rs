//! A correct contact change never aborts a run, whatever the communication grid: ordinary
//! rattling backlash cases (static load below the TE's swing, impacts across the backlash) are
//! advanced on many grids; every run completes and the runs agree with each other.

mod common;

use common::{benchmark_with, output_index};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};

fn case(f0: f64, te: f64, force: f64, backlash: f64) -> Model {
    benchmark_with(|v| {
        v["operating"]["mesh_load"] = f0.into();
        v["meshes"][0]["transmission_error"]["harmonics"][0]["amp"] = te.into();
        v["meshes"][0]["excitation"]["force_amp"] = force.into();
        v["meshes"][0]["backlash"] = backlash.into();
    })
}

/// Run to `t_end` on the grid `h`; `Err` names the time and reason of an abort.
fn run(model: &Model, rpm: f64, h: f64, t_end: f64) -> Result<f64, String> {
    let mut opts = SolverOptions::from_model(model);
    opts.rtol = 1e-8;
    let mut sim = Simulator::new(model, &opts).map_err(|e| e.to_string())?;
    sim.set_input(gearbox_nvh::transient::Input::Speed, rpm);
    sim.start_from_static_state();
    let n = (t_end / h).round() as usize;
    for k in 1..=n {
        sim.advance_to(k as f64 * h)
            .map_err(|e| format!("h = {h:e}: {e}"))?;
    }
    Ok(sim.outputs()[output_index(model, "gr_contact_events")])
}

#[test]
fn rattling_backlash_never_aborts_on_any_grid() {
    let cases = [
        (case(500.0, 1.2e-6, 100.0, 50e-6), [3010.0, 3050.0, 3060.0]),
        (case(500.0, 1.0e-6, 900.0, 20e-6), [2875.0, 3150.0, 3500.0]),
    ];
    let mut failures = Vec::new();
    let mut runs = 0;
    for (model, speeds) in &cases {
        for &rpm in speeds {
            let mut events = Vec::new();
            for k in 0..24 {
                let h = 1e-4 * (1.0 + 0.0373 * k as f64);
                runs += 1;
                match run(model, rpm, h, 0.03) {
                    Err(e) => failures.push(format!("{rpm} rpm: {e}")),
                    Ok(ev) => events.push(ev),
                }
            }
            // The grids are different step sequences through the same impacts: they count
            // the same contact changes (within a few of the ~100-300 events of 30 ms).
            let (lo, hi) = events
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
            assert!(
                events.is_empty() || (hi - lo) <= 0.02 * hi + 2.0,
                "{rpm} rpm: contact changes {lo}..{hi} across grids"
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} runs aborted:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
