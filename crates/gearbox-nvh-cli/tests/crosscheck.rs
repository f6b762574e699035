//! The cross-check cases of `gearbox-nvh package --cross-check` driven through the FMU's C API.
use fmi_common::*;
use test_support::fmi as fmi_common;

#[test]
fn contact_events_are_logged_in_the_log_events_category() {
    let api = Api::load();
    let cases = gearbox_nvh_cli::crosscheck::cases().unwrap();
    let backlash = &cases[1];
    let dir = std::env::temp_dir().join(format!("gnvh-events-{}", std::process::id()));
    let res = dir.join("resources");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(res.join("model.json"), &backlash.model_json).unwrap();
    let table = gearbox_nvh_fmu::VariableTable::new(&backlash.model);
    let g = gearbox_nvh_fmu::description::guid(&backlash.model, &table);
    let loc = format!("file://{}", res.display());
    let f = Fmu::with(&api, "events", &g, Some(&loc)).unwrap();
    unsafe {
        let cats = [c"logEvents".as_ptr()];
        assert_eq!((api.set_debug_logging)(f.c, 1, 1, cats.as_ptr()), OK);
    }
    f.init();
    let h = 1e-4;
    for n in 0..1000 {
        assert_eq!(f.step(n as f64 * h, h), OK);
    }
    let log = f.log.take();
    assert!(
        log.iter()
            .any(|m| m.category == "logEvents" && m.text.contains("contact change")),
        "no contact events logged"
    );
    assert!(log.iter().all(|m| m.category == "logEvents"));
    let _ = std::fs::remove_dir_all(&dir);
}
