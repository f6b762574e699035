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
}

#[derive(Debug, Clone)]
pub struct Structure {
    pub names: Vec<String>,
    pub kinds: Vec<CoordinateKind>,
    pub m: DMatrix<f64>,
    /// Springs and bearings (linearised), without the meshes.
    pub k_s: DMatrix<f64>,
    /// `alpha*M + beta*K_s` plus dampers and bearing damping, without the meshes.
    pub c_s: DMatrix<f64>,
    pub meshes: Vec<MeshRow>,
}

impl Structure {
    /// Assemble a model file that has passed `validate::check` (names resolve).
    pub fn assemble(model: &ModelFile) -> Structure {
        let n = model.coordinates.len();
        let names: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
        let index = |name: &str| names.iter().position(|x| x == name);
        let mut m = DMatrix::zeros(n, n);
        for (i, c) in model.coordinates.iter().enumerate() {
            m[(i, i)] = c.mass.or(c.inertia).unwrap_or(0.0);
        }
        let mut k_s = DMatrix::zeros(n, n);
        let mut c_extra = DMatrix::zeros(n, n);
        for s in &model.springs {
            add_link(&mut k_s, index(&s.from), index(&s.to), s.stiffness);
        }
        for d in &model.dampers {
            add_link(&mut c_extra, index(&d.from), index(&d.to), d.damping);
        }
        for b in &model.bearings {
            add_link(&mut k_s, index(&b.from), index(&b.to), b.stiffness);
            add_link(&mut c_extra, index(&b.from), index(&b.to), b.damping);
        }
        let (alpha, beta) = (model.rayleigh.alpha, model.rayleigh.beta);
        let c_s = &m * alpha + &k_s * beta + c_extra;
        let meshes = model
            .meshes
            .iter()
            .map(|mesh| mesh_row(mesh, model, &index, n, beta))
            .collect();
        Structure {
            names,
            kinds: model.coordinates.iter().map(|c| c.kind).collect(),
            m,
            k_s,
            c_s,
            meshes,
        }
    }

    pub fn dof(&self) -> usize {
        self.names.len()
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
    }
}
