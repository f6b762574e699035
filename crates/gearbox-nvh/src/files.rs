//! Input files are read with a size cap: a model or descriptor file is kilobytes to a few
//! megabytes, so a file far beyond that is a mistake (a wrong path, a binary, a runaway export)
//! and is refused before it is read into memory.

use std::io::Read;
use std::path::Path;

/// The largest input file read, bytes (64 MiB).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The largest superelement matrix file, bytes (512 MiB): a dense 5000-DOF triangle in text.
pub const MAX_MATRIX_BYTES: u64 = 512 << 20;

/// The file's text, or why not (I/O error, over the cap, not UTF-8).
pub fn read_text(path: &Path) -> Result<String, String> {
    read_text_within(path, MAX_INPUT_BYTES, "an input file")
}

/// [`read_text`] with the cap of a superelement's matrix file.
pub fn read_matrix_text(path: &Path) -> Result<String, String> {
    read_text_within(path, MAX_MATRIX_BYTES, "a matrix file")
}

fn read_text_within(path: &Path, cap: u64, what: &str) -> Result<String, String> {
    let too_big = |n: u64| {
        format!(
            "the file has {n} bytes, more than the {} MiB {what} may have",
            cap >> 20
        )
    };
    let len = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if len > cap {
        return Err(too_big(len));
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .map_err(|e| e.to_string())?
        .take(cap + 1)
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())?;
    // The file may have grown since the metadata was read.
    if text.len() as u64 > cap {
        return Err(too_big(text.len() as u64));
    }
    Ok(text)
}
