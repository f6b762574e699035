//! Acoustic transfer vectors (docs/superelement.md, "Radiation"): a receiver's pressure from an
//! external acoustic solver's vectors over the radiating patches, against the compact
//! radiator's pressure when the vectors are those of a compact radiator (what the BEM gives for
//! a small baffled piston): `ATV(f) = i w rho S e^(-i w r/c) / (2 pi r)` per unit normal
//! velocity. Both file forms, and the refusals.

use gearbox_nvh::analysis::acoustics::spl_of_peak;
use gearbox_nvh::analysis::atv::check_range;
use gearbox_nvh::analysis::sweep::OrderEvaluator;
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use num_complex::Complex64;
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const RHO: f64 = 1.21;
const C: f64 = 343.0;
const AREA: f64 = 0.08;
const R: f64 = 1.0;

/// The compact radiator's transfer vector at `f` Hz.
fn compact(f: f64) -> Complex64 {
    let w = 2.0 * PI * f;
    Complex64::new(0.0, w * RHO * AREA / (2.0 * PI * R)) * Complex64::from_polar(1.0, -w * R / C)
}

fn dir(tag: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("atv_{tag}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Frequencies 10, 15, ... 6000 Hz (a coarse solver grid: the sweep falls between them).
fn grid() -> Vec<f64> {
    (0..=1198).map(|k| 10.0 + 5.0 * k as f64).collect()
}

fn csv(patch_values: impl Fn(f64) -> Vec<(String, Complex64)>) -> String {
    let mut s = String::from("frequency_hz,patch,re,im\n");
    for f in grid() {
        for (p, z) in patch_values(f) {
            s += &format!("{f},{p},{:.17e},{:.17e}\n", z.re, z.im);
        }
    }
    s
}

/// The benchmark with the panel as one patch of the radiator's area and a transfer-vector
/// receiver `ac_bem` over it (`tv`: its JSON, the file written to `dir`).
fn model_in(d: &Path, tv: serde_json::Value) -> Result<Model, String> {
    let mut v: serde_json::Value =
        serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON).unwrap();
    v["acoustics"]["patches"] = json!([{"name": "ac_panel_patch", "area": AREA,
        "normal": [{"coordinate": "hsg_panel", "factor": 1.0}]}]);
    v["acoustics"]["transfer_vectors"] = json!([tv]);
    Model::from_json_in(&v.to_string(), "atv", Some(d)).map_err(|e| e.to_string())
}

/// The largest difference of the transfer-vector receiver's level from the compact
/// receiver's over a sweep.
fn worst_level_difference(model: &Model) -> f64 {
    let ev = OrderEvaluator::new(model, 1);
    let mut worst: f64 = 0.0;
    for k in 0..=200 {
        let rpm = 1000.0 + 25.0 * k as f64;
        let (p, q) = ev.response(rpm);
        let omega = 2.0 * PI * p.frequency_hz;
        let z = ev.transfer_pressures(&q, omega).unwrap()[0];
        worst = worst.max((spl_of_peak(z.norm()) - p.spl_db).abs());
    }
    worst
}

#[test]
fn compact_radiator_vectors_give_the_compact_receivers_level() {
    let d = dir("csv");
    let one = |f: f64| vec![("ac_panel_patch".to_string(), compact(f))];
    std::fs::write(d.join("atv.csv"), csv(one)).unwrap();
    let model = model_in(&d, json!({"name": "ac_bem", "file": "atv.csv"})).unwrap();
    let e = worst_level_difference(&model);
    println!("CSV: largest level difference {e:.2e} dB");
    // Magnitude linear and phase linear in frequency: the interpolation is exact.
    assert!(e < 1e-9, "{e}");
    // The same in Matrix Market form (complex array, frequencies x patches).
    let d = dir("mtx");
    let f = grid();
    let mut mtx = format!(
        "%%MatrixMarket matrix array complex general\n{} 1\n",
        f.len()
    );
    for x in &f {
        let z = compact(*x);
        mtx += &format!("{:.17e} {:.17e}\n", z.re, z.im);
    }
    std::fs::write(d.join("atv.mtx"), mtx).unwrap();
    let model = model_in(
        &d,
        json!({"name": "ac_bem", "file": "atv.mtx", "frequencies_hz": f}),
    )
    .unwrap();
    let e = worst_level_difference(&model);
    println!("Matrix Market: largest level difference {e:.2e} dB");
    assert!(e < 1e-9, "{e}");
    // Interpolation is not extrapolation: a sweep outside the table is refused.
    let ac = model.spec().acoustics.as_ref().unwrap();
    assert!(check_range(ac, 100.0, 6000.0).is_ok());
    let e = check_range(ac, 100.0, 7000.0).unwrap_err();
    assert!(
        e.contains("atv.mtx") && e.contains("10 to 6000 Hz") && e.contains("7000.0"),
        "{e}"
    );
}

#[test]
fn bad_transfer_vectors_are_refused_with_the_file_line_and_reason() {
    let d = dir("bad");
    let refused = |name: &str, text: &str, extra: serde_json::Value| -> String {
        std::fs::write(d.join(name), text).unwrap();
        let mut tv = json!({"name": "ac_bem", "file": name});
        if let serde_json::Value::Object(m) = extra {
            for (k, v) in m {
                tv[k] = v;
            }
        }
        model_in(&d, tv).unwrap_err()
    };
    let says = |e: &str, parts: &[&str]| {
        for p in parts {
            assert!(e.contains(p), "`{p}` not in: {e}");
        }
    };
    let head = "frequency_hz,patch,re,im\n";
    says(
        &refused("a.csv", &format!("{head}100,ac_door,1,0\n"), json!({})),
        &[
            "transfer_vectors[0].file",
            "a.csv, line 2",
            "`ac_door` is not a patch",
        ],
    );
    says(
        &refused(
            "b.csv",
            &format!("{head}100,ac_panel_patch,1,x\n"),
            json!({}),
        ),
        &["b.csv, line 2", "im `x` is not a number"],
    );
    says(
        &refused(
            "c.csv",
            &format!("{head}200,ac_panel_patch,1,0\n100,ac_panel_patch,1,0\n"),
            json!({}),
        ),
        &["c.csv", "ascend strictly (100 Hz after 200 Hz)"],
    );
    says(
        &refused(
            "d.csv",
            &format!("{head}100,ac_panel_patch,1,0\n100,ac_panel_patch,2,0\n"),
            json!({}),
        ),
        &["d.csv, line 3", "given twice at 100 Hz"],
    );
    says(
        &refused("e.csv", "f,p,re,im\n", json!({})),
        &["e.csv, line 1", "header must be `frequency_hz,patch,re,im`"],
    );
    says(
        &refused(
            "f.csv",
            &format!("{head}100,ac_panel_patch,inf,0\n"),
            json!({}),
        ),
        &["f.csv, line 2", "not finite"],
    );
    let mtx = "%%MatrixMarket matrix array complex general\n3 1\n1 0\n2 0\n3 0\n";
    says(
        &refused("g.mtx", mtx, json!({"frequencies_hz": [100.0, 200.0]})),
        &["g.mtx, line 2", "3 x 1; it must be 2 x 1"],
    );
    says(
        &refused("h.mtx", mtx, json!({})),
        &[
            "transfer_vectors[0].frequencies_hz",
            "rows' frequencies are needed",
        ],
    );
    says(
        &refused(
            "i.mtx",
            "%%MatrixMarket matrix array real general\n1 1\n1\n",
            json!({"frequencies_hz": [1.0]}),
        ),
        &["i.mtx, line 1", "matrix array complex general"],
    );
    says(
        &refused(
            "j.csv",
            &format!("{head}100,ac_panel_patch,1,0\n"),
            json!({"frequencies_hz": [1.0]}),
        ),
        &["frequencies_hz", "is a CSV"],
    );
    let e = model_in(&d, json!({"name": "ac_bem", "file": "missing.csv"})).unwrap_err();
    says(&e, &["transfer_vectors[0].file", "missing.csv"]);
    std::fs::write(d.join("ok.csv"), format!("{head}100,ac_panel_patch,1,0\n")).unwrap();
    let e = model_in(&d, json!({"name": "bem", "file": "ok.csv"})).unwrap_err();
    says(&e, &["transfer_vectors[0].name"]);
}

/// The benchmark with the compact vectors as `ac_bem` (files in `atv_<tag>`), and the index of
/// each named output.
fn compact_transient_model(tag: &str) -> (Model, impl Fn(&str) -> usize) {
    let d = dir(tag);
    let one = |f: f64| vec![("ac_panel_patch".to_string(), compact(f))];
    std::fs::write(d.join("atv.csv"), csv(one)).unwrap();
    let model = model_in(&d, json!({"name": "ac_bem", "file": "atv.csv"})).unwrap();
    let specs = Simulator::output_specs(&model);
    let index = move |name: &str| {
        specs
            .iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("no output {name}"))
    };
    (model, index)
}

/// The largest difference of `ac_bem_p` from `ac_p` and the peak of `ac_p` over 0.03 to 0.06 s
/// (3000 output times, off the FIR's 24 kHz grid).
fn waveform_difference(sim: &mut Simulator, ac: usize, bem: usize) -> (f64, f64) {
    sim.advance_to(0.03).unwrap();
    let (mut worst, mut peak): (f64, f64) = (0.0, 0.0);
    for k in 1..=3000 {
        sim.advance_to(0.03 + k as f64 * 1.0e-5).unwrap();
        let o = sim.outputs();
        worst = worst.max((o[bem] - o[ac]).abs());
        peak = peak.max(o[ac].abs());
    }
    (worst, peak)
}

/// The transient receiver of the transfer vectors (their causal FIR over the patch's normal
/// displacement) against the compact radiator's delayed-acceleration pressure at the same
/// receiver, over a run at the benchmark's 3000 rpm: the waveforms and the steady levels.
#[test]
fn the_transient_fir_receiver_hears_what_the_compact_radiator_radiates() {
    let (model, index) = compact_transient_model("transient");
    let (ac, bem) = (index("ac_p"), index("ac_bem_p"));
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let dropped = sim.outputs()[index("ac_bem_fir_error")];
    println!("FIR drops {dropped:.2e} of the kernel");
    assert!(dropped > 0.0 && dropped < 1e-6, "{dropped}");
    let (worst, peak) = waveform_difference(&mut sim, ac, bem);
    println!("peak {peak:.4e} Pa, largest difference {worst:.3e} Pa");
    assert!(peak > 1e-3, "{peak}");
    // Measured 8.4e-7 of the peak: the pressure is a delayed panel acceleration whose harmonics
    // lie inside the table's band.
    assert!(worst < 1e-5 * peak, "{worst} vs {peak}");
    // Both windows of whole mesh periods closed at about 0.06 s: away from that.
    sim.advance_to(0.07).unwrap();
    let o = sim.outputs();
    let (steady_ac, steady_bem) = (o[index("ac_spl_steady")], o[index("ac_bem_spl_steady")]);
    println!("steady levels: compact {steady_ac:.5} dB, transfer vectors {steady_bem:.5} dB");
    // The windows close on whole mesh periods found on each grid (within 42 us here).
    assert!(steady_ac > 20.0 && (steady_ac - steady_bem).abs() < 2e-3);
    let (fast_ac, fast_bem) = (o[index("ac_spl_fast")], o[index("ac_bem_spl_fast")]);
    // Still rising (0.07 s of a 0.125 s time constant), and each level held since its newest
    // sample: 42 us at the FIR's 24 kHz, 2.5 us on the compact grid, 0.002 dB of the rise.
    println!("fast levels: compact {fast_ac:.5} dB, transfer vectors {fast_bem:.5} dB");
    assert!((fast_ac - fast_bem).abs() < 5e-3, "{fast_ac} vs {fast_bem}");
}

/// The exponential method's runs feed the FIR from its quadrature nodes: the same agreement.
#[test]
fn the_fir_receiver_follows_the_exponential_method_too() {
    let (model, index) = compact_transient_model("exponential");
    let options = SolverOptions {
        method: gearbox_nvh::transient::Method::Exponential,
        ..SolverOptions::default()
    };
    let mut sim = Simulator::new(&model, &options).unwrap();
    let (worst, peak) = waveform_difference(&mut sim, index("ac_p"), index("ac_bem_p"));
    println!("exponential: peak {peak:.4e} Pa, largest difference {worst:.3e} Pa");
    assert!(peak > 1e-3 && worst < 1e-5 * peak, "{worst} vs {peak}");
}

/// A saved state carries the FIR's history: the restored run continues bit for bit.
#[test]
fn a_restored_state_continues_the_fir_receiver_exactly() {
    let (model, index) = compact_transient_model("state");
    let (p, level) = (index("ac_bem_p"), index("ac_bem_spl_fast"));
    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    sim.advance_to(0.0123).unwrap();
    let saved = sim.to_bytes();
    sim.advance_to(0.02).unwrap();
    let ahead = (sim.outputs()[p], sim.outputs()[level]);
    let mut other = Simulator::new(&model, &SolverOptions::default()).unwrap();
    other.restore_bytes(&saved).unwrap();
    other.advance_to(0.02).unwrap();
    assert!(ahead.0 != 0.0);
    assert_eq!(ahead, (other.outputs()[p], other.outputs()[level]));
    // A history that is not finite is refused.
    let mut bad = saved.clone();
    let at = bad.len() - 8;
    bad[at..].copy_from_slice(&f64::NAN.to_le_bytes());
    assert!(other.restore_bytes(&bad).is_err());
}
