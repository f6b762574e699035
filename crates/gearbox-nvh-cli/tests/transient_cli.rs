//! `gearbox-nvh simulate` as a user runs it.

use std::f64::consts::PI;
use std::process::Command;
use test_support::cli::{self, Cli, Run};

fn bin() -> Command {
    Cli::new(env!("CARGO_BIN_EXE_gearbox-nvh")).command()
}

/// A fresh scratch directory for one test.
fn tmp(name: &str) -> std::path::PathBuf {
    cli::scratch("gnvh-transient-cli", name)
}

#[test]
fn default_model_at_3000_rpm_gives_the_benchmark_panel_amplitude() {
    let dir = tmp("run");
    let csv = dir.join("run.csv");
    let out = bin()
        .args([
            "simulate", "--speed", "3000", "--t-end", "0.35", "--dt-out", "1e-5", "--out",
        ])
        .arg(&csv)
        .run_ok();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time");
    for name in [
        "hsg_panel_u",
        "hsg_panel_v",
        "hsg_panel_a",
        "gr_dte",
        "gr_mesh_force",
        "gr_contact",
        "gr_contact_events",
        "ac_p",
        "ac_spl_fast",
        "sol_energy_residual",
    ] {
        assert!(header.contains(&name), "column {name} missing");
    }
    let iu = header.iter().position(|&h| h == "hsg_panel_u").unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 35_001);
    // Harmonic amplitude over the last 100 whole mesh periods (1150 Hz) by a DFT at f_m.
    let w = 2.0 * PI * 1150.0;
    let t_last = rows.last().unwrap()[0];
    let tail: Vec<&Vec<f64>> = rows
        .iter()
        .filter(|r| r[0] > t_last - 100.0 / 1150.0 + 1e-9)
        .collect();
    let (a, b) = tail.iter().fold((0.0, 0.0), |(a, b), r| {
        (a + r[iu] * (w * r[0]).cos(), b + r[iu] * (w * r[0]).sin())
    });
    let amp = 2.0 * (a * a + b * b).sqrt() / tail.len() as f64;
    assert!(
        ((amp - 1.3914e-7) / 1.3914e-7).abs() < 5e-4,
        "panel amplitude {amp:e}"
    );
    assert!(std::fs::metadata(dir.join("run.csv.manifest.json")).is_ok());
    let stdout = cli::stdout(&out);
    assert!(stdout.contains("hsg_panel_u = 1.391"), "{stdout}");
    // Settled after 0.35 s, and the level window has heard the run.
    assert!(
        stdout.contains("steady amplitude at 1x GMF over the last 0.0700 s: hsg_panel_u")
            && !stdout.contains("not settled")
            && stdout.contains("receiver level over whole mesh periods: 71.9"),
        "{stdout}"
    );
}

/// A run shorter than the level window reports no level (not the -100 dB floor as a result),
/// and amplitudes that still change are not called steady.
#[test]
fn a_short_run_reports_no_level_and_no_steady_amplitude() {
    let out = bin()
        .args(["simulate", "--speed", "3000", "--t-end", "0.01"])
        .run_ok();
    let stdout = cli::stdout(&out);
    assert!(!stdout.contains("-100"), "{stdout}");
    assert!(
        stdout.contains("receiver level over whole mesh periods: not reported (the run ends at 0.01 s; the level needs 0.0429 s"),
        "{stdout}"
    );
    assert!(
        stdout.contains("not settled") && !stdout.contains("steady amplitude"),
        "{stdout}"
    );
    // The progress bar is for terminals: piped, stderr stays empty.
    assert_eq!(cli::stderr(&out), "");
}

#[test]
fn bad_ramp_is_refused_with_the_reason() {
    let out = bin().args(["simulate", "--ramp", "1000:6000"]).run();
    assert!(!out.status.success());
    let err = cli::stderr(&out);
    assert!(
        err.contains("--ramp 1000:6000: expected FROM:TO:SECONDS"),
        "{err}"
    );
    let out = bin().args(["simulate", "--drive-torque", "10"]).run();
    assert!(cli::stderr(&out).contains("torque-driven model"));
}

#[test]
fn exponential_method_from_the_command_line() {
    let dir = tmp("expo");
    let csv = dir.join("expo.csv");
    let out = bin()
        .args([
            "simulate",
            "--speed",
            "3000",
            "--t-end",
            "0.3",
            "--dt-out",
            "1e-4",
            "--method",
            "exponential",
            "--max-step",
            "1e-4",
            "--out",
        ])
        .arg(&csv)
        .run_ok();
    let stdout = cli::stdout(&out);
    assert!(stdout.contains("hsg_panel_u = 1.391"), "{stdout}");
    let manifest = std::fs::read_to_string(dir.join("expo.csv.manifest.json")).unwrap();
    assert!(manifest.contains("Exponential"), "{manifest}");
    // A model with backlash is refused with the reason.
    let rattle = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/torsional_rattle.json"
    );
    let out = bin()
        .args([
            "simulate",
            rattle,
            "--t-end",
            "0.01",
            "--method",
            "exponential",
        ])
        .run();
    assert!(!out.status.success());
    let err = cli::stderr(&out);
    assert!(
        err.contains("exponential method needs a linear model"),
        "{err}"
    );
}
