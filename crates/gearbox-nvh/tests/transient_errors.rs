//! Solver failures carry their kind and data besides the reason in words.
use gearbox_nvh::model::Model;
use gearbox_nvh::ode::{Method, SolverOptions};
use gearbox_nvh::transient::{Input, SimErrorKind, Simulator};

#[test]
fn failures_say_what_kind_they_are() {
    let model = Model::benchmark();
    let bad = SolverOptions {
        rtol: 0.5,
        ..SolverOptions::default()
    };
    let e = Simulator::new(&model, &bad).unwrap_err();
    assert_eq!(e.kind, SimErrorKind::Options);
    assert!(
        e.reason.contains("rtol") && e.reason.contains("(0, 0.1)"),
        "{}",
        e.reason
    );

    let mut backlash = model.spec().clone();
    backlash.meshes[0].backlash = 1e-5;
    let backlash = Model::from_json(&serde_json::to_string(&backlash).unwrap(), "b").unwrap();
    let expo = SolverOptions {
        method: Method::Exponential,
        ..SolverOptions::default()
    };
    let e = Simulator::new(&backlash, &expo).unwrap_err();
    assert_eq!(e.kind, SimErrorKind::Method);

    let mut sim = Simulator::new(&model, &SolverOptions::default()).unwrap();
    let e = sim.try_set_input(Input::Speed, f64::NAN).unwrap_err();
    assert_eq!(e.kind, SimErrorKind::Input);
    assert!(e.reason.contains("op_speed"), "{}", e.reason);
    sim.advance_to(1e-4).unwrap();
    let e = sim.advance_to(0.5e-4).unwrap_err();
    assert_eq!(e.kind, SimErrorKind::StopTime { t_end: 0.5e-4 });
    let e = sim.restore_bytes(b"not a state").unwrap_err();
    assert_eq!(e.kind, SimErrorKind::State);
}
