//! The limits on the command line's numbers, each with the reason it exists (docs/files-and-limits.md's
//! "Limits" section lists them). A refusal names the argument, the value, what is allowed
//! and why.

use anyhow::anyhow;

use crate::model::params::show_number;

/// `--rtol`: the solver's relative tolerance.
pub const RTOL: (f64, f64) = (1e-10, 1e-4);
const RTOL_WHY: &str = "coarser tolerances cost more, not less (at 1e-3 the stick-slip \
    events chatter and the paper's move takes 100 times as long) and let the error control \
    accept steps that run away (rtol 1 ends with the piston 570 m out of its 40 mm \
    stroke); finer ones ask for more digits than the solver's double-precision Newton \
    iteration holds and take minutes per move";

/// `--sample-dt`: the interval of the CSV rows and recorded samples \[s\].
pub const SAMPLE_DT: (f64, f64) = (1e-6, 1.0);
const SAMPLE_DT_WHY: &str = "finer than 1 µs shows nothing new (the fastest of the \
    model's motions, the supply conduits', takes ~0.1 ms) and only fills the disk; \
    coarser than 1 s misses whole moves, which settle in ~0.1 s";

/// Default cap on the samples of a CSV or a recording (`--max-rows`).
pub const MAX_ROWS: u64 = 5_000_000;
/// Bytes of one CSV row, for the estimate in the message.
const CSV_ROW_BYTES: f64 = 230.0;

/// Default cap on the frames of `render` (`--max-frames`).
pub const MAX_FRAMES: u64 = 10_000;

/// `render --time-scale`: simulated seconds per second of playback.
pub const TIME_SCALE: (f64, f64) = (1e-4, 100.0);
const TIME_SCALE_WHY: &str = "slower than 1/10000 draws frames closer than the solution \
    changes (3 µs apart at 30 fps) and plans millions of them; faster than 100 skips \
    whole moves between frames";

fn in_range(arg: &str, v: f64, (lo, hi): (f64, f64), unit: &str, why: &str) -> anyhow::Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(anyhow!(
            "{arg} {}{unit} is not allowed: it must lie in [{}, {}]{unit}, because {why}",
            show_number(v),
            show_number(lo),
            show_number(hi)
        ))
    }
}

pub fn rtol(v: f64) -> anyhow::Result<()> {
    in_range("--rtol", v, RTOL, "", RTOL_WHY)
}

pub fn sample_dt(v: f64) -> anyhow::Result<()> {
    in_range("--sample-dt", v, SAMPLE_DT, " s", SAMPLE_DT_WHY)
}

pub fn time_scale(v: f64) -> anyhow::Result<()> {
    in_range("--time-scale", v, TIME_SCALE, "", TIME_SCALE_WHY)
}

/// Refuses a CSV or recording of more than `max` samples (`what` says which outputs).
pub fn rows(what: &str, duration: f64, dt: f64, max: u64) -> anyhow::Result<()> {
    let n = (duration / dt + 1e-9).floor() + 1.0;
    if n <= max as f64 {
        return Ok(());
    }
    Err(anyhow!(
        "{what} every --sample-dt {} s over {} s would hold {n:.3e} samples \
         (a CSV of about {}); at most {max} are written (about {} of CSV) unless you allow \
         more with --max-rows N, so that a slip of the sampling interval cannot fill the disk",
        show_number(dt),
        show_number(duration),
        bytes(n * CSV_ROW_BYTES),
        bytes(max as f64 * CSV_ROW_BYTES)
    ))
}

/// Refuses a render of more than `max` frames.
pub fn frames(n: u64, fps: f64, time_scale: f64, max: u64) -> anyhow::Result<()> {
    if n <= max {
        return Ok(());
    }
    Err(anyhow!(
        "render would draw {n} frames ({fps} fps at --time-scale {time_scale}: {:.1} min of \
         playback); at most {max} are drawn unless you allow more with --max-frames N, so \
         that a slip of --time-scale or --fps cannot run for hours and fill the disk",
        n as f64 / fps / 60.0
    ))
}

fn bytes(b: f64) -> String {
    match b {
        b if b >= 1e12 => format!("{:.1} TB", b / 1e12),
        b if b >= 1e9 => format!("{:.1} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.0} MB", b / 1e6),
        b => format!("{:.0} kB", b / 1e3),
    }
}

/// The most threads a study may ask for, per core: more only share the cores (each run is
/// CPU-bound) while every thread takes its own stack (`--jobs 100000` aborted).
pub const JOBS_PER_CORE: usize = 4;

/// `--jobs`: threads of a study, 1 … [`JOBS_PER_CORE`] × the cores; None: one per core.
pub fn jobs(v: Option<i64>) -> anyhow::Result<Option<usize>> {
    let Some(v) = v else { return Ok(None) };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = JOBS_PER_CORE * cores;
    match usize::try_from(v) {
        Ok(n) if (1..=max).contains(&n) => Ok(Some(n)),
        _ => Err(anyhow!(
            "--jobs {v} is not allowed: a whole number of threads in [1, {max}] ({JOBS_PER_CORE} \
             per core on this machine's {cores}; more only share the cores, each with its own \
             stack); leave it out for one per core"
        )),
    }
}

/// A count that must not be negative (`--seed`, `--max-rows`): the argument, its value and
/// what is allowed, instead of the command line's "unexpected argument" for `-1`.
pub fn count(arg: &str, v: i64) -> anyhow::Result<u64> {
    u64::try_from(v).map_err(|_| anyhow!("{arg} {v} is not allowed: a whole number >= 0"))
}
