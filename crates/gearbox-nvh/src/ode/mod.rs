//! Solvers for `y' = f(t, y)` with root functions, apart from any gearbox model: a system is
//! anything that implements [`OdeSystem`]; the adaptive one-step integrators ([`dop853`],
//! [`trbdf2`]) own their buffers and sit behind [`Stepper`]; [`Solver`] is the resumable
//! driver whose [`Solver::step`] says why it stopped (an internal step, a root found, the stop
//! time reached), in the manner of diffsol, which maps directly onto `fmi2DoStep`. The
//! transient gearbox model ([`crate::transient`]) is one such system; the reference problems
//! in `tests/ode_reference.rs` are others. [`exponential`] is the exact propagator of linear
//! time-invariant systems.

pub mod dop853;
pub mod events;
pub mod exponential;
pub mod trbdf2;

use serde::{Deserialize, Serialize};
use std::fmt;

/// A first-order system with error weights and root functions (contact boundaries).
pub trait OdeSystem {
    /// Dimension of the state vector.
    fn dim(&self) -> usize;
    /// The first `n_err()` components are under error control; the rest are quadratures of
    /// them (work integrals) that the right-hand side does not read.
    fn n_err(&self) -> usize {
        self.dim()
    }
    /// Absolute and relative tolerance per component (at least `n_err()` of each).
    fn atol(&self) -> &[f64];
    fn rtol(&self) -> &[f64];
    /// `dy = f(t, y)`; must not allocate.
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]);
    /// Number of root functions.
    fn n_roots(&self) -> usize {
        0
    }
    /// Value of root function `i`; an event is a change of its sign (`> 0` or not).
    fn root(&self, _i: usize, _t: f64, _y: &[f64]) -> f64 {
        1.0
    }
}

/// The integration methods of the solvers, with their FMU codes (`sol_method`) and model-file
/// names (`solver.method`: `explicit`, `implicit`, `exponential`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Explicit embedded Runge-Kutta pair: DOP853 (8th order, 5th/3rd-order error estimate,
    /// 7th-order dense output).
    #[default]
    Explicit,
    /// A-stable (L-stable) implicit TR-BDF2 for stiff models; cubic Hermite dense output.
    Implicit,
    /// Exponential integrator for linear time-invariant models (no backlash, constant mesh
    /// stiffness, linear bearings, speed-driven): the structure's dynamics is exact, the
    /// excitation is sampled at six Gauss nodes per step of `max_step` (local error O(h^13));
    /// `rtol`/`atol` are not used. Refused for other models.
    Exponential,
}

impl Method {
    /// Every method, in the order of their codes.
    pub const ALL: [Method; 3] = [Method::Explicit, Method::Implicit, Method::Exponential];

    /// The FMU parameter `sol_method`'s value.
    pub fn code(self) -> i32 {
        match self {
            Method::Explicit => 0,
            Method::Implicit => 1,
            Method::Exponential => 2,
        }
    }

    pub fn from_code(code: i64) -> Option<Method> {
        Method::ALL
            .into_iter()
            .find(|m| i64::from(m.code()) == code)
    }
}

/// Solver controls: the model file's `solver` section, the FMU parameters `sol_method`,
/// `sol_rtol`, `sol_atol`, `sol_max_step`, the CLI's `--method`, `--rtol`, `--atol`,
/// `--max-step`. Defaults and valid ranges are stated here and nowhere else.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOptions {
    #[serde(default)]
    pub method: Method,
    /// Relative tolerance, in (0, [`SolverOptions::RTOL_MAX`]).
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance on displacements (m; rotations count through their base radius) and
    /// velocities (m/s), > 0.
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// Largest internal step, s, > 0 (the exponential method's step).
    #[serde(default = "default_max_step")]
    pub max_step: f64,
    /// Modal coordinates: the cut-off, Hz, of the reduced basis the transient integrates in
    /// (the linearized model's modes below it and the static corrections of every loaded
    /// direction; `crate::transient::basis`). 0 (the default): the model's own coordinates.
    #[serde(default)]
    pub modal_cutoff: f64,
}

fn default_rtol() -> f64 {
    SolverOptions::DEFAULT.rtol
}

fn default_atol() -> f64 {
    SolverOptions::DEFAULT.atol
}

fn default_max_step() -> f64 {
    SolverOptions::DEFAULT.max_step
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions::DEFAULT
    }
}

impl SolverOptions {
    pub const DEFAULT: SolverOptions = SolverOptions {
        method: Method::Explicit,
        rtol: 1e-8,
        atol: 1e-14,
        max_step: 1e-5,
        modal_cutoff: 0.0,
    };

    /// `rtol` must lie below this (above, the error control of the pairs breaks down).
    pub const RTOL_MAX: f64 = 0.1;

    /// Every out-of-range value, as (field, reason).
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if !self.rtol.is_finite() {
            out.push((
                "rtol",
                format!("must be a finite number, got {}", self.rtol),
            ));
        } else if !(self.rtol > 0.0 && self.rtol < Self::RTOL_MAX) {
            let max = Self::RTOL_MAX;
            out.push(("rtol", format!("must lie in (0, {max}), got {}", self.rtol)));
        }
        for (field, v) in [("atol", self.atol), ("max_step", self.max_step)] {
            if !v.is_finite() {
                out.push((field, format!("must be a finite number, got {v}")));
            } else if v <= 0.0 {
                out.push((field, format!("must be greater than zero, got {v}")));
            }
        }
        let c = self.modal_cutoff;
        if !c.is_finite() {
            out.push(("modal_cutoff", format!("must be a finite number, got {c}")));
        } else if c < 0.0 {
            out.push((
                "modal_cutoff",
                format!("must be 0 (physical coordinates) or a positive frequency in Hz, got {c}"),
            ));
        }
        out
    }

    /// The first problem, if any, as `field: reason`.
    pub fn check(&self) -> Result<(), String> {
        match self.problems().into_iter().next() {
            None => Ok(()),
            Some((field, why)) => Err(format!("{field} {why}")),
        }
    }
}

/// Why a solver step failed, with the data a caller needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError {
    /// The step the controller asks for is below the resolution of the time axis.
    StepTooSmall { h: f64 },
    /// After a rejection the next step fell below the resolution of the time axis.
    StepSizeUnderflow { h: f64 },
    /// Every attempted step size gave a non-finite state (or Newton failed), down to `h`.
    NonFinite { h: f64 },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            StepError::StepTooSmall { h } => write!(
                f,
                "step size {h:e} s underflows (stiff or discontinuous dynamics; try the implicit method or looser tolerances)"
            ),
            StepError::StepSizeUnderflow { h } => write!(f, "step size underflow at h = {h:e} s"),
            StepError::NonFinite { h } => write!(
                f,
                "the state became non-finite (or Newton failed) at every step size at h = {h:e} s"
            ),
        }
    }
}

/// What one call of [`Solver::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// The attempt was rejected by the error test; the next one is smaller.
    Rejected,
    /// An accepted step to `t` (its state is [`Solver::y_new`]); `stop` when `t` is the stop
    /// time.
    Accepted { t: f64, stop: bool },
    /// A root function changes sign within the accepted step: the first root lies at `t`, at
    /// fraction `theta` of the step; [`Solver::dense`] gives the state there. The caller
    /// restarts from the root (the step beyond it is discarded).
    Root { t: f64, theta: f64 },
}

/// An adaptive one-step method with an error estimate and dense output, FSAL: `f0()` holds
/// `f(t, y)` at the step start. What [`Solver`] drives; each method owns its buffers.
pub trait Integrator {
    /// Order of the error estimate (for step-size control).
    fn error_order(&self) -> f64;
    fn f0(&self) -> &[f64];
    fn f0_mut(&mut self) -> &mut [f64];
    /// The candidate of the last attempt and `f` there.
    fn y_new(&self) -> &[f64];
    fn f_new(&self) -> &[f64];
    /// One attempted step of size `h` from `(t, y)`.
    fn attempt<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> Attempt;
    /// Make the dense output of the attempted step available (before `accept`).
    fn prepare_dense<S: OdeSystem>(&mut self, _sys: &S, _t: f64, _y: &[f64], _h: f64) {}
    /// The state at fraction `theta` of the attempted step.
    fn dense(&self, theta: f64, out: &mut [f64]);
    /// The right-hand side changed discontinuously (contact mode, inputs).
    fn invalidate(&mut self) {}
    /// The candidate becomes the new step start.
    fn accept(&mut self);
}

/// Outcome of an attempted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Attempt {
    /// Weighted RMS error norm (accept when <= 1).
    Error(f64),
    /// The implicit stages did not converge.
    NoConvergence,
}

impl Integrator for dop853::Dop853 {
    fn error_order(&self) -> f64 {
        8.0
    }
    fn f0(&self) -> &[f64] {
        dop853::Dop853::f0(self)
    }
    fn f0_mut(&mut self) -> &mut [f64] {
        dop853::Dop853::f0_mut(self)
    }
    fn y_new(&self) -> &[f64] {
        dop853::Dop853::y_new(self)
    }
    fn f_new(&self) -> &[f64] {
        dop853::Dop853::f_new(self)
    }
    fn attempt<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> Attempt {
        Attempt::Error(dop853::Dop853::attempt(self, sys, t, y, h))
    }
    fn prepare_dense<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) {
        dop853::Dop853::prepare_dense(self, sys, t, y, h);
    }
    fn dense(&self, theta: f64, out: &mut [f64]) {
        dop853::Dop853::dense(self, theta, out);
    }
    fn accept(&mut self) {
        dop853::Dop853::accept(self);
    }
}

impl Integrator for trbdf2::TrBdf2 {
    fn error_order(&self) -> f64 {
        3.0
    }
    fn f0(&self) -> &[f64] {
        trbdf2::TrBdf2::f0(self)
    }
    fn f0_mut(&mut self) -> &mut [f64] {
        trbdf2::TrBdf2::f0_mut(self)
    }
    fn y_new(&self) -> &[f64] {
        trbdf2::TrBdf2::y_new(self)
    }
    fn f_new(&self) -> &[f64] {
        trbdf2::TrBdf2::f_new(self)
    }
    fn attempt<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> Attempt {
        if !trbdf2::TrBdf2::attempt(self, sys, t, y, h) {
            return Attempt::NoConvergence;
        }
        Attempt::Error(error_norm(sys, y, self.y_new(), self.err()))
    }
    fn dense(&self, theta: f64, out: &mut [f64]) {
        trbdf2::TrBdf2::dense(self, theta, out);
    }
    fn invalidate(&mut self) {
        trbdf2::TrBdf2::invalidate(self);
    }
    fn accept(&mut self) {
        trbdf2::TrBdf2::accept(self);
    }
}

/// The integrator a solver holds, chosen at run time by [`Method`] (an enum rather than a
/// trait object: the methods are generic over the system).
// One stepper per solver: the size difference costs nothing worth a Box.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Stepper {
    Dop853(dop853::Dop853),
    TrBdf2(trbdf2::TrBdf2),
}

impl Stepper {
    /// The stepper of `method` for a state of `len` components, `n_err` under error control
    /// (the exponential method has its own driver; it keeps a DOP853 for `f0`).
    pub fn new(method: Method, len: usize, n_err: usize) -> Stepper {
        match method {
            Method::Explicit | Method::Exponential => Stepper::Dop853(dop853::Dop853::new(len)),
            Method::Implicit => Stepper::TrBdf2(trbdf2::TrBdf2::new(len, n_err)),
        }
    }

    /// What later steps depend on besides the state (TR-BDF2's kept Jacobian), for a restore
    /// that continues bit-identically. DOP853 keeps nothing across steps but `f0`.
    pub fn visit_cache<V: crate::codec::Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        match self {
            Stepper::Dop853(_) => Ok(()),
            Stepper::TrBdf2(s) => s.visit_cache(v),
        }
    }
}

/// Forwards every call to the chosen method.
macro_rules! forward {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            Stepper::Dop853($s) => $e,
            Stepper::TrBdf2($s) => $e,
        }
    };
}

impl Integrator for Stepper {
    fn error_order(&self) -> f64 {
        forward!(self, s => s.error_order())
    }
    fn f0(&self) -> &[f64] {
        forward!(self, s => Integrator::f0(s))
    }
    fn f0_mut(&mut self) -> &mut [f64] {
        forward!(self, s => Integrator::f0_mut(s))
    }
    fn y_new(&self) -> &[f64] {
        forward!(self, s => Integrator::y_new(s))
    }
    fn f_new(&self) -> &[f64] {
        forward!(self, s => Integrator::f_new(s))
    }
    fn attempt<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) -> Attempt {
        forward!(self, s => Integrator::attempt(s, sys, t, y, h))
    }
    fn prepare_dense<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64], h: f64) {
        forward!(self, s => Integrator::prepare_dense(s, sys, t, y, h))
    }
    fn dense(&self, theta: f64, out: &mut [f64]) {
        forward!(self, s => Integrator::dense(s, theta, out))
    }
    fn invalidate(&mut self) {
        forward!(self, s => Integrator::invalidate(s))
    }
    fn accept(&mut self) {
        forward!(self, s => Integrator::accept(s))
    }
}

/// Weighted RMS norm of the error over the controlled components; non-finite candidates give
/// infinity (the step is rejected and shrunk).
fn error_norm<S: OdeSystem>(sys: &S, y: &[f64], ynew: &[f64], err: &[f64]) -> f64 {
    let n = sys.n_err();
    let (atol, rtol) = (sys.atol(), sys.rtol());
    let mut s = 0.0;
    let mut finite = true;
    for i in 0..n {
        let sc = atol[i] + rtol[i] * y[i].abs().max(ynew[i].abs());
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

/// The resumable adaptive driver: step-size control, the error test and root detection on the
/// dense output. It owns the stepper and every buffer from `new()` on: stepping allocates
/// nothing. The caller owns `(t, y)` and decides what an accepted step or a root means
/// (mode switches, outputs).
#[derive(Debug, Clone)]
pub struct Solver<I: Integrator = Stepper> {
    pub stepper: I,
    pub ctrl: Controller,
    /// Largest step, s.
    pub max_step: f64,
    /// The next step size to try.
    pub h_next: f64,
    /// Root function values at the step start and at the candidate.
    pub roots_prev: Vec<f64>,
    roots_new: Vec<f64>,
    /// Scratch state for root location.
    y_root: Vec<f64>,
}

impl Solver<Stepper> {
    /// The solver of `method` for a state of `len` components (`n_err` under error control)
    /// with `n_roots` root functions.
    pub fn new(method: Method, len: usize, n_err: usize, n_roots: usize, max_step: f64) -> Solver {
        Solver::with_integrator(Stepper::new(method, len, n_err), len, n_roots, max_step)
    }
}

impl<I: Integrator> Solver<I> {
    /// A solver around any integrator.
    pub fn with_integrator(stepper: I, len: usize, n_roots: usize, max_step: f64) -> Solver<I> {
        Solver {
            stepper,
            ctrl: Controller::default(),
            max_step,
            h_next: max_step.min(1e-6),
            roots_prev: vec![0.0; n_roots],
            roots_new: vec![0.0; n_roots],
            y_root: vec![0.0; len],
        }
    }

    /// Start (or restart after a discontinuity) at `(t, y)`: `f0` and the root values.
    pub fn restart<S: OdeSystem>(&mut self, sys: &S, t: f64, y: &[f64]) {
        self.stepper.invalidate();
        sys.rhs(t, y, self.stepper.f0_mut());
        for (i, r) in self.roots_prev.iter_mut().enumerate() {
            *r = sys.root(i, t, y);
        }
    }

    /// The candidate state of the last accepted step.
    pub fn y_new(&self) -> &[f64] {
        self.stepper.y_new()
    }

    /// The state at fraction `theta` of the last step (after [`Step::Root`]).
    pub fn dense(&self, theta: f64, out: &mut [f64]) {
        self.stepper.dense(theta, out);
    }

    /// One attempt from `(t, y)` towards the stop time `t_stop > t`; `f0` must hold
    /// `f(t, y)` (kept by the solver across accepted steps, see [`Solver::restart`]).
    pub fn step<S: OdeSystem>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        t_stop: f64,
    ) -> Result<Step, StepError> {
        let remaining = t_stop - t;
        let mut h = self.h_next.min(self.max_step);
        // Stretch by up to 0.1 % rather than leave a sliver of a step before the stop time.
        let last = h >= remaining * (1.0 - 1e-3);
        if last {
            h = remaining;
        }
        let h_min = 1e-14 * t.abs().max(1.0);
        if h < h_min && !last {
            return Err(StepError::StepTooSmall { h });
        }
        let order = self.stepper.error_order();
        let err = match self.stepper.attempt(sys, t, y, h) {
            Attempt::NoConvergence => f64::INFINITY,
            Attempt::Error(e) => e,
        };
        if err > 1.0 {
            self.h_next = if err.is_finite() {
                self.ctrl.propose(h, err, order, false)
            } else {
                0.25 * h
            };
            if self.h_next < h_min {
                let h = self.h_next;
                return Err(if err.is_finite() {
                    StepError::StepSizeUnderflow { h }
                } else {
                    StepError::NonFinite { h }
                });
            }
            return Ok(Step::Rejected);
        }
        let proposal = self.ctrl.propose(h, err, order, true);
        let t_new = if last { t_stop } else { t + h };
        for (i, r) in self.roots_new.iter_mut().enumerate() {
            *r = sys.root(i, t + h, self.stepper.y_new());
        }
        let crossed = (0..self.roots_new.len())
            .any(|i| (self.roots_prev[i] > 0.0) != (self.roots_new[i] > 0.0));
        if crossed {
            self.stepper.prepare_dense(sys, t, y, h);
            let theta = self.earliest_root(sys, t, h);
            self.h_next = proposal;
            return Ok(Step::Root {
                t: t + theta * h,
                theta,
            });
        }
        self.stepper.accept();
        self.roots_prev.copy_from_slice(&self.roots_new);
        // A step cut short by the stop time says little about the next one.
        self.h_next = if last {
            proposal.max(self.h_next)
        } else {
            proposal
        };
        Ok(Step::Accepted {
            t: t_new,
            stop: last,
        })
    }

    /// Fraction of the attempted step at which the first root lies (on the dense output).
    fn earliest_root<S: OdeSystem>(&mut self, sys: &S, t: f64, h: f64) -> f64 {
        let tol = (4.0 * f64::EPSILON * t.abs().max(h) / h).max(1e-13);
        let mut best = f64::INFINITY;
        for i in 0..self.roots_new.len() {
            let (a, b) = (self.roots_prev[i], self.roots_new[i]);
            if (a > 0.0) == (b > 0.0) {
                continue;
            }
            let (stepper, y) = (&self.stepper, &mut self.y_root);
            let f = |th: f64| {
                stepper.dense(th, y);
                sys.root(i, t + th * h, y)
            };
            let th = events::illinois(f, 0.0, a, 1.0, b, tol);
            best = best.min(th);
        }
        best
    }
}
