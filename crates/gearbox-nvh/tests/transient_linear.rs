//! Linear limit of the transient model (docs/model.md section 2) against the frequency-domain
//! solution (independent: a direct complex solve of the dynamic stiffness).

mod common;

use common::*;
use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::f64::consts::PI;

const RPM: f64 = 3000.0;

fn frequency_domain_panel(model: &Model) -> f64 {
    let s = model.structure();
    let omega = 2.0 * PI * 23.0 * RPM / 60.0;
    let f = mesh_order_load(model.spec(), &s, 1, omega);
    let q = direct(&s, omega, &f);
    q[s.index_of("hsg_panel").unwrap()].norm()
}

fn transient_panel(model: &Model) -> f64 {
    let mut sim = Simulator::new(model, &SolverOptions::default()).unwrap();
    // Start transients (slowest: 415 Hz mode, zeta 0.02) decay below 1e-6 by 0.25 s.
    sim.advance_to(0.25).unwrap();
    let omega = 2.0 * PI * 23.0 * RPM / 60.0;
    harmonic_amplitude(&mut sim, output_index(model, "hsg_panel_u"), omega, 20, 32).unwrap()
}

/// The frequency-domain and transient panel amplitudes of `model` agree to 5e-4; returns both.
fn panel_amplitudes_agree(model: &Model) -> (f64, f64) {
    let fd = frequency_domain_panel(model);
    let td = transient_panel(model);
    println!("fd {fd:e} td {td:e} rel {:e}", (td - fd) / fd);
    assert!(
        ((td - fd) / fd).abs() < 5e-4,
        "transient {td:e} vs frequency domain {fd:e}"
    );
    (fd, td)
}

#[test]
fn force_excitation_matches_frequency_domain_and_benchmark() {
    let model = Model::benchmark();
    let (_, td) = panel_amplitudes_agree(&model);
    assert!(
        ((td - 1.3914e-7) / 1.3914e-7).abs() < 5e-4,
        "transient {td:e} vs 1.3914e-7"
    );
}

#[test]
fn te_excitation_includes_mesh_damping_term() {
    let kg = 1.2e9;
    let model = benchmark_with(|v| {
        let m = &mut v["meshes"][0];
        m["excitation"]["force_amp"] = 0.0.into();
        m["transmission_error"]["harmonics"][0]["amp"] = (100.0 / kg).into();
    });
    let (fd, td) = panel_amplitudes_agree(&model);
    // The c_m e' term changes the amplitude by about 0.02 % relative to the force case:
    // a check that the comparison resolves it.
    let without_damping_term = frequency_domain_panel(&Model::benchmark());
    let shift = (fd - without_damping_term) / without_damping_term;
    assert!(shift.abs() > 5e-5 && shift.abs() < 1e-3, "shift {shift:e}");
    assert!(
        ((td - fd) / fd).abs() < shift.abs() / 2.0,
        "resolves the c_m e' term"
    );
}

/// Complex amplitude `a - i b` of the component at `omega` of output `idx` over `periods`.
fn phasor(sim: &mut Simulator, idx: usize, omega: f64, periods: usize) -> num_complex::Complex64 {
    let t0 = sim.time();
    let per = 64;
    let n = periods * per;
    let mut z = num_complex::Complex64::new(0.0, 0.0);
    for k in 1..=n {
        let t = t0 + k as f64 * 2.0 * PI / omega / per as f64;
        sim.advance_to(t).unwrap();
        z += sim.outputs()[idx] * num_complex::Complex64::from_polar(1.0, -omega * t);
    }
    z * (2.0 / n as f64)
}

#[test]
fn receiver_pressure_is_delayed_and_levels_match_the_frequency_domain() {
    use gearbox_nvh::analysis::acoustics::{receiver_pressure, spl_of_peak};
    let model = Model::benchmark();
    let s = model.structure();
    let omega = 2.0 * PI * 23.0 * RPM / 60.0;
    let q = direct(&s, omega, &mesh_order_load(model.spec(), &s, 1, omega));
    let p_fd = receiver_pressure(model.spec(), &s, &q, omega, 0).unwrap();
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(1.0).unwrap();
    let fast = sim.outputs()[output_index(&model, "ac_spl_fast")];
    let steady = sim.outputs()[output_index(&model, "ac_spl_steady")];
    assert!(
        (steady - spl_of_peak(p_fd.norm())).abs() < 2e-3,
        "steady {steady} dB vs {}",
        spl_of_peak(p_fd.norm())
    );
    assert!(
        (fast - spl_of_peak(p_fd.norm())).abs() < 1e-2,
        "fast {fast} dB"
    );
    assert!((spl_of_peak(p_fd.norm()) - 71.947).abs() < 5e-4);
    // Pressure = rho*S/(2 pi r) * a_panel(t - r/c): magnitude and the phase lag w r/c.
    let pa = phasor(&mut sim, output_index(&model, "ac_p"), omega, 20);
    let mut sim2 = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim2.advance_to(1.0).unwrap();
    let aa = phasor(&mut sim2, output_index(&model, "hsg_panel_a"), omega, 20);
    let ratio = pa / aa;
    let expected = 1.21 * 0.08 / (2.0 * PI * 1.0);
    assert!(
        (ratio.norm() / expected - 1.0).abs() < 5e-4,
        "|p/a| = {}",
        ratio.norm()
    );
    let lag = -ratio.arg();
    let delay = omega * 1.0 / 343.0;
    let wrapped = (lag - delay).rem_euclid(2.0 * PI);
    let err = wrapped.min(2.0 * PI - wrapped);
    assert!(err < 1e-3, "phase lag {lag} vs w r/c = {delay} (mod 2 pi)");
    assert!(((pa.norm() - p_fd.norm()) / p_fd.norm()).abs() < 5e-4);
}

/// The receiver pressure is the panel acceleration delayed by r/c and scaled by rho*S/(2 pi r)
/// (docs/model.md section 2.9): the ratio of the two outputs' phasors over whole periods, both
/// from the same run, is that closed form to 1e-6 dB (1.15e-7 relative) from the mesh
/// frequency of 2000 rpm up to 10 kHz, whatever the step sizes and fractional delay.
#[test]
fn receiver_pressure_is_the_delayed_panel_acceleration_to_a_micro_decibel() {
    let expected = 1.21 * 0.08 / (2.0 * PI * 1.0);
    for f in [767.0, 2300.0, 3500.0, 5000.0, 7000.0, 10_000.0] {
        let model = benchmark_with(|v| v["operating"]["speed_rpm"] = (f / 23.0 * 60.0).into());
        let (ip, ia) = (
            output_index(&model, "ac_p"),
            output_index(&model, "hsg_panel_a"),
        );
        let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
        let omega = 2.0 * PI * f;
        sim.advance_to(0.6).unwrap();
        let t0 = sim.time();
        let (per, periods) = (37, 200);
        let n = per * periods;
        let (mut zp, mut za) = (num_complex::Complex64::ZERO, num_complex::Complex64::ZERO);
        for k in 1..=n {
            let t = t0 + k as f64 * 2.0 * PI / omega / per as f64;
            sim.advance_to(t).unwrap();
            let e = num_complex::Complex64::from_polar(1.0, -omega * t);
            zp += sim.outputs()[ip] * e;
            za += sim.outputs()[ia] * e;
        }
        let ratio = (zp / za).norm() / expected;
        let db = 20.0 * ratio.log10();
        // The phase lags by w r/c (r = 1 m, c = 343 m/s).
        let lag = (-(zp / za).arg() - omega / 343.0).rem_euclid(2.0 * PI);
        let phase_err = lag.min(2.0 * PI - lag);
        println!(
            "{f} Hz: |p/a| / (rho S / 2 pi r) - 1 = {:e} ({db:e} dB), phase {phase_err:e} rad",
            ratio - 1.0
        );
        assert!(db.abs() < 1e-6, "{f} Hz: {db:e} dB");
        assert!(phase_err < 1e-6, "{f} Hz: phase off by {phase_err:e} rad");
    }
}
