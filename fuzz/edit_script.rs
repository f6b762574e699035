//! The edit script of the `fmu_state_fields` fuzz target, shared with the corpus replay test
//! (`crates/gearbox-nvh/tests/fuzz_corpus.rs`): records of five bytes (a little-endian u32
//! offset, taken modulo the length, and a byte XORed in there); two to four bytes left over give
//! a length the bytes are truncated to.

pub fn edited(bytes: &[u8], script: &[u8]) -> Vec<u8> {
    let mut bytes = bytes.to_vec();
    let mut records = script.chunks_exact(5);
    for r in records.by_ref() {
        if bytes.is_empty() {
            break;
        }
        let offset = u32::from_le_bytes([r[0], r[1], r[2], r[3]]) as usize % bytes.len();
        bytes[offset] ^= r[4];
    }
    let rest = records.remainder();
    if rest.len() >= 2 {
        let keep = u16::from_le_bytes([rest[0], rest[1]]) as usize % (bytes.len() + 1);
        bytes.truncate(keep);
    }
    bytes
}
