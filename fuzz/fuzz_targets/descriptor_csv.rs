//! Any bytes as an LTCA descriptor in CSV.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = gearbox_nvh::excitation::csv::from_csv(text, "fuzz");
    }
});
