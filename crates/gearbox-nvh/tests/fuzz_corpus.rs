//! The fuzz corpus and every crash input the fuzzers found (`fuzz/corpus/<target>/`,
//! `fuzz/regressions/<target>/`) replayed through the loaders on every test run: each input is
//! refused with an error or accepted, none panics. See docs/fuzzing.md.

use gearbox_nvh::excitation::descriptor::Descriptor;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::path::PathBuf;

#[path = "../../../fuzz/edit_script.rs"]
mod edit_script;

fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz"));
    let mut out = Vec::new();
    for dir in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_file() {
                let bytes = std::fs::read(&p).unwrap();
                out.push((p, bytes));
            }
        }
    }
    out
}

fn text(bytes: &[u8]) -> Option<&str> {
    std::str::from_utf8(bytes).ok()
}

#[test]
fn model_inputs_never_panic() {
    let all = inputs("model_json");
    assert!(
        !all.is_empty(),
        "the corpus holds the shipped models at least"
    );
    for (p, b) in &all {
        if let Some(t) = text(b) {
            let _ = Model::from_json(t, &p.display().to_string());
        }
    }
}

#[test]
fn descriptor_inputs_never_panic() {
    for (p, b) in inputs("descriptor_json") {
        if let Some(t) = text(&b) {
            let _ = Descriptor::from_json(t, &p.display().to_string());
        }
    }
    for (p, b) in inputs("descriptor_csv") {
        if let Some(t) = text(&b) {
            let _ = gearbox_nvh::excitation::csv::from_csv(t, &p.display().to_string());
        }
    }
}

#[test]
fn superelement_inputs_never_panic() {
    use gearbox_nvh::superelement::{dmig, dofmap, mtx, Dof, MAX_DOFS};
    let all = inputs("superelement");
    assert!(
        !all.is_empty(),
        "the corpus holds the example superelement files at least"
    );
    for (_, b) in all {
        let Some(t) = text(&b) else { continue };
        let _ = mtx::read(t, "corpus");
        let _ = dofmap::read(t, "corpus");
        for m in dmig::read(t, "corpus").unwrap_or_default() {
            let mut dofs: Vec<Dof> = m.entries.iter().flat_map(|e| [e.row, e.column]).collect();
            dofs.sort();
            dofs.dedup();
            dofs.truncate(MAX_DOFS);
            let _ = m.to_dense(&dofs, "corpus");
        }
    }
}

#[test]
fn state_inputs_never_panic_and_a_refusal_leaves_the_simulator_running() {
    let mut base = Simulator::new(&Model::benchmark(), &SolverOptions::default()).unwrap();
    base.advance_to(1e-4).unwrap();
    for (_, b) in inputs("fmu_state") {
        let mut sim = base.clone();
        if sim.restore_bytes(&b).is_err() {
            sim.advance_to(sim.time() + 1e-5).unwrap();
        }
    }
}

#[test]
fn edited_states_never_panic_or_run_away() {
    let mut base = Simulator::new(&Model::benchmark(), &SolverOptions::default()).unwrap();
    base.advance_to(1e-4).unwrap();
    let bytes = base.to_bytes();
    let all = inputs("fmu_state_fields");
    assert!(!all.is_empty(), "the regression inputs at least");
    for (p, script) in all {
        let mut sim = base.clone();
        let restored = sim.restore_bytes(&edit_script::edited(&bytes, &script));
        let t = sim.time();
        let stepped = sim.advance_to(t + 1e-5);
        assert!(restored.is_ok() || stepped.is_ok(), "{}", p.display());
    }
}

/// The first finding of `fmu_state_fields`: a time field moved to 4.3e5 s with everything
/// else intact used to sample the acoustic grid up to it (hours); it is refused by name.
#[test]
fn a_state_whose_time_is_off_its_acoustic_grid_is_refused() {
    let mut sim = Simulator::new(&Model::benchmark(), &SolverOptions::default()).unwrap();
    // The states of an unstarted and of a started simulator pass the checks.
    sim.clone().restore_bytes(&sim.to_bytes()).unwrap();
    sim.advance_to(1e-4).unwrap();
    sim.clone().restore_bytes(&sim.to_bytes()).unwrap();
    let mut bytes = sim.to_bytes();
    let t = sim.time().to_le_bytes();
    // The time is the first field after the header.
    let at = bytes.windows(8).position(|w| w == t).unwrap();
    bytes[at..at + 8].copy_from_slice(&4.3e5f64.to_le_bytes());
    let err = sim.restore_bytes(&bytes).unwrap_err();
    assert!(
        err.reason.contains("acoustic source ends"),
        "{}",
        err.reason
    );
    assert_eq!(sim.time().to_bits(), 1e-4f64.to_bits());
}
