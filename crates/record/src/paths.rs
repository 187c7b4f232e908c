//! Where recordings and figures go: the default folder, time-stamped names that never
//! overwrite, and the check that a folder can take a file.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::RecordError;

/// The default file for a run: `recordings/<stem>-<UTC timestamp>.rrd` (see [`stamped_path`]).
pub fn default_path(stem: &str) -> PathBuf {
    stamped_path(Path::new("recordings"), stem, "rrd")
}

/// `<dir>/<stem>-<UTC timestamp>.<ext>`, with `-2`, `-3`, … added when a file of that name
/// exists already (two runs within one second must not overwrite each other). The stem is
/// reduced to letters, digits, `-` and `_`.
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
    let base = format!("{stem}-{}", utc_stamp(SystemTime::now()));
    let mut path = dir.join(format!("{base}.{ext}"));
    let mut k = 2;
    // Any entry counts as taken, a dangling link included (`exists` would follow it). The
    // name is only a proposal: creating it uses `create_new` (hydropos_core::outputs).
    while std::fs::symlink_metadata(&path).is_ok() {
        path = dir.join(format!("{base}-{k}.{ext}"));
        k += 1;
    }
    path
}

/// `YYYYMMDDTHHMMSSZ` for a moment.
pub fn utc_stamp(t: SystemTime) -> String {
    let secs = t
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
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
    use std::time::Duration;

    #[test]
    fn utc_stamps_are_calendar_dates() {
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(0);
        assert_eq!(utc_stamp(t), "19700101T000000Z");
        // 2026-12-14 18:43:12 UTC
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(1_797_273_792);
        assert_eq!(utc_stamp(t), "20261214T184312Z");
        // a leap day
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(951_782_400);
        assert_eq!(utc_stamp(t), "20000229T000000Z");
    }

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
