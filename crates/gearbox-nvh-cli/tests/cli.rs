//! The command-line tool as a user runs it: outputs, manifests, exit codes and error messages.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use test_support::cli::{self, Cli, Run};

const IDS: [&str; 35] = [
    "f1",
    "f2",
    "f3",
    "f4",
    "zeta1",
    "zeta2",
    "zeta3",
    "zeta4",
    "u4_1150",
    "v4_1150",
    "a4_1150",
    "spl_3000",
    "sweep_max_spl",
    "sweep_max_rpm",
    "modal_err_2modes_1150",
    "modal_err_3modes_1150",
    "modal_err_3modes_2300",
    "oat_force_lo",
    "oat_force_hi",
    "oat_damp_lo",
    "oat_damp_hi",
    "oat_k34_lo",
    "oat_k34_hi",
    "mc_mean",
    "mc_median",
    "mc_sd",
    "mc_p025",
    "mc_p975",
    "rho_k34",
    "rho_force",
    "rho_damp",
    "rho_k23",
    "rho_k4",
    "mc_factor_sd",
    "mc_recomputed",
];

fn tool() -> Command {
    Cli::new(env!("CARGO_BIN_EXE_gearbox-nvh")).command()
}

fn scratch(name: &str) -> PathBuf {
    cli::scratch("gearbox-nvh-cli", name)
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn benchmark_json_has_every_row_and_a_manifest() {
    let dir = scratch("bench");
    let out = dir.join("bench.json");
    let run = tool().args(["benchmark", "--json"]).arg(&out).run_ok();
    let stdout = cli::stdout(&run);
    assert!(stdout.contains("all 35 rows pass"), "{stdout}");
    let v = read_json(&out);
    let rows = v["rows"].as_array().unwrap();
    let ids: Vec<&str> = rows.iter().map(|r| r["id"].as_str().unwrap()).collect();
    assert_eq!(ids, IDS);
    for r in rows {
        for key in ["quantity", "unit", "paper", "computed", "tolerance", "pass"] {
            assert!(!r[key].is_null(), "row {} lacks {key}", r["id"]);
        }
        assert_eq!(r["pass"], true, "{r}");
    }
    let m = read_json(&dir.join("bench.json.manifest.json"));
    assert_eq!(m["status"], "pass");
    assert_eq!(m["seed"], 2026);
    assert_eq!(m["crate_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(m["model"]["sha256"].as_str().unwrap().len(), 64);
    assert_eq!(m["model"]["parameters"]["hsg_k34"], 4e8);
    assert!(m["timestamp"].as_str().unwrap().starts_with("20"));
}

#[test]
fn benchmark_fails_with_a_non_zero_exit_code_when_a_row_fails() {
    let dir = scratch("benchfail");
    let text = gearbox_nvh::model::BENCHMARK_JSON.replace("\"mass\": 25.0", "\"mass\": 26.0");
    let model = dir.join("heavy_panel.json");
    std::fs::write(&model, text).unwrap();
    let run = tool().args(["benchmark", "--model"]).arg(&model).run();
    assert_eq!(run.status.code(), Some(1));
    assert!(cli::stdout(&run).contains(" NO"));
    assert!(cli::stderr(&run).contains("outside tolerance"));
}

#[test]
fn modes_of_a_model_file() {
    let dir = scratch("modes");
    let model = dir.join("m.json");
    std::fs::write(&model, gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    let out = dir.join("modes.json");
    let run = tool()
        .arg("modes")
        .arg(&model)
        .arg("--json")
        .arg(&out)
        .run_ok();
    assert!(cli::stdout(&run).contains("1163.286"));
    let v = read_json(&out);
    assert!((v["frequency_hz"][1].as_f64().unwrap() - 1163.29).abs() < 0.005);
    let m = read_json(&dir.join("modes.json.manifest.json"));
    assert_eq!(m["model"]["source"], model.display().to_string());
}

#[test]
fn malformed_model_file_is_refused_naming_the_field() {
    let dir = scratch("bad");
    let model = dir.join("bad.json");
    let text = gearbox_nvh::model::BENCHMARK_JSON.replace("\"mass\": 12.0", "\"mass\": -12.0");
    std::fs::write(&model, text).unwrap();
    let run = tool().arg("modes").arg(&model).run();
    assert_eq!(run.status.code(), Some(1));
    let err = cli::stderr(&run);
    assert!(
        err.contains("bad.json")
            && err.contains("coordinates[2].mass")
            && err.contains("greater than zero"),
        "{err}"
    );
}

#[test]
fn sweep_writes_csv_plot_and_manifest() {
    let dir = scratch("sweep");
    let (csv, png) = (dir.join("sweep.csv"), dir.join("sweep.png"));
    let run = tool()
        .args([
            "sweep", "--from", "1000", "--to", "6000", "--order", "1", "--out",
        ])
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .run_ok();
    assert!(cli::stdout(&run).contains("maximum: 73.628 dB at 3034.1 rpm"));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 502);
    assert!(text.starts_with("rpm,frequency_hz,u_m,v_m_s,a_m_s2,spl_db"));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let m = read_json(&dir.join("sweep.csv.manifest.json"));
    assert_eq!(m["parameters"]["order"], 1);
    assert_eq!(m["outputs"].as_array().unwrap().len(), 2);
}

#[test]
fn a_modal_sweep_of_the_superelement_model_reports_its_truncation_and_outputs() {
    let dir = scratch("sweep_modal");
    let csv = dir.join("sweep.csv");
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/benchmark_superelement.json"
    );
    let run = tool()
        .args([
            "sweep", model, "--method", "modal", "--points", "101", "--out",
        ])
        .arg(&csv)
        .run_ok();
    let out = cli::stdout(&run);
    // Every mode of the 4-DOF model is below the cut-off: the direct sweep's maximum.
    assert!(
        out.contains("modal superposition: 4 of 4 modes below 6900.0 Hz"),
        "{out}"
    );
    assert!(out.contains("maximum: 73.628 dB at 3034.1 rpm"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("rpm,frequency_hz,u_m,v_m_s,a_m_s2,spl_db,spl_dba,erp_db,hsg_wall_u_m\n")
    );
    let m = read_json(&dir.join("sweep.csv.manifest.json"));
    assert_eq!(m["parameters"]["method"], "modal");
    assert_eq!(m["parameters"]["modal"]["modes_kept"], 4);
    // The manifest identifies the superelement's files as well as the model file.
    let files = m["model"]["files"].as_array().unwrap();
    let mass = files
        .iter()
        .find(|f| f["path"] == "superelement/housing_mass.mtx")
        .expect("the mass file is in the manifest");
    let bytes = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/superelement/housing_mass.mtx"
    ))
    .unwrap();
    assert_eq!(mass["sha256"], gearbox_nvh_cli::cli::sha256_hex(&bytes));
    assert_eq!(files.len(), 5);
    // A basis too small is flagged.
    let run = tool()
        .args([
            "sweep", model, "--method", "modal", "--cutoff", "500", "--points", "21",
        ])
        .run_ok();
    assert!(cli::stdout(&run).contains("warning: that is more than the 1 %"));
    let run = tool().args(["sweep", "--cutoff", "500"]).run();
    assert!(!run.status.success());
    assert!(cli::stderr(&run).contains("--cutoff applies to --method modal"));
}

#[test]
fn simulate_in_modal_coordinates_reports_its_basis() {
    let dir = scratch("simulate_modal");
    let csv = dir.join("run.csv");
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/benchmark_superelement.json"
    );
    let run = tool()
        .args(["simulate", model, "--t-end", "0.005", "--dt-out", "1e-4"])
        .args(["--modal-cutoff", "1000", "--out"])
        .arg(&csv)
        .run_ok();
    let out = cli::stdout(&run);
    assert!(out.contains("modal coordinates: "), "{out}");
    assert!(out.contains("static corrections for 4 DOFs"), "{out}");
    let m = read_json(&dir.join("run.csv.manifest.json"));
    let modal = &m["parameters"]["modal"];
    assert_eq!(modal["cutoff_hz"], 1000.0);
    assert_eq!(modal["dof"], 4);
    let kept = modal["modes"].as_u64().unwrap() + modal["corrections"].as_u64().unwrap();
    assert!((1..4).contains(&kept), "{modal}");
    let header = std::fs::read_to_string(&csv).unwrap();
    assert!(header
        .lines()
        .next()
        .unwrap()
        .contains("sol_modal_truncation"));
    let run = tool()
        .args(["simulate", model, "--t-end", "0.001", "--modal-cutoff=-5"])
        .run();
    assert!(!run.status.success());
    assert!(
        cli::stderr(&run).contains("modal_cutoff"),
        "{}",
        cli::stderr(&run)
    );
}

/// A model with acoustic transfer vectors: `sweep --out` writes their receiver's level, a sweep
/// the table does not cover is refused naming the file, and `package` ships the file.
#[test]
fn a_sweep_reports_transfer_vector_receivers_and_package_ships_their_file() {
    let dir = scratch("atv");
    let mut v: Value = serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    v["acoustics"]["patches"] = serde_json::json!([{"name": "ac_panel_patch", "area": 0.08,
        "normal": [{"coordinate": "hsg_panel", "factor": 1.0}]}]);
    v["acoustics"]["transfer_vectors"] = serde_json::json!([{"name": "ac_bem", "file": "atv.csv"}]);
    let model = dir.join("model.json");
    std::fs::write(&model, v.to_string()).unwrap();
    let mut atv = String::from("frequency_hz,patch,re,im\n");
    for k in 0..=100 {
        let f = 100.0 + 30.0 * k as f64;
        atv += &format!("{f},ac_panel_patch,0,{}\n", 0.02 * f);
    }
    std::fs::write(dir.join("atv.csv"), atv).unwrap();
    let csv = dir.join("sweep.csv");
    tool()
        .arg("sweep")
        .arg(&model)
        .args(["--from", "1000", "--to", "6000", "--points", "11", "--out"])
        .arg(&csv)
        .run_ok();
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(",erp_db,ac_bem_spl_db"), "{header}");
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(row[8].is_finite() && row[8] > 0.0, "{row:?}");
    let run = tool()
        .arg("sweep")
        .arg(&model)
        .args(["--from", "1000", "--to", "9000"])
        .run();
    assert_eq!(run.status.code(), Some(1));
    let err = cli::stderr(&run);
    assert!(
        err.contains("atv.csv") && err.contains("100 to 3100 Hz") && err.contains("3450.0"),
        "{err}"
    );
    let fmu = dir.join("atv.fmu");
    tool()
        .arg("package")
        .arg(&model)
        .args(["--no-licenses", "-o"])
        .arg(&fmu)
        .arg("--library")
        .arg(test_support::fmi::library_path())
        .run_ok();
    let zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    assert!(zip.file_names().any(|n| n == "resources/atv.csv"));
    // The transient hears them through their causal FIR; these vectors have no propagation
    // delay, so the FIR's cut at t = 0 drops much of the kernel, and simulate says so.
    let out = dir.join("run.csv");
    let run = tool()
        .arg("simulate")
        .arg(&model)
        .args(["--t-end", "0.005", "--out"])
        .arg(&out)
        .run_ok();
    let said = cli::stdout(&run);
    assert!(
        said.contains("transfer-vector receiver ac_bem: causal FIR of")
            && said.contains("at 12400 Hz per patch")
            && said.contains("(a delay short against the band edge's pulse)"),
        "{said}"
    );
    let header = std::fs::read_to_string(&out).unwrap();
    assert!(header
        .lines()
        .next()
        .unwrap()
        .contains(",ac_bem_p,ac_bem_spl_fast,"));
}

#[test]
fn montecarlo_with_variations_on_the_command_line() {
    let dir = scratch("mc");
    let (csv, png) = (dir.join("mc.csv"), dir.join("mc.png"));
    tool()
        .args([
            "montecarlo",
            "--samples",
            "200",
            "--seed",
            "5",
            "--vary",
            "k34=hsg_k34:0.08",
            "--vary",
            "damping=hsg_alpha+hsg_beta:0.2",
            "--out",
        ])
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .run_ok();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("sample,k34,damping,spl_db"));
    assert_eq!(text.lines().count(), 201);
    let m = read_json(&dir.join("mc.csv.manifest.json"));
    assert_eq!(m["seed"], 5);
    assert_eq!(
        m["parameters"]["variations"][1]["parameters"][1],
        "hsg_beta"
    );
}

#[test]
fn montecarlo_refuses_a_malformed_variation() {
    let run = tool().args(["montecarlo", "--vary", "k34=hsg_k34"]).run();
    assert_eq!(run.status.code(), Some(1));
    assert!(cli::stderr(&run).contains("--vary `k34=hsg_k34`"));
    let run = tool()
        .args(["montecarlo", "--vary", "x=hsg_nope:0.1"])
        .run();
    assert!(cli::stderr(&run).contains("hsg_nope"));
}

#[test]
fn montecarlo_with_variations_from_a_file_matches_the_command_line_form() {
    let dir = scratch("mcfile");
    let file = dir.join("vars.json");
    std::fs::write(
        &file,
        r#"[{"name": "k34", "parameters": ["hsg_k34"], "sd": 0.08}]"#,
    )
    .unwrap();
    let from_file = tool()
        .args(["montecarlo", "--samples", "100", "--variations"])
        .arg(&file)
        .run_ok();
    let from_args = tool()
        .args([
            "montecarlo",
            "--samples",
            "100",
            "--vary",
            "k34=hsg_k34:0.08",
        ])
        .run();
    assert_eq!(from_file.stdout, from_args.stdout);
    std::fs::write(
        &file,
        r#"[{"name": "k34", "parameters": ["hsg_k34"], "sdev": 0.08}]"#,
    )
    .unwrap();
    let bad = tool().args(["montecarlo", "--variations"]).arg(&file).run();
    let err = cli::stderr(&bad);
    assert!(
        err.contains("vars.json") && err.contains("[0]") && err.contains("sdev"),
        "{err}"
    );
}

#[test]
fn package_ships_an_excitation_descriptor_and_refuses_a_malformed_one() {
    let dir = scratch("package-excitation");
    let sample = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    // the cdylib cargo built for the tests
    let lib = test_support::fmi::library_path();
    let out = dir.join("ltca.fmu");
    tool()
        .arg("package")
        .args(["--excitation", sample, "--no-licenses", "-o"])
        .arg(&out)
        .arg("--library")
        .arg(&lib)
        .run_ok();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(
        &mut zip.by_name("resources/excitation.json").unwrap(),
        &mut text,
    )
    .unwrap();
    assert_eq!(text, std::fs::read_to_string(sample).unwrap());
    let mut doc = String::new();
    std::io::Read::read_to_string(
        &mut zip.by_name("documentation/index.html").unwrap(),
        &mut doc,
    )
    .unwrap();
    assert!(doc.contains("resources/excitation.json") && doc.contains("excitation_source"));
    // a malformed descriptor: load levels not increasing
    let mut v = read_json(Path::new(sample));
    let l0 = v["levels"][0]["load"].clone();
    v["levels"][1]["load"] = l0;
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&v).unwrap()).unwrap();
    let run = tool()
        .arg("package")
        .args(["--no-licenses", "--excitation"])
        .arg(&bad)
        .arg("-o")
        .arg(dir.join("bad.fmu"))
        .arg("--library")
        .arg(&lib)
        .run();
    assert_eq!(run.status.code(), Some(1));
    let err = cli::stderr(&run);
    assert!(
        err.contains("bad.json") && err.contains("levels[1].load"),
        "{err}"
    );
    assert!(!dir.join("bad.fmu").exists());
}

#[test]
fn static_prints_the_operating_point_of_the_rattle_model() {
    // models/torsional_rattle.json: 0.05 N m on a 30 mm base radius, balanced by the load
    // torque: the mesh carries T / r_bp = 1.6667 N from the start, plus the mesh damping force
    // of the TE's rate at the start phase (c_m e', about 0.01 N).
    let dir = scratch("static");
    let model = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/torsional_rattle.json"
    ));
    let out = dir.join("static.json");
    let run = tool()
        .arg("static")
        .arg(&model)
        .arg("--json")
        .arg(&out)
        .run_ok();
    let stdout = cli::stdout(&run);
    assert!(stdout.contains("gr_mesh_force"), "{stdout}");
    let v = read_json(&out);
    let f = v["gr_mesh_force"].as_f64().unwrap();
    assert!((f - 0.05 / 0.03).abs() < 0.02, "{f}");
    let w = v["gr_gear_speed"].as_f64().unwrap();
    assert!((w - 800.0 * 23.0 / 67.0).abs() < 1e-3, "{w}");
    assert!(v["sol_static_residual"].as_f64().unwrap() < 1e-9);
    assert!(dir.join("static.json.manifest.json").is_file());
}

#[test]
fn the_example_gearboxes_run_in_every_command() {
    // The shipped drivetrains: static point, modes and a short transient each succeed, and the
    // output shaft turns at the product of the tooth ratios (64/21 x 56/19 reduction; 1 + 84/36
    // for the planetary stage with a fixed ring).
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"));
    let dir = scratch("examples");
    for (file, ratio) in [
        ("ev_two_stage_helical.json", (21.0 / 64.0) * (19.0 / 56.0)),
        ("planetary_4p.json", 36.0 / 120.0),
    ] {
        let model = root.join(file);
        let out = dir.join(format!("{file}.static.json"));
        tool()
            .arg("static")
            .arg(&model)
            .arg("--json")
            .arg(&out)
            .run_ok();
        let v = read_json(&out);
        let w_in = v["sh_in_speed"].as_f64().unwrap();
        let w_out = v["sh_out_speed"].as_f64().unwrap();
        assert!(
            (w_out - w_in * ratio).abs() < 1e-9 * w_out,
            "{file}: {w_out}"
        );
        assert!(v["sol_static_residual"].as_f64().unwrap() < 1e-9, "{file}");
        let modes = tool().arg("modes").arg(&model).run_ok();
        assert!(cli::stdout(&modes).contains("mode"), "{file}");
        let csv = dir.join(format!("{file}.csv"));
        tool()
            .arg("simulate")
            .arg(&model)
            .args(["--t-end", "0.002", "--dt-out", "1e-4", "--out"])
            .arg(&csv)
            .run_ok();
        let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
        assert_eq!(rows, 22, "{file}: header and 21 rows");
    }
}

#[test]
fn a_closed_stdout_ends_quietly() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_gearbox-nvh"))
        .arg("modes")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/planetary_4p.json"
        ))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one byte, then close the pipe as `| head -c 1` would (the table is 80 kB, more
    // than a pipe buffers).
    let mut one = [0u8; 1];
    child.stdout.take().unwrap().read_exact(&mut one).unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{:?} {stderr}", out.status);
}

/// Negative numbers are values, not options: `--speed -3000` reaches the model's own check
/// (a clear refusal, exit 1) instead of clap's "unexpected argument" (exit 2); a ramp's end
/// speed is checked like its start.
#[test]
fn negative_values_are_read_and_refused_by_the_model() {
    for args in [
        vec!["--speed", "-3000"],
        vec!["--ramp", "1000:-6000:1"],
        vec!["--ramp", "-1000:6000:1"],
    ] {
        let run = tool()
            .arg("simulate")
            .args(&args)
            .args(["--t-end", "0.001"])
            .run();
        let err = cli::stderr(&run);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("operating.speed_rpm: must not be negative"),
            "{args:?}: {err}"
        );
    }
    let run = tool()
        .args(["simulate", "--ramp", "1000:-6000:1", "--t-end", "0.001"])
        .run();
    assert!(cli::stderr(&run).contains("--ramp 1000:-6000:1, its end speed"));
    // A negative value that is fine stays fine (a load torque braking the gear).
    let run = tool()
        .args(["sweep", "--from", "-100", "--to", "6000"])
        .run();
    assert_eq!(run.status.code(), Some(1));
    assert!(!cli::stderr(&run).contains("unexpected argument"));
}

/// `benchmark` takes its model positionally like every other command (or as `--model`, not
/// both).
#[test]
fn benchmark_takes_the_model_positionally() {
    let missing = scratch("bench_positional").join("nowhere.json");
    let run = tool().arg("benchmark").arg(&missing).run();
    assert_eq!(run.status.code(), Some(1));
    assert!(
        cli::stderr(&run).contains("nowhere.json"),
        "{}",
        cli::stderr(&run)
    );
    let run = tool()
        .arg("benchmark")
        .arg(&missing)
        .arg("--model")
        .arg(&missing)
        .run();
    assert_eq!(run.status.code(), Some(2));
    assert!(cli::stderr(&run).contains("cannot be used with"));
}

/// A reader that closes the pipe early (`gearbox-nvh sweep | head -1`) ends the program
/// quietly with success, not with a panic: here the pipe is closed before the first line.
#[test]
fn a_pipe_closed_before_the_first_line_ends_quietly() {
    for command in ["sweep", "modes", "static"] {
        let mut child = tool()
            .args(
                [command, "--points", "50"]
                    .iter()
                    .take(if command == "sweep" { 3 } else { 1 }),
            )
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{command}: {err}");
        assert!(!err.contains("panicked"), "{command}: {err}");
    }
}

/// `package --library` ships only an ELF shared object that exports the FMI 2.0 functions:
/// a text file, an executable and a shared library without them are refused, naming the file
/// and the reason, and no FMU is written. The library of this machine's build needs its newer
/// glibc, and package says so.
#[test]
fn package_refuses_a_library_that_is_not_an_fmu_binary() {
    let dir = scratch("package_library");
    let text = dir.join("notes.so");
    std::fs::write(&text, "root:x:0:0:root:/root:/bin/bash\n").unwrap();
    // An executable (a position-independent one is an ELF shared object too, without the FMI
    // functions) and a shared library without them.
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_gearbox-nvh"));
    let libc = [
        "/lib/x86_64-linux-gnu/libm.so.6",
        "/usr/lib/x86_64-linux-gnu/libm.so.6",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.exists());
    let mut cases = vec![
        (text.clone(), "is not an ELF shared object"),
        (
            exe,
            "does not export the FMI 2.0 functions fmi2GetTypesPlatform",
        ),
    ];
    if let Some(l) = libc {
        cases.push((
            l,
            "does not export the FMI 2.0 functions fmi2GetTypesPlatform",
        ));
    }
    for (library, reason) in cases {
        let out = dir.join("refused.fmu");
        let run = tool()
            .args(["package", "--no-licenses", "-o"])
            .arg(&out)
            .arg("--library")
            .arg(&library)
            .run();
        let err = cli::stderr(&run);
        assert_eq!(run.status.code(), Some(1), "{}: {err}", library.display());
        assert!(
            err.contains(&library.display().to_string()) && err.contains(reason),
            "{err}"
        );
        assert!(!out.exists());
    }
    let lib = test_support::fmi::library_path();
    let check = gearbox_nvh_cli::package::check_library(&lib).unwrap();
    let run = tool()
        .args(["package", "--no-licenses", "-o"])
        .arg(dir.join("ok.fmu"))
        .arg("--library")
        .arg(&lib)
        .run_ok();
    let note = cli::stderr(&run).contains("for the portable FMU")
        || cli::stderr(&run).contains("For the portable FMU");
    assert_eq!(note, check.glibc.is_some_and(|(_, minor)| minor > 17));
}

/// The Campbell diagram's crossings: each at the closed-form speed `60 f_n / (h z_p)` of its
/// mode and mesh harmonic (and at `f_n / (GMF +- shaft)` for the sidebands), and the order
/// sweep's resonance peaks (a second method: the forced response) at the 1x GMF crossings,
/// within the shift damping gives them.
#[test]
fn campbell_crossings_are_where_the_sweep_resonates() {
    use gearbox_nvh::analysis::modes::Modes;
    use gearbox_nvh::analysis::sweep::sweep;
    let dir = scratch("campbell");
    let (csv, png) = (dir.join("crossings.csv"), dir.join("campbell.png"));
    tool()
        .args(["campbell", "--to", "6000", "--out"])
        .arg(&csv)
        .arg("--plot")
        .arg(&png)
        .run_ok();
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    assert!(dir.join("crossings.csv.manifest.json").exists());
    let model = gearbox_nvh::model::Model::benchmark();
    let f = Modes::compute(&model.structure()).frequencies_hz();
    let z = f64::from(model.spec().meshes[0].pinion.teeth);
    let rows: Vec<(f64, String, usize, f64)> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].parse().unwrap(),
                c[1].to_string(),
                c[2].parse().unwrap(),
                c[3].parse().unwrap(),
            )
        })
        .collect();
    let zg = f64::from(model.spec().meshes[0].gear.teeth);
    for (rpm, order, mode, fr) in &rows {
        assert_eq!(*fr, f[mode - 1]);
        let per_rpm = if let Some(h) = order
            .strip_prefix("gr ")
            .and_then(|o| o.strip_suffix("x GMF"))
        {
            h.parse::<f64>().unwrap() * z / 60.0
        } else if order == "gr GMF + 1x gr_pinion" {
            (z + 1.0) / 60.0
        } else if order == "gr GMF - 1x gr_pinion" {
            (z - 1.0) / 60.0
        } else if order == "gr GMF + 1x gr_gear" {
            (z + z / zg) / 60.0
        } else if order == "gr GMF - 1x gr_gear" {
            (z - z / zg) / 60.0
        } else if order == "1x gr_pinion" {
            1.0 / 60.0
        } else if order == "1x gr_gear" {
            z / zg / 60.0
        } else {
            panic!("unexpected order {order}")
        };
        assert!(
            (rpm - fr / per_rpm).abs() < 1e-9 * rpm,
            "{order} mode {mode}: {rpm}"
        );
    }
    let first: Vec<f64> = rows
        .iter()
        .filter(|r| r.1 == "gr 1x GMF")
        .map(|r| r.0)
        .collect();
    assert_eq!(first.len(), 3, "{rows:?}");
    let peaks = sweep(&model, 1, 1000.0, 6000.0, 501).peaks;
    for c in &first {
        let nearest = peaks
            .iter()
            .map(|p| p.rpm)
            .min_by(|a, b| (a - c).abs().total_cmp(&(b - c).abs()))
            .unwrap();
        println!("1x GMF crossing {c:.1} rpm, sweep peak {nearest:.1} rpm");
        assert!((nearest - c).abs() < 0.01 * c, "{c} vs {nearest}");
    }
}

/// `excitation check` of a descriptor with known content (TE `a1 cos phi + a2 cos(2 phi + 0.3)`,
/// stiffness `k0 (1 + eps cos phi)`): the order spectrum's amplitudes are the coefficients, the
/// mean compression under the load `F` is the closed form `F / (k0 sqrt(1 - eps^2))`, and a
/// malformed file is refused with the loader's message.
#[test]
fn excitation_check_reports_the_descriptors_order_spectrum() {
    let dir = scratch("excitation_check");
    let (a1, a2, k0, eps, load) = (1.5, 0.4, 800.0, 0.1, 2.0);
    let deg: Vec<f64> = (0..120).map(|k| 3.0 * k as f64).collect();
    let te: Vec<f64> = deg
        .iter()
        .map(|d| {
            let p = d.to_radians();
            a1 * p.cos() + a2 * (2.0 * p + 0.3).cos()
        })
        .collect();
    let k: Vec<f64> = deg
        .iter()
        .map(|d| k0 * (1.0 + eps * d.to_radians().cos()))
        .collect();
    let file = dir.join("known.json");
    let v = serde_json::json!({
        "format": "gearbox-nvh-excitation", "version": 1, "label": "known Fourier content",
        "synthetic": true, "source": "the test", "pinion_teeth": 23, "gear_teeth": 67,
        "angle": {"quantity": "mesh_phase", "unit": "deg", "zero_at": 0.0,
                  "phase_reference": "phi = 0 at the first knot"},
        "units": {"te": "um", "stiffness": "N/um", "load": "kN"}, "te_kind": "unloaded",
        "levels": [{"load": load, "angle": deg, "te": te, "stiffness": k}]
    });
    std::fs::write(&file, v.to_string()).unwrap();
    let csv = dir.join("spectrum.csv");
    let run = tool()
        .args(["excitation", "check"])
        .arg(&file)
        .args(["--harmonics", "3", "--out"])
        .arg(&csv)
        .arg("--plot")
        .arg(dir.join("cycle.png"))
        .run_ok();
    let said = cli::stdout(&run);
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-5 * y.abs().max(1e-3);
    assert!(close(rows[0][2], a1) && close(rows[1][2], a2), "{rows:?}");
    assert!(rows[2][2] < 1e-5, "{rows:?}");
    assert!(close(rows[0][4], eps * k0) && rows[1][4] < 1e-4, "{rows:?}");
    // Mean compression e_mean + F mean(1/k), e_mean = 0: F / (k0 sqrt(1 - eps^2)) in um.
    let compression = load * 1e3 / (k0 * (1.0 - eps * eps).sqrt());
    assert!(
        said.contains(&format!("mean compression {compression:.4} um")),
        "{said}\n{compression}"
    );
    assert!(said.contains("mean stiffness 800.0000 N/um"), "{said}");
    assert!(std::fs::metadata(dir.join("cycle.png")).unwrap().len() > 20_000);
    // A malformed descriptor: the loader's message, with the file.
    let mut bad = v.clone();
    bad["levels"][0]["stiffness"][5] = serde_json::json!(-1.0);
    std::fs::write(dir.join("bad.json"), bad.to_string()).unwrap();
    let run = tool()
        .args(["excitation", "check"])
        .arg(dir.join("bad.json"))
        .run();
    assert_eq!(run.status.code(), Some(1));
    let err = cli::stderr(&run);
    assert!(
        err.contains("bad.json") && err.contains("stiffness"),
        "{err}"
    );
}
