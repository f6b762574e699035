//! Light load, small backlash, stepped sweeps up and down through the 1163 Hz mode: contact
//! loss, back-flank impacts and the jump between two coexisting branches (softening: the
//! up-sweep jumps up at a higher speed than the down-sweep jumps down; Kahraman & Singh 1990,
//! J. Sound Vib. 142(1)).

mod common;

use common::benchmark_with;
use gearbox_nvh::transient::stepped::{stepped_sweep, SteppedSweep, SweepPoint};
use gearbox_nvh::transient::SolverOptions;

/// Index (in increasing speed) of the largest relative rise of the response from one speed to
/// the next: where the up-sweep jumps up and where the down-sweep drops off the high branch.
fn jump(points: &[SweepPoint]) -> (usize, f64) {
    (1..points.len())
        .map(|i| (i, (points[i].dte_p2p / points[i - 1].dte_p2p).ln()))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

#[test]
fn sweeps_up_and_down_show_contact_loss_impacts_and_the_jump() {
    let model = benchmark_with(|v| {
        v["meshes"][0]["backlash"] = 2e-7.into();
        v["operating"]["mesh_load"] = 60.0.into();
    });
    let up_speeds: Vec<f64> = (0..=12).map(|k| 2800.0 + 25.0 * k as f64).collect();
    let down_speeds: Vec<f64> = up_speeds.iter().rev().copied().collect();
    let opts = SolverOptions::default();
    let s = SteppedSweep::default();
    let up = stepped_sweep(&model, &opts, &up_speeds, s).unwrap();
    let mut down = stepped_sweep(&model, &opts, &down_speeds, s).unwrap();
    down.reverse();
    for (u, d) in up.iter().zip(&down) {
        println!(
            "{:6.0} up {:.3e} ({:.2} free, {:.2} back)  down {:.3e} ({:.2} free, {:.2} back)",
            u.rpm, u.dte_p2p, u.free, u.back, d.dte_p2p, d.free, d.back
        );
    }
    assert!(up.iter().any(|p| p.free > 0.1), "contact loss");
    assert!(up.iter().any(|p| p.back > 0.1), "back-flank impacts");
    // Two branches: somewhere the down-sweep stays on the high branch where the up-sweep is
    // still low.
    let split = up
        .iter()
        .zip(&down)
        .map(|(u, d)| (d.dte_p2p - u.dte_p2p) / u.dte_p2p)
        .fold(0.0, f64::max);
    assert!(split > 0.05, "largest branch separation {split}");
    let (iu, ju) = jump(&up);
    let (id, jd) = jump(&down);
    assert!(ju > 0.05 && jd > 0.05, "jumps {ju} {jd}");
    assert!(
        up[iu].rpm > down[id].rpm,
        "softening: jump up at {} rpm, jump down at {} rpm",
        up[iu].rpm,
        down[id].rpm
    );
    assert!(up[iu].dte_p2p > up[iu - 1].dte_p2p && down[id].dte_p2p > down[id - 1].dte_p2p);
}
