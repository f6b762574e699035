//! Equivalent radiated power (docs/superelement.md, "Radiation"): the benchmark panel as a set
//! of patches against the analytic radiation of a baffled circular piston of the same area
//! (Rayleigh's result `W = 1/2 rho c S v^2 (1 - J1(2ka)/(ka))`), at high ka where the ERP is the
//! radiated power and at low ka where the piston is the compact radiator of the receiver model;
//! and the transient's running ERP against the frequency domain.

mod common;

use common::*;
use gearbox_nvh::analysis::acoustics::{equivalent_radiated_power, receiver_pressure};
use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use serde_json::json;
use std::f64::consts::PI;

const RHO: f64 = 1.21;
const C: f64 = 343.0;
const AREA: f64 = 0.08;

/// The benchmark with its panel also given as four ERP patches of a quarter of its area.
fn with_patches() -> Model {
    benchmark_with(|v| {
        let patch = |k: usize| {
            json!({"name": format!("ac_patch{k}"), "area": AREA / 4.0,
                   "normal": [{"coordinate": "hsg_panel", "factor": 1.0}]})
        };
        v["acoustics"]["patches"] = json!((0..4).map(patch).collect::<Vec<_>>());
    })
}

/// Bessel J1 by its integral `1/pi int_0^pi cos(t - x sin t) dt` (the trapezoid rule on a
/// periodic integrand converges geometrically: 4000 points are exact to rounding here).
fn bessel_j1(x: f64) -> f64 {
    let n = 4000;
    let h = PI / n as f64;
    let f = |t: f64| (t - x * t.sin()).cos();
    let inner: f64 = (1..n).map(|k| f(k as f64 * h)).sum();
    (inner + 0.5 * (f(0.0) + f(PI))) * h / PI
}

/// At `f_hz` under the mesh force: the ERP (W), the panel's velocity amplitude (m/s) and the
/// receiver pressure.
fn response(model: &Model, f_hz: f64) -> (f64, f64, num_complex::Complex64) {
    let s = model.structure();
    let omega = 2.0 * PI * f_hz;
    let q = direct(&s, omega, &mesh_order_load(model.spec(), &s, 1, omega));
    let erp = equivalent_radiated_power(model.spec(), &s, &q, omega).unwrap();
    let p = receiver_pressure(model.spec(), &s, &q, omega, 0).unwrap();
    let v = omega * q[s.index_of("hsg_panel").unwrap()].norm();
    (erp, v, p)
}

#[test]
fn bessel_j1_matches_tabulated_values() {
    // Abramowitz & Stegun table 9.1 and its zeros.
    assert!((bessel_j1(1.0) - 0.440_050_585_744_933_5).abs() < 1e-14);
    assert!((bessel_j1(10.0) - 0.043_472_746_168_861_44).abs() < 1e-14);
    assert!(bessel_j1(3.831_705_970_207_512).abs() < 1e-14);
}

#[test]
fn erp_is_the_baffled_pistons_power_where_the_panel_is_large_against_the_wavelength() {
    let model = with_patches();
    let a = (AREA / PI).sqrt();
    for ka in [10.0, 20.0, 40.0] {
        let f = ka * C / (2.0 * PI * a);
        let (erp, v, _) = response(&model, f);
        let piston = 0.5 * RHO * C * AREA * v * v * (1.0 - bessel_j1(2.0 * ka) / ka);
        let gap = (piston / erp - 1.0).abs();
        println!("ka {ka}: ERP {erp:e} W, piston {piston:e} W, {gap:e}");
        // The ERP counts the panel as a plane-wave radiator: the piston's power differs by
        // its radiation efficiency's ripple J1(2ka)/ka only (below 1 % from ka = 10).
        assert!(gap <= (bessel_j1(2.0 * ka) / ka).abs() * (1.0 + 1e-9) + 1e-12);
        assert!(gap < 0.01);
    }
}

#[test]
fn at_low_ka_the_pistons_power_is_the_compact_radiators() {
    // A compact piston radiates rho c k^2 S^2 v^2 / (4 pi): the hemispherical power of the
    // receiver model's pressure. The ERP times the piston's efficiency gives the same.
    let model = with_patches();
    let a = (AREA / PI).sqrt();
    for f in [10.0, 20.0, 40.0] {
        let ka = 2.0 * PI * f / C * a;
        let (erp, _, p) = response(&model, f);
        let r = 1.0;
        let hemisphere = p.norm_sqr() / (2.0 * RHO * C) * 2.0 * PI * r * r;
        let piston = erp * (1.0 - bessel_j1(2.0 * ka) / ka);
        let gap = (piston / hemisphere - 1.0).abs();
        println!("{f} Hz, ka {ka:.3}: piston {piston:e} W, compact {hemisphere:e} W, {gap:e}");
        // The efficiency's series: 1 - J1(2ka)/ka = (ka)^2/2 (1 - (ka)^2/6 + ...).
        assert!(gap <= 0.2 * ka * ka, "{f} Hz");
        // ... and the gap is that series' next term (measured 0.167 (ka)^2).
        assert!((gap / (ka * ka) - 1.0 / 6.0).abs() < 0.01, "{f} Hz");
    }
}

#[test]
fn the_transients_running_erp_averages_to_the_frequency_domain_erp() {
    let model = with_patches();
    let f = 23.0 * 3000.0 / 60.0;
    let (erp, _, _) = response(&model, f);
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.25).unwrap();
    let idx = output_index(&model, "ac_erp");
    // 20 whole mesh periods, 32 samples each: the mean of a squared sine over whole periods.
    let (periods, per) = (20, 32);
    let t0 = sim.time();
    let mut sum = 0.0;
    for k in 1..=periods * per {
        sim.advance_to(t0 + k as f64 / (f * per as f64)).unwrap();
        sum += sim.outputs()[idx];
    }
    let mean = sum / (periods * per) as f64;
    println!("running ERP mean {mean:e} W, frequency domain {erp:e} W");
    // Measured 1.4e-10.
    assert!((mean / erp - 1.0).abs() < 1e-8);
    // The running levels: the mean over whole mesh periods, and the fast weighting, whose
    // time constant (0.125 s) is short of the 0.27 s simulated: 1 - e^(-0.27/0.125) of it.
    let steady = sim.outputs()[output_index(&model, "ac_erp_steady")];
    let fast = sim.outputs()[output_index(&model, "ac_erp_fast")];
    let level = 10.0 * (erp / 1e-12).log10();
    println!("ERP level {level:.4} dB: steady {steady:.4} dB, fast {fast:.4} dB");
    assert!((steady - level).abs() < 1e-3, "{steady} vs {level}");
    assert!(fast < level && fast > level - 1.0);
}

#[test]
fn bad_patches_are_refused_with_their_field() {
    let refused = |normal: serde_json::Value, area: f64| {
        let mut v: serde_json::Value =
            serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON).unwrap();
        v["acoustics"]["patches"] = json!([{"name": "ac_p1", "area": area, "normal": normal}]);
        Model::from_json(&v.to_string(), "bad")
            .unwrap_err()
            .to_string()
    };
    let e = refused(json!([{"coordinate": "hsg_nowhere", "factor": 1.0}]), 0.1);
    assert!(
        e.contains("acoustics.patches[0].normal[0].coordinate")
            && e.contains("unknown coordinate `hsg_nowhere`"),
        "{e}"
    );
    let e = refused(json!([]), 0.1);
    assert!(
        e.contains("acoustics.patches[0].normal") && e.contains("at least one term"),
        "{e}"
    );
    let e = refused(json!([{"coordinate": "hsg_panel", "factor": 1.0}]), -0.1);
    assert!(e.contains("acoustics.patches[0].area"), "{e}");
}
