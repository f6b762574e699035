//! A documented analytic spur-gear mesh model that produces SYNTHETIC excitation descriptors:
//! what an LTCA would hand over, from textbook formulas instead of a contact analysis.
//!
//! Model (all along the line of action, quasi-static):
//! - involute geometry of standard gears (no profile shift, addendum `h_a* m`), contact ratio
//!   `eps_alpha = (sqrt(r_a1^2 - r_b1^2) + sqrt(r_a2^2 - r_b2^2) - a sin(alpha)) / p_b`;
//! - tooth-pair stiffness from ISO 6336-1 (method B): single-tooth stiffness
//!   `c' = C_M C_R C_B / q'` with the ISO polynomial `q'`, `C_M = 0.8`, `C_R = 1` (solid
//!   blanks), `C_B` of the basic rack; along the path of contact a parabola peaking at `c' b`
//!   mid-path whose mean reproduces the ISO mesh stiffness `c_gamma_alpha = c' (0.75 eps + 0.25)`
//!   exactly (its end value is `1 - 0.75 (1 - 1/eps)` of the peak);
//! - linear tip relief of amount `C_a` over a roll length `L_a` at both ends of the path (gear
//!   tip at the start of contact, pinion tip at the end), acting as an initial gap;
//! - at each mesh phase the pairs in the path share the load `F` like springs with gaps:
//!   `F = sum k_j max(delta - gap_j, 0)`; the loaded TE is `delta`, the mesh stiffness the
//!   tangent `sum_active k_j`.
//!
//! Phase reference: `phi = 0` when tooth pair 0 is at the pitch point; `phi` grows with the
//! pinion roll (contact moves from the pinion root towards its tip).

use super::descriptor::{
    AngleSpec, DescriptorFile, LevelFile, Quantity, Runout, ToothFile, Units, FORMAT, VERSION,
};
use std::f64::consts::{PI, TAU};

/// A standard spur gear pair with linear tip relief. Lengths in m.
#[derive(Debug, Clone, PartialEq)]
pub struct SpurPair {
    pub module: f64,
    /// rad
    pub pressure_angle: f64,
    pub z_p: u32,
    pub z_g: u32,
    pub face_width: f64,
    /// Addendum coefficient h_a* (1 for the standard basic rack).
    pub addendum: f64,
    /// Dedendum coefficient h_fP* of the basic rack (1.25 standard), for ISO's C_B.
    pub rack_dedendum: f64,
    /// Tip relief amount C_a on each gear, m.
    pub relief: f64,
    /// Relief length along the line of action from each end of the path, m.
    pub relief_length: f64,
}

impl SpurPair {
    /// The benchmark's 23/67 pair: module 3 mm, 20 deg, face width 58 mm (mean ISO mesh
    /// stiffness about 1.19e9 N/m, the benchmark's 1.2e9 within 1 %), long tip relief of 12 um
    /// over the double-contact zone (designed for about 10 kN).
    pub fn benchmark_23x67() -> SpurPair {
        let mut p = SpurPair {
            module: 3e-3,
            pressure_angle: 20f64.to_radians(),
            z_p: 23,
            z_g: 67,
            face_width: 58e-3,
            addendum: 1.0,
            rack_dedendum: 1.25,
            relief: 12e-6,
            relief_length: 0.0,
        };
        p.relief_length = p.path_of_contact() - p.base_pitch();
        p
    }

    pub fn base_radius(&self, z: u32) -> f64 {
        self.module * f64::from(z) / 2.0 * self.pressure_angle.cos()
    }

    pub fn tip_radius(&self, z: u32) -> f64 {
        self.module * (f64::from(z) / 2.0 + self.addendum)
    }

    pub fn center_distance(&self) -> f64 {
        self.module * f64::from(self.z_p + self.z_g) / 2.0
    }

    /// `p_b = pi m cos(alpha)`: the roll length of one mesh cycle.
    pub fn base_pitch(&self) -> f64 {
        PI * self.module * self.pressure_angle.cos()
    }

    /// Length of the path of contact A..E.
    pub fn path_of_contact(&self) -> f64 {
        let leg = |z| (self.tip_radius(z).powi(2) - self.base_radius(z).powi(2)).sqrt();
        leg(self.z_p) + leg(self.z_g) - self.center_distance() * self.pressure_angle.sin()
    }

    pub fn contact_ratio(&self) -> f64 {
        self.path_of_contact() / self.base_pitch()
    }

    /// Position of the pitch point on the path, measured from A (start of contact).
    pub fn pitch_point(&self) -> f64 {
        let t1a = self.center_distance() * self.pressure_angle.sin()
            - (self.tip_radius(self.z_g).powi(2) - self.base_radius(self.z_g).powi(2)).sqrt();
        self.base_radius(self.z_p) * self.pressure_angle.tan() - t1a
    }

    /// ISO 6336-1 single-tooth stiffness c' per face width, N/m per m (N/m^2).
    pub fn single_tooth_stiffness(&self) -> f64 {
        let (zn1, zn2) = (f64::from(self.z_p), f64::from(self.z_g));
        // q' in mm um / N for zero profile shift.
        let q = 0.04723 + 0.15551 / zn1 + 0.25791 / zn2;
        let c_th = 1.0 / q; // N / (mm um)
        let c_m = 0.8;
        let c_r = 1.0;
        let c_b = (1.0 + 0.5 * (1.2 - self.rack_dedendum))
            * (1.0 - 0.02 * (20.0 - self.pressure_angle.to_degrees()));
        c_th * c_m * c_r * c_b * 1e9 // N/(mm um) = 1e9 N/m^2
    }

    /// ISO 6336-1 mean mesh stiffness c_gamma_alpha per face width (spur), N/m^2.
    pub fn mesh_stiffness_per_width(&self) -> f64 {
        self.single_tooth_stiffness() * (0.75 * self.contact_ratio() + 0.25)
    }

    /// Stiffness of one tooth pair at roll position `s` (0..path), N/m.
    pub fn pair_stiffness(&self, s: f64) -> f64 {
        let g = self.path_of_contact();
        let drop = 0.75 * (1.0 - 1.0 / self.contact_ratio());
        let u = 2.0 * s / g - 1.0;
        self.single_tooth_stiffness() * self.face_width * (1.0 - drop * u * u)
    }

    /// Initial gap of a pair at roll position `s` from the two tip reliefs, m.
    pub fn relief_gap(&self, s: f64) -> f64 {
        let g = self.path_of_contact();
        let ramp = |d: f64| {
            if self.relief_length > 0.0 {
                self.relief * (1.0 - d / self.relief_length).max(0.0)
            } else {
                0.0
            }
        };
        ramp(s) + ramp(g - s)
    }

    /// Loaded TE `delta` (m) and tangent mesh stiffness (N/m) at mesh phase `phi` under the
    /// line-of-action load `load` (N, > 0).
    pub fn quasi_static(&self, phi: f64, load: f64) -> (f64, f64) {
        let (g, pb) = (self.path_of_contact(), self.base_pitch());
        let s0 = (self.pitch_point() + phi / TAU * pb).rem_euclid(pb);
        // Pairs in contact: s0, s0 + pb, ... within the path (at most ceil(eps) + 1 of them).
        let mut pairs: Vec<(f64, f64)> = (0..)
            .map(|j| s0 + f64::from(j) * pb)
            .take_while(|s| *s <= g)
            .map(|s| (self.relief_gap(s), self.pair_stiffness(s)))
            .collect();
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut ksum, mut kgap) = (0.0, 0.0);
        for (i, (gap, k)) in pairs.iter().enumerate() {
            ksum += k;
            kgap += k * gap;
            let delta = (load + kgap) / ksum;
            if pairs.get(i + 1).is_none_or(|next| delta <= next.0) {
                return (delta, ksum);
            }
        }
        unreachable!("at least one pair is always in the path (contact ratio >= 1)")
    }

    /// A SYNTHETIC descriptor: loaded TE (um) and tangent stiffness (N/um) at `samples`
    /// mesh phases (deg, open table) for each load (kN), with the given tooth data.
    pub fn descriptor(
        &self,
        loads_kn: &[f64],
        samples: usize,
        tooth: Option<ToothFile>,
        damping: f64,
    ) -> DescriptorFile {
        let angle: Vec<f64> = (0..samples)
            .map(|i| 360.0 * i as f64 / samples as f64)
            .collect();
        let levels = loads_kn
            .iter()
            .map(|&kn| {
                let (te, k): (Vec<f64>, Vec<f64>) = angle
                    .iter()
                    .map(|a| {
                        let (d, k) = self.quasi_static(a.to_radians(), kn * 1e3);
                        (round(d * 1e6, 5), round(k * 1e-6, 3))
                    })
                    .unzip();
                LevelFile {
                    load: kn,
                    angle: angle.clone(),
                    te,
                    stiffness: k,
                }
            })
            .collect();
        DescriptorFile {
            format: FORMAT.into(),
            version: VERSION,
            label: "SYNTHETIC: analytic 23/67 spur mesh (ISO 6336-1 stiffness, linear tip relief), not LTCA or measured data".into(),
            synthetic: true,
            source: format!(
                "gearbox-nvh examples/make_spur_descriptor.rs: module {} mm, pressure angle {} deg, face width {} mm, tip relief {} um over {:.3} mm, contact ratio {:.4}",
                self.module * 1e3,
                self.pressure_angle.to_degrees(),
                self.face_width * 1e3,
                self.relief * 1e6,
                self.relief_length * 1e3,
                self.contact_ratio()
            ),
            pinion_teeth: self.z_p,
            gear_teeth: self.z_g,
            angle: AngleSpec {
                quantity: "mesh_phase".into(),
                unit: "deg".into(),
                zero_at: 0.0,
                phase_reference: "tooth pair 0 at the pitch point, drive flank; phi grows with pinion roll".into(),
            },
            units: Units { te: "um".into(), stiffness: "N/um".into(), load: "kN".into() },
            te_kind: "loaded".into(),
            levels,
            mesh_damping: Some(Quantity { value: damping, unit: "N s/m".into() }),
            contact_ratio: Some(round(self.contact_ratio(), 6)),
            tooth,
        }
    }
}

/// Loads (kN) and samples per mesh cycle of the shipped sample.
pub const SAMPLE_LOADS_KN: [f64; 4] = [2.5, 5.0, 10.0, 20.0];
pub const SAMPLE_POINTS: usize = 120;
/// Mesh damping of the sample: the benchmark's `beta * k_mean = 2.864e-6 s * 1.2e9 N/m`.
pub const SAMPLE_DAMPING: f64 = 3436.8;

/// The shipped SYNTHETIC sample `examples/data/spur_23x67_synthetic.{json,csv}`.
pub fn sample_descriptor() -> DescriptorFile {
    let pair = SpurPair::benchmark_23x67();
    let tooth = synthetic_tooth_data(pair.z_p, pair.z_g);
    pair.descriptor(&SAMPLE_LOADS_KN, SAMPLE_POINTS, Some(tooth), SAMPLE_DAMPING)
}

fn round(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

/// SYNTHETIC tooth data for the sample: a long-wave pitch-error pattern with a small
/// tooth-to-tooth scatter on each gear (um), and runout (um, deg).
pub fn synthetic_tooth_data(z_p: u32, z_g: u32) -> ToothFile {
    let errors = |z: u32, amp: f64, phase: f64| -> Vec<f64> {
        (0..z)
            .map(|i| {
                let th = TAU * f64::from(i) / f64::from(z);
                let scatter = f64::from((i * 7 + 3) % 5) - 2.0; // deterministic -2..2
                round(amp * (th + phase).sin() + 0.3 * scatter, 3)
            })
            .collect()
    };
    ToothFile {
        pinion_errors: errors(z_p, 2.0, 0.5),
        gear_errors: errors(z_g, 3.0, -1.2),
        pinion_runout: Some(Runout {
            amplitude: 8.0,
            phase: 30.0,
        }),
        gear_runout: Some(Runout {
            amplitude: 12.0,
            phase: -60.0,
        }),
        phase_unit: "deg".into(),
    }
}

/// The CSV form of a descriptor (see [`super::csv`]).
pub fn to_csv(d: &DescriptorFile) -> String {
    let mut s = String::new();
    let mut meta = |k: &str, v: String| s.push_str(&format!("# {k} = {v}\n"));
    meta("format", d.format.clone());
    meta("version", d.version.to_string());
    meta("label", serde_json::to_string(&d.label).unwrap_or_default());
    meta("synthetic", d.synthetic.to_string());
    meta(
        "source",
        serde_json::to_string(&d.source).unwrap_or_default(),
    );
    meta("pinion_teeth", d.pinion_teeth.to_string());
    meta("gear_teeth", d.gear_teeth.to_string());
    meta("angle.quantity", d.angle.quantity.clone());
    meta("angle.zero_at", d.angle.zero_at.to_string());
    meta(
        "angle.phase_reference",
        serde_json::to_string(&d.angle.phase_reference).unwrap_or_default(),
    );
    meta("te_kind", d.te_kind.clone());
    if let Some(c) = &d.mesh_damping {
        meta("mesh_damping", serde_json::to_string(c).unwrap_or_default());
    }
    if let Some(c) = d.contact_ratio {
        meta("contact_ratio", c.to_string());
    }
    if let Some(t) = &d.tooth {
        meta("tooth", serde_json::to_string(t).unwrap_or_default());
    }
    s.push_str(&format!(
        "load[{}],angle[{}],te[{}],stiffness[{}]\n",
        d.units.load, d.angle.unit, d.units.te, d.units.stiffness
    ));
    for l in &d.levels {
        for i in 0..l.angle.len() {
            s.push_str(&format!(
                "{},{},{},{}\n",
                l.load, l.angle[i], l.te[i], l.stiffness[i]
            ));
        }
    }
    s
}
