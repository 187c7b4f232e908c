//! What a recording logs once or as text: series labels, the parameter and scenario
//! documents, and control changes in words.

use rerun::RecordingStream;

use super::signals;
use hydropos_core::analysis::paper::ROWS;
use hydropos_core::model::controls::Controls;
use hydropos_core::model::Params;
use hydropos_core::scenario::Scenario;

/// The change from `a` to `b` in words, e.g. "valve I open, valve II closed".
pub fn describe_change(a: &Controls, b: &Controls) -> String {
    let open = |v: bool| if v { "open" } else { "closed" };
    let mut parts = Vec::new();
    if a.valve_1 != b.valve_1 {
        parts.push(format!("valve I {}", open(b.valve_1)));
    }
    if a.valve_2 != b.valve_2 {
        parts.push(format!("valve II {}", open(b.valve_2)));
    }
    if a.sleeve_deg != b.sleeve_deg {
        parts.push(format!("sleeve {} deg", b.sleeve_deg));
    }
    if a.damper != b.damper {
        parts.push(format!(
            "damper {}",
            if b.damper {
                "connected"
            } else {
                "disconnected"
            }
        ));
    }
    if !parts.is_empty() && a.target() != b.target() {
        parts.push(match b.target() {
            Some(t) => format!("target {}", t.number()),
            None => "no target".into(),
        });
    }
    parts.join(", ")
}

fn markdown_doc(title: &str, lang: &str, body: &str) -> rerun::TextDocument {
    rerun::TextDocument::new(format!("# {title}\n\n```{lang}\n{body}\n```\n"))
        .with_media_type(rerun::MediaType::markdown())
}

/// What never changes during a run, logged once as static data: the series' labels and the
/// scenario. (What may change, the parameter set and the meshes, goes on the timeline: in
/// Rerun static data hides every temporal value of the same component.)
pub(super) fn log_static(
    rec: &RecordingStream,
    scenario: Option<&Scenario>,
) -> rerun::RecordingStreamResult<()> {
    for s in signals::signals().iter().chain(signals::controls().iter()) {
        rec.log_static(
            s.path.as_str(),
            &rerun::SeriesLines::new().with_names([s.label.as_str()]),
        )?;
    }
    for r in &ROWS {
        rec.log_static(
            format!("quality/{}", r.field),
            &rerun::SeriesPoints::new().with_names([r.label()]),
        )?;
    }
    rec.log_static(
        super::EVENT_MARKERS,
        &rerun::SeriesPoints::new()
            .with_names(["model events (at the piston's z) [mm]"])
            .with_marker_sizes([5.0]),
    )?;
    let sc = match scenario {
        Some(sc) => markdown_doc(&format!("Scenario: {}", sc.name), "toml", &sc.source),
        None => rerun::TextDocument::new("# Interactive session\n\nNo scenario: the controls were set by hand (see controls/log).")
            .with_media_type(rerun::MediaType::markdown()),
    };
    rec.log_static("docs/scenario", &sc)?;
    Ok(())
}

/// The parameter set in use from `t` [s] on, as `docs/params`.
pub(super) fn log_params(
    rec: &RecordingStream,
    t: f64,
    params: &Params,
) -> rerun::RecordingStreamResult<()> {
    rec.set_duration_secs(super::TIMELINE, t);
    rec.log(
        "docs/params",
        &markdown_doc("Parameter set (SI units)", "toml", &params.to_toml()),
    )
}

/// The scalar parameters that differ from `a` to `b` in words, e.g. "F_c = 50 (was 100)".
pub fn describe_params_change(a: &Params, b: &Params) -> String {
    hydropos_core::model::params::PARAM_SPECS
        .iter()
        .filter_map(|s| match (a.scalar(s.name), b.scalar(s.name)) {
            (Some(x), Some(y)) if x != y => Some(format!("{} = {y} (was {x})", s.name)),
            _ => None,
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_changes_read_as_words() {
        let a = Controls::holding(hydropos_core::model::geometry::Target::T3, false);
        let b = Controls {
            valve_1: true,
            valve_2: false,
            ..a
        };
        assert_eq!(
            describe_change(&a, &b),
            "valve I open, valve II closed, target 1"
        );
        assert_eq!(describe_change(&a, &a), "");
        let p = Params::paper().unwrap();
        let mut q = p.clone();
        q.set_scalar("F_c", 50.0).unwrap();
        let was = p.scalar("F_c").unwrap();
        assert_eq!(
            describe_params_change(&p, &q),
            format!("F_c = 50 (was {was})")
        );
        assert_eq!(describe_params_change(&p, &p), "");
    }
}
