//! `gearbox-nvh montecarlo [MODEL.json] [--vary NAME=PARAM[+PARAM]:SD ...] [--variations FILE]`

use super::manifest::{write_manifest, RunRecord};
use super::plot::histogram;
use super::{load_model, write_file};
use clap::Args;
use gearbox_nvh::analysis::variability::{benchmark_variations, monte_carlo, Variation};
use indicatif::ProgressBar;
use serde_json::json;
use std::fmt::Write;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct MonteCarloArgs {
    /// Model file (default: the built-in benchmark).
    pub model: Option<PathBuf>,
    /// A relative scatter: `NAME=PARAM[+PARAM...]:SD`, e.g. `damping=hsg_alpha+hsg_beta:0.2`.
    /// Repeatable. Without --vary and --variations the seed's section 9.5 set is used.
    #[arg(long, value_name = "SPEC")]
    pub vary: Vec<String>,
    /// JSON file with a list of variations `[{"name":..,"parameters":[..],"sd":..}]`.
    #[arg(long, value_name = "FILE")]
    pub variations: Option<PathBuf>,
    #[arg(long, default_value_t = 3000)]
    pub samples: usize,
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Pinion speed of the operating point, rpm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 3000.0)]
    pub rpm: f64,
    #[arg(long, default_value_t = 1)]
    pub order: u32,
    /// CSV with one row per sample: factors and level (with a manifest beside it).
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// PNG histogram of the level.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
}

/// Parse `NAME=PARAM[+PARAM...]:SD`.
pub fn parse_vary(spec: &str) -> Result<Variation, String> {
    let bad = |why: &str| format!("--vary `{spec}`: {why} (expected NAME=PARAM[+PARAM...]:SD)");
    let (name, rest) = spec.split_once('=').ok_or_else(|| bad("no `=`"))?;
    let (params, sd) = rest.rsplit_once(':').ok_or_else(|| bad("no `:SD`"))?;
    let sd: f64 = sd.parse().map_err(|_| bad("SD is not a number"))?;
    let parameters: Vec<String> = params.split('+').map(str::to_string).collect();
    if name.is_empty() || parameters.iter().any(String::is_empty) {
        return Err(bad("empty name or parameter"));
    }
    Ok(Variation {
        name: name.into(),
        parameters,
        sd,
    })
}

fn read_variations(path: &Path) -> Result<Vec<Variation>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("variations file `{}`: {e}", path.display()))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        format!(
            "variations file `{}`: {}: {}",
            path.display(),
            e.path(),
            e.inner()
        )
    })
}

fn variations(a: &MonteCarloArgs) -> Result<Vec<Variation>, String> {
    let mut v: Vec<Variation> = a
        .vary
        .iter()
        .map(|s| parse_vary(s))
        .collect::<Result<_, _>>()?;
    if let Some(p) = &a.variations {
        v.extend(read_variations(p)?);
    }
    if v.is_empty() {
        v = benchmark_variations();
    }
    Ok(v)
}

pub fn run(a: &MonteCarloArgs) -> Result<(), String> {
    if a.samples < 2 {
        return Err(format!("--samples {}: need at least 2", a.samples));
    }
    if !(a.rpm.is_finite() && a.rpm > 0.0) {
        return Err(format!("--rpm {}: must be a positive speed", a.rpm));
    }
    let loaded = load_model(a.model.as_deref())?;
    let vars = variations(a)?;
    let bar = ProgressBar::new(a.samples as u64);
    let mc = monte_carlo(
        &loaded.model,
        &vars,
        a.samples,
        a.seed,
        a.rpm,
        a.order,
        |n| bar.set_position(n as u64),
    )
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    println!(
        "{} samples at {} rpm, order {}, seed {}",
        a.samples, a.rpm, a.order, a.seed
    );
    println!(
        "mean {:.2} dB, median {:.2} dB, sd {:.2} dB, 95 % interval {:.2} .. {:.2} dB",
        mc.mean, mc.median, mc.sd, mc.p025, mc.p975
    );
    println!("percentiles: linear interpolation between order statistics (Hyndman-Fan type 7)");
    for (v, r) in vars.iter().zip(&mc.spearman) {
        println!("Spearman {:<12} {:+.3}", v.name, r);
    }
    let mut outputs = Vec::new();
    if let Some(path) = &a.out {
        let mut csv = String::from("sample");
        for v in &vars {
            let _ = write!(csv, ",{}", v.name);
        }
        csv.push_str(",spl_db\n");
        for (i, (row, l)) in mc.factors.iter().zip(&mc.levels).enumerate() {
            let _ = write!(csv, "{i}");
            for f in row {
                let _ = write!(csv, ",{f}");
            }
            let _ = writeln!(csv, ",{l}");
        }
        write_file(path, &csv)?;
        outputs.push(path.as_path());
    }
    if let Some(path) = &a.plot {
        let marks = vec![
            ("2.5 %".to_string(), mc.p025),
            ("median".to_string(), mc.median),
            ("97.5 %".to_string(), mc.p975),
        ];
        let title = format!("Receiver level at {} rpm, {} samples", a.rpm, a.samples);
        histogram(path, &title, "level [dB re 20 µPa]", &mc.levels, 40, &marks)?;
        outputs.push(path.as_path());
    }
    if let Some(first) = outputs.first() {
        let rec = RunRecord {
            command: "montecarlo",
            model: &loaded,
            parameters: json!({ "variations": vars, "samples": a.samples, "rpm": a.rpm, "order": a.order,
                "summary": { "mean": mc.mean, "median": mc.median, "sd": mc.sd, "p025": mc.p025, "p975": mc.p975, "spearman": mc.spearman } }),
            seed: Some(a.seed),
            status: "ok",
            outputs: outputs.clone(),
        };
        write_manifest(first, &rec)?;
    }
    Ok(())
}
