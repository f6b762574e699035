use gearbox_nvh::model::Model;
use gearbox_nvh::transient::{Simulator, SolverOptions};
fn main() {
    let model = Model::benchmark();
    let opts = SolverOptions {
        rtol: 1e-10,
        ..SolverOptions::default()
    };
    let t = std::time::Instant::now();
    let mut sim = Simulator::new(&model, &opts).unwrap();
    sim.advance_to(1.0).unwrap();
    println!("{:?} {:?}", t.elapsed(), sim.stats());
}
