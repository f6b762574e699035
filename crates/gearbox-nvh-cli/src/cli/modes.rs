//! `gearbox-nvh modes [MODEL.json] [--json PATH]`

use super::load_model;
use super::manifest::write_json_result;
use clap::Args;
use gearbox_nvh::analysis::modes::Modes;
use serde_json::json;
use std::path::PathBuf;

#[derive(Args)]
pub struct ModesArgs {
    /// Model file (default: the built-in benchmark).
    pub model: Option<PathBuf>,
    /// Also write frequencies, damping ratios and shapes as JSON (with a manifest).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
}

pub fn run(a: &ModesArgs) -> Result<(), String> {
    let loaded = load_model(a.model.as_deref())?;
    let s = loaded.model.structure();
    let modes = Modes::compute(&s);
    let f = modes.frequencies_hz();
    println!(
        "model {} ({} coordinates: {})",
        loaded.model.spec().name,
        s.dof(),
        s.names.join(", ")
    );
    print!("{:>4} {:>12} {:>10}", "mode", "f [Hz]", "zeta");
    for n in &s.names {
        print!(" {n:>12}");
    }
    println!();
    for (i, (fi, zi)) in f.iter().zip(&modes.damping_ratio).enumerate() {
        print!("{:>4} {:>12.3} {:>10.5}", i + 1, fi, zi);
        for j in 0..s.dof() {
            print!(" {:>12.5}", modes.shapes[(j, i)]);
        }
        println!();
    }
    println!("shapes are mass-normalised (phi^T M phi = 1)");
    if let Some(path) = &a.json {
        let shapes: Vec<Vec<f64>> = (0..modes.len())
            .map(|i| modes.shapes.column(i).iter().copied().collect())
            .collect();
        let out = json!({
            "coordinates": s.names,
            "frequency_hz": f,
            "damping_ratio": modes.damping_ratio,
            "shapes": shapes,
        });
        write_json_result(path, &out, "modes", &loaded)?;
    }
    Ok(())
}
