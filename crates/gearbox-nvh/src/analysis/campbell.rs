//! The Campbell diagram: the natural frequencies against the input speed with the excitation
//! orders as lines through the origin, and where they cross (the speeds at which an order
//! excites a mode: the resonances of a run-up).
//!
//! Orders per mesh: the mesh frequency's harmonics `h z_p |n_p - n_c| / 60` (pinion speed
//! relative to the carrier for a planetary mesh), its first sidebands at the mesh frequency plus
//! and minus each of its two shafts' speeds (eccentricity and runout modulation), and each shaft's
//! first order. Speeds follow the model's ratio chain (`Structure::ratio`); a line-of-action
//! model's pinion turns at the input speed. The structure's natural frequencies do not depend on
//! the speed here (no gyroscopic terms): each mode is a horizontal line.

use crate::model::Model;

/// An excitation order: its label and frequency per input rpm, Hz/rpm.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderLine {
    pub label: String,
    pub hz_per_rpm: f64,
}

/// A crossing of an order line with a natural frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    pub rpm: f64,
    pub order: String,
    /// 1-based, as `gearbox-nvh modes` numbers them.
    pub mode: usize,
    pub frequency_hz: f64,
}

/// The excitation orders of `model`'s meshes: `harmonics` mesh-frequency harmonics, the first
/// shaft sidebands of the mesh frequency and the shafts' first orders (each shaft once).
pub fn order_lines(model: &Model, harmonics: u32) -> Vec<OrderLine> {
    let s = model.structure();
    let ratio = |name: &str| s.index_of(name).map_or(0.0, |i| s.ratio[i]);
    let mut lines = Vec::new();
    let mut shafts: Vec<(String, f64)> = Vec::new();
    for m in &model.spec().meshes {
        let carrier = m.carrier.as_deref().map_or(0.0, ratio);
        let (mut rp, mut rg) = (ratio(&m.pinion.coordinate), ratio(&m.gear.coordinate));
        if rp == 0.0 && rg == 0.0 {
            // A line-of-action model: the pinion at the input speed, the gear by the teeth.
            rp = 1.0;
            rg = -f64::from(m.pinion.teeth) / f64::from(m.gear.teeth);
        }
        let (np, ng) = ((rp - carrier).abs() / 60.0, (rg - carrier).abs() / 60.0);
        let gmf = f64::from(m.pinion.teeth) * np;
        for h in 1..=harmonics {
            lines.push(OrderLine {
                label: format!("{} {h}x GMF", m.name),
                hz_per_rpm: f64::from(h) * gmf,
            });
        }
        for (side, n) in [(&m.pinion.coordinate, np), (&m.gear.coordinate, ng)] {
            for (sign, what) in [(-1.0, "-"), (1.0, "+")] {
                lines.push(OrderLine {
                    label: format!("{} GMF {what} 1x {side}", m.name),
                    hz_per_rpm: gmf + sign * n,
                });
            }
            if !shafts.iter().any(|(name, _)| name == side) {
                shafts.push((side.clone(), n));
            }
        }
    }
    for (name, n) in shafts {
        lines.push(OrderLine {
            label: format!("1x {name}"),
            hz_per_rpm: n,
        });
    }
    lines.retain(|l| l.hz_per_rpm > 0.0);
    lines
}

/// Every crossing of `lines` with the natural frequencies `frequencies_hz` between `rpm_lo` and
/// `rpm_hi`, by speed.
pub fn crossings(
    frequencies_hz: &[f64],
    lines: &[OrderLine],
    rpm_lo: f64,
    rpm_hi: f64,
) -> Vec<Crossing> {
    let mut out: Vec<Crossing> = lines
        .iter()
        .flat_map(|l| {
            frequencies_hz
                .iter()
                .enumerate()
                .filter(|(_, f)| **f > 0.0)
                .map(move |(k, &f)| Crossing {
                    rpm: f / l.hz_per_rpm,
                    order: l.label.clone(),
                    mode: k + 1,
                    frequency_hz: f,
                })
        })
        .filter(|c| (rpm_lo..=rpm_hi).contains(&c.rpm))
        .collect();
    out.sort_by(|a, b| a.rpm.total_cmp(&b.rpm));
    out
}
