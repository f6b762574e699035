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

/// `levels` of a steady transient's receiver pressure against the frequency domain: the order
/// sweep's level at the same speed in dB(Z) and dB(A) (two methods: the time signal's band
/// analysis, the harmonic response's tone plus the weighting); bad CSVs refused with the file,
/// line or column.
#[test]
fn levels_of_a_run_match_the_order_sweep_in_dbz_and_dba() {
    let dir = tmp("levels");
    let run = dir.join("run.csv");
    bin()
        .args(["simulate", "--speed", "3000", "--t-end", "0.2", "--out"])
        .arg(&run)
        .run_ok();
    let bands = dir.join("bands.csv");
    let out = bin()
        .arg("levels")
        .arg(&run)
        .args(["--from", "0.1", "--out"])
        .arg(&bands)
        .run_ok();
    let said = cli::stdout(&out);
    let sweep = dir.join("sweep.csv");
    bin()
        .args([
            "sweep", "--from", "3000", "--to", "3020", "--points", "3", "--out",
        ])
        .arg(&sweep)
        .run_ok();
    let text = std::fs::read_to_string(&sweep).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let (spl, spl_a) = (row[5], row[6]);
    let overall = said.lines().find(|l| l.starts_with("overall:")).unwrap();
    let nums: Vec<f64> = overall
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .filter_map(|x| x.parse().ok())
        .collect();
    println!("{overall}; sweep {spl:.3} dB, {spl_a:.3} dB(A)");
    // The transient's receiver also hears the mesh harmonics the sweep's first order leaves
    // out; they lie 40 dB below here.
    assert!(
        (nums[0] - spl).abs() < 0.01 && (nums[1] - spl_a).abs() < 0.01,
        "{overall}"
    );
    let table = std::fs::read_to_string(&bands).unwrap();
    assert!(table.starts_with("nominal_hz,exact_hz,lower_hz,upper_hz,level_db,level_dba\n"));
    let band_1250: Vec<f64> = table
        .lines()
        .find(|l| l.starts_with("1250,"))
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    // 1150 Hz lies in the 1250 Hz third (1122-1413 Hz).
    assert!((band_1250[4] - spl).abs() < 0.01, "{band_1250:?}");
    // Refusals.
    let refused = |csv: &str, extra: &[&str], says: &[&str]| {
        let f = dir.join("bad.csv");
        std::fs::write(&f, csv).unwrap();
        let run = bin().arg("levels").arg(&f).args(extra).run();
        let err = cli::stderr(&run);
        assert_eq!(run.status.code(), Some(1), "{err}");
        for s in says {
            assert!(err.contains(s), "`{s}` not in {err}");
        }
    };
    let rows = |f: &dyn Fn(usize) -> String| -> String {
        (0..100).map(|k| f(k) + "\n").collect::<String>()
    };
    refused(
        &format!("time,x\n{}", rows(&|k| format!("{},0", k as f64 * 1e-4))),
        &[],
        &["bad.csv", "no column `ac_p`"],
    );
    refused(
        &format!(
            "time,ac_p\n{}",
            rows(&|k| format!("{},{}", (k * k) as f64 * 1e-6, 0.1))
        ),
        &["--from", "0"],
        &["bad.csv", "not uniformly sampled"],
    );
    refused(
        &format!(
            "time,ac_p\n0,1\n1e-4,x\n{}",
            rows(&|k| format!("{},0", (k + 2) as f64 * 1e-4))
        ),
        &[],
        &["bad.csv, line 3", "ac_p `x` is not a finite number"],
    );
}

/// `simulate --excitation [MESH=]FILE` runs the mesh on an LTCA descriptor: the CLI's CSV is the
/// library's run with that descriptor (to the CSV's round-trip digits), its manifest names and
/// hashes the file, and a wrong mesh, a second descriptor for one mesh and a malformed file are
/// refused naming them.
#[test]
fn simulate_runs_a_mesh_on_an_excitation_descriptor() {
    use gearbox_nvh::excitation::{Descriptor, Excitation};
    use gearbox_nvh::model::Model;
    use gearbox_nvh::transient::{Simulator, SolverOptions};
    let dir = tmp("excitation");
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    let csv = dir.join("run.csv");
    let out = bin()
        .args([
            "simulate", "--speed", "3000", "--t-end", "0.01", "--dt-out", "1e-4",
        ])
        .arg(format!("--excitation=gr={file}"))
        .arg("--out")
        .arg(&csv)
        .run_ok();
    assert!(cli::stdout(&out).contains("mesh gr: excitation descriptor"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "gr_dte").unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let model = Model::benchmark();
    let d = Descriptor::load(std::path::Path::new(file)).unwrap();
    let exc = Excitation::from_descriptor(&model.spec().meshes[0], &d).unwrap();
    let mut sim = Simulator::new(&model, &SolverOptions::from_model(&model)).unwrap();
    sim.set_mesh_excitation(0, &exc).unwrap();
    // The same stops as the CLI's output rows (they shape the step sequence).
    let run = |s: &mut Simulator| {
        for k in 1..=100 {
            s.advance_to(k as f64 * 1e-4).unwrap();
        }
        s.outputs()[col - 2]
    };
    let analytic = run(&mut Simulator::new(&model, &SolverOptions::from_model(&model)).unwrap());
    let lib = run(&mut sim);
    assert_eq!(last[col], lib, "CLI {} vs library {lib}", last[col]);
    assert!(
        (lib - analytic).abs() > 1e-3 * analytic.abs(),
        "the descriptor changes the run"
    );
    let manifest = std::fs::read_to_string(dir.join("run.csv.manifest.json")).unwrap();
    assert!(manifest.contains("spur_23x67_synthetic.json") && manifest.contains("sha256"));
    for (arg, says) in [
        (
            format!("--excitation=gear={file}"),
            "the model has no mesh `gear` (its meshes: gr)",
        ),
        (
            "--excitation=/nowhere/desc.json".to_string(),
            "/nowhere/desc.json",
        ),
    ] {
        let run = bin().args(["simulate", "--t-end", "0.001"]).arg(&arg).run();
        let err = cli::stderr(&run);
        assert_eq!(run.status.code(), Some(1), "{err}");
        assert!(err.contains(says), "{err}");
    }
    let run = bin()
        .args(["simulate", "--t-end", "0.001"])
        .arg(format!("--excitation={file}"))
        .arg(format!("--excitation=gr={file}"))
        .run();
    assert!(cli::stderr(&run).contains("mesh `gr` has a descriptor already"));
}

/// A ramp reports the tracked 1x GMF level against speed; on a slow ramp between the modes it
/// is the frequency-domain order sweep's level at each speed (a second method).
#[test]
fn a_ramp_reports_its_order_level_against_speed() {
    use gearbox_nvh::analysis::sweep::OrderEvaluator;
    use gearbox_nvh::model::Model;
    let out = bin()
        .args([
            "simulate",
            "--ramp",
            "2000:2500:0.5",
            "--t-end",
            "0.5",
            "--dt-out",
            "2e-5",
        ])
        .run_ok();
    let said = cli::stdout(&out);
    assert!(
        said.contains("receiver level of 1x GMF against speed"),
        "{said}"
    );
    let rows: Vec<(f64, f64)> = said
        .lines()
        .filter_map(|l| {
            let (rpm, db) = l.trim().split_once(" rpm: ")?;
            Some((
                rpm.trim().parse().ok()?,
                db.trim_end_matches(" dB").trim().parse().ok()?,
            ))
        })
        .collect();
    assert_eq!(rows.len(), 10, "{said}");
    let model = Model::benchmark();
    let ev = OrderEvaluator::new(&model, 1);
    // The first spans still hold the start from the static state.
    for &(rpm, db) in &rows[2..] {
        let sweep = ev.response(rpm).0.spl_db;
        assert!(
            (db - sweep).abs() < 0.2,
            "{rpm} rpm: ramp {db} dB, sweep {sweep} dB"
        );
    }
    assert!(
        rows.windows(2).all(|w| w[1].0 > w[0].0),
        "speeds ascend: {rows:?}"
    );
}

/// A ramp's plot adds the order cuts (1x to 3x GMF tracked, with the order sweep, and the
/// overall level against speed) beside the order map, and its CSV has the input speed as the
/// `rpm` column after `time`.
#[test]
fn a_ramp_plots_its_order_cuts_and_records_rpm() {
    let dir = tmp("ordercuts");
    let (csv, png) = (dir.join("ramp.csv"), dir.join("ramp.png"));
    bin()
        .args([
            "simulate",
            "--ramp",
            "1000:3000:0.3",
            "--t-end",
            "0.3",
            "--dt-out",
            "2e-5",
        ])
        .arg("--out")
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .run_ok();
    for name in ["ramp.png", "ramp_ordermap.png", "ramp_ordercuts.png"] {
        let len = std::fs::metadata(dir.join(name)).map_or(0, |m| m.len());
        assert!(len > 20_000, "{name}: {len} bytes");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("time,rpm,"));
    let rpm: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    // Linear in time from 1000 to 3000 rpm.
    let n = rpm.len() - 1;
    assert!((rpm[0] - 1000.0).abs() < 1e-9, "{}", rpm[0]);
    assert!((rpm[n] - 3000.0).abs() < 1e-6, "{}", rpm[n]);
    assert!((rpm[n / 2] - 2000.0).abs() < 1e-6, "{}", rpm[n / 2]);
}
