//! The library API on the seed benchmark: modes, one operating point, an order sweep and a
//! small Monte Carlo. Run with `cargo run --release --example library_tour [MODEL.json]`.

use gearbox_nvh::analysis::modes::Modes;
use gearbox_nvh::analysis::sweep::{sweep, OrderEvaluator};
use gearbox_nvh::analysis::variability::{benchmark_variations, monte_carlo};
use gearbox_nvh::model::Model;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = match std::env::args().nth(1) {
        Some(path) => Model::load(path.as_ref())?,
        None => Model::benchmark(),
    };
    let modes = Modes::compute(&model.structure());
    for (f, z) in modes.frequencies_hz().iter().zip(&modes.damping_ratio) {
        println!("mode at {f:9.2} Hz, damping ratio {z:.4}");
    }
    let point = OrderEvaluator::new(&model, 1).at(3000.0);
    println!(
        "3000 rpm: {:.1} Hz, panel u = {:.4e} m, level {:.2} dB",
        point.frequency_hz, point.u, point.spl_db
    );
    let sw = sweep(&model, 1, 1000.0, 6000.0, 501);
    if let Some(m) = sw.maximum() {
        println!("sweep maximum {:.3} dB at {:.1} rpm", m.spl_db, m.rpm);
    }
    let mc = monte_carlo(&model, &benchmark_variations(), 500, 1, 3000.0, 1, |_| {})?;
    println!(
        "500-sample Monte Carlo: median {:.2} dB, 95 % {:.2}..{:.2} dB",
        mc.median, mc.p025, mc.p975
    );
    Ok(())
}
