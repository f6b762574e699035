//! Serialized FMU states carry a CRC-32 over every byte before it (header included):
//! fmi2DeSerializeFMUstate refuses every single-bit flip of a serialized state with fmi2Error
//! and a message naming the reason, creates or changes no state, and leaves the instance
//! usable; an unmodified state restores bit-identically. Through the C API.
#![allow(unsafe_code)]

use fmi_common::*;
use std::ffi::{c_char, c_void};
use std::ptr::null_mut;
use test_support::fmi as fmi_common;

fn started(api: &Api, speed: f64) -> Fmu<'_> {
    Fmu::started(api, speed)
}

fn run(f: &Fmu, steps: std::ops::Range<usize>, h: f64) {
    f.run(steps, h);
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

const H: f64 = 1e-4;

#[test]
fn an_unmodified_state_restores_bit_identically() {
    let api = Api::load();
    let a = started(&api, 3000.0);
    run(&a, 0..50, H);
    let bytes = a.save();
    let b = Fmu::new(&api);
    assert_eq!(b.load_state(&bytes), OK, "{:?}", b.log.take());
    // the restored state serializes to the same bytes
    assert_eq!(b.save(), bytes);
    run(&a, 50..150, H);
    run(&b, 50..150, H);
    assert_eq!(bits(&a.outputs()), bits(&b.outputs()));
}

/// Deserialize `bytes` into a new state: the status, the handle, the messages.
fn deserialize(f: &Fmu, bytes: &[u8]) -> (i32, *mut c_void, Vec<Message>) {
    let mut st: *mut c_void = null_mut();
    let s =
        unsafe { (f.api.deserialize)(f.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut st) };
    (s, st, f.log.take())
}

#[test]
fn every_single_bit_flip_is_refused_with_its_reason() {
    let api = Api::load();
    let f = started(&api, 3000.0);
    run(&f, 0..30, H);
    let bytes = f.save();
    let want = f.outputs();
    // an existing state that a refused deserialization into it must leave alone
    let mut kept: *mut c_void = null_mut();
    assert_eq!(unsafe { (api.get_fmu_state)(f.c, &mut kept) }, OK);
    let (mut checksum, mut header) = (0, 0);
    for bit in 0..bytes.len() * 8 {
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        let (s, st, log) = deserialize(&f, &b);
        assert_eq!(s, ERROR, "bit {bit} of {}: accepted", bytes.len() * 8);
        assert!(st.is_null(), "bit {bit}: a state was created");
        let [m] = &log[..] else {
            panic!("bit {bit}: {log:?}")
        };
        assert_eq!(m.status, ERROR);
        assert_eq!(m.category, "logStatusError");
        let why = m
            .text
            .strip_prefix("fmi2DeSerializeFMUstate: serialized FMU state rejected: ")
            .unwrap_or_else(|| panic!("bit {bit}: {}", m.text));
        if why.starts_with("checksum mismatch (CRC-32 stored 0x") {
            checksum += 1;
        } else if why == "not a GearboxNVH FMU state" || why.starts_with("format version ") {
            header += 1;
        } else {
            panic!("bit {bit}: {why}");
        }
        // into the existing state every few hundred bits: refused, the state unchanged
        if bit % 397 == 0 {
            let mut h = kept;
            let s = unsafe { (api.deserialize)(f.c, b.as_ptr() as *const c_char, b.len(), &mut h) };
            assert_eq!((s, h), (ERROR, kept), "bit {bit}");
            f.log.take();
        }
    }
    // the tag (14 bytes) and the version (4 bytes) are named as such, the rest by the checksum
    assert_eq!(header, 18 * 8);
    assert_eq!(checksum, bytes.len() * 8 - header);
    // truncated and extended states too
    for b in [
        &bytes[..bytes.len() - 1],
        &bytes[..20],
        &[bytes.clone(), vec![0]].concat()[..],
    ] {
        let (s, st, log) = deserialize(&f, b);
        assert_eq!(s, ERROR);
        assert!(st.is_null());
        assert!(log[0].text.contains("checksum"), "{:?}", log[0].text);
    }
    // the instance is still usable: the kept state restores and the run continues
    assert_eq!(unsafe { (api.set_fmu_state)(f.c, kept) }, OK);
    assert_eq!(bits(&f.outputs()), bits(&want));
    run(&f, 30..40, H);
    assert_eq!(unsafe { (api.free_fmu_state)(f.c, &mut kept) }, OK);
    assert_eq!(f.load_state(&bytes), OK);
    assert_eq!(bits(&f.outputs()), bits(&want));
}
