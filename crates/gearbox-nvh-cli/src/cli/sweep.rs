//! `gearbox-nvh sweep [MODEL.json] --from 1000 --to 6000 --order 1 [--out CSV] [--plot PNG]`

use super::manifest::{write_manifest, RunRecord};
use super::plot::{line_plot, LinePlot};
use super::{load_model, write_file};
use clap::Args;
use gearbox_nvh::analysis::acoustics::spl_of_peak;
use gearbox_nvh::analysis::mesh_frequency;
use gearbox_nvh::analysis::sweep::{sweep_with, OrderEvaluator};
use serde_json::json;
use std::fmt::Write;
use std::path::PathBuf;

#[derive(Args)]
pub struct SweepArgs {
    /// Model file (default: the built-in benchmark).
    pub model: Option<PathBuf>,
    /// First pinion speed, rpm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1000.0)]
    pub from: f64,
    /// Last pinion speed, rpm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 6000.0)]
    pub to: f64,
    /// Mesh order (1 = gear-mesh frequency).
    #[arg(long, default_value_t = 1)]
    pub order: u32,
    /// Evenly spaced speeds before peak refinement.
    #[arg(long, default_value_t = 501)]
    pub points: usize,
    /// CSV of rpm, frequency, panel u/v/a and level (`spl_db` dB(Z) and `spl_dba` dB(A), re
    /// 20 uPa), the ERP level `erp_db` (dB re 1 pW) when the
    /// model has radiating patches, then the displacement amplitude of every
    /// output point (`<point>_u`; a superelement's recovered outputs), with a manifest beside it.
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// PNG of level against speed with the mode crossings marked.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// Frequency response: `direct` (the dynamic stiffness solved at every speed) or `modal`
    /// (modal superposition below --cutoff with the static correction of the other modes: one
    /// eigen-solution for the sweep, for large models; its truncation check is printed).
    #[arg(long, value_enum, default_value_t = Method::Direct)]
    pub method: Method,
    /// Modal cut-off, Hz (default: three times the highest excitation frequency).
    #[arg(long, allow_negative_numbers = true, value_name = "HZ")]
    pub cutoff: Option<f64>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    Direct,
    Modal,
}

/// The seed's acceptance for a reduced basis: at most 1 % change after enrichment.
const ENRICHMENT_LIMIT: f64 = 0.01;

fn check(a: &SweepArgs) -> Result<(), String> {
    if !(a.from.is_finite() && a.to.is_finite() && a.from > 0.0 && a.to > a.from) {
        return Err(format!(
            "--from {} --to {}: need 0 < from < to (rpm)",
            a.from, a.to
        ));
    }
    if a.order == 0 {
        return Err("--order must be at least 1".into());
    }
    if a.points < 3 {
        return Err(format!("--points {}: need at least 3", a.points));
    }
    if let Some(c) = a.cutoff {
        if !(c.is_finite() && c > 0.0) {
            return Err(format!("--cutoff {c}: need a positive frequency in Hz"));
        }
        if a.method != Method::Modal {
            return Err("--cutoff applies to --method modal".into());
        }
    }
    Ok(())
}

pub fn run(a: &SweepArgs) -> Result<(), String> {
    check(a)?;
    let loaded = load_model(a.model.as_deref())?;
    let teeth = loaded
        .model
        .spec()
        .meshes
        .first()
        .map_or(1, |m| m.pinion.teeth);
    let top = mesh_frequency(f64::from(a.order), teeth, a.to);
    if let Some(ac) = &loaded.model.spec().acoustics {
        // Transfer vectors are interpolated, never extrapolated: the sweep must lie inside.
        let bottom = mesh_frequency(f64::from(a.order), teeth, a.from);
        gearbox_nvh::analysis::atv::check_range(ac, bottom.min(top), bottom.max(top))?;
    }
    let cutoff = a.cutoff.unwrap_or(3.0 * top);
    let ev = match a.method {
        Method::Direct => OrderEvaluator::new(&loaded.model, a.order),
        Method::Modal => OrderEvaluator::modal(&loaded.model, a.order, cutoff),
    };
    let sw = sweep_with(&ev, a.from, a.to, a.points);
    let mut truncation = serde_json::Value::Null;
    if let Some(m) = ev.modal_solver() {
        let (kept, all) = m.kept();
        let rpms: Vec<f64> = sw.points.iter().map(|p| p.rpm).collect();
        let (db, rel) = ev.enrichment_change(&rpms, 2.0 * cutoff);
        let rich = ev
            .enriched(2.0 * cutoff)
            .modal_solver()
            .map_or(kept, |r| r.kept().0);
        println!(
            "modal superposition: {kept} of {all} modes below {cutoff:.1} Hz, the others by their static correction; enriching the basis to {rich} modes changes the level by at most {db:.2e} dB and the watched displacement by {:.3} % at the swept speeds",
            100.0 * rel
        );
        if rel > ENRICHMENT_LIMIT {
            println!("warning: that is more than the 1 % a reduced basis may change after enrichment: raise --cutoff or use --method direct");
        }
        truncation = json!({"cutoff_hz": cutoff, "modes_kept": kept, "modes": all,
            "enrichment_modes": rich, "enrichment_change_db": db, "enrichment_change_rel": rel});
    }
    for p in &sw.peaks {
        println!(
            "peak: {:.2} dB at {:.2} rpm ({:.2} Hz), panel u = {:.5e} m",
            p.spl_db, p.rpm, p.frequency_hz, p.u
        );
    }
    if let Some(m) = sw.maximum() {
        println!("maximum: {:.3} dB at {:.1} rpm", m.spl_db, m.rpm);
    }
    for c in &sw.crossings {
        println!("mode crossing at {c:.1} rpm");
    }
    let mut outputs = Vec::new();
    if let Some(path) = &a.out {
        let mut csv = String::from("rpm,frequency_hz,u_m,v_m_s,a_m_s2,spl_db,spl_dba");
        let spec = loaded.model.spec();
        let erp = spec
            .acoustics
            .as_ref()
            .is_some_and(|a| !a.patches.is_empty());
        if erp {
            csv.push_str(",erp_db");
        }
        let atv: Vec<&str> = spec
            .acoustics
            .iter()
            .flat_map(|a| &a.transfer_vectors)
            .map(|t| t.name.as_str())
            .collect();
        for name in &atv {
            let _ = write!(csv, ",{name}_spl_db");
        }
        for pt in &spec.points {
            let unit = match pt.kind {
                gearbox_nvh::model::format::CoordinateKind::Rotational => "rad",
                _ => "m",
            };
            let _ = write!(csv, ",{}_u_{unit}", pt.name);
        }
        csv.push('\n');
        let evaluator = &ev;
        for p in &sw.points {
            let _ = write!(
                csv,
                "{},{},{},{},{},{},{}",
                p.rpm,
                p.frequency_hz,
                p.u,
                p.v,
                p.a,
                p.spl_db,
                // A pure tone: its A-weighted level is its level plus the weighting there.
                p.spl_db + gearbox_nvh::analysis::levels::a_weighting_db(p.frequency_hz)
            );
            if erp {
                let _ = write!(csv, ",{}", p.erp_db);
            }
            if !spec.points.is_empty() || !atv.is_empty() {
                let (_, q) = evaluator.response(p.rpm);
                let omega = 2.0 * std::f64::consts::PI * p.frequency_hz;
                for z in evaluator.transfer_pressures(&q, omega)? {
                    let _ = write!(csv, ",{}", spl_of_peak(z.norm()));
                }
                for z in evaluator.point_amplitudes(&q) {
                    let _ = write!(csv, ",{}", z.norm());
                }
            }
            csv.push('\n');
        }
        write_file(path, &csv)?;
        outputs.push(path.as_path());
    }
    if let Some(path) = &a.plot {
        let x: Vec<f64> = sw.points.iter().map(|p| p.rpm).collect();
        let y: Vec<f64> = sw.points.iter().map(|p| p.spl_db).collect();
        let marks: Vec<(String, f64)> = sw
            .crossings
            .iter()
            .enumerate()
            .map(|(i, &c)| (format!("mode {}", i + 1), c))
            .collect();
        let title = format!(
            "Receiver level, order {} sweep ({})",
            a.order,
            loaded.model.spec().name
        );
        line_plot(
            path,
            &LinePlot {
                title: &title,
                x_label: "pinion speed [rpm]",
                y_label: "level [dB re 20 µPa]",
                x: &x,
                y: &y,
                marks: &marks,
            },
        )?;
        outputs.push(path.as_path());
    }
    if let Some(first) = outputs.first() {
        let max = sw.maximum();
        let rec = RunRecord {
            command: "sweep",
            model: &loaded,
            parameters: json!({ "from_rpm": a.from, "to_rpm": a.to, "order": a.order, "points": a.points,
                "method": if a.method == Method::Modal { "modal" } else { "direct" }, "modal": truncation,
                "max_spl_db": max.map(|m| m.spl_db), "max_rpm": max.map(|m| m.rpm) }),
            seed: None,
            status: "ok",
            outputs: outputs.clone(),
        };
        write_manifest(first, &rec)?;
    }
    Ok(())
}
