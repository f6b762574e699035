//! Adaptive one-step integrators with dense output, behind one enum so the driver (and the
//! event location on the dense output) is shared. Both are FSAL: `f0` holds `f(t, y)` at the
//! step start.

pub mod dop853;
pub mod exponential;
pub mod implicit;

use super::system::System;
use super::Method;

// One stepper per simulator: the size difference costs nothing worth a Box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Stepper {
    Dop853(dop853::Dop853),
    TrBdf2(implicit::TrBdf2),
}

/// Outcome of an attempted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attempt {
    /// Weighted RMS error norm (accept when <= 1).
    Error(f64),
    /// The implicit stages did not converge.
    NoConvergence,
}

impl Stepper {
    pub fn new(method: Method, sys: &System) -> Stepper {
        let l = &sys.layout;
        match method {
            // The exponential method has its own driver; it keeps `f0` here.
            Method::Explicit | Method::Exponential => Stepper::Dop853(dop853::Dop853::new(l.len)),
            Method::Implicit => Stepper::TrBdf2(implicit::TrBdf2::new(l.len, l.n_err)),
        }
    }

    /// Order of the error estimate (for step-size control).
    pub fn error_order(&self) -> f64 {
        match self {
            Stepper::Dop853(_) => 8.0,
            Stepper::TrBdf2(_) => 3.0,
        }
    }

    pub fn f0_mut(&mut self) -> &mut [f64] {
        match self {
            Stepper::Dop853(s) => s.f0_mut(),
            Stepper::TrBdf2(s) => s.f0_mut(),
        }
    }

    pub fn f0(&self) -> &[f64] {
        match self {
            Stepper::Dop853(s) => s.f0(),
            Stepper::TrBdf2(s) => s.f0(),
        }
    }

    pub fn y_new(&self) -> &[f64] {
        match self {
            Stepper::Dop853(s) => s.y_new(),
            Stepper::TrBdf2(s) => s.y_new(),
        }
    }

    pub fn f_new(&self) -> &[f64] {
        match self {
            Stepper::Dop853(s) => s.f_new(),
            Stepper::TrBdf2(s) => s.f_new(),
        }
    }

    pub fn attempt(&mut self, sys: &System, t: f64, y: &[f64], h: f64) -> Attempt {
        match self {
            Stepper::Dop853(s) => Attempt::Error(s.attempt(sys, t, y, h)),
            Stepper::TrBdf2(s) => {
                if !s.attempt(sys, t, y, h) {
                    return Attempt::NoConvergence;
                }
                Attempt::Error(error_norm(sys, y, s.y_new(), s.err()))
            }
        }
    }

    /// Make the dense output of the attempted step available (before `accept`).
    pub fn prepare_dense(&mut self, sys: &System, t: f64, y: &[f64], h: f64) {
        if let Stepper::Dop853(s) = self {
            s.prepare_dense(sys, t, y, h);
        }
    }

    pub fn dense(&self, theta: f64, out: &mut [f64]) {
        match self {
            Stepper::Dop853(s) => s.dense(theta, out),
            Stepper::TrBdf2(s) => s.dense(theta, out),
        }
    }

    /// The right-hand side changed discontinuously (contact mode, inputs).
    pub fn invalidate(&mut self) {
        if let Stepper::TrBdf2(s) = self {
            s.invalidate();
        }
    }

    pub fn accept(&mut self) {
        match self {
            Stepper::Dop853(s) => s.accept(),
            Stepper::TrBdf2(s) => s.accept(),
        }
    }
}

/// Weighted RMS norm of the error over the controlled components; non-finite candidates give
/// infinity (the step is rejected and shrunk).
fn error_norm(sys: &System, y: &[f64], ynew: &[f64], err: &[f64]) -> f64 {
    let n = sys.layout.n_err;
    let mut s = 0.0;
    let mut finite = true;
    for i in 0..n {
        let sc = sys.atol[i] + sys.rtol[i] * y[i].abs().max(ynew[i].abs());
        let r = err[i] / sc;
        s += r * r;
    }
    for v in &ynew[n..] {
        finite &= v.is_finite();
    }
    let v = (s / n.max(1) as f64).sqrt();
    if v.is_finite() && finite {
        v
    } else {
        f64::INFINITY
    }
}

/// PI step-size controller (Hairer & Wanner's `dopri5` constants, Gustafsson's idea).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    pub err_old: f64,
}

impl Default for Controller {
    fn default() -> Self {
        Controller { err_old: 1e-4 }
    }
}

impl Controller {
    /// New step size after a step of size `h` with error `err`; `accepted` says whether the
    /// step passes.
    pub fn propose(&mut self, h: f64, err: f64, order: f64, accepted: bool) -> f64 {
        const SAFE: f64 = 0.9;
        // Hairer's stabilisation is tuned for the 5th-order pair; DOP853 and TR-BDF2 run without.
        let beta = if order == 5.0 { 0.04 } else { 0.0 };
        let expo = 1.0 / order - 0.75 * beta;
        let fac11 = err.max(1e-300).powf(expo);
        if accepted {
            let fac = (fac11 / self.err_old.powf(beta)) / SAFE;
            let fac = fac.clamp(0.1, 5.0);
            self.err_old = err.max(1e-4);
            h / fac
        } else {
            h / (fac11 / SAFE).clamp(1.0, 5.0)
        }
    }
}
