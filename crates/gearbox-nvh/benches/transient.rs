//! `cargo bench --bench transient`: simulated seconds per wall-clock second of the transient
//! solver for (a) the linear benchmark at 3000 rpm, (b) a backlash case with contact loss and
//! (c) a 2 s run-up 1000 -> 6000 rpm, and nanoseconds per right-hand-side evaluation, each
//! against the SciPy peer `bench/peer_scipy.py` (solve_ivp, DOP853, terminal events at contact
//! changes) run in the same session, at equal or better accuracy: both final states are
//! compared with a tight-tolerance reference (ours at rtol 1e-12), and our tolerance is
//! tightened until our error is no larger than the peer's (or below 1e-10, rounding level).
//! The linear cases (a) and (c) also run with our exponential method.
//! Writes `bench/REPORT.md`.
//!
//! The peer runs with `$GEARBOX_PYTHON`, else `.venv/bin/python`, else `python3`. Under
//! `cargo test --benches` (no `--bench` argument) only a short smoke run is done.

mod common;

use gearbox_nvh::model::{Model, BENCHMARK_JSON};
use gearbox_nvh::transient::system::System;
use gearbox_nvh::transient::{Input, Method, Simulator, SolverOptions};
use std::fmt::Write;
use std::time::Instant;

const PEER_RTOL: f64 = 1e-8;
const ATOL: f64 = 1e-14;
/// Relative final-state differences below this are rounding, not integration error.
const ROUNDING_LEVEL: f64 = 1e-10;

struct Case {
    name: &'static str,
    label: &'static str,
    model: Model,
    ramp_rpm_per_s: f64,
    t_end: f64,
}

fn model(edit: impl FnOnce(&mut serde_json::Value)) -> Model {
    let mut v: serde_json::Value = serde_json::from_str(BENCHMARK_JSON).unwrap();
    edit(&mut v);
    Model::from_json(&v.to_string(), "bench").unwrap()
}

fn cases(scale: f64) -> Vec<Case> {
    vec![
        Case {
            name: "linear",
            label: "(a) linear, 3000 rpm, 0.2 s",
            model: Model::benchmark(),
            ramp_rpm_per_s: 0.0,
            t_end: 0.2 * scale,
        },
        Case {
            name: "backlash",
            label: "(b) backlash 0.1 um, F0 = 100 N, 300 N at 1x GMF, contact loss, 0.1 s",
            model: model(|v| {
                v["meshes"][0]["backlash"] = 1e-7.into();
                v["meshes"][0]["excitation"]["force_amp"] = 300.0.into();
                v["operating"]["mesh_load"] = 100.0.into();
            }),
            ramp_rpm_per_s: 0.0,
            t_end: 0.1 * scale,
        },
        Case {
            name: "runup",
            label: "(c) run-up 1000 -> 6000 rpm in 2 s",
            model: model(|v| v["operating"]["speed_rpm"] = 1000.0.into()),
            ramp_rpm_per_s: 2500.0,
            t_end: 2.0 * scale,
        },
    ]
}

struct Run {
    wall: f64,
    q: [f64; 4],
    steps: u64,
    events: u64,
}

fn run(c: &Case, rtol: f64, reps: usize) -> Run {
    let opts = SolverOptions {
        rtol,
        atol: ATOL,
        ..SolverOptions::default()
    };
    run_with(c, &opts, reps)
}

fn run_with(c: &Case, opts: &SolverOptions, reps: usize) -> Run {
    let opts = opts.clone();
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let mut sim = Simulator::new(&c.model, &opts).unwrap();
        if c.ramp_rpm_per_s != 0.0 {
            sim.set_input_derivative(Input::Speed, 1, c.ramp_rpm_per_s);
        }
        sim.advance_to(c.t_end).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(sim);
    }
    let sim = last.unwrap();
    let y = sim.state();
    Run {
        wall: best,
        q: [y[0], y[1], y[2], y[3]],
        steps: sim.stats().steps,
        events: sim.stats().events,
    }
}

fn rel_error(q: &[f64], reference: &[f64; 4]) -> f64 {
    let scale = reference.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    q.iter()
        .zip(reference)
        .fold(0.0f64, |a, (x, r)| a.max((x - r).abs()))
        / scale
}

fn rhs_ns() -> f64 {
    let c = &cases(1.0)[1];
    let sys = System::new(&c.model, 1e-8, ATOL);
    let mut y = vec![0.0; sys.layout.len];
    sys.static_state(0.0, &mut y);
    let mut dy = vec![0.0; sys.layout.len];
    let n = 1_000_000;
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    // Best of five: the machine is shared.
    for _ in 0..5 {
        let t = Instant::now();
        for k in 0..n {
            sys.rhs(k as f64 * 1e-9, &y, &mut dy);
            acc += dy[4];
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    assert!(acc.is_finite());
    best / n as f64 * 1e9
}

fn peer_once() -> Result<serde_json::Value, String> {
    let out = common::run_peer(
        "bench/peer_scipy.py",
        &[&PEER_RTOL.to_string(), &ATOL.to_string()],
    )?;
    serde_json::from_slice(&out).map_err(|e| e.to_string())
}

/// The first of `settings` (from the cheapest) whose run is as accurate against `reference`
/// as the peer (`peer_err`; differences below the rounding level count as equal), else the
/// last; with its run and error.
fn as_accurate_as_the_peer<const N: usize>(
    settings: [f64; N],
    peer_err: Option<f64>,
    reference: &[f64; 4],
    mut run: impl FnMut(f64) -> Run,
) -> (f64, Run, f64) {
    let mut chosen = None;
    for s in settings {
        let r = run(s);
        let err = rel_error(&r.q, reference);
        let ok = peer_err.is_none_or(|pe| err <= pe.max(ROUNDING_LEVEL));
        chosen = Some((s, r, err));
        if ok {
            break;
        }
    }
    chosen.unwrap()
}

/// Our simulated seconds per wall second in `r`, and the ratio to the peer's as text.
fn speed_and_ratio(c: &Case, r: &Run, peer_speed: Option<f64>) -> (f64, String) {
    let ours = c.t_end / r.wall;
    let ratio = peer_speed.map_or("-".into(), |s| format!("{:.0}x", ours / s));
    (ours, ratio)
}

/// Best of three peer runs (per case and for the right-hand side); ours is best of five.
fn peer() -> Result<serde_json::Value, String> {
    let mut a = peer_once()?;
    let names: Vec<String> = a["cases"]
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    for _ in 0..2 {
        let b = peer_once()?;
        let min = |x: &serde_json::Value, y: &serde_json::Value| match (x.as_f64(), y.as_f64()) {
            (Some(x), Some(y)) => serde_json::json!(x.min(y)),
            _ => x.clone(),
        };
        a["rhs_ns"] = min(&a["rhs_ns"], &b["rhs_ns"]);
        for name in &names {
            a["cases"][name]["wall"] = min(&a["cases"][name]["wall"], &b["cases"][name]["wall"]);
        }
    }
    Ok(a)
}

fn main() {
    let full = std::env::args().any(|a| a == "--bench");
    if !full {
        for c in cases(0.01) {
            let r = run(&c, 1e-8, 1);
            println!(
                "smoke {}: {:.0} simulated s per wall s",
                c.name,
                c.t_end / r.wall
            );
        }
        return;
    }
    let peer = peer();
    let ns = rhs_ns();
    let mut report = String::from("# Transient solver benchmark against the SciPy peer\n\n");
    let _ = writeln!(
        report,
        "Generated by `cargo bench --bench transient` (see the header of `benches/transient.rs`)."
    );
    let _ = writeln!(report, "Machine: {} logical CPUs shared with other jobs (timings vary by some 30 % between runs); both sides single-threaded, same session; ours best of 5 runs, the peer best of 3.\n", std::thread::available_parallelism().map_or(0, |n| n.get()));
    let _ = writeln!(report, "Peer: `bench/peer_scipy.py`, `solve_ivp(method=\"DOP853\", rtol={PEER_RTOL:e}, atol={ATOL:e}, max_step=1e-5)` with terminal events at every contact change (restart in the new contact mode). Ours: DOP853 (same method), atol {ATOL:e}, max_step 1e-5, rtol tightened from 1e-8 until the final-state error is no larger than the peer's (differences below {ROUNDING_LEVEL:e} count as equal: rounding level); for the linear cases also our exponential method (`sol_method = 2`, exact for the structure), at the largest of max_step 1e-4, 5e-5, 2.5e-5 s whose error is no larger than the peer's. Error: largest displacement difference at the end time relative to the largest displacement of the reference (ours at rtol 1e-12).\n");
    let _ = writeln!(report, "| case | ours: rtol, steps, events | ours: error | ours: simulated s / wall s | peer: events | peer: error | peer: simulated s / wall s | ratio |");
    let _ = writeln!(report, "|---|---|---|---|---|---|---|---|");
    println!("transient benchmark (simulated seconds per wall-clock second)");
    for c in cases(1.0) {
        let reference = run(&c, 1e-12, 1).q;
        let p = peer.as_ref().ok().map(|v| &v["cases"][c.name]);
        let peer_err = p.map(|p| {
            let f: Vec<f64> = p["final"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            rel_error(&f[..4], &reference)
        });
        let peer_speed = p.map(|p| p["t_end"].as_f64().unwrap() / p["wall"].as_f64().unwrap());
        let (rtol, r, err) =
            as_accurate_as_the_peer([1e-8, 1e-9, 1e-10, 1e-11], peer_err, &reference, |rtol| {
                run(&c, rtol, 5)
            });
        let (ours, ratio) = speed_and_ratio(&c, &r, peer_speed);
        let (pe, ps, pev) = match (peer_err, peer_speed, p) {
            (Some(e), Some(s), Some(p)) => (
                format!("{e:.1e}"),
                format!("{s:.3}"),
                p["events"].to_string(),
            ),
            _ => ("-".into(), "-".into(), "-".into()),
        };
        println!("  {}: ours {ours:.2} (rtol {rtol:e}, error {err:.1e}), peer {ps} (error {pe}), ratio {ratio}", c.label);
        let _ = writeln!(
            report,
            "| {} | {rtol:e}, {}, {} | {err:.1e} | {ours:.3} | {pev} | {pe} | {ps} | {ratio} |",
            c.label, r.steps, r.events
        );
        // Linear models: also our exponential method, at the largest step as accurate as the peer.
        if c.name == "backlash" {
            continue;
        }
        let (max_step, r, err) =
            as_accurate_as_the_peer([1e-4, 5e-5, 2.5e-5], peer_err, &reference, |max_step| {
                let o = SolverOptions {
                    method: Method::Exponential,
                    max_step,
                    ..SolverOptions::default()
                };
                run_with(&c, &o, 5)
            });
        let (ours, ratio) = speed_and_ratio(&c, &r, peer_speed);
        println!("  {} with the exponential method: ours {ours:.2} (max step {max_step:e}, error {err:.1e}), ratio {ratio}", c.label);
        let _ = writeln!(
            report,
            "| {}, exponential method | max step {max_step:e}, {}, {} | {err:.1e} | {ours:.3} | {pev} | {pe} | {ps} | {ratio} |",
            c.label, r.steps, r.events
        );
    }
    let peer_ns = peer.as_ref().ok().and_then(|v| v["rhs_ns"].as_f64());
    println!(
        "  right-hand side: ours {ns:.1} ns per evaluation, peer {}",
        peer_ns.map_or("-".into(), |p| format!("{p:.0} ns ({:.0}x)", p / ns))
    );
    let _ = writeln!(
        report,
        "\nRight-hand side (backlash model, one evaluation): ours {ns:.1} ns, peer {} .",
        peer_ns.map_or("not run".into(), |p| format!(
            "{p:.0} ns, ratio {:.0}x",
            p / ns
        ))
    );
    if let Err(e) = &peer {
        println!("  SciPy peer not run: {e}");
        let _ = writeln!(report, "\nSciPy peer not run: {e}");
    }
    let _ = writeln!(report, "\nReproduce: `python3 -m venv .venv && .venv/bin/pip install numpy scipy && cargo bench --bench transient`.");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/REPORT.md");
    if let Err(e) = std::fs::write(path, report) {
        println!("cannot write {path}: {e}");
    }
}
