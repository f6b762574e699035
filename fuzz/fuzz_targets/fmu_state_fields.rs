//! A genuine serialized simulator state with fuzzer-chosen bytes changed, so that the mutations
//! start from a valid header and fingerprint and reach the field parser and the consistency
//! checks (random bytes, the `fmu_state` target, rarely get past the header): refused or
//! restored; a refused state leaves the simulator able to step, a restored one steps or reports
//! an error, and nothing panics or hangs. The input is an edit script (`fuzz/edit_script.rs`).
#![no_main]
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

#[path = "../edit_script.rs"]
mod edit_script;

fn started() -> &'static (Simulator, Vec<u8>) {
    static SIM: OnceLock<(Simulator, Vec<u8>)> = OnceLock::new();
    SIM.get_or_init(|| {
        let mut sim = Simulator::new(&Model::benchmark(), &SolverOptions::default()).unwrap();
        sim.advance_to(1e-4).unwrap();
        let bytes = sim.to_bytes();
        (sim, bytes)
    })
}

fuzz_target!(|script: &[u8]| {
    let (sim, bytes) = started();
    let mut sim = sim.clone();
    match sim.restore_bytes(&edit_script::edited(bytes, script)) {
        Ok(()) => {
            let _ = sim.advance_to(sim.time() + 1e-5);
        }
        Err(_) => assert!(sim.advance_to(sim.time() + 1e-5).is_ok()),
    }
});
