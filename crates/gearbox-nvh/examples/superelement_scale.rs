//! Cost of linear analyses against the size of a reduced housing: the benchmark with its housing
//! as a Craig-Bampton superelement of n DOFs (a wall of n - 2 masses between seat and panel,
//! reduced to seat, panel and every fixed-interface mode), for n = 4 ... 3000. Per size: loading
//! the model (checks included), a 500-point order sweep by direct solves (the dense complex
//! factorisation per speed that every sweep used so far; timed on a few speeds and scaled when
//! n is large) and by modal superposition (one eigen-solution, static correction, cut-off three
//! times the highest excitation frequency), with the modal sweep's enrichment change and its
//! error against the direct solve, and the growth exponents of both.
//!
//! `cargo run --release -p gearbox-nvh --example superelement_scale [MAX_N [MIN_N]]`
//! (bench/SUPERELEMENT.md)

use gearbox_nvh::analysis::sweep::{sweep_with, OrderEvaluator};
use gearbox_nvh::model::Model;
use nalgebra::DMatrix;
use std::path::Path;
use std::time::Instant;
use test_support::housing::{benchmark_with_housing, craig_bampton, write_housing};

const POINTS: usize = 500;
const FROM: f64 = 1000.0;
const TO: f64 = 6000.0;

/// The wall: n inner masses of 25 kg / n (the benchmark's wall mass spread), springs keeping
/// k34 = 4e8 N/m in series; seat 12 kg, panel 25 kg at the ends.
fn wall(inner: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = inner + 2;
    let mut m = DMatrix::zeros(n, n);
    m[(0, 0)] = 12.0;
    m[(n - 1, n - 1)] = 25.0;
    for i in 1..=inner {
        m[(i, i)] = 25.0 / inner as f64;
    }
    let k_link = 4e8 * (inner + 1) as f64;
    let mut k = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        k[(i, i)] += k_link;
        k[(i + 1, i + 1)] += k_link;
        k[(i, i + 1)] -= k_link;
        k[(i + 1, i)] -= k_link;
    }
    (m, k)
}

/// Write the reduced wall and a model text over it; returns the text (the FE side's work).
fn write_superelement(dofs: usize, dir: &Path) -> String {
    let (m, k) = wall(dofs - 2);
    let r = craig_bampton(&k, &m, &[0, dofs - 1], dofs - 2);
    let (mr, kr) = (r.m, r.k);
    write_housing(dir, &mr, &kr);
    let v = benchmark_with_housing();
    v.to_string()
}

fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let (lx, ly): (Vec<f64>, Vec<f64>) = xs.iter().zip(ys).map(|(x, y)| (x.ln(), y.ln())).unzip();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn main() {
    let max_n: usize = std::env::args().nth(1).map_or(1000, |a| a.parse().unwrap());
    let min_n: usize = std::env::args().nth(2).map_or(0, |a| a.parse().unwrap());
    let sizes: Vec<usize> = [4, 16, 64, 128, 256, 512, 1000, 2000, 3000]
        .into_iter()
        .filter(|&n| (min_n..=max_n).contains(&n))
        .collect();
    let dir = std::env::temp_dir().join("gearbox_nvh_superelement_scale");
    let top = 23.0 * TO / 60.0;
    let rpms: Vec<f64> = (0..POINTS)
        .map(|i| FROM + (TO - FROM) * i as f64 / (POINTS - 1) as f64)
        .collect();
    println!("| DOFs | model DOFs | load s | direct sweep s | modal sweep s (set-up) | modes kept | enrichment change | error vs direct | direct / modal |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let (mut ns, mut t_direct, mut t_modal) = (Vec::new(), Vec::new(), Vec::new());
    for &n in &sizes {
        let here = dir.join(n.to_string());
        let text = write_superelement(n, &here);
        let t = Instant::now();
        let model = Model::from_json_in(&text, "scale", Some(&here)).unwrap();
        let load = t.elapsed().as_secs_f64();
        if std::env::var("SCALE_LOAD_ONLY").is_ok() {
            println!("{n}: load {load:.3} s");
            continue;
        }
        if std::env::var("SCALE_MODAL_ONLY").is_ok() {
            let t = Instant::now();
            let ev = OrderEvaluator::modal(&model, 1, 3.0 * top);
            let setup = t.elapsed().as_secs_f64();
            let sw = sweep_with(&ev, FROM, TO, POINTS);
            println!(
                "{n}: modal set-up {setup:.3} s, sweep {:.3} s ({} points)",
                t.elapsed().as_secs_f64(),
                sw.points.len()
            );
            continue;
        }
        // Direct: every speed of the sweep when cheap, else a sample of speeds scaled to 500.
        let sample: Vec<f64> = match n {
            0..=256 => rpms.clone(),
            257..=1000 => rpms.iter().step_by(POINTS / 10).copied().collect(),
            _ => rpms.iter().step_by(POINTS / 3).copied().collect(),
        };
        let exact = OrderEvaluator::new(&model, 1);
        let t = Instant::now();
        let direct: Vec<_> = sample.iter().map(|&r| exact.at(r)).collect();
        let direct_s = t.elapsed().as_secs_f64() * POINTS as f64 / sample.len() as f64;
        let t = Instant::now();
        let ev = OrderEvaluator::modal(&model, 1, 3.0 * top);
        let setup = t.elapsed().as_secs_f64();
        let sw = sweep_with(&ev, FROM, TO, POINTS);
        let modal_s = t.elapsed().as_secs_f64();
        let (kept, _) = ev.modal_solver().unwrap().kept();
        let all = model.structure().dof();
        let (_, change) = ev.enrichment_change(&sample, 6.0 * top);
        let err = sample
            .iter()
            .zip(&direct)
            .map(|(&r, d)| (ev.at(r).u / d.u - 1.0).abs())
            .fold(0.0, f64::max);
        assert_eq!(sw.points.len(), POINTS);
        println!(
            "| {n} | {all} | {load:.3} | {direct_s:.3}{} | {modal_s:.3} ({setup:.3}) | {kept} of {all} | {change:.1e} | {err:.1e} | {:.1} |",
            if sample.len() < POINTS {
                format!(" (scaled from {} speeds)", sample.len())
            } else {
                String::new()
            },
            direct_s / modal_s
        );
        ns.push(all as f64);
        t_direct.push(direct_s);
        t_modal.push(modal_s);
    }
    let big = |v: &[f64]| {
        v.iter()
            .zip(&ns)
            .filter(|(_, &n)| n >= 100.0)
            .map(|(t, _)| *t)
            .collect::<Vec<_>>()
    };
    let nb: Vec<f64> = ns.iter().copied().filter(|&n| n >= 100.0).collect();
    if nb.len() >= 2 {
        println!(
            "\ngrowth exponent from {} to {} DOFs: direct sweep {:.2}, modal sweep {:.2}",
            nb[0],
            nb[nb.len() - 1],
            slope(&nb, &big(&t_direct)),
            slope(&nb, &big(&t_modal))
        );
    }
}
