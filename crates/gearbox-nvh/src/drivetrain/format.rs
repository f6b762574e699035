//! The drivetrain file: shafts, gears, meshes, bearings, housings and planetary stages, as an
//! NVH engineer describes a gearbox. It compiles into the generic [`ModelFile`]
//! (`super::compile`). Every struct refuses unknown fields; docs/drivetrain.md documents each
//! field, the axes and the sign conventions.
//!
//! Units are SI except the gear angles (`pressure_angle`, `helix_angle`, planet `angles`),
//! which are in degrees as on a gear drawing.
//!
//! [`ModelFile`]: crate::model::ModelFile

use crate::model::format::{
    Acoustics, MeshExcitation, Operating, Rayleigh, Solver, StiffnessSource, StiffnessVariation,
    TransmissionError,
};
use serde::{Deserialize, Serialize};

/// The whole file: the drivetrain and what the generic model has besides its elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrivetrainFile {
    /// Model name; becomes the FMU's modelIdentifier (a C identifier).
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub drivetrain: Drivetrain,
    /// `input`/`output` name shafts (their reference torsion coordinates).
    #[serde(default)]
    pub operating: Operating,
    #[serde(default)]
    pub rayleigh: Rayleigh,
    pub acoustics: Option<Acoustics>,
    #[serde(default)]
    pub solver: Solver,
    /// Reduced FE housings (the generic model's `superelements[]`, docs/superelement.md):
    /// housing points may be their interface nodes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub superelements: Vec<crate::model::format::Superelement>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drivetrain {
    pub shafts: Vec<Shaft>,
    #[serde(default)]
    pub gears: Vec<Gear>,
    #[serde(default)]
    pub meshes: Vec<GearMesh>,
    #[serde(default)]
    pub bearings: Vec<ShaftBearing>,
    #[serde(default)]
    pub housings: Vec<Housing>,
    #[serde(default)]
    pub planetary: Vec<PlanetaryStage>,
}

/// A shaft along the global z axis through (x, y): either `rigid` (one node named like the
/// shaft) or `nodes` joined by Timoshenko beam `elements` of `material`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shaft {
    /// `sh` or `sh_<something>`: also the name of its reference torsion coordinate.
    pub name: String,
    /// m
    #[serde(default)]
    pub x: f64,
    /// m
    #[serde(default)]
    pub y: f64,
    pub rigid: Option<RigidBody>,
    #[serde(default)]
    pub nodes: Vec<Node>,
    #[serde(default)]
    pub elements: Vec<BeamElement>,
    pub material: Option<Material>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBody {
    /// Axial position of the centre of mass, m.
    #[serde(default)]
    pub z: f64,
    /// kg
    pub mass: f64,
    /// About the shaft axis, kg m^2.
    pub polar_inertia: f64,
    /// About a diameter through the centre of mass, kg m^2.
    pub diametral_inertia: f64,
}

/// A node of a beam shaft: 6 coordinates, lumped masses added to what the elements give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Node {
    pub name: String,
    /// Axial position, m.
    pub z: f64,
    /// Extra lumped mass (discs, rotors), kg.
    #[serde(default)]
    pub mass: f64,
    /// kg m^2
    #[serde(default)]
    pub polar_inertia: f64,
    /// kg m^2
    #[serde(default)]
    pub diametral_inertia: f64,
}

/// A hollow circular Timoshenko beam element between two nodes of the same shaft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamElement {
    pub from: String,
    pub to: String,
    /// m
    pub outer_diameter: f64,
    /// m (0 = solid)
    #[serde(default)]
    pub inner_diameter: f64,
    /// Timoshenko shear coefficient; default Cowper's value for a hollow circle.
    pub shear_coefficient: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Pa
    pub youngs_modulus: f64,
    /// kg/m^3
    pub density: f64,
    /// Pa; default `E / (2 (1 + nu))`.
    pub shear_modulus: Option<f64>,
    /// Default 0.3 (steel).
    pub poisson_ratio: Option<f64>,
}

/// A gear on a shaft node; its mass and inertias are added to the node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gear {
    /// A lower-case identifier, unique among the gears.
    pub name: String,
    /// The node (or rigid shaft) it sits on; the face-width centre is at the node's z.
    pub node: String,
    pub teeth: u32,
    /// Internal (ring) gear: teeth on the inside.
    #[serde(default)]
    pub internal: bool,
    /// kg
    #[serde(default)]
    pub mass: f64,
    /// kg m^2
    #[serde(default)]
    pub polar_inertia: f64,
    /// kg m^2
    #[serde(default)]
    pub diametral_inertia: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Hand {
    #[default]
    Right,
    Left,
}

/// A gear pair between two shafts. The pinion is the driving gear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearMesh {
    /// `gr` or `gr_<something>`.
    pub name: String,
    /// Name of the driving gear (external).
    pub pinion: String,
    /// Name of the driven gear (external, or internal for a ring).
    pub gear: String,
    /// m
    pub normal_module: f64,
    /// Normal pressure angle, degrees.
    #[serde(default = "twenty")]
    pub pressure_angle: f64,
    /// Helix angle at the pitch cylinder, degrees (0 = spur).
    #[serde(default)]
    pub helix_angle: f64,
    /// Hand of the pinion's helix; an external gear has the other hand, a ring the same.
    #[serde(default)]
    pub hand: Hand,
    /// m
    pub face_width: f64,
    /// Mean mesh stiffness along the contact normal, N/m; default 2e10 N/m^2 per metre of
    /// face width (the ISO 6336-1 order of magnitude).
    pub k_mean: Option<f64>,
    /// N s/m; absent = `rayleigh.beta * k_mean`.
    pub damping: Option<f64>,
    /// m, along the contact normal.
    #[serde(default)]
    pub backlash: f64,
    #[serde(default)]
    pub transmission_error: TransmissionError,
    #[serde(default)]
    pub stiffness_variation: StiffnessVariation,
    #[serde(default)]
    pub excitation: MeshExcitation,
    #[serde(default)]
    pub stiffness_source: StiffnessSource,
}

/// A bearing between a shaft node and a housing point (or ground): per direction, or one 5x5
/// matrix over (x, y, z, rx, ry). The spin rz is never supported (the shaft turns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftBearing {
    /// `brg` or `brg_<something>`.
    pub name: String,
    pub node: String,
    /// A housing point or `ground`.
    #[serde(default = "ground")]
    pub housing: String,
    /// N/m^n (x, y, z) and N m/rad (rx, ry).
    pub stiffness: Option<Directions>,
    /// N s/m, N m s/rad.
    pub damping: Option<Directions>,
    /// Radial clearance, m: a dead zone of x and y (each direction on its own).
    #[serde(default)]
    pub clearance: f64,
    /// Load exponent n of x and y (1 linear, 1.5 ball, 10/9 roller).
    #[serde(default = "one")]
    pub exponent: f64,
    pub matrix: Option<BearingMatrix>,
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Directions {
    #[serde(default)]
    pub x: f64,
    #[serde(default)]
    pub y: f64,
    #[serde(default)]
    pub z: f64,
    #[serde(default)]
    pub rx: f64,
    #[serde(default)]
    pub ry: f64,
}

/// Linear bearing matrices over the relative (x, y, z) and the node's (rx, ry).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingMatrix {
    pub stiffness: Vec<Vec<f64>>,
    pub damping: Option<Vec<Vec<f64>>>,
}

/// A housing point: a lumped mass (x, y, z) on mounts to ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Housing {
    /// `hsg` or `hsg_<something>`.
    pub name: String,
    /// kg (a lumped point; 0 on a superelement node, whose mass is the superelement's).
    #[serde(default)]
    pub mass: f64,
    /// N/m per direction (rx, ry must be 0); optional on a superelement node.
    #[serde(default)]
    pub mount: Directions,
    pub mount_damping: Option<Directions>,
    /// The point is interface node `node` of this superelement: its x, y, z coordinates
    /// (components 1-3) instead of a lumped mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub superelement: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub node: Option<u64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fixed {
    #[default]
    Ring,
    Carrier,
    /// Both free (differential).
    None,
}

/// A spur planetary stage: a planar model (x, y and rotation of every member) that joins the
/// shafts in torsion only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanetaryStage {
    /// `pg` or `pg_<something>`.
    pub name: String,
    /// m
    pub module: f64,
    /// degrees
    #[serde(default = "twenty")]
    pub pressure_angle: f64,
    /// Which member does not rotate.
    #[serde(default)]
    pub fixed: Fixed,
    pub sun: Central,
    pub ring: Central,
    pub carrier: Central,
    pub planets: Planets,
    pub sun_mesh: StageMesh,
    pub ring_mesh: StageMesh,
}

/// Sun, ring or carrier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Central {
    /// Sun and ring; not for the carrier.
    pub teeth: Option<u32>,
    /// kg
    pub mass: f64,
    /// kg m^2 (the carrier's without the planets: their N m_p R^2 is added).
    pub inertia: f64,
    /// Isotropic radial support to ground, N/m.
    pub radial_support: f64,
    /// Shaft node the member turns with (required unless it is the fixed member).
    pub shaft: Option<String>,
    /// Torsional stiffness of that connection, N m/rad.
    pub coupling_stiffness: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Planets {
    pub count: u32,
    pub teeth: u32,
    /// kg (each)
    pub mass: f64,
    /// kg m^2 (each)
    pub inertia: f64,
    /// Pin bearing stiffness, radial and tangential in the carrier, N/m.
    pub pin_radial: f64,
    pub pin_tangential: f64,
    /// Position angles, degrees; default equally spaced from 0.
    pub angles: Option<Vec<f64>>,
    /// Tangential pin position errors, m, one per planet (positive ahead in the sense of
    /// positive rotation).
    pub position_errors: Option<Vec<f64>>,
}

/// One mesh type of a stage (every sun-planet or every ring-planet contact).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageMesh {
    /// N/m
    pub k_mean: f64,
    /// N s/m; absent = `rayleigh.beta * k_mean`.
    pub damping: Option<f64>,
    /// m, along the contact normal.
    #[serde(default)]
    pub backlash: f64,
    #[serde(default)]
    pub transmission_error: TransmissionError,
    #[serde(default)]
    pub stiffness_variation: StiffnessVariation,
    #[serde(default)]
    pub excitation: MeshExcitation,
    #[serde(default)]
    pub stiffness_source: StiffnessSource,
}

fn twenty() -> f64 {
    20.0
}

fn one() -> f64 {
    1.0
}

fn ground() -> String {
    crate::model::format::GROUND.to_string()
}
