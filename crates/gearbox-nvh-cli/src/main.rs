//! `gearbox-nvh`: the command-line tool.

use gearbox_nvh_cli::cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    quiet_on_closed_stdout();
    match cli::run(cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gearbox-nvh: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `gearbox-nvh modes | head` closes stdout early; `println!` then panics. That is the reader's
/// choice, not an error: end quietly, as Unix tools do, and keep every other panic's report.
fn quiet_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let text = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if text.contains("failed printing to stdout") && text.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}
