//! The layout a recording opens with: the 3D view beside the plots; the logs, documents,
//! quality factors and modes in tabs under the 3D view.

use rerun::blueprint::{
    BarChartView, Blueprint, ContainerLike, Horizontal, Spatial2DView, Spatial3DView, Tabs,
    TextDocumentView, TextLogView, TimeSeriesView, Vertical,
};

use super::signals;
use hydropos_core::signals::{Pane, SIGNALS};

fn series(name: &str, contents: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_contents(contents.iter().map(|c| c.to_string()))
        .into()
}

/// 3D view on the left; on the right one pane per quantity of [`Pane`] (positions, velocities,
/// flows, pressures) and the controls; logs and documents in tabs below the 3D view.
pub fn layout() -> Blueprint {
    let left = Vertical::new([
        Spatial3DView::new("Cylinder (cutaway)")
            .with_origin(super::scene::ROOT)
            .into(),
        Tabs::new([
            TextLogView::new("Events, control changes and moves")
                .with_contents([
                    "/events/log",
                    "/controls/log",
                    "/quality/log",
                    &format!("/{}", super::ANALYSIS_LOG),
                ])
                .into(),
            TextDocumentView::new("Parameters")
                .with_contents(["/docs/params"])
                .into(),
            TextDocumentView::new("Scenario")
                .with_contents(["/docs/scenario"])
                .into(),
            series("Quality factors", &["/quality/**"]),
            // the modes along the run (issue 22): frequency, damping, the pole map at the end
            series(
                "Mode frequencies [Hz]",
                &[&format!("/{}/**", super::modes::FREQ)],
            ),
            series("Mode damping ζ", &[&format!("/{}/**", super::modes::ZETA)]),
            Spatial2DView::new("Pole map (symlog Re λ → , f ↑)")
                .with_contents([format!("/{}", super::modes::POLE_MAP)])
                .into(),
            // the spectra made in the window's Modes panel: amplitude over f [Hz]
            BarChartView::new("Spectra (made in the window)")
                .with_contents([format!("/{}/**", super::SPECTRA)])
                .into(),
        ])
        .into(),
    ])
    .with_row_shares([0.65, 0.35]);
    let pane = |p: Pane| {
        let unit = SIGNALS
            .iter()
            .find(|s| s.pane == p)
            .map_or("", |s| s.display.symbol);
        let mut contents = signals::in_pane(p);
        contents.extend(super::measured::in_pane(p));
        if p == Pane::Piston {
            contents.push(format!("/{}", super::EVENT_MARKERS));
        }
        let refs: Vec<&str> = contents.iter().map(String::as_str).collect();
        series(&format!("{} [{unit}]", p.title()), &refs)
    };
    // Two panes a row, each of one quantity in its display unit (mm, MPa, L/min), so that
    // nothing is drawn flat beside a series a hundred times larger.
    let row = |a: Pane, b: Pane| -> ContainerLike { Horizontal::new([pane(a), pane(b)]).into() };
    let right = Vertical::new([
        row(Pane::Piston, Pane::Spool),
        row(Pane::Velocities, Pane::Flows),
        row(Pane::Chambers, Pane::Lines),
        series("Controls", &["/controls/**"]),
    ]);
    Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([0.5, 0.5]))
        .with_auto_layout(false)
        .with_auto_views(false)
}
