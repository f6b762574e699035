//! The `gearbox-nvh` command line: one file per subcommand, shared model loading, manifests
//! and plots.

pub mod benchmark;
pub mod campbell;
pub mod excitation;
pub mod levels;
pub mod manifest;
pub mod modes;
pub mod montecarlo;
pub mod operating;
pub mod package;
pub mod plot;
pub mod simulate;
pub mod sweep;

use clap::{Parser, Subcommand};
use gearbox_nvh::model::{Model, BENCHMARK_JSON};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "gearbox-nvh",
    version,
    about = "Gearbox NVH: linear analyses, transient simulation and FMU packaging"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Reproduce the seed benchmark table (docs/model.md section 1); exit code 1 if a row fails.
    Benchmark(benchmark::BenchmarkArgs),
    /// Undamped natural frequencies, modal damping ratios and mass-normalised shapes.
    Modes(modes::ModesArgs),
    /// Static operating point: shaft speeds, mesh and bearing forces, load shares, balance.
    Static(operating::StaticArgs),
    /// Order-tracked speed sweep of the receiver level with refined peaks.
    Sweep(sweep::SweepArgs),
    /// Seeded Monte Carlo propagation of relative parameter scatter.
    Montecarlo(montecarlo::MonteCarloArgs),
    /// Nonlinear transient simulation (contact loss, impacts, run-ups) to CSV and plots.
    Simulate(simulate::SimulateArgs),
    /// Write an FMI 2.0 Co-Simulation FMU for a model file (default: the benchmark).
    Package(package::PackageArgs),
    /// Campbell diagram: natural frequencies against speed with the excitation orders, and
    /// their crossings.
    Campbell(campbell::CampbellArgs),
    /// Excitation descriptors (LTCA or measured TE and mesh stiffness): `check FILE`.
    #[command(subcommand)]
    Excitation(excitation::ExcitationCommand),
    /// Octave or one-third-octave band levels, dB(Z) and dB(A) of a transient CSV's pressure.
    Levels(levels::LevelsArgs),
}

/// Run the parsed command; the error text is printed by `main`.
pub fn run(cli: Cli) -> Result<(), String> {
    match &cli.command {
        Command::Benchmark(a) => benchmark::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Static(a) => operating::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Package(a) => package::run(a),
        Command::Levels(a) => levels::run(a),
        Command::Campbell(a) => campbell::run(a),
        Command::Excitation(c) => excitation::run(c),
    }
}

/// A loaded model and where it came from, for manifests.
pub struct LoadedModel {
    pub model: Model,
    /// The file path, or `<built-in benchmark>`.
    pub source: String,
    pub sha256: String,
    /// The files the model reads besides itself (a superelement's matrices and maps): path as
    /// written in the model, SHA-256.
    pub files: Vec<(String, String)>,
}

/// The superelement files of a model text and their SHA-256 (read relative to `dir`); empty
/// for a text that is not a generic model file (a drivetrain).
fn input_files(text: &str, dir: Option<&Path>) -> Result<Vec<(String, String)>, String> {
    gearbox_nvh::superelement::attach::referenced_files(text)
        .into_iter()
        .map(|(se, f)| {
            let path = dir.map_or_else(|| PathBuf::from(&f), |d| d.join(&f));
            let bytes = std::fs::read(&path).map_err(|e| {
                format!(
                    "superelement `{se}`: {}: cannot be read: {e}",
                    path.display()
                )
            })?;
            Ok((f, sha256_hex(&bytes)))
        })
        .collect()
}

/// Load the named model file, or the built-in benchmark when none is named.
pub fn load_model(path: Option<&Path>) -> Result<LoadedModel, String> {
    match path {
        None => Ok(LoadedModel {
            model: Model::benchmark(),
            source: "<built-in benchmark>".into(),
            sha256: sha256_hex(BENCHMARK_JSON.as_bytes()),
            files: Vec::new(),
        }),
        Some(p) => {
            let bytes = std::fs::read(p)
                .map_err(|e| format!("model file `{}`: cannot be read: {e}", p.display()))?;
            let text = String::from_utf8(bytes.clone())
                .map_err(|_| format!("model file `{}`: not UTF-8 text", p.display()))?;
            let model = Model::from_json_in(&text, &p.display().to_string(), p.parent())
                .map_err(|e| e.to_string())?;
            Ok(LoadedModel {
                model,
                source: p.display().to_string(),
                sha256: sha256_hex(&bytes),
                files: input_files(&text, p.parent())?,
            })
        }
    }
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Create the parent directory of an output file.
pub fn prepare_output(path: &Path) -> Result<PathBuf, String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create directory `{}`: {e}", dir.display()))?;
    }
    Ok(path.to_path_buf())
}

pub fn write_file(path: &Path, contents: &str) -> Result<(), String> {
    prepare_output(path)?;
    std::fs::write(path, contents).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}
