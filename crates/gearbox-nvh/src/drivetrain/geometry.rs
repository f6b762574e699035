//! Involute gear geometry and the mesh coupling vector in 3-D.
//!
//! The contact normal `n` lies in the plane of action: `n = cos(beta_b) n_t -+ sin(beta_b) z`,
//! with `n_t = d cos(alpha_wt) t + sin(alpha_wt) e` in the transverse plane, `e` the unit
//! vector from the pinion centre towards the gear centre (external) or from the ring centre
//! towards the pinion centre (internal), `t = z x e`, and `d = +1` when the pinion drives in
//! the positive sense about z (-1 otherwise: the other flank carries the load). The mesh
//! deflection is `delta = n . (u_p + theta_p x r_p) - n . (u_g + theta_g x r_g)`, `r_*` the
//! contact point (pitch point, face-width centre) from each gear's node.

use super::format::Hand;

/// Transverse geometry of one gear pair from its normal module, angles and tooth counts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairGeometry {
    /// Transverse pressure angle at the reference circle, rad.
    pub alpha_t: f64,
    /// Base helix angle, rad.
    pub beta_b: f64,
    /// Reference (pitch) radii, m.
    pub r_p: f64,
    pub r_g: f64,
    /// Base radii, m.
    pub rb_p: f64,
    pub rb_g: f64,
    /// Centre distance of the reference circles (no profile shift), m.
    pub a0: f64,
}

/// Angles in radians; `internal`: the gear is a ring.
pub fn pair(m_n: f64, alpha_n: f64, beta: f64, z_p: u32, z_g: u32, internal: bool) -> PairGeometry {
    let alpha_t = (alpha_n.tan() / beta.cos()).atan();
    let m_t = m_n / beta.cos();
    let r_p = f64::from(z_p) * m_t / 2.0;
    let r_g = f64::from(z_g) * m_t / 2.0;
    PairGeometry {
        alpha_t,
        beta_b: (beta.tan() * alpha_t.cos()).atan(),
        r_p,
        r_g,
        rb_p: r_p * alpha_t.cos(),
        rb_g: r_g * alpha_t.cos(),
        a0: if internal { r_g - r_p } else { r_g + r_p },
    }
}

/// The coupling of one mesh: coefficients of `delta` over (x, y, z, rx, ry, rz) of the
/// pinion's and the gear's node, in global axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    pub pinion: [f64; 6],
    pub gear: [f64; 6],
    /// Working transverse pressure angle, rad.
    pub alpha_wt: f64,
    /// Contact normal (unit).
    pub normal: [f64; 3],
}

/// Where the two gears are: node centres (x, y, z) of pinion and gear.
pub struct Placement {
    pub pinion: [f64; 3],
    pub gear: [f64; 3],
    pub internal: bool,
    pub hand: Hand,
    /// +1 when the pinion drives turning positively about z, -1 otherwise.
    pub flank: f64,
}

/// The coupling vector, or why the centre distance does not allow the pair to mesh.
pub fn coupling(g: &PairGeometry, at: &Placement) -> Result<Coupling, String> {
    let (dx, dy) = (at.gear[0] - at.pinion[0], at.gear[1] - at.pinion[1]);
    let a = dx.hypot(dy);
    let cos_w = if at.internal {
        (g.rb_g - g.rb_p) / a
    } else {
        (g.rb_p + g.rb_g) / a
    };
    if !(a > 0.0 && cos_w < 1.0) {
        return Err(format!(
            "centre distance {a:.6e} m is too short for base radii {:.6e} and {:.6e} m",
            g.rb_p, g.rb_g
        ));
    }
    let alpha_wt = cos_w.acos();
    // Working pitch radius of the pinion: where the line of centres crosses the line of action.
    let rw_p = g.rb_p / cos_w;
    let e = if at.internal {
        [-dx / a, -dy / a]
    } else {
        [dx / a, dy / a]
    };
    let t = [-e[1], e[0]];
    let hand = match at.hand {
        Hand::Right => 1.0,
        Hand::Left => -1.0,
    };
    let (cb, sb) = (g.beta_b.cos(), g.beta_b.sin());
    let (ca, sa) = (alpha_wt.cos(), alpha_wt.sin());
    let d = at.flank;
    let n = [
        cb * (d * ca * t[0] + sa * e[0]),
        cb * (d * ca * t[1] + sa * e[1]),
        -d * hand * sb,
    ];
    // Contact point at the pitch point, axially midway between the two face centres.
    let zc = 0.5 * (at.pinion[2] + at.gear[2]);
    let pitch = [at.pinion[0] + rw_p * e[0], at.pinion[1] + rw_p * e[1], zc];
    let arm = |c: &[f64; 3]| [pitch[0] - c[0], pitch[1] - c[1], pitch[2] - c[2]];
    let row = |r: [f64; 3], s: f64| {
        let m = cross(r, n);
        [s * n[0], s * n[1], s * n[2], s * m[0], s * m[1], s * m[2]]
    };
    Ok(Coupling {
        pinion: row(arm(&at.pinion), 1.0),
        gear: row(arm(&at.gear), -1.0),
        alpha_wt,
        normal: n,
    })
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
