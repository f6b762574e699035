//! `gearbox-nvh campbell [MODEL.json] [--from 0] [--to 6000] [--harmonics 3] [--plot PNG]
//! [--out CSV]`: the Campbell diagram (natural frequencies against input speed with the mesh
//! orders, their shaft sidebands and the shaft orders) and the table of its crossings.

use super::load_model;
use super::manifest::{write_manifest, RunRecord};
use super::plot::{campbell_plot, CampbellPlot};
use clap::Args;
use gearbox_nvh::analysis::campbell::{crossings, order_lines};
use gearbox_nvh::analysis::modes::Modes;
use serde_json::json;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub struct CampbellArgs {
    /// Model file (default: the built-in benchmark).
    pub model: Option<PathBuf>,
    /// Lowest input speed, rpm.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub from: f64,
    /// Highest input speed, rpm.
    #[arg(long, default_value_t = 6000.0, allow_negative_numbers = true)]
    pub to: f64,
    /// Mesh-frequency harmonics drawn per mesh.
    #[arg(long, default_value_t = 3)]
    pub harmonics: u32,
    /// PNG of the diagram.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// CSV of the crossings: rpm, order, mode, frequency (with a manifest beside it).
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
}

pub fn run(a: &CampbellArgs) -> Result<(), String> {
    if !(a.from.is_finite() && a.to.is_finite() && 0.0 <= a.from && a.from < a.to) {
        return Err(format!(
            "--from {} --to {}: need 0 <= from < to (rpm)",
            a.from, a.to
        ));
    }
    if !(1..=50).contains(&a.harmonics) {
        return Err(format!("--harmonics {}: 1 to 50", a.harmonics));
    }
    let loaded = load_model(a.model.as_deref())?;
    let model = &loaded.model;
    let frequencies = Modes::compute(&model.structure()).frequencies_hz();
    let lines = order_lines(model, a.harmonics);
    if lines.is_empty() {
        return Err("the model has no mesh: no excitation orders".into());
    }
    let found = crossings(&frequencies, &lines, a.from, a.to);
    println!(
        "{} crossings of {} orders with {} modes between {} and {} rpm:",
        found.len(),
        lines.len(),
        frequencies.len(),
        a.from,
        a.to
    );
    println!(
        "{:>10}  {:<28} {:>5} {:>12}",
        "rpm", "order", "mode", "f [Hz]"
    );
    let mut csv = String::from("rpm,order,mode,frequency_hz\n");
    for c in &found {
        println!(
            "{:>10.1}  {:<28} {:>5} {:>12.2}",
            c.rpm, c.order, c.mode, c.frequency_hz
        );
        let _ = writeln!(csv, "{},{},{},{}", c.rpm, c.order, c.mode, c.frequency_hz);
    }
    let mut outputs = Vec::new();
    if let Some(path) = &a.out {
        super::write_file(path, &csv)?;
        outputs.push(path.clone());
    }
    if let Some(path) = &a.plot {
        // Up to the highest order's frequency at the top speed, or the modes crossed.
        let top = lines.iter().map(|l| l.hz_per_rpm).fold(0.0, f64::max) * a.to;
        let f_max = top.max(found.iter().map(|c| c.frequency_hz).fold(0.0, f64::max) * 1.1);
        let orders: Vec<(String, f64)> = lines
            .iter()
            .map(|l| (l.label.clone(), l.hz_per_rpm))
            .collect();
        let points: Vec<(f64, f64)> = found.iter().map(|c| (c.rpm, c.frequency_hz)).collect();
        campbell_plot(
            path,
            &CampbellPlot {
                title: &format!("Campbell diagram: {}", model.spec().name),
                rpm: (a.from, a.to),
                f_max,
                modes: &frequencies,
                orders: &orders,
                crossings: &points,
            },
        )?;
        outputs.push(path.clone());
    }
    if let Some(first) = outputs.first() {
        let rec = RunRecord {
            command: "campbell",
            model: &loaded,
            parameters: json!({"from_rpm": a.from, "to_rpm": a.to, "harmonics": a.harmonics,
                "natural_frequencies_hz": frequencies,
                "orders": lines.iter().map(|l| json!({"label": l.label, "hz_per_rpm": l.hz_per_rpm})).collect::<Vec<_>>()}),
            seed: None,
            status: "ok",
            outputs: outputs.iter().map(|p| p.as_path()).collect(),
        };
        write_manifest(first, &rec)?;
    }
    Ok(())
}
