//! Stepped sweeps up and down through the 1163 Hz mode of the benchmark with light load
//! (F0 = 60 N) and small backlash (0.2 um): contact loss, back-flank impacts and the jump
//! between branches. Writes a PNG (default `out/backlash_sweep.png`) and prints the table.
//!
//! `cargo run --release --example backlash_sweep [-- OUT.png]`

use gearbox_nvh::model::{Model, BENCHMARK_JSON};
use gearbox_nvh::transient::stepped::{stepped_sweep, SteppedSweep, SweepPoint};
use gearbox_nvh::transient::SolverOptions;
use plotters::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "out/backlash_sweep.png".into());
    let mut v: serde_json::Value = serde_json::from_str(BENCHMARK_JSON)?;
    v["meshes"][0]["backlash"] = 2e-7.into();
    v["operating"]["mesh_load"] = 60.0.into();
    let model = Model::from_json(&v.to_string(), "backlash sweep")?;
    let speeds: Vec<f64> = (0..=30).map(|k| 2700.0 + 20.0 * k as f64).collect();
    let rev: Vec<f64> = speeds.iter().rev().copied().collect();
    let opts = SolverOptions::default();
    let up = stepped_sweep(&model, &opts, &speeds, SteppedSweep::default())?;
    let down = stepped_sweep(&model, &opts, &rev, SteppedSweep::default())?;
    println!("dir    rpm   f_m [Hz]  DTE p-p [m]  free  back");
    for (dir, pts) in [("up", &up), ("down", &down)] {
        for p in pts.iter() {
            println!(
                "{dir:4} {:6.0} {:9.1} {:12.4e} {:5.2} {:5.2}",
                p.rpm,
                p.rpm * 23.0 / 60.0,
                p.dte_p2p,
                p.free,
                p.back
            );
        }
    }
    plot(&path, &up, &down)?;
    println!("wrote {path}");
    Ok(())
}

fn plot(
    path: &str,
    up: &[SweepPoint],
    down: &[SweepPoint],
) -> Result<(), Box<dyn std::error::Error>> {
    let _ =
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(path, (1000, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(480);
    let (x0, x1) = (
        up[0].rpm.min(down[0].rpm),
        up.last().map_or(1.0, |p| p.rpm).max(down[0].rpm),
    );
    let y1 = up
        .iter()
        .chain(down)
        .map(|p| p.dte_p2p * 1e6)
        .fold(0.0, f64::max)
        * 1.1;
    let mut c = ChartBuilder::on(&top)
        .caption(
            "Stepped sweeps, F0 = 60 N, backlash 0.2 um: DTE peak-to-peak",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0.0..y1)?;
    c.configure_mesh()
        .x_desc("pinion speed [rpm]")
        .y_desc("DTE p-p [um]")
        .draw()?;
    for (pts, color, label) in [(up, BLUE, "sweep up"), (down, RED, "sweep down")] {
        c.draw_series(LineSeries::new(
            pts.iter().map(|p| (p.rpm, p.dte_p2p * 1e6)),
            color.stroke_width(2),
        ))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        c.draw_series(
            pts.iter()
                .map(|p| Circle::new((p.rpm, p.dte_p2p * 1e6), 3, color.filled())),
        )?;
    }
    c.configure_series_labels()
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    let mut c = ChartBuilder::on(&bottom)
        .caption(
            "time fractions: free flight (solid), back flank (dashed)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, 0.0..0.6)?;
    c.configure_mesh()
        .x_desc("pinion speed [rpm]")
        .y_desc("fraction")
        .draw()?;
    for (pts, color) in [(up, BLUE), (down, RED)] {
        c.draw_series(LineSeries::new(
            pts.iter().map(|p| (p.rpm, p.free)),
            color.stroke_width(2),
        ))?;
        c.draw_series(DashedLineSeries::new(
            pts.iter().map(|p| (p.rpm, p.back)),
            6,
            4,
            color.stroke_width(2),
        ))?;
    }
    root.present()?;
    Ok(())
}
