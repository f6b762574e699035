//! Mesh excitation (docs/model.md section 2): transmission error `e` and mesh stiffness `k_m` as the
//! transient solver needs them, from the model file's Fourier series, from an LTCA or
//! measurement descriptor (tables over one mesh cycle, optionally a load-dependent map, plus
//! tooth-indexed errors and runout), or streamed by an FMI master. Physics only: no FFI.
//!
//! The solver sees one interface, [`Excitation::sample`], evaluated without allocation:
//!
//! - `e = e_source(phi, load) + e_tooth(theta_p, theta_g) + te_ext(t)`,
//! - `k_m = k_source(phi, load)`, or `km_ext(t)` when the stiffness is streamed (the source is
//!   [`MeshExcitation::Streamed`], then `e_source = 0`, or the model file's `stiffness_source`
//!   is `external`),
//!
//! with time derivatives from the chain rule, so the solver's `x' = delta' - e'` and the
//! parametric power `1/2 k_m' g^2` come out directly.

pub mod csv;
pub mod descriptor;
pub mod fourier;
pub mod quasi_static;
pub mod spline;
pub mod spur;
pub mod table;
pub mod tooth;

pub use descriptor::{Descriptor, DescriptorFile, ExcitationError};
pub use fourier::{FourierMesh, FourierSeries};
pub use spline::PeriodicSpline;
pub use table::{MeshLevel, MeshTable};
pub use tooth::ToothIndexed;

use crate::model::format::Mesh;
use crate::signal::Signal;

/// The mesh-periodic source of `e(phi)` and `k_m(phi)`.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshExcitation {
    /// Model-file Fourier series (seed eqs. 2, 3).
    Fourier(FourierMesh),
    /// Descriptor tables (periodic splines), linear in the mesh load between levels.
    Table(MeshTable),
    /// `e` and `k_m` come from the streamed inputs `te_ext` and `km_ext` (tooth-indexed data,
    /// when loaded, are still added to `e`).
    Streamed,
}

impl MeshExcitation {
    /// `(e, de/dphi, k_m, dk_m/dphi)` of the mesh-periodic part; `None` when streamed.
    #[inline]
    pub fn eval(&self, phi: f64, load: f64) -> Option<[f64; 4]> {
        match self {
            MeshExcitation::Fourier(f) => Some(f.eval(phi)),
            MeshExcitation::Table(t) => Some(t.eval(phi, load)),
            MeshExcitation::Streamed => None,
        }
    }
}

/// Where and when the excitation is evaluated. Angles in rad, rates in rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshArg {
    pub t: f64,
    /// Mesh phase `phi = z_p * theta_p`.
    pub phi: f64,
    pub phi_dot: f64,
    pub theta_p: f64,
    pub theta_p_dot: f64,
    pub theta_g: f64,
    pub theta_g_dot: f64,
    /// Mesh load along the line of action used for load-dependent maps, N (the static load
    /// `op_mesh_load` is the natural choice; it must not depend on the state being solved).
    pub load: f64,
}

impl MeshArg {
    /// Rigid kinematics from the pinion angle and speed: `phi = z_p theta_p`,
    /// `theta_g = (z_p / z_g) theta_p` (speed-driven models).
    pub fn kinematic(t: f64, theta_p: f64, omega_p: f64, z_p: u32, z_g: u32, load: f64) -> MeshArg {
        let zp = f64::from(z_p);
        let ratio = zp / f64::from(z_g);
        MeshArg {
            t,
            phi: zp * theta_p,
            phi_dot: zp * omega_p,
            theta_p,
            theta_p_dot: omega_p,
            theta_g: ratio * theta_p,
            theta_g_dot: ratio * omega_p,
            load,
        }
    }
}

/// `e` (m), `k_m` (N/m) and their total time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshSample {
    pub e: f64,
    pub e_dot: f64,
    pub k: f64,
    pub k_dot: f64,
}

/// Everything that excites one mesh, the streamed inputs included. `Clone` is a complete
/// snapshot (FMU state).
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    pub source: MeshExcitation,
    pub tooth: ToothIndexed,
    /// Added to `e` whatever the source (`<mesh>_te_ext`, m).
    pub te_ext: Signal,
    /// `k_m` when the stiffness is streamed (`<mesh>_km_ext`, N/m).
    pub km_ext: Signal,
    /// `k_m` from `km_ext` even with a Fourier or table source (the transient sets it for the
    /// model file's `stiffness_source: external`, FMU parameter `<mesh>_km_source = 1`).
    pub external_stiffness: bool,
    /// Mesh damping from a descriptor, N s/m (the model file's value wins when both exist).
    pub mesh_damping: Option<f64>,
}

impl Excitation {
    /// The model file's Fourier excitation of a mesh, streamed inputs at rest.
    pub fn from_mesh(mesh: &Mesh) -> Excitation {
        Excitation::with_source(mesh, MeshExcitation::Fourier(FourierMesh::from_mesh(mesh)))
    }

    fn with_source(mesh: &Mesh, source: MeshExcitation) -> Excitation {
        Excitation {
            source,
            tooth: ToothIndexed::default(),
            te_ext: Signal::default(),
            km_ext: Signal::constant(mesh.k_mean, 0.0),
            external_stiffness: false,
            mesh_damping: None,
        }
    }

    /// A descriptor's tables and tooth-indexed data for a mesh; refused when the tooth counts
    /// differ from the mesh's (the data would then belong to another gear pair).
    pub fn from_descriptor(mesh: &Mesh, d: &Descriptor) -> Result<Excitation, String> {
        if (d.pinion_teeth, d.gear_teeth) != (mesh.pinion.teeth, mesh.gear.teeth) {
            return Err(format!(
                "descriptor is for a {}/{} pair, mesh `{}` has {}/{} teeth",
                d.pinion_teeth, d.gear_teeth, mesh.name, mesh.pinion.teeth, mesh.gear.teeth
            ));
        }
        Ok(Excitation {
            tooth: d.tooth_indexed(),
            mesh_damping: d.mesh_damping,
            ..Excitation::with_source(mesh, MeshExcitation::Table(d.table()))
        })
    }

    /// Whether `k_m` comes from the streamed input `km_ext`.
    #[inline]
    pub fn streamed_stiffness(&self) -> bool {
        self.external_stiffness || matches!(self.source, MeshExcitation::Streamed)
    }

    /// Whether `k_m` is constant in time (a Fourier source without stiffness harmonics;
    /// descriptor tables are taken as varying, a streamed stiffness too).
    pub fn constant_stiffness(&self) -> bool {
        !self.streamed_stiffness()
            && matches!(&self.source, MeshExcitation::Fourier(f) if f.constant_stiffness())
    }

    /// Mean mesh stiffness over the cycle at a mesh load, N/m: what a linearised analysis (or
    /// `c_m = beta * k_mean`) should use with this source.
    pub fn mean_stiffness(&self, load: f64) -> f64 {
        match &self.source {
            MeshExcitation::Fourier(f) => f.k_mean * (1.0 + f.kappa.mean()),
            MeshExcitation::Table(t) => t.mean_stiffness(load),
            MeshExcitation::Streamed => self.km_ext.v,
        }
    }

    /// The solver's excitation at one point; no allocation.
    #[inline]
    pub fn sample(&self, a: &MeshArg) -> MeshSample {
        let (mut e, mut e_dot, mut k, mut k_dot) = match self.source.eval(a.phi, a.load) {
            Some([e, de, k, dk]) => (e, de * a.phi_dot, k, dk * a.phi_dot),
            None => (0.0, 0.0, 0.0, 0.0),
        };
        if self.streamed_stiffness() {
            (k, k_dot) = self.km_ext.at(a.t);
        }
        let (te, dte) = self.te_ext.at(a.t);
        e += te;
        e_dot += dte;
        if !self.tooth.is_empty() {
            let (v, dp, dg) = self.tooth.eval(a.theta_p, a.theta_g);
            e += v;
            e_dot += dp * a.theta_p_dot + dg * a.theta_g_dot;
        }
        MeshSample { e, e_dot, k, k_dot }
    }
}
