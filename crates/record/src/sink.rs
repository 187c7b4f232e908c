//! The `.rrd` file sink: Rerun's encoder writing through a buffer that the recorder flushes at
//! least once a second, and that keeps the first I/O error so it can be reported in words
//! (Rerun's own file sink only logs it).

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rerun::external::re_log_encoding::rrd::{CrateVersion, EncodingOptions};
use rerun::external::re_log_encoding::{EncodeError, Encoder};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

use hydropos_core::outputs::{self, Kept, OutputError, Staged};

/// Why the file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    #[error("{0}")]
    Create(#[source] std::io::Error),
    /// The first write error, in the operating system's words.
    #[error("{0}")]
    Write(String),
    #[error("{0}")]
    Encode(#[from] EncodeError),
    #[error("the recording's writer panicked")]
    Poisoned,
}

/// The most chunks the file's footer indexes. Rerun keeps the index in memory until the file
/// closes (a row of about 1.6 KB per chunk, and its copy as the footer is built): past this a
/// recording goes on without one, so the recorder's memory stays under 60 MB however long it
/// runs (issue 23; 1800 s simulated with a bound of 16 000 peaked at 59.9 MB). A lossless
/// recording writes about 10 chunks per simulated second, the window's about 7 per second of
/// real time: the footer lasts about 1400 s simulated and half an hour of the window.
pub const FOOTER_MAX_CHUNKS: u64 = 14_000;

/// A writer that counts bytes and remembers the first error.
struct Counting {
    out: Box<dyn Write + Send>,
    written: Arc<AtomicU64>,
    error: Arc<Mutex<Option<String>>>,
}

impl Counting {
    fn note<T>(&self, r: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &r {
            if let Ok(mut slot) = self.error.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
        }
        r
    }
}

impl Write for Counting {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.out.write(buf);
        let n = self.note(r)?;
        self.written.fetch_add(n as u64, Ordering::Relaxed);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.out.flush();
        self.note(r)
    }
}

/// Shared view of a file sink: bytes written and the first error.
#[derive(Clone)]
pub struct FileHandle {
    pub path: PathBuf,
    written: Arc<AtomicU64>,
    error: Arc<Mutex<Option<String>>>,
    encoder: Arc<Mutex<Option<Encoder<Counting>>>>,
    /// Chunks written, and at most how many the footer indexes (none: no footer).
    chunks: Arc<AtomicU64>,
    max_indexed: Option<u64>,
    /// How the file was created (see [`hydropos_core::outputs`]): settled when the recording ends.
    staged: Arc<Mutex<Option<Staged>>>,
}

impl FileHandle {
    /// Bytes handed to the OS so far.
    pub fn bytes(&self) -> u64 {
        self.written.load(Ordering::Relaxed)
    }

    /// Whether the file's footer was given up, and after how many chunks (its memory bound).
    pub fn index_dropped(&self) -> Option<u64> {
        self.max_indexed
            .filter(|&max| self.chunks.load(Ordering::Relaxed) > max)
    }

    /// The first write error, if any.
    pub fn error(&self) -> Option<String> {
        self.error.lock().ok().and_then(|e| e.clone())
    }

    /// Writes the end-of-stream marker and footer and closes the file.
    pub fn finish(&self) -> Result<(), SinkError> {
        let mut guard = self.encoder.lock().map_err(|_| SinkError::Poisoned)?;
        if let Some(mut enc) = guard.take() {
            let r = enc.finish().and_then(|()| enc.flush_blocking());
            if let Err(e) = r {
                // The I/O error underneath says more than the encoder's.
                return Err(self.error().map_or(SinkError::Encode(e), SinkError::Write));
            }
        }
        Ok(())
    }

    /// After [`FileHandle::finish`]: a complete recording takes its name (replacing a file
    /// there); an incomplete one with samples is kept (beside an existing file, which stays
    /// as it was); one without samples is removed. A file written through a plain writer
    /// (tests) has nothing to settle.
    pub fn settle(&self, complete: bool, has_samples: bool) -> Result<Kept, OutputError> {
        let staged = self.staged.lock().ok().and_then(|mut s| s.take());
        match staged {
            None => Ok(Kept::AtTarget(self.path.clone())),
            Some(s) if complete => s.commit().map(Kept::AtTarget),
            Some(s) if has_samples => s.keep_incomplete(),
            Some(s) => {
                s.discard();
                Ok(Kept::Nothing)
            }
        }
    }
}

/// Why the file sink could not be made.
#[derive(Debug)]
pub enum CreateError {
    /// Refused by the output rules, or not creatable.
    Output(OutputError),
    /// Created, but its header could not be written (a full disk); it is removed again.
    Write {
        path: std::path::PathBuf,
        reason: String,
    },
}

impl From<OutputError> for CreateError {
    fn from(e: OutputError) -> Self {
        CreateError::Output(e)
    }
}

/// A Rerun [`LogSink`] that encodes into an `.rrd` file.
pub struct RrdFileSink {
    handle: FileHandle,
}

impl RrdFileSink {
    /// Creates the file by the rules of [`hydropos_core::outputs`] (a new name with `create_new`, an
    /// existing file replaced only when the recording is complete); `stamped`: `path` is a
    /// default name, and `-2`, `-3`, … are tried when it is taken. `footer`: keep an index of
    /// every chunk for the file's end (its memory grows with the recording, so long sessions
    /// go without). Returns the sink, its handle and the path actually used.
    pub fn create(
        path: &Path,
        stamped: bool,
        footer: bool,
    ) -> Result<(Self, FileHandle), CreateError> {
        let (file, path, staged) = if stamped {
            let dir = path.parent().unwrap_or(Path::new("."));
            let base = path
                .file_stem()
                .map_or_else(|| "session".into(), |s| s.to_string_lossy().into_owned());
            outputs::create_stamped("the recording", dir, &base, "rrd")?
        } else {
            let (f, s) = outputs::create("the recording", path)?;
            (f, path.to_path_buf(), s)
        };
        // On failure the staged file is dropped, which removes what was created.
        let (sink, handle) = Self::with_writer(
            &path,
            Box::new(BufWriter::with_capacity(1 << 16, file)),
            footer.then_some(FOOTER_MAX_CHUNKS),
        )
        .map_err(|e| CreateError::Write {
            path,
            reason: e.to_string(),
        })?;
        if let Ok(mut slot) = handle.staged.lock() {
            *slot = Some(staged);
        }
        Ok((sink, handle))
    }

    /// The same on any writer; `path` names it in messages; `footer`: the most chunks it
    /// indexes (none: no footer).
    pub fn with_writer(
        path: &Path,
        out: Box<dyn Write + Send>,
        footer: Option<u64>,
    ) -> Result<(Self, FileHandle), SinkError> {
        let written = Arc::new(AtomicU64::new(0));
        let error = Arc::new(Mutex::new(None));
        let w = Counting {
            out,
            written: written.clone(),
            error: error.clone(),
        };
        let mut enc =
            Encoder::new_eager(CrateVersion::LOCAL, EncodingOptions::PROTOBUF_COMPRESSED, w)?;
        // The header reaches the file now: a full disk is reported before the run.
        enc.flush_blocking()
            .map_err(|e| match error.lock().ok().and_then(|e| e.clone()) {
                Some(io) => SinkError::Write(io),
                None => SinkError::Encode(e),
            })?;
        if footer.is_none() {
            enc.do_not_emit_footer();
        }
        let handle = FileHandle {
            path: path.to_path_buf(),
            written,
            error,
            encoder: Arc::new(Mutex::new(Some(enc))),
            chunks: Arc::new(AtomicU64::new(0)),
            max_indexed: footer,
            staged: Arc::new(Mutex::new(None)),
        };
        Ok((
            Self {
                handle: handle.clone(),
            },
            handle,
        ))
    }
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        let Ok(mut guard) = self.handle.encoder.lock() else {
            return;
        };
        if self.handle.error().is_some() {
            return;
        }
        if let Some(enc) = guard.as_mut() {
            let h = &self.handle;
            // the chunk one past the bound
            if matches!(msg, LogMsg::ArrowMsg(..))
                && Some(h.chunks.fetch_add(1, Ordering::Relaxed)) == h.max_indexed
            {
                // the footer's index lets its memory go; the file stays readable whole
                enc.do_not_emit_footer();
            }
            if let Err(e) = enc.append(&msg) {
                if let Ok(mut slot) = h.error.lock() {
                    slot.get_or_insert_with(|| e.to_string());
                }
            }
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        let mut guard = self
            .handle
            .encoder
            .lock()
            .map_err(|_| SinkFlushError::failed("the recording's writer panicked"))?;
        if let Some(enc) = guard.as_mut() {
            if let Err(e) = enc.flush_blocking() {
                return Err(SinkFlushError::failed(
                    self.handle.error().unwrap_or_else(|| e.to_string()),
                ));
            }
        }
        match self.handle.error() {
            Some(e) => Err(SinkFlushError::failed(e)),
            None => Ok(()),
        }
    }
}
