//! The quasi-static mesh force implied by an excitation (phase-convention check helper) against
//! a closed form with the benchmark's hand-computed line-of-action compliance.

use gearbox_nvh::excitation::quasi_static::{mesh_force, mesh_force_closed_form};
use gearbox_nvh::excitation::{Excitation, FourierMesh, FourierSeries, MeshArg, MeshExcitation};
use gearbox_nvh::model::format::Harmonic;
use gearbox_nvh::model::Model;
use std::f64::consts::TAU;

/// Benchmark chain without the mesh: x1 to ground through k1, x2 to ground through
/// k23 + k34 + k4 in series, so `a = G K_s^-1 G^T` is the sum of the four compliances.
const COMPLIANCE: f64 = 1.0 / 3.0e8 + 1.0 / 2.0e8 + 1.0 / 4.0e8 + 1.0 / 1.5e8;

fn excitation() -> Excitation {
    let mut ex = Excitation::from_mesh(&Model::benchmark().spec().meshes[0]);
    ex.source = MeshExcitation::Fourier(FourierMesh {
        te: FourierSeries::new(
            0.5e-6,
            &[
                Harmonic {
                    amp: 2e-6,
                    phase: 0.4,
                },
                Harmonic {
                    amp: 0.5e-6,
                    phase: -1.0,
                },
            ],
        ),
        k_mean: 1.2e9,
        kappa: FourierSeries::new(
            0.0,
            &[Harmonic {
                amp: 0.2,
                phase: 0.1,
            }],
        ),
    });
    ex
}

#[test]
fn quasi_static_force_matches_the_closed_form_over_a_mesh_cycle() {
    let s = Model::benchmark().structure();
    let ex = excitation();
    let f0 = 5000.0;
    for j in 0..24 {
        let phi = TAU * j as f64 / 24.0;
        let a = MeshArg {
            phi,
            theta_p: phi / 23.0,
            theta_g: phi / 67.0,
            load: f0,
            ..Default::default()
        };
        let qs = mesh_force(&s, 0, &ex, f0, &a);
        let (e, k) = match &ex.source {
            MeshExcitation::Fourier(f) => {
                (f.te.eval(phi).0, f.k_mean * (1.0 + f.kappa.eval(phi).0))
            }
            _ => unreachable!(),
        };
        let want = k * (COMPLIANCE * f0 - e) / (1.0 + k * COMPLIANCE);
        assert!(
            (qs.force - want).abs() < 1e-9 * f0,
            "phi {phi}: {} vs {want}",
            qs.force
        );
        assert!((qs.force - mesh_force_closed_form(COMPLIANCE, k, e, f0)).abs() < 1e-9 * f0);
        // The force is the mesh spring's: k (delta - e).
        assert!((qs.force - k * (qs.delta - e)).abs() < 1e-9 * f0);
    }
}

#[test]
fn free_gears_carry_the_static_load_and_show_the_loaded_te() {
    // Very compliant supports (gears free to rotate): F_m -> F0, delta -> e + F0/k.
    let (k, e, f0) = (1.1e9, 1.5e-6, 4000.0);
    let f = mesh_force_closed_form(1e3, k, e, f0);
    assert!((f / f0 - 1.0).abs() < 1e-9);
    let delta = e + f / k;
    assert!((delta - (e + f0 / k)).abs() < 1e-15);
}

#[test]
fn waveform_and_lag_detect_a_shifted_phase_reference() {
    // The sample descriptor on the benchmark at its design load: the waveform of the mesh
    // force read back with the right phase has no lag; shifted by a tenth of a cycle it lags
    // by 2 pi / 10; read with the wrong direction the lag is not zero.
    let model = Model::benchmark();
    let s = model.structure();
    let file = gearbox_nvh::excitation::spur::sample_descriptor();
    let d = gearbox_nvh::excitation::Descriptor::from_json(
        &serde_json::to_string(&file).unwrap(),
        "sample",
    )
    .unwrap();
    let ex = Excitation::from_descriptor(&model.spec().meshes[0], &d).unwrap();
    let w = gearbox_nvh::excitation::quasi_static::waveform(&s, 0, &ex, 10e3, 120);
    let f: Vec<f64> = w.iter().map(|(_, q)| q.force).collect();
    use gearbox_nvh::excitation::quasi_static::first_harmonic_lag;
    assert!(first_harmonic_lag(&f, &f).abs() < 1e-12);
    let mut shifted = f.clone();
    shifted.rotate_right(12); // measured(phi) = reference(phi - 2 pi / 10)
    assert!((first_harmonic_lag(&f, &shifted) - TAU / 10.0).abs() < 1e-9);
    let reversed: Vec<f64> = (0..120).map(|i| f[(120 - i) % 120]).collect();
    assert!(first_harmonic_lag(&f, &reversed).abs() > 0.1);
}

#[test]
fn a_descriptor_for_another_gear_pair_is_refused() {
    let model = Model::benchmark();
    let mut file = gearbox_nvh::excitation::spur::sample_descriptor();
    file.gear_teeth = 68;
    file.tooth = None;
    let d =
        gearbox_nvh::excitation::Descriptor::from_json(&serde_json::to_string(&file).unwrap(), "x")
            .unwrap();
    let e = Excitation::from_descriptor(&model.spec().meshes[0], &d).unwrap_err();
    assert!(e.contains("23/68") && e.contains("23/67"), "{e}");
}

#[test]
fn mean_stiffness_of_each_source() {
    let model = Model::benchmark();
    let mesh = &model.spec().meshes[0];
    assert_eq!(Excitation::from_mesh(mesh).mean_stiffness(0.0), 1.2e9);
    let file = gearbox_nvh::excitation::spur::sample_descriptor();
    let d =
        gearbox_nvh::excitation::Descriptor::from_json(&serde_json::to_string(&file).unwrap(), "s")
            .unwrap();
    let mut ex = Excitation::from_descriptor(mesh, &d).unwrap();
    // Between the 5 and 10 kN levels the map's mean is between theirs.
    let (k5, k10, k7) = (
        ex.mean_stiffness(5e3),
        ex.mean_stiffness(10e3),
        ex.mean_stiffness(7.5e3),
    );
    assert!(k5 < k7 && k7 < k10 && (k7 - 0.5 * (k5 + k10)).abs() < 1e-6 * k7);
    ex.source = MeshExcitation::Streamed;
    ex.km_ext.set(9e8, 0.0);
    assert_eq!(ex.mean_stiffness(0.0), 9e8);
}
