//! Input signals as the FMI input interpolation defines them: from the time `t0` they were set,
//! `value(t) = v + d1*(t - t0) + d2*(t - t0)^2/2`.

/// One input with its first and second time derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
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
