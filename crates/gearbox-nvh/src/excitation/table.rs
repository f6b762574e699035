//! Tabulated mesh excitation: quasi-static TE and mesh stiffness over one mesh cycle, at one or
//! several mesh loads (a load-dependent map).

use super::spline::PeriodicSpline;
use std::f64::consts::TAU;

/// One load level of a map: splines in the mesh phase `phi` (rad, period 2*pi), SI values.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshLevel {
    /// Mesh load F0 along the line of action, N.
    pub load: f64,
    /// Unloaded (geometric) transmission error `e(phi)`, m, as docs/model.md section 2 uses it.
    pub te: PeriodicSpline,
    /// Mesh stiffness `k_m(phi)`, N/m.
    pub stiffness: PeriodicSpline,
}

impl MeshLevel {
    /// Knots `phi` (rad, one mesh cycle, no repeated closing point) and SI values.
    pub fn new(load: f64, phi: &[f64], te: &[f64], stiffness: &[f64]) -> Result<MeshLevel, String> {
        Ok(MeshLevel {
            load,
            te: PeriodicSpline::new(phi, te, TAU)?,
            stiffness: PeriodicSpline::new(phi, stiffness, TAU)?,
        })
    }
}

/// Levels sorted by load. Between levels the map is linear in the load; outside the range it
/// is held at the nearest level (no extrapolation: an LTCA map says nothing beyond its loads).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshTable {
    levels: Vec<MeshLevel>,
}

impl MeshTable {
    pub fn new(levels: Vec<MeshLevel>) -> Result<MeshTable, String> {
        if levels.is_empty() {
            return Err("a mesh table needs at least one load level".into());
        }
        if levels
            .windows(2)
            .any(|w| !super::spline::gt(w[1].load, w[0].load))
        {
            return Err("load levels must increase strictly".into());
        }
        Ok(MeshTable { levels })
    }

    pub fn levels(&self) -> &[MeshLevel] {
        &self.levels
    }

    /// `(e, de/dphi, k_m, dk_m/dphi)` at mesh phase `phi` (rad) and mesh load `load` (N).
    #[inline]
    pub fn eval(&self, phi: f64, load: f64) -> [f64; 4] {
        let (i, w) = self.bracket(load);
        let a = level_eval(&self.levels[i], phi);
        if w == 0.0 {
            return a;
        }
        let b = level_eval(&self.levels[i + 1], phi);
        [0, 1, 2, 3].map(|j| a[j] + w * (b[j] - a[j]))
    }

    /// Mean mesh stiffness over the cycle at a load, N/m.
    pub fn mean_stiffness(&self, load: f64) -> f64 {
        let (i, w) = self.bracket(load);
        let a = self.levels[i].stiffness.mean();
        if w == 0.0 {
            a
        } else {
            a + w * (self.levels[i + 1].stiffness.mean() - a)
        }
    }

    /// Lower level index and weight of the next one.
    #[inline]
    fn bracket(&self, load: f64) -> (usize, f64) {
        let n = self.levels.len();
        let above = self.levels.partition_point(|l| l.load <= load);
        if above == 0 || n == 1 {
            (0, 0.0)
        } else if above == n {
            (n - 1, 0.0)
        } else {
            let (lo, hi) = (self.levels[above - 1].load, self.levels[above].load);
            (above - 1, (load - lo) / (hi - lo))
        }
    }
}

#[inline]
fn level_eval(l: &MeshLevel, phi: f64) -> [f64; 4] {
    let (e, de) = l.te.eval(phi);
    let (k, dk) = l.stiffness.eval(phi);
    [e, de, k, dk]
}
