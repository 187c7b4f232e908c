//! Clips for slides: frames encoded as GIF (pure Rust, the `image` crate's encoder) or as
//! MP4 / WebM through the system's `ffmpeg`, on a thread of their own so that encoding
//! overlaps drawing. The encoder writes into a private temporary file; the caller copies it
//! to the user's name whole ([`hydropos_core::outputs::write_whole`]) only when every frame is in.

use std::io::{self, BufWriter, Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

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

/// Checks that `ffmpeg` runs; the message says how to install it.
pub fn check_ffmpeg() -> Result<(), String> {
    match Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
    {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(format!("`ffmpeg -version` failed ({s}); {INSTALL}")),
        Err(e) => Err(format!("`ffmpeg` is not on PATH ({e}); {INSTALL}")),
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
}

impl VideoEncoder {
    /// Starts an encoder of `size` = [width, height] frames at `fps` frames per second.
    pub fn start(format: VideoFormat, size: [u32; 2], fps: f64) -> io::Result<Self> {
        let suffix = format!(".{}", format.ext());
        let file = tempfile::Builder::new()
            .prefix(".hydropos-clip-")
            .suffix(&suffix)
            .tempfile()?;
        // A few frames in flight: enough to keep both cores busy, little memory (2.8 MB each
        // at 1280×720).
        let (tx, rx) = sync_channel::<RgbImage>(3);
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
        })
    }

    pub fn format(&self) -> VideoFormat {
        self.format
    }

    /// Queues a frame (waits while the queue is full). An error means the encoder has
    /// stopped; [`finish`](Self::finish) says why.
    pub fn push(&mut self, frame: RgbImage) -> io::Result<()> {
        match &self.tx {
            Some(tx) => tx
                .send(frame)
                .map_err(|_| io::Error::other("the encoder stopped")),
            None => Err(io::Error::other("the encoder was finished")),
        }
    }

    /// Ends the clip: waits for the encoder and returns the temporary file holding it
    /// (removed when dropped).
    pub fn finish(mut self) -> io::Result<tempfile::NamedTempFile> {
        self.tx = None;
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(Ok(()))) => self
                .file
                .take()
                .ok_or_else(|| io::Error::other("the encoder was finished")),
            Some(Ok(Err(e))) => Err(e),
            Some(Err(_)) => Err(io::Error::other("the encoder thread panicked")),
            None => Err(io::Error::other("the encoder was finished")),
        }
    }
}

impl Drop for VideoEncoder {
    fn drop(&mut self) {
        // Abandoned (an error or Ctrl-C): close the queue so the worker ends; ffmpeg sees the
        // end of its input and exits. The temporary file is removed with `self.file`.
        self.tx = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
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
