//! Order spectrum of the TRANSIENT receiver pressure of the benchmark driven by the SYNTHETIC
//! 23/67 spur descriptor (mesh TE and stiffness tables, per-tooth errors, runout), with the
//! frequency-domain values (harmonic balance over the hunting-tooth cycle) of its top lines.
//!
//!     cargo run --release --example ltca_order_spectrum [RPM] [LOAD_N] [OUT.png]
//!
//! Defaults: 3000 rpm, 10 kN, target/ltca_order_spectrum.png. The library's `Simulator` (not
//! the FMU) starts from the static state, settles for 0.3 s, then the pressure `ac_p` is sampled
//! 32 times per mesh period over one hunting-tooth cycle (lcm(23, 67) = 1541 mesh cycles, 1.34 s
//! at 3000 rpm), so every line `h f_m + kp f_p + kg f_g` falls on a DFT bin. Backlash 0 (the
//! benchmark's): the linear time-periodic model, whose exact steady state is
//! `analysis::sidebands::spectrum` with `ForceModel::Parametric`.

use gearbox_nvh::analysis::acoustics::{receiver_pressure, spl_of_peak};
use gearbox_nvh::analysis::sidebands::{hunting_cycle, spectrum, ForceModel, SpectrumOptions};
use gearbox_nvh::excitation::{Descriptor, Excitation};
use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
use num_complex::Complex64;
use plotters::prelude::*;
use std::f64::consts::TAU;

const DESCRIPTOR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../examples/data/spur_23x67_synthetic.json"
);
/// Samples per mesh period of the transient pressure.
const PER_MESH: usize = 32;
/// Highest line shown, in mesh orders.
const MAX_MESH_ORDER: f64 = 3.3;
/// Harmonic-balance samples per mesh (127 mesh harmonics): the descriptor's stiffness changes
/// steeply where tooth pairs enter and leave contact, and the balance converges slowly in its
/// truncation (see tests/ltca_transient_spectrum.rs).
const HB_SAMPLES: usize = 256;
const TOP: usize = 14;

/// The kind of a line `j` (in units of `f_m / L`): a mesh harmonic (`j` a multiple of `L`), a
/// pinion order `o` (multiple of `L/z_p`, written as `h f_m + k f_p` with the nearest mesh
/// harmonic `h`), a gear order likewise, or a combination of both shafts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Family {
    Mesh(i64),
    PinionSideband(i64, i64),
    GearSideband(i64, i64),
    Other,
}

fn family(j: i64, l: i64, zp: i64, zg: i64) -> Family {
    let (sp, sg) = (l / zp, l / zg);
    let near = |o: i64, z: i64| {
        let h = (o as f64 / z as f64).round() as i64;
        (h, o - h * z)
    };
    if j % l == 0 {
        Family::Mesh(j / l)
    } else if j % sp == 0 {
        let (h, k) = near(j / sp, zp);
        Family::PinionSideband(h, k)
    } else if j % sg == 0 {
        let (h, k) = near(j / sg, zg);
        Family::GearSideband(h, k)
    } else {
        Family::Other
    }
}

fn label(f: Family) -> String {
    let side = |h: i64, k: i64, s: &str| {
        if h == 0 {
            format!("{k} {s}")
        } else {
            format!("{h}x GMF {} {} {s}", if k < 0 { '-' } else { '+' }, k.abs())
        }
    };
    match f {
        Family::Mesh(h) => format!("{h}x GMF"),
        Family::PinionSideband(h, k) => side(h, k, "f_p"),
        Family::GearSideband(h, k) => side(h, k, "f_g"),
        Family::Other => "pinion x gear".into(),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let rpm: f64 = args.next().map_or(Ok(3000.0), |a| a.parse())?;
    let f0: f64 = args.next().map_or(Ok(10e3), |a| a.parse())?;
    let out = args
        .next()
        .unwrap_or_else(|| "target/ltca_order_spectrum.png".into());

    let d = Descriptor::load(DESCRIPTOR.as_ref())?;
    let mut v: serde_json::Value = serde_json::from_str(gearbox_nvh::model::BENCHMARK_JSON)?;
    v["meshes"][0]["excitation"]["force_amp"] = 0.0.into();
    v["operating"]["speed_rpm"] = rpm.into();
    v["operating"]["mesh_load"] = f0.into();
    let model = Model::from_json(&v.to_string(), "benchmark with the synthetic descriptor")?;
    let (spec, s) = (model.spec(), model.structure());
    let ex = Excitation::from_descriptor(&spec.meshes[0], &d)?;
    let (zp, zg) = (d.pinion_teeth, d.gear_teeth);
    let l = hunting_cycle(zp, zg);
    let f_m = f64::from(zp) * rpm / 60.0;
    let f_p = rpm / 60.0;

    // Transient: settle, then one hunting cycle of the receiver pressure.
    let clock = std::time::Instant::now();
    let mut sim = Simulator::new(&model, &SolverOptions::default())?;
    sim.set_mesh_excitation(0, &ex)?;
    let t0 = 0.3;
    sim.advance_to(t0)?;
    let ip = Simulator::output_specs(&model)
        .iter()
        .position(|o| o.name == "ac_p")
        .ok_or("no receiver pressure output")?;
    let n = l as usize * PER_MESH;
    let period = l as f64 / f_m;
    let mut p = Vec::with_capacity(n);
    for k in 0..n {
        sim.advance_to(t0 + period * k as f64 / n as f64)?;
        p.push(sim.outputs()[ip]);
    }
    let t_sim = clock.elapsed();

    // DFT bins 1..=j_max; the phase is referred to t = 0 (theta_p = 0), like the
    // frequency-domain lines.
    let j_max = (MAX_MESH_ORDER * l as f64) as usize;
    let twiddle: Vec<Complex64> = (0..n)
        .map(|k| Complex64::from_polar(1.0, -TAU * k as f64 / n as f64))
        .collect();
    let transient: Vec<Complex64> = (1..=j_max)
        .map(|j| {
            let s: Complex64 = p
                .iter()
                .enumerate()
                .map(|(k, x)| x * twiddle[(j * k) % n])
                .sum();
            s * (2.0 / n as f64) * Complex64::from_polar(1.0, -TAU * j as f64 / period * t0)
        })
        .collect();

    // Frequency domain for the strongest transient lines.
    let mut order: Vec<usize> = (0..j_max).collect();
    order.sort_by(|&a, &b| transient[b].norm().total_cmp(&transient[a].norm()));
    let top: Vec<u64> = order[..TOP].iter().map(|&i| i as u64 + 1).collect();
    let opt = SpectrumOptions {
        rpm,
        load: f0,
        samples_per_mesh: HB_SAMPLES,
        force: ForceModel::Parametric,
    };
    let clock = std::time::Instant::now();
    let fd = spectrum(&s, 0, &ex, &opt, &top);
    let t_fd = clock.elapsed();
    let r = spec.acoustics.as_ref().ok_or("no acoustics")?.receivers[0].distance;
    let c = spec.acoustics.as_ref().ok_or("no acoustics")?.sound_speed;

    println!(
        "benchmark + SYNTHETIC 23/67 descriptor, {rpm} rpm, {:.1} kN: f_m = {f_m:.2} Hz, f_p = {f_p:.3} Hz, f_g = {:.3} Hz",
        f0 / 1e3,
        f_p * f64::from(zp) / f64::from(zg)
    );
    println!(
        "transient {:.2} s simulated in {t_sim:.2?}; harmonic balance of {TOP} lines in {t_fd:.2?}",
        t0 + period
    );
    println!(
        "{:>10} {:>10}  {:<20} {:>10} {:>10} {:>8} {:>9}",
        "order", "Hz", "line", "transient", "freq.dom.", "diff dB", "|dp|/|p|"
    );
    let mut markers = Vec::new();
    for line in &fd {
        let w = TAU * line.freq_hz;
        let p_fd = receiver_pressure(spec, &s, &line.response, w, 0).ok_or("no receiver")?
            * Complex64::from_polar(1.0, -w * r / c);
        let p_td = transient[line.index as usize - 1];
        let (ld, lf) = (spl_of_peak(p_td.norm()), spl_of_peak(p_fd.norm()));
        let fam = family(line.index as i64, l as i64, i64::from(zp), i64::from(zg));
        println!(
            "{:>10.4} {:>10.2}  {:<20} {:>7.2} dB {:>7.2} dB {:>8.4} {:>9.2e}",
            line.freq_hz / f_p,
            line.freq_hz,
            label(fam),
            ld,
            lf,
            ld - lf,
            (p_td - p_fd).norm() / p_fd.norm()
        );
        markers.push((line.freq_hz / f_p, lf));
    }

    let stems: Vec<(f64, f64, Family)> = transient
        .iter()
        .enumerate()
        .map(|(i, z)| {
            let j = i as i64 + 1;
            (
                j as f64 / (l as f64 / f64::from(zp)),
                spl_of_peak(z.norm()),
                family(j, l as i64, i64::from(zp), i64::from(zg)),
            )
        })
        .collect();
    draw(&out, &stems, &markers, zp, zg, rpm, f0)?;
    println!("wrote {out}");
    Ok(())
}

/// A legend entry and the lines it draws.
type Group = (&'static str, fn(Family) -> bool);

fn draw(
    out: &str,
    stems: &[(f64, f64, Family)],
    markers: &[(f64, f64)],
    zp: u32,
    zg: u32,
    rpm: f64,
    f0: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    // The binary registers the embedded DejaVu font in crates/gearbox-nvh-cli/src/cli/plot.rs; an example cannot use
    // that module, so it registers the font itself.
    let _ = plotters::style::register_font(
        "sans-serif",
        plotters::style::FontStyle::Normal,
        dejavu::sans::regular(),
    );
    if let Some(dir) = std::path::Path::new(out).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(out, (1400, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let top = stems.iter().map(|s| s.1).fold(0.0, f64::max);
    let ceil = (top / 10.0).ceil() * 10.0 + 10.0;
    let floor = ceil - 80.0;
    let x_max = MAX_MESH_ORDER * f64::from(zp);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Transient receiver pressure, benchmark + SYNTHETIC 23/67 spur descriptor, {rpm} rpm, {:.0} kN",
                f0 / 1e3
            ),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, floor..ceil)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc(format!(
            "pinion order (GMF harmonics at {}, {}, {}; gear order k at pinion order {zp} k / {zg})",
            zp,
            2 * zp,
            3 * zp
        ))
        .y_desc("L_p per line, dB re 20 uPa")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    // GMF harmonics: dashed verticals with labels.
    for h in 1..=3 {
        let x = f64::from(h * zp);
        let dash = (0..40).map(|i| {
            let y0 = floor + (ceil - floor) * i as f64 / 40.0;
            PathElement::new(
                vec![(x, y0), (x, y0 + (ceil - floor) / 80.0)],
                BLACK.mix(0.4),
            )
        });
        chart.draw_series(dash)?;
        chart.draw_series(std::iter::once(Text::new(
            format!("{h}x GMF"),
            (x + 0.3, ceil - 3.0),
            ("sans-serif", 16),
        )))?;
    }
    let style = |f: Family| match f {
        Family::Mesh(_) => BLUE.stroke_width(4),
        Family::PinionSideband(..) => RGBColor(230, 120, 0).stroke_width(2),
        Family::GearSideband(..) => RGBColor(0, 150, 60).stroke_width(2),
        Family::Other => RGBColor(150, 150, 150).stroke_width(1),
    };
    let groups: [Group; 4] = [
        ("combination lines", |f| f == Family::Other),
        ("gear-order lines / sidebands +- k f_g", |f| {
            matches!(f, Family::GearSideband(..))
        }),
        ("pinion-order lines / sidebands +- k f_p", |f| {
            matches!(f, Family::PinionSideband(..))
        }),
        ("GMF harmonics", |f| matches!(f, Family::Mesh(_))),
    ];
    for (name, pick) in groups {
        let sample = stems.iter().find(|s| pick(s.2) && s.1 > floor).map(|s| s.2);
        let series = chart.draw_series(
            stems
                .iter()
                .filter(|s| pick(s.2) && s.1 > floor)
                .map(|&(x, y, f)| PathElement::new(vec![(x, floor), (x, y)], style(f))),
        )?;
        if let Some(f) = sample {
            let st = style(f);
            series
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], st));
        }
    }
    chart
        .draw_series(
            markers
                .iter()
                .map(|&(x, y)| Circle::new((x, y), 6, RED.stroke_width(2))),
        )?
        .label("frequency domain (harmonic balance), top lines")
        .legend(|(x, y)| Circle::new((x + 10, y), 5, RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::MiddleRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    root.present()?;
    Ok(())
}
