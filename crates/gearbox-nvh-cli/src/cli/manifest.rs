//! Traceability (seed section 7): every command that writes results writes a manifest beside
//! them with the crate version, git revision, model hash, all parameters, seed, time and status.

use super::{write_file, LoadedModel};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Git revision the binary was built from (`unknown` outside a git checkout).
pub const GIT_REVISION: &str = env!("GEARBOX_NVH_GIT_REVISION");

/// Path of the manifest for a result file: `<result>.manifest.json`.
pub fn manifest_path(result: &Path) -> PathBuf {
    let mut s = result.as_os_str().to_owned();
    s.push(".manifest.json");
    PathBuf::from(s)
}

/// Everything a manifest records besides the common header.
pub struct RunRecord<'a> {
    pub command: &'a str,
    pub model: &'a LoadedModel,
    pub parameters: Value,
    pub seed: Option<u64>,
    pub status: &'a str,
    pub outputs: Vec<&'a Path>,
}

pub fn manifest_json(rec: &RunRecord) -> Value {
    let model_parameters: serde_json::Map<String, Value> =
        gearbox_nvh::model::params::parameters(rec.model.model.spec())
            .iter()
            .map(|p| {
                let v = gearbox_nvh::model::params::get(rec.model.model.spec(), p.target);
                (p.name.clone(), json!(v))
            })
            .collect();
    json!({
        "tool": "gearbox-nvh",
        "command": rec.command,
        "crate_version": env!("CARGO_PKG_VERSION"),
        "git_revision": GIT_REVISION,
        "model": {
            "source": rec.model.source,
            "name": rec.model.model.spec().name,
            "sha256": rec.model.sha256,
            "files": rec.model.files.iter().map(|(path, sha)| json!({"path": path, "sha256": sha})).collect::<Vec<_>>(),
            "parameters": model_parameters,
        },
        "parameters": rec.parameters,
        "seed": rec.seed,
        "timestamp": humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
        "status": rec.status,
        "outputs": rec.outputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    })
}

/// Write the manifest beside `result`.
/// Write `value` as pretty JSON to `path` and the manifest of a parameterless run beside it.
pub fn write_json_result(
    path: &Path,
    value: &Value,
    command: &str,
    model: &LoadedModel,
) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    write_file(path, &text)?;
    let rec = RunRecord {
        command,
        model,
        parameters: serde_json::json!({}),
        seed: None,
        status: "ok",
        outputs: vec![path],
    };
    write_manifest(path, &rec).map(|_| ())
}

pub fn write_manifest(result: &Path, rec: &RunRecord) -> Result<PathBuf, String> {
    let path = manifest_path(result);
    let text = serde_json::to_string_pretty(&manifest_json(rec)).map_err(|e| e.to_string())?;
    write_file(&path, &text)?;
    Ok(path)
}
