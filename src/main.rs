use gearbox_nvh::{benchmark, model::Model};
fn main() {
    let rows = benchmark::run(&Model::benchmark(), |_| {}).unwrap();
    for r in rows {
        println!(
            "{:24} {:>14.6e} {:>14.6e} {:>10.2e} {}",
            r.id,
            r.paper,
            r.computed,
            r.relative_difference(),
            r.pass
        );
    }
}
