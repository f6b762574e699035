//! A spur planetary stage as a planar model in the carrier frame: x, y and an absolute rotation
//! for sun, ring and carrier, radial/tangential translation (relative to the carrier) and an
//! absolute rotation for each planet. Every mesh row carries the carrier rotation, so the rigid
//! rotation of the train deforms no mesh; pins join planets to the carrier's translation.
//!
//! The mass matrix stays diagonal: the planets' share of the carrier's rotary inertia
//! (`N m_p R^2`) is added to the carrier, the coupling of planet and carrier velocities is
//! neglected (as are gyroscopic and centripetal terms).

use super::compile::Builder;
use super::format::*;
use crate::model::format as g;
use crate::model::format::{CoordinateKind, GROUND};
use std::f64::consts::PI;

/// Tooth counts, radii and planet positions of a checked stage.
struct Geometry {
    z_s: u32,
    z_p: u32,
    z_r: u32,
    rb_s: f64,
    rb_p: f64,
    rb_r: f64,
    /// Carrier radius (planet centres), m.
    radius: f64,
    alpha: f64,
    /// Planet position angles, rad.
    angles: Vec<f64>,
    /// Tangential pin errors, m.
    errors: Vec<f64>,
}

/// Coordinate names of one stage.
struct Names {
    sun: [String; 3],
    ring: [String; 3],
    carrier: [String; 3],
    /// Rotation coordinates present (`None` for the fixed member).
    ring_rot: Option<String>,
    carrier_rot: Option<String>,
}

impl Builder<'_> {
    pub(super) fn stage(&mut self, i: usize, st: &PlanetaryStage) {
        let p = format!("drivetrain.planetary[{i}]");
        let geo = self.stage_geometry(st, &p);
        let members_ok = self.stage_members(st, &p);
        let (Some(geo), true) = (geo, members_ok) else {
            return;
        };
        let names = self.stage_coordinates(st, &geo, &p);
        for k in 0..geo.angles.len() {
            self.planet(i, st, &geo, &names, k, &p);
        }
    }

    fn stage_geometry(&mut self, st: &PlanetaryStage, p: &str) -> Option<Geometry> {
        let mut ok = self.positive(&format!("{p}.module"), st.module);
        if !(st.pressure_angle > 0.0 && st.pressure_angle < 45.0) {
            let reason = format!("must lie in (0, 45) degrees, got {}", st.pressure_angle);
            self.fail(format!("{p}.pressure_angle"), reason);
            ok = false;
        }
        if st.carrier.teeth.is_some() {
            self.fail(format!("{p}.carrier.teeth"), "a carrier has no teeth");
            ok = false;
        }
        let mut teeth = |field: &str, z: Option<u32>| match z {
            Some(z) if z > 0 => Some(z),
            _ => {
                self.fail(
                    format!("{p}.{field}"),
                    "missing or zero: give the tooth count",
                );
                None
            }
        };
        let z_s = teeth("sun.teeth", st.sun.teeth);
        let z_r = teeth("ring.teeth", st.ring.teeth);
        let z_p = teeth("planets.teeth", Some(st.planets.teeth));
        let (Some(z_s), Some(z_r), Some(z_p), true) = (z_s, z_r, z_p, ok) else {
            return None;
        };
        if z_r != z_s + 2 * z_p {
            self.fail(
                format!("{p}.ring.teeth"),
                format!(
                    "inconsistent tooth counts: standard gears need ring = sun + 2 planet = {}, got {z_r}",
                    z_s + 2 * z_p
                ),
            );
            return None;
        }
        let angles = self.planet_angles(st, z_s + z_r, z_p, p)?;
        let n = angles.len();
        let errors = match &st.planets.position_errors {
            Some(e) if e.len() == n && e.iter().all(|v| v.is_finite()) => e.clone(),
            Some(_) => {
                let reason = format!("needs {n} finite values, one per planet");
                self.fail(format!("{p}.planets.position_errors"), reason);
                return None;
            }
            None => vec![0.0; n],
        };
        let alpha = st.pressure_angle * PI / 180.0;
        let r = |z: u32| st.module * f64::from(z) / 2.0;
        Some(Geometry {
            z_s,
            z_p,
            z_r,
            rb_s: r(z_s) * alpha.cos(),
            rb_p: r(z_p) * alpha.cos(),
            rb_r: r(z_r) * alpha.cos(),
            radius: r(z_s) + r(z_p),
            alpha,
            angles,
            errors,
        })
    }

    /// Planet angles that satisfy the assembly condition `(z_s + z_r) psi / 2 pi` integer and
    /// leave room between neighbouring planets' tip circles.
    fn planet_angles(
        &mut self,
        st: &PlanetaryStage,
        sum: u32,
        z_p: u32,
        p: &str,
    ) -> Option<Vec<f64>> {
        let pl = &st.planets;
        let cp = format!("{p}.planets.count");
        if pl.count == 0 {
            self.fail(cp, "at least one planet is needed");
            return None;
        }
        let n = pl.count as usize;
        let angles: Vec<f64> = match &pl.angles {
            None => {
                if !sum.is_multiple_of(pl.count) {
                    self.fail(
                        cp,
                        format!(
                            "{} equally spaced planets do not fit: (sun + ring teeth) / count = {sum} / {} is not a whole number",
                            pl.count, pl.count
                        ),
                    );
                    return None;
                }
                (0..n).map(|k| 2.0 * PI * k as f64 / n as f64).collect()
            }
            Some(deg) => {
                if deg.len() != n {
                    let reason = format!("needs {n} angles, one per planet");
                    self.fail(format!("{p}.planets.angles"), reason);
                    return None;
                }
                for (k, a) in deg.iter().enumerate() {
                    let teeth = f64::from(sum) * a / 360.0;
                    if !a.is_finite() || (teeth - teeth.round()).abs() > 1e-6 {
                        self.fail(
                            format!("{p}.planets.angles[{k}]"),
                            format!("a planet at {a} degrees cannot be assembled: (sun + ring teeth) x angle / 360 = {teeth:.6} must be a whole number"),
                        );
                        return None;
                    }
                }
                deg.iter().map(|a| a * PI / 180.0).collect()
            }
        };
        let mut sorted: Vec<f64> = angles.iter().map(|a| a.rem_euclid(2.0 * PI)).collect();
        sorted.sort_by(f64::total_cmp);
        let radius = st.module * f64::from(sum) / 4.0;
        let tip = st.module * (f64::from(z_p) + 2.0);
        for k in (0..n).filter(|_| n > 1) {
            let gap = if k + 1 < n {
                sorted[k + 1] - sorted[k]
            } else {
                sorted[0] + 2.0 * PI - sorted[k]
            };
            if 2.0 * radius * (gap / 2.0).sin() <= tip {
                self.fail(
                    cp.clone(),
                    format!("{n} planets do not fit: neighbouring planets' tip circles ({tip:.4e} m) overlap on the carrier radius {radius:.4e} m"),
                );
                return None;
            }
        }
        Some(angles)
    }

    /// Masses, supports and the fixed/connected state of sun, ring and carrier.
    fn stage_members(&mut self, st: &PlanetaryStage, p: &str) -> bool {
        let mut ok = true;
        let members = [
            ("sun", &st.sun, false),
            ("ring", &st.ring, st.fixed == Fixed::Ring),
            ("carrier", &st.carrier, st.fixed == Fixed::Carrier),
        ];
        for (field, m, fixed) in members {
            let mp = format!("{p}.{field}");
            ok &= self.positive(&format!("{mp}.mass"), m.mass)
                & self.positive(&format!("{mp}.inertia"), m.inertia)
                & self.positive(&format!("{mp}.radial_support"), m.radial_support);
            match (&m.shaft, fixed) {
                (Some(_), true) => {
                    self.fail(
                        format!("{mp}.shaft"),
                        format!("the {field} is fixed (`fixed`): it turns with no shaft"),
                    );
                    ok = false;
                }
                (None, false) => {
                    self.fail(format!("{mp}.shaft"), format!("missing: the {field} turns, name the shaft node it drives or is driven by"));
                    ok = false;
                }
                (Some(node), false) => {
                    ok &= self.node(node, &format!("{mp}.shaft")).is_some();
                    match m.coupling_stiffness {
                        Some(k) => ok &= self.positive(&format!("{mp}.coupling_stiffness"), k),
                        None => {
                            self.fail(
                                format!("{mp}.coupling_stiffness"),
                                "missing: the torsional stiffness to the shaft",
                            );
                            ok = false;
                        }
                    }
                }
                (None, true) => {}
            }
        }
        let pl = &st.planets;
        let pp = format!("{p}.planets");
        ok &= self.positive(&format!("{pp}.mass"), pl.mass)
            & self.positive(&format!("{pp}.inertia"), pl.inertia)
            & self.positive(&format!("{pp}.pin_radial"), pl.pin_radial)
            & self.positive(&format!("{pp}.pin_tangential"), pl.pin_tangential);
        ok
    }

    /// Coordinates, supports and shaft couplings of sun, ring and carrier.
    fn stage_coordinates(&mut self, st: &PlanetaryStage, geo: &Geometry, p: &str) -> Names {
        let n = &st.name;
        let planets = geo.angles.len() as f64;
        let carrier_inertia = st.carrier.inertia + planets * st.planets.mass * geo.radius.powi(2);
        let members = [
            ("sun", &st.sun, st.sun.inertia, false),
            ("ring", &st.ring, st.ring.inertia, st.fixed == Fixed::Ring),
            (
                "carrier",
                &st.carrier,
                carrier_inertia,
                st.fixed == Fixed::Carrier,
            ),
        ];
        let mut rot = Vec::new();
        for (field, m, inertia, fixed) in members {
            let mp = format!("{p}.{field}");
            let base = format!("{n}_{field}");
            for d in ["x", "y"] {
                let c = format!("{base}_{d}");
                self.coordinate(&c, CoordinateKind::Translational, m.mass, &mp);
                let support = format!("{base}_support_{d}");
                self.spring(support, &c, GROUND, m.radial_support, &mp);
            }
            if fixed {
                rot.push(None);
                continue;
            }
            self.coordinate(&base, CoordinateKind::Rotational, inertia, &mp);
            if let (Some(node), Some(k)) = (&m.shaft, m.coupling_stiffness) {
                let shaft_rz = self.nodes[node].coords[5].clone();
                let coords = vec![base.clone(), shaft_rz];
                let kk = vec![vec![k, -k], vec![-k, k]];
                self.matrix(
                    format!("{base}_coupling"),
                    coords,
                    kk,
                    &format!("{mp}.shaft"),
                );
            }
            rot.push(Some(base));
        }
        let names3 = |field: &str| {
            let b = format!("{n}_{field}");
            [format!("{b}_x"), format!("{b}_y"), b]
        };
        Names {
            sun: names3("sun"),
            ring: names3("ring"),
            carrier: names3("carrier"),
            ring_rot: rot[1].clone(),
            carrier_rot: rot[2].clone(),
        }
    }

    /// Planet `k`: coordinates, pin bearing and its two meshes.
    fn planet(
        &mut self,
        i: usize,
        st: &PlanetaryStage,
        geo: &Geometry,
        names: &Names,
        k: usize,
        p: &str,
    ) {
        let n = &st.name;
        let pp = format!("{p}.planets");
        let base = format!("{n}_p{}", k + 1);
        let (pr, pt) = (format!("{base}_r"), format!("{base}_t"));
        self.coordinate(&pr, CoordinateKind::Translational, st.planets.mass, &pp);
        self.coordinate(&pt, CoordinateKind::Translational, st.planets.mass, &pp);
        self.coordinate(&base, CoordinateKind::Rotational, st.planets.inertia, &pp);
        let psi = geo.angles[k];
        let (c, s) = (psi.cos(), psi.sin());
        // Pin deflection: planet minus carrier translation, radial and tangential.
        let br = [1.0, 0.0, -c, -s];
        let bt = [0.0, 1.0, s, -c];
        let (kr, kt) = (st.planets.pin_radial, st.planets.pin_tangential);
        let kp: Vec<Vec<f64>> = (0..4)
            .map(|a| {
                (0..4)
                    .map(|b| kr * br[a] * br[b] + kt * bt[a] * bt[b])
                    .collect()
            })
            .collect();
        let coords = vec![
            pr.clone(),
            pt.clone(),
            names.carrier[0].clone(),
            names.carrier[1].clone(),
        ];
        self.matrix(format!("brg_{n}_pin{}", k + 1), coords, kp, &pp);
        let (d_s, d_r) = self.signs.stage_flank.get(i).copied().unwrap_or((1.0, 1.0));
        let e = [c, s];
        let t = [-s, c];
        let (ca, sa) = (geo.alpha.cos(), geo.alpha.sin());
        let normal = |d: f64| [d * ca * t[0] + sa * e[0], d * ca * t[1] + sa * e[1]];
        let carrier = names.carrier_rot.clone();
        let term = |c: &str, f: f64| g::Projection {
            coordinate: c.to_string(),
            factor: f,
        };
        // Sun (pinion) on planet k (gear), external.
        let ns = normal(d_s);
        let mut sun = vec![
            term(&names.sun[0], ns[0]),
            term(&names.sun[1], ns[1]),
            term(&names.sun[2], d_s * geo.rb_s),
            term(&pr, -sa),
            term(&pt, -d_s * ca),
            term(&base, d_s * geo.rb_p),
        ];
        if let Some(cr) = &carrier {
            sun.push(term(cr, -d_s * (geo.rb_s + geo.rb_p)));
        }
        // Planet k (pinion) in the ring (gear), internal.
        let nr = normal(d_r);
        let ring_gear = names
            .ring_rot
            .clone()
            .unwrap_or_else(|| names.ring[0].clone());
        let mut ring = vec![
            term(&pr, sa),
            term(&pt, d_r * ca),
            term(&base, d_r * geo.rb_p),
            term(&names.ring[0], -nr[0]),
            term(&names.ring[1], -nr[1]),
        ];
        if let Some(rr) = &names.ring_rot {
            ring.push(term(rr, -d_r * geo.rb_r));
        }
        if let Some(cr) = &carrier {
            ring.push(term(cr, d_r * (geo.rb_r - geo.rb_p)));
        }
        // A pin ahead by e_k shifts the planet along t: the contacts see it as a TE.
        let err = geo.errors[k];
        let sides = [
            (
                "sun",
                &st.sun_mesh,
                (names.sun[2].clone(), geo.z_s, geo.rb_s),
                (base.clone(), geo.z_p, geo.rb_p),
                sun,
                d_s * ca * err,
                -f64::from(geo.z_s) * psi,
            ),
            (
                "ring",
                &st.ring_mesh,
                (base.clone(), geo.z_p, geo.rb_p),
                (ring_gear, geo.z_r, geo.rb_r),
                ring,
                -d_r * ca * err,
                -f64::from(geo.z_r) * psi,
            ),
        ];
        for (field, m, pin, gear, loa, te, phase) in sides {
            let side = |(coordinate, teeth, rb): (String, u32, f64)| g::GearSide {
                coordinate,
                teeth,
                base_radius: Some(rb),
            };
            let mut transmission_error = m.transmission_error.clone();
            transmission_error.mean += te;
            let mesh = g::Mesh {
                name: format!("gr_{n}_{field}{}", k + 1),
                pinion: side(pin),
                gear: side(gear),
                line_of_action: Some(loa),
                k_mean: m.k_mean,
                damping: m.damping,
                backlash: m.backlash,
                transmission_error,
                stiffness_variation: m.stiffness_variation.clone(),
                excitation: m.excitation.clone(),
                stiffness_source: m.stiffness_source,
                carrier: carrier.clone(),
                phase_offset: phase.rem_euclid(2.0 * PI),
                // The sun-planet meshes share the stage's load: `<stage>_load_share[i]`.
                group: (field == "sun").then(|| n.clone()),
            };
            self.mesh(mesh, &format!("{p}.{field}_mesh"));
        }
    }
}
