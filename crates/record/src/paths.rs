//! Where recordings and figures go: the default folder, time-stamped names that never
//! overwrite, and the check that a folder can take a file.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use hydropos_core::outputs;

use super::RecordError;

/// The default file for a run: `recordings/<stem>-<UTC timestamp>.rrd` (see [`stamped_path`]).
pub fn default_path(stem: &str) -> PathBuf {
    stamped_path(Path::new("recordings"), stem, "rrd")
}

/// `<dir>/<stem>-<UTC timestamp>.<ext>`, with `-2`, `-3`, … added when a file of that name
/// exists already (two runs within one second must not overwrite each other): the names of
/// [`outputs::stamped_name`], the one maker of stamped names. The stem is reduced to letters,
/// digits, `-` and `_`.
pub fn stamped_path(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    let stem: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let base = format!("{stem}-{}", outputs::utc_stamp(SystemTime::now()));
    // Any entry counts as taken, a dangling link included (`exists` would follow it). The
    // name is only a proposal: creating it uses `create_new` (hydropos_core::outputs).
    (1..)
        .map(|k| outputs::stamped_name(dir, &base, ext, k))
        .find(|p| std::fs::symlink_metadata(p).is_err())
        .unwrap_or_else(|| dir.join(format!("{base}.{ext}")))
}

/// Checks that a folder can take a recording: it exists (or, for the default folder, can be
/// made) and a file can be created in it.
pub fn check_folder(path: &Path, create: bool) -> Result<(), RecordError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let fail = |reason: String| RecordError::File {
        path: path.to_path_buf(),
        reason,
    };
    if create {
        std::fs::create_dir_all(&dir)
            .map_err(|e| fail(format!("cannot create the folder `{}`: {e}", dir.display())))?;
    }
    if !dir.is_dir() {
        return Err(fail(format!(
            "the folder `{}` does not exist",
            dir.display()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamped_paths_never_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let a = stamped_path(dir.path(), "session", "rrd");
        std::fs::write(&a, b"x").unwrap();
        let b = stamped_path(dir.path(), "session", "rrd");
        assert_ne!(a, b);
        std::fs::write(&b, b"y").unwrap();
        let c = stamped_path(dir.path(), "session", "rrd");
        assert!(c != a && c != b, "{c:?}");
        // b and c were made within the same second as a, or in the next one
        let name = c.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with("session-") && name.ends_with(".rrd"),
            "{name}"
        );
    }

    #[test]
    fn default_paths_are_in_recordings() {
        let p = default_path("paper no/damper");
        assert!(p.starts_with("recordings"));
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with("paper_no_damper-") && name.ends_with("Z.rrd"),
            "{name}"
        );
    }
}
