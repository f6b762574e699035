//! Order sweeps by modal superposition (with the static correction of the modes left out)
//! against the direct solve of the dynamic stiffness at every speed, and the truncation check
//! that enriches the basis: on the benchmark (every mode: exact) and on the benchmark with a
//! housing chain of 200 masses (a large model: a few modes below the cut-off do).

mod common;

use common::*;
use gearbox_nvh::analysis::sweep::{sweep, sweep_with, OrderEvaluator};
use gearbox_nvh::model::Model;
use serde_json::json;

/// The benchmark with `n` inner masses of a housing wall between seat and panel.
fn chain_model(n: usize) -> Model {
    benchmark_with(|v| {
        let mut coords = v["coordinates"].as_array().unwrap().clone();
        let mut springs: Vec<serde_json::Value> = v["springs"].as_array().unwrap()[..2].to_vec();
        springs.push(
            json!({"name": "hsg_k4", "from": "hsg_panel", "to": "ground", "stiffness": 1.5e8}),
        );
        let name = |i: usize| match i {
            0 => "hsg_seat".to_string(),
            i if i == n + 1 => "hsg_panel".to_string(),
            i => format!("hsg_c{i}"),
        };
        for i in 1..=n {
            coords.push(json!({"name": name(i), "kind": "translational", "mass": 0.05}));
        }
        // The wall keeps the benchmark's k34 in series: each of n + 1 springs (n + 1) k34.
        for i in 0..=n {
            springs.push(
                json!({"name": format!("hsg_w{i}"), "from": name(i), "to": name(i + 1),
                                "stiffness": 4.0e8 * (n + 1) as f64}),
            );
        }
        v["coordinates"] = json!(coords);
        v["springs"] = json!(springs);
    })
}

#[test]
fn with_every_mode_the_modal_sweep_is_the_direct_sweep() {
    let model = Model::benchmark();
    let direct = sweep(&model, 1, 1000.0, 6000.0, 101);
    let ev = OrderEvaluator::modal(&model, 1, 1e9);
    assert_eq!(ev.modal_solver().unwrap().kept(), (4, 4));
    let modal = sweep_with(&ev, 1000.0, 6000.0, 101);
    for (a, b) in direct.points.iter().zip(&modal.points) {
        assert!(
            (a.spl_db - b.spl_db).abs() < 1e-9,
            "{} rpm: {} vs {} dB",
            a.rpm,
            a.spl_db,
            b.spl_db
        );
        assert!((a.u / b.u - 1.0).abs() < 1e-9);
    }
}

#[test]
fn a_truncated_basis_is_within_its_enrichment_change_of_the_direct_solve() {
    let model = chain_model(200);
    let (from, to) = (1000.0, 6000.0);
    let top = 23.0 * to / 60.0;
    // A cut-off of twice the highest excitation frequency (the rule of thumb) leaves 2.5 % here
    // and its check says so (below); three times meets the 1 % acceptance.
    let loose = OrderEvaluator::modal(&model, 1, 2.0 * top);
    let ev = OrderEvaluator::modal(&model, 1, 3.0 * top);
    let (kept, computed) = ev.modal_solver().unwrap().kept();
    let all = model.structure().dof();
    println!(
        "{kept} of {all} modes below {} Hz ({computed} computed)",
        3.0 * top
    );
    assert!(kept < all / 10, "the cut-off keeps {kept} of {all} modes");
    let rpms: Vec<f64> = (0..41)
        .map(|i| from + (to - from) * i as f64 / 40.0)
        .collect();
    let (_, rel_loose) = loose.enrichment_change(&rpms, 6.0 * top);
    println!("cut-off at 2x: enrichment change {rel_loose:e}");
    assert!(rel_loose > 0.01, "the check flags the loose basis");
    let (db, rel) = ev.enrichment_change(&rpms, 6.0 * top);
    let exact = OrderEvaluator::new(&model, 1);
    let (mut err_db, mut err_rel) = (0.0f64, 0.0f64);
    for &r in &rpms {
        let (a, b) = (ev.at(r), exact.at(r));
        err_db = err_db.max((a.spl_db - b.spl_db).abs());
        err_rel = err_rel.max((a.u / b.u - 1.0).abs());
    }
    println!(
        "enrichment change {db:e} dB, {rel:e}; error against direct {err_db:e} dB, {err_rel:e}"
    );
    // The seed's acceptance: at most 1 % change after enrichment, and the check tells the truth.
    assert!(rel <= 0.01 && err_rel <= 0.01);
    assert!(err_rel <= 1.5 * rel + 1e-12 && err_db <= 1.5 * db + 1e-12);
    // Without the static correction of the modes left out the same basis is far off: the
    // correction is what makes a few modes enough.
    let s = model.structure();
    let modes = ev.modal_solver().unwrap().modes();
    let panel = s.index_of("hsg_panel").unwrap();
    let mut err_bare = 0.0f64;
    for &r in &rpms {
        let omega = 2.0 * std::f64::consts::PI * 23.0 * r / 60.0;
        let load = gearbox_nvh::analysis::harmonic::mesh_order_load(model.spec(), &s, 1, omega);
        let u = gearbox_nvh::analysis::harmonic::modal(modes, omega, &load, kept)[panel].norm();
        err_bare = err_bare.max((u / exact.at(r).u - 1.0).abs());
    }
    println!("without the correction: {err_bare:e}");
    assert!(err_bare > 10.0 * err_rel);
}

#[test]
fn subspace_iteration_finds_every_low_mode_repeated_ones_included() {
    use gearbox_nvh::linalg::{generalized_symmetric_eigen, lowest_generalized_eigen};
    use nalgebra::DMatrix;
    // Two identical, uncoupled grounded chains of 150 masses: every eigenvalue twice.
    let (chains, len) = (2, 150);
    let n = chains * len;
    let mut k = DMatrix::zeros(n, n);
    let mut m = DMatrix::zeros(n, n);
    for c in 0..chains {
        for i in 0..len {
            let a = c * len + i;
            m[(a, a)] = 1.0 + 0.01 * i as f64;
            k[(a, a)] += 2e6;
            if i + 1 < len {
                k[(a, a + 1)] -= 1e6;
                k[(a + 1, a)] -= 1e6;
            } else {
                k[(a, a)] -= 1e6;
            }
        }
    }
    let (all, _) = generalized_symmetric_eigen(&k, &m).unwrap();
    let lambda_max = all[24] * (1.0 + 1e-9);
    let (low, shapes) = lowest_generalized_eigen(&k, &m, lambda_max).unwrap();
    assert_eq!(low.len(), all.iter().filter(|&&l| l <= lambda_max).count());
    assert!(
        low.len() >= 24 && low.len() % 2 == 0,
        "{} modes, in pairs",
        low.len()
    );
    for (j, (a, b)) in low.iter().zip(&all).enumerate() {
        assert!((a / b - 1.0).abs() < 1e-10, "mode {j}: {a} against {b}");
        let phi = shapes.column(j);
        let r = &k * phi - &m * phi * *a;
        assert!(
            r.norm() <= 1e-6 * (&k * phi).norm(),
            "mode {j}: residual {}",
            r.norm()
        );
        assert!(((phi.transpose() * &m * phi)[(0, 0)] - 1.0).abs() < 1e-9);
    }
}
