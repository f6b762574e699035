//! Order spectrum of the benchmark driven by the SYNTHETIC 23/67 spur descriptor (mesh TE and
//! stiffness tables, per-tooth errors, runout): the frequency-domain superposition over the
//! hunting-tooth cycle, receiver level per line, with the sidebands at f_m +- k f_shaft.
//!
//!     cargo run --release --example spur_sideband_spectrum [DESCRIPTOR] [OUT.png]
//!
//! Defaults: examples/data/spur_23x67_synthetic.json, target/spur_sideband_spectrum.png;
//! 3000 rpm, 10 kN mesh load, the benchmark structure, periodic mesh stiffness in full
//! (harmonic balance, `ForceModel::Parametric`).

use gearbox_nvh::analysis::acoustics::{receiver_pressure, spl_of_peak};
use gearbox_nvh::analysis::sidebands::{lines_around, spectrum, ForceModel, SpectrumOptions};
use gearbox_nvh::excitation::{Descriptor, Excitation};
use gearbox_nvh::model::Model;
use plotters::prelude::*;
use std::f64::consts::TAU;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "examples/data/spur_23x67_synthetic.json".into());
    let out = args
        .next()
        .unwrap_or_else(|| "target/spur_sideband_spectrum.png".into());
    let d = Descriptor::load(path.as_ref())?;
    let model = Model::benchmark();
    let (spec, s) = (model.spec(), model.structure());
    let ex = Excitation::from_descriptor(&spec.meshes[0], &d)?;
    let (zp, zg) = (d.pinion_teeth, d.gear_teeth);
    let idx = lines_around(zp, zg, 3, 3);
    let opt = SpectrumOptions {
        rpm: 3000.0,
        load: 10e3,
        samples_per_mesh: 32,
        force: ForceModel::Parametric,
    };
    let lines = spectrum(&s, 0, &ex, &opt, &idx);
    let f_p = opt.rpm / 60.0;
    let mut stems = Vec::new();
    for l in &lines {
        let p = receiver_pressure(spec, &s, &l.response, TAU * l.freq_hz, 0)
            .ok_or("the model has no receiver")?;
        stems.push((l.freq_hz / f_p, spl_of_peak(p.norm())));
    }
    let mut top = stems.clone();
    top.sort_by(|a, b| b.1.total_cmp(&a.1));
    for (order, db) in top.iter().take(12) {
        println!("pinion order {order:8.4}: {db:6.2} dB");
    }
    draw(&out, &stems)?;
    println!("wrote {out}");
    Ok(())
}

fn draw(out: &str, stems: &[(f64, f64)]) -> Result<(), Box<dyn std::error::Error>> {
    let _ = plotters::style::register_font(
        "sans-serif",
        plotters::style::FontStyle::Normal,
        dejavu::sans::regular(),
    );
    let root = BitMapBackend::new(out, (1200, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let floor = 0.0;
    let top = stems.iter().map(|s| s.1).fold(floor, f64::max) + 5.0;
    let mut chart = ChartBuilder::on(&root)
        .caption("SYNTHETIC 23/67 spur descriptor on the benchmark: receiver level per line, 3000 rpm, 10 kN", ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..72.0, floor..top)?;
    chart
        .configure_mesh()
        .x_desc("pinion order (mesh orders at 23, 46, 69)")
        .y_desc("L_p, dB re 20 uPa")
        .draw()?;
    chart.draw_series(
        stems
            .iter()
            .filter(|s| s.1 > floor)
            .map(|&(x, y)| PathElement::new(vec![(x, floor), (x, y)], BLUE.stroke_width(2))),
    )?;
    root.present()?;
    Ok(())
}
