//! The transient equations of docs/model.md section 2 as a first-order system
//! `y' = f(t, y)` for a fixed contact mode, with the root functions whose sign changes are
//! the contact events, and the energy of the state.
//!
//! State layout: `[q (n), q' (n), theta_p (speed-driven models only), work integrals (5)]`.
//! Contact modes (`mode`) are discrete state: between events the right-hand side is smooth,
//! because each element keeps the force law of its current mode (continued past the boundary
//! until the event is located).

use super::basis::Basis;
use crate::excitation::{Excitation, MeshArg};
use crate::model::format::{CoordinateKind, Drive, StiffnessSource};
use crate::model::statics::Contact;
use crate::model::Model;
use crate::signal::Signal;
use nalgebra::DMatrix;
use std::f64::consts::PI;
use std::sync::Arc;

/// Offsets of the work integrals after `acc` in the state.
pub const W_EXT: usize = 0;
pub const W_PARAM: usize = 1;
pub const W_TE: usize = 2;
pub const D_STRUCT: usize = 3;
pub const D_MESH: usize = 4;
pub const N_WORK: usize = 5;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub n: usize,
    /// Index of theta_p (speed-driven models).
    pub theta: Option<usize>,
    /// First work integral.
    pub acc: usize,
    pub len: usize,
    /// Components under error control (the work integrals are quadratures of the others).
    pub n_err: usize,
}

/// A physical quantity linear in the coordinates of the equations: `(coordinate, factor)`
/// terms. One coordinate in physical coordinates; a combination of basis vectors in a reduced
/// basis ([`super::basis::Basis`]).
pub type Terms = Vec<(usize, f64)>;

/// `sum factor * x[coordinate]` over `terms`.
#[inline]
pub fn dot(terms: &[(usize, f64)], x: &[f64]) -> f64 {
    terms.iter().map(|&(i, f)| f * x[i]).sum()
}

#[derive(Debug, Clone, PartialEq)]
pub enum PhaseSource {
    /// `theta_p` integrated from the speed input, times the pinion's speed ratio (relative to
    /// its carrier).
    Speed { ratio: f64 },
    /// The angle of a rotational coordinate, and its carrier's (empty without a carrier).
    Coordinate { pinion: Terms, carrier: Terms },
}

#[derive(Debug, Clone, PartialEq)]
pub struct MeshModel {
    pub name: String,
    /// Non-zero entries of the line-of-action row G.
    pub g: Vec<(usize, f64)>,
    pub k_mean: f64,
    pub c_m: f64,
    pub backlash: f64,
    pub z_p: f64,
    pub z_g: f64,
    pub phase: PhaseSource,
    /// Added to the mesh phase, rad (planet phasing).
    pub phase_offset: f64,
    /// The gear's rotational coordinate (tooth-indexed data in torque-driven models).
    pub gear_coordinate: Option<Terms>,
    /// The mesh's excitation with its streamed inputs `<mesh>_te_ext` and `<mesh>_km_ext`.
    pub exc: Excitation,
    pub force_amp: f64,
    pub force_order: f64,
    pub force_phase: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct BearingModel {
    pub name: String,
    /// The relative displacement `d = q_from - q_to`.
    pub d: Terms,
    pub k: f64,
    pub clearance: f64,
    pub exponent: f64,
    /// Linear without clearance: kept in K_s.
    pub linear: bool,
}

/// The operating inputs a master can change between communication points (the streamed mesh
/// inputs are part of each mesh's [`Excitation`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// rpm
    pub speed: Signal,
    pub mesh_load: Signal,
    pub drive_torque: Signal,
    pub load_torque: Signal,
}

/// Mesh quantities at one state, in the current contact mode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshState {
    pub delta: f64,
    pub delta_d: f64,
    pub phi: f64,
    pub x: f64,
    pub xd: f64,
    pub g: f64,
    pub k: f64,
    /// dk_m/dt
    pub kd: f64,
    /// de/dt (internal TE and streamed TE)
    pub e_rate: f64,
    pub fm: f64,
    /// The force law before the no-pull clip.
    pub raw: f64,
    pub fdamp: f64,
    /// Static load plus equivalent harmonic force, N.
    pub fext: f64,
    pub contact: i8,
}

/// A mesh at zero deflection (linear models): `x = -e`, `xd = -de/dt`, the external force,
/// the stiffness and the excitation `w = F_ext + k_m e + c_m e'`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshRest {
    pub x: f64,
    pub xd: f64,
    pub fext: f64,
    pub k: f64,
    pub w: f64,
}

/// What a root function watches: element `mode_index`, upper or lower boundary, or (`push`)
/// the sign of a mesh's unclipped contact force (the no-pull clip switches there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootFn {
    pub mode_index: usize,
    pub upper: bool,
    pub push: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub layout: Layout,
    pub names: Vec<String>,
    pub m_diag: Vec<f64>,
    minv: Vec<f64>,
    /// Row-major `M^-1` when the mass matrix is not diagonal (a superelement's coupled mass);
    /// `minv` is then unused.
    minv_full: Option<Vec<f64>>,
    /// Row-major `M` when not diagonal.
    m_full: Option<Vec<f64>>,
    /// `M r`: the momentum of the rigid rotation per rad/s of the input.
    m_ratio: Vec<f64>,
    /// Row-major n x n.
    k_s: Vec<f64>,
    c_s: Vec<f64>,
    pub meshes: Vec<MeshModel>,
    pub bearings: Vec<BearingModel>,
    /// (input, output) coordinates carrying drive and load torque (torque drive).
    pub torque: Option<(Terms, Terms)>,
    /// Output coordinate carrying the load torque under a speed drive that holds the input.
    pub speed_load: Option<Terms>,
    /// Per coordinate: rigid rotation per radian of the input.
    pub ratio: Vec<f64>,
    /// The rotational coordinates with speed and angle outputs.
    pub shafts: Vec<Shaft>,
    /// Load-sharing groups: name and member meshes.
    pub groups: Vec<(String, Vec<usize>)>,
    /// Output points: `(coordinate, factor)` terms (a held coordinate contributes nothing).
    pub points: Vec<Terms>,
    /// The ERP patches, when the model has any.
    pub patches: Option<Patches>,
    pub inputs: Inputs,
    /// Contact mode per mesh, then per bearing: 1, 0, -1.
    pub mode: Vec<i8>,
    /// Per mesh: in contact but the damping would pull, so the force is clipped to zero.
    pub clipped: Vec<bool>,
    /// Per mesh: the unclipped force slides along zero (the clip would switch at every step);
    /// the clip is then applied continuously, without events, until the contact mode changes.
    pub sliding: Vec<bool>,
    pub roots: Vec<RootFn>,
    /// Per state component: absolute and relative tolerance weights.
    pub atol: Vec<f64>,
    pub rtol: Vec<f64>,
    /// The reduced basis when the coordinates of the equations are modal
    /// ([`System::in_basis`]); `None` in physical coordinates.
    pub basis: Option<Arc<Basis>>,
}

/// ERP patches on the coordinates of the equations: `rho c A` and the normal-velocity terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Patches {
    patches: Vec<(f64, Terms)>,
}

impl Patches {
    fn new(spec: &crate::model::ModelFile, s: &crate::model::Structure) -> Option<Patches> {
        let a = spec.acoustics.as_ref().filter(|a| !a.patches.is_empty())?;
        let rho_c = a.density * a.sound_speed;
        let patches = a
            .patches
            .iter()
            .map(|p| {
                let terms = spec
                    .expand_terms(&p.normal)
                    .iter()
                    .filter_map(|(c, f)| s.index_of(c).map(|i| (i, *f)))
                    .collect();
                (rho_c * p.area, terms)
            })
            .collect();
        Some(Patches { patches })
    }

    /// Per patch the normal displacement, velocity and acceleration of the state `y` with
    /// accelerations `a` (`out` holds one entry per patch). Allocates nothing.
    pub fn kinematics(&self, y: &[f64], a: &[f64], out: &mut [[f64; 3]]) {
        let n = a.len();
        for ((_, terms), o) in self.patches.iter().zip(out) {
            *o = [0.0; 3];
            for &(i, f) in terms {
                o[0] += f * y[i];
                o[1] += f * y[n + i];
                o[2] += f * a[i];
            }
        }
    }

    /// The number of patches (a model has patches or no `Patches`).
    pub fn count(&self) -> usize {
        self.patches.len()
    }

    /// Instantaneous `rho c sum A v_n^2` for the velocities `v`. Allocates nothing.
    pub fn power(&self, v: &[f64]) -> f64 {
        self.patches
            .iter()
            .map(|(w, terms)| {
                let vn: f64 = terms.iter().map(|&(i, f)| f * v[i]).sum();
                w * vn * vn
            })
            .sum()
    }
}

impl System {
    pub fn new(model: &Model, rtol: f64, atol: f64) -> System {
        let spec = model.spec();
        let s = crate::model::Structure::assemble(model.spec());
        let n = s.dof();
        let speed_driven = spec.operating.drive == Drive::Speed;
        let theta = speed_driven.then_some(2 * n);
        let acc = 2 * n + usize::from(speed_driven);
        let layout = Layout {
            n,
            theta,
            acc,
            len: acc + N_WORK,
            n_err: acc,
        };
        let carrier =
            |m: &crate::model::format::Mesh| m.carrier.as_deref().and_then(|c| s.index_of(c));
        let meshes: Vec<MeshModel> = spec
            .meshes
            .iter()
            .zip(&s.meshes)
            .map(|(m, row)| MeshModel {
                name: m.name.clone(),
                g: (0..n)
                    .filter(|&i| row.g[i] != 0.0)
                    .map(|i| (i, row.g[i]))
                    .collect(),
                k_mean: row.k_mean,
                c_m: row.c_mesh,
                backlash: m.backlash,
                z_p: f64::from(m.pinion.teeth),
                z_g: f64::from(m.gear.teeth),
                gear_coordinate: (s.kinds[row.gear] == CoordinateKind::Rotational)
                    .then(|| vec![(row.gear, 1.0)]),
                phase: if speed_driven {
                    PhaseSource::Speed {
                        ratio: pinion_ratio(&s, row) - carrier(m).map_or(0.0, |c| s.ratio[c]),
                    }
                } else {
                    PhaseSource::Coordinate {
                        pinion: vec![(row.pinion, 1.0)],
                        carrier: carrier(m).map(|c| (c, 1.0)).into_iter().collect(),
                    }
                },
                phase_offset: m.phase_offset,
                exc: Excitation {
                    external_stiffness: m.stiffness_source == StiffnessSource::External,
                    ..Excitation::from_mesh(m)
                },
                force_amp: m.excitation.force_amp,
                force_order: f64::from(m.excitation.order),
                force_phase: m.excitation.phase,
            })
            .collect();
        let mut k_s = s.k_s.clone();
        let bearings: Vec<BearingModel> = spec
            .bearings
            .iter()
            .map(|b| {
                let d = s.link_terms(spec, &b.from, &b.to);
                let linear = b.clearance == 0.0 && b.exponent == 1.0;
                if !linear {
                    remove_link(&mut k_s, &d, b.stiffness);
                }
                BearingModel {
                    name: b.name.clone(),
                    d,
                    k: b.stiffness,
                    clearance: b.clearance,
                    exponent: b.exponent,
                    linear,
                }
            })
            .collect();
        let unit = |i: usize| vec![(i, 1.0)];
        let torque = if speed_driven {
            None
        } else {
            s.input.zip(s.output).map(|(i, o)| (unit(i), unit(o)))
        };
        let speed_load = if speed_driven && crate::model::params::has_load_torque(spec) {
            s.output.map(unit)
        } else {
            None
        };
        let mut roots = Vec::new();
        for (j, m) in meshes.iter().enumerate() {
            if m.backlash > 0.0 {
                for (upper, push) in [(true, false), (false, false), (true, true)] {
                    roots.push(RootFn {
                        mode_index: j,
                        upper,
                        push,
                    });
                }
            }
        }
        for (j, b) in bearings.iter().enumerate() {
            if b.clearance > 0.0 {
                let mode_index = meshes.len() + j;
                for upper in [true, false] {
                    roots.push(RootFn {
                        mode_index,
                        upper,
                        push: false,
                    });
                }
            }
        }
        let (atol_v, rtol_v) = tolerances(model, &s, &layout, rtol, atol);
        let row_major = |m: &nalgebra::DMatrix<f64>| {
            let mut v = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    v[i * n + j] = m[(i, j)];
                }
            }
            v
        };
        let m_diag: Vec<f64> = (0..n).map(|i| s.m[(i, i)]).collect();
        let diagonal = (0..n).all(|i| (0..n).all(|j| i == j || s.m[(i, j)] == 0.0));
        let m_full = (!diagonal).then(|| row_major(&s.m));
        // Validated models have a positive-definite mass matrix; the diagonal is the fallback.
        let minv_full = m_full
            .as_ref()
            .and_then(|_| s.m.clone().cholesky())
            .map(|ch| row_major(&ch.inverse()));
        let m_ratio = (&s.m * nalgebra::DVector::from_vec(s.ratio.clone()))
            .iter()
            .copied()
            .collect();
        let op = &spec.operating;
        let nm = meshes.len();
        System {
            layout,
            names: s.names.clone(),
            minv: m_diag.iter().map(|m| 1.0 / m).collect(),
            m_diag,
            minv_full,
            m_full,
            m_ratio,
            k_s: row_major(&k_s),
            // The transient is causal: a loss factor acts through its Rayleigh equivalent.
            c_s: row_major(&(&s.c_s + &s.c_loss)),
            inputs: Inputs {
                speed: Signal::constant(op.speed_rpm, 0.0),
                mesh_load: Signal::constant(op.mesh_load, 0.0),
                drive_torque: Signal::constant(op.drive_torque, 0.0),
                load_torque: Signal::constant(op.load_torque, 0.0),
            },
            mode: vec![0; nm + bearings.len()],
            clipped: vec![false; nm],
            sliding: vec![false; nm],
            meshes,
            bearings,
            torque,
            speed_load,
            ratio: s.ratio.clone(),
            shafts: shafts(&s, spec),
            groups: load_groups(spec),
            patches: Patches::new(spec, &s),
            points: spec
                .points
                .iter()
                .map(|p| {
                    p.terms
                        .iter()
                        .filter_map(|t| s.index_of(&t.coordinate).map(|i| (i, t.factor)))
                        .collect()
                })
                .collect(),
            roots,
            atol: atol_v,
            rtol: rtol_v,
            basis: None,
        }
    }

    /// The same equations in the coordinates of `basis` (`q = Psi eta`): every physical
    /// quantity through its terms over the basis, the linear structure as `Psi^T K_s Psi` and
    /// `Psi^T C_s Psi` with unit mass; the meshes and nonlinear bearings keep their laws.
    pub fn in_basis(mut self, basis: Arc<Basis>) -> System {
        let b = &*basis;
        let r = b.len();
        let proj = |t: &mut Terms| *t = b.project_terms(t);
        for m in &mut self.meshes {
            proj(&mut m.g);
            if let PhaseSource::Coordinate { pinion, carrier } = &mut m.phase {
                proj(pinion);
                proj(carrier);
            }
            if let Some(g) = &mut m.gear_coordinate {
                proj(g);
            }
        }
        for bearing in &mut self.bearings {
            proj(&mut bearing.d);
        }
        if let Some((input, output)) = &mut self.torque {
            proj(input);
            proj(output);
        }
        if let Some(output) = &mut self.speed_load {
            proj(output);
        }
        for shaft in &mut self.shafts {
            proj(&mut shaft.terms);
        }
        for point in &mut self.points {
            proj(point);
        }
        if let Some(p) = &mut self.patches {
            for (_, t) in &mut p.patches {
                proj(t);
            }
        }
        self.m_ratio = b.project_force(&self.m_ratio);
        self.ratio = b.project_state(&self.ratio);
        self.k_s = b.reduce(&self.k_s);
        self.c_s = b.reduce(&self.c_s);
        self.m_diag = vec![1.0; r];
        self.minv = vec![1.0; r];
        self.m_full = None;
        self.minv_full = None;
        self.names = (1..=r).map(|k| format!("basis_{k}")).collect();
        let old = self.layout;
        let theta = old.theta.map(|_| 2 * r);
        let acc = 2 * r + usize::from(theta.is_some());
        self.layout = Layout {
            n: r,
            theta,
            acc,
            len: acc + N_WORK,
            n_err: acc,
        };
        let (atol, rtol) = reduced_tolerances(b, &self.atol, &self.rtol, old, self.layout);
        self.atol = atol;
        self.rtol = rtol;
        self.basis = Some(basis);
        self
    }

    /// Physical coordinates (of the model), whatever the coordinates of the equations.
    pub fn dof(&self) -> usize {
        self.basis.as_ref().map_or(self.layout.n, |b| b.dof())
    }

    /// Physical coordinate `i` of the generalized values `x` (`n()` values: positions,
    /// velocities or accelerations).
    #[inline]
    pub fn coordinate(&self, i: usize, x: &[f64]) -> f64 {
        match &self.basis {
            Some(b) => b.physical(i, x),
            None => x[i],
        }
    }

    pub fn inputs_finite(&self) -> bool {
        let i = &self.inputs;
        [i.speed, i.mesh_load, i.drive_torque, i.load_torque]
            .iter()
            .chain(
                self.meshes
                    .iter()
                    .flat_map(|m| [&m.exc.te_ext, &m.exc.km_ext]),
            )
            .all(|s| s.is_finite())
    }

    pub fn n(&self) -> usize {
        self.layout.n
    }

    /// Pinion speed input, rad/s.
    #[inline]
    pub fn omega(&self, t: f64) -> f64 {
        self.inputs.speed.value(t) * (PI / 30.0)
    }

    #[inline]
    fn delta(&self, j: usize, y: &[f64]) -> (f64, f64) {
        let n = self.layout.n;
        let mut d = 0.0;
        let mut dd = 0.0;
        for &(i, gi) in &self.meshes[j].g {
            d += gi * y[i];
            dd += gi * y[n + i];
        }
        (d, dd)
    }

    /// Mesh phase and its rate, rad and rad/s.
    #[inline(always)]
    pub fn phase(&self, j: usize, t: f64, y: &[f64]) -> (f64, f64) {
        let m = &self.meshes[j];
        match &m.phase {
            PhaseSource::Speed { ratio } => {
                let th = self.layout.theta.map_or(0.0, |i| y[i]);
                let z = m.z_p * ratio;
                (z * th + m.phase_offset, z * self.omega(t))
            }
            PhaseSource::Coordinate { pinion, carrier } => {
                let (q, v) = (y, &y[self.layout.n..]);
                let a = dot(pinion, q) - dot(carrier, q);
                let w = dot(pinion, v) - dot(carrier, v);
                (m.z_p * a + m.phase_offset, m.z_p * w)
            }
        }
    }

    /// Relative mesh displacement `x = delta - e` (cheap: for root functions).
    #[inline]
    fn mesh_x(&self, j: usize, t: f64, y: &[f64]) -> f64 {
        let (d, _) = self.delta(j, y);
        d - self.mesh_e(j, t, y).1.e
    }

    /// Pinion and gear angles and rates for tooth-indexed data: the coordinates' own angles in
    /// torque-driven models, rigid kinematics from theta_p otherwise.
    #[inline]
    fn shaft_angles(&self, j: usize, t: f64, y: &[f64]) -> [f64; 4] {
        let m = &self.meshes[j];
        let n = self.layout.n;
        match (&m.phase, &m.gear_coordinate) {
            (PhaseSource::Coordinate { pinion: p, .. }, Some(g)) => {
                let v = &y[n..];
                [dot(p, y), dot(p, v), dot(g, y), dot(g, v)]
            }
            _ => {
                let (phi, phid) = self.phase(j, t, y);
                let (tp, wp) = ((phi - m.phase_offset) / m.z_p, phid / m.z_p);
                [tp, wp, tp * m.z_p / m.z_g, wp * m.z_p / m.z_g]
            }
        }
    }

    /// Phase and excitation (`e`, `de/dt`, `k_m`, `dk_m/dt`) of mesh `j`: its
    /// [`Excitation`] at the mesh phase, the shaft angles and the streamed inputs.
    #[inline(always)]
    fn mesh_e(&self, j: usize, t: f64, y: &[f64]) -> (f64, crate::excitation::MeshSample) {
        let m = &self.meshes[j];
        let (phi, phi_dot) = self.phase(j, t, y);
        let load = if j == 0 {
            self.inputs.mesh_load.value(t)
        } else {
            0.0
        };
        let angles = if m.exc.tooth.is_empty() {
            [0.0; 4]
        } else {
            self.shaft_angles(j, t, y)
        };
        let arg = MeshArg {
            t,
            phi,
            phi_dot,
            theta_p: angles[0],
            theta_p_dot: angles[1],
            theta_g: angles[2],
            theta_g_dot: angles[3],
            load,
        };
        (phi, m.exc.sample(&arg))
    }

    /// Mesh state in contact mode `mode`, with the no-pull clip active or not.
    #[inline]
    pub fn mesh_state_in(&self, j: usize, t: f64, y: &[f64], mode: i8, clipped: bool) -> MeshState {
        let m = &self.meshes[j];
        let (delta, delta_d) = self.delta(j, y);
        let (
            phi,
            crate::excitation::MeshSample {
                e,
                e_dot: e_rate,
                k,
                k_dot: kd,
            },
        ) = self.mesh_e(j, t, y);
        let x = delta - e;
        let xd = delta_d - e_rate;
        let b = m.backlash;
        let (g, gd, contact) = if b == 0.0 {
            (x, 1.0, if x >= 0.0 { 1 } else { -1 })
        } else {
            match mode {
                1 => (x, 1.0, 1),
                -1 => (x + b, 1.0, -1),
                _ => (0.0, 0.0, 0),
            }
        };
        let raw = k * g + m.c_m * gd * xd;
        // Contact cannot pull. The clip is a discrete state switched at the roots of `raw`, so
        // the force law stays smooth between events (no kink for the error control).
        let fm = if b > 0.0 && contact != 0 && self.sliding[j] {
            if contact == 1 {
                raw.max(0.0)
            } else {
                raw.min(0.0)
            }
        } else if b > 0.0 && contact != 0 && clipped {
            0.0
        } else {
            raw
        };
        let mut fext = if j == 0 {
            self.inputs.mesh_load.value(t)
        } else {
            0.0
        };
        if m.force_amp != 0.0 {
            fext += m.force_amp * (m.force_order * phi + m.force_phase).cos();
        }
        MeshState {
            delta,
            delta_d,
            phi,
            x,
            xd,
            g,
            k,
            kd,
            e_rate,
            fm,
            raw,
            fdamp: fm - k * g,
            fext,
            contact,
        }
    }

    #[inline]
    pub fn mesh_state(&self, j: usize, t: f64, y: &[f64]) -> MeshState {
        self.mesh_state_in(j, t, y, self.mode[j], self.clipped[j])
    }

    /// Relative bearing displacement `d = q_from - q_to` and its rate.
    #[inline]
    fn bearing_d(&self, j: usize, y: &[f64]) -> (f64, f64) {
        let d = &self.bearings[j].d;
        (dot(d, y), dot(d, &y[self.layout.n..]))
    }

    /// Bearing force on `from` (towards `to` positive compression), in the current mode, and its
    /// potential energy.
    #[inline]
    pub fn bearing_force(&self, j: usize, y: &[f64]) -> (f64, f64) {
        let b = &self.bearings[j];
        let (d, _) = self.bearing_d(j, y);
        let side = if b.clearance > 0.0 {
            f64::from(self.mode[self.meshes.len() + j])
        } else if d >= 0.0 {
            1.0
        } else {
            -1.0
        };
        if side == 0.0 {
            return (0.0, 0.0);
        }
        // Continued past the boundary as zero until the event is located.
        let pen = (side * d - b.clearance).max(0.0);
        let p = if b.exponent == 1.0 {
            pen
        } else {
            pen.powf(b.exponent)
        };
        (side * b.k * p, b.k * p * pen / (b.exponent + 1.0))
    }

    /// `dy = f(t, y)` in the current contact mode. Allocates nothing.
    pub fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.layout.n;
        let (q, v) = (&y[..n], &y[n..2 * n]);
        dy[..n].copy_from_slice(v);
        let f = &mut dy[n..2 * n];
        f.fill(0.0);
        let (mut p_ext, mut p_param, mut p_te, mut p_mesh) = (0.0, 0.0, 0.0, 0.0);
        if let Some((pin, gear)) = &self.torque {
            let td = self.inputs.drive_torque.value(t);
            let tl = self.inputs.load_torque.value(t);
            add(f, pin, td);
            add(f, gear, -tl);
            p_ext += td * dot(pin, v) - tl * dot(gear, v);
        }
        if let Some(out) = &self.speed_load {
            // Measured from the rigid rotation the held input imposes: the load torque, and
            // the inertia of that rotation when the speed changes (d'Alembert).
            let tl = self.inputs.load_torque.value(t);
            add(f, out, -tl);
            p_ext -= tl * dot(out, v);
            let alpha = self.inputs.speed.rate(t) * (PI / 30.0);
            if alpha != 0.0 {
                for (i, mr) in self.m_ratio.iter().enumerate() {
                    if *mr != 0.0 {
                        let fi = -mr * alpha;
                        f[i] += fi;
                        p_ext += fi * v[i];
                    }
                }
            }
        }
        for j in 0..self.meshes.len() {
            let s = self.mesh_state(j, t, y);
            let net = s.fext - s.fm;
            for &(i, gi) in &self.meshes[j].g {
                f[i] += gi * net;
            }
            p_ext += s.fext * s.delta_d;
            p_param += 0.5 * s.kd * s.g * s.g;
            p_te -= s.k * s.g * s.e_rate;
            p_mesh += s.fdamp * s.delta_d;
        }
        for j in 0..self.bearings.len() {
            if self.bearings[j].linear {
                continue;
            }
            let (fb, _) = self.bearing_force(j, y);
            add(f, &self.bearings[j].d, -fb);
        }
        let mut p_struct = 0.0;
        let diagonal = self.minv_full.is_none();
        for (i, fi) in f.iter_mut().enumerate() {
            let (kr, cr) = (&self.k_s[i * n..(i + 1) * n], &self.c_s[i * n..(i + 1) * n]);
            let mut kq = 0.0;
            let mut cv = 0.0;
            for ((&k, &c), (&qj, &vj)) in kr.iter().zip(cr).zip(q.iter().zip(v)) {
                kq += k * qj;
                cv += c * vj;
            }
            p_struct += v[i] * cv;
            let net = *fi - kq - cv;
            *fi = if diagonal { self.minv[i] * net } else { net };
        }
        if let Some(minv) = &self.minv_full {
            // Coupled mass: the forces go to dy[..n] (free until v is copied back), then
            // dy[n..2n] = M^-1 f. No allocation.
            let (head, tail) = dy.split_at_mut(n);
            head.copy_from_slice(&tail[..n]);
            for (i, a) in tail[..n].iter_mut().enumerate() {
                let row = &minv[i * n..(i + 1) * n];
                *a = row.iter().zip(head.iter()).map(|(m, f)| m * f).sum();
            }
            head.copy_from_slice(v);
        }
        if let Some(it) = self.layout.theta {
            dy[it] = self.omega(t);
        }
        let w = &mut dy[self.layout.acc..];
        w[W_EXT] = p_ext;
        w[W_PARAM] = p_param;
        w[W_TE] = p_te;
        w[D_STRUCT] = p_struct;
        w[D_MESH] = p_mesh;
    }

    /// The power terms of `rhs` (`dy[acc..]`) for a linear model (see [`Self::linear_form`]),
    /// with each mesh's excitation given: `exc[j]` is mesh `j` at zero deflection.
    pub fn linear_powers(&self, y: &[f64], exc: &[MeshRest]) -> [f64; N_WORK] {
        let n = self.layout.n;
        let v = &y[n..2 * n];
        let mut p = [0.0; N_WORK];
        for (j, s0) in exc.iter().enumerate() {
            let (delta, delta_d) = self.delta(j, y);
            let g = delta + s0.x;
            let fdamp = self.meshes[j].c_m * (delta_d + s0.xd);
            p[W_EXT] += s0.fext * delta_d;
            p[W_TE] += s0.k * g * s0.xd;
            p[D_MESH] += fdamp * delta_d;
        }
        for (i, vi) in v.iter().enumerate() {
            let cr = &self.c_s[i * n..(i + 1) * n];
            p[D_STRUCT] += vi * cr.iter().zip(v).map(|(c, w)| c * w).sum::<f64>();
        }
        p
    }

    /// Value of a root function; positive means "inside the contact region" of its boundary.
    #[inline]
    pub fn root_value(&self, r: RootFn, t: f64, y: &[f64]) -> f64 {
        let nm = self.meshes.len();
        if r.push {
            let j = r.mode_index;
            let mode = self.mode[j];
            if mode == 0 || self.sliding[j] {
                return 1.0;
            }
            let raw = self.mesh_state_in(j, t, y, mode, false).raw;
            return f64::from(mode) * raw;
        }
        if r.mode_index < nm {
            let x = self.mesh_x(r.mode_index, t, y);
            let b = self.meshes[r.mode_index].backlash;
            if r.upper {
                x
            } else {
                -(x + b)
            }
        } else {
            let j = r.mode_index - nm;
            let (d, _) = self.bearing_d(j, y);
            let c = self.bearings[j].clearance;
            if r.upper {
                d - c
            } else {
                -d - c
            }
        }
    }

    /// The contact mode the state lies in for element `mode_index`, decided by the same
    /// expressions as the root functions (so a located root always switches the mode).
    pub fn classify(&self, mode_index: usize, t: f64, y: &[f64]) -> i8 {
        let nm = self.meshes.len();
        let (upper, lower) = if mode_index < nm {
            let x = self.mesh_x(mode_index, t, y);
            (x, -(x + self.meshes[mode_index].backlash))
        } else {
            let j = mode_index - nm;
            let d = self.bearing_d(j, y).0;
            let c = self.bearings[j].clearance;
            (d - c, -d - c)
        };
        if upper > 0.0 {
            1
        } else if lower > 0.0 {
            -1
        } else {
            0
        }
    }

    /// Whether element `mode_index` has contact boundaries (backlash or clearance) at all.
    pub fn has_boundaries(&self, mode_index: usize) -> bool {
        self.roots.iter().any(|r| r.mode_index == mode_index)
    }

    /// Whether mesh `j` in its current contact mode has its force clipped (the unclipped law
    /// would pull).
    pub fn classify_clip(&self, j: usize, t: f64, y: &[f64]) -> bool {
        let r = RootFn {
            mode_index: j,
            upper: true,
            push: true,
        };
        self.meshes[j].backlash > 0.0 && self.root_value(r, t, y) <= 0.0
    }

    pub fn classify_all(&mut self, t: f64, y: &[f64]) {
        for i in 0..self.mode.len() {
            self.mode[i] = self.classify(i, t, y);
        }
        for j in 0..self.meshes.len() {
            self.clipped[j] = self.classify_clip(j, t, y);
        }
    }

    /// `E = 1/2 q'^T M q' + 1/2 q^T K_s q + 1/2 k_m g^2 + bearing contact energy`.
    pub fn energy(&self, t: f64, y: &[f64]) -> f64 {
        let n = self.layout.n;
        let (q, v) = (&y[..n], &y[n..2 * n]);
        let mut e = 0.0;
        for i in 0..n {
            let kq: f64 = (0..n).map(|j| self.k_s[i * n + j] * q[j]).sum();
            let mv = match &self.m_full {
                Some(m) => (0..n).map(|j| m[i * n + j] * v[j]).sum(),
                None => self.m_diag[i] * v[i],
            };
            e += 0.5 * (v[i] * mv + q[i] * kq);
        }
        for j in 0..self.meshes.len() {
            let s = self.mesh_state(j, t, y);
            e += 0.5 * s.k * s.g * s.g;
        }
        for j in 0..self.bearings.len() {
            if !self.bearings[j].linear {
                e += self.bearing_force(j, y).1;
            }
        }
        e
    }

    /// Force of bearing `j` (linear ones from their spring), N.
    pub fn bearing_output(&self, j: usize, y: &[f64]) -> f64 {
        let b = &self.bearings[j];
        if b.linear {
            b.k * self.bearing_d(j, y).0
        } else {
            self.bearing_force(j, y).0
        }
    }

    /// `A` (`2n x 2n`) and `B` (`2n x meshes`) of `x' = A x + B w` when the model is linear
    /// and time-invariant: speed-driven, no backlash, constant mesh stiffness, linear bearings.
    /// Otherwise the reason it is not.
    pub fn linear_form(&self) -> Result<(DMatrix<f64>, DMatrix<f64>), String> {
        if self.torque.is_some() {
            return Err("the model is torque-driven (the mesh phase is a state)".into());
        }
        if self.speed_load.is_some() {
            return Err(
                "the speed drive holds a rotational input (load torque and run-up inertia act on the train)"
                    .into(),
            );
        }
        for m in &self.meshes {
            if m.backlash != 0.0 {
                return Err(format!("mesh '{}' has backlash", m.name));
            }
            if !m.exc.constant_stiffness() {
                return Err(format!("mesh '{}' has a time-varying stiffness", m.name));
            }
        }
        if let Some(b) = self.bearings.iter().find(|b| !b.linear) {
            return Err(format!(
                "bearing '{}' has a clearance or a Hertzian law",
                b.name
            ));
        }
        let n = self.layout.n;
        let nm = self.meshes.len();
        let mut k = DMatrix::from_row_slice(n, n, &self.k_s);
        let mut c = DMatrix::from_row_slice(n, n, &self.c_s);
        let mut g = DMatrix::zeros(n, nm);
        for (jm, m) in self.meshes.iter().enumerate() {
            for &(i, gi) in &m.g {
                g[(i, jm)] = gi;
                for &(j, gj) in &m.g {
                    k[(i, j)] += m.k_mean * gi * gj;
                    c[(i, j)] += m.c_m * gi * gj;
                }
            }
        }
        let minv = match &self.minv_full {
            Some(full) => DMatrix::from_row_slice(n, n, full),
            None => DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&self.minv)),
        };
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        let mut b = DMatrix::zeros(2 * n, nm);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * k));
        a.view_mut((n, n), (n, n)).copy_from(&(-&minv * c));
        b.view_mut((n, 0), (n, nm)).copy_from(&(&minv * g));
        Ok((a, b))
    }

    /// Mesh `j` at zero deflection at time `t` (`y0` is a zero state except for theta_p).
    #[inline]
    pub fn mesh_at_rest(&self, j: usize, t: f64, y0: &[f64]) -> MeshRest {
        let s = self.mesh_state_in(j, t, y0, 1, false);
        MeshRest {
            x: s.x,
            xd: s.xd,
            fext: s.fext,
            k: s.k,
            w: s.fext - s.raw,
        }
    }

    /// Static operating point at time `t`: the elastic equilibrium under the mesh load, the
    /// drive and load torques and every mesh's TE at the start (meshes at their mean stiffness,
    /// nonlinear bearings at their force law, so clearances close under load). A freely turning
    /// torque-driven train accelerates rigidly when the torques do not balance: the inertia of
    /// that acceleration is part of the balance and the rigid rotation is not deformation
    /// (`r^T M q = 0`). Zero when the equilibrium does not exist (singular).
    pub fn static_state(&self, t: f64, y: &mut [f64]) {
        let n = self.layout.n;
        y.fill(0.0);
        if self.meshes.is_empty() {
            return;
        }
        let mut back = vec![false; self.meshes.len()];
        let mut q = match self.static_solve(t, y, &back) {
            Some(q) => q,
            None => return,
        };
        // A mesh that the load presses on its back flank: take that flank's TE offset.
        let mut y_try = y.to_vec();
        y_try[..n].copy_from_slice(q.as_slice());
        let mut redo = false;
        for (j, m) in self.meshes.iter().enumerate() {
            let s = self.mesh_state_in(j, t, &y_try, 1, false);
            if m.backlash > 0.0 && s.k * s.g < 0.0 {
                back[j] = true;
                redo = true;
            }
        }
        if redo {
            if let Some(q2) = self.static_solve(t, y, &back) {
                q = q2;
            }
        }
        if q.iter().all(|v| v.is_finite()) {
            y[..n].copy_from_slice(q.as_slice());
        }
    }

    /// The static balance with the start's excitation; `back[j]`: mesh `j` on its back flank.
    fn static_solve(&self, t: f64, y0: &[f64], back: &[bool]) -> Option<nalgebra::DVector<f64>> {
        let p = self.static_problem(t, y0, back);
        crate::model::statics::equilibrium(&p.k, &p.rhs, p.rigid.as_ref(), &p.contacts)
    }

    /// Relative force residual of the static balance at `y` (on the flanks `y` is in).
    pub fn static_residual(&self, t: f64, y: &[f64]) -> f64 {
        let back: Vec<bool> = (0..self.meshes.len())
            .map(|j| self.meshes[j].backlash > 0.0 && self.classify(j, t, y) == -1)
            .collect();
        // The excitation at the undeformed start, as the solve took it.
        let mut y0 = y.to_vec();
        y0[..2 * self.layout.n].fill(0.0);
        let p = self.static_problem(t, &y0, &back);
        let q = nalgebra::DVector::from_column_slice(&y[..self.layout.n]);
        crate::model::statics::residual(&p.k, &p.rhs, p.rigid.as_ref(), &p.contacts, &q)
    }

    fn static_problem(&self, t: f64, y0: &[f64], back: &[bool]) -> StaticProblem {
        let n = self.layout.n;
        let mut k = nalgebra::DMatrix::from_row_slice(n, n, &self.k_s);
        let mut rhs = nalgebra::DVector::zeros(n);
        let f0 = self.inputs.mesh_load.value(t);
        for (j, m) in self.meshes.iter().enumerate() {
            // The TE at the start: periodic part at the start phase, tooth-indexed errors at
            // the start angles, streamed input.
            let e0 = self.mesh_e(j, t, y0).1.e;
            let offset = e0 - if back[j] { m.backlash } else { 0.0 };
            let load = if j == 0 { f0 } else { 0.0 };
            for &(a, ga) in &m.g {
                rhs[a] += ga * (load + m.k_mean * offset);
                for &(b, gb) in &m.g {
                    k[(a, b)] += m.k_mean * ga * gb;
                }
            }
        }
        if let Some((input, output)) = &self.torque {
            add(rhs.as_mut_slice(), input, self.inputs.drive_torque.value(t));
            add(
                rhs.as_mut_slice(),
                output,
                -self.inputs.load_torque.value(t),
            );
        }
        if let Some(output) = &self.speed_load {
            add(
                rhs.as_mut_slice(),
                output,
                -self.inputs.load_torque.value(t),
            );
        }
        let rigid = self
            .torque
            .as_ref()
            .map(|_| nalgebra::DVector::from_vec(self.m_ratio.clone()));
        let contacts: Vec<Contact> = self
            .bearings
            .iter()
            .filter(|b| !b.linear)
            .map(|b| Contact {
                w: b.d.clone(),
                k: b.k,
                clearance: b.clearance,
                exponent: b.exponent,
            })
            .collect();
        StaticProblem {
            k,
            rhs,
            rigid,
            contacts,
        }
    }
}

/// The static balance `K q + f_c(q) (+ M r a) = rhs` of a system at one instant.
struct StaticProblem {
    k: nalgebra::DMatrix<f64>,
    rhs: nalgebra::DVector<f64>,
    rigid: Option<nalgebra::DVector<f64>>,
    contacts: Vec<Contact>,
}

/// A rotational coordinate with `<name>_speed` and `<name>_angle` outputs: absolute speed
/// and angle, `ratio * (input rotation) + coordinate` (the coordinate alone under torque drive,
/// where angles are absolute; the ratio alone for the held input).
#[derive(Debug, Clone, PartialEq)]
pub struct Shaft {
    pub name: String,
    /// The coordinate (empty for the held input).
    pub terms: Terms,
    pub ratio: f64,
}

/// The shafts of a structure: every rotational coordinate that turns with the input (the held
/// input first), every rotational coordinate under torque drive.
pub fn shafts(s: &crate::model::Structure, spec: &crate::model::format::ModelFile) -> Vec<Shaft> {
    let drive = spec.operating.drive;
    let wanted = |name: &str| {
        spec.coordinates
            .iter()
            .find(|c| c.name == name)
            .is_none_or(|c| c.speed_output != Some(false))
    };
    let mut out: Vec<Shaft> = s
        .held
        .iter()
        .map(|name| Shaft {
            name: name.clone(),
            terms: Vec::new(),
            ratio: 1.0,
        })
        .collect();
    let torque = drive == Drive::Torque;
    for (i, (name, kind)) in s.names.iter().zip(&s.kinds).enumerate() {
        if *kind == CoordinateKind::Rotational && (torque || s.ratio[i] != 0.0) && wanted(name) {
            out.push(Shaft {
                name: name.clone(),
                terms: vec![(i, 1.0)],
                ratio: if torque { 0.0 } else { s.ratio[i] },
            });
        }
    }
    out
}

/// The meshes' load-sharing groups in order of first appearance.
pub fn load_groups(spec: &crate::model::format::ModelFile) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (j, m) in spec.meshes.iter().enumerate() {
        if let Some(g) = &m.group {
            match out.iter_mut().find(|(name, _)| name == g) {
                Some((_, members)) => members.push(j),
                None => out.push((g.clone(), vec![j])),
            }
        }
    }
    out
}

/// Speed ratio of a mesh's pinion: 1 for the held input and for line-of-action models.
fn pinion_ratio(s: &crate::model::Structure, row: &crate::model::structure::MeshRow) -> f64 {
    if row.pinion_held || s.kinds[row.pinion] == CoordinateKind::Translational {
        1.0
    } else {
        s.ratio[row.pinion]
    }
}

/// The solvers see the system in its current contact mode: its roots are the contact
/// boundaries and the no-pull switch of each mesh.
impl crate::ode::OdeSystem for System {
    fn dim(&self) -> usize {
        self.layout.len
    }

    fn n_err(&self) -> usize {
        self.layout.n_err
    }

    fn atol(&self) -> &[f64] {
        &self.atol
    }

    fn rtol(&self) -> &[f64] {
        &self.rtol
    }

    #[inline]
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        System::rhs(self, t, y, dy);
    }

    fn n_roots(&self) -> usize {
        self.roots.len()
    }

    #[inline]
    fn root(&self, i: usize, t: f64, y: &[f64]) -> f64 {
        self.root_value(self.roots[i], t, y)
    }
}

/// `f += scale * terms`.
#[inline]
fn add(f: &mut [f64], terms: &[(usize, f64)], scale: f64) {
    for &(i, c) in terms {
        f[i] += c * scale;
    }
}

/// `k -= v d d^T`: a link's stiffness out of the linear structure.
fn remove_link(k: &mut nalgebra::DMatrix<f64>, d: &[(usize, f64)], v: f64) {
    for &(i, di) in d {
        for &(j, dj) in d {
            k[(i, j)] -= v * di * dj;
        }
    }
}

/// Error weights of the coordinates of `basis` from the physical ones: each basis vector's
/// absolute weight is the smallest that keeps every measured coordinate it moves within that
/// coordinate's weight; one relative tolerance for all.
fn reduced_tolerances(
    b: &Basis,
    atol: &[f64],
    rtol: &[f64],
    old: Layout,
    new: Layout,
) -> (Vec<f64>, Vec<f64>) {
    let (n, r) = (old.n, new.n);
    let rel = rtol[..2 * n].iter().copied().fold(0.0, f64::max);
    let mut a = vec![atol.iter().copied().fold(f64::INFINITY, f64::min); new.len];
    let mut rt = vec![rel; new.len];
    for j in 0..r {
        for (row_off, old_off) in [(0, 0), (r, n)] {
            let w = (0..n)
                .filter(|&i| b.measured[i])
                .map(|i| (atol[old_off + i], b.row(i)[j].abs()))
                .filter(|(_, p)| *p > 0.0)
                .map(|(a, p)| a / p)
                .fold(f64::INFINITY, f64::min);
            if w.is_finite() {
                a[row_off + j] = w;
            }
        }
    }
    if let (Some(i_old), Some(i_new)) = (old.theta, new.theta) {
        a[i_new] = atol[i_old];
        rt[i_new] = rtol[i_old];
    }
    (a, rt)
}

/// Error weights. Rotations count as line-of-action displacements through their base radius;
/// in torque-driven models the angles of gears grow without bound, so their position error is
/// controlled absolutely only.
fn tolerances(
    model: &Model,
    s: &crate::model::Structure,
    layout: &Layout,
    rtol: f64,
    atol: f64,
) -> (Vec<f64>, Vec<f64>) {
    let spec = model.spec();
    let n = layout.n;
    let mut a = vec![atol; layout.len];
    let mut r = vec![rtol; layout.len];
    let torque = spec.operating.drive == Drive::Torque;
    for (i, (name, kind)) in s.names.iter().zip(&s.kinds).enumerate() {
        if *kind != CoordinateKind::Rotational {
            continue;
        }
        let radius = spec
            .meshes
            .iter()
            .flat_map(|m| [&m.pinion, &m.gear])
            .find(|side| &side.coordinate == name)
            .and_then(|s| s.base_radius);
        let radius = radius.unwrap_or(1.0);
        a[i] = atol / radius;
        a[n + i] = atol / radius;
        if torque && radius != 1.0 {
            r[i] = 0.0;
        }
    }
    if let Some(it) = layout.theta {
        a[it] = 1e-9;
        r[it] = 0.0;
    }
    (a, r)
}
