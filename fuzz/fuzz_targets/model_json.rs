//! Any bytes as a model file (generic or drivetrain): refused with an error or accepted, never
//! a panic, a hang or an unbounded allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = gearbox_nvh::model::Model::from_json(text, "fuzz");
    }
});
