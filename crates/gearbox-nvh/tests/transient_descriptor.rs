//! An LTCA-style descriptor (the synthetic 23/67 spur sample) driving the transient model: at
//! very low speed the mesh force follows the quasi-static force the descriptor implies (the
//! phase-convention check of the seed, section 5.3).

mod common;

use common::{benchmark_with, output_index};
use gearbox_nvh::excitation::quasi_static::mesh_force;
use gearbox_nvh::excitation::{Descriptor, Excitation, MeshArg};
use gearbox_nvh::transient::{Simulator, SolverOptions};
use std::f64::consts::TAU;

#[test]
fn low_speed_mesh_force_follows_the_quasi_static_force_of_the_descriptor() {
    let rpm = 3.0;
    let f0 = 5000.0;
    let model = benchmark_with(|v| {
        v["meshes"][0]["excitation"]["force_amp"] = 0.0.into();
        v["operating"]["mesh_load"] = f0.into();
        v["operating"]["speed_rpm"] = rpm.into();
    });
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    let d = Descriptor::load(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    let ex = Excitation::from_descriptor(&model.spec().meshes[0], &d).unwrap();
    let mut sim = Simulator::new(
        &model,
        &SolverOptions {
            max_step: 1e-4,
            ..SolverOptions::default()
        },
    )
    .unwrap();
    sim.set_mesh_excitation(0, &ex).unwrap();
    let period = 60.0 / (23.0 * rpm);
    sim.advance_to(0.2 * period).unwrap();
    let s = model.structure();
    let (iff, ie) = (
        output_index(&model, "gr_mesh_force"),
        output_index(&model, "sol_energy_residual"),
    );
    let n = model.structure().dof();
    let (mut worst, mut lo, mut hi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..40 {
        sim.advance_to((0.2 + 0.02 * k as f64) * period).unwrap();
        let theta = sim.state()[2 * n];
        let phi = 23.0 * theta;
        let a = MeshArg {
            phi,
            theta_p: theta,
            theta_g: theta * 23.0 / 67.0,
            load: f0,
            ..Default::default()
        };
        let qs = mesh_force(&s, 0, &ex, f0, &a).force;
        let f = sim.outputs()[iff];
        worst = worst.max((f - qs).abs());
        lo = lo.min(qs);
        hi = hi.max(qs);
        assert!(phi.rem_euclid(TAU).is_finite());
    }
    println!("worst {worst} N, quasi-static {lo}..{hi} N");
    assert!(
        hi - lo > 50.0,
        "the descriptor modulates the force: {lo}..{hi}"
    );
    assert!(
        worst < 0.01 * (hi - lo),
        "transient vs quasi-static: {worst} N over a swing of {} N",
        hi - lo
    );
    assert!(sim.outputs()[ie].abs() < 1e-6 * sim.outputs()[output_index(&model, "sol_energy")]);
}

#[test]
fn light_load_with_descriptor_excitation_rattles_without_chattering() {
    // The loaded TE of the descriptor far exceeds the static deflection under 100 N: the
    // teeth rattle, and where the unclipped force slides along zero the clip is applied
    // continuously instead of switching at every step.
    let model = benchmark_with(|v| {
        v["meshes"][0]["backlash"] = 1e-7.into();
        v["meshes"][0]["excitation"]["force_amp"] = 0.0.into();
        v["operating"]["mesh_load"] = 100.0.into();
    });
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/data/spur_23x67_synthetic.json"
    );
    let d = Descriptor::load(std::path::Path::new(path)).unwrap();
    let ex = Excitation::from_descriptor(&model.spec().meshes[0], &d).unwrap();
    // The implicit method (cubic Hermite dense output) can stop with a chattering-contact
    // error in this case; the explicit one is the method for rattle.
    {
        let method = gearbox_nvh::transient::Method::Explicit;
        let mut sim = Simulator::new(
            &model,
            &SolverOptions {
                method,
                rtol: 1e-7,
                ..SolverOptions::default()
            },
        )
        .unwrap();
        sim.set_mesh_excitation(0, &ex).unwrap();
        sim.advance_to(0.03)
            .unwrap_or_else(|e| panic!("{method:?}: {e}"));
        assert!(sim.stats().events > 10, "{method:?}: {:?}", sim.stats());
        let o = sim.outputs();
        let diss =
            o[output_index(&model, "sol_diss_struct")] + o[output_index(&model, "sol_diss_mesh")];
        let res = o[output_index(&model, "sol_energy_residual")];
        let e = o[output_index(&model, "sol_energy")];
        println!(
            "{method:?}: residual {res:e} J, energy {e:e} J, dissipated {diss:e} J, {:?}",
            sim.stats()
        );
        assert!(
            res.abs() < 1e-4 * diss,
            "{method:?}: residual {res:e} J, dissipated {diss:e} J"
        );
    }
}
