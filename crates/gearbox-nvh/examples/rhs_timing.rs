//! Nanoseconds per right-hand-side evaluation and simulated seconds per wall second of the
//! linear benchmark (a quick check between full `cargo bench --bench transient` runs).
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::system::System;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::time::Instant;
fn main() {
    let model = Model::benchmark();
    let sys = System::new(&model, 1e-8, 1e-14);
    let mut y = vec![0.0; sys.layout.len];
    sys.static_state(0.0, &mut y);
    let mut dy = vec![0.0; sys.layout.len];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for k in 0..1_000_000 {
            sys.rhs(k as f64 * 1e-9, &y, &mut dy);
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    let mut best_sim = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
        sim.advance_to(0.2).unwrap();
        best_sim = best_sim.min(t.elapsed().as_secs_f64());
    }
    println!(
        "{:.1} ns per rhs, {:.2} simulated s per wall s",
        best * 1e3,
        0.2 / best_sim
    );
}
