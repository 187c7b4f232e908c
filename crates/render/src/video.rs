//! Clips for slides: frames encoded as GIF (pure Rust, the `image` crate's encoder) or as
//! MP4 / WebM through the system's `ffmpeg`, on a thread of their own so that encoding
//! overlaps drawing. The encoder writes into a temporary file beside the destination; the caller
//! renames it to the user's name ([`hydropos_core::outputs::commit_temp`]) only when every frame
//! is in.

use std::io::{self, BufWriter, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use image::RgbImage;

/// What a clip is encoded as, from the file name's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    Gif,
    Mp4,
    Webm,
}

impl VideoFormat {
    /// The format a path's extension names, or a message naming the ones allowed.
    pub fn from_path(path: &Path) -> Result<Self, String> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("gif") => Ok(Self::Gif),
            Some("mp4") => Ok(Self::Mp4),
            Some("webm") => Ok(Self::Webm),
            _ => Err(format!(
                "--video `{}`: the name must end in .gif, .mp4 or .webm (the clip's format)",
                path.display()
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Gif => "GIF",
            Self::Mp4 => "MP4 (H.264)",
            Self::Webm => "WebM (VP9)",
        }
    }

    /// The file name's extension for this format.
    pub fn ext(self) -> &'static str {
        match self {
            Self::Gif => "gif",
            Self::Mp4 => "mp4",
            Self::Webm => "webm",
        }
    }

    /// Whether this format is encoded by `ffmpeg`.
    pub fn needs_ffmpeg(self) -> bool {
        self != Self::Gif
    }
}

/// How long ffmpeg may go without answering: `-version`, taking a frame, or finishing the
/// clip after its last frame \[s\]. `HYDROPOS_FFMPEG_TIMEOUT_S` sets it (a slow machine
/// encoding a long 1080p clip may want more); past it ffmpeg is killed and the clip fails
/// with that reason instead of hanging.
pub fn ffmpeg_timeout() -> Duration {
    let s = std::env::var("HYDROPOS_FFMPEG_TIMEOUT_S")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0)
        .unwrap_or(30.0);
    Duration::from_secs_f64(s.min(86_400.0))
}

/// Checks that `ffmpeg` runs, within [`ffmpeg_timeout`]; the message says how to install it.
pub fn check_ffmpeg() -> Result<(), String> {
    let mut child = match Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => return Err(format!("`ffmpeg` is not on PATH ({e}); {INSTALL}")),
    };
    let limit = ffmpeg_timeout();
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(s)) if s.success() => return Ok(()),
            Ok(Some(s)) => return Err(format!("`ffmpeg -version` failed ({s}); {INSTALL}")),
            Ok(None) if start.elapsed() >= limit => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "`ffmpeg -version` did not answer within {:.0} s and was stopped; {INSTALL}",
                    limit.as_secs_f64()
                ));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(e) => return Err(format!("`ffmpeg -version` could not be waited for: {e}")),
        }
    }
}

const INSTALL: &str = "MP4 and WebM clips are encoded by the system's ffmpeg: install it \
    (Debian/Ubuntu: `apt-get install ffmpeg`), or write a .gif, which needs nothing";

/// Frames of a sequence `dt` apart over a span of `duration` (both ends included); the last
/// lands on the end when dt divides it (0.3 / 0.1 is 2.999...).
pub fn frame_count(duration: f64, dt: f64) -> u64 {
    let n = (duration / dt + 1e-9).floor();
    if n.is_finite() && n < 1e15 {
        n as u64 + 1
    } else {
        u64::MAX
    }
}

/// GIF frame delays are whole hundredths of a second: the delay a frame rate gets \[cs\].
pub fn gif_delay_cs(fps: f64) -> u32 {
    (100.0 / fps).round().clamp(1.0, 65535.0) as u32
}

/// An encoder running on its own thread: frames go in through a short queue (so drawing
/// runs ahead of encoding by at most a few frames), the encoded clip lands in a temporary
/// file.
pub struct VideoEncoder {
    tx: Option<SyncSender<RgbImage>>,
    worker: Option<JoinHandle<io::Result<()>>>,
    file: Option<tempfile::NamedTempFile>,
    format: VideoFormat,
    /// ffmpeg's process id, to stop it when it stops answering.
    ffmpeg: Option<u32>,
}

impl VideoEncoder {
    /// Starts an encoder of `size` = [width, height] frames at `fps` frames per second,
    /// writing into `file`: a temporary file beside the clip's destination
    /// ([`hydropos_core::outputs::temp_for`]), not in `$TMPDIR`, so that a small or full
    /// temp folder cannot fail a clip whose destination has room. It is removed if the clip
    /// fails.
    pub fn start(
        format: VideoFormat,
        size: [u32; 2],
        fps: f64,
        file: tempfile::NamedTempFile,
    ) -> io::Result<Self> {
        // A few frames in flight: enough to keep both cores busy, little memory (2.8 MB each
        // at 1280×720).
        let (tx, rx) = sync_channel::<RgbImage>(3);
        let mut ffmpeg = None;
        let worker = match format {
            VideoFormat::Gif => {
                let out = file.reopen()?;
                let delay = gif_delay_cs(fps);
                std::thread::Builder::new()
                    .name("gif encoder".into())
                    .spawn(move || encode_gif(rx, out, size, delay))?
            }
            VideoFormat::Mp4 | VideoFormat::Webm => {
                let mut child = spawn_ffmpeg(format, size, fps, file.path())?;
                ffmpeg = Some(child.id());
                let stdin = child
                    .stdin
                    .take()
                    .ok_or_else(|| io::Error::other("ffmpeg's input could not be opened"))?;
                std::thread::Builder::new()
                    .name("ffmpeg feeder".into())
                    .spawn(move || feed_ffmpeg(rx, stdin, child))?
            }
        };
        Ok(Self {
            tx: Some(tx),
            worker: Some(worker),
            file: Some(file),
            format,
            ffmpeg,
        })
    }

    pub fn format(&self) -> VideoFormat {
        self.format
    }

    /// Queues a frame (waits while the queue is full, at most [`ffmpeg_timeout`] for ffmpeg).
    /// An error means the encoder has stopped; [`finish`](Self::finish) says why.
    pub fn push(&mut self, frame: RgbImage) -> io::Result<()> {
        let Some(tx) = &self.tx else {
            return Err(io::Error::other("the encoder was finished"));
        };
        if self.ffmpeg.is_none() {
            // our own encoder thread (GIF): no outside process to time, so wait on the queue
            if tx.send(frame).is_ok() {
                return Ok(());
            }
            return Err(self.why_stopped());
        }
        let limit = ffmpeg_timeout();
        let start = Instant::now();
        let mut frame = frame;
        loop {
            let Some(tx) = &self.tx else {
                return Err(io::Error::other("the encoder was finished"));
            };
            match tx.try_send(frame) {
                Ok(()) => return Ok(()),
                Err(TrySendError::Disconnected(_)) => return Err(self.why_stopped()),
                Err(TrySendError::Full(f)) => {
                    if start.elapsed() >= limit {
                        self.stop_ffmpeg();
                        return Err(io::Error::other(format!(
                            "ffmpeg took no frame for {:.0} s and was stopped (HYDROPOS_FFMPEG_TIMEOUT_S sets how long it may take)",
                            limit.as_secs_f64()
                        )));
                    }
                    frame = f;
                    std::thread::sleep(Duration::from_millis(2));
                }
            }
        }
    }

    /// Why the encoder thread ended before its last frame (a full disk, ffmpeg's own error):
    /// its error, so that the message says the reason and not only that it stopped.
    fn why_stopped(&mut self) -> io::Error {
        self.tx = None;
        match self.join() {
            Some(Ok(Err(e))) => e,
            Some(Err(_)) => io::Error::other("the encoder thread panicked"),
            _ => io::Error::other("the encoder stopped"),
        }
    }

    /// Kills ffmpeg (it stopped answering, or the clip is abandoned).
    fn stop_ffmpeg(&mut self) {
        if let Some(pid) = self.ffmpeg.take() {
            if let Ok(pid) = i32::try_from(pid) {
                // SAFETY: a signal to the process group of the child this encoder started
                // (not yet waited for: the feeder thread reaps it after its pipe breaks).
                unsafe {
                    libc::kill(-pid, libc::SIGKILL);
                }
            }
        }
    }

    /// Waits for the encoder thread, at most [`ffmpeg_timeout`] when ffmpeg encodes
    /// (ffmpeg is stopped after that).
    fn join(&mut self) -> Option<std::thread::Result<io::Result<()>>> {
        let w = self.worker.take()?;
        if self.ffmpeg.is_some() {
            let limit = ffmpeg_timeout();
            let start = Instant::now();
            while !w.is_finished() {
                if start.elapsed() >= limit {
                    self.stop_ffmpeg();
                    let _ = w.join();
                    return Some(Ok(Err(io::Error::other(format!(
                        "ffmpeg did not finish the clip within {:.0} s of its last frame and was stopped (HYDROPOS_FFMPEG_TIMEOUT_S sets how long it may take)",
                        limit.as_secs_f64()
                    )))));
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        let r = w.join();
        // the feeder has waited for ffmpeg: its pid is no longer ours to signal
        self.ffmpeg = None;
        Some(r)
    }

    /// Ends the clip: waits for the encoder and returns the temporary file holding it
    /// (removed when dropped), checked to be a file of its format (an encoder that exits
    /// without error but writes nothing, or something else, is an error).
    pub fn finish(mut self) -> io::Result<tempfile::NamedTempFile> {
        self.tx = None;
        let file = match self.join() {
            Some(Ok(Ok(()))) => self
                .file
                .take()
                .ok_or_else(|| io::Error::other("the encoder was finished"))?,
            Some(Ok(Err(e))) => return Err(e),
            Some(Err(_)) => return Err(io::Error::other("the encoder thread panicked")),
            None => return Err(io::Error::other("the encoder was finished")),
        };
        check_container(self.format, file.path())?;
        Ok(file)
    }
}

/// Whether `path` starts as a file of `format` does (GIF's "GIF8", MP4's "ftyp" box, WebM's
/// EBML header).
fn check_container(format: VideoFormat, path: &Path) -> io::Result<()> {
    let mut head = [0u8; 12];
    let n = std::fs::File::open(path)?.read(&mut head)?;
    let ok = match format {
        VideoFormat::Gif => n >= 4 && &head[..4] == b"GIF8",
        VideoFormat::Mp4 => n >= 8 && &head[4..8] == b"ftyp",
        VideoFormat::Webm => n >= 4 && head[..4] == [0x1A, 0x45, 0xDF, 0xA3],
    };
    if ok {
        Ok(())
    } else {
        Err(io::Error::other(format!(
            "the encoder ended without error but wrote {} (not a valid {} file): check the ffmpeg on PATH",
            if n == 0 {
                "nothing".to_string()
            } else {
                format!("{n}+ bytes of something else")
            },
            format.name()
        )))
    }
}

impl Drop for VideoEncoder {
    fn drop(&mut self) {
        // Abandoned (an error or Ctrl-C): close the queue so the worker ends; ffmpeg sees the
        // end of its input and exits (or is stopped after the timeout). The temporary file is
        // removed with `self.file`.
        self.tx = None;
        // the clip is abandoned: nothing of ffmpeg's is wanted any more (a stalled one would
        // otherwise outlive an interrupted run)
        if self.worker.as_ref().is_some_and(|w| !w.is_finished()) {
            self.stop_ffmpeg();
        }
        let _ = self.join();
    }
}

fn encode_gif(
    rx: Receiver<RgbImage>,
    out: std::fs::File,
    [w, h]: [u32; 2],
    delay_cs: u32,
) -> io::Result<()> {
    let err = |e: gif::EncodingError| match e {
        gif::EncodingError::Io(io) => io,
        other => io::Error::other(other.to_string()),
    };
    let (w, h) = (
        u16::try_from(w).map_err(|_| io::Error::other("a GIF is at most 65535 pixels wide"))?,
        u16::try_from(h).map_err(|_| io::Error::other("a GIF is at most 65535 pixels high"))?,
    );
    // The first frame trains the clip's global palette, so the encoder starts with it.
    let mut frames = rx.into_iter();
    let Some(first) = frames.next() else {
        return Err(io::Error::other("the clip has no frames"));
    };
    let mut palette = super::gif_palette::GifPalette::train(first.as_raw());
    let mut enc = gif::Encoder::new(BufWriter::new(out), w, h, &palette.rgb()).map_err(err)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(err)?;
    for img in std::iter::once(first).chain(frames) {
        let mut frame = gif::Frame::from_indexed_pixels(w, h, palette.indices(img.as_raw()), None);
        frame.delay = delay_cs.min(u16::MAX as u32) as u16;
        enc.write_frame(&frame).map_err(err)?;
    }
    // Writes the trailer and flushes.
    enc.into_inner().map_err(err)?.flush()
}

fn spawn_ffmpeg(format: VideoFormat, [w, h]: [u32; 2], fps: f64, out: &Path) -> io::Result<Child> {
    let mut cmd = Command::new("ffmpeg");
    cmd.args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
        .args(["-s", &format!("{w}x{h}"), "-framerate", &format!("{fps}")])
        .args(["-i", "-", "-an"])
        // 4:2:0 chroma needs even sides: an odd side gets one pixel of padding.
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]);
    match format {
        VideoFormat::Mp4 => cmd.args([
            "-c:v",
            "libx264",
            "-preset",
            "veryfast",
            "-crf",
            "20",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
        ]),
        _ => cmd.args([
            "-c:v",
            "libvpx-vp9",
            "-b:v",
            "0",
            "-crf",
            "32",
            "-deadline",
            "realtime",
            "-cpu-used",
            "8",
            "-pix_fmt",
            "yuv420p",
            "-f",
            "webm",
        ]),
    };
    cmd.arg(out)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // its own process group, so that stopping it stops whatever it started too (a child
    // holding its stderr open would keep the clip waiting); the run stops it on Ctrl-C
    #[cfg(unix)]
    std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
    cmd.spawn()
        .map_err(|e| io::Error::new(e.kind(), format!("starting ffmpeg failed: {e}; {INSTALL}")))
}

fn feed_ffmpeg(rx: Receiver<RgbImage>, stdin: ChildStdin, mut child: Child) -> io::Result<()> {
    let mut stdin = BufWriter::new(stdin);
    let mut fed = Ok(());
    for img in rx {
        if let Err(e) = stdin.write_all(img.as_raw()) {
            fed = Err(e);
            break;
        }
    }
    let fed = fed.and_then(|()| stdin.flush());
    drop(stdin);
    let mut errors = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut errors);
    }
    let status = child.wait()?;
    if !status.success() {
        let said = errors.trim();
        return Err(io::Error::other(format!(
            "ffmpeg failed ({status}){}",
            if said.is_empty() {
                String::new()
            } else {
                format!(": {}", said.lines().last().unwrap_or(said))
            }
        )));
    }
    fed
}
