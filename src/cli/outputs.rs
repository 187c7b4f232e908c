//! Output files of a command: checked before anything runs (each in a writable folder, none
//! of them one of the command's inputs or another output), and written whole or not at all
//! (to a temporary file beside it, renamed over the target only when complete), so a refused
//! or failed run leaves existing files as they were.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};

/// The path as the file system names it (the folder resolved when the file does not exist).
fn resolved(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    match (dir.canonicalize(), p.file_name()) {
        (Ok(d), Some(n)) => d.join(n),
        _ => p.to_path_buf(),
    }
}

fn folder_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Checks the outputs (`(flag, path)`) against the inputs (`(flag, path)`) and each other,
/// and that each can be written, before anything is created.
pub fn check(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    for (k, (flag, out)) in outputs.iter().enumerate() {
        let r = resolved(out);
        for (iflag, inp) in inputs {
            if resolved(inp) == r {
                return Err(anyhow!(
                    "{flag} `{}` is the {iflag} file: a run never writes over one of its inputs; choose another file",
                    out.display()
                ));
            }
        }
        for (oflag, other) in &outputs[..k] {
            if resolved(other) == r {
                return Err(anyhow!(
                    "{flag} and {oflag} both name `{}`: give each output its own file",
                    out.display()
                ));
            }
        }
        if r.is_dir() {
            return Err(anyhow!(
                "{flag} `{}` is a folder; give a file name",
                out.display()
            ));
        }
        let dir = folder_of(out);
        if !dir.is_dir() {
            return Err(anyhow!(
                "{flag} `{}`: the folder `{}` does not exist; create it or choose another path",
                out.display(),
                dir.display()
            ));
        }
        let probe = dir.join(format!(".hydropos-probe-{}-{k}", std::process::id()));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&probe)
        {
            Ok(_) => {
                let _ = std::fs::remove_file(&probe);
            }
            Err(e) => {
                return Err(anyhow!(
                    "{flag} `{}`: cannot write in the folder `{}` ({e}); choose a writable folder",
                    out.display(),
                    dir.display()
                ))
            }
        }
    }
    Ok(())
}

/// A temporary path beside `target`, with the same extension (the PNG writer goes by it).
pub fn partial_path(target: &Path) -> PathBuf {
    let stem = target
        .file_stem()
        .map_or("output".into(), |s| s.to_string_lossy().into_owned());
    let ext = target
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    folder_of(target).join(format!(".{stem}.partial-{}{ext}", std::process::id()))
}

/// Writes `target` whole or not at all: `write` fills a temporary file beside it, which is
/// renamed over `target` only when `write` succeeds (and removed when it fails).
pub fn write_whole(
    target: &Path,
    what: &str,
    write: impl FnOnce(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let tmp = partial_path(target);
    let r = write(&tmp).and_then(|()| {
        std::fs::rename(&tmp, target)
            .with_context(|| format!("cannot write the {what} file `{}`", target.display()))
    });
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// [`write_whole`] for text.
pub fn write_text(target: &Path, what: &str, text: &str) -> anyhow::Result<()> {
    write_whole(target, what, |tmp| {
        std::fs::write(tmp, text)
            .with_context(|| format!("cannot write the {what} file `{}`", target.display()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_over_an_input_or_another_output_is_refused() {
        let dir = std::env::temp_dir();
        let input = dir.join(format!("hydropos-outputs-test-{}.toml", std::process::id()));
        std::fs::write(&input, "x").unwrap();
        let e = check(&[("--params", &input)], &[("--out", &input)]).unwrap_err();
        assert!(e.to_string().contains("is the --params file"), "{e}");
        let other = dir.join("hydropos-outputs-other.csv");
        let e = check(&[], &[("--csv", &other), ("--plot", &other)]).unwrap_err();
        assert!(e.to_string().contains("both name"), "{e}");
        let e = check(&[], &[("--csv", Path::new("/no/such/folder/x.csv"))]).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(check(&[("--params", &input)], &[("--csv", &other)]).is_ok());
        // A failed write leaves the old file as it was.
        std::fs::write(&other, "old").unwrap();
        let r = write_whole(&other, "CSV", |_| Err(anyhow!("boom")));
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&other).unwrap(), "old");
        write_text(&other, "CSV", "new").unwrap();
        assert_eq!(std::fs::read_to_string(&other).unwrap(), "new");
        let _ = std::fs::remove_file(&input);
        let _ = std::fs::remove_file(&other);
    }
}
