//! A measurement in a recording: each measured column at `measured/<name>` on the
//! `sim_time` timeline, in SI units like `signals/<name>` (points, not lines, labelled with
//! the file), and `measured/p1_minus_p2` when both pressures are measured; where a signal's
//! display unit is not SI, the same again in it at `measured_display/<name>` (what the
//! layout's panes plot beside `signals_display/<name>`).

use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

use hydropos_core::measured::{Measurement, SignalId};
use hydropos_core::signals::{Pane, SIGNALS};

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
    // p1 − p2 from both pressures, unless the file holds it as a column (logged above)
    if let Some(dp) = m
        .dp_points()
        .filter(|_| m.column(SignalId::P1MinusP2).is_none())
    {
        series.push((
            "p1_minus_p2".into(),
            format!("p1 - p2 [{}] measured ({file})", SignalId::P1.unit()),
            dp.into_iter().map(|p| p.1).collect(),
        ));
    }
    for (name, label, values) in series {
        let display = SIGNALS
            .iter()
            .find(|s| s.name == name)
            .filter(|s| s.display != s.si);
        let mut copies = vec![(format!("measured/{name}"), label.clone(), values.clone())];
        if let Some(s) = display {
            copies.push((
                format!("measured_display/{name}"),
                format!("{} [{}] measured ({file})", s.label, s.display.symbol),
                values.iter().map(|v| s.display.from_si(*v)).collect(),
            ));
        }
        for (path, label, values) in copies {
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
    }
    Ok(())
}

/// The measured series a pane of the layout plots (in the pane's unit); a pane whose signal
/// was not measured simply finds nothing there.
pub(super) fn in_pane(pane: Pane) -> Vec<String> {
    SIGNALS
        .iter()
        .filter(|s| s.pane == pane)
        .map(|s| {
            if s.display == s.si {
                format!("/measured/{}", s.name)
            } else {
                format!("/measured_display/{}", s.name)
            }
        })
        .collect()
}
