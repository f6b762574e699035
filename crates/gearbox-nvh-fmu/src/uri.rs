//! `fmuResourceLocation` parsing: the URI of the FMU's unzipped `resources/` directory.
//!
//! Accepted (what masters actually pass): `file:///abs/path`, `file:/abs/path`,
//! `file://localhost/abs/path`, with percent-encoding (`%20`) or raw spaces, with or without a
//! trailing slash; also a plain absolute path (some masters pass one). Other hosts and schemes
//! are refused. A null or empty location means "no resources": the built-in benchmark is used.

use std::path::PathBuf;

/// The model file the packager writes into `resources/`.
pub const MODEL_FILE: &str = "model.json";

/// The directory a resource location names, or why it cannot be used.
pub fn resource_dir(location: &str) -> Result<PathBuf, String> {
    let loc = location.trim();
    let path = if let Some(rest) = strip_prefix_ci(loc, "file:") {
        if let Some(after) = rest.strip_prefix("//") {
            // authority form: file://host/path
            let (host, path) = match after.find('/') {
                Some(i) => (&after[..i], &after[i..]),
                None => (after, "/"),
            };
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(format!(
                    "resource location {location:?}: host {host:?} is not local"
                ));
            }
            path.to_string()
        } else if rest.starts_with('/') {
            rest.to_string()
        } else {
            return Err(format!(
                "resource location {location:?}: not an absolute file URI"
            ));
        }
    } else if loc.starts_with('/') {
        loc.to_string()
    } else {
        return Err(format!(
            "resource location {location:?}: only file URIs (file:///path) are supported"
        ));
    };
    let decoded =
        percent_decode(&path).map_err(|e| format!("resource location {location:?}: {e}"))?;
    Ok(PathBuf::from(decoded))
}

fn strip_prefix_ci<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    if s.len() >= prefix.len() && s[..prefix.len()].eq_ignore_ascii_case(prefix) {
        Some(&s[prefix.len()..])
    } else {
        None
    }
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent-escape at byte {i}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "percent-decoded path is not UTF-8".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_of_file_uris() {
        let want = PathBuf::from("/tmp/my fmu/resources");
        for loc in [
            "file:///tmp/my%20fmu/resources",
            "file:/tmp/my%20fmu/resources",
            "file://localhost/tmp/my%20fmu/resources",
            "file:///tmp/my fmu/resources",
            "FILE:///tmp/my%20fmu/resources",
            "/tmp/my fmu/resources",
        ] {
            assert_eq!(resource_dir(loc).unwrap(), want, "{loc}");
        }
        assert_eq!(
            resource_dir("file:///tmp/r/").unwrap(),
            PathBuf::from("/tmp/r/")
        );
        assert_eq!(
            resource_dir("file:///tmp/%C3%A9").unwrap(),
            PathBuf::from("/tmp/\u{e9}")
        );
        assert!(resource_dir("file://server/share").is_err());
        assert!(resource_dir("http://x/y").is_err());
        assert!(resource_dir("file:///bad%zz").is_err());
        assert!(resource_dir("relative/path").is_err());
    }
}
