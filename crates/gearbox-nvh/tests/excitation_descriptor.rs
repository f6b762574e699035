//! The excitation-descriptor loader: every refusal names the field (JSON) or line (CSV), and
//! what it accepts is converted to SI and the model's mesh phase.

use gearbox_nvh::excitation::descriptor::END_TOLERANCE;
use gearbox_nvh::excitation::{Descriptor, ExcitationError};
use serde_json::{json, Value};
use std::f64::consts::TAU;

/// A valid descriptor: 12 samples in degrees over [0, 360) (open table), two loads.
fn base() -> Value {
    let angle: Vec<f64> = (0..12).map(|i| 30.0 * i as f64).collect();
    let te: Vec<f64> = angle
        .iter()
        .map(|a: &f64| 1.0 + 0.5 * a.to_radians().cos())
        .collect();
    let k: Vec<f64> = angle
        .iter()
        .map(|a: &f64| 1000.0 + 200.0 * a.to_radians().cos())
        .collect();
    json!({
        "format": "gearbox-nvh-excitation",
        "version": 1,
        "pinion_teeth": 23,
        "gear_teeth": 67,
        "angle": {"quantity": "mesh_phase", "unit": "deg", "zero_at": 0.0, "phase_reference": "pair 0 at the pitch point"},
        "units": {"te": "um", "stiffness": "N/um", "load": "kN"},
        "levels": [
            {"load": 1.0, "angle": angle, "te": te, "stiffness": k},
            {"load": 2.0, "angle": angle, "te": te, "stiffness": k}
        ],
        "mesh_damping": {"value": 3437.0, "unit": "N s/m"},
        "contact_ratio": 1.6
    })
}

fn load(v: &Value) -> Result<Descriptor, ExcitationError> {
    Descriptor::from_json(&v.to_string(), "test.json")
}

/// The single problem reported, as (place, reason).
/// The refusal is at `at` and its reason contains `words`.
fn assert_refused(r: Result<Descriptor, ExcitationError>, at: &str, words: &str) {
    let (path, why) = refusal(r);
    assert_eq!(path, at);
    assert!(why.contains(words), "{why}");
}

fn refusal(r: Result<Descriptor, ExcitationError>) -> (String, String) {
    match r {
        Err(ExcitationError::Invalid { errors, .. }) => {
            assert_eq!(errors.len(), 1, "{errors:?}");
            (errors[0].path.clone(), errors[0].reason.clone())
        }
        Err(ExcitationError::Syntax { line, reason, .. }) => (format!("line {line}"), reason),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

const CSV_HEAD: &str = "# format = gearbox-nvh-excitation
# version = 1
# a comment line without a key
# pinion_teeth = 23
# gear_teeth = 67
# angle.quantity = mesh_phase
load[N],angle[deg],te[um],stiffness[N/um]
";

/// Rows `load,angle,te,k` from line 8 on.
fn csv_rows(rows: &[(f64, f64, f64, f64)]) -> String {
    let mut s = CSV_HEAD.to_string();
    for (l, a, t, k) in rows {
        s += &format!("{l},{a},{t},{k}\n");
    }
    s
}

fn good_rows(load: f64) -> Vec<(f64, f64, f64, f64)> {
    (0..8)
        .map(|i| (load, 45.0 * i as f64, (i * (8 - i)) as f64, 1000.0))
        .collect()
}

fn csv(text: &str) -> Result<Descriptor, ExcitationError> {
    gearbox_nvh::excitation::csv::from_csv(text, "test.csv")
}

#[test]
fn a_valid_json_descriptor_is_converted_to_si_and_mesh_phase() {
    let d = load(&base()).unwrap();
    assert!(d.warnings.is_empty());
    assert_eq!(d.levels.len(), 2);
    let l = &d.levels[1];
    assert_eq!(l.load, 2000.0);
    assert!((l.phi[3] - TAU * 90.0 / 360.0).abs() < 1e-15);
    assert!((l.te[0] - 1.5e-6).abs() < 1e-18);
    assert!((l.stiffness[0] - 1.2e9).abs() < 1e-3);
    assert_eq!(d.mesh_damping, Some(3437.0));
    // The spline map passes through the samples.
    let t = d.table();
    let v = t.eval(l.phi[3], 2000.0);
    assert!((v[0] - l.te[3]).abs() < 1e-18 && (v[2] - l.stiffness[3]).abs() < 1e-3);
}

#[test]
fn angle_quantities_and_units_give_the_same_mesh_phase() {
    let d0 = load(&base()).unwrap();
    // The same cycle as pinion rotation in degrees (one mesh cycle = 360/23 deg) with a
    // phase reference shifted by 2 samples, and as fractions of the cycle.
    let mut v = base();
    for l in v["levels"].as_array_mut().unwrap() {
        let a: Vec<f64> = (0..12).map(|i| (i as f64 + 2.0) * 30.0 / 23.0).collect();
        l["angle"] = json!(a);
    }
    v["angle"] = json!({"quantity": "pinion_rotation", "unit": "deg", "zero_at": 60.0 / 23.0});
    let d1 = load(&v).unwrap();
    let mut w = base();
    for l in w["levels"].as_array_mut().unwrap() {
        l["angle"] = json!((0..12).map(|i| i as f64 / 12.0).collect::<Vec<_>>());
    }
    w["angle"]["unit"] = json!("cycle");
    let d2 = load(&w).unwrap();
    for i in 0..12 {
        assert!((d1.levels[0].phi[i] - d0.levels[0].phi[i]).abs() < 1e-12);
        assert!((d2.levels[0].phi[i] - d0.levels[0].phi[i]).abs() < 1e-12);
    }
}

#[test]
fn loaded_te_is_converted_to_the_models_unloaded_te() {
    let mut v = base();
    v["te_kind"] = json!("loaded");
    let d = load(&v).unwrap();
    // e = te - F / k: 1.5 um - 2000 N / 1.2e9 N/m at the first sample of the 2 kN level.
    assert!((d.levels[1].te[0] - (1.5e-6 - 2000.0 / 1.2e9)).abs() < 1e-18);
}

#[test]
fn non_monotonic_angles_are_refused_with_the_field() {
    let mut v = base();
    v["levels"][0]["angle"][5] = json!(110.0);
    assert_refused(load(&v), "levels[0].angle[5]", "strictly increasing");
}

#[test]
fn non_monotonic_angles_are_refused_with_the_csv_line() {
    let mut rows = good_rows(0.0);
    rows[3].1 = 80.0; // line 11: 80 after 90
    assert_refused(
        csv(&csv_rows(&rows)),
        "line 11, column angle",
        "does not increase",
    );
}

#[test]
fn an_incomplete_period_is_refused() {
    let mut v = base();
    for l in v["levels"].as_array_mut().unwrap() {
        for c in ["angle", "te", "stiffness"] {
            let a = l[c].as_array_mut().unwrap();
            a.truncate(9); // 0..240 deg of 360
        }
    }
    v["levels"].as_array_mut().unwrap().truncate(1);
    assert_refused(load(&v), "levels[0].angle[8]", "incomplete period");
}

#[test]
fn more_than_one_period_is_refused() {
    let mut v = base();
    v["levels"][1]["angle"][11] = json!(400.0);
    assert_refused(load(&v), "levels[1].angle[11]", "more than one mesh cycle");
}

#[test]
fn unknown_units_are_refused_with_the_field() {
    let mut v = base();
    v["units"]["te"] = json!("mum");
    let (at, why) = refusal(load(&v));
    assert_eq!(at, "units.te");
    assert!(
        why.contains("unknown unit `mum`") && why.contains("um"),
        "{why}"
    );
}

#[test]
fn unknown_units_in_a_csv_header_name_the_header_line() {
    let text = csv_rows(&good_rows(0.0)).replace("stiffness[N/um]", "stiffness[lbf/in]");
    assert_refused(
        csv(&text),
        "line 7 (header, units.stiffness)",
        "unknown unit `lbf/in`",
    );
}

#[test]
fn nan_and_infinity_are_refused_with_the_csv_line() {
    let text = csv_rows(&good_rows(0.0)).replace("\n0,135,15,1000", "\n0,135,NaN,1000");
    assert_refused(csv(&text), "line 11, column te", "not a finite number");
    let text = csv_rows(&good_rows(0.0)).replace("\n0,135,15,1000", "\n0,135,15,inf");
    assert_eq!(refusal(csv(&text)).0, "line 11, column stiffness");
}

#[test]
fn non_finite_values_built_in_code_are_refused_with_the_field() {
    // JSON cannot spell NaN; a descriptor built in code can.
    let mut f: gearbox_nvh::excitation::DescriptorFile = serde_json::from_value(base()).unwrap();
    f.levels[1].stiffness[4] = f64::NAN;
    let json = serde_json::to_string(&f).unwrap(); // NaN becomes null
    let (at, _) = refusal(Descriptor::from_json(&json, "x"));
    assert_eq!(at, "levels[1].stiffness[4]");
}

#[test]
fn unsorted_load_levels_are_refused() {
    let mut v = base();
    v["levels"][1]["load"] = json!(0.5);
    assert_refused(load(&v), "levels[1].load", "not sorted");
    // CSV: the level starting at line 16 (load 500 after 1000).
    let mut rows = good_rows(1000.0);
    rows.extend(good_rows(500.0));
    assert_refused(csv(&csv_rows(&rows)), "line 16, column load", "not sorted");
}

/// A closed table (0..360 deg inclusive) whose last TE differs from the first by `mismatch`
/// times the peak-to-peak.
fn closed(mismatch: f64) -> Value {
    let mut v = base();
    let angle: Vec<f64> = (0..=12).map(|i| 30.0 * i as f64).collect();
    let mut te: Vec<f64> = angle
        .iter()
        .map(|a: &f64| 1.0 + 0.5 * a.to_radians().cos())
        .collect();
    te[12] -= mismatch * 1.0; // peak-to-peak stays 1.0 um
    let k = vec![1000.0; 13];
    v["levels"] = json!([{"load": 1.0, "angle": angle, "te": te, "stiffness": k}]);
    v
}

#[test]
fn small_end_point_mismatch_is_averaged_with_a_warning() {
    let d = load(&closed(0.5 * END_TOLERANCE)).unwrap();
    assert_eq!(d.levels[0].phi.len(), 12, "the closing point is dropped");
    assert_eq!(d.warnings.len(), 1);
    assert!(
        d.warnings[0].starts_with("levels[0].te[12]") && d.warnings[0].contains("1.000 %"),
        "{}",
        d.warnings[0]
    );
    // Both ends were set to their mean: 1.5 um + half the mismatch.
    assert!((d.levels[0].te[0] - (1.5 - 0.25 * END_TOLERANCE) * 1e-6).abs() < 1e-18);
    // An exactly closed table passes silently.
    assert!(load(&closed(0.0)).unwrap().warnings.is_empty());
}

#[test]
fn large_end_point_mismatch_is_refused() {
    let (at, why) = refusal(load(&closed(2.0 * END_TOLERANCE)));
    assert_eq!(at, "levels[0].te[12]");
    assert!(
        why.contains("end-point mismatch") && why.contains("4.000 %"),
        "{why}"
    );
}

#[test]
fn tooth_error_counts_must_match_the_tooth_counts() {
    let mut v = base();
    v["tooth"] = json!({"pinion_errors": vec![0.5; 22], "pinion_runout": {"amplitude": 10.0, "phase": 90.0}, "phase_unit": "deg"});
    assert_refused(load(&v), "tooth.pinion_errors", "22 values for 23 teeth");
    v["tooth"]["pinion_errors"] = json!(vec![0.5; 23]);
    let d = load(&v).unwrap();
    assert!(
        (d.pinion_runout.0 - 10e-6).abs() < 1e-20 && (d.pinion_runout.1 - TAU / 4.0).abs() < 1e-15
    );
    assert_eq!(d.pinion_errors[7], 0.5e-6);
}

#[test]
fn a_contact_ratio_below_one_is_refused() {
    let mut v = base();
    v["contact_ratio"] = json!(0.9);
    assert_eq!(refusal(load(&v)).0, "contact_ratio");
}

#[test]
fn unknown_fields_and_json_syntax_errors_are_refused() {
    let mut v = base();
    v["units"]["torque"] = json!("N m");
    assert_refused(load(&v), "units.torque", "unknown field `torque`");
    let (at, _) = refusal(Descriptor::from_json("{\n\"format\": ,\n}", "x"));
    assert_eq!(at, "line 2");
}

#[test]
fn a_valid_csv_descriptor_gives_its_levels() {
    let mut rows = good_rows(1000.0);
    rows.extend(good_rows(2000.0));
    let d = csv(&csv_rows(&rows)).unwrap();
    assert_eq!(d.levels.len(), 2);
    assert_eq!(d.levels[1].load, 2000.0);
    assert!((d.levels[0].te[2] - 12e-6).abs() < 1e-18);
    assert!((d.levels[0].phi[2] - TAU / 4.0).abs() < 1e-15);
}

#[test]
fn malformed_csv_rows_and_headers_name_the_line() {
    let text = csv_rows(&good_rows(0.0)).replace("\n0,90,12,1000", "\n0,90,12");
    let (at, why) = refusal(csv(&text));
    assert_eq!(at, "line 10", "{why}");
    let text = csv_rows(&good_rows(0.0)).replace("\n0,90,12,1000", "\n0,90,one,1000");
    let (at, why) = refusal(csv(&text));
    assert_eq!(
        (at.as_str(), why.as_str()),
        ("line 10, column te", "`one` is not a number")
    );
    let text = csv_rows(&good_rows(0.0)).replace("te[um]", "tee[um]");
    assert_refused(csv(&text), "line 7", "unknown column `tee`");
    let text = csv_rows(&good_rows(0.0)).replace("# pinion_teeth = 23", "# pinion_teeth = many");
    let (at, why) = refusal(csv(&text));
    assert_eq!(at, "line 4 (`# pinion_teeth`)", "{why}");
}

#[test]
fn spreadsheet_exports_with_bom_crlf_and_semicolons_are_read() {
    let text = csv_rows(&good_rows(0.0));
    let want = csv(&text).unwrap();
    let windows = format!("\u{feff}{}", text.replace('\n', "\r\n"));
    assert_eq!(csv(&windows).unwrap(), want);
    let semicolons = text.replace(
        "load[N],angle[deg],te[um],stiffness[N/um]",
        "load[N];angle[deg];te[um];stiffness[N/um]",
    );
    let semicolons: String = semicolons
        .lines()
        .map(|l| {
            if l.starts_with('#') {
                l.to_string()
            } else {
                l.replace(',', ";")
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(csv(&semicolons).unwrap(), want);
    // A decimal comma is refused with the line, not misread.
    let decimal_comma = semicolons.replace("\n0;45;7;1000", "\n0;45;7,5;1000");
    let (at, why) = refusal(csv(&decimal_comma));
    assert_eq!(
        (at.as_str(), why.as_str()),
        ("line 9, column te", "`7,5` is not a number")
    );
}
