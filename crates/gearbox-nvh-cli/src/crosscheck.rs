//! Export in the layout of the FMI cross-check rules (github.com/modelica/fmi-cross-check):
//! `<dir>/fmus/2.0/cs/linux64/GearboxNVH/<version>/<Model>/` with `<Model>.fmu`,
//! `<Model>_ref.csv` (the library's own transient), `<Model>_ref.opt` and, where the case has
//! inputs, `<Model>_in.csv`. Three cases: the linear benchmark, a backlash case with light load
//! (contact loss), and a run-up through the input `op_speed`.
//!
//! The reference is computed the way a cross-check importer runs the FMU: on the grid
//! `t0 + n*h`, inputs linearly interpolated from `_in.csv` and set at the start of each step.

use crate::package::{write_fmu, FmuContents};
use gearbox_nvh::model::{Model, BENCHMARK_JSON};
use gearbox_nvh::transient::{Input, Simulator};
use std::path::{Path, PathBuf};

/// One exported case.
pub struct Case {
    pub model: Model,
    pub model_json: String,
    pub stop_time: f64,
    pub step: f64,
    /// (time, op_speed) points of `_in.csv`; empty: no inputs.
    pub speed_profile: Vec<(f64, f64)>,
    /// Output columns of `_ref.csv`.
    pub outputs: Vec<&'static str>,
}

fn variant(
    name: &str,
    description: &str,
    edit: impl FnOnce(&mut gearbox_nvh::model::ModelFile),
) -> Result<(Model, String), String> {
    let mut spec = Model::benchmark().spec().clone();
    spec.name = name.into();
    spec.description = description.into();
    edit(&mut spec);
    let text = serde_json::to_string_pretty(&spec).map_err(|e| e.to_string())?;
    let model = Model::from_json(&text, name).map_err(|e| e.to_string())?;
    Ok((model, text))
}

/// The three cross-check cases.
pub fn cases() -> Result<Vec<Case>, String> {
    let outputs = vec![
        "hsg_panel_u",
        "gr_dte",
        "gr_mesh_force",
        "gr_contact",
        "ac_p",
    ];
    let (backlash, backlash_json) = variant(
        "GearboxNVH_Backlash",
        "Benchmark with 0.1 um backlash and a light static load (20 N) at 3000 rpm: the mesh loses contact",
        |s| {
            s.meshes[0].backlash = 1e-7;
            s.operating.mesh_load = 20.0;
        },
    )?;
    let (runup, runup_json) = variant(
        "GearboxNVH_RunUp",
        "Benchmark run up from 1000 to 6000 rpm in 0.2 s through the input op_speed",
        |_| {},
    )?;
    Ok(vec![
        Case {
            model: Model::benchmark(),
            model_json: BENCHMARK_JSON.to_string(),
            stop_time: 0.1,
            step: 2e-5,
            speed_profile: Vec::new(),
            outputs: outputs.clone(),
        },
        Case {
            model: backlash,
            model_json: backlash_json,
            stop_time: 0.1,
            step: 2e-5,
            speed_profile: Vec::new(),
            outputs: outputs.clone(),
        },
        Case {
            model: runup,
            model_json: runup_json,
            stop_time: 0.2,
            step: 5e-5,
            speed_profile: vec![(0.0, 1000.0), (0.2, 6000.0)],
            outputs: vec!["op_speed", "hsg_panel_u", "gr_dte", "ac_p"],
        },
    ])
}

fn interpolate(profile: &[(f64, f64)], t: f64) -> f64 {
    match profile.iter().position(|p| p.0 > t) {
        None => profile.last().map_or(0.0, |p| p.1),
        Some(0) => profile[0].1,
        Some(i) => {
            let (a, b) = (profile[i - 1], profile[i]);
            a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
        }
    }
}

/// The reference CSV of a case: the library's transient on the cross-check grid.
pub fn reference_csv(c: &Case) -> Result<String, String> {
    let specs = Simulator::output_specs(&c.model);
    let inputs = Simulator::input_specs(&c.model);
    let options = gearbox_nvh_fmu::instance::solver_options(&c.model);
    let mut sim = Simulator::new(&c.model, &options).map_err(|e| e.to_string())?;
    sim.set_time(0.0);
    for s in &inputs {
        sim.set_input(s.input, s.start);
    }
    let mut cols = Vec::new();
    for name in &c.outputs {
        if *name == "op_speed" {
            cols.push(None);
        } else {
            let k = specs
                .iter()
                .position(|s| s.name == *name)
                .ok_or_else(|| format!("no output {name}"))?;
            cols.push(Some(k));
        }
    }
    let mut text = format!(
        "\"time\",{}\n",
        c.outputs
            .iter()
            .map(|n| format!("\"{n}\""))
            .collect::<Vec<_>>()
            .join(",")
    );
    let n_steps = (c.stop_time / c.step).round() as usize;
    let mut speed = sim.input(Input::Speed);
    let mut row = |t: f64, sim: &Simulator, speed: f64| {
        text.push_str(&format!("{t:e}"));
        for col in &cols {
            let v = match col {
                Some(k) => sim.outputs()[*k],
                None => speed,
            };
            text.push_str(&format!(",{v:e}"));
        }
        text.push('\n');
    };
    if !c.speed_profile.is_empty() {
        speed = interpolate(&c.speed_profile, 0.0);
        sim.set_input(Input::Speed, speed);
    }
    row(0.0, &sim, speed);
    for n in 0..n_steps {
        let t = n as f64 * c.step;
        if !c.speed_profile.is_empty() {
            speed = interpolate(&c.speed_profile, t);
            sim.set_input(Input::Speed, speed);
        }
        // the importer's arithmetic (fmpy): doStep(t_n, t_{n+1} - t_n) with t_n = n*h
        let t_next = (n + 1) as f64 * c.step;
        sim.advance_to(t + (t_next - t))
            .map_err(|e| e.to_string())?;
        row((n + 1) as f64 * c.step, &sim, speed);
    }
    Ok(text)
}

/// Write the cross-check tree under `dir`; returns the model directories.
pub fn export(dir: &Path, library: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for c in cases()? {
        let name = c.model.spec().name.clone();
        let md = dir
            .join("fmus/2.0/cs/linux64/GearboxNVH")
            .join(env!("CARGO_PKG_VERSION"))
            .join(&name);
        std::fs::create_dir_all(&md).map_err(|e| format!("{}: {e}", md.display()))?;
        write_fmu(
            &FmuContents {
                model: &c.model,
                model_json: &c.model_json,
                model_dir: None,
                library,
                licenses: None,
                excitation: None,
            },
            &md.join(format!("{name}.fmu")),
        )?;
        let w = |file: String, text: String| {
            std::fs::write(md.join(&file), text).map_err(|e| format!("{file}: {e}"))
        };
        w(format!("{name}_ref.csv"), reference_csv(&c)?)?;
        w(
            format!("{name}_ref.opt"),
            format!(
                "StartTime, 0.0\nStopTime, {}\nStepSize, {}\nRelTol, 1e-4\n",
                c.stop_time, c.step
            ),
        )?;
        if !c.speed_profile.is_empty() {
            let mut t = String::from("\"time\",\"op_speed\"\n");
            for (a, b) in &c.speed_profile {
                t.push_str(&format!("{a},{b}\n"));
            }
            w(format!("{name}_in.csv"), t)?;
        }
        w(
            "ReadMe.txt".into(),
            format!(
                "{name}: {}\nExported by GearboxNVH {} (gearbox-nvh package --cross-check). The reference is the\nlibrary's own transient on the grid t0 + n*StepSize with inputs set at the start of each step.\n",
                c.model.spec().description,
                env!("CARGO_PKG_VERSION")
            ),
        )?;
        out.push(md);
    }
    Ok(out)
}
