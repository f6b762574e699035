//! Issue 5, verification: in the linear regime (backlash 0) the settled spectrum of the
//! transient response at each GMF harmonic equals the frequency-domain response of that
//! harmonic.
//!
//! The transient runs start from the solver's static state (no frequency-domain initial
//! condition, so nothing of the reference leaks into the run) and settle for 0.3 s: the
//! slowest mode (415 Hz, zeta 0.02, time constant 19 ms) decays by 1e-7, mode 2 (1163 Hz,
//! about 8 ms) far more. The lines are then a DFT over whole mesh periods of the sampled
//! outputs. The references are independent of the time integrator:
//! - constant stiffness, multi-harmonic Fourier TE: the direct complex solve
//!   `analysis::harmonic::direct` of `mesh_order_load` (TE term `G^T (k + i w c_m) E_h`) per
//!   harmonic;
//! - the SYNTHETIC LTCA descriptor (tables with periodic stiffness and a static load): the
//!   harmonic balance `analysis::sidebands::spectrum` with `ForceModel::Parametric` (the exact
//!   periodic steady state of the linear time-periodic model).

mod common;

use common::{benchmark_with, mean_stiffness, output_index};
use gearbox_nvh::analysis::acoustics::receiver_pressure;
use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load};
use gearbox_nvh::analysis::sidebands::{line_index, spectrum, ForceModel, SpectrumOptions};
use gearbox_nvh::excitation::{Descriptor, Excitation, ToothIndexed};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use num_complex::Complex64;
use std::f64::consts::TAU;

const TOL: f64 = 5e-3; // issue 5: 0.5 %

/// Single-sided complex lines `X_h` (`x(t) = Re(X_h exp(i h w_m t))`, absolute time) of the
/// outputs `idx` at mesh harmonics `1..=harmonics`: DFT over `periods` mesh periods sampled
/// `per_period` times each, from the current time on.
fn settled_lines(
    sim: &mut Simulator,
    idx: &[usize],
    f_mesh: f64,
    harmonics: usize,
    periods: usize,
    per_period: usize,
) -> Vec<Vec<Complex64>> {
    let t0 = sim.time();
    let n = periods * per_period;
    let dt = 1.0 / (f_mesh * per_period as f64);
    let mut acc = vec![vec![Complex64::default(); harmonics]; idx.len()];
    for k in 1..=n {
        let t = t0 + k as f64 * dt;
        sim.advance_to(t).unwrap();
        for (a, &i) in acc.iter_mut().zip(idx) {
            let x = sim.outputs()[i];
            for (h, z) in a.iter_mut().enumerate() {
                *z += x * Complex64::from_polar(1.0, -TAU * f_mesh * (h + 1) as f64 * t);
            }
        }
    }
    for z in acc.iter_mut().flatten() {
        *z *= 2.0 / n as f64;
    }
    acc
}

fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm()
}

fn phase_err(a: Complex64, b: Complex64) -> f64 {
    (a / b).arg().abs()
}

/// Compare one line; returns (amplitude error, phase error in rad).
fn check(what: &str, h: usize, td: Complex64, fd: Complex64) -> (f64, f64) {
    let amp = (td.norm() / fd.norm() - 1.0).abs();
    let ph = phase_err(td, fd);
    println!("{what} h={h}: transient {td:.6e} frequency domain {fd:.6e} |amp| {amp:.2e} phase {ph:.2e} rad");
    assert!(
        amp < TOL,
        "{what} h={h}: amplitude {} vs {} ({amp:e})",
        td.norm(),
        fd.norm()
    );
    // 0.5 % of the magnitude as a complex difference also bounds the phase to 5 mrad.
    assert!(
        rel(td, fd) < TOL,
        "{what} h={h}: complex line {td} vs {fd} (phase error {ph:e} rad)"
    );
    (amp, ph)
}

const RPM: f64 = 3000.0;
const KG: f64 = 1.2e9;

#[test]
fn fourier_te_harmonics_match_the_direct_harmonic_response() {
    // Three TE harmonics with distinct phases, a mean TE and a static load (neither may leak into
    // the lines), constant stiffness, backlash 0; 3000 rpm: GMF 1150 Hz next to mode 2
    // (1163 Hz), so the first line is resonant and sensitive to the damping.
    let te = [(1.0e-6, 0.3), (0.5e-6, -1.0), (0.3e-6, 2.0)];
    let model = benchmark_with(|v| {
        let m = &mut v["meshes"][0];
        m["excitation"]["force_amp"] = 0.0.into();
        m["transmission_error"]["mean"] = 0.2e-6.into();
        m["transmission_error"]["harmonics"] = te
            .iter()
            .map(|&(amp, phase)| serde_json::json!({ "amp": amp, "phase": phase }))
            .collect();
        v["operating"]["mesh_load"] = 5000.0.into();
    });
    let s = model.structure();
    let ip = s.index_of("hsg_panel").unwrap();
    let f_m = 23.0 * RPM / 60.0;
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.3).unwrap();
    let idx = [
        output_index(&model, "hsg_panel_u"),
        output_index(&model, "gr_mesh_force"),
        output_index(&model, "ac_p"),
    ];
    let td = settled_lines(&mut sim, &idx, f_m, 3, 46, 64);
    let row = &s.meshes[0];
    let mut worst = (0.0f64, 0.0f64);
    for h in 1..=3usize {
        let omega = TAU * f_m * h as f64;
        let load = mesh_order_load(model.spec(), &s, h as u32, omega);
        let q = direct(&s, omega, &load);
        let e = Complex64::from_polar(te[h - 1].0, te[h - 1].1);
        let delta = row.g.map(|g| Complex64::new(g, 0.0)).dot(&q);
        let fm = Complex64::new(row.k_mean, omega * row.c_mesh) * (delta - e);
        // receiver_pressure leaves out the propagation delay r/c (1 m at 343 m/s); the
        // transient's pressure is delayed. Its delay line interpolates the radiator source on a
        // 2.5 us grid, which costs about (w dt)^2 / 8 in amplitude (2.5e-4 at h = 3, 3450 Hz):
        // the pressure lines agree to that, the panel and mesh-force lines to 1e-7.
        let p = receiver_pressure(model.spec(), &s, &q, omega, 0).unwrap()
            * Complex64::from_polar(1.0, -omega * 1.0 / 343.0);
        for (what, t, f) in [
            ("panel u", td[0][h - 1], q[ip]),
            ("mesh force", td[1][h - 1], fm),
            ("pressure", td[2][h - 1], p),
        ] {
            let (a, ph) = check(what, h, t, f);
            worst = (worst.0.max(a), worst.1.max(ph));
        }
        // The comparison resolves the mesh-damping part of the TE load, i w c_m E_h (a phase
        // shift of w c_m / k = 2 %, 4 %, 6 % of a radian): without it the reference differs
        // from the transient by far more than the tolerance.
        let without = direct(
            &s,
            omega,
            &(&row.g.map(|g| Complex64::new(g, 0.0)) * (e * KG)),
        );
        assert!(
            rel(td[0][h - 1], without[ip]) > 2.0 * TOL,
            "h={h}: the test does not resolve i w c_m E_h"
        );
    }
    println!(
        "worst amplitude error {:.2e}, phase error {:.2e} rad",
        worst.0, worst.1
    );
}

fn synthetic_descriptor() -> Descriptor {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    Descriptor::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{e}"))
}

/// The benchmark (backlash 0) driven by the synthetic descriptor's tables at static load `f0`
/// and `rpm`, without its tooth-indexed data (mesh-periodic excitation: lines only at the GMF
/// harmonics).
fn descriptor_case(f0: f64, rpm: f64) -> (Model, Excitation) {
    let model = benchmark_with(|v| {
        v["meshes"][0]["excitation"]["force_amp"] = 0.0.into();
        v["operating"]["mesh_load"] = f0.into();
        v["operating"]["speed_rpm"] = rpm.into();
    });
    let mut ex =
        Excitation::from_descriptor(&model.spec().meshes[0], &synthetic_descriptor()).unwrap();
    ex.tooth = ToothIndexed::default();
    (model, ex)
}

#[test]
fn descriptor_table_harmonics_match_the_parametric_harmonic_balance() {
    // Periodic stiffness and TE from the synthetic LTCA tables at 5 kN (between the 2.5 and
    // 10 kN levels: the load interpolation is exercised), 3000 rpm (GMF next to mode 2). The
    // tables' stiffness changes steeply where pairs enter and leave contact, so the harmonic
    // balance converges slowly in its truncation (`samples_per_mesh / 2 - 1` mesh harmonics):
    // the h = 2 panel line moves by 4e-2, 9e-3, 2.6e-3 from 32 to 64, 128, 256 samples per mesh,
    // and 256 (127 harmonics, a 1020 x 1020 complex system per line) is used here.
    let (rpm, f0) = (3000.0, 5000.0);
    {
        let (model, ex) = descriptor_case(f0, rpm);
        let s = model.structure();
        let ip = s.index_of("hsg_panel").unwrap();
        // The model file gives no mesh damping: the transient takes the descriptor's, the
        // structure beta * k_mean; both are 3436.8 N s/m, and the comparison needs them equal.
        assert!((ex.mesh_damping.unwrap() - s.meshes[0].c_mesh).abs() < 1e-9);
        let f_m = 23.0 * rpm / 60.0;
        let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
        sim.set_mesh_excitation(0, &ex).unwrap();
        sim.advance_to(0.3).unwrap();
        let idx = [
            output_index(&model, "hsg_panel_u"),
            output_index(&model, "gr_mesh_force"),
        ];
        let harmonics = 3;
        let td = settled_lines(&mut sim, &idx, f_m, harmonics, 23, 256);
        let opt = SpectrumOptions {
            rpm,
            load: f0,
            samples_per_mesh: 256,
            force: ForceModel::Parametric,
        };
        let lines: Vec<u64> = (1..=harmonics as i64)
            .map(|h| line_index(23, 67, h, 0, 0))
            .collect();
        let hb = spectrum(&s, 0, &ex, &opt, &lines);
        let mean = spectrum(&s, 0, &ex, &mean_stiffness(opt), &lines);
        let mut parametric_matters = false;
        for h in 1..=harmonics {
            let l = &hb[h - 1];
            assert!((l.freq_hz - h as f64 * f_m).abs() < 1e-9 * f_m);
            check(
                &format!("{rpm} rpm panel u"),
                h,
                td[0][h - 1],
                l.response[ip],
            );
            check(
                &format!("{rpm} rpm mesh force"),
                h,
                td[1][h - 1],
                l.mesh_force,
            );
            // The constant-stiffness model is not what the transient computes: the stiffness
            // variation under the static load must be resolved.
            parametric_matters |= rel(td[0][h - 1], mean[h - 1].response[ip]) > 4.0 * TOL;
        }
        assert!(
            parametric_matters,
            "{rpm} rpm: the mean-stiffness model agrees too; the test does not see k_m(phi)"
        );
    }
}
