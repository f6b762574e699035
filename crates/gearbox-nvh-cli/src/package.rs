//! Writing a `.fmu`: modelDescription.xml generated from code, the shared library, the model
//! file in resources/, documentation/index.html and the licences of the compiled-in crates.

use gearbox_nvh::model::Model;
use gearbox_nvh_fmu::description::{self, LOG_CATEGORIES, MAX_OUTPUT_DERIVATIVE_ORDER};
use gearbox_nvh_fmu::uri::MODEL_FILE;
use gearbox_nvh_fmu::variables::{Causality, VariableTable};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// File name of the cdylib cargo builds.
pub const LIBRARY_FILE: &str = "libgearbox_nvh_fmu.so";

/// What goes into an FMU.
pub struct FmuContents<'a> {
    pub model: &'a Model,
    /// The model file text shipped in resources/model.json (read back at instantiation).
    pub model_json: &'a str,
    /// The directory of the model file: its superelement files are read from there and
    /// shipped under resources/ at the same relative paths (`None`: the working directory).
    pub model_dir: Option<&'a Path>,
    /// The shared library to ship as binaries/linux64/<modelIdentifier>.so.
    pub library: &'a Path,
    /// Licence files of the compiled-in crates; `None` skips them (tests).
    pub licenses: Option<Vec<LicenseEntry>>,
    /// An excitation descriptor for the first mesh, shipped as `resources/<name>` (name one of
    /// [`gearbox_nvh_fmu::instance::EXCITATION_FILES`]: `excitation.json` or `excitation.csv`): the text
    /// and the name. Check it with [`check_excitation`] first.
    pub excitation: Option<(&'a str, &'a [u8])>,
}

/// Load a descriptor file with the loader (refusing with its message naming the row or field)
/// and check it against the model's first mesh; returns the `resources/` file name it is
/// shipped under and its bytes.
pub fn check_excitation(model: &Model, path: &Path) -> Result<(&'static str, Vec<u8>), String> {
    let d = gearbox_nvh::excitation::Descriptor::load(path).map_err(|e| e.to_string())?;
    let mesh = model
        .spec()
        .meshes
        .first()
        .ok_or("the model has no mesh to apply an excitation descriptor to")?;
    gearbox_nvh::excitation::Excitation::from_descriptor(mesh, &d)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let csv = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let name = gearbox_nvh_fmu::instance::EXCITATION_FILES[usize::from(csv)];
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((name, bytes))
}

/// One crate compiled into the binary and its licence texts.
#[derive(Debug, Clone)]
pub struct LicenseEntry {
    pub name: String,
    pub version: String,
    pub license: String,
    /// (file name, text)
    pub files: Vec<(String, Vec<u8>)>,
}

/// Write the FMU to `out`.
/// The FMI 2.0 Co-Simulation functions a shipped library must export (those every master calls).
pub const REQUIRED_EXPORTS: [&str; 14] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2SetReal",
    "fmi2DoStep",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
];

/// The largest library file read, bytes.
const MAX_LIBRARY_BYTES: u64 = 512 << 20;

/// What [`check_library`] found: the newest glibc symbol version the library needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LibraryCheck {
    pub glibc: Option<(u32, u32)>,
}

/// The library at `path` must be an ELF shared object that exports [`REQUIRED_EXPORTS`];
/// otherwise an error naming the file and what is wrong. Read, never loaded.
pub fn check_library(path: &Path) -> Result<LibraryCheck, String> {
    let name = path.display();
    let len = std::fs::metadata(path)
        .map_err(|e| format!("cannot read the FMU library {name}: {e}"))?
        .len();
    if len > MAX_LIBRARY_BYTES {
        return Err(format!(
            "the FMU library {name} has {len} bytes, more than {} MiB: not a build of this crate",
            MAX_LIBRARY_BYTES >> 20
        ));
    }
    let data =
        std::fs::read(path).map_err(|e| format!("cannot read the FMU library {name}: {e}"))?;
    use object::{Object, ObjectKind};
    let file = object::File::parse(&*data)
        .map_err(|e| format!("the FMU library {name} is not an ELF shared object ({e})"))?;
    if file.format() != object::BinaryFormat::Elf || file.kind() != ObjectKind::Dynamic {
        return Err(format!(
            "the FMU library {name} is not an ELF shared object (a {:?} {:?} file)",
            file.format(),
            file.kind()
        ));
    }
    let exports = file
        .exports()
        .map_err(|e| format!("the FMU library {name}: its exports cannot be read ({e})"))?;
    let names: std::collections::HashSet<&[u8]> = exports.iter().map(|e| e.name()).collect();
    let missing: Vec<&str> = REQUIRED_EXPORTS
        .iter()
        .copied()
        .filter(|f| !names.contains(f.as_bytes()))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "the FMU library {name} does not export the FMI 2.0 functions {} (it is not libgearbox_nvh_fmu.so)",
            missing.join(", ")
        ));
    }
    Ok(LibraryCheck {
        glibc: required_glibc(&data),
    })
}

/// The newest `GLIBC_2.N` symbol version named in the library (its version requirements).
fn required_glibc(data: &[u8]) -> Option<(u32, u32)> {
    const TAG: &[u8] = b"GLIBC_2.";
    data.windows(TAG.len())
        .enumerate()
        .filter(|(_, w)| *w == TAG)
        .filter_map(|(i, _)| {
            let digits: String = data[i + TAG.len()..]
                .iter()
                .take_while(|b| b.is_ascii_digit())
                .map(|&b| b as char)
                .collect();
            digits.parse().ok().map(|minor| (2, minor))
        })
        .max()
}

pub fn write_fmu(c: &FmuContents, out: &Path) -> Result<(), String> {
    check_library(c.library)?;
    let reparsed =
        Model::from_json_in(c.model_json, "model file", c.model_dir).map_err(|e| e.to_string())?;
    if &reparsed != c.model {
        return Err("the model file text does not describe the model being packaged".into());
    }
    let id = &c.model.spec().name;
    let lib = std::fs::read(c.library)
        .map_err(|e| format!("cannot read the FMU library {}: {e}", c.library.display()))?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let file =
        std::fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(file);
    let opts = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let add = |zip: &mut ZipWriter<std::fs::File>,
               name: &str,
               data: &[u8],
               mode: u32|
     -> Result<(), String> {
        zip.start_file(name, opts.unix_permissions(mode))
            .map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())
    };
    add(
        &mut zip,
        "modelDescription.xml",
        description::model_description(c.model).as_bytes(),
        0o644,
    )?;
    add(&mut zip, &format!("binaries/linux64/{id}.so"), &lib, 0o755)?;
    add(
        &mut zip,
        &format!("resources/{MODEL_FILE}"),
        c.model_json.as_bytes(),
        0o644,
    )?;
    for (name, data) in superelement_resources(c.model_json, c.model_dir)? {
        add(&mut zip, &format!("resources/{name}"), &data, 0o644)?;
    }
    if let Some((name, data)) = c.excitation {
        if !gearbox_nvh_fmu::instance::EXCITATION_FILES.contains(&name) {
            return Err(format!(
                "excitation resource name {name:?} is not one of {:?}",
                gearbox_nvh_fmu::instance::EXCITATION_FILES
            ));
        }
        add(&mut zip, &format!("resources/{name}"), data, 0o644)?;
    }
    add(
        &mut zip,
        "documentation/index.html",
        documentation_with(c.model, c.excitation.map(|e| e.0)).as_bytes(),
        0o644,
    )?;
    if let Some(lic) = &c.licenses {
        add(
            &mut zip,
            "documentation/licenses/README.txt",
            license_index(lic).as_bytes(),
            0o644,
        )?;
        for e in lic {
            for (f, text) in &e.files {
                add(
                    &mut zip,
                    &format!("documentation/licenses/{}-{}/{f}", e.name, e.version),
                    text,
                    0o644,
                )?;
            }
        }
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// The superelement files of a model text with their bytes, by their relative paths: each must
/// stay inside the model file's directory (relative, no `..`), as it does inside resources/.
fn superelement_resources(
    model_json: &str,
    dir: Option<&Path>,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = Vec::new();
    for (se, f) in gearbox_nvh::superelement::attach::referenced_files(model_json) {
        let inside = Path::new(&f)
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside || f.contains('\\') {
            return Err(format!("`{se}`: the file `{f}` must be a relative path below the model file's directory (no `..`, not absolute) to be shipped in the FMU's resources"));
        }
        if f == MODEL_FILE || gearbox_nvh_fmu::instance::EXCITATION_FILES.contains(&f.as_str()) {
            return Err(format!(
                "`{se}`: the file name `{f}` is reserved in resources/"
            ));
        }
        let path = dir.map_or_else(|| PathBuf::from(&f), |d| d.join(&f));
        let data = std::fs::read(&path).map_err(|e| format!("`{se}`: {}: {e}", path.display()))?;
        out.push((f, data));
    }
    Ok(out)
}

fn license_index(lic: &[LicenseEntry]) -> String {
    let mut s = String::from(
        "Crates linked into binaries/linux64/*.so: the normal dependencies of the gearbox-nvh-fmu\n\
         crate for x86_64-unknown-linux-gnu, from `cargo metadata` (procedural macros, which run only\n\
         in the compiler, are left out), with the licence files each crate ships. The Rust standard\n\
         library (MIT OR Apache-2.0) is compiled in as well: see rust-std-toolchain/.\n\n",
    );
    for e in lic {
        let note = if e.files.is_empty() {
            " (the crate ships no licence file; the licence declared in its Cargo.toml applies)"
        } else {
            ""
        };
        s.push_str(&format!(
            "{}-{}\t{}\t{} file(s){note}\n",
            e.name,
            e.version,
            e.license,
            e.files.len()
        ));
    }
    s
}

/// The crate whose cdylib is the FMU's binary: its normal dependencies are exactly what the
/// binary links (the CLI's own dependencies, clap or plotters, are not among them).
pub const FMU_PACKAGE: &str = "gearbox-nvh-fmu";

/// The licences of the crates compiled into the FMU library: the normal dependencies of
/// [`FMU_PACKAGE`] in `cargo metadata` of the workspace at `manifest_dir` (the build tree the
/// packager was compiled from), plus the Rust standard library's from the toolchain.
pub fn collect_licenses(manifest_dir: &Path) -> Result<Vec<LicenseEntry>, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--filter-platform",
            "x86_64-unknown-linux-gnu",
            "--manifest-path",
        ])
        .arg(manifest_dir.join("Cargo.toml"))
        .output()
        .map_err(|e| format!("cannot run `{cargo} metadata`: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`cargo metadata` failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())?;
    let root = meta["packages"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|p| p["name"].as_str() == Some(FMU_PACKAGE))
        .and_then(|p| p["id"].as_str())
        .ok_or_else(|| format!("cargo metadata: no package {FMU_PACKAGE}"))?
        .to_string();
    let nodes = meta["resolve"]["nodes"]
        .as_array()
        .ok_or("cargo metadata: no resolve graph")?;
    let node = |id: &str| nodes.iter().find(|n| n["id"].as_str() == Some(id));
    // Procedural macros (serde_derive, ...) run in the compiler and are not linked.
    let proc_macro = |id: &str| {
        meta["packages"].as_array().into_iter().flatten().any(|p| {
            p["id"].as_str() == Some(id)
                && p["targets"].as_array().into_iter().flatten().any(|t| {
                    t["kind"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .any(|k| k == "proc-macro")
                })
        })
    };
    // Walk normal (non-dev, non-build) dependencies from the root.
    let mut seen: Vec<String> = Vec::new();
    let mut todo = vec![root.clone()];
    while let Some(id) = todo.pop() {
        let Some(n) = node(&id) else { continue };
        for d in n["deps"].as_array().into_iter().flatten() {
            let normal = d["dep_kinds"]
                .as_array()
                .into_iter()
                .flatten()
                .any(|k| k["kind"].is_null());
            let pkg = d["pkg"].as_str().unwrap_or_default().to_string();
            if normal && !proc_macro(&pkg) && !seen.contains(&pkg) {
                seen.push(pkg.clone());
                todo.push(pkg);
            }
        }
    }
    let packages = meta["packages"]
        .as_array()
        .ok_or("cargo metadata: no packages")?;
    let mut entries = Vec::new();
    for p in packages {
        let id = p["id"].as_str().unwrap_or_default();
        if !seen.iter().any(|s| s == id) {
            continue;
        }
        let dir = PathBuf::from(p["manifest_path"].as_str().unwrap_or_default());
        let dir = dir.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut files = Vec::new();
        if let Ok(rd) = std::fs::read_dir(&dir) {
            let mut names: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
            names.sort();
            for f in names {
                let name = f
                    .file_name()
                    .and_then(|n| n.to_str())
                    .unwrap_or_default()
                    .to_string();
                let up = name.to_ascii_uppercase();
                if f.is_file()
                    && (up.starts_with("LICENSE")
                        || up.starts_with("LICENCE")
                        || up.starts_with("COPYING")
                        || up.starts_with("NOTICE")
                        || up.starts_with("COPYRIGHT"))
                {
                    if let Ok(t) = std::fs::read(&f) {
                        files.push((name, t));
                    }
                }
            }
        }
        entries.push(LicenseEntry {
            name: p["name"].as_str().unwrap_or_default().to_string(),
            version: p["version"].as_str().unwrap_or_default().to_string(),
            license: p["license"]
                .as_str()
                .unwrap_or("(not declared; see files)")
                .to_string(),
            files,
        });
    }
    entries.sort_by(|a, b| (&a.name, &a.version).cmp(&(&b.name, &b.version)));
    // The Rust standard library.
    let mut std_files = Vec::new();
    if let Ok(o) = Command::new("rustc").args(["--print", "sysroot"]).output() {
        let root = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim().to_string())
            .join("share/doc/rust");
        for (src, name) in [
            ("COPYRIGHT-library.html", "COPYRIGHT-library.html"),
            ("licenses/MIT.txt", "LICENSE-MIT"),
            ("licenses/Apache-2.0.txt", "LICENSE-APACHE"),
        ] {
            if let Ok(t) = std::fs::read(root.join(src)) {
                std_files.push((name.to_string(), t));
            }
        }
    }
    entries.push(LicenseEntry {
        name: "rust-std".into(),
        version: "toolchain".into(),
        license: "MIT OR Apache-2.0".into(),
        files: std_files,
    });
    Ok(entries)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// documentation/index.html: the variable table, the equations and the FMU's behaviour.
pub fn documentation(model: &Model) -> String {
    documentation_with(model, None)
}

/// The documentation page of an FMU that ships the descriptor `resources/<excitation>`.
pub fn documentation_with(model: &Model, excitation: Option<&str>) -> String {
    let spec = model.spec();
    let table = VariableTable::new(model);
    let guid = description::guid(model, &table);
    let mut h = String::new();
    h.push_str(&format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0} FMU</title>\n\
         <style>body{{font-family:sans-serif;max-width:70em;margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px;font-size:90%}}pre{{background:#f4f4f4;padding:6px}}</style></head><body>\n\
         <h1>{0}: FMI 2.0 Co-Simulation FMU (GearboxNVH {1})</h1>\n<p>{2}</p>\n<p>GUID {3}. Generated from the model file in <code>resources/{4}</code>; \
         the modelDescription and this page come from the same variable table.</p>\n",
        esc(&spec.name),
        env!("CARGO_PKG_VERSION"),
        esc(&spec.description),
        esc(&guid),
        MODEL_FILE
    ));
    h.push_str("<h2>Variables</h2>\n<table><tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n");
    for v in &table.vars {
        h.push_str(&format!(
            "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.vr,
            esc(&v.name),
            v.causality.as_str(),
            v.variability.as_str(),
            v.ty.as_str(),
            esc(v.unit),
            v.start.map(description::real_str).unwrap_or_default(),
            esc(&v.description)
        ));
    }
    h.push_str("</table>\n");
    let n_out = table
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .count();
    h.push_str(&format!(
        "<p>{} variables, {} outputs.</p>\n",
        table.vars.len(),
        n_out
    ));
    h.push_str(EQUATIONS);
    h.push_str(&excitation_section(model, excitation));
    h.push_str(&format!(
        "<h2>Behaviour</h2>\n<ul>\n\
<li>Capabilities: variable communication step size; get, set and serialize FMU state (explicit versioned byte format, checked against the GUID); input interpolation through <code>fmi2SetRealInputDerivatives</code> (orders 1 and 2, inputs only; a new value of an input clears its derivatives until they are set again); output derivatives up to order {MAX_OUTPUT_DERIVATIVE_ORDER}: exact where they follow from the state (displacements, velocities, mesh compression), other Real outputs give the backward difference over the last communication step (0 before the first step); no directional derivatives.</li>\n\
<li>Model: read at <code>fmi2Instantiate</code> from <code>resources/{MODEL_FILE}</code> through <code>fmuResourceLocation</code> (file URIs <code>file:///</code>, <code>file:/</code>, <code>file://localhost/</code>, percent-encoded or raw spaces, or a plain absolute path). A null or empty location runs the built-in benchmark; the GUID passed by the master must equal the GUID of the model found.</li>\n\
<li>State machine as FMI 2.0 section 4.2.4. A call that is illegal in the current state, or has a bad argument (null pointer, unknown value reference, wrong type, NaN or infinite value, write to a fixed parameter after initialization, output written) returns <code>fmi2Error</code> with a message naming the call and the cause, and has no effect: the instance stays in its state and remains usable. An internal error (panic) returns <code>fmi2Fatal</code>.</li>\n\
<li>Inputs and parameters may be set before <code>fmi2SetupExperiment</code> and in initialization mode; after <code>fmi2ExitInitializationMode</code> only inputs can be changed. Parameters are checked as a whole model when the simulator is built (exit of initialization mode, or reading an output in initialization mode); invalid values give <code>fmi2Error</code> naming the field, and the instance stays in initialization mode.</li>\n\
<li>Solver (<code>sol_method</code>): 0 explicit DOP853 with event location at every contact change (default, any model); 1 implicit TR-BDF2 for stiff models; 2 exponential integrator for linear time-invariant models (no backlash, constant mesh stiffness, linear bearings, speed drive), exact for the structure, the excitation sampled at six Gauss nodes per step of <code>sol_max_step</code>; a model it cannot take is refused at <code>fmi2ExitInitializationMode</code> with the reason. With <code>sol_method = 2</code> and <code>sol_max_step = 1e-4</code> the benchmark runs about 60 times faster than real time at a 1e-4 s communication step. The run starts from the static equilibrium under the inputs set before <code>fmi2ExitInitializationMode</code>.</li>\n\
<li>Modal coordinates (<code>sol_modal_cutoff</code>, Hz; 0 by default): above 0 the transient integrates the modes of the linearized model below the cut-off and the static corrections of every loaded direction instead of every coordinate, with the meshes and nonlinear bearings unchanged; for large superelements. Every output is recovered as before; <code>sol_modal_truncation</code> reports the basis' truncation measure (keep it below 0.01).</li>\n\
<li><code>fmi2SetupExperiment</code>: a defined tolerance sets <code>sol_rtol</code> unless the master set <code>sol_rtol</code> itself; a defined stop time is enforced.</li>\n\
<li><code>fmi2DoStep</code>: any step size &gt; 0. <code>currentCommunicationPoint</code> is compared with the FMU's time with the tolerance <code>1e-9*max(|t|,|tc|) + 1e-3*h</code>; within it the FMU re-synchronises (the step ends at exactly <code>tc + h</code>), beyond it the call returns <code>fmi2Error</code>. A solver failure returns <code>fmi2Discard</code>; the instance is then in StepFailed, <code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> gives the time the solver reached and <code>fmi2GetBooleanStatus(fmi2Terminated)</code> is true. Steps are synchronous: <code>fmi2CancelStep</code> is never legal and <code>fmi2GetStatus(fmi2DoStepStatus)</code> returns the last step's status.</li>\n\
<li>Logging: categories {}. Errors and fatal errors are always reported; the other categories follow <code>fmi2SetDebugLogging</code> (no categories = all) and <code>loggingOn</code> of <code>fmi2Instantiate</code>. Messages are passed as <code>\"%s\"</code> plus the text, with the master's componentEnvironment and the instance name. <code>logCalls</code> logs every call after it ran with its arguments and returned status, e.g. <code>fmi2DoStep(currentCommunicationPoint=0.0, communicationStepSize=0.0001, noSetFMUStatePriorToCurrentPoint=1) -&gt; fmi2OK</code>; getters show the values they returned.</li>\n\
<li>Memory: <code>canNotUseMemoryManagementFunctions=\"true\"</code>; the master's allocator is never used. No global state, threads or thread-local destructors: instances are independent and may be used from different threads (one thread per instance at a time).</li>\n</ul>\n</body></html>\n",
        LOG_CATEGORIES.iter().map(|c| format!("<code>{}</code> ({})", c.0, esc(c.1))).collect::<Vec<_>>().join(", ")
    ));
    h
}

fn excitation_section(model: &Model, excitation: Option<&str>) -> String {
    let first = model
        .spec()
        .meshes
        .first()
        .map_or("gr".to_string(), |m| m.name.clone());
    let packaged = match excitation {
        Some(f) => format!(
            "This FMU ships the descriptor <code>resources/{}</code> for mesh <code>{}</code>.",
            esc(f),
            esc(&first)
        ),
        None => "This FMU ships no descriptor.".to_string(),
    };
    format!("<h2>Mesh excitation source</h2>\n<p>{packaged} A descriptor (docs/excitation.md: LTCA or measured TE and \
mesh stiffness over one mesh cycle, optionally at several loads, tooth-indexed errors, runout) is packaged with \
<code>gearbox-nvh package MODEL.json --excitation FILE</code> (for the first mesh) or named at instantiation by the String \
parameter <code>&lt;mesh&gt;_excitation_file</code>: a relative path is resolved against the resources directory; \
empty means the packaged descriptor (first mesh only). The file is read when the simulator is built \
(<code>fmi2ExitInitializationMode</code>); a missing or malformed file returns <code>fmi2Error</code> with the file and the \
loader's reason (row or field), and the instance stays in initialization mode, where the parameter can be corrected.</p>\n\
<p><code>&lt;mesh&gt;_excitation_source</code> (Integer, fixed) selects the source of <code>e</code> and <code>k_m</code>:</p>\n\
<table><tr><th>value</th><th>e</th><th>k_m</th></tr>\n\
<tr><td>-1 (default)</td><td colspan=2>1 when a descriptor is present (packaged or named), else 0</td></tr>\n\
<tr><td>0 Fourier</td><td><code>e0 + sum E_h cos(h phi + psi_h)</code> (the Fourier parameters <code>&lt;mesh&gt;_te_*</code>)</td><td><code>k_bar (1 + sum kappa_h cos(h phi + chi_h))</code></td></tr>\n\
<tr><td>1 table</td><td>descriptor TE spline in phi, linear in the mesh load, plus tooth-indexed errors and runout</td><td>descriptor stiffness spline</td></tr>\n\
<tr><td>2 streamed</td><td>0 (only <code>te_ext</code>)</td><td><code>&lt;mesh&gt;_km_ext</code></td></tr>\n</table>\n\
<p>Precedence: <code>&lt;mesh&gt;_te_ext</code> is added to <code>e</code> in every mode. <code>&lt;mesh&gt;_km_ext</code> is used \
only in the streamed mode, or when <code>&lt;mesh&gt;_km_source = 1</code> (the model file's <code>stiffness_source: external</code>, \
which replaces only the stiffness and keeps the Fourier or table TE). Mesh damping: the model file's explicit <code>damping</code>, \
else the descriptor's <code>mesh_damping</code> (table mode), else <code>beta k_bar</code>. Streamed values between communication \
points follow <code>u(t) = u0 + u1 (t - t0) + u2 (t - t0)^2 / 2</code> with the derivatives of <code>fmi2SetRealInputDerivatives</code>.</p>\n")
}

const EQUATIONS: &str = "<h2>Equations</h2>\n<pre>\n\
M q'' + C q' + K_s q = -G^T F_m + F_ext(t)\n\n\
delta = G q                                  mesh compression (output &lt;mesh&gt;_dte)\n\
phi   = z_p * theta_p                        mesh phase; theta_p integrates the input op_speed\n\
e(phi)   = e0 + sum_h E_h cos(h*phi + psi_h) + &lt;mesh&gt;_te_ext\n\
k_m(phi) = k_bar * (1 + sum_h kappa_h cos(h*phi + chi_h))   (or &lt;mesh&gt;_km_ext when selected)\n\
x = delta - e(phi)                           relative mesh displacement\n\
g(x) = x (x &gt; 0), 0 (-b &lt;= x &lt;= 0), x + b (x &lt; -b)          backlash b = &lt;mesh&gt;_backlash\n\
F_m = k_m(phi) g(x) + c_m g'(x) x'           contact cannot pull (damping part clipped)\n\
F_ext = G^T (F0 + F_amp cos(order*phi + phase))     F0 = op_mesh_load, F_amp = &lt;mesh&gt;_force_amp\n\
E = 1/2 q'^T M q' + 1/2 q^T K_s q + 1/2 k_m g(x)^2 ; sol_energy_residual = E(t) - E(0) - integral of the powers\n\
p(t) = rho S a_rad(t - r/c) / (2 pi r)       receiver pressure ac_p; ac_spl_fast: exponential 'fast' level (tau = 0.125 s)\n\
C = alpha M + beta K_s (+ dampers),  c_m = beta k_bar unless given\n\
</pre>\n<p>Contact changes (entering or leaving either flank) are located by the solver and counted in \
<code>&lt;mesh&gt;_contact_events</code>; <code>&lt;mesh&gt;_contact</code> is 1 on the drive flank, 0 in free flight, -1 on the back flank.</p>\n";
