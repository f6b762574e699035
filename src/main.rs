//! `gearbox-nvh`: the command-line tool.

mod cli;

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
