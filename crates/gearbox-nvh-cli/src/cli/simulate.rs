//! `gearbox-nvh simulate [MODEL.json] --speed 3000 --t-end 0.5 --dt-out 1e-5 --out run.csv`
//! with `--ramp FROM:TO:SECONDS` for run-ups, `--drive-torque/--load-torque` for torque-driven
//! models, solver choices, and `--plot PNG` (time history; for ramps also an order map).

use super::manifest::{write_manifest, RunRecord};
use super::plot::{heat_map, stacked_plot, HeatMap, Panel};
use super::{load_model, prepare_output, LoadedModel};
use clap::{Args, ValueEnum};
use gearbox_nvh::model::format::Drive;
use gearbox_nvh::transient::{Input, Method, SimError, Simulator, SolverOptions, ValueKind};
use serde_json::json;
use std::f64::consts::PI;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MethodArg {
    /// DOP853, adaptive, dense output.
    Explicit,
    /// TR-BDF2, L-stable, for stiff models.
    Implicit,
    /// Exponential integrator, exact for the structure (linear time-invariant models only).
    Exponential,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// Model file (default: the built-in benchmark).
    pub model: Option<PathBuf>,
    /// Pinion speed, rpm (speed-driven: the constant input; torque-driven: the initial speed).
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Run-up or run-down `FROM:TO:SECONDS` (rpm, rpm, s), linear in time, then constant.
    #[arg(long, value_name = "FROM:TO:SECONDS", allow_hyphen_values = true)]
    pub ramp: Option<String>,
    /// End time, s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.5)]
    pub t_end: f64,
    /// Output interval, s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-5)]
    pub dt_out: f64,
    /// Static mesh force F0, N.
    #[arg(long, allow_negative_numbers = true)]
    pub mesh_load: Option<f64>,
    /// Driving torque on the pinion, N m (torque-driven models).
    #[arg(long, allow_negative_numbers = true)]
    pub drive_torque: Option<f64>,
    /// Load torque on the gear, N m (torque-driven models).
    #[arg(long, allow_negative_numbers = true)]
    pub load_torque: Option<f64>,
    /// Integration method (default: the model file's `solver.method`).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Largest internal step, s.
    #[arg(long, allow_negative_numbers = true)]
    pub max_step: Option<f64>,
    /// Integrate in modal coordinates: the modes below this frequency, Hz, and the static
    /// corrections of every loaded direction (0: the model's own coordinates; default: the
    /// model file's `solver.modal_cutoff`). For large superelements.
    #[arg(long, allow_negative_numbers = true, value_name = "HZ")]
    pub modal_cutoff: Option<f64>,
    /// LTCA or measured excitation descriptor (JSON or CSV, docs/excitation.md) for a mesh:
    /// `MESH=FILE`, or `FILE` for the first mesh; once per mesh. It replaces the mesh's
    /// analytic transmission error and stiffness variation.
    #[arg(long, value_name = "[MESH=]FILE")]
    pub excitation: Vec<String>,
    /// CSV: `time` and every output variable (with a manifest beside it).
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// Time-history PNG; for ramps also `<name>_ordermap.png`.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    pub from: f64,
    pub to: f64,
    pub seconds: f64,
}

/// Parse `FROM:TO:SECONDS`.
pub fn parse_ramp(s: &str) -> Result<Ramp, String> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad = || format!("--ramp {s}: expected FROM:TO:SECONDS, e.g. 1000:6000:2.0");
    if parts.len() != 3 {
        return Err(bad());
    }
    let num = |p: &str| p.trim().parse::<f64>().map_err(|_| bad());
    let r = Ramp {
        from: num(parts[0])?,
        to: num(parts[1])?,
        seconds: num(parts[2])?,
    };
    if ![r.from, r.to, r.seconds].iter().all(|v| v.is_finite()) || r.seconds <= 0.0 {
        return Err(format!(
            "--ramp {s}: speeds must be finite and the duration > 0"
        ));
    }
    Ok(r)
}

fn check(a: &SimulateArgs) -> Result<Option<Ramp>, String> {
    if !(a.t_end.is_finite() && a.t_end > 0.0) {
        return Err(format!("--t-end {}: must be a positive time in s", a.t_end));
    }
    if !(a.dt_out.is_finite() && a.dt_out > 0.0) {
        return Err(format!(
            "--dt-out {}: must be a positive time in s",
            a.dt_out
        ));
    }
    if a.t_end / a.dt_out > 2e7 {
        return Err(format!(
            "--t-end {} / --dt-out {} gives more than 2e7 output rows",
            a.t_end, a.dt_out
        ));
    }
    let ramp = a.ramp.as_deref().map(parse_ramp).transpose()?;
    if ramp.is_some() && a.speed.is_some() {
        return Err("--speed and --ramp exclude each other".into());
    }
    Ok(ramp)
}

/// The model with the command-line operating point applied (re-validated).
fn operating_model(
    a: &SimulateArgs,
    loaded: &LoadedModel,
    ramp: Option<Ramp>,
) -> Result<gearbox_nvh::model::Model, String> {
    let mut model = loaded.model.clone();
    let torque = model.spec().operating.drive == Drive::Torque;
    if !torque && (a.drive_torque.is_some() || a.load_torque.is_some()) {
        return Err("--drive-torque/--load-torque need a torque-driven model (operating.drive = \"torque\")".into());
    }
    if torque && ramp.is_some() {
        return Err("--ramp prescribes the speed: it needs a speed-driven model (operating.drive = \"speed\")".into());
    }
    let speed = a.speed.or(ramp.map(|r| r.from));
    let settings = [
        ("op_speed", speed),
        ("op_mesh_load", a.mesh_load),
        ("op_drive_torque", a.drive_torque),
        ("op_load_torque", a.load_torque),
    ];
    for (name, value) in settings {
        if let Some(v) = value {
            model = model.with_parameter(name, v).map_err(|e| e.to_string())?;
        }
    }
    // The ramp's end speed is an operating speed too: the model's own check refuses it.
    if let Some(r) = ramp {
        model.with_parameter("op_speed", r.to).map_err(|e| {
            format!(
                "--ramp {}:{}:{}, its end speed: {e}",
                r.from, r.to, r.seconds
            )
        })?;
    }
    Ok(model)
}

fn solver_options(a: &SimulateArgs, model: &gearbox_nvh::model::Model) -> SolverOptions {
    let mut o = SolverOptions::from_model(model);
    if let Some(m) = a.method {
        o.method = match m {
            MethodArg::Explicit => Method::Explicit,
            MethodArg::Implicit => Method::Implicit,
            MethodArg::Exponential => Method::Exponential,
        };
    }
    o.rtol = a.rtol.unwrap_or(o.rtol);
    o.atol = a.atol.unwrap_or(o.atol);
    o.max_step = a.max_step.unwrap_or(o.max_step);
    o.modal_cutoff = a.modal_cutoff.unwrap_or(o.modal_cutoff);
    o
}

/// Columns kept in memory for the summary and the plots.
struct History {
    time: Vec<f64>,
    speed: Vec<f64>,
    /// Every `<coord>_u`.
    u: Vec<Vec<f64>>,
    force: Vec<f64>,
    pressure: Vec<f64>,
}

struct Columns {
    u: Vec<usize>,
    force: Option<usize>,
    pressure: Option<usize>,
}

/// Load each `--excitation [MESH=]FILE`, check it against its mesh and hand it to the
/// simulator; the manifest entries (mesh, file, SHA-256).
fn apply_excitations(
    args: &[String],
    model: &gearbox_nvh::model::Model,
    sim: &mut Simulator,
) -> Result<serde_json::Value, String> {
    use gearbox_nvh::excitation::{Descriptor, Excitation};
    use sha2::Digest;
    let meshes = &model.spec().meshes;
    let mut seen = Vec::new();
    let mut entries = Vec::new();
    for arg in args {
        let (mesh, file) = match arg.split_once('=') {
            Some((m, f)) => (m.trim(), f.trim()),
            None => (meshes.first().map_or("", |m| m.name.as_str()), arg.trim()),
        };
        let j = meshes.iter().position(|m| m.name == mesh).ok_or_else(|| {
            let names: Vec<&str> = meshes.iter().map(|m| m.name.as_str()).collect();
            format!(
                "--excitation {arg}: the model has no mesh `{mesh}` (its meshes: {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )
        })?;
        if seen.contains(&j) {
            return Err(format!(
                "--excitation {arg}: mesh `{mesh}` has a descriptor already"
            ));
        }
        seen.push(j);
        let path = Path::new(file);
        let d = Descriptor::load(path).map_err(|e| format!("--excitation {arg}: {e}"))?;
        let exc = Excitation::from_descriptor(&meshes[j], &d)
            .map_err(|e| format!("--excitation {arg}: {e}"))?;
        sim.set_mesh_excitation(j, &exc)
            .map_err(|e| e.to_string())?;
        let bytes = std::fs::read(path).map_err(|e| format!("--excitation {arg}: {e}"))?;
        let hash = sha2::Sha256::digest(&bytes);
        let hex: String = hash.iter().map(|b| format!("{b:02x}")).collect();
        println!("mesh {mesh}: excitation descriptor {file}");
        entries.push(json!({"mesh": mesh, "file": file, "sha256": hex}));
    }
    Ok(json!(entries))
}

/// Print each transfer-vector receiver's FIR; their manifest entries.
fn transfer_receivers(sim: &Simulator) -> serde_json::Value {
    let atv = sim.transfer_receivers();
    let entries: Vec<serde_json::Value> = (0..atv.receivers())
        .map(|k| {
            let (name, fir) = atv.fir(k);
            println!(
                "transfer-vector receiver {name}: causal FIR of {} taps at {} Hz per patch, dropping {:.1e} of its kernel{}",
                fir.taps,
                fir.rate_hz,
                fir.error,
                if fir.error > 1e-3 { " (a delay short against the band edge's pulse)" } else { "" }
            );
            json!({"name": name, "taps": fir.taps, "rate_hz": fir.rate_hz, "dropped": fir.error})
        })
        .collect();
    json!(entries)
}

pub fn run(a: &SimulateArgs) -> Result<(), String> {
    let ramp = check(a)?;
    let loaded = load_model(a.model.as_deref())?;
    let model = operating_model(a, &loaded, ramp)?;
    let options = solver_options(a, &model);
    let mut sim = Simulator::new(&model, &options).map_err(|e| e.to_string())?;
    let excitations = apply_excitations(&a.excitation, &model, &mut sim)?;
    let basis = sim.basis().map(|b| {
        println!(
            "modal coordinates: {} modes below {} Hz and {} static corrections for {} DOFs; truncation measure {:.2e}{}",
            b.modes,
            b.cutoff_hz,
            b.corrections,
            b.dof(),
            b.truncation,
            if b.truncation > 0.01 { " (above 1 %: raise --modal-cutoff)" } else { "" }
        );
        json!({"cutoff_hz": b.cutoff_hz, "modes": b.modes, "corrections": b.corrections,
               "dof": b.dof(), "truncation": b.truncation})
    });
    let firs = transfer_receivers(&sim);
    let specs = Simulator::output_specs(&model);
    let find = |n: &str| specs.iter().position(|s| s.name == n);
    let cols = Columns {
        u: model
            .spec()
            .coordinates
            .iter()
            .filter_map(|c| find(&format!("{}_u", c.name)))
            .collect(),
        force: model
            .spec()
            .meshes
            .first()
            .and_then(|m| find(&format!("{}_mesh_force", m.name))),
        pressure: find("ac_p"),
    };
    let mut csv = match &a.out {
        Some(p) => Some(open_csv(p, &specs)?),
        None => None,
    };
    let mut hist = History {
        time: Vec::new(),
        speed: Vec::new(),
        u: vec![Vec::new(); cols.u.len()],
        force: Vec::new(),
        pressure: Vec::new(),
    };
    if let Some(r) = ramp {
        sim.set_input_derivative(Input::Speed, 1, (r.to - r.from) / r.seconds);
    }
    let started = Instant::now();
    let rows = (a.t_end / a.dt_out).round().max(1.0) as u64;
    // On a terminal a bar with the time to go; nothing when stderr is piped or redirected.
    let bar = indicatif::ProgressBar::new(rows).with_style(
        indicatif::ProgressStyle::with_template(
            "simulating {bar:40} {percent:>3}% of {msg} s, {eta} to go",
        )
        .map_err(|e| e.to_string())?,
    );
    bar.set_message(format!("{}", a.t_end));
    let mut result: Result<(), SimError> = Ok(());
    record(&sim, &cols, &mut hist, csv.as_mut(), &specs)?;
    for k in 1..=rows {
        let t = (k as f64 * a.dt_out).min(a.t_end);
        if let Some(r) = ramp {
            if sim.time() < r.seconds && t >= r.seconds {
                result = sim.advance_to(r.seconds);
                if result.is_err() {
                    break;
                }
                sim.set_input(Input::Speed, r.to);
            }
        }
        result = sim.advance_to(t);
        if result.is_err() {
            break;
        }
        record(&sim, &cols, &mut hist, csv.as_mut(), &specs)?;
        bar.set_position(k);
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    if let Some(w) = csv.as_mut() {
        w.flush()
            .map_err(|e| format!("cannot write the CSV: {e}"))?;
    }
    let stats = sim.stats();
    println!(
        "simulated {:.6} s in {:.3} s wall ({:.1} simulated s per wall s): {} steps, {} rejected, {} contact events",
        sim.time(),
        wall,
        sim.time() / wall.max(1e-9),
        stats.steps,
        stats.rejected,
        stats.events
    );
    let amplitudes = if ramp.is_none() && model.spec().operating.drive == Drive::Speed {
        steady_amplitudes(&model, &hist)
    } else {
        Vec::new()
    };
    let order_levels = match ramp {
        Some(r) => ramp_order_levels(&model, &hist, r, 1, RAMP_SEGMENTS),
        None => Vec::new(),
    };
    if !order_levels.is_empty() {
        println!("receiver level of 1x GMF against speed (tracked over the ramp):");
        for (rpm, db) in &order_levels {
            println!("  {rpm:8.1} rpm: {db:7.2} dB");
        }
    }
    for a in &amplitudes {
        let (name, amp, window) = (&a.coordinate, a.amplitude, a.window);
        if a.settled() {
            println!(
                "steady amplitude at 1x GMF over the last {window:.4} s: {name}_u = {amp:.5e}"
            );
        } else {
            println!(
                "amplitude at 1x GMF over the last {window:.4} s: {name}_u = {amp:.5e}, not settled ({:.1} % apart between the window's halves: run longer)",
                100.0 * a.change
            );
        }
    }
    if let Some(i) = find("ac_spl_steady") {
        match level_window_closed(&model, sim.time()) {
            Ok(()) => println!(
                "receiver level over whole mesh periods: {:.3} dB",
                sim.outputs()[i]
            ),
            Err(why) => println!("receiver level over whole mesh periods: not reported ({why})"),
        }
    }
    let mut outputs: Vec<PathBuf> = Vec::new();
    if let Some(p) = &a.out {
        outputs.push(p.clone());
    }
    if let Some(p) = &a.plot {
        outputs.extend(plots(p, &model, &hist, ramp.is_some(), a.dt_out)?);
        if let Some(r) = ramp {
            if let Some(cuts) = order_cuts(p, &model, &hist, r)? {
                outputs.push(cuts);
            }
        }
    }
    let status = match &result {
        Ok(()) => "ok".to_string(),
        Err(e) => format!("failed: {e}"),
    };
    if let Some(first) = outputs.first() {
        let rec = RunRecord {
            command: "simulate",
            model: &loaded,
            parameters: json!({
                "speed_rpm": a.speed, "ramp": ramp.map(|r| json!({"from_rpm": r.from, "to_rpm": r.to, "seconds": r.seconds})),
                "t_end": a.t_end, "dt_out": a.dt_out, "mesh_load": a.mesh_load,
                "drive_torque": a.drive_torque, "load_torque": a.load_torque,
                "method": format!("{:?}", options.method), "rtol": options.rtol, "atol": options.atol,
                "max_step": options.max_step, "modal": basis, "transfer_vectors": firs, "excitations": excitations, "ramp_order_levels": order_levels.iter().map(|(rpm, db)| json!({"rpm": rpm, "spl_db": db})).collect::<Vec<_>>(), "steps": stats.steps, "rejected_steps": stats.rejected,
                "contact_events": stats.events, "wall_seconds": wall,
                "steady_amplitudes": amplitudes.iter().map(|a| json!({"coordinate": a.coordinate, "u_amplitude": a.amplitude, "window_s": a.window, "settled": a.settled(), "change_between_halves": a.change})).collect::<Vec<_>>(),
            }),
            seed: None,
            status: &status,
            outputs: outputs.iter().map(|p| p.as_path()).collect(),
        };
        write_manifest(first, &rec)?;
    }
    result.map_err(|e| e.to_string())
}

fn open_csv(
    path: &Path,
    specs: &[gearbox_nvh::transient::VariableSpec],
) -> Result<std::io::BufWriter<std::fs::File>, String> {
    prepare_output(path)?;
    let f = std::fs::File::create(path)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    // The input speed beside the time: order analyses of a run-up need it (rotational
    // coordinates also have their `_speed` outputs).
    let mut header = String::from("time,rpm");
    for s in specs {
        header.push(',');
        header.push_str(&s.name);
    }
    writeln!(w, "{header}").map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    Ok(w)
}

fn record(
    sim: &Simulator,
    cols: &Columns,
    hist: &mut History,
    csv: Option<&mut std::io::BufWriter<std::fs::File>>,
    specs: &[gearbox_nvh::transient::VariableSpec],
) -> Result<(), String> {
    let o = sim.outputs();
    hist.time.push(sim.time());
    hist.speed.push(sim.input(Input::Speed));
    for (h, &i) in hist.u.iter_mut().zip(&cols.u) {
        h.push(o[i]);
    }
    if let Some(i) = cols.force {
        hist.force.push(o[i]);
    }
    if let Some(i) = cols.pressure {
        hist.pressure.push(o[i]);
    }
    if let Some(w) = csv {
        let mut line = format!("{},{}", sim.time(), sim.input(Input::Speed));
        for (v, s) in o.iter().zip(specs) {
            match s.kind {
                ValueKind::Integer => line.push_str(&format!(",{}", *v as i64)),
                ValueKind::Real => line.push_str(&format!(",{v:e}")),
            }
        }
        writeln!(w, "{line}").map_err(|e| format!("cannot write the CSV: {e}"))?;
    }
    Ok(())
}

/// Segments of a ramp's order levels in the summary, and in the order-cut plot.
const RAMP_SEGMENTS: usize = 10;
const CUT_SEGMENTS: usize = 60;

/// The receiver level of the first mesh's `order` x GMF against speed over a ramp: the ramp
/// in `segments` equal spans of time, in each the least-squares fit of
/// `c + a cos(order phi) + b sin(order phi)` to the pressure, `phi` the mesh phase (the
/// integral of the speed), reported at the span's mean speed. Empty without a receiver or a
/// mesh.
fn ramp_order_levels(
    model: &gearbox_nvh::model::Model,
    h: &History,
    r: Ramp,
    order: u32,
    segments: usize,
) -> Vec<(f64, f64)> {
    let Some(mesh) = model.spec().meshes.first() else {
        return Vec::new();
    };
    if h.pressure.len() != h.time.len() || h.time.len() < 2 * segments {
        return Vec::new();
    }
    let z = f64::from(mesh.pinion.teeth);
    // Mesh phase by the trapezoid rule over the recorded speeds (linear in a ramp: exact).
    let mut phase = vec![0.0; h.time.len()];
    for k in 1..h.time.len() {
        let dt = h.time[k] - h.time[k - 1];
        phase[k] = phase[k - 1] + 2.0 * PI * z / 60.0 * 0.5 * (h.speed[k] + h.speed[k - 1]) * dt;
    }
    let end = h.time.partition_point(|&t| t <= r.seconds);
    let span = end / segments;
    if span < 8 {
        return Vec::new();
    }
    let h_order = f64::from(order);
    (0..segments)
        .map(|s| {
            let range = s * span..(s + 1) * span;
            let mut ata = nalgebra::Matrix3::<f64>::zeros();
            let mut atb = nalgebra::Vector3::<f64>::zeros();
            for k in range.clone() {
                let (c, sn) = ((h_order * phase[k]).cos(), (h_order * phase[k]).sin());
                let row = nalgebra::Vector3::new(1.0, c, sn);
                ata += row * row.transpose();
                atb += row * h.pressure[k];
            }
            let amp = ata.lu().solve(&atb).map_or(f64::NAN, |x| x[1].hypot(x[2]));
            let rpm = h.speed[range.clone()].iter().sum::<f64>() / span as f64;
            (rpm, gearbox_nvh::analysis::acoustics::spl_of_peak(amp))
        })
        .collect()
}

/// The receiver's steady level is a result once a whole window of it has heard the run: the
/// first window closes `STEADY_WINDOW` after the start and holds the silence before the sound
/// arrives, so a level is reported from one window past the delay on.
fn level_window_closed(model: &gearbox_nvh::model::Model, t: f64) -> Result<(), String> {
    use gearbox_nvh::transient::acoustic::STEADY_WINDOW;
    let delay = model
        .spec()
        .acoustics
        .as_ref()
        .and_then(|a| a.receivers.first().map(|r| r.distance / a.sound_speed))
        .unwrap_or(0.0);
    let needed = delay + 2.0 * STEADY_WINDOW;
    if t >= needed {
        Ok(())
    } else {
        Err(format!(
            "the run ends at {t} s; the level needs {needed:.4} s: the sound's delay of {delay:.4} s and two {STEADY_WINDOW} s windows of whole mesh periods"
        ))
    }
}

/// A coordinate's displacement amplitude at 1x GMF over the run's last window, and the
/// relative change between the fits over the window's two halves.
struct Amplitude {
    coordinate: String,
    amplitude: f64,
    window: f64,
    change: f64,
}

impl Amplitude {
    /// Settled to 1 % between the window's halves.
    fn settled(&self) -> bool {
        self.change <= 0.01
    }
}

/// Amplitude of each coordinate's displacement at 1x GMF, least-squares fit of
/// `c + a cos(wt) + b sin(wt)` over the last fifth of the run (at most 0.1 s), and how far the
/// fits over its two halves are apart (a run that has not settled is not "steady").
fn steady_amplitudes(model: &gearbox_nvh::model::Model, h: &History) -> Vec<Amplitude> {
    let (Some(mesh), Some(&t_last)) = (model.spec().meshes.first(), h.time.last()) else {
        return Vec::new();
    };
    let omega = 2.0 * PI * f64::from(mesh.pinion.teeth) * model.spec().operating.speed_rpm / 60.0;
    let window = (0.2 * t_last).min(0.1);
    let start = h.time.partition_point(|&t| t < t_last - window);
    if h.time.len() - start < 8 || omega <= 0.0 {
        return Vec::new();
    }
    model
        .spec()
        .coordinates
        .iter()
        .zip(&h.u)
        .map(|(c, u)| {
            let (t, u) = (&h.time[start..], &u[start..]);
            let half = t.len() / 2;
            let (a, b) = (
                fit_amplitude(&t[..half], &u[..half], omega),
                fit_amplitude(&t[half..], &u[half..], omega),
            );
            let amplitude = fit_amplitude(t, u, omega);
            Amplitude {
                coordinate: c.name.clone(),
                amplitude,
                window,
                change: (a - b).abs() / amplitude.max(f64::MIN_POSITIVE),
            }
        })
        .collect()
}

/// `sqrt(a^2 + b^2)` of the least-squares fit `c + a cos(wt) + b sin(wt)`.
pub fn fit_amplitude(t: &[f64], u: &[f64], omega: f64) -> f64 {
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for (&ti, &ui) in t.iter().zip(u) {
        let r = nalgebra::Vector3::new(1.0, (omega * ti).cos(), (omega * ti).sin());
        ata += r * r.transpose();
        atb += r * ui;
    }
    match ata.lu().solve(&atb) {
        Some(x) => x[1].hypot(x[2]),
        None => f64::NAN,
    }
}

fn plots(
    path: &Path,
    model: &gearbox_nvh::model::Model,
    h: &History,
    ramp: bool,
    dt: f64,
) -> Result<Vec<PathBuf>, String> {
    let spec = model.spec();
    let radiating = spec
        .acoustics
        .as_ref()
        .and_then(|a| a.radiators.first())
        .map(|r| r.coordinate.clone())
        .unwrap_or_else(|| {
            spec.coordinates
                .last()
                .map(|c| c.name.clone())
                .unwrap_or_default()
        });
    let ci = spec
        .coordinates
        .iter()
        .position(|c| c.name == radiating)
        .unwrap_or(0);
    let u_label = format!("{radiating}_u [m]");
    let mut panels = vec![Panel {
        y_label: &u_label,
        y: &h.u[ci],
    }];
    if !h.force.is_empty() {
        panels.push(Panel {
            y_label: "mesh force [N]",
            y: &h.force,
        });
    }
    if !h.pressure.is_empty() {
        panels.push(Panel {
            y_label: "ac_p [Pa]",
            y: &h.pressure,
        });
    }
    if ramp {
        panels.push(Panel {
            y_label: "op_speed [rpm]",
            y: &h.speed,
        });
    }
    let title = format!("Transient response ({})", spec.name);
    stacked_plot(path, &title, "time [s]", &h.time, &panels)?;
    let mut out = vec![path.to_path_buf()];
    if ramp {
        let signal = if h.pressure.is_empty() {
            &h.u[ci]
        } else {
            &h.pressure
        };
        let map = order_map_path(path);
        let teeth = spec.meshes.first().map_or(1, |m| m.pinion.teeth);
        spectrogram(&map, signal, &h.speed, dt, teeth, !h.pressure.is_empty())?;
        out.push(map);
    }
    Ok(out)
}

/// The order cuts of a ramp, `<plot>_ordercuts.png`: the tracked 1x, 2x, 3x GMF receiver
/// levels and the overall level against speed, each order with the frequency-domain order
/// sweep's level at the same speeds (dashed). `None` without a receiver.
fn order_cuts(
    path: &Path,
    model: &gearbox_nvh::model::Model,
    h: &History,
    r: Ramp,
) -> Result<Option<PathBuf>, String> {
    use gearbox_nvh::analysis::sweep::OrderEvaluator;
    if h.pressure.is_empty() || model.spec().meshes.is_empty() {
        return Ok(None);
    }
    let mut series = Vec::new();
    for order in 1..=3u32 {
        let cut = ramp_order_levels(model, h, r, order, CUT_SEGMENTS);
        if cut.is_empty() {
            return Ok(None);
        }
        let ev = OrderEvaluator::new(model, order);
        let rpm: Vec<f64> = cut.iter().map(|c| c.0).collect();
        let swept: Vec<f64> = rpm.iter().map(|&n| ev.response(n).0.spl_db).collect();
        series.push(super::plot::Series {
            label: format!("{order}x GMF, transient"),
            x: rpm.clone(),
            y: cut.iter().map(|c| c.1).collect(),
            dashed: false,
        });
        series.push(super::plot::Series {
            label: format!("{order}x GMF, order sweep"),
            x: rpm,
            y: swept,
            dashed: true,
        });
    }
    // The overall level per span: the mean square of the pressure.
    let end = h.time.partition_point(|&t| t <= r.seconds);
    let span = end / CUT_SEGMENTS;
    let (rpm, overall): (Vec<f64>, Vec<f64>) = (0..CUT_SEGMENTS)
        .map(|s| {
            let k = s * span..(s + 1) * span;
            let p2 = h.pressure[k.clone()].iter().map(|p| p * p).sum::<f64>() / span as f64;
            let rpm = h.speed[k].iter().sum::<f64>() / span as f64;
            (rpm, 10.0 * (p2 / 4e-10).log10())
        })
        .unzip();
    series.push(super::plot::Series {
        label: "overall".into(),
        x: rpm,
        y: overall,
        dashed: false,
    });
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let out = path.with_file_name(format!("{stem}_ordercuts.png"));
    super::plot::series_plot(
        &out,
        &format!("Order cuts of the run-up ({})", model.spec().name),
        "input speed [rpm]",
        "receiver level [dB re 20 µPa]",
        &series,
    )?;
    Ok(Some(out))
}

fn order_map_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    path.with_file_name(format!("{stem}_ordermap.png"))
}

/// Short-time spectra (Hann, 50 % overlap) against speed: the order map of a run-up.
fn spectrogram(
    path: &Path,
    signal: &[f64],
    speed: &[f64],
    dt: f64,
    teeth: u32,
    pressure: bool,
) -> Result<(), String> {
    let n = 2048.min(signal.len() / 4).max(64);
    let hop = n / 2;
    let max_rpm = speed.iter().copied().fold(0.0, f64::max);
    let nyquist = 0.5 / dt;
    let f_max = (4.0 * f64::from(teeth) * max_rpm / 60.0).min(nyquist);
    let df = 1.0 / (n as f64 * dt);
    let bins = ((f_max / df) as usize).max(2);
    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
        .collect();
    let wsum: f64 = window.iter().sum();
    let (mut x, mut z) = (Vec::new(), Vec::new());
    let mut start = 0;
    while start + n <= signal.len() {
        let seg = &signal[start..start + n];
        let col: Vec<f64> = (0..bins)
            .map(|k| {
                let w = 2.0 * PI * k as f64 / n as f64;
                let (mut re, mut im) = (0.0, 0.0);
                for (i, (&s, &wi)) in seg.iter().zip(&window).enumerate() {
                    let (si, co) = (w * i as f64).sin_cos();
                    re += s * wi * co;
                    im -= s * wi * si;
                }
                let amp = 2.0 * re.hypot(im) / wsum;
                if pressure {
                    20.0 * (amp / (2f64.sqrt() * 20e-6)).max(1e-12).log10()
                } else {
                    20.0 * amp.max(1e-30).log10()
                }
            })
            .collect();
        x.push(speed[start + n / 2]);
        z.push(col);
        start += hop;
    }
    if x.len() < 2 {
        return Err(
            "the run is too short for an order map (need at least 4 windows of output)".into(),
        );
    }
    let y: Vec<f64> = (0..bins).map(|k| k as f64 * df).collect();
    let unit = if pressure {
        "level [dB re 20 µPa]"
    } else {
        "dB re 1 m"
    };
    let title = "Order map: spectrum against speed, 60 dB range";
    // The mesh orders over the map: f = h z_p n / 60.
    let lines: Vec<(String, f64)> = (1..=3)
        .map(|h| (format!("{h}x GMF"), f64::from(h) * f64::from(teeth) / 60.0))
        .collect();
    heat_map(
        path,
        &HeatMap {
            title,
            x_label: "pinion speed [rpm]",
            y_label: "frequency [Hz]",
            z_label: unit,
            x: &x,
            y: &y,
            z: &z,
            range: 60.0,
            lines: &lines,
        },
    )
}
