//! Linear analyses against closed-form one- and two-degree-of-freedom solutions and against a
//! second method (modal superposition with all modes).

use gearbox_nvh::analysis::harmonic::{direct, mesh_order_load, modal, CVector};
use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::analysis::stats;
use gearbox_nvh::analysis::sweep::{sweep, OrderEvaluator};
use gearbox_nvh::analysis::variability::{monte_carlo, Variation};
use gearbox_nvh::model::Model;
use num_complex::Complex64;
use serde_json::json;
use std::f64::consts::PI;

/// One mass `m` on a spring `k` to ground, driven by a mesh whose other side is a heavy,
/// stiffly supported body, so the light mass behaves as a 1-DOF oscillator.
fn sdof(m: f64, k: f64, alpha: f64, beta: f64) -> Model {
    let v = json!({
        "name": "sdof",
        "coordinates": [ { "name": "hsg_mass", "kind": "translational", "mass": m } ],
        "springs": [ { "name": "hsg_k", "from": "hsg_mass", "to": "ground", "stiffness": k } ],
        "rayleigh": { "alpha": alpha, "beta": beta },
        "acoustics": { "density": 1.21, "sound_speed": 343.0,
            "radiators": [ { "name": "ac_r", "coordinate": "hsg_mass", "area": 0.1 } ],
            "receivers": [ { "name": "ac_mic", "distance": 2.0 } ] }
    });
    Model::from_json(&v.to_string(), "sdof").unwrap()
}

fn two_dof(m1: f64, m2: f64, k1: f64, k2: f64) -> Model {
    let v = json!({
        "name": "twodof",
        "coordinates": [
            { "name": "gr_a", "kind": "translational", "mass": m1 },
            { "name": "gr_b", "kind": "translational", "mass": m2 } ],
        "springs": [ { "name": "brg_k1", "from": "gr_a", "to": "ground", "stiffness": k1 } ],
        "meshes": [ { "name": "gr", "pinion": { "coordinate": "gr_a", "teeth": 20 },
            "gear": { "coordinate": "gr_b", "teeth": 40 }, "k_mean": k2,
            "excitation": { "force_amp": 10.0 } } ],
        "rayleigh": { "alpha": 10.0, "beta": 1e-6 },
        "acoustics": { "density": 1.21, "sound_speed": 343.0,
            "radiators": [ { "name": "ac_r", "coordinate": "gr_b", "area": 0.05 } ],
            "receivers": [ { "name": "ac_mic", "distance": 1.0 } ] }
    });
    Model::from_json(&v.to_string(), "twodof").unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn sdof_frequency_damping_and_response() {
    let (m, k, alpha, beta) = (3.0, 2.7e6, 12.0, 4e-5);
    let model = sdof(m, k, alpha, beta);
    let s = model.structure();
    let modes = Modes::compute(&s);
    let wn = (k / m).sqrt();
    assert!(rel(modes.frequencies_hz()[0], wn / (2.0 * PI)) < 1e-12);
    let zeta = alpha / (2.0 * wn) + beta * wn / 2.0;
    assert!(rel(modes.damping_ratio[0], zeta) < 1e-12);
    // |u| = F / sqrt((k - m w^2)^2 + (c w)^2), c = alpha m + beta k
    let (w, f) = (0.9 * wn, 5.0);
    let c = alpha * m + beta * k;
    let q = direct(&s, w, &CVector::from_element(1, Complex64::new(f, 0.0)));
    let expect = f / ((k - m * w * w).powi(2) + (c * w).powi(2)).sqrt();
    assert!(rel(q[0].norm(), expect) < 1e-12);
    // Mass-normalised shape: phi^2 m = 1.
    assert!(rel(modes.shapes[(0, 0)].powi(2) * m, 1.0) < 1e-12);
}

#[test]
fn two_dof_frequencies_match_the_characteristic_polynomial() {
    let (m1, m2, k1, k2) = (2.0, 5.0, 4e7, 9e7);
    let s = two_dof(m1, m2, k1, k2).structure();
    let modes = Modes::compute(&s);
    // det(K - l M) = 0 with K = [[k1+k2, -k2], [-k2, k2]]
    let a = m1 * m2;
    let b = -((k1 + k2) * m2 + k2 * m1);
    let c = k1 * k2;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let l = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
    for (i, (w, li)) in modes.omega.iter().zip(l).enumerate() {
        assert!(rel(w.powi(2), li) < 1e-12, "mode {i}");
    }
    // Orthogonality: Phi^T M Phi = I and Phi^T K Phi = diag(w^2).
    let phi = &modes.shapes;
    let mm = phi.transpose() * &s.m * phi;
    let kk = phi.transpose() * s.k_total() * phi;
    for i in 0..2 {
        for j in 0..2 {
            let want_m = if i == j { 1.0 } else { 0.0 };
            assert!((mm[(i, j)] - want_m).abs() < 1e-12);
            let want_k = if i == j { l[i] } else { 0.0 };
            assert!((kk[(i, j)] - want_k).abs() < 1e-9 * l[1]);
        }
    }
}

#[test]
fn modal_superposition_with_all_modes_equals_the_direct_solution() {
    // Rayleigh damping is classical, so the full modal basis is exact.
    let model = Model::benchmark();
    let s = model.structure();
    let modes = Modes::compute(&s);
    for f in [300.0, 1150.0, 2300.0, 7000.0] {
        let w = 2.0 * PI * f;
        let load = mesh_order_load(model.spec(), &s, 1, w);
        let d = direct(&s, w, &load);
        let m = modal(&modes, w, &load, 4);
        for i in 0..4 {
            assert!(
                (d[i] - m[i]).norm() <= 1e-9 * d[i].norm(),
                "{f} Hz, dof {i}"
            );
        }
    }
}

#[test]
fn receiver_level_matches_the_compact_radiator_formula() {
    let model = two_dof(2.0, 5.0, 4e7, 9e7);
    let ev = OrderEvaluator::new(&model, 1);
    let p = ev.at(1500.0);
    let w = 2.0 * PI * 20.0 * 1500.0 / 60.0;
    assert!(rel(p.frequency_hz, 500.0) < 1e-12);
    // p_rms = rho c k S |v| / (2 pi r sqrt 2), k = w / c
    let p_rms = 1.21 * w * 0.05 * p.v / (2.0 * PI * 1.0 * 2f64.sqrt());
    assert!((p.spl_db - 20.0 * (p_rms / 20e-6).log10()).abs() < 1e-9);
    assert!(rel(p.v, w * p.u) < 1e-12 && rel(p.a, w * w * p.u) < 1e-12);
}

#[test]
fn refined_sweep_peak_matches_the_analytic_acceleration_resonance() {
    // Second method: a dense scan of the exact response at 1e-3 rpm around each crossing.
    let model = two_dof(2.0, 5.0, 4e7, 9e7);
    let sw = sweep(&model, 1, 100.0, 20000.0, 200);
    let ev = OrderEvaluator::new(&model, 1);
    let crossings = ev.mode_crossings();
    assert_eq!(sw.peaks.len(), 2);
    for (peak, crossing) in sw.peaks.iter().zip(&crossings) {
        // Scan +-2 % of the crossing at 1e-3 rpm resolution.
        let mut best = (0.0, f64::NEG_INFINITY);
        let mut r = crossing * 0.98;
        while r < crossing * 1.02 {
            let l = ev.at(r).spl_db;
            if l > best.1 {
                best = (r, l);
            }
            r += 1e-3;
        }
        assert!(
            (peak.rpm - best.0).abs() < 2e-3,
            "refined {} vs scan {}",
            peak.rpm,
            best.0
        );
        assert!(peak.spl_db >= best.1 - 1e-9);
    }
}

#[test]
fn percentile_is_hyndman_fan_type_7() {
    let x = [4.0, 1.0, 3.0, 2.0];
    // NumPy: np.percentile([1,2,3,4], [0, 25, 50, 97.5, 100]) = 1, 1.75, 2.5, 3.925, 4
    assert_eq!(stats::percentile(&x, 0.0), 1.0);
    assert!((stats::percentile(&x, 25.0) - 1.75).abs() < 1e-15);
    assert!((stats::percentile(&x, 50.0) - 2.5).abs() < 1e-15);
    assert!((stats::percentile(&x, 97.5) - 3.925).abs() < 1e-12);
    assert_eq!(stats::percentile(&x, 100.0), 4.0);
}

#[test]
fn spearman_with_ties_matches_the_textbook_value() {
    // Ranks [1, 2.5, 2.5, 4, 5] and [2, 1, 4, 3, 5]: deviations from 3 give
    // sxy = 6.5, sxx = 9.5, syy = 10, so rho = 6.5 / sqrt(95).
    let r = stats::spearman(&[1.0, 2.0, 2.0, 3.0, 4.0], &[2.0, 1.0, 4.0, 3.0, 5.0]);
    assert!((r - 6.5 / 95f64.sqrt()).abs() < 1e-12, "{r}");
    assert_eq!(
        stats::ranks(&[10.0, 20.0, 20.0, 5.0]),
        vec![2.0, 3.5, 3.5, 1.0]
    );
    assert!((stats::std_dev(&[1.0, 2.0, 3.0, 4.0]) - 1.290_994_448_735_805_6).abs() < 1e-15);
}

#[test]
fn monte_carlo_is_repeatable_and_every_sample_is_physical() {
    let model = Model::benchmark();
    let vars = vec![Variation {
        name: "k34".into(),
        parameters: vec!["hsg_k34".into()],
        sd: 0.8,
    }];
    let a = monte_carlo(&model, &vars, 400, 7, 3000.0, 1, |_| {}).unwrap();
    let b = monte_carlo(&model, &vars, 400, 7, 3000.0, 1, |_| {}).unwrap();
    let c = monte_carlo(&model, &vars, 400, 8, 3000.0, 1, |_| {}).unwrap();
    assert_eq!(a.levels, b.levels);
    assert_ne!(a.levels, c.levels);
    // With sd = 80 % a plain normal would give ~10 % non-positive factors; all are resampled.
    assert!(a.factors.iter().all(|r| r[0] > 0.0));
    assert!(a.levels.iter().all(|l| l.is_finite()));
    let mean = stats::mean(&a.factors.iter().map(|r| r[0]).collect::<Vec<_>>());
    assert!(mean > 1.0, "truncation at zero shifts the mean up: {mean}");
}

#[test]
fn monte_carlo_refuses_unknown_parameters() {
    let vars = vec![Variation {
        name: "x".into(),
        parameters: vec!["hsg_k99".into()],
        sd: 0.1,
    }];
    let err = monte_carlo(&Model::benchmark(), &vars, 10, 1, 3000.0, 1, |_| {}).unwrap_err();
    assert!(
        err.to_string().contains("variations[0].parameters[0]")
            && err.to_string().contains("hsg_k99"),
        "{err}"
    );
}
