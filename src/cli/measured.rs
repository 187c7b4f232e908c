//! `--measured FILE` on `simulate` and `report`: the measurement's quality factors beside the
//! model's, and the run's figure with the measured points (`simulate --plot`).

use std::path::{Path, PathBuf};

use hydropos_core::measured::{move_factors, Measurement, FILTER_WINDOW};
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::Snapshot;
use hydropos_figures::plot::{write_cases_figure, CaseTrace, MeasuredTrace};

use hydropos_core::outputs;

/// Loads `--measured` if given.
pub fn load(path: Option<&Path>) -> anyhow::Result<Option<Measurement>> {
    Ok(path.map(Measurement::load).transpose()?)
}

/// The note on how the measured factors were computed.
pub fn filter_note() -> String {
    format!(
        "measured z filtered by a centred {:.0} ms moving average before its factors are taken",
        FILTER_WINDOW * 1e3
    )
}

/// The measurement's factors over the run's moves, as text lines.
pub fn comparison_text(m: &Measurement, moves: &[Move]) -> String {
    let mm = move_factors(m, moves);
    let mut s = format!("  measured `{}` ({}):\n", m.origin, filter_note());
    if m.column(hydropos_core::measured::SignalId::Z).is_none() {
        s.push_str("    no z column: no quality factors\n");
        return s;
    }
    for x in &mm {
        let from = x.from.map_or("-".to_string(), |f| f.to_string());
        match &x.factors {
            Some(q) => s.push_str(&format!(
                "    move {from} -> {} ({} samples)\n    {}\n",
                x.to,
                x.samples,
                hydropos_core::analysis::paper::factors_text(q, "  ")
            )),
            None => s.push_str(&format!(
                "    move {from} -> {}: only {} measured samples in {:.4} .. {:.4} s, no factors\n",
                x.to, x.samples, x.t_start, x.t_end
            )),
        }
    }
    s
}

/// `{"file", "filter", "moves": [{"from", "to", "t_start", "t_end", "samples", "factors"}]}`.
pub fn comparison_json(m: &Measurement, moves: &[Move]) -> serde_json::Value {
    serde_json::json!({
        "file": m.origin,
        "filter": filter_note(),
        "moves": move_factors(m, moves),
    })
}

/// The figure of `simulate --plot`: the samples as they come, written at the end.
pub struct RunFigure {
    path: PathBuf,
    trace: CaseTrace,
}

impl RunFigure {
    /// Checks that `path` can be written (and is no input) before the run.
    pub fn new(path: &Path, label: &str, inputs: &[(&str, &Path)]) -> anyhow::Result<Self> {
        outputs::check_pairs(inputs, &[("--plot", path, outputs::Format::PNG)])?;
        Ok(Self {
            path: path.to_path_buf(),
            trace: CaseTrace {
                label: label.to_string(),
                ..CaseTrace::default()
            },
        })
    }

    pub fn push(&mut self, s: &Snapshot) {
        self.trace.t.push(s.t);
        self.trace.dp.push(s.dp());
        self.trace.z.push(s.state.z);
        self.trace.v.push(s.state.v_z);
    }

    /// Writes the figure (whole or not at all), with the measured points if any.
    pub fn write(mut self, measured: Option<&Measurement>) -> anyhow::Result<PathBuf> {
        let mt = measured.map(MeasuredTrace::of);
        // The scenario's name is the title; the caption says what is drawn.
        let title = std::mem::take(&mut self.trace.label);
        self.trace.label = match measured {
            Some(m) => format!(
                "the model (line) and the measurement {} (points)",
                m.label()
            ),
            None => "the model".into(),
        };
        write_cases_figure(&self.path, &title, &[&self.trace], &[mt.as_ref()])?;
        Ok(self.path)
    }
}

impl hydropos_core::run::Sink for RunFigure {
    fn sample(&mut self, s: &Snapshot) -> Result<(), hydropos_core::run::SinkError> {
        self.push(s);
        Ok(())
    }
}
