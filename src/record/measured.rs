//! A measurement in a recording: each measured column at `measured/<name>` on the
//! `sim_time` timeline, in SI units like `signals/<name>` (points, not lines, labelled with
//! the file), and `measured/p1_minus_p2` when both pressures are measured.

use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

use crate::measured::{Measurement, Signal};

use super::TIMELINE;

/// Logs the measurement once, at the start of the recording (nothing when there is none).
pub(super) fn log(rec: &RecordingStream, m: Option<&Measurement>) -> RecordingStreamResult<()> {
    let Some(m) = m else { return Ok(()) };
    let file = m.label();
    let mut series: Vec<(String, String, Vec<f64>)> = m
        .columns
        .iter()
        .map(|c| {
            (
                c.signal.name().to_string(),
                format!("{} [{}] measured ({file})", c.signal, c.signal.unit()),
                c.values.clone(),
            )
        })
        .collect();
    if let Some(dp) = m.dp_points() {
        series.push((
            "p1_minus_p2".into(),
            format!("p1 - p2 [{}] measured ({file})", Signal::P1.unit()),
            dp.into_iter().map(|p| p.1).collect(),
        ));
    }
    for (name, label, values) in series {
        let path = format!("measured/{name}");
        rec.log_static(
            path.as_str(),
            &rerun::SeriesPoints::new()
                .with_names([label.as_str()])
                .with_marker_sizes([2.0]),
        )?;
        rec.send_columns(
            path.as_str(),
            [TimeColumn::new_duration_secs(TIMELINE, m.t.iter().copied())],
            rerun::Scalars::new(values).columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}
