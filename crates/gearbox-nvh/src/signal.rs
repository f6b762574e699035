//! The one input-signal type of the crate: a value a master sets at a communication point `t0`
//! with the time derivatives of `fmi2SetRealInputDerivatives`, as the FMI input interpolation
//! defines it: `value(t) = v + d1*(t - t0) + d2*(t - t0)^2/2`. Operating inputs (speed, load,
//! torques) and the streamed mesh inputs (`<mesh>_te_ext`, `<mesh>_km_ext`) are all signals.

/// One input with its first and second time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Signal {
    pub v: f64,
    pub d1: f64,
    pub d2: f64,
    pub t0: f64,
}

impl Signal {
    pub fn constant(v: f64, t0: f64) -> Signal {
        Signal {
            v,
            d1: 0.0,
            d2: 0.0,
            t0,
        }
    }

    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        let dt = t - self.t0;
        self.v + dt * (self.d1 + 0.5 * dt * self.d2)
    }

    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        self.d1 + (t - self.t0) * self.d2
    }

    /// `(value, rate)` at `t`.
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64) {
        (self.value(t), self.rate(t))
    }

    /// A new value from `t` on: derivatives are cleared (the master sets them again if wanted).
    pub fn set(&mut self, v: f64, t: f64) {
        *self = Signal::constant(v, t);
    }

    /// Set derivative `order` (1 or 2) from `t` on, keeping the current value and the other
    /// derivative continuous. Returns false for other orders.
    pub fn set_derivative(&mut self, order: u32, value: f64, t: f64) -> bool {
        let (v, d1) = (self.value(t), self.rate(t));
        let d2 = self.d2;
        *self = Signal { v, d1, d2, t0: t };
        match order {
            1 => self.d1 = value,
            2 => self.d2 = value,
            _ => return false,
        }
        true
    }

    pub fn is_finite(&self) -> bool {
        self.v.is_finite() && self.d1.is_finite() && self.d2.is_finite()
    }
}

/// A signal in a serialized state: value, derivatives, start time.
impl crate::codec::Codec for Signal {
    fn visit<V: crate::codec::Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        self.v.visit(v)?;
        self.d1.visit(v)?;
        self.d2.visit(v)?;
        self.t0.visit(v)
    }
}
