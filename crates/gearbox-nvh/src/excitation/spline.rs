//! Periodic cubic spline: C2-continuous interpolation of samples of a periodic function, with
//! its derivative. Coefficients are computed once; evaluation is a binary search and a cubic,
//! without allocation, so it can sit in an integrator's right-hand side.
//!
//! Written here because no maintained Rust crate offers periodic (cyclic) end conditions; the
//! cyclic tridiagonal system is solved by the Sherman-Morrison correction of the Thomas
//! algorithm (O(n)).

/// `s(x) = y_i + b_i t + c_i t^2 + d_i t^3`, `t = x - x_i` on `[x_i, x_{i+1})`, period `period`.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    period: f64,
    /// `1 / spacing` when the knots are equally spaced (interval found by one division
    /// instead of a binary search: this sits in the solver's right-hand side).
    uniform: Option<f64>,
}

impl PeriodicSpline {
    /// Knots `x` strictly increasing with `x[n-1] < x[0] + period`, values `y` (same length,
    /// at least 3). The closing point `x[0] + period` must not be repeated.
    pub fn new(x: &[f64], y: &[f64], period: f64) -> Result<PeriodicSpline, String> {
        let n = x.len();
        if n < 3 || y.len() != n {
            return Err(format!(
                "need at least 3 knots and as many values ({n} knots, {} values)",
                y.len()
            ));
        }
        if !gt(period, 0.0) || x.windows(2).any(|w| !gt(w[1], w[0])) || !gt(x[0] + period, x[n - 1])
        {
            return Err("knots must increase strictly within one period".into());
        }
        let h: Vec<f64> = (0..n).map(|i| knot(x, period, i + 1) - x[i]).collect();
        let slope = |i: usize| (y[(i + 1) % n] - y[i]) / h[i];
        let prev = |i: usize| (i + n - 1) % n;
        // Second derivatives M_i of the cyclic system
        // h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (slope_i - slope_{i-1}).
        let sub: Vec<f64> = (0..n).map(|i| h[prev(i)]).collect();
        let diag: Vec<f64> = (0..n).map(|i| 2.0 * (h[prev(i)] + h[i])).collect();
        let sup: Vec<f64> = h.clone();
        let rhs: Vec<f64> = (0..n).map(|i| 6.0 * (slope(i) - slope(prev(i)))).collect();
        let m = solve_cyclic(&sub, &diag, &sup, &rhs);
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        for i in 0..n {
            let m1 = m[(i + 1) % n];
            b[i] = slope(i) - h[i] * (2.0 * m[i] + m1) / 6.0;
            c[i] = m[i] / 2.0;
            d[i] = (m1 - m[i]) / (6.0 * h[i]);
        }
        let spacing = period / n as f64;
        let uniform = h
            .iter()
            .all(|hi| (hi - spacing).abs() <= 1e-9 * spacing)
            .then_some(1.0 / spacing);
        Ok(PeriodicSpline {
            x: x.to_vec(),
            y: y.to_vec(),
            b,
            c,
            d,
            period,
            uniform,
        })
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    pub fn values(&self) -> &[f64] {
        &self.y
    }

    /// Value and first derivative at any `x` (wrapped into the period).
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let x0 = self.x[0];
        let r = x - x0;
        let u = x0 + r - self.period * (r / self.period).floor();
        let n = self.x.len();
        let i = match self.uniform {
            Some(inv) => (((u - x0) * inv) as usize).min(n - 1),
            None => self.x.partition_point(|&k| k <= u).saturating_sub(1),
        };
        let t = u - self.x[i];
        let (b, c, d) = (self.b[i], self.c[i], self.d[i]);
        (
            self.y[i] + t * (b + t * (c + t * d)),
            b + t * (2.0 * c + 3.0 * t * d),
        )
    }

    /// Bound on `|d^n s / dx^n|` over the period, n = 1..=3 (0 beyond: the third derivative
    /// is piecewise constant). With a rate `x'`, streaming the spline by input interpolation of
    /// order `p <= 2` over a step `dt` errs by at most `bound(p + 1) (x' dt)^(p + 1) / (p + 1)!`.
    pub fn derivative_bound(&self, n: u32) -> f64 {
        let n_int = self.x.len();
        let mut m = 0.0f64;
        for i in 0..n_int {
            let h = knot(&self.x, self.period, i + 1) - self.x[i];
            let (b, c, d) = (self.b[i], self.c[i], self.d[i]);
            m = m.max(match n {
                1 => {
                    // |b + 2ct + 3dt^2| peaks at an end or at the vertex t = -c/(3d).
                    let f = |t: f64| (b + t * (2.0 * c + 3.0 * d * t)).abs();
                    let v = if d != 0.0 {
                        (-c / (3.0 * d)).clamp(0.0, h)
                    } else {
                        0.0
                    };
                    f(0.0).max(f(h)).max(f(v))
                }
                2 => (2.0 * c).abs().max((2.0 * c + 6.0 * d * h).abs()),
                3 => (6.0 * d).abs(),
                _ => 0.0,
            });
        }
        m
    }

    /// Mean over one period (exact integral of the cubic pieces).
    pub fn mean(&self) -> f64 {
        let n = self.x.len();
        let mut s = 0.0;
        for i in 0..n {
            let h = knot(&self.x, self.period, i + 1) - self.x[i];
            s += h
                * (self.y[i] + h * (self.b[i] / 2.0 + h * (self.c[i] / 3.0 + h * self.d[i] / 4.0)));
        }
        s / self.period
    }
}

/// `a > b`, false when either is NaN (so a NaN never passes an ordering check).
pub(crate) fn gt(a: f64, b: f64) -> bool {
    a.partial_cmp(&b) == Some(std::cmp::Ordering::Greater)
}

fn knot(x: &[f64], period: f64, i: usize) -> f64 {
    if i == x.len() {
        x[0] + period
    } else {
        x[i]
    }
}

/// Solve the cyclic tridiagonal system with `sub[0]` in the top-right and `sup[n-1]` in the
/// bottom-left corner (diagonally dominant here, so no pivoting is needed).
fn solve_cyclic(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    let (alpha, beta) = (sup[n - 1], sub[0]);
    let gamma = -diag[0];
    let mut bb = diag.to_vec();
    bb[0] -= gamma;
    bb[n - 1] -= alpha * beta / gamma;
    let x = thomas(sub, &bb, sup, rhs);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = alpha;
    let z = thomas(sub, &bb, sup, &u);
    let fact = (x[0] + beta * x[n - 1] / gamma) / (1.0 + z[0] + beta * z[n - 1] / gamma);
    x.iter().zip(&z).map(|(xi, zi)| xi - fact * zi).collect()
}

/// Tridiagonal solve; `sub[0]` and `sup[n-1]` are ignored.
fn thomas(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = diag.len();
    let mut cp = vec![0.0; n];
    let mut dp = vec![0.0; n];
    cp[0] = sup[0] / diag[0];
    dp[0] = rhs[0] / diag[0];
    for i in 1..n {
        let den = diag[i] - sub[i] * cp[i - 1];
        cp[i] = sup[i] / den;
        dp[i] = (rhs[i] - sub[i] * dp[i - 1]) / den;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dp[i] - cp[i] * x[i + 1];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_data_gives_a_constant() {
        let x = [0.0, 0.7, 1.9, 4.0];
        let s = PeriodicSpline::new(&x, &[2.5; 4], 6.0).unwrap();
        for k in 0..50 {
            let (v, dv) = s.eval(-7.0 + 0.37 * f64::from(k));
            assert!((v - 2.5).abs() < 1e-13 && dv.abs() < 1e-13);
        }
    }

    #[test]
    fn interpolates_the_knots_and_wraps() {
        let x = [0.1, 0.5, 1.2, 2.0, 2.8];
        let y = [1.0, -2.0, 0.5, 3.0, 0.0];
        let s = PeriodicSpline::new(&x, &y, 3.0).unwrap();
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.eval(*xi).0 - yi).abs() < 1e-12);
            assert!((s.eval(*xi + 3.0 * 4.0).0 - yi).abs() < 1e-11);
        }
        // C1 at the wrap point.
        let (l, dl) = s.eval(0.1 + 3.0 - 1e-9);
        let (r, dr) = s.eval(0.1 + 1e-9);
        assert!((l - r).abs() < 1e-7 && (dl - dr).abs() < 1e-6);
    }
}
