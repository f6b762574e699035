//! Helpers shared by the transient and spectrum tests.
#![allow(dead_code)]

use gearbox_nvh::analysis::sidebands::{ForceModel, SpectrumOptions};
use gearbox_nvh::excitation::{
    Excitation, FourierMesh, FourierSeries, MeshExcitation, ToothIndexed,
};
use gearbox_nvh::model::format::{Harmonic, Mesh};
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

/// The excitation of `mesh` with a Fourier source of one harmonic each, TE `te1 cos(phi)` and
/// stiffness `k_mean (1 + kappa1 cos(phi + 0.3))`, and the tooth-indexed data `tooth`.
pub fn fourier_excitation(
    mesh: &Mesh,
    k_mean: f64,
    te1: f64,
    kappa1: f64,
    tooth: ToothIndexed,
) -> Excitation {
    let mut ex = Excitation::from_mesh(mesh);
    ex.source = MeshExcitation::Fourier(FourierMesh {
        te: FourierSeries::new(
            0.0,
            &[Harmonic {
                amp: te1,
                phase: 0.0,
            }],
        ),
        k_mean,
        kappa: FourierSeries::new(
            0.0,
            &[Harmonic {
                amp: kappa1,
                phase: 0.3,
            }],
        ),
    });
    ex.tooth = tooth;
    ex
}

/// The same spectrum options with the constant-stiffness superposition as the force model.
pub fn mean_stiffness(opt: SpectrumOptions) -> SpectrumOptions {
    SpectrumOptions {
        force: ForceModel::MeanStiffness,
        ..opt
    }
}

/// Per-tooth errors of both gears of a 4/6-tooth pair and both runouts (amplitude, phase).
pub fn tooth_errors_4x6() -> ToothIndexed {
    ToothIndexed::new(
        &[1e-6, -0.5e-6, 0.2e-6, 0.0],
        &[0.3e-6, 0.0, -0.8e-6, 0.4e-6, 0.1e-6, 0.6e-6],
        (2e-6, 0.3),
        (1e-6, 2.0),
    )
    .unwrap()
}
