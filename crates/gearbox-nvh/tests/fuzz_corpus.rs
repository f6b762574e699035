//! The fuzz corpus and every crash input the fuzzers found (`fuzz/corpus/<target>/`,
//! `fuzz/regressions/<target>/`) replayed through the loaders on every test run: each input is
//! refused with an error or accepted, none panics. See docs/fuzzing.md.

use gearbox_nvh::excitation::descriptor::Descriptor;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::path::PathBuf;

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
