//! The sampling distribution of the benchmark's Monte Carlo statistics: the benchmark's Monte
//! Carlo (3000 samples, the seed's variation set) repeated with independent random streams, and
//! the spread of each statistic across them. These standard errors set the tolerances of the
//! `mc_*` and `rho_*` rows (docs/model.md section 1).
//!
//!     cargo run --release -p gearbox-nvh --example mc_standard_errors [-- STREAMS]
use gearbox_nvh::analysis::variability::{benchmark_variations, monte_carlo};
use gearbox_nvh::benchmark::MONTE_CARLO_SAMPLES;
use gearbox_nvh::model::Model;

fn main() {
    let streams: u64 = std::env::args()
        .nth(1)
        .map_or(200, |s| s.parse().expect("a count"));
    let model = Model::benchmark();
    let vars = benchmark_variations();
    let mut stats: Vec<Vec<f64>> = Vec::new();
    for seed in 0..streams {
        let mc = monte_carlo(
            &model,
            &vars,
            MONTE_CARLO_SAMPLES,
            1_000_000 + seed,
            3000.0,
            1,
            |_| {},
        )
        .unwrap();
        let mut row = vec![mc.mean, mc.median, mc.sd, mc.p025, mc.p975];
        row.extend(&mc.spearman);
        stats.push(row);
    }
    let mut names = vec!["mean", "median", "sd", "p025", "p975"];
    let rho: Vec<String> = vars.iter().map(|v| format!("rho_{}", v.name)).collect();
    names.extend(rho.iter().map(|s| s.as_str()));
    println!("{streams} streams of {MONTE_CARLO_SAMPLES} samples");
    println!("{:<14} {:>10} {:>10}", "statistic", "mean", "std error");
    for (j, name) in names.iter().enumerate() {
        let col: Vec<f64> = stats.iter().map(|r| r[j]).collect();
        let m = col.iter().sum::<f64>() / col.len() as f64;
        let sd = (col.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (col.len() - 1) as f64).sqrt();
        println!("{name:<14} {m:>10.4} {sd:>10.4}");
    }
}
