//! The transient in modal coordinates (`SolverOptions::modal_cutoff`, FMU parameter
//! `sol_modal_cutoff`) against the same model integrated in its own coordinates: exact with a
//! complete basis, within the reported truncation measure with a truncated one; the meshes'
//! backlash stays nonlinear (the contact changes are the same events).

mod common;

use common::output_index;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use serde_json::json;
use std::path::PathBuf;
use test_support::housing::{benchmark_with_housing, craig_bampton, write_housing, Chain};

/// The benchmark's nonlinear case: backlash 50 um, 300 N, 1 um of TE (contact is lost every
/// mesh period).
fn rattling(v: &mut serde_json::Value) {
    v["meshes"][0]["backlash"] = json!(5e-5);
    v["meshes"][0]["transmission_error"]["harmonics"] = json!([{"amp": 1e-6, "phase": 0.0}]);
    v["operating"]["mesh_load"] = json!(300.0);
}

fn lumped_rattling() -> Model {
    let mut v: serde_json::Value =
        serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    rattling(&mut v);

    Model::from_json(&v.to_string(), "rattling benchmark").unwrap()
}

/// The rattling benchmark on a Craig-Bampton chain housing of `inner` masses with every
/// fixed-interface mode, 2 % modal damping.
fn chain_rattling(inner: usize) -> Model {
    let chain = Chain::new(inner);
    let (m, k) = chain.matrices();
    let n = m.nrows();
    let r = craig_bampton(&k, &m, &[0, n - 1], inner);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("modal_chain_{inner}"));
    write_housing(&dir, &r.m, &r.k);
    let mut v = benchmark_with_housing();
    rattling(&mut v);
    v["superelements"][0]["modal_damping"] = json!({"ratio": 0.02});
    // Stiffer housing, more TE for the mesh to lose contact.
    v["meshes"][0]["transmission_error"]["harmonics"] = json!([{"amp": 4e-6, "phase": 0.0}]);
    Model::from_json_in(&v.to_string(), "rattling chain", Some(&dir)).unwrap()
}

fn options(modal_cutoff: f64) -> SolverOptions {
    SolverOptions {
        rtol: 1e-10,
        modal_cutoff,
        ..SolverOptions::default()
    }
}

/// Outputs `names` every 1e-4 s over `steps` steps, and the contact changes at the end.
fn history(model: &Model, o: &SolverOptions, names: &[&str], steps: usize) -> (Vec<Vec<f64>>, f64) {
    let mut sim = Simulator::new(model, o).unwrap_or_else(|e| panic!("{e}"));
    let idx: Vec<usize> = names.iter().map(|n| output_index(model, n)).collect();
    let mut out = vec![Vec::new(); names.len()];
    for k in 1..=steps {
        sim.advance_to(k as f64 * 1e-4).unwrap();
        for (o, &i) in out.iter_mut().zip(&idx) {
            o.push(sim.outputs()[i]);
        }
    }
    let events = sim.outputs()[output_index(model, "gr_contact_events")];
    (out, events)
}

/// Largest difference of `a` from `b` relative to the largest `|b|`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

const WATCHED: [&str; 4] = ["gr_mesh_force", "gr_dte", "hsg_panel_a", "ac_p"];

#[test]
fn a_complete_modal_basis_integrates_the_same_rattling_transient() {
    let model = lumped_rattling();
    // Rattling is sensitive: differences at rounding level grow by orders of magnitude at
    // grazing impacts. Over the first 0.012 s the two agree to 1e-6 with the same contact
    // changes; over 0.06 s the change of coordinates moves the result no more than a change of
    // the tolerance does.
    let steps = 600;
    let (phys, ev_phys) = history(&model, &options(0.0), &WATCHED, steps);
    let tighter = SolverOptions {
        rtol: 1e-11,
        ..options(0.0)
    };
    let (phys_tight, _) = history(&model, &tighter, &WATCHED, steps);
    let o = options(1e7);
    let sim = Simulator::new(&model, &o).unwrap();
    let basis = sim.basis().expect("modal coordinates");
    assert_eq!((basis.len(), basis.modes, basis.corrections), (4, 4, 0));
    assert_eq!(basis.truncation, 0.0);
    let (modal, ev_modal) = history(&model, &o, &WATCHED, steps);
    let (_, ev_short) = history(&model, &options(0.0), &WATCHED, 120);
    let (_, ev_short_modal) = history(&model, &o, &WATCHED, 120);
    println!(
        "contact changes {ev_modal} (physical {ev_phys}), in 0.012 s {ev_short_modal} ({ev_short})"
    );
    assert!(ev_short >= 20.0 && ev_phys >= 200.0, "the mesh rattles");
    assert_eq!(ev_short, ev_short_modal, "the same contact changes");
    for (k, name) in WATCHED.iter().enumerate() {
        let early = relative(&modal[k][..120], &phys[k][..120]);
        let e = relative(&modal[k], &phys[k]);
        let tol = relative(&phys_tight[k], &phys[k]);
        println!("{name}: {early:.2e} over 0.012 s; over 0.06 s {e:.2e} (rtol 1e-11 vs 1e-10: {tol:.2e})");
        assert!(early < 1e-6, "{name}: {early:e}");
        assert!(e <= 10.0 * tol, "{name}: {e:e} against {tol:e}");
    }
}

#[test]
fn a_truncated_basis_follows_the_full_superelement_within_its_truncation_measure() {
    let model = chain_rattling(40);
    assert_eq!(model.structure().dof(), 44);
    let (phys, ev_phys) = history(&model, &options(0.0), &WATCHED, 400);
    let mut previous = f64::INFINITY;
    for cutoff in [3000.0, 8000.0] {
        let o = options(cutoff);
        let sim = Simulator::new(&model, &o).unwrap();
        let b = sim.basis().unwrap();
        let measure = b.truncation;
        println!(
            "cut-off {cutoff} Hz: {} modes + {} corrections of 44, truncation {measure:.2e}",
            b.modes, b.corrections
        );
        assert!(b.len() < 16 && b.corrections >= 1);
        assert!(measure > 0.0 && measure < previous);
        previous = measure;
        let (modal, ev_modal) = history(&model, &o, &WATCHED, 400);
        println!("  contact changes {ev_modal} (full model {ev_phys})");
        assert!(ev_phys >= 10.0 && ev_modal == ev_phys);
        // What a truncated basis cannot follow: the modes above the cut-off that the start
        // (and each impact) excites. Once the start's have decayed (2 % damping, 0.02 s), the
        // difference is the measure's size (measured 2.2 times it at 3 kHz; 1.6e-7 at 8 kHz,
        // the integration's own level).
        for (k, name) in WATCHED.iter().enumerate().take(2) {
            let e = relative(&modal[k], &phys[k]);
            let late = relative(&modal[k][200..], &phys[k][200..]);
            println!("  {name}: {e:.2e}, after 0.02 s {late:.2e}");
            assert!(late <= 5.0 * measure + 5e-7, "{name}: {late:e}");
        }
    }
}

#[test]
fn a_bad_modal_cut_off_is_refused_naming_it() {
    let model = lumped_rattling();
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = Simulator::new(&model, &options(bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains("modal_cutoff"), "{e}");
    }
    let e = model
        .with_parameter("sol_modal_cutoff", -5.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("modal_cutoff") && e.contains("-5"), "{e}");
    assert!(model.with_parameter("sol_modal_cutoff", 5000.0).is_ok());
}

#[test]
fn a_modal_run_saves_and_restores_its_state() {
    let model = chain_rattling(10);
    let mut sim = Simulator::new(&model, &options(6000.0)).unwrap();
    sim.advance_to(0.01).unwrap();
    let bytes = sim.to_bytes();
    let mut copy = Simulator::new(&model, &options(6000.0)).unwrap();
    copy.restore_bytes(&bytes).unwrap();
    sim.advance_to(0.02).unwrap();
    copy.advance_to(0.02).unwrap();
    assert_eq!(sim.outputs(), copy.outputs());
    // A state carries its solver options: restored into a run in physical coordinates, it
    // continues in the modal ones.
    let mut other = Simulator::new(&model, &options(0.0)).unwrap();
    other.restore_bytes(&bytes).unwrap();
    assert!(other.basis().is_some());
    other.advance_to(0.02).unwrap();
    assert_eq!(sim.outputs(), other.outputs());
}
