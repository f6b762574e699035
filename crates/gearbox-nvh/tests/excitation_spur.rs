//! The analytic spur-gear sample against hand-computed geometry and ISO 6336-1 numbers, and
//! the shipped SYNTHETIC descriptor files.

use gearbox_nvh::excitation::quasi_static::mesh_force_closed_form;
use gearbox_nvh::excitation::spur::{sample_descriptor, to_csv, SpurPair};
use gearbox_nvh::excitation::Descriptor;
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// Module 3 mm, 20 deg, 23/67 teeth, standard addendum: the stated geometry of the sample.
fn hand_contact_ratio() -> f64 {
    let (m, alpha) = (3.0, 20f64.to_radians());
    let (r1, r2) = (m * 23.0 / 2.0, m * 67.0 / 2.0);
    let (rb1, rb2) = (r1 * alpha.cos(), r2 * alpha.cos());
    let (ra1, ra2) = (r1 + m, r2 + m);
    let a = r1 + r2;
    ((ra1 * ra1 - rb1 * rb1).sqrt() + (ra2 * ra2 - rb2 * rb2).sqrt() - a * alpha.sin())
        / (PI * m * alpha.cos())
}

/// ISO 6336-1 mean mesh stiffness of the stated pair (face width 58 mm), N/m.
fn hand_iso_mesh_stiffness() -> f64 {
    let q = 0.04723 + 0.15551 / 23.0 + 0.25791 / 67.0; // mm um / N, x = 0
    let c_b = 1.0 + 0.5 * (1.2 - 1.25); // standard rack h_fP = 1.25 m, alpha_P = 20 deg
    let c_single = 0.8 * c_b / q; // N / (mm um)
    c_single * (0.75 * hand_contact_ratio() + 0.25) * 58.0 * 1e6
}

fn shipped(ext: &str) -> Descriptor {
    let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join(format!("examples/data/spur_23x67_synthetic.{ext}"));
    Descriptor::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn contact_ratio_matches_the_involute_formula_and_is_plausible() {
    let cr = hand_contact_ratio();
    assert!((1.6..1.8).contains(&cr), "{cr}"); // a standard 20 deg spur pair: about 1.6..1.75
    let pair = SpurPair::benchmark_23x67();
    assert!((pair.contact_ratio() - cr).abs() < 1e-12);
    assert!((shipped("json").contact_ratio.unwrap() - cr).abs() < 1e-6);
}

#[test]
fn mean_mesh_stiffness_matches_iso_6336_once_the_relief_is_closed() {
    let iso = hand_iso_mesh_stiffness();
    // About 20 N/(mm um) per face width, the ISO 6336 typical value, and the benchmark's kg.
    assert!((iso / 58.0 / 1e6 - 20.5).abs() < 0.5, "{iso}");
    assert!((iso / 1.2e9 - 1.0).abs() < 0.01);
    let d = shipped("json");
    let table = d.table();
    let means: Vec<f64> = d
        .levels
        .iter()
        .map(|l| table.mean_stiffness(l.load))
        .collect();
    // 10 and 20 kN close the 12 um relief everywhere: the full ISO mean (sampling of the
    // jumps at 3 deg costs < 0.5 %).
    for m in &means[2..] {
        assert!((m / iso - 1.0).abs() < 5e-3, "{m} vs {iso}");
    }
    // Lighter loads leave the relieved tips out of contact: less stiffness, increasing with load.
    assert!(
        means[0] < means[1] && means[1] < means[2] && means[0] < 0.8 * iso,
        "{means:?}"
    );
}

#[test]
fn single_and_double_contact_zones_follow_the_contact_ratio() {
    let cr = hand_contact_ratio();
    let l = &shipped("json").levels[3]; // 20 kN: every pair in the path carries load
    let (lo, hi) = l
        .stiffness
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), k| (a.min(*k), b.max(*k)));
    let double = l.stiffness.iter().filter(|k| **k > 0.5 * (lo + hi)).count() as f64
        / l.stiffness.len() as f64;
    assert!(
        (double - (cr - 1.0)).abs() < 2.0 / 120.0,
        "double-contact fraction {double}"
    );
    // Double contact carries roughly twice a single pair's stiffness.
    assert!((1.6..2.0).contains(&(hi / lo)), "{}", hi / lo);
}

#[test]
fn phase_reference_puts_the_pitch_point_in_single_contact() {
    // Pitch point from A along the path: T1P - T1A with hand geometry (mm).
    let (m, alpha) = (3.0, 20f64.to_radians());
    let (rb1, rb2, ra2) = (34.5 * alpha.cos(), 100.5 * alpha.cos(), 103.5);
    let s_pitch = rb1 * alpha.tan() - (135.0 * alpha.sin() - (ra2 * ra2 - rb2 * rb2).sqrt());
    let pb = PI * m * alpha.cos();
    let g = hand_contact_ratio() * pb;
    assert!(
        s_pitch > g - pb && s_pitch < pb,
        "single-contact zone [{}, {pb}] vs {s_pitch}",
        g - pb
    );
    // So the stiffness at phi = 0 is a single pair's, and half a cycle later two pairs carry.
    let l = &shipped("json").levels[3];
    let half = l.phi.iter().position(|p| (p - PI).abs() < 1e-9).unwrap();
    assert!(
        l.stiffness[0] < 0.6 * l.stiffness[half],
        "{} {}",
        l.stiffness[0],
        l.stiffness[half]
    );
}

#[test]
fn tip_relief_minimises_loaded_te_near_its_design_load() {
    let pair = SpurPair::benchmark_23x67();
    let ptp = |p: &SpurPair, load: f64| {
        let v: Vec<f64> = (0..360)
            .map(|i| p.quasi_static(TAU * i as f64 / 360.0, load).0)
            .collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    let r: Vec<f64> = [2.5e3, 5e3, 10e3, 20e3]
        .iter()
        .map(|f| ptp(&pair, *f))
        .collect();
    assert!(
        r[2] < 0.3 * r[0] && r[2] < 0.3 * r[1] && r[2] < 0.3 * r[3],
        "{r:?}"
    );
    let mut plain = pair.clone();
    plain.relief = 0.0;
    assert!(ptp(&plain, 10e3) > 3.0 * r[2]);
    // Unrelieved, the loaded TE is F/k_m: the elastic part alone (no geometric error).
    let (d, k) = plain.quasi_static(0.7, 10e3);
    assert!((d - 10e3 / k).abs() < 1e-15);
}

#[test]
fn shipped_json_and_csv_agree_and_are_labelled_synthetic() {
    let (j, c) = (shipped("json"), shipped("csv"));
    assert!(j.synthetic && j.label.contains("SYNTHETIC") && c.synthetic);
    assert!(j.warnings.is_empty() && c.warnings.is_empty());
    assert_eq!(j.levels.len(), 4);
    for (a, b) in j.levels.iter().zip(&c.levels) {
        assert_eq!(a.load, b.load);
        for i in 0..a.phi.len() {
            assert!((a.phi[i] - b.phi[i]).abs() < 1e-12);
            assert!(
                (a.te[i] - b.te[i]).abs() < 1e-15 && (a.stiffness[i] - b.stiffness[i]).abs() < 1e-3
            );
        }
    }
    assert_eq!(j.pinion_errors, c.pinion_errors);
    assert_eq!(j.gear_runout, c.gear_runout);
    assert_eq!(j.pinion_errors.len(), 23);
    assert_eq!(j.gear_errors.len(), 67);
}

#[test]
fn shipped_files_are_what_the_generator_writes() {
    // Keeps examples/data in step with the model; run the example to refresh them.
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("examples/data");
    let file = sample_descriptor();
    let json = std::fs::read_to_string(dir.join("spur_23x67_synthetic.json")).unwrap();
    assert_eq!(json, serde_json::to_string_pretty(&file).unwrap() + "\n");
    assert_eq!(
        std::fs::read_to_string(dir.join("spur_23x67_synthetic.csv")).unwrap(),
        to_csv(&file)
    );
}

#[test]
fn quasi_static_compression_of_free_gears_is_the_descriptors_loaded_te() {
    // The phase-convention check at the data level: with free gears (very large compliance)
    // the static mesh force is F0 and delta = e + F0/k_m reproduces the loaded TE column at
    // every sampled phase and load, with k_m the stiffness column, through the spline map.
    let file = sample_descriptor();
    let d = shipped("json");
    let table = d.table();
    for (lf, l) in file.levels.iter().zip(&d.levels) {
        for i in (0..lf.angle.len()).step_by(7) {
            let [e, _, k, _] = table.eval(l.phi[i], l.load);
            let f = mesh_force_closed_form(1e3, k, e, l.load);
            let delta = e + f / k;
            assert!(
                (delta - lf.te[i] * 1e-6).abs() < 1e-12,
                "{} N, {} deg",
                l.load,
                lf.angle[i]
            );
            assert!((k - lf.stiffness[i] * 1e6).abs() < 1e-3);
        }
    }
    // Between samples the spline stays within the physical range (no ringing below a single
    // pair's stiffness by more than a few per cent at the contact jumps).
    let (lo, hi) = d.levels[3]
        .stiffness
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), k| (a.min(*k), b.max(*k)));
    for i in 0..3600 {
        let k = table.eval(TAU * i as f64 / 3600.0, 20e3)[2];
        assert!(k > 0.9 * lo && k < 1.1 * hi, "{k} at {i}");
    }
}
