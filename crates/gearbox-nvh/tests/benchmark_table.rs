//! The seed benchmark against the independently re-checked numbers of docs/model.md section 1.

use gearbox_nvh::benchmark;
use gearbox_nvh::model::Model;

#[test]
fn every_row_of_the_model_md_table_passes() {
    let rows = benchmark::run(&Model::benchmark(), |_| {}).expect("benchmark runs");
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.pass)
        .map(|r| {
            format!(
                "{}: paper {} computed {} tol {}",
                r.id, r.paper, r.computed, r.tolerance
            )
        })
        .collect();
    assert!(failed.is_empty(), "rows failed: {failed:#?}");
    assert_eq!(rows.len(), 35);
}
