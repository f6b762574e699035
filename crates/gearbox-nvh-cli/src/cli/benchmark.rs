//! `gearbox-nvh benchmark [MODEL.json] [--json PATH]`

use super::manifest::{write_manifest, RunRecord};
use super::{load_model, write_file};
use clap::Args;
use gearbox_nvh::benchmark::{self, Row, MONTE_CARLO_SAMPLES, MONTE_CARLO_SEED};
use indicatif::ProgressBar;
use serde_json::json;
use std::path::PathBuf;

#[derive(Args)]
pub struct BenchmarkArgs {
    /// A variant of the benchmark model file (default: the built-in benchmark); positional like
    /// every other command's model, or as `--model`.
    #[arg(value_name = "MODEL.json")]
    pub model_file: Option<PathBuf>,
    /// Also write the rows as JSON (with a manifest beside it).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// The same as the positional model.
    #[arg(long, value_name = "MODEL.json", conflicts_with = "model_file")]
    pub model: Option<PathBuf>,
}

pub fn run(a: &BenchmarkArgs) -> Result<(), String> {
    let loaded = load_model(a.model_file.as_deref().or(a.model.as_deref()))?;
    let bar = ProgressBar::new(MONTE_CARLO_SAMPLES as u64).with_message("Monte Carlo");
    let rows =
        benchmark::run(&loaded.model, |n| bar.set_position(n as u64)).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    print_table(&rows);
    let failed = rows.iter().filter(|r| !r.pass).count();
    let status = if failed == 0 { "pass" } else { "fail" };
    if let Some(path) = &a.json {
        let text =
            serde_json::to_string_pretty(&json!({ "rows": rows })).map_err(|e| e.to_string())?;
        write_file(path, &text)?;
        let rec = RunRecord {
            command: "benchmark",
            model: &loaded,
            parameters: json!({ "monte_carlo_samples": MONTE_CARLO_SAMPLES, "sweep_points": benchmark::SWEEP_POINTS }),
            seed: Some(MONTE_CARLO_SEED),
            status,
            outputs: vec![path],
        };
        let m = write_manifest(path, &rec)?;
        println!("wrote {} and {}", path.display(), m.display());
    }
    if failed > 0 {
        return Err(format!("{failed} benchmark row(s) outside tolerance"));
    }
    println!("all {} rows pass", rows.len());
    Ok(())
}

fn print_table(rows: &[Row]) {
    println!(
        "{:<24} {:<46} {:>13} {:>13} {:>10} {:>10} {:>5}",
        "id", "quantity", "paper", "computed", "|diff|", "tolerance", "pass"
    );
    for r in rows {
        let q = format!("{} [{}]", r.quantity, r.unit);
        println!(
            "{:<24} {:<46} {:>13} {:>13} {:>10.2e} {:>10.1e} {:>5}",
            r.id,
            q,
            fmt_num(r.paper),
            fmt_num(r.computed),
            // Like with like: the absolute difference beside the absolute tolerance.
            (r.computed - r.paper).abs(),
            r.tolerance,
            if r.pass { "yes" } else { "NO" }
        );
    }
}

fn fmt_num(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e5) {
        format!("{v:.5e}")
    } else {
        format!("{v:.5}")
    }
}
