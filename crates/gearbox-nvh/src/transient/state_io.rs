//! The explicit, versioned byte format of a simulator state (little-endian, no raw memory).

pub const MAGIC: &[u8; 4] = b"GNVH";
pub const VERSION: u16 = 4;

#[derive(Debug, Default)]
pub struct Writer {
    pub buf: Vec<u8>,
}

impl Writer {
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn i8s(&mut self, v: &[i8]) {
        self.u64(v.len() as u64);
        self.buf.extend(v.iter().map(|&x| x as u8));
    }

    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for &x in v {
            self.f64(x);
        }
    }
}

pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, pos: 0 }
    }

    pub fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| format!("state is truncated at byte {}", self.pos))?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }

    pub fn f64(&mut self) -> Result<f64, String> {
        let b = self.take(8)?;
        Ok(f64::from_le_bytes(
            b.try_into().map_err(|_| "bad f64".to_string())?,
        ))
    }

    pub fn u64(&mut self) -> Result<u64, String> {
        let b = self.take(8)?;
        Ok(u64::from_le_bytes(
            b.try_into().map_err(|_| "bad u64".to_string())?,
        ))
    }

    fn len_exact(&mut self, expected: usize, what: &str) -> Result<(), String> {
        let n = self.u64()?;
        if n != expected as u64 {
            return Err(format!(
                "{what}: {n} values stored, this model has {expected}"
            ));
        }
        Ok(())
    }

    pub fn f64s_into(&mut self, out: &mut [f64], what: &str) -> Result<(), String> {
        self.len_exact(out.len(), what)?;
        for o in out.iter_mut() {
            *o = self.f64()?;
        }
        Ok(())
    }

    pub fn i8s_into(&mut self, out: &mut [i8], what: &str) -> Result<(), String> {
        self.len_exact(out.len(), what)?;
        let b = self.take(out.len())?;
        for (o, &x) in out.iter_mut().zip(b) {
            *o = x as i8;
        }
        Ok(())
    }

    pub fn finished(&self) -> bool {
        self.pos == self.bytes.len()
    }
}
