//! Timoshenko beam shafts: bending frequencies of a pinned-pinned shaft against the closed-form
//! Euler-Bernoulli (slender) and Timoshenko (thick) values, converging with the element count.
//!
//! Tolerance: the lumped-mass element converges at least as h^2 (halving h divides the error
//! by 4 or more); 0.5 % with 16 elements against the Timoshenko value, 0.3 % with 40 elements
//! for the thick shaft, and the slender shaft's Euler-Bernoulli values within 0.5 % (their
//! difference to Timoshenko, rotary inertia and shear, is 5e-4 n^2 for mode n at L/d = 50).

use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::model::Model;
use serde_json::json;
use std::f64::consts::PI;

const E: f64 = 2.1e11;
const RHO: f64 = 7850.0;
const NU: f64 = 0.3;

/// A solid shaft of `n` elements on pinned supports at both ends (axial support at one).
fn shaft(length: f64, d: f64, n: usize) -> Model {
    let nodes: Vec<_> = (0..=n)
        .map(|k| json!({ "name": format!("sh_n{k}"), "z": length * k as f64 / n as f64 }))
        .collect();
    let elements: Vec<_> = (0..n)
        .map(|k| json!({ "from": format!("sh_n{k}"), "to": format!("sh_n{}", k + 1), "outer_diameter": d }))
        .collect();
    let pin = |name: &str, node: String, kz: f64| json!({ "name": name, "node": node, "stiffness": { "x": 1e13, "y": 1e13, "z": kz } });
    let text = json!({
        "name": "Beam",
        "drivetrain": {
            "shafts": [{
                "name": "sh",
                "material": { "youngs_modulus": E, "density": RHO, "poisson_ratio": NU },
                "nodes": nodes,
                "elements": elements
            }],
            "bearings": [pin("brg_a", "sh_n0".into(), 1e10), pin("brg_b", format!("sh_n{n}"), 0.0)]
        },
        "operating": { "input": "sh", "output": "sh" }
    });
    Model::from_json(&text.to_string(), "beam").unwrap_or_else(|e| panic!("{e}"))
}

/// Bending frequencies (rad/s), one per x/y pair: modes whose motion is mostly lateral.
fn bending(model: &Model, count: usize) -> Vec<f64> {
    let s = model.structure();
    let modes = Modes::compute(&s);
    let mut out: Vec<f64> = Vec::new();
    for i in 0..modes.len() {
        let phi = modes.shapes.column(i);
        let share = |suffixes: &[&str]| -> f64 {
            (0..s.dof())
                .filter(|&j| suffixes.iter().any(|x| s.names[j].ends_with(x)))
                .map(|j| s.m[(j, j)] * phi[j] * phi[j])
                .sum()
        };
        if share(&["_x", "_y", "_rx", "_ry"]) > 0.9 {
            let w = modes.omega[i];
            // Degenerate x/y pairs count once.
            if out.last().is_none_or(|&last| (w - last).abs() > 1e-6 * w) {
                out.push(w);
            }
        }
    }
    out.truncate(count);
    out
}

fn euler_bernoulli(length: f64, d: f64, mode: usize) -> f64 {
    let (a, i) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
    let k = mode as f64 * PI / length;
    k * k * (E * i / (RHO * a)).sqrt()
}

/// Lower root of `rho^2 I/(kappa G) w^4 - (rho A + rho I k^2 (1 + E/(kappa G))) w^2 + E I k^4 = 0`.
fn timoshenko(length: f64, d: f64, mode: usize) -> f64 {
    let (a, i) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
    let g = E / (2.0 * (1.0 + NU));
    let kappa = 6.0 * (1.0 + NU) / (7.0 + 6.0 * NU);
    let k = mode as f64 * PI / length;
    let qa = RHO * RHO * i / (kappa * g);
    let qb = RHO * a + RHO * i * k * k * (1.0 + E / (kappa * g));
    let qc = E * i * k.powi(4);
    ((qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa)).sqrt()
}

fn errors(length: f64, d: f64, n: usize, exact: impl Fn(usize) -> f64) -> Vec<f64> {
    let w = bending(&shaft(length, d, n), 3);
    assert_eq!(w.len(), 3, "three bending pairs");
    (0..3)
        .map(|m| (w[m] - exact(m + 1)) / exact(m + 1))
        .collect()
}

#[test]
fn slender_pinned_shaft_matches_euler_bernoulli() {
    // L/d = 50: the closed forms agree to 0.05 % n^2; the elements converge to the Timoshenko one
    // (shear and rotary inertia are in the elements).
    let (l, d) = (1.0, 0.02);
    let coarse = errors(l, d, 8, |m| timoshenko(l, d, m));
    let fine = errors(l, d, 16, |m| timoshenko(l, d, m));
    let eb = errors(l, d, 40, |m| euler_bernoulli(l, d, m));
    for m in 0..3 {
        assert!(
            eb[m].abs() < 5e-3,
            "mode {}: Euler-Bernoulli {:.2e}",
            m + 1,
            eb[m]
        );
        let rate = coarse[m].abs() / fine[m].abs();
        assert!(
            fine[m].abs() < 5e-3,
            "mode {}: error {:.2e}",
            m + 1,
            fine[m]
        );
        assert!(
            rate > 3.5,
            "mode {}: at least h^2 convergence, ratio {rate}",
            m + 1
        );
    }
}

#[test]
fn thick_pinned_shaft_matches_timoshenko_not_euler_bernoulli() {
    let (l, d) = (0.25, 0.05);
    let fine = errors(l, d, 40, |m| timoshenko(l, d, m));
    for (m, e) in fine.iter().enumerate() {
        assert!(e.abs() < 3e-3, "mode {}: error {e:.2e}", m + 1);
        // Shear and rotary inertia matter here: Euler-Bernoulli is off by more than 3 %.
        let eb = euler_bernoulli(l, d, m + 1);
        let w = timoshenko(l, d, m + 1);
        assert!(
            (eb - w) / w > 0.03,
            "mode {}: shear effect {}",
            m + 1,
            (eb - w) / w
        );
    }
}
