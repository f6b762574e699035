//! `gearbox-nvh static [MODEL.json] [--json PATH]`: the static operating point a run starts
//! from and the linear analyses linearise about: shaft speeds, mesh forces and deflections,
//! bearing reactions, planet load shares and the force-balance residual.

use super::load_model;
use super::manifest::write_json_result;
use clap::Args;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use serde_json::{json, Map, Value};
use std::path::PathBuf;

#[derive(Args)]
pub struct StaticArgs {
    /// Model file (default: the built-in benchmark).
    pub model: Option<PathBuf>,
    /// Also write every value below as JSON (with a manifest).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
}

/// One printed group: heading, unit and the output names that belong to it.
struct Group {
    title: &'static str,
    unit: &'static str,
    names: Vec<String>,
}

pub fn run(a: &StaticArgs) -> Result<(), String> {
    let loaded = load_model(a.model.as_deref())?;
    let model = &loaded.model;
    let spec = model.spec();
    let sim =
        Simulator::new(model, &SolverOptions::from_model(model)).map_err(|e| e.to_string())?;
    let specs = Simulator::output_specs(model);
    let names: Vec<String> = specs.iter().map(|s| s.name.clone()).collect();
    let with = |suffix: &str| -> Vec<String> {
        names
            .iter()
            .filter(|n| n.ends_with(suffix))
            .cloned()
            .collect()
    };
    let bearings: Vec<String> = spec
        .bearings
        .iter()
        .map(|b| {
            b.force_output
                .clone()
                .unwrap_or_else(|| format!("{}_force", b.name))
        })
        .collect();
    let groups = [
        Group {
            title: "shaft speeds",
            unit: "rpm",
            names: with("_speed"),
        },
        Group {
            title: "mesh forces",
            unit: "N",
            names: with("_mesh_force"),
        },
        Group {
            title: "mesh deflections (dynamic TE)",
            unit: "m",
            names: with("_dte"),
        },
        Group {
            title: "bearing forces",
            unit: "N",
            names: bearings,
        },
        Group {
            title: "load shares",
            unit: "1",
            names: names
                .iter()
                .filter(|n| n.contains("_load_share["))
                .cloned()
                .collect(),
        },
    ];
    let value = |name: &str| {
        names
            .iter()
            .position(|n| n == name)
            .map(|i| sim.outputs()[i])
            .unwrap_or(f64::NAN)
    };
    println!(
        "model {}: static operating point ({:?} drive)",
        spec.name, spec.operating.drive
    );
    let mut out = Map::new();
    for g in &groups {
        if g.names.is_empty() {
            continue;
        }
        println!("{} [{}]", g.title, g.unit);
        for n in &g.names {
            let v = value(n);
            println!("  {n:<32} {v:>14.6e}");
            out.insert(n.clone(), json!(v));
        }
    }
    let residual = value("sol_static_residual");
    println!("force-balance residual {residual:.3e} of the largest applied load");
    out.insert("sol_static_residual".into(), json!(residual));
    if let Some(path) = &a.json {
        write_json_result(path, &Value::Object(out), "static", &loaded)?;
    }
    Ok(())
}
