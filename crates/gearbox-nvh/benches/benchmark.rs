//! `cargo bench --bench benchmark`: wall time of the whole seed benchmark table (35 rows with
//! the 3000-sample Monte Carlo and the refined sweep), against the 1 s budget of issue 2 and
//! against a NumPy/SciPy peer (bench/peer_benchmark.py) measured in the same run.
//!
//! The peer runs with `$GEARBOX_PYTHON`, else `.venv/bin/python`, else `python3`; without
//! NumPy and SciPy it is reported as missing.

mod common;

use gearbox_nvh::benchmark;
use gearbox_nvh::model::Model;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn ours(reps: usize) -> f64 {
    let model = Model::benchmark();
    let times = (0..reps)
        .map(|_| {
            let t = Instant::now();
            let rows = benchmark::run(&model, |_| {}).expect("benchmark runs");
            assert!(rows.iter().all(|r| r.pass));
            t.elapsed().as_secs_f64()
        })
        .collect();
    median(times)
}

fn peer() -> Result<f64, String> {
    let out = common::run_peer("bench/peer_benchmark.py", &["3"])?;
    let v: serde_json::Value = serde_json::from_slice(&out).map_err(|e| e.to_string())?;
    v["seconds"]
        .as_f64()
        .ok_or_else(|| "no timing in peer output".into())
}

fn main() {
    // `cargo test --benches` runs this too; keep that quick.
    let reps = if std::env::args().any(|a| a == "--bench") {
        20
    } else {
        1
    };
    let t = ours(reps);
    println!("seed benchmark table (35 rows, 3000-sample Monte Carlo, refined sweep)");
    println!(
        "  gearbox-nvh: {:.2} ms per table (median of {reps})",
        t * 1e3
    );
    println!("  budget 1 s:  {:.0}x under budget", 1.0 / t);
    match peer() {
        Ok(p) => println!(
            "  NumPy/SciPy peer: {:.1} ms per table, gearbox-nvh is {:.0}x faster",
            p * 1e3,
            p / t
        ),
        Err(e) => println!("  NumPy/SciPy peer not run: {e}"),
    }
}
