//! The layout a recording opens with: the 3D view beside the plots.

use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TextDocumentView, TextLogView,
    TimeSeriesView, Vertical,
};

fn series(name: &str, contents: &[&str]) -> ContainerLike {
    TimeSeriesView::new(name)
        .with_contents(contents.iter().map(|c| c.to_string()))
        .into()
}

/// 3D view on the left; positions, pressures, flows, controls on the right; logs and documents
/// in tabs below the 3D view.
pub fn layout() -> Blueprint {
    let left = Vertical::new([
        Spatial3DView::new("Cylinder (cutaway)")
            .with_origin(super::scene::ROOT)
            .into(),
        Tabs::new([
            TextLogView::new("Events, control changes and moves")
                .with_contents(["/events/log", "/controls/log", "/quality/log"])
                .into(),
            TextDocumentView::new("Parameters")
                .with_contents(["/docs/params"])
                .into(),
            TextDocumentView::new("Scenario")
                .with_contents(["/docs/scenario"])
                .into(),
            series("Quality factors", &["/quality/**"]),
        ])
        .into(),
    ])
    .with_row_shares([0.65, 0.35]);
    let right = Vertical::new([
        series(
            "Positions [m]",
            &["/signals/z", "/signals/y", "/measured/z", "/measured/y"],
        ),
        series(
            "Pressures [Pa]",
            &[
                "/signals/p1",
                "/signals/p2",
                "/signals/p1_minus_p2",
                "/signals/p_l1",
                "/signals/p_l2",
                "/signals/p_a",
                "/measured/p1",
                "/measured/p2",
                "/measured/p1_minus_p2",
                "/measured/p_l1",
                "/measured/p_l2",
                "/measured/p_a",
            ],
        ),
        series(
            "Velocities [m/s] and flows [m^3/s]",
            &[
                "/signals/v_z",
                "/signals/v_y",
                "/signals/Q_l1",
                "/signals/Q_l2",
                "/measured/v_z",
                "/measured/v_y",
                "/measured/Q_l1",
                "/measured/Q_l2",
            ],
        ),
        series("Controls", &["/controls/**"]),
    ]);
    Blueprint::new(Horizontal::new([left.into(), right.into()]).with_column_shares([0.5, 0.5]))
        .with_auto_layout(false)
        .with_auto_views(false)
}
