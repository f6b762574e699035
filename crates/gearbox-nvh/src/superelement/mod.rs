//! Reduced FE superelements brought in from FE codes (Craig-Bampton or another component mode
//! synthesis done in Nastran, OptiStruct, Abaqus, ANSYS, COMSOL, code_aster, ...): the readers of
//! the two exchange formats, Matrix Market ([`mtx`]) and Nastran DMIG cards ([`dmig`]), the DOF
//! map that names each row ([`dofmap`]), and the checks every imported set of matrices passes
//! before it may enter a model ([`Matrices::check`]).
//!
//! A DOF is a component 1-6 of a grid point (an interface DOF kept at a bearing seat, mount or
//! force input) or a scalar point, component 0 (a modal coordinate of the fixed-interface modes).

pub mod attach;
pub mod dmig;
pub mod dofmap;
pub mod mtx;

use nalgebra::DMatrix;
use std::fmt;

/// The most DOFs a superelement may have (interface plus modal): its matrices are held dense.
pub const MAX_DOFS: usize = 5000;

/// One row of a superelement's matrices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Dof {
    /// Grid or scalar point id.
    pub node: u64,
    /// 1-6 (x, y, z, rx, ry, rz) at a grid point, 0 at a scalar point.
    pub component: u8,
}

impl fmt::Display for Dof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.component == 0 {
            write!(f, "scalar point {}", self.node)
        } else {
            write!(f, "grid {} component {}", self.node, self.component)
        }
    }
}

/// Why a file was refused: the file, the line when one is to blame, and the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    pub source: String,
    pub line: Option<usize>,
    pub reason: String,
}

impl ReadError {
    pub fn new(source: &str, line: Option<usize>, reason: impl Into<String>) -> ReadError {
        ReadError {
            source: source.into(),
            line,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}, line {l}: {}", self.source, self.reason),
            None => write!(f, "{}: {}", self.source, self.reason),
        }
    }
}

impl std::error::Error for ReadError {}

/// A superelement's matrices over its DOFs, in the DOF map's order (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    pub dofs: Vec<Dof>,
    pub mass: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    pub damping: Option<DMatrix<f64>>,
}

/// Relative size of an asymmetry or a negative eigenvalue that is taken as rounding in the FE
/// code's output (punch files print 8 to 16 digits).
const ROUNDING: f64 = 1e-9;

impl Matrices {
    /// Sizes against the DOF map, finite values, symmetry, and positive semi-definite mass,
    /// stiffness and damping (a superelement's rigid-body modes give zero stiffness
    /// eigenvalues; a mass with a negative eigenvalue is not a mass). Every problem found.
    pub fn check(&self) -> Result<(), Vec<String>> {
        let n = self.dofs.len();
        let mut problems = Vec::new();
        if n == 0 {
            problems.push("the DOF map lists no DOF".to_string());
        }
        if n > MAX_DOFS {
            problems.push(format!(
                "{n} DOFs, more than the {MAX_DOFS} a superelement may have"
            ));
        }
        let mut named: Vec<(&str, &DMatrix<f64>)> =
            vec![("mass", &self.mass), ("stiffness", &self.stiffness)];
        if let Some(c) = &self.damping {
            named.push(("damping", c));
        }
        for (what, m) in named {
            if m.nrows() != n || m.ncols() != n {
                problems.push(format!(
                    "the {what} matrix is {}x{}, the DOF map lists {n} DOFs",
                    m.nrows(),
                    m.ncols()
                ));
                continue;
            }
            if let Err(p) = symmetric_semi_definite(m, &self.dofs) {
                problems.push(format!("the {what} matrix {p}"));
            }
        }
        if problems.is_empty() && self.mass.iter().all(|&v| v == 0.0) {
            problems.push("the mass matrix is zero".into());
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }
}

/// Finite, symmetric to rounding, and without an eigenvalue below minus rounding.
fn symmetric_semi_definite(m: &DMatrix<f64>, dofs: &[Dof]) -> Result<(), String> {
    if let Some(k) = m.iter().position(|v| !v.is_finite()) {
        let (i, j) = (k % m.nrows(), k / m.nrows());
        return Err(format!(
            "has a non-finite entry at ({}, {})",
            dofs[i], dofs[j]
        ));
    }
    let scale = m.amax();
    for j in 0..m.ncols() {
        for i in 0..j {
            if (m[(i, j)] - m[(j, i)]).abs() > ROUNDING * scale {
                return Err(format!(
                    "is not symmetric: ({}, {}) is {:e} but ({}, {}) is {:e}",
                    dofs[i],
                    dofs[j],
                    m[(i, j)],
                    dofs[j],
                    dofs[i],
                    m[(j, i)]
                ));
            }
        }
    }
    if scale == 0.0 {
        return Ok(());
    }
    let sym = (m + m.transpose()) * 0.5;
    // Every eigenvalue is within the largest row sum: the allowance's scale.
    let bound = (0..sym.nrows())
        .map(|i| sym.row(i).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    if let Some((min, v)) = crate::linalg::negative_eigenvalue(&sym, ROUNDING * bound) {
        return Err(format!(
            "is not positive semi-definite: eigenvalue {min:e} (eigenvalues reach {bound:e} at most), its vector largest at {}",
            dofs[v.iamax()]
        ));
    }
    Ok(())
}
