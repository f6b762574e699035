//! The `gearbox-nvh` command-line tool as a library: the commands (`cli`), FMU packaging
//! (`package`) and the export of the cross-check cases (`crosscheck`).

pub mod cli;
pub mod crosscheck;
pub mod package;
