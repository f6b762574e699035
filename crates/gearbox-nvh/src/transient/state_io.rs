//! The serialized simulator state: its format tag and version, and the number helpers of the
//! parts that still write and read themselves (the acoustics). The field lists use
//! [`crate::codec`].

use crate::codec::{self as c, Codec};
pub use crate::codec::{Reader, Writer};

pub const MAGIC: &[u8; 4] = b"GNVH";
pub const VERSION: u16 = 10;

impl Writer {
    pub fn f64(&mut self, mut v: f64) {
        // Writing into a Vec cannot fail.
        let _ = v.visit(self);
    }

    pub fn u64(&mut self, mut v: u64) {
        let _ = v.visit(self);
    }

    pub fn f64s(&mut self, v: &[f64]) {
        let _ = c::fixed(self, &mut v.to_vec(), "");
    }
}

impl Reader<'_> {
    pub fn f64(&mut self) -> Result<f64, String> {
        let mut v = 0.0;
        v.visit(self)?;
        Ok(v)
    }

    pub fn u64(&mut self) -> Result<u64, String> {
        let mut v = 0;
        v.visit(self)?;
        Ok(v)
    }

    pub fn f64s_into(&mut self, out: &mut [f64], what: &str) -> Result<(), String> {
        c::fixed(self, out, what)
    }
}
