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
use std::time::Instant;
use test_support::housing::{growth_exponent, sizes_from_args, write_wall_superelement};

const POINTS: usize = 500;
const FROM: f64 = 1000.0;
const TO: f64 = 6000.0;

fn main() {
    let sizes = sizes_from_args();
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
        let text = write_wall_superelement(n, &here).to_string();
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
    if let (Some((d, first, last)), Some((m, _, _))) = (
        growth_exponent(&ns, &t_direct, 100.0),
        growth_exponent(&ns, &t_modal, 100.0),
    ) {
        println!(
            "\ngrowth exponent from {first:.0} to {last:.0} DOFs: direct sweep {d:.2}, modal sweep {m:.2}"
        );
    }
}
