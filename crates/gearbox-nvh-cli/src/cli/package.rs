//! `gearbox-nvh package [MODEL.json] [-o OUT.fmu] [--library PATH]`: write an FMI 2.0
//! Co-Simulation FMU for a model file (the built-in benchmark when none is named).
//!
//! The shared library is the crate's cdylib, `libgearbox_nvh_fmu.so`. Without `--library` it is
//! the newest of the copies next to the running executable, in its `deps/` subdirectory and in
//! `target/x86_64-unknown-linux-gnu/release/` (cargo puts the first two into `target/release/`, so
//! `cargo build --release && target/release/gearbox-nvh package` works).
//! For the glibc 2.17 baseline, build it with
//! `cargo zigbuild --release --lib --target x86_64-unknown-linux-gnu.2.17` and pass
//! `--library target/x86_64-unknown-linux-gnu/release/libgearbox_nvh_fmu.so` (see ci/build-fmu.sh).
//! `--excitation FILE` ships an excitation descriptor (JSON or CSV, docs/excitation.md) for the
//! first mesh as `resources/excitation.json` (or `.csv`); it is loaded and checked first, and a
//! malformed file is refused with the loader's message naming the row or field.
//! The default output is `target/fmu/<modelIdentifier>.fmu` relative to the current directory.

use super::load_model;
use crate::package::{check_excitation, collect_licenses, write_fmu, FmuContents, LIBRARY_FILE};
use clap::Args;
use gearbox_nvh::model::BENCHMARK_JSON;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct PackageArgs {
    /// Model file to package (default: the built-in benchmark).
    #[arg(value_name = "MODEL.json")]
    pub model: Option<PathBuf>,
    /// Output FMU (default: target/fmu/<modelIdentifier>.fmu).
    #[arg(short = 'o', long = "output", value_name = "OUT.fmu")]
    pub output: Option<PathBuf>,
    /// The cdylib to ship (default: libgearbox_nvh_fmu.so next to this executable).
    #[arg(long, value_name = "PATH")]
    pub library: Option<PathBuf>,
    /// Excitation descriptor (JSON or CSV) for the first mesh, shipped in resources/ and used
    /// by default (`<mesh>_excitation_source = -1`).
    #[arg(long, value_name = "FILE")]
    pub excitation: Option<PathBuf>,
    /// Skip collecting crate licences with `cargo metadata` (documentation/licenses/ then only
    /// holds a note saying so).
    #[arg(long)]
    pub no_licenses: bool,
    /// Instead of one FMU, write the FMI cross-check tree (benchmark, backlash, run-up FMUs with
    /// `_ref.csv`, `_ref.opt`, `_in.csv`) under DIR/fmus/2.0/cs/linux64/GearboxNVH/<version>/.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["model", "output", "excitation"])]
    pub cross_check: Option<PathBuf>,
}

/// The newest `libgearbox_nvh_fmu.so` next to the executable, in its `deps/` directory (`cargo build`
/// refreshes the first, `cargo test` only the second) or in the cargo-zigbuild output
/// `target/x86_64-unknown-linux-gnu/release/` (the glibc-2.17 build); for an installed
/// executable (`cargo install --path`, in `~/.cargo/bin`), the same places in the source tree
/// it was built from.
fn default_library() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate the executable: {e}"))?;
    let dir = exe.parent().ok_or("executable has no directory")?;
    let tree = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target/release"));
    // target/x86_64-unknown-linux-gnu/release/: the glibc-2.17 build of ci/build-fmu.sh
    let zig = |release: &Path| {
        release.parent().map(|t| {
            t.join("x86_64-unknown-linux-gnu")
                .join("release")
                .join(LIBRARY_FILE)
        })
    };
    let newest = [dir, tree]
        .into_iter()
        .flat_map(|d| {
            [
                Some(d.join(LIBRARY_FILE)),
                Some(d.join("deps").join(LIBRARY_FILE)),
                zig(d),
            ]
        })
        .flatten()
        .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
        .max_by_key(|(t, _)| *t);
    match newest {
        Some((_, p)) => Ok(p),
        None => Err(format!(
            "{LIBRARY_FILE} not found next to {} nor in {} (build it with `cargo build --release -p gearbox-nvh-fmu`, or the portable one with `bash ci/build-fmu.sh`, or pass --library)",
            exe.display(),
            tree.display()
        )),
    }
}

/// The portable FMU needs glibc 2.17 at most; a library built against this machine's newer glibc
/// will not load on older Linux masters: say so, and how to build the portable one.
fn portability_note(library: &Path) {
    if let Ok(crate::package::LibraryCheck {
        glibc: Some((2, minor)),
    }) = crate::package::check_library(library)
    {
        if minor > 17 {
            eprintln!(
                "note: {} needs glibc 2.{minor}: the FMU loads only on Linux with glibc 2.{minor} or newer. For the portable FMU (glibc 2.17) build the library with `bash ci/build-fmu.sh` (cargo-zigbuild) and package that one.",
                library.display()
            );
        }
    }
}

pub fn run(a: &PackageArgs) -> Result<(), String> {
    if let Some(dir) = &a.cross_check {
        let library = match &a.library {
            Some(l) => l.clone(),
            None => default_library()?,
        };
        for d in crate::crosscheck::export(dir, &library)? {
            println!("{}", d.display());
        }
        return Ok(());
    }
    let loaded = load_model(a.model.as_deref())?;
    let text = match &a.model {
        Some(p) => std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
        None => BENCHMARK_JSON.to_string(),
    };
    let excitation = match &a.excitation {
        Some(p) => Some(
            check_excitation(&loaded.model, p)
                .map_err(|e| format!("--excitation {}: {e}", p.display()))?,
        ),
        None => None,
    };
    let library = match &a.library {
        Some(l) => l.clone(),
        None => default_library()?,
    };
    let id = loaded.model.spec().name.clone();
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| Path::new("target").join("fmu").join(format!("{id}.fmu")));
    let licenses = if a.no_licenses {
        None
    } else {
        Some(collect_licenses(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))).map_err(|e| {
            format!("collecting the licences of the compiled-in crates: {e} (use --no-licenses to skip)")
        })?)
    };
    write_fmu(
        &FmuContents {
            model: &loaded.model,
            model_json: &text,
            model_dir: a.model.as_deref().and_then(Path::parent),
            library: &library,
            licenses,
            excitation: excitation.as_ref().map(|(n, b)| (*n, b.as_slice())),
        },
        &out,
    )?;
    println!(
        "{} (model {}, library {})",
        out.display(),
        loaded.source,
        library.display()
    );
    portability_note(&library);
    Ok(())
}
