//! Any text as a superelement file: a Matrix Market matrix, Nastran DMIG cards (each matrix
//! then mapped onto the DOFs it names) and a DOF map; each is read or refused, nothing panics,
//! and no size claimed in a header is allocated before it is checked.
#![no_main]
use gearbox_nvh::superelement::{dmig, dofmap, mtx, Dof};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = mtx::read(text, "fuzz.mtx");
    let _ = dofmap::read(text, "fuzz.csv");
    if let Ok(all) = dmig::read(text, "fuzz.pch") {
        for m in &all {
            let mut dofs: Vec<Dof> = m.entries.iter().flat_map(|e| [e.row, e.column]).collect();
            dofs.sort();
            dofs.dedup();
            dofs.truncate(gearbox_nvh::superelement::MAX_DOFS);
            let _ = m.to_dense(&dofs, "fuzz.pch");
        }
    }
});
