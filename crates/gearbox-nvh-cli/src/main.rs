//! `gearbox-nvh`: the command-line tool.

use gearbox_nvh_cli::cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::run(cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gearbox-nvh: {e}");
            ExitCode::FAILURE
        }
    }
}
