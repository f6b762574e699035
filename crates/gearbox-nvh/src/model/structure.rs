//! Assembly of the model file into matrices: `M`, the structure without meshes `K_s`, `C_s`,
//! and one line-of-action row `G` per mesh.

use super::format::*;
use nalgebra::{DMatrix, DVector};

/// A mesh reduced to what the dynamics needs.
#[derive(Debug, Clone)]
pub struct MeshRow {
    /// Projection on the line of action: `delta = g . q`.
    pub g: DVector<f64>,
    pub k_mean: f64,
    /// Mesh damping c_m (explicit, or `beta * k_mean`).
    pub c_mesh: f64,
    pub pinion_teeth: u32,
    pub gear_teeth: u32,
    /// Index of the pinion coordinate.
    pub pinion: usize,
    pub gear: usize,
    /// The pinion coordinate is the speed-held input (then `pinion` is not an index of the
    /// equations).
    pub pinion_held: bool,
}

#[derive(Debug, Clone)]
pub struct Structure {
    /// Coordinates of the equations: the model's, without the input coordinate when a speed
    /// drive holds it (see `held`).
    pub names: Vec<String>,
    pub kinds: Vec<CoordinateKind>,
    pub m: DMatrix<f64>,
    /// Springs and bearings (linearised), without the meshes.
    pub k_s: DMatrix<f64>,
    /// `alpha*M + beta*K_s` plus dampers and bearing damping, without the meshes.
    pub c_s: DMatrix<f64>,
    /// Structural (hysteretic) damping of the frequency domain, `sum eta_e K_e` over the
    /// matrix elements with a loss factor: the dynamic stiffness is
    /// `K + i (H + w C) - w^2 M`.
    pub h_s: DMatrix<f64>,
    /// The transient's causal stand-in for `h_s`: each such element's Rayleigh equivalent
    /// (`zeta = eta / 2` at the ends of its band), added to `c_s` there.
    pub c_loss: DMatrix<f64>,
    pub meshes: Vec<MeshRow>,
    /// The rigid rotation per radian of the input, per coordinate of `names`.
    pub ratio: Vec<f64>,
    /// The rotational input coordinate (index into `names`), unless held.
    pub input: Option<usize>,
    /// The coordinate carrying the load torque (index into `names`).
    pub output: Option<usize>,
    /// The train turns freely: its rigid rotation is a mode of `k_total` (torque drive).
    pub free_rotation: bool,
    /// Name of the input coordinate a speed drive holds: it turns exactly with the speed
    /// input, so it is not a coordinate of the equations; the others are measured from the
    /// rigid rotation it imposes.
    pub held: Option<String>,
}

impl Structure {
    /// Assemble a model file that has passed `validate::check` (names resolve).
    pub fn assemble(model: &ModelFile) -> Structure {
        Self::assemble_checked(model).0
    }

    /// Assemble, with the problems of the ratio chain (`kinematics::solve`).
    pub fn assemble_checked(model: &ModelFile) -> (Structure, Vec<super::FieldError>) {
        let n = model.coordinates.len();
        let names: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
        let index = |name: &str| names.iter().position(|x| x == name);
        let mut m = DMatrix::zeros(n, n);
        for (i, c) in model.coordinates.iter().enumerate() {
            m[(i, i)] = c.mass.or(c.inertia).unwrap_or(0.0);
        }
        let mut k_s = DMatrix::zeros(n, n);
        let mut c_extra = DMatrix::zeros(n, n);
        let mut h_s = DMatrix::zeros(n, n);
        let mut c_loss = DMatrix::zeros(n, n);
        for s in &model.springs {
            add_spider_or_link(&mut k_s, model, &index, &s.from, &s.to, s.stiffness);
        }
        for d in &model.dampers {
            add_spider_or_link(&mut c_extra, model, &index, &d.from, &d.to, d.damping);
        }
        for b in &model.bearings {
            add_spider_or_link(&mut k_s, model, &index, &b.from, &b.to, b.stiffness);
            add_spider_or_link(&mut c_extra, model, &index, &b.from, &b.to, b.damping);
        }
        for e in &model.matrices {
            let idx: Vec<Option<usize>> = e.coordinates.iter().map(|c| index(c)).collect();
            add_block(&mut k_s, &idx, &e.stiffness);
            if let Some(d) = &e.damping {
                add_block(&mut c_extra, &idx, d);
            }
            if let Some(mb) = &e.mass {
                add_block(&mut m, &idx, mb);
            }
            if let Some(loss) = &e.loss {
                let (alpha, beta) = loss.rayleigh();
                let scaled = |a: &[Vec<f64>], f: f64| -> Vec<Vec<f64>> {
                    a.iter()
                        .map(|r| r.iter().map(|x| x * f).collect())
                        .collect()
                };
                add_block(&mut h_s, &idx, &scaled(&e.stiffness, loss.eta));
                add_block(&mut c_loss, &idx, &scaled(&e.stiffness, beta));
                if let Some(mb) = &e.mass {
                    add_block(&mut c_loss, &idx, &scaled(mb, alpha));
                }
            }
        }
        let kinds: Vec<CoordinateKind> = model.coordinates.iter().map(|c| c.kind).collect();
        let beta = model.rayleigh.beta;
        let meshes: Vec<MeshRow> = model
            .meshes
            .iter()
            .map(|mesh| mesh_row(mesh, model, &index, n, beta))
            .collect();
        let mut k_total = k_s.clone();
        for mesh in &meshes {
            k_total += &mesh.g * mesh.g.transpose() * mesh.k_mean;
        }
        let (kin, errors) = super::kinematics::solve(model, &kinds, &k_total, &meshes);
        // Mass-proportional damping acts on the deformation only: the rigid rotation of a
        // freely turning train is projected out of `alpha*M` (no drag on the free rotation).
        let r = DVector::from_vec(kin.ratio.clone());
        let mut m_elastic = m.clone();
        if kin.free && model.operating.drive == Drive::Torque {
            let mr = &m * &r;
            let rmr = r.dot(&mr);
            if rmr > 0.0 {
                m_elastic -= &mr * mr.transpose() / rmr;
            }
        }
        let c_s = &m_elastic * model.rayleigh.alpha + &k_s * beta + c_extra;
        let mut s = Structure {
            names,
            kinds,
            m,
            k_s,
            c_s,
            h_s,
            c_loss,
            meshes,
            ratio: kin.ratio.clone(),
            input: kin.input,
            output: kin.output,
            free_rotation: kin.free,
            held: None,
        };
        if kin.free && model.operating.drive == Drive::Speed {
            if let Some(i) = kin.input {
                s.hold(i);
            }
        }
        (s, errors)
    }

    /// Remove coordinate `i` (the speed-held input) from the equations.
    fn hold(&mut self, i: usize) {
        let keep: Vec<usize> = (0..self.dof()).filter(|&j| j != i).collect();
        let sub = |a: &DMatrix<f64>| {
            DMatrix::from_fn(keep.len(), keep.len(), |r, c| a[(keep[r], keep[c])])
        };
        self.m = sub(&self.m);
        self.k_s = sub(&self.k_s);
        self.c_s = sub(&self.c_s);
        self.h_s = sub(&self.h_s);
        self.c_loss = sub(&self.c_loss);
        let shift = |j: usize| if j > i { j - 1 } else { j };
        for mesh in &mut self.meshes {
            mesh.g = DVector::from_fn(keep.len(), |r, _| mesh.g[keep[r]]);
            mesh.pinion_held = mesh.pinion == i;
            mesh.pinion = shift(mesh.pinion);
            mesh.gear = shift(mesh.gear);
        }
        self.held = Some(self.names.remove(i));
        self.kinds.remove(i);
        self.ratio.remove(i);
        self.input = None;
        self.output = self.output.filter(|&o| o != i).map(shift);
    }

    /// The linear model at the static operating point of the file's operating values: every
    /// nonlinear bearing (clearance, `F = k d^n`) at its tangent stiffness there, so an open
    /// clearance carries nothing and a loaded Hertzian contact is as stiff as its load makes
    /// it (what the transient sees for small vibration about that point).
    pub fn linearized(model: &ModelFile) -> Structure {
        let mut s = Self::assemble(model);
        let contacts = s.contacts(model);
        if contacts.is_empty() {
            return s;
        }
        let Some(q) = s.operating_point(model) else {
            return s;
        };
        for (c, b) in contacts
            .iter()
            .zip(model.bearings.iter().filter(|b| !b.is_linear()))
        {
            let (_, tangent) = c.law(c.deflection(q.as_slice()));
            c.add_tangent(&mut s.k_s, tangent - b.stiffness);
        }
        s
    }

    /// The nonlinear bearings as contacts on the coordinates of the equations.
    pub fn contacts(&self, model: &ModelFile) -> Vec<super::statics::Contact> {
        model
            .bearings
            .iter()
            .filter(|b| !b.is_linear())
            .map(|b| super::statics::Contact {
                w: self.link_terms(model, &b.from, &b.to),
                k: b.stiffness,
                clearance: b.clearance,
                exponent: b.exponent,
            })
            .collect()
    }

    /// The external static load: the mesh load pair of the first mesh, each mesh's mean TE
    /// (as `k_mean e` along its row), the drive torque on the input and the load torque on
    /// the output.
    pub fn static_load(&self, model: &ModelFile) -> DVector<f64> {
        let op = &model.operating;
        let mut f = DVector::zeros(self.dof());
        for (j, (row, mesh)) in self.meshes.iter().zip(&model.meshes).enumerate() {
            let load = if j == 0 { op.mesh_load } else { 0.0 };
            f += &row.g * (load + row.k_mean * mesh.transmission_error.mean);
        }
        if op.drive == Drive::Torque {
            if let Some(i) = self.input {
                f[i] += op.drive_torque;
            }
        }
        if super::params::has_load_torque(model) {
            if let Some(o) = self.output {
                f[o] -= op.load_torque;
            }
        }
        f
    }

    /// `M r` of a freely turning torque-driven train (the rigid rotation's momentum row).
    pub fn rigid_momentum(&self, model: &ModelFile) -> Option<DVector<f64>> {
        (model.operating.drive == Drive::Torque && self.free_rotation)
            .then(|| &self.m * DVector::from_vec(self.ratio.clone()))
    }

    /// Static deformation under [`Self::static_load`] (meshes at their mean stiffness,
    /// nonlinear bearings at their force law). `None` when it does not exist.
    pub fn operating_point(&self, model: &ModelFile) -> Option<DVector<f64>> {
        let mut k = self.k_total();
        let contacts = self.contacts(model);
        for (c, b) in contacts
            .iter()
            .zip(model.bearings.iter().filter(|b| !b.is_linear()))
        {
            c.add_tangent(&mut k, -b.stiffness);
        }
        let rigid = self.rigid_momentum(model);
        super::statics::equilibrium(&k, &self.static_load(model), rigid.as_ref(), &contacts)
    }

    pub fn dof(&self) -> usize {
        self.names.len()
    }

    /// [`link_terms`] over this structure's coordinates.
    pub fn link_terms(&self, model: &ModelFile, from: &str, to: &str) -> Vec<(usize, f64)> {
        link_terms(model, &|n: &str| self.index_of(n), from, to)
    }

    /// Stiffness with every mesh at its mean stiffness (the linear whine model).
    pub fn k_total(&self) -> DMatrix<f64> {
        let mut k = self.k_s.clone();
        for mesh in &self.meshes {
            k += &mesh.g * mesh.g.transpose() * mesh.k_mean;
        }
        k
    }

    /// Damping with the mesh damping of every mesh.
    pub fn c_total(&self) -> DMatrix<f64> {
        let mut c = self.c_s.clone();
        for mesh in &self.meshes {
            c += &mesh.g * mesh.g.transpose() * mesh.c_mesh;
        }
        c
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|x| x == name)
    }
}

/// A spring, damper or bearing between coordinates ([`add_link`]), or with an output point at
/// an end: `value g g^T`, `g` the terms of [`link_terms`].
fn add_spider_or_link(
    k: &mut DMatrix<f64>,
    model: &ModelFile,
    index: &dyn Fn(&str) -> Option<usize>,
    from: &str,
    to: &str,
    value: f64,
) {
    let is_point = |n: &str| model.points.iter().any(|p| p.name == n);
    if !is_point(from) && !is_point(to) {
        return add_link(k, index(from), index(to), value);
    }
    for (i, gi) in link_terms(model, index, from, to) {
        for (j, gj) in link_terms(model, index, from, to) {
            k[(i, j)] += value * gi * gj;
        }
    }
}

/// The terms of the relative displacement `from - to` over the coordinates: a coordinate, an
/// output point's terms (a spider: the weighted mean of several DOFs), or ground (nothing).
pub fn link_terms(
    model: &ModelFile,
    index: &dyn Fn(&str) -> Option<usize>,
    from: &str,
    to: &str,
) -> Vec<(usize, f64)> {
    let ends = [
        Projection {
            coordinate: from.to_string(),
            factor: 1.0,
        },
        Projection {
            coordinate: to.to_string(),
            factor: -1.0,
        },
    ];
    let mut out: Vec<(usize, f64)> = Vec::new();
    for (c, f) in model.expand_terms(&ends) {
        if let Some(i) = index(&c) {
            match out.iter_mut().find(|(j, _)| *j == i) {
                Some((_, g)) => *g += f,
                None => out.push((i, f)),
            }
        }
    }
    out
}

fn add_link(k: &mut DMatrix<f64>, a: Option<usize>, b: Option<usize>, value: f64) {
    if let Some(i) = a {
        k[(i, i)] += value;
    }
    if let Some(j) = b {
        k[(j, j)] += value;
    }
    if let (Some(i), Some(j)) = (a, b) {
        k[(i, j)] -= value;
        k[(j, i)] -= value;
    }
}

fn mesh_row(
    mesh: &Mesh,
    model: &ModelFile,
    index: &dyn Fn(&str) -> Option<usize>,
    n: usize,
    beta: f64,
) -> MeshRow {
    let mut g = DVector::zeros(n);
    let pinion = index(&mesh.pinion.coordinate).unwrap_or(0);
    let gear = index(&mesh.gear.coordinate).unwrap_or(0);
    match &mesh.line_of_action {
        Some(terms) => {
            for t in terms {
                if let Some(i) = index(&t.coordinate) {
                    g[i] += t.factor;
                }
            }
        }
        None => {
            let factor = |side: &GearSide, i: usize| match model.coordinates[i].kind {
                CoordinateKind::Translational => 1.0,
                CoordinateKind::Rotational => side.base_radius.unwrap_or(0.0),
                // Refused by validation: a mesh acts at interface DOFs.
                CoordinateKind::Modal => 0.0,
            };
            g[pinion] += factor(&mesh.pinion, pinion);
            g[gear] -= factor(&mesh.gear, gear);
        }
    }
    MeshRow {
        g,
        k_mean: mesh.k_mean,
        c_mesh: mesh.damping.unwrap_or(beta * mesh.k_mean),
        pinion_teeth: mesh.pinion.teeth,
        gear_teeth: mesh.gear.teeth,
        pinion,
        gear,
        pinion_held: false,
    }
}

/// Add a square block over the coordinates `idx` (`None` = ground: dropped).
fn add_block(k: &mut DMatrix<f64>, idx: &[Option<usize>], block: &[Vec<f64>]) {
    for (a, row) in block.iter().enumerate() {
        for (b, &v) in row.iter().enumerate() {
            if let (Some(Some(i)), Some(Some(j))) = (idx.get(a), idx.get(b)) {
                k[(*i, *j)] += v;
            }
        }
    }
}
