//! Any bytes as a serialized state restored into a running benchmark simulator: refused or
//! restored, and a refusal leaves the simulator able to step.
#![no_main]
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn started() -> &'static Simulator {
    static SIM: OnceLock<Simulator> = OnceLock::new();
    SIM.get_or_init(|| {
        let mut sim = Simulator::new(&Model::benchmark(), &SolverOptions::default()).unwrap();
        sim.advance_to(1e-4).unwrap();
        sim
    })
}

fuzz_target!(|data: &[u8]| {
    let mut sim = started().clone();
    if sim.restore_bytes(data).is_err() {
        assert!(sim.advance_to(sim.time() + 1e-5).is_ok());
    }
});
