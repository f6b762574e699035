//! `gearbox-nvh excitation check FILE [--out CSV] [--plot PNG]`: what an LTCA or measured
//! excitation descriptor says, before a run uses it: per load level the quasi-static mesh force,
//! the unloaded and loaded transmission error and the mesh stiffness over a mesh cycle (mean,
//! peak to peak) and their order spectrum (amplitudes of the GMF harmonics), the tooth-indexed
//! errors and runouts (the sidebands at the shaft orders), and the loader's warnings.

use super::plot::{stacked_plot, Panel};
use clap::{Args, Subcommand};
use gearbox_nvh::excitation::Descriptor;
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Subcommand)]
pub enum ExcitationCommand {
    /// Load and check a descriptor, print its mesh cycle and order spectrum.
    Check(CheckArgs),
}

#[derive(Args)]
pub struct CheckArgs {
    /// Descriptor file (JSON or CSV, docs/excitation.md).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Mesh-frequency harmonics listed.
    #[arg(long, default_value_t = 6)]
    pub harmonics: usize,
    /// CSV of the order spectrum per level: load, harmonic, TE and stiffness amplitudes.
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// PNG of TE (unloaded, loaded) and stiffness over one mesh cycle at each level.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
}

/// Points per mesh cycle at which the tables are evaluated.
const SAMPLES: usize = 720;

pub fn run(c: &ExcitationCommand) -> Result<(), String> {
    match c {
        ExcitationCommand::Check(a) => check(a),
    }
}

/// One level over a mesh cycle: the mesh phase, unloaded TE `e`, stiffness `k`, loaded TE
/// `e + F / k` (the quasi-static compression under the level's load `F`).
struct Cycle {
    load: f64,
    phi: Vec<f64>,
    te: Vec<f64>,
    k: Vec<f64>,
    loaded: Vec<f64>,
}

fn check(a: &CheckArgs) -> Result<(), String> {
    if !(1..=100).contains(&a.harmonics) {
        return Err(format!("--harmonics {}: 1 to 100", a.harmonics));
    }
    let d = Descriptor::load(&a.file).map_err(|e| e.to_string())?;
    println!("{}: {}", a.file.display(), d.label);
    println!(
        "  {} / {} teeth{}; phase reference: {}",
        d.pinion_teeth,
        d.gear_teeth,
        if d.synthetic { ", SYNTHETIC data" } else { "" },
        d.phase_reference
    );
    for w in &d.warnings {
        println!("  warning: {w}");
    }
    let table = d.table();
    let cycles: Vec<Cycle> = d
        .levels
        .iter()
        .map(|l| {
            let phi: Vec<f64> = (0..SAMPLES)
                .map(|k| TAU * k as f64 / SAMPLES as f64)
                .collect();
            let (te, k): (Vec<f64>, Vec<f64>) = phi
                .iter()
                .map(|&p| {
                    let v = table.eval(p, l.load);
                    (v[0], v[2])
                })
                .unzip();
            let loaded = te.iter().zip(&k).map(|(e, k)| e + l.load / k).collect();
            Cycle {
                load: l.load,
                phi,
                te,
                k,
                loaded,
            }
        })
        .collect();
    let mut csv = String::from("load_n,harmonic,te_um,loaded_te_um,stiffness_n_per_um\n");
    for c in &cycles {
        let (mean_k, pp) = (mean(&c.k), |v: &[f64]| max(v) - min(v));
        println!(
            "  level {:.1} N: mean stiffness {:.4} N/um ({:.2} % peak to peak), TE {:.4} um peak to peak unloaded, {:.4} um loaded (mean compression {:.4} um)",
            c.load,
            mean_k * 1e-6,
            100.0 * pp(&c.k) / mean_k,
            pp(&c.te) * 1e6,
            pp(&c.loaded) * 1e6,
            mean(&c.loaded) * 1e6
        );
        println!("    harmonic   TE [um]   loaded TE [um]   stiffness [N/um]");
        for h in 1..=a.harmonics {
            let (te, lte, k) = (
                harmonic(&c.te, h),
                harmonic(&c.loaded, h),
                harmonic(&c.k, h),
            );
            println!(
                "    {h:>8}  {:>8.5}  {:>15.5}  {:>17.5}",
                te * 1e6,
                lte * 1e6,
                k * 1e-6
            );
            let _ = writeln!(
                csv,
                "{},{h},{},{},{}",
                c.load,
                te * 1e6,
                lte * 1e6,
                k * 1e-6
            );
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    if !d.pinion_errors.is_empty() || !d.gear_errors.is_empty() {
        println!(
            "  tooth errors: pinion {:.4} um rms over {} teeth, gear {:.4} um rms over {} (sidebands at GMF +- k x shaft order)",
            rms(&d.pinion_errors) * 1e6,
            d.pinion_errors.len(),
            rms(&d.gear_errors) * 1e6,
            d.gear_errors.len()
        );
    }
    for (name, (amp, phase)) in [("pinion", d.pinion_runout), ("gear", d.gear_runout)] {
        if amp != 0.0 {
            println!(
                "  {name} runout {:.4} um at {:.1} deg (1x {name} shaft order and its sidebands)",
                amp * 1e6,
                phase.to_degrees()
            );
        }
    }
    if let Some(path) = &a.out {
        super::write_file(path, &csv)?;
    }
    if let Some(path) = &a.plot {
        plot(path, &cycles)?;
    }
    Ok(())
}

/// Amplitude of harmonic `h` of a signal sampled evenly over one cycle.
fn harmonic(v: &[f64], h: usize) -> f64 {
    let n = v.len() as f64;
    let (re, im) = v.iter().enumerate().fold((0.0, 0.0), |(re, im), (k, x)| {
        let a = TAU * (h * k) as f64 / n;
        (re + x * a.cos(), im - x * a.sin())
    });
    2.0 * re.hypot(im) / n
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// The first level's cycle (the others in the CSV): TE unloaded and loaded, stiffness.
fn plot(path: &Path, cycles: &[Cycle]) -> Result<(), String> {
    let Some(c) = cycles.first() else {
        return Ok(());
    };
    let deg: Vec<f64> = c.phi.iter().map(|p| p.to_degrees()).collect();
    let um = |v: &[f64]| v.iter().map(|x| x * 1e6).collect::<Vec<f64>>();
    let (te, loaded) = (um(&c.te), um(&c.loaded));
    let k: Vec<f64> = c.k.iter().map(|x| x * 1e-6).collect();
    let te_label = "unloaded TE [µm]".to_string();
    let loaded_label = format!("loaded TE at {:.0} N [µm]", c.load);
    let panels = [
        Panel {
            y_label: &te_label,
            y: &te,
        },
        Panel {
            y_label: &loaded_label,
            y: &loaded,
        },
        Panel {
            y_label: "mesh stiffness [N/µm]",
            y: &k,
        },
    ];
    stacked_plot(
        path,
        "Excitation descriptor over one mesh cycle",
        "mesh phase [deg]",
        &deg,
        &panels,
    )
}
