//! Compilation of a drivetrain into the generic model: coordinates per node, beam and bearing
//! matrices, scalar bearings, housing mounts and one generic mesh with an explicit line of
//! action per gear contact. Each generic element remembers the drivetrain field it comes from
//! (`origin`), so the generic checks report drivetrain paths.

use super::beam::{self, Section, DOF};
use super::format::*;
use super::geometry::{self, Placement};
use crate::model::format as g;
use crate::model::format::{CoordinateKind, ModelFile, GROUND};
use crate::model::FieldError;
use std::collections::HashMap;

/// Default mesh stiffness per metre of face width, N/m^2 (ISO 6336-1 order of magnitude,
/// c_gamma ~ 20 N/(mm um)).
pub const STIFFNESS_PER_WIDTH: f64 = 2.0e10;

/// Rotation senses found by a first compilation; the default (all positive) is that first
/// compilation's assumption.
#[derive(Debug, Clone, Default)]
pub struct Signs {
    /// Per shaft name: -1 when the shaft turns negatively about z while the input turns
    /// positively (its torsion coordinates are then counted the other way).
    pub shaft: HashMap<String, f64>,
    /// Per drivetrain mesh: +1 when its pinion turns positively about z (the loaded flank).
    pub mesh_flank: Vec<f64>,
    /// Per planetary stage: the loaded flanks of the sun and of the ring meshes.
    pub stage_flank: Vec<(f64, f64)>,
}

/// The generic model and, per generic element path (`meshes[3]`), the drivetrain field it
/// comes from.
#[derive(Debug, Clone)]
pub struct Compiled {
    pub model: ModelFile,
    pub origin: Vec<(String, String)>,
}

/// A shaft node: where it is and its six coordinate names (order of [`DOF`]).
#[derive(Debug, Clone)]
pub(super) struct NodeInfo {
    pub shaft: usize,
    pub at: [f64; 3],
    pub coords: [String; 6],
    /// x, y, z, rx, ry, rz masses and inertias accumulated from elements, gears, extras.
    pub mass: [f64; 6],
    pub path: String,
}

pub(super) struct Builder<'a> {
    pub file: &'a DrivetrainFile,
    pub signs: &'a Signs,
    pub out: ModelFile,
    pub origin: Vec<(String, String)>,
    pub errors: Vec<FieldError>,
    pub nodes: HashMap<String, NodeInfo>,
    /// Node names in the order of the file (coordinates are emitted in that order).
    pub node_order: Vec<String>,
    /// Per gear name: its index in `drivetrain.gears`.
    pub gears: HashMap<String, usize>,
}

pub fn compile(file: &DrivetrainFile, signs: &Signs) -> Result<Compiled, Vec<FieldError>> {
    let mut b = Builder::new(file, signs);
    b.shafts();
    b.housings();
    b.gears();
    b.meshes();
    b.bearings();
    for (i, stage) in file.drivetrain.planetary.iter().enumerate() {
        b.stage(i, stage);
    }
    b.operating();
    b.finish()
}

impl<'a> Builder<'a> {
    fn new(file: &'a DrivetrainFile, signs: &'a Signs) -> Self {
        let out = ModelFile {
            name: file.name.clone(),
            description: file.description.clone(),
            coordinates: Vec::new(),
            springs: Vec::new(),
            dampers: Vec::new(),
            rayleigh: file.rayleigh.clone(),
            meshes: Vec::new(),
            bearings: Vec::new(),
            matrices: Vec::new(),
            superelements: Vec::new(),
            points: Vec::new(),
            operating: file.operating.clone(),
            acoustics: file.acoustics.clone(),
            solver: file.solver.clone(),
        };
        Builder {
            file,
            signs,
            out,
            origin: Vec::new(),
            errors: Vec::new(),
            nodes: HashMap::new(),
            node_order: Vec::new(),
            gears: HashMap::new(),
        }
    }

    pub fn fail(&mut self, path: impl Into<String>, reason: impl Into<String>) {
        self.errors.push(FieldError::new(path, reason));
    }

    /// `v > 0` and finite, else an error at `path`.
    pub fn positive(&mut self, path: &str, v: f64) -> bool {
        let ok = v.is_finite() && v > 0.0;
        if !ok {
            self.fail(
                path,
                format!("must be a finite number greater than zero, got {v}"),
            );
        }
        ok
    }

    pub fn non_negative(&mut self, path: &str, v: f64) -> bool {
        let ok = v.is_finite() && v >= 0.0;
        if !ok {
            self.fail(
                path,
                format!("must be a finite number not below zero, got {v}"),
            );
        }
        ok
    }

    pub fn coordinate(&mut self, name: &str, kind: CoordinateKind, value: f64, path: &str) {
        let (mass, inertia) = match kind {
            CoordinateKind::Translational => (Some(value), None),
            CoordinateKind::Rotational => (None, Some(value)),
            CoordinateKind::Modal => (None, None),
        };
        self.origin.push((
            format!("coordinates[{}]", self.out.coordinates.len()),
            path.into(),
        ));
        // Speed and angle outputs for the shafts' references and the stage members, not for
        // every node's torsion.
        let speed_output =
            (kind == CoordinateKind::Rotational && name.ends_with("_rz")).then_some(false);
        self.out.coordinates.push(g::Coordinate {
            name: name.into(),
            kind,
            mass,
            inertia,
            speed_output,
        });
    }

    pub fn matrix(&mut self, name: String, coords: Vec<String>, k: Vec<Vec<f64>>, path: &str) {
        self.origin.push((
            format!("matrices[{}]", self.out.matrices.len()),
            path.into(),
        ));
        self.out.matrices.push(g::MatrixElement {
            name,
            coordinates: coords,
            stiffness: k,
            damping: None,
            mass: None,
            parameters: Vec::new(),
            loss: None,
        });
    }

    pub fn spring(&mut self, name: String, from: &str, to: &str, k: f64, path: &str) {
        self.origin
            .push((format!("springs[{}]", self.out.springs.len()), path.into()));
        self.out.springs.push(g::Spring {
            name,
            from: from.into(),
            to: to.into(),
            stiffness: k,
        });
    }

    pub fn damper(&mut self, name: String, from: &str, to: &str, c: f64, path: &str) {
        self.origin
            .push((format!("dampers[{}]", self.out.dampers.len()), path.into()));
        self.out.dampers.push(g::Damper {
            name,
            from: from.into(),
            to: to.into(),
            damping: c,
        });
    }

    pub fn mesh(&mut self, mesh: g::Mesh, path: &str) {
        self.origin
            .push((format!("meshes[{}]", self.out.meshes.len()), path.into()));
        self.out.meshes.push(mesh);
    }

    /// The node (or rigid shaft) called `name`, or an error at `path`.
    pub fn node(&mut self, name: &str, path: &str) -> Option<NodeInfo> {
        let found = self.nodes.get(name).cloned();
        if found.is_none() {
            self.fail(path, format!("unknown shaft node `{name}`"));
        }
        found
    }

    fn shafts(&mut self) {
        let file = self.file;
        for (i, s) in file.drivetrain.shafts.iter().enumerate() {
            let p = format!("drivetrain.shafts[{i}]");
            for (field, v) in [("x", s.x), ("y", s.y)] {
                if !v.is_finite() {
                    self.fail(format!("{p}.{field}"), "must be a finite number");
                }
            }
            match (&s.rigid, s.nodes.is_empty() && s.elements.is_empty()) {
                (Some(r), true) => self.rigid_shaft(i, s, r, &p),
                (None, false) => self.beam_shaft(i, s, &p),
                (Some(_), false) => self.fail(
                    format!("{p}.rigid"),
                    "a shaft is either `rigid` or made of `nodes` and `elements`, not both",
                ),
                (None, true) => self.fail(
                    p,
                    "a shaft needs `rigid` (one body) or `nodes` joined by `elements`",
                ),
            }
        }
    }

    fn add_node(&mut self, name: &str, info: NodeInfo, path: &str) {
        if let Some(first) = self.nodes.get(name) {
            let reason = format!(
                "duplicate node name `{name}` (first used at {})",
                first.path
            );
            self.fail(format!("{path}.name"), reason);
            return;
        }
        self.node_order.push(name.into());
        self.nodes.insert(name.into(), info);
    }

    fn node_coords(node: &str, rz: &str) -> [String; 6] {
        let c = |d: &str| format!("{node}_{d}");
        [c("x"), c("y"), c("z"), c("rx"), c("ry"), rz.to_string()]
    }

    fn rigid_shaft(&mut self, i: usize, s: &Shaft, r: &RigidBody, p: &str) {
        let rp = format!("{p}.rigid");
        let ok = self.positive(&format!("{rp}.mass"), r.mass)
            & self.positive(&format!("{rp}.polar_inertia"), r.polar_inertia)
            & self.positive(&format!("{rp}.diametral_inertia"), r.diametral_inertia);
        if s.material.is_some() {
            self.fail(format!("{p}.material"), "a rigid shaft has no material");
        }
        if !ok || !r.z.is_finite() {
            return;
        }
        let (m, id) = (r.mass, r.diametral_inertia);
        let info = NodeInfo {
            shaft: i,
            at: [s.x, s.y, r.z],
            coords: Self::node_coords(&s.name, &s.name),
            mass: [m, m, m, id, id, r.polar_inertia],
            path: rp.clone(),
        };
        self.add_node(&s.name, info, p);
    }

    fn beam_shaft(&mut self, i: usize, s: &Shaft, p: &str) {
        let Some(mat) = &s.material else {
            self.fail(format!("{p}.material"), "a beam shaft needs its material");
            return;
        };
        let Some((e, gm, rho, nu)) = self.material(mat, &format!("{p}.material")) else {
            return;
        };
        if s.elements.is_empty() {
            self.fail(
                format!("{p}.elements"),
                "a beam shaft needs at least one element",
            );
        }
        for (k, n) in s.nodes.iter().enumerate() {
            let np = format!("{p}.nodes[{k}]");
            let ok = n.z.is_finite()
                & self.non_negative(&format!("{np}.mass"), n.mass)
                & self.non_negative(&format!("{np}.polar_inertia"), n.polar_inertia)
                & self.non_negative(&format!("{np}.diametral_inertia"), n.diametral_inertia);
            if !ok {
                continue;
            }
            // The first node's torsion is the shaft's reference coordinate, named like it.
            let rz = if k == 0 {
                s.name.clone()
            } else {
                format!("{}_rz", n.name)
            };
            let (m, id) = (n.mass, n.diametral_inertia);
            let info = NodeInfo {
                shaft: i,
                at: [s.x, s.y, n.z],
                coords: Self::node_coords(&n.name, &rz),
                mass: [m, m, m, id, id, n.polar_inertia],
                path: np.clone(),
            };
            self.add_node(&n.name, info, &np);
        }
        let mut joined = vec![false; s.nodes.len()];
        for (j, el) in s.elements.iter().enumerate() {
            let ep = format!("{p}.elements[{j}]");
            let ends = [("from", &el.from), ("to", &el.to)].map(|(field, name)| {
                let k = s.nodes.iter().position(|n| &n.name == name);
                (field, name, k)
            });
            let mut idx = [0usize; 2];
            for (slot, (field, name, k)) in ends.iter().enumerate() {
                match k {
                    Some(k) => idx[slot] = *k,
                    None => {
                        let reason = format!("unknown node `{name}` on shaft `{}`", s.name);
                        self.fail(format!("{ep}.{field}"), reason);
                    }
                }
            }
            if ends.iter().any(|e| e.2.is_none()) {
                continue;
            }
            let (na, nb) = (&s.nodes[idx[0]], &s.nodes[idx[1]]);
            let l = (nb.z - na.z).abs();
            if l.is_nan() || l <= 0.0 {
                self.fail(
                    format!("{ep}.to"),
                    "the element's nodes must be at different z",
                );
                continue;
            }
            let ok = self.positive(&format!("{ep}.outer_diameter"), el.outer_diameter)
                & self.non_negative(&format!("{ep}.inner_diameter"), el.inner_diameter);
            if !ok {
                continue;
            }
            if el.inner_diameter >= el.outer_diameter {
                self.fail(
                    format!("{ep}.inner_diameter"),
                    "must be smaller than the outer diameter",
                );
                continue;
            }
            let kappa = match el.shear_coefficient {
                Some(k) => {
                    if !self.positive(&format!("{ep}.shear_coefficient"), k) {
                        continue;
                    }
                    k
                }
                None => beam::cowper_kappa(nu, el.inner_diameter, el.outer_diameter),
            };
            let sec = Section {
                outer: el.outer_diameter,
                inner: el.inner_diameter,
                e,
                g: gm,
                density: rho,
                kappa,
            };
            joined[idx[0]] = true;
            joined[idx[1]] = true;
            // A node refused above (its error is reported) has no entry: nothing to join.
            let registered = |name: &str| self.nodes.get(name).is_some_and(|n| n.shaft == i);
            if registered(&na.name) && registered(&nb.name) {
                self.beam_element(s, &sec, l, (&na.name, &nb.name), j, &ep);
            }
        }
        for (k, n) in s.nodes.iter().enumerate() {
            if !joined[k] && !s.elements.is_empty() {
                self.fail(
                    format!("{p}.nodes[{k}]"),
                    format!(
                        "node `{}` is not joined to the shaft by any element",
                        n.name
                    ),
                );
            }
        }
    }

    /// E, G, density and Poisson's ratio of a material, checked.
    fn material(&mut self, m: &Material, p: &str) -> Option<(f64, f64, f64, f64)> {
        let ok = self.positive(&format!("{p}.youngs_modulus"), m.youngs_modulus)
            & self.positive(&format!("{p}.density"), m.density);
        let nu = m.poisson_ratio.unwrap_or(0.3);
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            self.fail(
                format!("{p}.poisson_ratio"),
                format!("must lie in (-1, 0.5), got {nu}"),
            );
            return None;
        }
        let gm = match m.shear_modulus {
            Some(gm) => {
                if !self.positive(&format!("{p}.shear_modulus"), gm) {
                    return None;
                }
                gm
            }
            None => m.youngs_modulus / (2.0 * (1.0 + nu)),
        };
        ok.then_some((m.youngs_modulus, gm, m.density, nu))
    }

    fn beam_element(
        &mut self,
        s: &Shaft,
        sec: &Section,
        l: f64,
        (a, b): (&str, &str),
        j: usize,
        path: &str,
    ) {
        // Stiffness in the element's own order: the node with the smaller z first.
        let (za, zb) = (self.nodes[a].at[2], self.nodes[b].at[2]);
        let (first, second) = if za < zb { (a, b) } else { (b, a) };
        let half = beam::lumped_half(sec, l);
        let mut coords = Vec::with_capacity(12);
        for n in [first, second] {
            let info = self.nodes.get_mut(n).expect("nodes of the element exist");
            for (m, h) in info.mass.iter_mut().zip(half) {
                *m += h;
            }
            coords.extend(info.coords.iter().cloned());
        }
        let name = format!("{}_e{}", s.name, j + 1);
        self.matrix(name, coords, beam::stiffness(sec, l), path);
    }

    fn housings(&mut self) {
        let file = self.file;
        for (i, h) in file.drivetrain.housings.iter().enumerate() {
            let p = format!("drivetrain.housings[{i}]");
            let on_superelement = self.housing_coordinates(h, &p);
            if on_superelement.is_none() {
                self.positive(&format!("{p}.mass"), h.mass);
            }
            if h.mount.rx != 0.0 || h.mount.ry != 0.0 {
                self.fail(
                    format!("{p}.mount"),
                    "a housing point has no rotations: rx, ry must be 0",
                );
            }
            let damping = h.mount_damping.unwrap_or_default();
            let dirs = [
                ("x", h.mount.x, damping.x),
                ("y", h.mount.y, damping.y),
                ("z", h.mount.z, damping.z),
            ];
            for (j, (d, k, c)) in dirs.into_iter().enumerate() {
                let coord = match &on_superelement {
                    Some(names) => {
                        // The superelement holds the mass; a mount is optional.
                        if k == 0.0 && c == 0.0 {
                            continue;
                        }
                        names[j].clone()
                    }
                    None => {
                        let coord = format!("{}_{d}", h.name);
                        self.coordinate(&coord, CoordinateKind::Translational, h.mass, &p);
                        coord
                    }
                };
                self.spring(format!("{}_mount_{d}", h.name), &coord, GROUND, k, &p);
                if c != 0.0 {
                    self.damper(
                        format!("{}_mount_damper_{d}", h.name),
                        &coord,
                        GROUND,
                        c,
                        &p,
                    );
                }
            }
        }
    }

    fn gears(&mut self) {
        let file = self.file;
        for (i, gear) in file.drivetrain.gears.iter().enumerate() {
            let p = format!("drivetrain.gears[{i}]");
            if self.gears.insert(gear.name.clone(), i).is_some() {
                self.fail(
                    format!("{p}.name"),
                    format!("duplicate gear name `{}`", gear.name),
                );
            }
            if gear.teeth == 0 {
                self.fail(format!("{p}.teeth"), "must be at least 1");
            }
            let ok = self.non_negative(&format!("{p}.mass"), gear.mass)
                & self.non_negative(&format!("{p}.polar_inertia"), gear.polar_inertia)
                & self.non_negative(&format!("{p}.diametral_inertia"), gear.diametral_inertia);
            if self.node(&gear.node, &format!("{p}.node")).is_none() || !ok {
                continue;
            }
            let (m, id) = (gear.mass, gear.diametral_inertia);
            let add = [m, m, m, id, id, gear.polar_inertia];
            let info = self.nodes.get_mut(&gear.node).expect("checked above");
            for (v, a) in info.mass.iter_mut().zip(add) {
                *v += a;
            }
        }
    }

    /// The gear called `name` with its node, or an error at `path`.
    fn gear(&mut self, name: &str, path: &str) -> Option<(&'a Gear, NodeInfo)> {
        let file = self.file;
        let Some(&i) = self.gears.get(name) else {
            self.fail(path, format!("unknown gear `{name}`"));
            return None;
        };
        let gear = &file.drivetrain.gears[i];
        let node = self.nodes.get(&gear.node).cloned()?;
        Some((gear, node))
    }

    fn meshes(&mut self) {
        let file = self.file;
        for (i, m) in file.drivetrain.meshes.iter().enumerate() {
            let p = format!("drivetrain.meshes[{i}]");
            let pinion = self.gear(&m.pinion, &format!("{p}.pinion"));
            let gear = self.gear(&m.gear, &format!("{p}.gear"));
            let geometry_ok = self.mesh_geometry_ok(m, &p);
            let (Some((gp, np)), Some((gg, ng))) = (pinion, gear) else {
                continue;
            };
            if np.shaft == ng.shaft {
                let shaft = &file.drivetrain.shafts[np.shaft].name;
                self.fail(
                    format!("{p}.gear"),
                    format!(
                        "`{}` and `{}` are on the same shaft `{shaft}`: a mesh needs two shafts",
                        m.pinion, m.gear
                    ),
                );
                continue;
            }
            if !self.teeth_ok(gp, gg, &p) || !geometry_ok {
                continue;
            }
            self.gear_mesh(i, m, (gp, &np), (gg, &ng), &p);
        }
    }

    fn mesh_geometry_ok(&mut self, m: &GearMesh, p: &str) -> bool {
        let mut ok = self.positive(&format!("{p}.normal_module"), m.normal_module)
            & self.positive(&format!("{p}.face_width"), m.face_width);
        if !(m.pressure_angle > 0.0 && m.pressure_angle < 45.0) {
            let reason = format!("must lie in (0, 45) degrees, got {}", m.pressure_angle);
            self.fail(format!("{p}.pressure_angle"), reason);
            ok = false;
        }
        if !(m.helix_angle >= 0.0 && m.helix_angle < 45.0) {
            let reason = format!(
                "must lie in [0, 45) degrees (the hand is given by `hand`), got {}",
                m.helix_angle
            );
            self.fail(format!("{p}.helix_angle"), reason);
            ok = false;
        }
        if let Some(k) = m.k_mean {
            ok &= self.positive(&format!("{p}.k_mean"), k);
        }
        ok
    }

    fn teeth_ok(&mut self, gp: &Gear, gg: &Gear, p: &str) -> bool {
        if gp.internal {
            self.fail(
                format!("{p}.pinion"),
                format!("`{}` is internal: the pinion must be an external gear (name the ring as `gear`)", gp.name),
            );
            return false;
        }
        if gg.internal && gg.teeth <= gp.teeth {
            self.fail(
                format!("{p}.gear"),
                format!(
                    "inconsistent tooth counts for an internal mesh: the ring `{}` has {} teeth, it needs more than the pinion's {}",
                    gg.name, gg.teeth, gp.teeth
                ),
            );
            return false;
        }
        gp.teeth > 0 && gg.teeth > 0
    }

    fn gear_mesh(
        &mut self,
        i: usize,
        m: &GearMesh,
        (gp, np): (&Gear, &NodeInfo),
        (gg, ng): (&Gear, &NodeInfo),
        p: &str,
    ) {
        let deg = std::f64::consts::PI / 180.0;
        let geo = geometry::pair(
            m.normal_module,
            m.pressure_angle * deg,
            m.helix_angle * deg,
            gp.teeth,
            gg.teeth,
            gg.internal,
        );
        let a = (ng.at[0] - np.at[0]).hypot(ng.at[1] - np.at[1]);
        // Profile-shifted pairs run at other centre distances; beyond half a module the
        // geometry is more likely a typo in the shaft positions.
        if (a - geo.a0).abs() > 0.5 * m.normal_module {
            self.fail(
                format!("{p}.gear"),
                format!(
                    "the shafts are {a:.6e} m apart but the gears need {:.6e} m (reference circles {:.6e} and {:.6e} m{}); move the shafts or check teeth, module and helix angle",
                    geo.a0, geo.r_p, geo.r_g, if gg.internal { ", internal" } else { "" }
                ),
            );
            return;
        }
        if (np.at[2] - ng.at[2]).abs() > 0.5 * m.face_width {
            self.fail(
                format!("{p}.gear"),
                "the two gears' face centres (node z) are more than half the face width apart",
            );
            return;
        }
        let placement = Placement {
            pinion: np.at,
            gear: ng.at,
            internal: gg.internal,
            hand: m.hand,
            flank: self.signs.mesh_flank.get(i).copied().unwrap_or(1.0),
        };
        let c = match geometry::coupling(&geo, &placement) {
            Ok(c) => c,
            Err(reason) => {
                self.fail(format!("{p}.gear"), reason);
                return;
            }
        };
        let mut terms = Vec::with_capacity(12);
        for (node, row) in [(np, c.pinion), (ng, c.gear)] {
            for (name, f) in node.coords.iter().zip(row) {
                terms.push(g::Projection {
                    coordinate: name.clone(),
                    factor: f,
                });
            }
        }
        let side = |gear: &Gear, node: &NodeInfo, rb: f64| g::GearSide {
            coordinate: node.coords[5].clone(),
            teeth: gear.teeth,
            base_radius: Some(rb),
        };
        let mesh = g::Mesh {
            name: m.name.clone(),
            pinion: side(gp, np, geo.rb_p),
            gear: side(gg, ng, geo.rb_g),
            line_of_action: Some(terms),
            k_mean: m.k_mean.unwrap_or(STIFFNESS_PER_WIDTH * m.face_width),
            damping: m.damping,
            backlash: m.backlash,
            transmission_error: m.transmission_error.clone(),
            stiffness_variation: m.stiffness_variation.clone(),
            excitation: m.excitation.clone(),
            stiffness_source: m.stiffness_source,
            carrier: None,
            phase_offset: 0.0,
            group: None,
        };
        self.mesh(mesh, p);
    }

    fn bearings(&mut self) {
        let file = self.file;
        for (i, b) in file.drivetrain.bearings.iter().enumerate() {
            let p = format!("drivetrain.bearings[{i}]");
            let node = self.node(&b.node, &format!("{p}.node"));
            let housing = self.housing(&b.housing, &format!("{p}.housing"));
            let (Some(node), Some(housing)) = (node, housing) else {
                continue;
            };
            match (&b.stiffness, &b.matrix) {
                (Some(k), None) => self.scalar_bearing(b, k, &node, &housing, &p),
                (None, Some(m)) => self.matrix_bearing(b, m, &node, &housing, &p),
                (Some(_), Some(_)) => self.fail(
                    format!("{p}.matrix"),
                    "give either `stiffness` per direction or `matrix`, not both",
                ),
                (None, None) => self.fail(
                    format!("{p}.stiffness"),
                    "missing: a bearing needs `stiffness` per direction or a `matrix`",
                ),
            }
        }
    }

    /// The x, y, z coordinates of a housing point on a superelement node (`None` for a lumped
    /// point; a bad reference is reported).
    fn housing_coordinates(&mut self, h: &Housing, p: &str) -> Option<[String; 3]> {
        let se_name = match (&h.superelement, h.node) {
            (None, None) => return None,
            (Some(s), Some(_)) => s,
            _ => {
                self.fail(
                    p,
                    "a housing point on a superelement needs both `superelement` and `node`",
                );
                return None;
            }
        };
        if h.mass != 0.0 {
            self.fail(
                format!("{p}.mass"),
                "a superelement node's mass is in the superelement's matrices: leave `mass` out",
            );
        }
        if !self.file.superelements.iter().any(|s| &s.name == se_name) {
            self.fail(
                format!("{p}.superelement"),
                format!("no superelement `{se_name}` in `superelements`"),
            );
            return None;
        }
        self.superelement_node(h)
    }

    /// The x, y, z coordinate names of a housing point on a superelement node, when its
    /// reference resolves (the problems are reported by [`Self::housing_coordinates`]).
    fn superelement_node(&self, h: &Housing) -> Option<[String; 3]> {
        let (name, node) = h.superelement.as_ref().zip(h.node)?;
        let se = self.file.superelements.iter().find(|x| &x.name == name)?;
        Some([1u8, 2, 3].map(|component| {
            crate::superelement::attach::dof_name(se, crate::superelement::Dof { node, component })
        }))
    }

    /// Translational coordinates of a housing point, or `ground` three times.
    fn housing(&mut self, name: &str, path: &str) -> Option<[String; 3]> {
        if name == GROUND {
            return Some([GROUND, GROUND, GROUND].map(String::from));
        }
        if let Some(h) = self
            .file
            .drivetrain
            .housings
            .iter()
            .find(|h| h.name == name)
        {
            // A bad superelement reference is reported once, by `housings`.
            let on = self.superelement_node(h);
            return Some(on.unwrap_or_else(|| ["x", "y", "z"].map(|d| format!("{name}_{d}"))));
        }
        self.fail(
            path,
            format!("unknown housing point `{name}` (or `ground`)"),
        );
        None
    }

    fn scalar_bearing(
        &mut self,
        b: &ShaftBearing,
        k: &Directions,
        node: &NodeInfo,
        housing: &[String; 3],
        p: &str,
    ) {
        let c = b.damping.unwrap_or_default();
        let dirs = [
            (0, k.x, c.x, true),
            (1, k.y, c.y, true),
            (2, k.z, c.z, false),
            (3, k.rx, c.rx, false),
            (4, k.ry, c.ry, false),
        ];
        for (d, k, c, radial) in dirs {
            if k == 0.0 && c == 0.0 {
                continue;
            }
            // A point housing takes no moment: tilt stiffness acts against ground.
            let to = if d < 3 {
                housing[d].clone()
            } else {
                GROUND.into()
            };
            let output = if d < 3 { "force" } else { "moment" };
            self.origin
                .push((format!("bearings[{}]", self.out.bearings.len()), p.into()));
            self.out.bearings.push(g::Bearing {
                name: format!("{}_{}", b.name, DOF[d]),
                from: node.coords[d].clone(),
                to,
                stiffness: k,
                damping: c,
                clearance: if radial { b.clearance } else { 0.0 },
                exponent: if radial { b.exponent } else { 1.0 },
                force_output: Some(format!("{}_{output}_{}", b.name, DOF[d])),
            });
        }
    }

    fn matrix_bearing(
        &mut self,
        b: &ShaftBearing,
        m: &BearingMatrix,
        node: &NodeInfo,
        housing: &[String; 3],
        p: &str,
    ) {
        let mut ok =
            super::check::symmetric_psd(self, &format!("{p}.matrix.stiffness"), &m.stiffness, 5);
        if let Some(c) = &m.damping {
            ok &= super::check::symmetric_psd(self, &format!("{p}.matrix.damping"), c, 5);
        }
        if b.clearance != 0.0 || b.exponent != 1.0 || b.damping.is_some() {
            self.fail(
                format!("{p}.matrix"),
                "a matrix bearing is linear: clearance, exponent and per-direction damping do not apply",
            );
            ok = false;
        }
        if !ok {
            return;
        }
        let mut coords: Vec<String> = node.coords[..5].to_vec();
        let grounded = housing[0] == GROUND;
        if !grounded {
            coords.extend(housing.iter().cloned());
        }
        // Relative displacement d = B q: the node's five minus the housing's translations.
        let expand = |k5: &Vec<Vec<f64>>| -> Vec<Vec<f64>> {
            if grounded {
                return k5.clone();
            }
            let row_of = |j: usize| if j < 5 { (j, 1.0) } else { (j - 5, -1.0) };
            let mut k8 = vec![vec![0.0; 8]; 8];
            for (a, row) in k8.iter_mut().enumerate() {
                for (bb, v) in row.iter_mut().enumerate() {
                    let ((i, si), (j, sj)) = (row_of(a), row_of(bb));
                    *v = si * sj * k5[i][j];
                }
            }
            k8
        };
        self.origin.push((
            format!("matrices[{}]", self.out.matrices.len()),
            format!("{p}.matrix"),
        ));
        self.out.matrices.push(g::MatrixElement {
            name: b.name.clone(),
            coordinates: coords,
            stiffness: expand(&m.stiffness),
            damping: m.damping.as_ref().map(expand),
            mass: None,
            parameters: Vec::new(),
            loss: None,
        });
    }

    fn operating(&mut self) {
        let op = &self.file.operating;
        for (field, name) in [("input", &op.input), ("output", &op.output)] {
            let p = format!("operating.{field}");
            match name {
                Some(n) if self.file.drivetrain.shafts.iter().any(|s| &s.name == n) => {}
                Some(n) => self.fail(p, format!("unknown shaft `{n}`")),
                None => self.fail(
                    p,
                    "missing: name the shaft (drivetrain models name both ends)",
                ),
            }
        }
    }

    fn finish(mut self) -> Result<Compiled, Vec<FieldError>> {
        if !self.errors.is_empty() {
            return Err(self.errors);
        }
        let order = std::mem::take(&mut self.node_order);
        let mut nodes = Vec::new();
        for name in &order {
            let info = self.nodes[name].clone();
            for (d, (coord, m)) in info.coords.iter().zip(info.mass).enumerate() {
                let kind = if d < 3 {
                    CoordinateKind::Translational
                } else {
                    CoordinateKind::Rotational
                };
                nodes.push((coord.clone(), kind, m, info.path.clone()));
            }
        }
        // Housing and stage coordinates are already there; the shaft nodes follow.
        for (name, kind, m, path) in nodes {
            self.coordinate(&name, kind, m, &path);
        }
        self.apply_spin_signs();
        self.out.superelements = self.file.superelements.clone();
        Ok(Compiled {
            model: self.out,
            origin: self.origin,
        })
    }

    /// Count the torsion of a shaft that turns negatively about z the other way, so every
    /// shaft's speed is positive and a load torque opposes its rotation.
    fn apply_spin_signs(&mut self) {
        let mut sign: HashMap<&str, f64> = HashMap::new();
        for info in self.nodes.values() {
            let shaft = &self.file.drivetrain.shafts[info.shaft].name;
            let s = self.signs.shaft.get(shaft).copied().unwrap_or(1.0);
            if s < 0.0 {
                sign.insert(info.coords[5].as_str(), -1.0);
            }
        }
        let of = |name: &str| sign.get(name).copied().unwrap_or(1.0);
        for e in &mut self.out.matrices {
            let s: Vec<f64> = e.coordinates.iter().map(|c| of(c)).collect();
            for blk in std::iter::once(&mut e.stiffness).chain(e.damping.as_mut()) {
                for (a, row) in blk.iter_mut().enumerate() {
                    for (b, v) in row.iter_mut().enumerate() {
                        *v *= s[a] * s[b];
                    }
                }
            }
        }
        for m in &mut self.out.meshes {
            for t in m.line_of_action.iter_mut().flatten() {
                t.factor *= of(&t.coordinate);
            }
        }
    }
}
