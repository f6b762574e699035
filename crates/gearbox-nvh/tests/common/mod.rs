//! Helpers shared by the transient tests.
#![allow(dead_code)]

use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{SimError, Simulator};
use std::f64::consts::PI;

pub fn output_index(model: &Model, name: &str) -> usize {
    Simulator::output_specs(model)
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no output {name}"))
}

/// Model with JSON edits applied to the benchmark.
pub fn benchmark_with(edit: impl FnOnce(&mut serde_json::Value)) -> Model {
    let mut v: serde_json::Value =
        serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    edit(&mut v);
    Model::from_json(&v.to_string(), "test model").unwrap_or_else(|e| panic!("{e}"))
}

/// Amplitude of the component at `omega` of output `idx`, fitted over `periods` whole periods
/// sampled `per_period` times each from the current time on.
pub fn harmonic_amplitude(
    sim: &mut Simulator,
    idx: usize,
    omega: f64,
    periods: usize,
    per_period: usize,
) -> Result<f64, SimError> {
    let t0 = sim.time();
    let period = 2.0 * PI / omega;
    let n = periods * per_period;
    let (mut a, mut b) = (0.0, 0.0);
    for k in 1..=n {
        let t = t0 + k as f64 * period / per_period as f64;
        sim.advance_to(t)?;
        let u = sim.outputs()[idx];
        a += u * (omega * t).cos();
        b += u * (omega * t).sin();
    }
    Ok(2.0 * (a * a + b * b).sqrt() / n as f64)
}
