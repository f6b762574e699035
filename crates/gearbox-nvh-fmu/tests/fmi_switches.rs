//! No silent coercion through the C API: switches are Integer variables whose out-of-range
//! codes are refused (by fmi2SetInteger, and fmi2SetReal of a switch) with a message naming
//! the variable, the value and the allowed set; a non-physical parameter value is refused at
//! initialization for what it is; a blank instance name is refused like an empty one.
#![allow(unsafe_code)]

use fmi_common::*;
use test_support::fmi as fmi_common;

fn set_int(f: &Fmu, name: &str, v: i32) -> i32 {
    let r = vr(name);
    unsafe { (f.api.set_integer)(f.c, &r, 1, &v) }
}

fn get_int(f: &Fmu, name: &str) -> i32 {
    let (s, v) = f.get_int(&[vr(name)]);
    assert_eq!(s, OK);
    v[0]
}

/// The one error message of the last call.
fn error_text(f: &Fmu) -> String {
    let log = f.log.take();
    let [m] = &log[..] else { panic!("{log:?}") };
    assert_eq!((m.status, m.category.as_str()), (ERROR, "logStatusError"));
    m.text.clone()
}

#[test]
fn switch_codes_out_of_range_are_refused_naming_value_and_allowed_set() {
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    let cases: [(&str, &[i32], &str); 3] = [
        (
            "gr_km_source",
            &[2, -3, 7],
            "allowed values: 0, 1 (0 internal mesh stiffness, 1 the streamed input km_ext)",
        ),
        ("sol_method", &[3, -1], "allowed values: 0, 1, 2 ("),
        (
            "gr_excitation_source",
            &[3, -2],
            "allowed values: -1, 0, 1, 2 (",
        ),
    ];
    for (name, bad, allowed) in cases {
        let before = get_int(&f, name);
        for &v in bad {
            assert_eq!(set_int(&f, name, v), ERROR, "{name} = {v}");
            let text = error_text(&f);
            let want = format!(
                "fmi2SetInteger: {name} (value reference {}): value {v} is not allowed; {allowed}",
                vr(name)
            );
            assert!(text.starts_with(&want), "{text}\nwant {want}");
            assert_eq!(get_int(&f, name), before, "{name} changed");
        }
    }
    // the legal codes are taken
    assert_eq!(set_int(&f, "gr_km_source", 1), OK);
    assert_eq!(get_int(&f, "gr_km_source"), 1);
    assert_eq!(set_int(&f, "gr_km_source", 0), OK);
    assert_eq!(f.exit(), OK);
}

#[test]
fn a_real_value_for_a_switch_is_refused_naming_value_and_allowed_set() {
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    for v in [0.5, 1.5, -3.0, 1.0] {
        assert_eq!(f.set1("gr_km_source", v), ERROR, "{v}");
        let text = error_text(&f);
        let want = format!(
            "fmi2SetReal: gr_km_source (value reference {}) is an Integer switch, not Real: value {v} refused; allowed values: 0, 1 (0 internal mesh stiffness, 1 the streamed input km_ext) (set with fmi2SetInteger)",
            vr("gr_km_source")
        );
        assert_eq!(text, want);
        assert_eq!(get_int(&f, "gr_km_source"), 0);
    }
    assert_eq!(f.set1("sol_method", 2.5), ERROR);
    assert!(error_text(&f).contains("value 2.5 refused; allowed values: 0, 1, 2"));
}

#[test]
fn a_non_physical_parameter_is_refused_for_what_it_is() {
    let api = Api::load();
    let f = Fmu::new(&api);
    assert_eq!(f.setup(0.0), OK);
    assert_eq!(f.enter(), OK);
    for (name, v, why) in [
        (
            "hsg_panel_mass",
            1e300,
            "1e300 kg is outside the physical range [1e-9, 1e9] kg",
        ),
        (
            "hsg_k34",
            1e300,
            "1e300 N/m is outside the physical range [0e0, 1e16] N/m",
        ),
        (
            "gr_pinion_mass",
            1e-9,
            "the stiffness and mass matrices are ill-conditioned",
        ),
    ] {
        let good = f.get1(name);
        assert_eq!(f.set1(name, v), OK);
        assert_eq!(f.exit(), ERROR, "{name} = {v}");
        let text = error_text(&f);
        assert!(text.contains(why), "{name} = {v}: {text}");
        assert!(!text.contains("rigid-body"), "{text}");
        // still in initialization mode: the master can put the value right
        assert_eq!(f.set1(name, good), OK);
    }
    assert_eq!(f.exit(), OK);
    assert_eq!(f.step(0.0, 1e-4), OK);
}

#[test]
fn a_blank_instance_name_is_refused_like_an_empty_one() {
    let api = Api::load();
    for name in ["", " ", "   ", "\t \n"] {
        let log = Fmu::with(&api, name, &benchmark_guid(), None)
            .err()
            .unwrap_or_else(|| panic!("{name:?} accepted"));
        assert!(
            log.iter().any(|m| m.status == ERROR
                && m.text == "fmi2Instantiate: instanceName is null, empty or only blanks"),
            "{name:?}: {log:?}"
        );
    }
    // a name with blanks around a word is a name
    assert!(Fmu::with(&api, " a ", &benchmark_guid(), None).is_ok());
}
