//! The JSON model file: what a user writes. Every struct refuses unknown fields, so a typo is an
//! error with its path instead of a silently ignored value. Semantic checks live in `validate`.

use serde::{Deserialize, Serialize};

/// Reserved coordinate name for the fixed frame in `from`/`to` of springs, dampers and bearings.
pub const GROUND: &str = "ground";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Model name; becomes the FMU's modelIdentifier (a C identifier).
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub coordinates: Vec<Coordinate>,
    #[serde(default)]
    pub springs: Vec<Spring>,
    #[serde(default)]
    pub dampers: Vec<Damper>,
    /// Proportional damping `C = alpha*M + beta*K` of the whole structure (mesh included).
    #[serde(default)]
    pub rayleigh: Rayleigh,
    #[serde(default)]
    pub meshes: Vec<Mesh>,
    #[serde(default)]
    pub bearings: Vec<Bearing>,
    /// Linear stiffness and damping blocks over several coordinates (beam elements, bearing
    /// matrices): what a single spring between two coordinates cannot express.
    #[serde(default)]
    pub matrices: Vec<MatrixElement>,
    /// Reduced FE components (a housing) read from Matrix Market or DMIG files: resolved when
    /// the model is loaded into coordinates (the DOFs) and one matrix element with mass.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub superelements: Vec<Superelement>,
    /// Output points recovered from the coordinates (a superelement's output transformation
    /// matrix, or written by hand): transient outputs `<point>_u`, `_v`, `_a`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<OutputPoint>,
    #[serde(default)]
    pub operating: Operating,
    pub acoustics: Option<Acoustics>,
    /// Transient solver controls (defaults: explicit DOP853, rtol 1e-8).
    #[serde(default)]
    pub solver: Solver,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoordinateKind {
    /// Displacement in metres; needs `mass` (kg).
    Translational,
    /// Rotation in radians; needs `inertia` (kg m^2).
    Rotational,
    /// A generalized coordinate (the amplitude of a component mode of a superelement): its mass
    /// is in a matrix element, and springs, bearings, meshes and radiators cannot attach to it.
    Modal,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coordinate {
    pub name: String,
    pub kind: CoordinateKind,
    pub mass: Option<f64>,
    pub inertia: Option<f64>,
    /// Rotational coordinates that turn with the input get `<name>_speed` and `<name>_angle`
    /// outputs unless this is `false` (a drivetrain keeps them for each shaft's reference).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_output: Option<bool>,
}

/// A linear spring between two coordinates, or from one coordinate to `ground`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    pub name: String,
    pub from: String,
    pub to: String,
    /// N/m (translational) or N m/rad (rotational).
    pub stiffness: f64,
}

/// A linear viscous damper, added on top of the Rayleigh damping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damper {
    pub name: String,
    pub from: String,
    pub to: String,
    /// N s/m or N m s/rad.
    pub damping: f64,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rayleigh {
    /// 1/s, mass-proportional part.
    #[serde(default)]
    pub alpha: f64,
    /// s, stiffness-proportional part.
    #[serde(default)]
    pub beta: f64,
}

/// One side of a gear pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSide {
    pub coordinate: String,
    pub teeth: u32,
    /// Base radius in metres; required when the coordinate is rotational.
    pub base_radius: Option<f64>,
}

/// One term of the line-of-action projection `delta = sum factor_i * q_i`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Projection {
    pub coordinate: String,
    pub factor: f64,
}

/// `e(phi) = mean + sum_h amp_h cos(h*phi + phase_h)`, harmonic h = index + 1.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransmissionError {
    /// m
    #[serde(default)]
    pub mean: f64,
    #[serde(default)]
    pub harmonics: Vec<Harmonic>,
}

/// `k_m(phi) = k_mean * (1 + sum_h amp_h cos(h*phi + phase_h))`, amplitudes relative.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StiffnessVariation {
    #[serde(default)]
    pub harmonics: Vec<Harmonic>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    pub amp: f64,
    /// rad
    #[serde(default)]
    pub phase: f64,
}

/// Equivalent mesh excitation: a harmonic force along the line of action, `+F` on the pinion
/// side of the projection and `-F` on the gear side (`F_ext = G^T F`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshExcitation {
    /// N, peak.
    #[serde(default)]
    pub force_amp: f64,
    /// Mesh order of the force (1 = gear-mesh frequency).
    #[serde(default = "one")]
    pub order: u32,
    /// rad
    #[serde(default)]
    pub phase: f64,
}

impl Default for MeshExcitation {
    fn default() -> Self {
        Self {
            force_amp: 0.0,
            order: 1,
            phase: 0.0,
        }
    }
}

fn one() -> u32 {
    1
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    /// `gr` or `gr_<something>`: prefixes every parameter of the mesh (`gr_k_mean`, ...).
    pub name: String,
    pub pinion: GearSide,
    pub gear: GearSide,
    /// Explicit projection row G; when absent it is derived from pinion and gear
    /// (translational: +1/-1, rotational: +r_bp/-r_bg).
    pub line_of_action: Option<Vec<Projection>>,
    /// Mean mesh stiffness k_bar, N/m.
    pub k_mean: f64,
    /// Mesh damping c_m, N s/m; absent means `rayleigh.beta * k_mean`.
    pub damping: Option<f64>,
    /// Total backlash along the line of action, m (0 = linear mesh).
    #[serde(default)]
    pub backlash: f64,
    #[serde(default)]
    pub transmission_error: TransmissionError,
    #[serde(default)]
    pub stiffness_variation: StiffnessVariation,
    #[serde(default)]
    pub excitation: MeshExcitation,
    /// Where the transient model takes the mesh stiffness from: `internal` (k_mean and the
    /// Fourier variation) or `external` (the streamed input `<mesh>_km_ext`).
    #[serde(default)]
    pub stiffness_source: StiffnessSource,
    /// Rotational coordinate of the carrier the pinion's axis turns with (planet meshes): the
    /// mesh phase is then `z_p * (theta_p - theta_carrier)`.
    pub carrier: Option<String>,
    /// Constant added to the mesh phase, rad of mesh phase (planet phasing).
    #[serde(default)]
    pub phase_offset: f64,
    /// Load-sharing group (the sun-planet meshes of a planetary stage): the outputs
    /// `<group>_load_share[i]` give each member's force over the group's mean force.
    pub group: Option<String>,
}

/// A linear element over `coordinates`: the force on them is `-K q_e - C q_e'`. `ground` in
/// the list is a fixed coordinate (its row and column are dropped).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixElement {
    pub name: String,
    pub coordinates: Vec<String>,
    /// Symmetric positive semi-definite, SI units of the coordinates (N/m, N/rad, N m/rad).
    pub stiffness: Vec<Vec<f64>>,
    /// Symmetric positive semi-definite; absent = zero (Rayleigh beta applies to `stiffness`).
    pub damping: Option<Vec<Vec<f64>>>,
    /// Symmetric positive semi-definite mass block, added to the coordinates' own masses
    /// (kg, kg m^2, kg m over translation-rotation pairs): the coupled mass of a superelement.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<Vec<Vec<f64>>>,
    /// Named parameters each block is proportional to (see [`ScaleParameter`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parameters: Vec<ScaleParameter>,
    /// Structural damping: the loss factor `eta` of `stiffness` (frequency domain:
    /// `i eta K`) and the band whose ends get `zeta = eta / 2` from the transient's Rayleigh
    /// equivalent `alpha M + beta K` of this element.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loss: Option<LossFactor>,
}

/// A loss factor and the band of its viscous (Rayleigh) equivalent in the transient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LossFactor {
    pub eta: f64,
    pub band_hz: [f64; 2],
}

impl LossFactor {
    /// Rayleigh `(alpha, beta)` with `zeta(w) = alpha / (2 w) + beta w / 2 = eta / 2` at both
    /// band ends.
    pub fn rayleigh(&self) -> (f64, f64) {
        let [w1, w2] = self.band_hz.map(|f| 2.0 * std::f64::consts::PI * f);
        (self.eta * w1 * w2 / (w1 + w2), self.eta / (w1 + w2))
    }
}

/// A named parameter that one block of a matrix element is proportional to: `value` is what the
/// block as written represents (e.g. the stiffness of the housing wall between seat and panel),
/// and setting the parameter to `v` scales the block by `v / value`. This is how a reduced
/// housing takes part in sweeps and variability studies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleParameter {
    pub name: String,
    pub block: Block,
    /// Positive, in `unit`.
    pub value: f64,
    /// One of `N/m`, `N.m/rad`, `kg`, `kg.m2`, `N.s/m`, `N.m.s/rad`, `1`.
    pub unit: String,
    #[serde(default)]
    pub description: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Block {
    Mass,
    Stiffness,
    Damping,
}

/// A reduced FE component (Craig-Bampton or another component mode synthesis) as the FE code
/// exported it: a DOF map and mass, stiffness and optional damping matrices, in Matrix Market
/// files or in one Nastran DMIG file. Paths are relative to the model file's directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Superelement {
    /// `hsg` or `hsg_<something>`: prefixes the coordinates of its DOFs.
    pub name: String,
    /// The unit system of the files (required: FE models are often in mm, t, s, N).
    pub units: Units,
    /// CSV `node,component`, one line per row of the matrices.
    pub dof_map: String,
    pub matrix_market: Option<MatrixMarketFiles>,
    pub dmig: Option<DmigFiles>,
    /// Names for DOFs (the coordinates bearings, mounts, meshes and radiators attach to);
    /// the others are `<name>_<node>_<x|y|z|rx|ry|rz>` and `<name>_q<point>` (modal).
    #[serde(default)]
    pub interface: Vec<InterfaceDof>,
    #[serde(default)]
    pub parameters: Vec<ScaleParameter>,
    /// Viscous damping of the modal coordinates (the fixed-interface modes), added to the
    /// damping matrix: `c_ii = 2 zeta_i omega_i m_ii` with `omega_i^2 = k_ii / m_ii`.
    pub modal_damping: Option<ModalDamping>,
    /// Recovered output points (see [`SuperelementOutputs`]).
    pub outputs: Option<SuperelementOutputs>,
    /// Averaging points (RBE3-like spiders) over interface nodes, as output points that
    /// springs and dampers (mounts) attach to.
    #[serde(default)]
    pub spiders: Vec<Spider>,
}

/// The weighted mean of one component over several interface nodes: `u = sum w_i u_i / sum w_i`
/// (an RBE3 element's reference motion for a translational component).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spider {
    pub name: String,
    /// 1-3 (x, y, z).
    pub component: u8,
    pub nodes: Vec<u64>,
    /// One positive weight per node; absent: equal weights.
    pub weights: Option<Vec<f64>>,
}

/// Damping of a superelement: a ratio for all its modes (`ratio`), one per modal coordinate in
/// the DOF map's order (`ratios`), or a frequency-independent loss factor (`loss_factor`:
/// structural damping `i eta K` in the frequency domain; in the transient, which must be
/// causal, Rayleigh damping with `zeta = eta / 2` at both ends of `transient_band_hz`, by
/// default the lowest and highest fixed-interface mode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalDamping {
    pub ratio: Option<f64>,
    pub ratios: Option<Vec<f64>>,
    pub loss_factor: Option<f64>,
    pub transient_band_hz: Option<[f64; 2]>,
}

/// A point whose displacement is a fixed combination of coordinates, `u = sum factor_i q_i`
/// (a row of an output transformation matrix: a mode shape at an output node and the
/// interface DOFs' static shapes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputPoint {
    pub name: String,
    /// `translational` (m) or `rotational` (rad).
    pub kind: CoordinateKind,
    pub terms: Vec<Projection>,
}

/// A superelement's output transformation matrix: rows are the output DOFs listed in
/// `dof_map` (components 1-6), columns the superelement's DOFs in its DOF map's order, in the
/// superelement's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuperelementOutputs {
    pub dof_map: String,
    /// Matrix Market, rows x DOFs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<String>,
    /// Or the name of a rectangular DMIG matrix (IFO 9 or 2) in the superelement's DMIG file:
    /// columns at the superelement's DOFs, rows at the output DOFs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dmig: Option<String>,
    /// Output point names; the others are `<superelement>_out<node>_<x|y|z|rx|ry|rz>`.
    #[serde(default)]
    pub names: Vec<InterfaceDof>,
}

/// The file's units. The force unit must be the one mass, length and time make (`kg m/s^2 = N`,
/// `t mm/s^2 = N`): a file in mixed units is refused rather than silently mis-scaled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// `m` or `mm`.
    pub length: String,
    /// `kg`, `t` or `g`.
    pub mass: String,
    /// `s`.
    pub time: String,
    /// `N`, `mN` or `kN`.
    pub force: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatrixMarketFiles {
    pub mass: String,
    pub stiffness: String,
    pub damping: Option<String>,
}

/// One DMIG file and the names of its matrices (a punch file's `MAAX`, `KAAX`, `BAAX`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DmigFiles {
    pub file: String,
    pub mass: String,
    pub stiffness: String,
    pub damping: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterfaceDof {
    pub node: u64,
    /// 1-6 at a grid point, 0 at a scalar point.
    pub component: u8,
    pub name: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StiffnessSource {
    #[default]
    Internal,
    External,
}

/// A support element: linear or Hertzian `F = k*d^n` with an optional radial clearance.
/// Linear analyses use `stiffness` as the loaded, linearised value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bearing {
    /// `brg` or `brg_<something>`.
    pub name: String,
    pub from: String,
    pub to: String,
    /// N/m^n
    pub stiffness: f64,
    /// N s/m
    #[serde(default)]
    pub damping: f64,
    /// Radial clearance (dead zone half-width), m.
    #[serde(default)]
    pub clearance: f64,
    /// Load exponent n: 1 linear, 1.5 ball, 10/9 roller.
    #[serde(default = "one_f64")]
    pub exponent: f64,
    /// Name of the force output; default `<name>_force` (a drivetrain bearing's directions
    /// are `<bearing>_force_x`, `_y`, `_z`).
    pub force_output: Option<String>,
}

impl Bearing {
    /// Linear without clearance: an ordinary spring.
    pub fn is_linear(&self) -> bool {
        self.clearance == 0.0 && self.exponent == 1.0
    }
}

fn one_f64() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operating {
    /// Pinion speed, rpm.
    #[serde(default = "default_speed")]
    pub speed_rpm: f64,
    /// Static mesh force F0 along the line of action, N (first mesh).
    #[serde(default)]
    pub mesh_load: f64,
    /// `speed`: the pinion speed is prescribed (`speed_rpm`, the input `op_speed`);
    /// `torque`: pinion and gear of the first mesh are free rotational coordinates driven by
    /// `drive_torque` and braked by `load_torque` (`speed_rpm` is then the initial speed).
    #[serde(default)]
    pub drive: Drive,
    /// Driving torque on the pinion of the first mesh, N m (torque-driven models).
    #[serde(default)]
    pub drive_torque: f64,
    /// Load torque on the output coordinate, N m, opposing its rotation.
    #[serde(default)]
    pub load_torque: f64,
    /// Rotational coordinate of the input shaft (speed or drive torque); default: the first
    /// mesh's pinion.
    pub input: Option<String>,
    /// Rotational coordinate carrying the load torque; default: the gear at the end of the
    /// first mesh's train (the last mesh whose gear drives nothing further).
    pub output: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Drive {
    #[default]
    Speed,
    Torque,
}

/// Transient solver controls (FMU parameters `sol_method`, `sol_rtol`, `sol_atol`,
/// `sol_max_step`): the solvers' own options type, with its defaults and ranges.
pub use crate::ode::SolverOptions as Solver;

fn default_speed() -> f64 {
    3000.0
}

impl Default for Operating {
    fn default() -> Self {
        Self {
            speed_rpm: default_speed(),
            mesh_load: 0.0,
            drive: Drive::Speed,
            drive_torque: 0.0,
            load_torque: 0.0,
            input: None,
            output: None,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Acoustics {
    /// kg/m^3
    pub density: f64,
    /// m/s
    pub sound_speed: f64,
    pub radiators: Vec<Radiator>,
    pub receivers: Vec<Receiver>,
    /// Radiating surface patches for the equivalent radiated power (ERP).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub patches: Vec<Patch>,
    /// Receivers whose pressure comes from acoustic transfer vectors of an external BEM/FEM
    /// solver over the patches.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub transfer_vectors: Vec<TransferVectors>,
}

/// Acoustic transfer vectors to one receiver: the complex pressure per unit normal velocity of
/// each patch (Pa per m/s) at given frequencies, from a CSV (`frequency_hz,patch,re,im`, one
/// row per frequency and patch) or a Matrix Market complex array (frequencies x patches in the
/// order of `patches`, with `frequencies_hz`). Read when the model is loaded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransferVectors {
    /// `ac_<something>`: the receiver's name.
    pub name: String,
    pub file: String,
    /// The rows' frequencies of a Matrix Market file, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequencies_hz: Option<Vec<f64>>,
    /// The table read from `file`.
    #[serde(skip)]
    pub table: Option<crate::analysis::atv::Table>,
}

/// A patch of radiating surface: its area and its normal velocity `v_n = sum factor_i v_i`
/// over translational coordinates or output points (the direction cosines of its normal at
/// the x, y, z DOFs of its node). The ERP `rho c sum A v_n^2` counts every patch as radiating
/// like a plane wave: an upper bound of the sound power, reached when the surface is large
/// against the wavelength.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Patch {
    /// `ac_<something>`
    pub name: String,
    /// m^2
    pub area: f64,
    pub normal: Vec<Projection>,
}

impl ModelFile {
    /// `terms` over coordinates, with each output point among them replaced by its own terms.
    pub fn expand_terms(&self, terms: &[Projection]) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for t in terms {
            match self.points.iter().find(|p| p.name == t.coordinate) {
                Some(p) => out.extend(
                    p.terms
                        .iter()
                        .map(|u| (u.coordinate.clone(), u.factor * t.factor)),
                ),
                None => out.push((t.coordinate.clone(), t.factor)),
            }
        }
        out
    }
}

/// A compact baffled radiator driven by one translational coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Radiator {
    /// `ac_<something>`
    pub name: String,
    pub coordinate: String,
    /// m^2
    pub area: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Receiver {
    /// `ac_<something>`
    pub name: String,
    /// m
    pub distance: f64,
}
