//! The window's CSV export: the plotted samples over a time range, in SI units, written whole
//! under a new stamped name through [`hydropos_core::outputs`] (never over a file).

use std::io::Write;
use std::path::Path;
use std::time::SystemTime;

use super::history::{History, Series};

/// The CSV header: `t` and the plotted signals by their names in the one table of signals.
pub fn header() -> String {
    let mut h = vec!["t"];
    h.extend(Series::ALL.iter().map(|s| s.signal().name));
    h.join(",")
}

/// The samples with `t0 <= t <= t1` as CSV rows (SI units, shortest exact decimal).
fn write_rows(out: &mut dyn Write, h: &History, lo: usize, hi: usize) -> std::io::Result<()> {
    writeln!(out, "{}", header())?;
    for i in lo..hi {
        write!(out, "{}", h.t[i])?;
        for s in Series::ALL {
            write!(out, ",{}", h.values(s)[i])?;
        }
        writeln!(out)?;
    }
    Ok(())
}

/// Writes the samples in `t0 ..= t1` \[s\] to `<dir>/samples-<UTC time>.csv` (the folder made
/// on first use) and says what was written, or why nothing was.
pub fn write_csv(h: &History, dir: &Path, t0: f64, t1: f64) -> anyhow::Result<String> {
    let lo = h.t.partition_point(|&t| t < t0);
    let hi = h.t.partition_point(|&t| t <= t1);
    if hi <= lo {
        anyhow::bail!("no samples between t = {t0} and {t1} s");
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("cannot create the folder `{}`: {e}", dir.display()))?;
    let base = format!(
        "samples-{}",
        hydropos_core::outputs::utc_stamp(SystemTime::now())
    );
    let path =
        hydropos_core::outputs::write_whole_stamped("Export CSV", dir, &base, "csv", |out| {
            write_rows(out, h, lo, hi)
        })?;
    Ok(format!(
        "wrote {} samples, t = {} .. {} s, to {}",
        hi - lo,
        h.t[lo],
        h.t[hi - 1],
        path.display()
    ))
}
