//! Running a command-line binary from its integration tests, and scratch directories.
//!
//! The binary's path comes from the test (`env!("CARGO_BIN_EXE_<name>")` exists only in the
//! tests of the crate that builds it):
//!
//! ```ignore
//! use test_support::cli::{Cli, Run};
//! let cli = Cli::new(env!("CARGO_BIN_EXE_gearbox-nvh"));
//! let out = cli.command().args(["modes"]).arg(&model).run_ok();
//! ```

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A binary under test.
#[derive(Debug, Clone)]
pub struct Cli {
    bin: PathBuf,
}

impl Cli {
    pub fn new(bin: impl Into<PathBuf>) -> Cli {
        Cli { bin: bin.into() }
    }

    pub fn path(&self) -> &Path {
        &self.bin
    }

    /// A command for the binary, to add arguments to and [`Run::run`].
    pub fn command(&self) -> Command {
        Command::new(&self.bin)
    }

    /// Runs the binary with `args` to its end, whatever its exit status.
    pub fn run<S: AsRef<OsStr>>(&self, args: impl IntoIterator<Item = S>) -> Output {
        self.command().args(args).run()
    }

    /// Runs the binary with `args`; panics with its stderr unless it exits with success.
    pub fn run_ok<S: AsRef<OsStr>>(&self, args: impl IntoIterator<Item = S>) -> Output {
        self.command().args(args).run_ok()
    }
}

/// Running a prepared [`Command`] to its end.
pub trait Run {
    /// The output, whatever the exit status (panics only if the command cannot start).
    fn run(&mut self) -> Output;
    /// The output; panics with the command's stderr unless it exits with success.
    fn run_ok(&mut self) -> Output;
}

impl Run for Command {
    fn run(&mut self) -> Output {
        self.output()
            .unwrap_or_else(|e| panic!("cannot run {:?}: {e}", self.get_program()))
    }

    fn run_ok(&mut self) -> Output {
        let out = self.run();
        assert!(out.status.success(), "{}", stderr(&out));
        out
    }
}

/// Standard output as text (lossy UTF-8).
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Standard error as text (lossy UTF-8).
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A fresh, empty directory `<temp>/<prefix>-<pid>-<name>` (removed first if a previous run
/// left it).
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The Python of the virtual environment ci/setup-python.sh builds at `<root>/.venv`: `None`
/// (the caller skips, saying so) when it is missing outside CI; a missing one fails under
/// `CI=true`, where the tests it runs are required.
pub fn venv_python(root: &Path) -> Option<PathBuf> {
    let p = root.join(".venv/bin/python");
    if p.is_file() {
        return Some(p);
    }
    assert_ne!(
        std::env::var("CI").as_deref(),
        Ok("true"),
        ".venv/bin/python missing: CI must run ci/setup-python.sh first"
    );
    eprintln!("SKIPPED: .venv missing (run ci/setup-python.sh)");
    None
}

/// The FMU that CI ships, `<root>/target/fmu/GearboxNVH.fmu` (built by ci/build-fmu.sh for the
/// glibc 2.17 baseline): `None` (the caller skips, saying so) when it is missing outside CI; a
/// missing one fails under `CI=true`, where the tests that run it are required.
pub fn shipped_fmu(root: &Path) -> Option<PathBuf> {
    let p = root.join("target/fmu/GearboxNVH.fmu");
    if p.is_file() {
        return Some(p);
    }
    assert_ne!(
        std::env::var("CI").as_deref(),
        Ok("true"),
        "{} missing: CI must run ci/build-fmu.sh first",
        p.display()
    );
    eprintln!("SKIPPED: {} missing (run ci/build-fmu.sh)", p.display());
    None
}
