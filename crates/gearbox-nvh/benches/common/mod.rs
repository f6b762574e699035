//! Helpers shared by the benches: the Python interpreter of the peers and running a peer
//! script.

use std::process::Command;

/// `$GEARBOX_PYTHON`, else `.venv/bin/python` of the workspace, else `python3`.
pub fn python() -> String {
    std::env::var("GEARBOX_PYTHON").unwrap_or_else(|_| {
        let venv = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.venv/bin/python");
        if std::path::Path::new(venv).exists() {
            venv.into()
        } else {
            "python3".into()
        }
    })
}

/// Runs the peer `script` (a path relative to the workspace root) with `args` in [`python`];
/// its standard output, or the last line of its standard error when it fails.
pub fn run_peer(script: &str, args: &[&str]) -> Result<Vec<u8>, String> {
    let script = format!("{}/../../{script}", env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(python())
        .arg(script)
        .args(args)
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr)
            .lines()
            .last()
            .unwrap_or("")
            .to_string());
    }
    Ok(out.stdout)
}
