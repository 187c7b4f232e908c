//! Output files that never cost the user a file.
//!
//! Every file a command writes (the CSV, the recording, PNG stills, frames and figures) goes
//! through this module, in two steps:
//!
//! 1. **Checked before anything is created** ([`OutputPlan::check`]): each output path is
//!    resolved as the OS will see it (symbolic links followed; for a name that does not exist
//!    yet, its folder is resolved) and refused when it is one of the command's inputs, another
//!    output of the same run, a folder, a dangling symbolic link, or lies in a missing folder.
//!    Files are compared by device and inode, so a second name (hard link, `./`, `..`) of an
//!    input is caught too.
//! 2. **Created without following a link and without truncating anything**:
//!    - a name that does not exist is created with `create_new` (`O_CREAT | O_EXCL`: it fails
//!      on anything already there, a dangling link included), so a run can never write
//!      through a link planted at a predictable name, and two runs racing for one name do not
//!      mix their bytes;
//!    - an existing regular file is never opened for writing: the new content goes to a
//!      temporary file beside it (same folder, so the rename cannot cross file systems) that
//!      is renamed over it only when the output is complete ([`Staged::commit`]). A refused,
//!      failed or interrupted run leaves the old file byte for byte as it was;
//!    - an existing device or pipe (`/dev/null`, `/dev/stdout`, a FIFO) is written in place:
//!      there is no file to protect and it cannot be renamed over.
//!
//! Streamed outputs (CSV, recording) pick between the first two by whether the name exists:
//! a new file grows in place while the run goes, so `tail -f` works and a killed run keeps
//! what was written; an existing one is only replaced at the end. Whole outputs written at
//! once (PNG) always go through a temporary file, so a full disk or a failed encoder never
//! leaves a partial or 0-byte picture under the requested name ([`write_whole`]).

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// Why an output was refused or could not be written. `arg` names the argument or the output
/// (`--csv`, `the recording`), `path` the path as the user gave it.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error(
        "{arg} `{path}` is the {input_arg} file{via}: a run never writes over one of its \
         inputs; choose another name"
    )]
    IsInput {
        arg: String,
        path: PathBuf,
        input_arg: String,
        via: String,
    },
    #[error(
        "{arg} `{path}` and {other_arg} `{other}` are the same file: two outputs of one run \
         cannot share a file; give each its own name"
    )]
    SameOutput {
        arg: String,
        path: PathBuf,
        other_arg: String,
        other: PathBuf,
    },
    #[error(
        "cannot write {arg} `{path}`: the folder `{folder}` does not exist; create it first or \
         choose a path in a writable folder"
    )]
    NoFolder {
        arg: String,
        path: PathBuf,
        folder: PathBuf,
    },
    #[error("{arg} `{path}` is a folder; give the name of a file")]
    IsFolder { arg: String, path: PathBuf },
    #[error("{arg} `{path}` is a file; give the name of a folder for the frames")]
    NotAFolder { arg: String, path: PathBuf },
    #[error(
        "{arg} `{path}` holds frames of an earlier render (`{first}`); hydropos does not \
         write over them: choose an empty or new folder, or remove them first"
    )]
    HoldsFrames {
        arg: String,
        path: PathBuf,
        first: String,
    },
    #[error(
        "{arg} `{path}` is a symbolic link to `{target}`, which does not exist; hydropos \
         does not follow such links: remove it or choose another name"
    )]
    DanglingLink {
        arg: String,
        path: PathBuf,
        target: PathBuf,
    },
    #[error(
        "{arg} `{path}` ends in .{ext}, but {arg} writes {what}: give a name ending in {allowed}"
    )]
    WrongExtension {
        arg: String,
        path: PathBuf,
        ext: String,
        what: &'static str,
        allowed: String,
    },
    #[error(
        "{arg} `{path}` is being written by another run of hydropos{by}: two runs never write \
         one file; wait for it to end or choose another name"
    )]
    Claimed {
        arg: String,
        path: PathBuf,
        by: String,
    },
    #[error("cannot write {arg} `{path}`: {reason}; choose a path in a writable folder")]
    Io {
        arg: String,
        path: PathBuf,
        reason: String,
    },
}

/// Checks `outputs` (`(argument, path)`) against `inputs` and each other before anything is
/// created (an [`OutputPlan`] built from the pairs).
pub fn check_pairs(
    inputs: &[(&str, &Path)],
    outputs: &[(&str, &Path, Format)],
) -> Result<(), OutputError> {
    let mut plan = OutputPlan::new();
    for (arg, p) in inputs {
        plan.input(arg, p);
    }
    for (arg, p, f) in outputs {
        plan.output(arg, p, *f);
    }
    plan.check()
}

/// What an output's bytes are, so that its name cannot promise another format: a figure
/// named `x.jpg` holds PNG bytes that a viewer trusting the name refuses, and `fit --out
/// fitted.csv` would hand TOML to a spreadsheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Format {
    /// In words, for the message ("a PNG picture").
    pub what: &'static str,
    /// The extensions (lower case, without the dot) that name it.
    pub exts: &'static [&'static str],
}

impl Format {
    pub const PNG: Format = Format {
        what: "a PNG picture",
        exts: &["png"],
    };
    pub const CSV: Format = Format {
        what: "CSV text",
        exts: &["csv", "txt"],
    };
    pub const TOML: Format = Format {
        what: "a TOML parameter file",
        exts: &["toml"],
    };
    pub const RRD: Format = Format {
        what: "a Rerun recording",
        exts: &["rrd"],
    };
    pub const FMU: Format = Format {
        what: "an FMU (a zip archive)",
        exts: &["fmu"],
    };
    pub const SVG_OR_PNG: Format = Format {
        what: "an SVG or PNG picture",
        exts: &["svg", "png"],
    };
    pub const CLIP: Format = Format {
        what: "a GIF, MP4 or WebM clip",
        exts: &["gif", "mp4", "webm"],
    };
    pub const TEXT: Format = Format {
        what: "text",
        exts: &["txt", "csv", "log"],
    };

    /// Refuses a name whose extension is that of another known format. A name without an
    /// extension, or with one no program reads as a format (`run.old`), is taken as it is.
    pub fn check(&self, arg: &str, path: &Path) -> Result<(), OutputError> {
        let Some(ext) = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
        else {
            return Ok(());
        };
        if self.exts.contains(&ext.as_str()) || !KNOWN_EXTENSIONS.contains(&ext.as_str()) {
            return Ok(());
        }
        Err(OutputError::WrongExtension {
            arg: arg.to_string(),
            path: path.to_path_buf(),
            ext,
            what: self.what,
            allowed: self
                .exts
                .iter()
                .map(|e| format!(".{e}"))
                .collect::<Vec<_>>()
                .join(" or "),
        })
    }
}

/// Extensions that promise a format: an output named with one of these must hold it.
const KNOWN_EXTENSIONS: &[&str] = &[
    "png", "jpg", "jpeg", "gif", "bmp", "tif", "tiff", "webp", "svg", "pdf", "eps", "mp4", "webm",
    "mkv", "avi", "mov", "rrd", "fmu", "zip", "gz", "csv", "tsv", "txt", "toml", "json", "yaml",
    "yml", "xlsx", "xls", "html", "mat", "h5",
];

/// [`write_whole`] of a text.
pub fn write_text(arg: &str, path: &Path, text: &str) -> Result<PathBuf, OutputError> {
    write_whole(arg, path, |w| w.write_all(text.as_bytes()))
}

/// What is at a path, as far as writing to it is concerned.
#[derive(Debug, Clone, PartialEq)]
enum Found {
    /// Nothing (the folder exists).
    Missing,
    /// A regular file (after links).
    File,
    /// A folder (after links).
    Folder,
    /// A device, pipe or socket (after links).
    Special,
    /// One of this process's open file descriptors (`/dev/stdout`, `/dev/fd/N`,
    /// `/proc/self/fd/N`, a shell's `>(…)`): written in place through a duplicate of it,
    /// whatever it leads to (a pipe, a terminal, or the file a shell redirected it to).
    Descriptor(i32),
    /// A symbolic link whose target does not exist.
    Dangling(PathBuf),
}

/// A path resolved for comparison: the real path (or the real folder and the name) and, when
/// it exists, its device and inode.
#[derive(Debug, Clone)]
struct Resolved {
    real: PathBuf,
    id: Option<(u64, u64)>,
    found: Found,
}

impl Resolved {
    fn same_as(&self, other: &Resolved) -> bool {
        match (self.id, other.id) {
            (Some(a), Some(b)) => a == b,
            _ => self.real == other.real,
        }
    }
}

fn io_error(arg: &str, path: &Path, e: &io::Error) -> OutputError {
    OutputError::Io {
        arg: arg.to_string(),
        path: path.to_path_buf(),
        reason: io_reason(e),
    }
}

/// An I/O error in words, without Rust's `(os error 28)` suffix.
pub fn io_reason(e: &io::Error) -> String {
    let s = e.to_string();
    match s.find(" (os error") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// The folder a file name lies in (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The descriptor a path names when it is one of this process's own: `/dev/fd/N`,
/// `/proc/self/fd/N`, `/proc/thread-self/fd/N` or `/proc/<our pid>/fd/N`, given so or reached
/// through symbolic links (`/dev/stdout` → `/proc/self/fd/1`).
fn own_descriptor(path: &Path) -> Option<i32> {
    let of = |p: &Path| -> Option<i32> {
        let s = p.to_str()?;
        let pid = format!("/proc/{}/fd/", std::process::id());
        let rest = [
            "/dev/fd/",
            "/proc/self/fd/",
            "/proc/thread-self/fd/",
            pid.as_str(),
        ]
        .iter()
        .find_map(|pre| s.strip_prefix(pre))?;
        rest.parse().ok()
    };
    let mut p = path.to_path_buf();
    // a chain of links, each hop read as written (a descriptor's own link names no path)
    for _ in 0..40 {
        if let Some(fd) = of(&p) {
            return Some(fd);
        }
        let next = std::fs::read_link(&p).ok()?;
        p = if next.is_absolute() {
            next
        } else {
            folder_of(&p).join(next)
        };
    }
    None
}

/// Resolves `path` (named `arg` in messages) without creating anything.
fn resolve(arg: &str, path: &Path) -> Result<Resolved, OutputError> {
    if let Some(fd) = own_descriptor(path) {
        let meta = std::fs::metadata(path).map_err(|e| io_error(arg, path, &e))?;
        return Ok(Resolved {
            real: path.to_path_buf(),
            id: Some((meta.dev(), meta.ino())),
            found: Found::Descriptor(fd),
        });
    }
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let folder = folder_of(path);
            let no_folder = || OutputError::NoFolder {
                arg: arg.to_string(),
                path: path.to_path_buf(),
                folder: folder.clone(),
            };
            let real_folder = std::fs::canonicalize(&folder).map_err(|_| no_folder())?;
            if !real_folder.is_dir() {
                return Err(no_folder());
            }
            let Some(name) = path.file_name() else {
                return Err(OutputError::IsFolder {
                    arg: arg.to_string(),
                    path: path.to_path_buf(),
                });
            };
            Ok(Resolved {
                real: real_folder.join(name),
                id: None,
                found: Found::Missing,
            })
        }
        Err(e) => Err(io_error(arg, path, &e)),
        Ok(link) => {
            let meta = match std::fs::metadata(path) {
                Ok(m) => m,
                Err(e) if link.file_type().is_symlink() && e.kind() == io::ErrorKind::NotFound => {
                    let target = std::fs::read_link(path).unwrap_or_default();
                    return Ok(Resolved {
                        real: path.to_path_buf(),
                        id: Some((link.dev(), link.ino())),
                        found: Found::Dangling(target),
                    });
                }
                Err(e) => return Err(io_error(arg, path, &e)),
            };
            let real = std::fs::canonicalize(path).map_err(|e| io_error(arg, path, &e))?;
            let found = if meta.is_dir() {
                Found::Folder
            } else if meta.is_file() {
                Found::File
            } else {
                Found::Special
            };
            Ok(Resolved {
                real,
                id: Some((meta.dev(), meta.ino())),
                found,
            })
        }
    }
}

/// The inputs and outputs of one run, checked together before anything is written.
#[derive(Debug, Default)]
pub struct OutputPlan {
    inputs: Vec<(String, PathBuf)>,
    files: Vec<(String, PathBuf, Format)>,
    folders: Vec<(String, PathBuf)>,
}

impl OutputPlan {
    pub fn new() -> Self {
        Self::default()
    }

    /// A file the run reads (`arg`: the argument that named it, e.g. `--scenario`).
    pub fn input(&mut self, arg: &str, path: &Path) -> &mut Self {
        self.inputs.push((arg.to_string(), path.to_path_buf()));
        self
    }

    /// A file the run writes, holding `format`.
    pub fn output(&mut self, arg: &str, path: &Path, format: Format) -> &mut Self {
        self.files
            .push((arg.to_string(), path.to_path_buf(), format));
        self
    }

    /// A folder the run writes numbered frames (`frame_00000.png`, …) into; it may not exist
    /// yet (it is then made), and must not hold frames already.
    pub fn frame_folder(&mut self, arg: &str, path: &Path) -> &mut Self {
        self.folders.push((arg.to_string(), path.to_path_buf()));
        self
    }

    /// Refuses the first output that would destroy or mix data, then claims every output for
    /// this process ([`claim`]): a second run naming one of them is refused now, at its
    /// start, not after all its work. Creates no output (the claims are hidden files beside
    /// them, removed at exit by [`release_claims`]); a claim that cannot be made because the
    /// folder cannot be written to refuses the run here, before anything else.
    pub fn check(&self) -> Result<(), OutputError> {
        let targets = self.check_names()?;
        let mut taken = Vec::new();
        for (arg, path, real) in targets {
            taken.push(claim_held(&arg, &path, &real)?);
        }
        // all or nothing: the claims become the process's only when every one was made
        hold(taken.into_iter().flatten());
        Ok(())
    }

    /// The checks of [`OutputPlan::check`] without the claims; returns what to claim as
    /// (argument, path as given, real path).
    fn check_names(&self) -> Result<Vec<(String, PathBuf, PathBuf)>, OutputError> {
        let mut claims = Vec::new();
        // checked after every name was compared with the others: a clash between outputs is
        // what the user must hear of first
        let mut formats = Vec::new();
        // An input that cannot be resolved was not read from disk (a built-in): nothing to
        // protect.
        let inputs: Vec<(&str, Resolved)> = self
            .inputs
            .iter()
            .filter_map(|(a, p)| resolve(a, p).ok().map(|r| (a.as_str(), r)))
            .collect();
        let mut outputs: Vec<(&str, &Path, Resolved)> = Vec::new();
        for (arg, path, format) in &self.files {
            let r = resolve(arg, path)?;
            match &r.found {
                Found::Folder => {
                    return Err(OutputError::IsFolder {
                        arg: arg.clone(),
                        path: path.clone(),
                    })
                }
                Found::Dangling(target) => {
                    return Err(OutputError::DanglingLink {
                        arg: arg.clone(),
                        path: path.clone(),
                        target: target.clone(),
                    })
                }
                Found::Missing | Found::File | Found::Special | Found::Descriptor(_) => {}
            }
            if let Some((input_arg, ir)) = inputs.iter().find(|(_, ir)| ir.same_as(&r)) {
                // name the input's real path when the output reaches it another way
                let via = if path.file_name() == ir.real.file_name()
                    && !std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
                {
                    String::new()
                } else {
                    format!(" (`{}`)", ir.real.display())
                };
                return Err(OutputError::IsInput {
                    arg: arg.clone(),
                    path: path.clone(),
                    input_arg: input_arg.to_string(),
                    via,
                });
            }
            // Two outputs to one device (`/dev/null` twice, or stdout) are harmless.
            if !matches!(r.found, Found::Special | Found::Descriptor(_)) {
                if let Some((other_arg, other, _)) =
                    outputs.iter().find(|(_, _, or)| or.same_as(&r))
                {
                    return Err(OutputError::SameOutput {
                        arg: arg.clone(),
                        path: path.clone(),
                        other_arg: other_arg.to_string(),
                        other: other.to_path_buf(),
                    });
                }
            }
            // Only files are named by format and claimed: a device or pipe takes any bytes
            // and is shared by design.
            if matches!(r.found, Found::Missing | Found::File) {
                formats.push((arg, path, format));
                claims.push((arg.clone(), path.clone(), r.real.clone()));
            }
            outputs.push((arg, path, r));
        }
        for (arg, path, format) in formats {
            format.check(arg, path)?;
        }
        for (arg, path) in &self.folders {
            check_frame_folder(arg, path)?;
            if let Some(name) = path.file_name() {
                if let Ok(parent) = std::fs::canonicalize(folder_of(path)) {
                    claims.push((arg.clone(), path.clone(), parent.join(name)));
                }
            }
            // A file output inside the frame folder under a frame's name would be overwritten
            // by a frame; only frame_NNNNN.png names are written there.
            if let Ok(real) = std::fs::canonicalize(path) {
                for (other_arg, other, or) in &outputs {
                    if or.real.parent() == Some(real.as_path())
                        && or
                            .real
                            .file_name()
                            .is_some_and(|n| is_frame_name(&n.to_string_lossy()))
                    {
                        return Err(OutputError::SameOutput {
                            arg: arg.clone(),
                            path: path.clone(),
                            other_arg: other_arg.to_string(),
                            other: other.to_path_buf(),
                        });
                    }
                }
            }
        }
        Ok(claims)
    }
}

/// A run's hold on one output name: `.<name>.claim` beside it, locked (`flock`) while the run
/// lives. The kernel drops the lock when the process ends however it ends, so a killed run's
/// claim file is taken over (and removed) by the next run; dropping the claim removes it.
#[derive(Debug)]
pub struct Claim {
    path: PathBuf,
    file: File,
}

impl Drop for Claim {
    fn drop(&mut self) {
        // Removed while still locked: a run that opened it meanwhile sees, once it gets the
        // lock, that the name no longer leads to its file, and makes a new one.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// The claim file of an output whose real path is `real`.
fn claim_path(real: &Path) -> PathBuf {
    let name = real
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    folder_of(real).join(format!(".{name}.claim"))
}

/// Claims the output `path` (named `arg`) for this process until the claim is dropped;
/// refused when another process holds it, or when its folder cannot be written to.
pub fn claim(arg: &str, path: &Path) -> Result<Claim, OutputError> {
    let r = resolve(arg, path)?;
    take_claim(arg, path, &claim_path(&r.real))
}

fn take_claim(arg: &str, path: &Path, at: &Path) -> Result<Claim, OutputError> {
    use std::fs::TryLockError;
    for _ in 0..100 {
        if std::fs::symlink_metadata(at).is_ok_and(|m| m.file_type().is_symlink()) {
            // a claim is never a link: one planted there is not followed
            let _ = std::fs::remove_file(at);
        }
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(at)
            .map_err(|e| io_error(arg, path, &e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let by = std::fs::read_to_string(at)
                    .ok()
                    .and_then(|s| s.trim().parse::<u32>().ok())
                    .map(|pid| format!(" (pid {pid})"))
                    .unwrap_or_default();
                return Err(OutputError::Claimed {
                    arg: arg.to_string(),
                    path: path.to_path_buf(),
                    by,
                });
            }
            Err(TryLockError::Error(e)) => return Err(io_error(arg, path, &e)),
        }
        // The lock holds only if the name still leads to the file locked (the run before may
        // have removed it between our open and our lock).
        let same = match (file.metadata(), std::fs::symlink_metadata(at)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        };
        if !same {
            continue;
        }
        let mut file = file;
        let _ = file.set_len(0);
        let _ = write!(file, "{}", std::process::id());
        return Ok(Claim {
            path: at.to_path_buf(),
            file,
        });
    }
    Err(OutputError::Io {
        arg: arg.to_string(),
        path: path.to_path_buf(),
        reason: format!("its claim `{}` keeps changing", at.display()),
    })
}

/// The claims this process holds (by claim path), released by [`release_claims`].
fn held() -> std::sync::MutexGuard<'static, Vec<Claim>> {
    use std::sync::{Mutex, OnceLock};
    static HELD: OnceLock<Mutex<Vec<Claim>>> = OnceLock::new();
    HELD.get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A claim for `real`, or none when this process holds it already (a plan checked twice).
fn claim_held(arg: &str, path: &Path, real: &Path) -> Result<Option<Claim>, OutputError> {
    let at = claim_path(real);
    if held().iter().any(|c| c.path == at) {
        return Ok(None);
    }
    take_claim(arg, path, &at).map(Some)
}

fn hold(claims: impl Iterator<Item = Claim>) {
    held().extend(claims);
}

/// Releases (and removes) every claim this process holds: call once the outputs are written
/// or given up, before the process exits (a process killed before is released by the
/// kernel, and its claim files removed by the next run of those outputs).
pub fn release_claims() {
    held().clear();
}

/// Whether a name is one of the frames `render` writes.
pub fn is_frame_name(name: &str) -> bool {
    name.strip_prefix("frame_")
        .and_then(|r| r.strip_suffix(".png"))
        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
}

fn check_frame_folder(arg: &str, path: &Path) -> Result<(), OutputError> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => {
            let entries = std::fs::read_dir(path).map_err(|e| io_error(arg, path, &e))?;
            let mut frames: Vec<String> = entries
                .filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| is_frame_name(n))
                .collect();
            frames.sort();
            match frames.first() {
                Some(first) => Err(OutputError::HoldsFrames {
                    arg: arg.to_string(),
                    path: path.to_path_buf(),
                    first: first.clone(),
                }),
                None => Ok(()),
            }
        }
        Ok(_) => Err(OutputError::NotAFolder {
            arg: arg.to_string(),
            path: path.to_path_buf(),
        }),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            if std::fs::symlink_metadata(path).is_ok() {
                return Err(OutputError::DanglingLink {
                    arg: arg.to_string(),
                    path: path.to_path_buf(),
                    target: std::fs::read_link(path).unwrap_or_default(),
                });
            }
            Ok(())
        }
        Err(e) => Err(io_error(arg, path, &e)),
    }
}

/// How a streamed output is being written.
#[derive(Debug)]
enum Mode {
    /// Created with `create_new` at the target; removed again if discarded.
    New,
    /// A temporary file beside an existing target, renamed over it on commit.
    Replace(tempfile::TempPath),
    /// A device or pipe written in place.
    InPlace,
}

/// An output being written, until it is committed, kept as incomplete, or discarded (dropping
/// it discards: a run that stops before deciding leaves nothing of its own behind and the old
/// file as it was).
#[derive(Debug)]
pub struct Staged {
    arg: String,
    /// The path as the user gave it (for messages).
    target: PathBuf,
    /// The file the output replaces: `target` with its symbolic links followed, so that a
    /// link the user named is written through, not replaced by a file.
    real: PathBuf,
    mode: Option<Mode>,
}

/// Where the data of an output ended up.
#[derive(Debug, Clone, PartialEq)]
pub enum Kept {
    /// At the requested name.
    AtTarget(PathBuf),
    /// Beside it: the requested name held a file that was left as it was.
    Beside { target: PathBuf, kept: PathBuf },
    /// Nowhere (the output held nothing worth keeping).
    Nothing,
}

impl Kept {
    /// The file that holds the data, if any.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Kept::AtTarget(p) | Kept::Beside { kept: p, .. } => Some(p),
            Kept::Nothing => None,
        }
    }
}

/// Opens `path` for a streamed output named `arg` in messages (see the module's rules).
pub fn create(arg: &str, path: &Path) -> Result<(File, Staged), OutputError> {
    let r = resolve(arg, path)?;
    let staged = |mode| Staged {
        arg: arg.to_string(),
        target: path.to_path_buf(),
        real: r.real.clone(),
        mode: Some(mode),
    };
    match r.found {
        Found::Missing => {
            let f = create_new(path).map_err(|e| io_error(arg, path, &e))?;
            Ok((f, staged(Mode::New)))
        }
        Found::File => {
            let (f, temp) = temp_replacing(&r.real)
                .map_err(|e| io_error(arg, path, &e))?
                .into_parts();
            Ok((f, staged(Mode::Replace(temp))))
        }
        Found::Special | Found::Descriptor(_) => {
            let f = open_in_place(&r.found, path).map_err(|e| io_error(arg, path, &e))?;
            Ok((f, staged(Mode::InPlace)))
        }
        Found::Folder => Err(OutputError::IsFolder {
            arg: arg.to_string(),
            path: path.to_path_buf(),
        }),
        Found::Dangling(target) => Err(OutputError::DanglingLink {
            arg: arg.to_string(),
            path: path.to_path_buf(),
            target,
        }),
    }
}

/// Creates a new file `<dir>/<stem>-<stamp>.<ext>` with `create_new`, trying `-2`, `-3`, …
/// when the name is taken (by a file, a folder or any link, dangling or not), so two runs in
/// one second never share a file and a link planted at the predictable name is never
/// followed. Returns the file, its path and its [`Staged`] (mode new).
pub fn create_stamped(
    arg: &str,
    dir: &Path,
    base: &str,
    ext: &str,
) -> Result<(File, PathBuf, Staged), OutputError> {
    for k in 1..10_000u32 {
        let path = stamped_name(dir, base, ext, k);
        match create_new(&path) {
            Ok(f) => {
                let staged = Staged {
                    arg: arg.to_string(),
                    target: path.clone(),
                    real: path.clone(),
                    mode: Some(Mode::New),
                };
                return Ok((f, path, staged));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io_error(arg, &path, &e)),
        }
    }
    let path = stamped_name(dir, base, ext, 1);
    Err(OutputError::Io {
        arg: arg.to_string(),
        reason: "10 000 files of that name and second exist already".into(),
        path,
    })
}

/// `YYYYMMDDTHHMMSSZ` for a moment: the stamp of every default output name (a moment before
/// 1970 or past jiff's range, which no clock gives, stamps as 1970).
pub fn utc_stamp(t: std::time::SystemTime) -> String {
    jiff::Timestamp::try_from(t)
        .unwrap_or(jiff::Timestamp::UNIX_EPOCH)
        .strftime("%Y%m%dT%H%M%SZ")
        .to_string()
}

/// `<dir>/<base>.<ext>` for k = 1, `<dir>/<base>-<k>.<ext>` after.
pub fn stamped_name(dir: &Path, base: &str, ext: &str, k: u32) -> PathBuf {
    if k <= 1 {
        dir.join(format!("{base}.{ext}"))
    } else {
        dir.join(format!("{base}-{k}.{ext}"))
    }
}

fn create_new(path: &Path) -> io::Result<File> {
    OpenOptions::new().write(true).create_new(true).open(path)
}

/// A temporary file in the folder of `path`, named after it and this process
/// (`.run.csv.<pid>.XXXXXX.part`), that removes itself unless persisted. The leftovers of
/// earlier runs of the same output that were killed (SIGKILL, a crash: nothing could remove
/// them) are removed first.
fn temp_beside(path: &Path) -> io::Result<tempfile::NamedTempFile> {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    remove_leftovers(&folder_of(path), &name);
    let prefix = format!(".{name}.{}.", std::process::id());
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(".part");
    // The file becomes the user's output: the mode a plain `File::create` gives (0666 less
    // the umask), not a temporary file's private 0600.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(folder_of(path))
}

/// Removes `.<name>.<pid>.XXXXXX.part` files in `folder` whose process is gone: the partial
/// outputs of runs that were killed. A file of a live process (another run writing the same
/// output now) is left alone; where there is no /proc to tell, nothing is removed.
///
/// The folder is read once per process (the first output written there): a frame sequence
/// writes thousands of files into one folder, and reading it again for each would cost
/// the square of its length.
fn remove_leftovers(folder: &Path, name: &str) {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    /// The leftovers found in a folder, as (`.<name>`, path), not yet removed.
    type Leftovers = Vec<(String, PathBuf)>;
    /// Per folder read.
    static FOUND: OnceLock<Mutex<HashMap<PathBuf, Leftovers>>> = OnceLock::new();
    let Ok(mut found) = FOUND.get_or_init(Mutex::default).lock() else {
        return;
    };
    let here = found
        .entry(folder.to_path_buf())
        .or_insert_with(|| leftovers_in(folder));
    let head = format!(".{name}");
    here.retain(|(h, path)| {
        if *h != head {
            return true;
        }
        // best effort: a leftover that cannot be removed does no harm
        let _ = std::fs::remove_file(path);
        false
    });
}

/// The `.<name>.<pid>.XXXXXX.part` files in `folder` whose process is gone, as (`.<name>`,
/// path).
fn leftovers_in(folder: &Path) -> Vec<(String, PathBuf)> {
    if !Path::new("/proc/self").exists() {
        return Vec::new();
    }
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|e| {
            let file = e.file_name();
            let (rest, _random) = file.to_str()?.strip_suffix(".part")?.rsplit_once('.')?;
            let (head, pid) = rest.rsplit_once('.')?;
            let pid = pid.parse::<u32>().ok()?;
            let dead = !Path::new("/proc").join(pid.to_string()).exists();
            (dead && head.starts_with('.')).then(|| (head.to_string(), e.path()))
        })
        .collect()
}

/// A temporary file beside the existing file `real`, with `real`'s permissions (a 600 file
/// stays private when it is replaced).
fn temp_replacing(real: &Path) -> io::Result<tempfile::NamedTempFile> {
    let temp = temp_beside(real)?;
    if let Ok(m) = std::fs::metadata(real) {
        std::fs::set_permissions(temp.path(), m.permissions())?;
    }
    Ok(temp)
}

/// A device, pipe or descriptor opened to be written where it is (never replaced).
fn open_in_place(found: &Found, path: &Path) -> io::Result<File> {
    match found {
        Found::Descriptor(fd) => duplicate(*fd),
        _ => OpenOptions::new().write(true).open(path),
    }
}

/// A duplicate of this process's descriptor `fd` (it shares the offset: output written to
/// `/dev/stdout` lands after what the program printed there, not over it).
fn duplicate(fd: i32) -> io::Result<File> {
    use std::os::fd::BorrowedFd;
    // SAFETY: `fd` is listed in /proc/self/fd (own_descriptor found it there), so it is open
    // for the duration of this borrow, which only duplicates it.
    let owned = unsafe { BorrowedFd::borrow_raw(fd) }.try_clone_to_owned()?;
    Ok(File::from(owned))
}

impl Staged {
    /// The requested path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Whether an existing file is being replaced (and so stays as it was unless committed).
    pub fn replaces(&self) -> bool {
        matches!(self.mode, Some(Mode::Replace(_)))
    }

    /// The output is complete: it takes the requested name (an existing file there is
    /// replaced now, in one rename). Call after the file was flushed and closed.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        if let Some(Mode::Replace(temp)) = self.mode.take() {
            // The data reaches the disk before the name does: a crash now leaves the old
            // file or the new one, never an empty one.
            if let Ok(f) = File::open(&temp) {
                let _ = f.sync_all();
            }
            temp.persist(&self.real)
                .map_err(|e| io_error(&self.arg, &self.target, &e.error))?;
        }
        Ok(self.target.clone())
    }

    /// The output is incomplete but holds something worth keeping: a new file stays where it
    /// is; when an existing file was to be replaced, that file is left as it was and the
    /// partial one is kept beside it as `<name>.incomplete` (`-2`, … if taken).
    pub fn keep_incomplete(mut self) -> Result<Kept, OutputError> {
        match self.mode.take() {
            Some(Mode::New) | Some(Mode::InPlace) | None => Ok(Kept::AtTarget(self.target.clone())),
            Some(Mode::Replace(temp)) => {
                let dir = folder_of(&self.real);
                let name = self
                    .real
                    .file_name()
                    .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
                let mut temp = temp;
                for k in 1..1000 {
                    let kept = stamped_name(&dir, &name, "incomplete", k);
                    match temp.persist_noclobber(&kept) {
                        Ok(()) => {
                            return Ok(Kept::Beside {
                                target: self.target.clone(),
                                kept,
                            })
                        }
                        Err(e) if e.error.kind() == io::ErrorKind::AlreadyExists => {
                            temp = e.path;
                        }
                        Err(e) => return Err(io_error(&self.arg, &kept, &e.error)),
                    }
                }
                Ok(Kept::Nothing)
            }
        }
    }

    /// The output holds nothing worth keeping: what this run created is removed (an existing
    /// file it was to replace is left as it was).
    pub fn discard(mut self) {
        self.discard_inner();
    }

    fn discard_inner(&mut self) {
        match self.mode.take() {
            Some(Mode::New) => {
                let _ = std::fs::remove_file(&self.target);
            }
            Some(Mode::Replace(temp)) => drop(temp),
            Some(Mode::InPlace) | None => {}
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        self.discard_inner();
    }
}

/// A whole output of a run that may have ended early (the events of an interrupted run): a
/// complete one is written as [`write_whole`] does; an incomplete one never replaces an
/// existing file, which is left as it was with the partial output beside it as
/// `<name>.incomplete` (a new name or a device takes it in place). Says where it went.
pub fn write_whole_or_incomplete(
    arg: &str,
    path: &Path,
    complete: bool,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<Kept, OutputError> {
    if complete {
        return write_whole(arg, path, write).map(Kept::AtTarget);
    }
    let (f, staged) = create(arg, path)?;
    let mut w = io::BufWriter::new(f);
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(|e| io_error(arg, path, &e))?;
    drop(w);
    staged.keep_incomplete()
}

/// Writes a whole output at once: into a temporary file beside `path`, renamed to `path`
/// only when `write` succeeded (replacing a file there; a name that was free must still be
/// free, so nothing that appeared meanwhile is overwritten). A failure leaves no partial or
/// 0-byte file and an existing file as it was. A device or pipe is written in place.
pub fn write_whole(
    arg: &str,
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<PathBuf, OutputError> {
    let r = resolve(arg, path)?;
    match r.found {
        Found::Folder => {
            return Err(OutputError::IsFolder {
                arg: arg.to_string(),
                path: path.to_path_buf(),
            })
        }
        Found::Dangling(target) => {
            return Err(OutputError::DanglingLink {
                arg: arg.to_string(),
                path: path.to_path_buf(),
                target,
            })
        }
        Found::Special | Found::Descriptor(_) => {
            let mut f = open_in_place(&r.found, path).map_err(|e| io_error(arg, path, &e))?;
            write(&mut f)
                .and_then(|()| f.flush())
                .map_err(|e| io_error(arg, path, &e))?;
            return Ok(path.to_path_buf());
        }
        Found::Missing | Found::File => {}
    }
    // An existing file is replaced where it really is (a link the user named stays a link).
    let (temp, target) = if r.found == Found::File {
        (temp_replacing(&r.real), r.real.as_path())
    } else {
        (temp_beside(path), path)
    };
    let mut temp = temp.map_err(|e| io_error(arg, path, &e))?;
    {
        let mut w = io::BufWriter::new(temp.as_file_mut());
        write(&mut w)
            .and_then(|()| w.flush())
            .map_err(|e| io_error(arg, path, &e))?;
    }
    temp.as_file()
        .sync_all()
        .map_err(|e| io_error(arg, path, &e))?;
    let done = if r.found == Found::Missing {
        temp.persist_noclobber(target)
    } else {
        temp.persist(target)
    };
    done.map_err(|e| io_error(arg, path, &e.error))?;
    Ok(path.to_path_buf())
}

/// A temporary file for a whole output that another program writes by name (ffmpeg's
/// clip): in the folder of the target's real path, so that a small or full `$TMPDIR` cannot
/// fail a clip whose destination has room, and the rename at the end moves no bytes. It is
/// named `.NAME.<pid>.XXXXXX.part` like every temporary, so a killed run's is removed by the
/// next; it is removed when dropped. A device or descriptor target (`/dev/stdout`) has no
/// folder to write beside: its temporary is in the temp folder, copied in at the end.
pub fn temp_for(arg: &str, path: &Path) -> Result<tempfile::NamedTempFile, OutputError> {
    let r = resolve(arg, path)?;
    let temp = match r.found {
        Found::Missing => temp_beside(path),
        Found::File => temp_replacing(&r.real),
        Found::Special | Found::Descriptor(_) => tempfile::Builder::new()
            .prefix(".hydropos-output-")
            .suffix(".part")
            .tempfile(),
        Found::Folder => {
            return Err(OutputError::IsFolder {
                arg: arg.to_string(),
                path: path.to_path_buf(),
            })
        }
        Found::Dangling(target) => {
            return Err(OutputError::DanglingLink {
                arg: arg.to_string(),
                path: path.to_path_buf(),
                target,
            })
        }
    };
    temp.map_err(|e| io_error(arg, path, &e))
}

/// Puts a complete temporary file of [`temp_for`] under its name: renamed over an existing
/// file (its mode kept) or to a name that must still be free, or copied into a device.
pub fn commit_temp(
    arg: &str,
    path: &Path,
    temp: tempfile::NamedTempFile,
) -> Result<PathBuf, OutputError> {
    let r = resolve(arg, path)?;
    let err = |e: &io::Error| io_error(arg, path, e);
    match r.found {
        Found::Special | Found::Descriptor(_) => {
            let mut f = open_in_place(&r.found, path).map_err(|e| err(&e))?;
            let mut from = temp.reopen().map_err(|e| err(&e))?;
            io::copy(&mut from, &mut f)
                .and_then(|_| f.flush())
                .map_err(|e| err(&e))?;
        }
        Found::Missing | Found::File => {
            temp.as_file().sync_all().map_err(|e| err(&e))?;
            let done = if r.found == Found::Missing {
                temp.persist_noclobber(path)
            } else {
                temp.persist(&r.real)
            };
            done.map_err(|e| err(&e.error))?;
        }
        Found::Folder => {
            return Err(OutputError::IsFolder {
                arg: arg.to_string(),
                path: path.to_path_buf(),
            })
        }
        Found::Dangling(target) => {
            return Err(OutputError::DanglingLink {
                arg: arg.to_string(),
                path: path.to_path_buf(),
                target,
            })
        }
    }
    Ok(path.to_path_buf())
}

/// A temporary file in `dir` for an output that will take a stamped name there
/// ([`commit_stamped`]).
pub fn temp_in(arg: &str, dir: &Path, base: &str) -> Result<tempfile::NamedTempFile, OutputError> {
    temp_beside(&dir.join(base)).map_err(|e| io_error(arg, dir, &e))
}

/// Gives a complete temporary file of [`temp_in`] the first free stamped name (see
/// [`create_stamped`]) in `dir`, by a rename. Returns the name used.
pub fn commit_stamped(
    arg: &str,
    dir: &Path,
    base: &str,
    ext: &str,
    temp: tempfile::NamedTempFile,
) -> Result<PathBuf, OutputError> {
    let (file, path, staged) = create_stamped(arg, dir, base, ext)?;
    drop(file);
    temp.persist(&path)
        .map_err(|e| io_error(arg, &path, &e.error))?;
    let mut staged = staged;
    staged.mode = None;
    Ok(path)
}

/// [`write_whole`] under a stamped new name (see [`create_stamped`]): the first free one of
/// `<base>.<ext>`, `<base>-2.<ext>`, … Returns the name used.
pub fn write_whole_stamped(
    arg: &str,
    dir: &Path,
    base: &str,
    ext: &str,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<PathBuf, OutputError> {
    let (file, path, staged) = create_stamped(arg, dir, base, ext)?;
    // The stamped name is ours now (created empty, O_EXCL); the content is written beside it
    // and renamed over it, so a failure removes the empty placeholder.
    drop(file);
    let mut temp = temp_beside(&path).map_err(|e| io_error(arg, &path, &e))?;
    {
        let mut w = io::BufWriter::new(temp.as_file_mut());
        write(&mut w)
            .and_then(|()| w.flush())
            .map_err(|e| io_error(arg, &path, &e))?;
    }
    temp.persist(&path)
        .map_err(|e| io_error(arg, &path, &e.error))?;
    // The name now holds the content: nothing of ours to remove.
    let mut staged = staged;
    staged.mode = None;
    Ok(path)
}

/// Encodes an RGBA picture as PNG into `w` (errors in words, not the encoder's debug form).
pub fn encode_png_rgba(w: &mut dyn Write, pixels: &[u8], size: [u32; 2]) -> io::Result<()> {
    encode_png(w, pixels, size, image::ExtendedColorType::Rgba8)
}

/// Encodes an RGB picture as PNG into `w`.
pub fn encode_png_rgb(w: &mut dyn Write, pixels: &[u8], size: [u32; 2]) -> io::Result<()> {
    encode_png(w, pixels, size, image::ExtendedColorType::Rgb8)
}

fn encode_png(
    w: &mut dyn Write,
    pixels: &[u8],
    [width, height]: [u32; 2],
    color: image::ExtendedColorType,
) -> io::Result<()> {
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(w)
        .write_image(pixels, width, height, color)
        .map_err(|e| match e {
            image::ImageError::IoError(io) => io,
            other => io::Error::other(other.to_string()),
        })
}

/// A streamed text output written in whole lines: lines are gathered and written at line
/// boundaries, and when a write fails (a full disk) the file is cut back to the last whole
/// line, so it never ends in half a row. `tag` of each line (e.g. its time) tells how far the
/// file holds the data.
#[derive(Debug)]
pub struct LineFile {
    file: File,
    buf: Vec<u8>,
    /// Bytes in the file, all whole lines.
    written: u64,
    /// Tag of the last line in the buffer, and of the last line written.
    tag_pending: Option<f64>,
    tag_written: Option<f64>,
    lines_written: u64,
    lines_pending: u64,
}

const LINE_BUFFER: usize = 1 << 16;

impl LineFile {
    pub fn new(file: File) -> Self {
        Self {
            file,
            buf: Vec::with_capacity(LINE_BUFFER + 512),
            written: 0,
            tag_pending: None,
            tag_written: None,
            lines_written: 0,
            lines_pending: 0,
        }
    }

    /// Adds one line (without its newline).
    pub fn line(&mut self, text: &str, tag: Option<f64>) -> io::Result<()> {
        self.buf.extend_from_slice(text.as_bytes());
        self.buf.push(b'\n');
        self.lines_pending += 1;
        if tag.is_some() {
            self.tag_pending = tag;
        }
        if self.buf.len() >= LINE_BUFFER {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the gathered lines; on failure cuts the file back to its last whole line.
    pub fn flush(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        match self.file.write_all(&self.buf) {
            Ok(()) => {
                self.written += self.buf.len() as u64;
                self.lines_written += self.lines_pending;
                self.tag_written = self.tag_pending.or(self.tag_written);
                self.buf.clear();
                self.lines_pending = 0;
                Ok(())
            }
            Err(e) => {
                // A device (/dev/full) cannot be cut; a file can.
                let _ = self.file.set_len(self.written);
                self.buf.clear();
                self.lines_pending = 0;
                Err(e)
            }
        }
    }

    /// Whole lines in the file, and the tag of the last one.
    pub fn written(&self) -> (u64, Option<f64>) {
        (self.lines_written, self.tag_written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_stamps_are_calendar_dates() {
        let t = std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(0);
        assert_eq!(utc_stamp(t), "19700101T000000Z");
        // 2026-12-14 18:43:12 UTC
        let t = std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(1_797_273_792);
        assert_eq!(utc_stamp(t), "20261214T184312Z");
        // a leap day
        let t = std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(951_782_400);
        assert_eq!(utc_stamp(t), "20000229T000000Z");
    }

    /// An output written whole gets the mode of a plain new file (the umask applies), not
    /// the temporary file's 0600.
    #[cfg(unix)]
    #[test]
    fn an_output_written_whole_is_readable_like_a_new_file() {
        use std::os::unix::fs::PermissionsExt;
        let d = tempfile::tempdir().unwrap();
        let plain = d.path().join("plain.txt");
        std::fs::write(&plain, b"x").unwrap();
        let out = d.path().join("out.txt");
        write_whole("--out", &out, |w| w.write_all(b"y")).unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&out), mode(&plain));
    }

    #[test]
    fn frame_names() {
        assert!(is_frame_name("frame_00000.png"));
        assert!(is_frame_name("frame_123456.png"));
        assert!(!is_frame_name("frame_.png"));
        assert!(!is_frame_name("frame_0a.png"));
        assert!(!is_frame_name("still.png"));
    }

    #[test]
    fn a_new_file_is_created_and_an_existing_one_replaced_only_on_commit() {
        let d = tempfile::tempdir().unwrap();
        let new = d.path().join("new.csv");
        let (mut f, s) = create("--csv", &new).unwrap();
        assert!(!s.replaces());
        f.write_all(b"a\n").unwrap();
        assert_eq!(
            std::fs::read(&new).unwrap(),
            b"a\n",
            "a new file grows in place"
        );
        assert_eq!(s.commit().unwrap(), new);

        let old = d.path().join("old.csv");
        std::fs::write(&old, b"old").unwrap();
        let (mut f, s) = create("--csv", &old).unwrap();
        assert!(s.replaces());
        f.write_all(b"new").unwrap();
        drop(f);
        assert_eq!(
            std::fs::read(&old).unwrap(),
            b"old",
            "untouched until commit"
        );
        s.commit().unwrap();
        assert_eq!(std::fs::read(&old).unwrap(), b"new");
        // no temporary left
        let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(names.len(), 2);
    }

    #[test]
    fn discarding_removes_only_what_the_run_made() {
        let d = tempfile::tempdir().unwrap();
        let new = d.path().join("new.rrd");
        let (_, s) = create("--record", &new).unwrap();
        drop(s);
        assert!(!new.exists(), "a new file is removed again");
        let old = d.path().join("old.rrd");
        std::fs::write(&old, b"d\n").unwrap();
        let (mut f, s) = create("--record", &old).unwrap();
        f.write_all(b"partial").unwrap();
        s.discard();
        assert_eq!(std::fs::read(&old).unwrap(), b"d\n");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn an_incomplete_replacement_is_kept_beside_the_old_file() {
        let d = tempfile::tempdir().unwrap();
        let old = d.path().join("run.csv");
        std::fs::write(&old, b"old").unwrap();
        let (mut f, s) = create("--csv", &old).unwrap();
        f.write_all(b"part").unwrap();
        let kept = s.keep_incomplete().unwrap();
        let beside = d.path().join("run.csv.incomplete");
        assert_eq!(
            kept,
            Kept::Beside {
                target: old.clone(),
                kept: beside.clone()
            }
        );
        assert_eq!(std::fs::read(&old).unwrap(), b"old");
        assert_eq!(std::fs::read(&beside).unwrap(), b"part");
    }

    #[test]
    fn links_are_never_followed_when_creating() {
        let d = tempfile::tempdir().unwrap();
        let victim = d.path().join("victim");
        let link = d.path().join("rec.rrd");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        let e = create("--record", &link).unwrap_err().to_string();
        assert!(
            e.contains("symbolic link") && e.contains("does not exist"),
            "{e}"
        );
        assert!(!victim.exists());
        // A stamped name skips a planted link.
        let planted = stamped_name(d.path(), "session-X", "rrd", 1);
        std::os::unix::fs::symlink(&victim, &planted).unwrap();
        let (_, path, s) = create_stamped("the recording", d.path(), "session-X", "rrd").unwrap();
        assert_eq!(path, stamped_name(d.path(), "session-X", "rrd", 2));
        s.commit().unwrap();
        assert!(!victim.exists());
    }

    #[test]
    fn the_plan_refuses_inputs_other_outputs_folders_and_missing_folders() {
        let d = tempfile::tempdir().unwrap();
        let input = d.path().join("s.toml");
        std::fs::write(&input, b"x").unwrap();
        let hard = d.path().join("hard.toml");
        std::fs::hard_link(&input, &hard).unwrap();
        let soft = d.path().join("soft.csv");
        std::os::unix::fs::symlink(&input, &soft).unwrap();
        let dotted = d.path().join("sub/../s.toml");
        std::fs::create_dir(d.path().join("sub")).unwrap();
        for out in [&input, &hard, &soft, &dotted] {
            let e = OutputPlan::new()
                .input("--scenario", &input)
                .output("--csv", out, Format::CSV)
                .check()
                .unwrap_err();
            assert!(matches!(e, OutputError::IsInput { .. }), "{out:?}: {e}");
        }
        let x = d.path().join("x");
        let e = OutputPlan::new()
            .output("--csv", &x, Format::CSV)
            .output("--record", &x, Format::RRD)
            .check()
            .unwrap_err();
        assert!(matches!(e, OutputError::SameOutput { .. }), "{e}");
        let e = OutputPlan::new()
            .output("--csv", d.path(), Format::CSV)
            .check()
            .unwrap_err();
        assert!(matches!(e, OutputError::IsFolder { .. }), "{e}");
        let e = OutputPlan::new()
            .output("--csv", &d.path().join("no/x.csv"), Format::CSV)
            .check()
            .unwrap_err();
        assert!(matches!(e, OutputError::NoFolder { .. }), "{e}");
        OutputPlan::new()
            .input("--scenario", &input)
            .output("--csv", &d.path().join("a.csv"), Format::CSV)
            .output("--record", &d.path().join("a.rrd"), Format::RRD)
            .output("--x", Path::new("/dev/null"), Format::CSV)
            .output("--y", Path::new("/dev/null"), Format::CSV)
            .check()
            .unwrap();
    }

    #[test]
    fn whole_outputs_leave_nothing_when_they_fail() {
        let d = tempfile::tempdir().unwrap();
        let old = d.path().join("old.png");
        std::fs::write(&old, b"old").unwrap();
        let new = d.path().join("new.png");
        for p in [&old, &new] {
            let e = write_whole("--out", p, |w| {
                w.write_all(b"half")?;
                Err(io::Error::from_raw_os_error(28))
            })
            .unwrap_err()
            .to_string();
            assert!(e.contains("No space left on device"), "{e}");
            assert!(!e.contains("os error"), "{e}");
        }
        assert_eq!(std::fs::read(&old).unwrap(), b"old");
        assert!(!new.exists());
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
        write_whole("--out", &new, |w| w.write_all(b"png")).unwrap();
        assert_eq!(std::fs::read(&new).unwrap(), b"png");
    }

    #[test]
    fn a_full_device_cuts_nothing_and_a_line_file_ends_in_whole_lines() {
        let (f, s) = create("--csv", Path::new("/dev/full")).unwrap();
        let mut lf = LineFile::new(f);
        lf.line("t,z", None).unwrap();
        assert!(lf.flush().is_err());
        assert_eq!(lf.written(), (0, None));
        s.discard();
        assert!(Path::new("/dev/full").exists());
    }

    /// A claimed output is refused to a second claimer, named with the holder's pid, and
    /// free again (its claim file gone) once the claim is dropped; a name promising another
    /// format is refused.
    #[test]
    fn a_claimed_output_is_refused_until_released_and_extensions_match() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("run.csv");
        let held = claim("--csv", &out).unwrap();
        // a second open file description: the lock is not shared with the first
        let e = claim("--csv", &out).unwrap_err().to_string();
        assert!(
            e.contains("being written by another run")
                && e.contains(&format!("pid {}", std::process::id())),
            "{e}"
        );
        drop(held);
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
        drop(claim("--csv", &out).unwrap());
        let e = OutputPlan::new()
            .output("--plot", &d.path().join("fig.jpg"), Format::PNG)
            .check()
            .unwrap_err();
        assert!(matches!(e, OutputError::WrongExtension { .. }), "{e}");
        OutputPlan::new()
            .output("--plot", &d.path().join("fig"), Format::PNG)
            .output("--csv", &d.path().join("run.old"), Format::CSV)
            .check()
            .unwrap();
        release_claims();
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
    }

    /// The partial output of a killed run (SIGKILL leaves its `.NAME.<pid>.XXXX.part`) is
    /// removed by the next run of that output; one of a live process is not.
    #[test]
    fn the_leftovers_of_a_killed_run_are_removed_by_the_next() {
        let d = tempfile::tempdir().unwrap();
        let dead = d.path().join(".run.csv.4194999999.AbCdEf.part");
        let live = d
            .path()
            .join(format!(".run.csv.{}.XyZ123.part", std::process::id()));
        let other = d.path().join(".other.csv.4194999999.AbCdEf.part");
        for f in [&dead, &live, &other] {
            std::fs::write(f, b"partial").unwrap();
        }
        let out = d.path().join("run.csv");
        write_whole("--csv", &out, |w| w.write_all(b"t,z\n")).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"t,z\n");
        assert!(!dead.exists(), "the killed run's leftover is removed");
        assert!(live.exists(), "a live writer's file is left alone");
        assert!(other.exists(), "another output's file is left alone");
        let names: Vec<String> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
    }
}
