//! One symmetric binary codec for saved states: a type lists its fields once, in
//! [`Codec::visit`], and the same list writes ([`Writer`]) and reads ([`Reader`]), so the two
//! directions cannot drift apart. The format is explicit: little-endian numbers, `u64`
//! lengths, UTF-8 strings, never raw memory.
//!
//! Used by the transient's state (`Simulator::to_bytes`/`restore_bytes`) and the FMU's
//! serialized FMU state.

/// The direction-independent operations a field list is written against.
pub trait Visitor {
    /// Exactly `N` bytes (a number in little-endian form).
    fn bytes<const N: usize>(&mut self, b: &mut [u8; N]) -> Result<(), String>;
    /// A length: written as given, or read (the value passed in is then ignored). The reader
    /// refuses lengths beyond the bytes left.
    fn len(&mut self, n: usize) -> Result<usize, String>;
    /// A part that has its own write/read pair (not yet a field list): `f` gets the writer or
    /// the reader.
    fn part(&mut self, f: &mut dyn FnMut(Part<'_, '_>) -> Result<(), String>)
        -> Result<(), String>;
}

/// The concrete direction, for [`Visitor::part`].
pub enum Part<'v, 'r> {
    Write(&'v mut Writer),
    Read(&'v mut Reader<'r>),
}

/// A type with a field list.
pub trait Codec {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String>;
}

macro_rules! number {
    ($($t:ty),*) => {$(
        impl Codec for $t {
            fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
                let mut b = self.to_le_bytes();
                v.bytes(&mut b)?;
                *self = <$t>::from_le_bytes(b);
                Ok(())
            }
        }
    )*};
}
number!(u8, i8, u16, u32, i32, u64, i64, f64);

impl Codec for usize {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        let mut x = *self as u64;
        x.visit(v)?;
        *self = usize::try_from(x).map_err(|_| format!("{x} does not fit a usize"))?;
        Ok(())
    }
}

impl Codec for bool {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        let mut x = u8::from(*self);
        x.visit(v)?;
        *self = match x {
            0 => false,
            1 => true,
            _ => return Err(format!("{x} is not a boolean")),
        };
        Ok(())
    }
}

impl Codec for String {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        let mut b = std::mem::take(self).into_bytes();
        b.visit(v)?;
        *self = String::from_utf8(b).map_err(|_| "a string is not UTF-8".to_string())?;
        Ok(())
    }
}

impl<T: Codec + Default> Codec for Vec<T> {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        let n = v.len(self.len())?;
        self.resize_with(n, T::default);
        self.iter_mut().try_for_each(|x| x.visit(v))
    }
}

impl<T: Codec + Default> Codec for Option<T> {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        let mut some = self.is_some();
        some.visit(v)?;
        match (some, self.as_mut()) {
            (false, _) => *self = None,
            (true, Some(x)) => x.visit(v)?,
            (true, None) => {
                let mut x = T::default();
                x.visit(v)?;
                *self = Some(x);
            }
        }
        Ok(())
    }
}

impl<T: Codec, const N: usize> Codec for [T; N] {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        self.iter_mut().try_for_each(|x| x.visit(v))
    }
}

impl<A: Codec, B: Codec> Codec for (A, B) {
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
        self.0.visit(v)?;
        self.1.visit(v)
    }
}

/// A slice whose length the reader already knows (a model's state vector): the stored length
/// must match, named `what` in the error.
pub fn fixed<T: Codec, V: Visitor>(v: &mut V, s: &mut [T], what: &str) -> Result<(), String> {
    let n = v.len(s.len())?;
    if n != s.len() {
        return Err(format!(
            "{what}: {n} values stored, this model has {}",
            s.len()
        ));
    }
    s.iter_mut().try_for_each(|x| x.visit(v))
}

/// A constant tag (magic bytes): written, or read and compared.
pub fn tag<V: Visitor>(v: &mut V, tag: &[u8], what: &str) -> Result<(), String> {
    for &t in tag {
        let mut b = [t];
        v.bytes(&mut b)?;
        if b[0] != t {
            return Err(format!("not {what}"));
        }
    }
    Ok(())
}

/// Writes a field list.
#[derive(Debug, Default)]
pub struct Writer {
    pub buf: Vec<u8>,
}

impl Visitor for Writer {
    fn bytes<const N: usize>(&mut self, b: &mut [u8; N]) -> Result<(), String> {
        self.buf.extend_from_slice(b);
        Ok(())
    }
    fn len(&mut self, n: usize) -> Result<usize, String> {
        self.buf.extend_from_slice(&(n as u64).to_le_bytes());
        Ok(n)
    }
    fn part(
        &mut self,
        f: &mut dyn FnMut(Part<'_, '_>) -> Result<(), String>,
    ) -> Result<(), String> {
        f(Part::Write(self))
    }
}

/// Reads a field list, overwriting the values visited.
#[derive(Debug)]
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

    pub fn finished(&self) -> bool {
        self.pos == self.bytes.len()
    }
}

impl Visitor for Reader<'_> {
    fn bytes<const N: usize>(&mut self, b: &mut [u8; N]) -> Result<(), String> {
        b.copy_from_slice(self.take(N)?);
        Ok(())
    }
    fn len(&mut self, _n: usize) -> Result<usize, String> {
        let mut n = 0u64;
        n.visit(self)?;
        match usize::try_from(n) {
            Ok(n) if n <= self.bytes.len() - self.pos => Ok(n),
            _ => Err(format!("state is truncated at byte {}", self.pos)),
        }
    }
    fn part(
        &mut self,
        f: &mut dyn FnMut(Part<'_, '_>) -> Result<(), String>,
    ) -> Result<(), String> {
        f(Part::Read(self))
    }
}

/// The bytes of a value's field list.
pub fn to_bytes<T: Codec>(value: &mut T) -> Vec<u8> {
    let mut w = Writer::default();
    // Writing into a Vec cannot fail (every length fits a u64).
    let _ = value.visit(&mut w);
    w.buf
}

/// Read a value's field list from `bytes`, which must hold exactly that.
pub fn from_bytes<T: Codec>(value: &mut T, bytes: &[u8]) -> Result<(), String> {
    let mut r = Reader::new(bytes);
    value.visit(&mut r)?;
    if !r.finished() {
        return Err("trailing bytes after the state".into());
    }
    Ok(())
}

/// The CRC-32 table (IEEE 802.3, reflected polynomial 0xEDB88320), built at compile time.
const CRC_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// CRC-32 (IEEE) of `bytes`: the integrity check of saved states. It detects every single-bit
/// error, every odd number of flipped bits and every burst of up to 32 bits.
pub fn crc32(bytes: &[u8]) -> u32 {
    !bytes.iter().fold(!0u32, |c, &b| {
        CRC_TABLE[((c ^ u32::from(b)) & 0xFF) as usize] ^ (c >> 8)
    })
}

/// `payload` followed by its CRC-32 (little-endian).
pub fn seal(mut payload: Vec<u8>) -> Vec<u8> {
    let crc = crc32(&payload);
    payload.extend_from_slice(&crc.to_le_bytes());
    payload
}

/// The payload of bytes written by [`seal`], refused when the checksum does not match.
pub fn unseal(bytes: &[u8]) -> Result<&[u8], String> {
    let Some(split) = bytes.len().checked_sub(4) else {
        return Err(format!("{} bytes cannot hold a checksum", bytes.len()));
    };
    let (payload, tail) = bytes.split_at(split);
    let stored = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let computed = crc32(payload);
    if stored != computed {
        return Err(format!(
            "checksum mismatch (CRC-32 stored {stored:#010x}, computed {computed:#010x}): the bytes were changed or truncated after they were written"
        ));
    }
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Default, Clone, PartialEq)]
    struct Sample {
        a: f64,
        n: u32,
        flag: bool,
        name: String,
        xs: Vec<f64>,
        opt: Option<(i32, f64)>,
        sig: [f64; 4],
    }

    impl Codec for Sample {
        fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), String> {
            self.a.visit(v)?;
            self.n.visit(v)?;
            self.flag.visit(v)?;
            self.name.visit(v)?;
            self.xs.visit(v)?;
            self.opt.visit(v)?;
            self.sig.visit(v)
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let mut s = Sample {
            a: -0.1,
            n: 7,
            flag: true,
            name: "gr".into(),
            xs: vec![1.0, f64::MIN_POSITIVE, -3.5e300],
            opt: Some((-2, f64::NAN)),
            sig: [1.0, 2.0, 3.0, 4.0],
        };
        let bytes = to_bytes(&mut s.clone());
        let mut back = Sample::default();
        from_bytes(&mut back, &bytes).unwrap();
        assert_eq!(to_bytes(&mut back.clone()), bytes);
        assert_eq!(back.xs, s.xs);
        assert!(back.opt.unwrap().1.is_nan());
        s.opt = None;
        let mut b2 = back.clone();
        from_bytes(&mut b2, &to_bytes(&mut s)).unwrap();
        assert_eq!(b2.opt, None);
    }

    #[test]
    fn damaged_bytes_are_refused() {
        let bytes = to_bytes(&mut Sample::default());
        let mut s = Sample::default();
        assert!(from_bytes(&mut s, &bytes[..bytes.len() - 1]).is_err());
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(from_bytes(&mut s, &longer).is_err());
        let mut len = vec![0u8; 8];
        len.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(Vec::<f64>::default()
            .visit(&mut Reader::new(&len[8..]))
            .is_err());
        let mut xs = [0.0; 2];
        let three = to_bytes(&mut vec![1.0, 2.0, 3.0]);
        let e = fixed(&mut Reader::new(&three), &mut xs, "state vector").unwrap_err();
        assert!(e.contains("3 values stored, this model has 2"), "{e}");
        assert!(tag(&mut Reader::new(b"GNVX"), b"GNVH", "a state").is_err());
    }

    #[test]
    fn crc32_is_the_ieee_checksum() {
        // the standard check value of CRC-32/ISO-HDLC
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn sealed_bytes_refuse_every_single_bit_flip() {
        let sealed = seal(to_bytes(&mut Sample::default()));
        assert_eq!(unseal(&sealed).unwrap().len(), sealed.len() - 4);
        for bit in 0..sealed.len() * 8 {
            let mut b = sealed.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            let e = unseal(&b).unwrap_err();
            assert!(e.starts_with("checksum mismatch"), "{e}");
        }
        assert!(unseal(&sealed[..3]).is_err());
        assert!(unseal(&sealed[..sealed.len() - 1]).is_err());
    }
}
