//! The cutaway's labels: where each named part is, from the same [`Layout`] the meshes are
//! built from (and the state the frame's transforms come from), projected with the camera.
//! One description of the geometry, so a label cannot drift from its part. Placement (label
//! boxes in a row above and a row below the drawing, leader lines to the anchors) is plain
//! geometry here; the window and the headless overlay only paint it.

use hydropos_core::model::geometry::{OpeningKind, Target};
use hydropos_core::sim::Snapshot;
use hydropos_core::units;

use super::mesh::polar;
use super::{opening_angle, Camera, Layout, MM};

/// A labelled part of the cutaway.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    Chamber1,
    Chamber2,
    Piston,
    Sleeve,
    Slot1,
    Slot2,
    TravelHole,
    Drains,
    Throttle1,
    Throttle2,
    Conduit1,
    Conduit2,
    Valve1,
    Valve2,
    Spool,
    Accumulator,
}

impl Label {
    pub const ALL: [Label; 16] = [
        Label::Chamber1,
        Label::Chamber2,
        Label::Piston,
        Label::Sleeve,
        Label::Slot1,
        Label::Slot2,
        Label::TravelHole,
        Label::Drains,
        Label::Throttle1,
        Label::Throttle2,
        Label::Conduit1,
        Label::Conduit2,
        Label::Valve1,
        Label::Valve2,
        Label::Spool,
        Label::Accumulator,
    ];

    /// The name a student reads.
    pub fn name(self) -> &'static str {
        match self {
            Label::Chamber1 => "chamber 1",
            Label::Chamber2 => "chamber 2",
            Label::Piston => "piston",
            Label::Sleeve => "sleeve",
            Label::Slot1 => "slot 1",
            Label::Slot2 => "slot 2",
            Label::TravelHole => "travel hole",
            Label::Drains => "drain channels",
            Label::Throttle1 => "throttle 1",
            Label::Throttle2 => "throttle 2",
            Label::Conduit1 => "conduit 1",
            Label::Conduit2 => "conduit 2",
            Label::Valve1 => "valve I",
            Label::Valve2 => "valve II",
            Label::Spool => "damper spool",
            Label::Accumulator => "accumulator",
        }
    }

    /// Parts of the damper: labelled only while it is connected.
    pub fn is_damper(self) -> bool {
        matches!(self, Label::Spool | Label::Accumulator)
    }

    /// The part's live values, in display units.
    pub fn values(self, s: &Snapshot) -> String {
        let x = &s.state;
        let mpa = |p: f64| format!("{:.2} MPa", units::MPA.from_si(p));
        let lmin = |q: f64| format!("{:.2} L/min", units::L_MIN.from_si(q));
        let open = |o: bool| if o { "open" } else { "closed" };
        match self {
            Label::Chamber1 => format!("p1 = {}, out to tank {}", mpa(x.p1), lmin(s.flows.Q_out1)),
            Label::Chamber2 => format!("p2 = {}, out to tank {}", mpa(x.p2), lmin(s.flows.Q_out2)),
            Label::Piston => format!(
                "z = {:.3} mm, v_z = {:.3} m/s",
                units::MM.from_si(x.z),
                x.v_z
            ),
            Label::Sleeve => format!(
                "{:.0}°, selects {}",
                s.controls.sleeve_deg,
                s.target.map_or("no target".to_string(), |t| format!(
                    "target {}",
                    t.number()
                ))
            ),
            Label::Slot1 | Label::Slot2 | Label::TravelHole | Label::Drains => format!(
                "to tank: chamber 1 {}, chamber 2 {}",
                lmin(s.flows.Q_out1),
                lmin(s.flows.Q_out2)
            ),
            Label::Throttle1 => format!("Q_th1 = {}", lmin(s.flows.Q_th[0])),
            Label::Throttle2 => format!("Q_th2 = {}", lmin(s.flows.Q_th[1])),
            Label::Conduit1 => format!("p_l1 = {}, Q_l1 = {}", mpa(x.p_l1), lmin(x.Q_l1)),
            Label::Conduit2 => format!("p_l2 = {}, Q_l2 = {}", mpa(x.p_l2), lmin(x.Q_l2)),
            Label::Valve1 => format!("{} (targets 1, 2)", open(s.controls.valve_1)),
            Label::Valve2 => format!("{} (targets 3, 4)", open(s.controls.valve_2)),
            Label::Spool => format!("y = {:.3} mm", units::MM.from_si(x.y)),
            Label::Accumulator => format!("p_a = {}", mpa(x.p_a)),
        }
    }
}

/// Where the opening `kind` of target number `target` is now \[m\] (the sleeve turns the
/// openings with it): the place an event of that opening is marked at.
pub fn opening_anchor(l: &Layout, kind: OpeningKind, target: u8, s: &Snapshot) -> Option<[f64; 3]> {
    let theta = s.controls.sleeve_deg.to_radians();
    l.openings
        .iter()
        .find(|o| o.target.number() == target && o.kind == kind)
        .map(|o| polar(0.5 * (o.s0 + o.s1), l.r_bore, opening_angle(o) + theta))
}

/// Where a label points \[m\], in the scene's coordinates, for a state.
pub fn anchor(label: Label, l: &Layout, s: &Snapshot) -> [f64; 3] {
    let z = s.state.z;
    let half = 0.5 * l.land_length;
    let r_mid = 0.5 * (l.r_rod + l.r_bore);
    let theta = s.controls.sleeve_deg.to_radians();
    // The openings of the target the sleeve selects (else target 1's), where they are now.
    let target = s.target.unwrap_or(Target::T1);
    let opening = |kinds: &[OpeningKind]| {
        l.openings
            .iter()
            .filter(|o| o.target == target && kinds.contains(&o.kind))
            .map(|o| polar(0.5 * (o.s0 + o.s1), l.r_bore, opening_angle(o) + theta))
            .next()
    };
    let spool_x = l.spool_rest_x + l.spool_magnification * s.state.y;
    match label {
        Label::Chamber1 => [0.5 * (l.x_left + z - half), r_mid, 0.0],
        Label::Chamber2 => [0.5 * (z + half + l.x_right), r_mid, 0.0],
        Label::Piston => [z, l.r_bore - 1.0 * MM, 0.0],
        Label::Sleeve => [l.sleeve_x[0] + 2.0 * MM, l.r_sleeve - 1.0 * MM, 0.0],
        Label::Slot1 => opening(&[OpeningKind::Slot1]).unwrap_or([z - half, l.r_bore, 0.0]),
        Label::Slot2 => opening(&[OpeningKind::Slot2]).unwrap_or([z + half, l.r_bore, 0.0]),
        Label::TravelHole => {
            opening(&[OpeningKind::HoleLeft, OpeningKind::HoleRight]).unwrap_or([z, l.r_bore, 0.0])
        }
        Label::Drains => {
            let v = l.valve_pos[0];
            [v[0] - 12.0 * MM, 0.5 * (l.r_sleeve + v[1]), 0.0]
        }
        Label::Throttle1 => [l.port_x[0], -(l.r_body + 14.0 * MM), 0.0],
        Label::Throttle2 => [l.port_x[1], -(l.r_body + 14.0 * MM), 0.0],
        Label::Conduit1 => [l.port_x[0], -(l.r_body + 4.0 * MM), 0.0],
        Label::Conduit2 => [l.port_x[1], -(l.r_body + 4.0 * MM), 0.0],
        Label::Valve1 => l.valve_pos[0],
        Label::Valve2 => l.valve_pos[1],
        Label::Spool => [spool_x, l.damper_center[1], l.damper_center[2]],
        Label::Accumulator => l.accumulator.0,
    }
}

/// Where the targets' marks sit \[m\]: above the bore at each target's piston position.
pub fn target_mark(l: &Layout, k: usize) -> [f64; 3] {
    [l.targets[k], l.r_body, 0.0]
}

/// Projects a scene point to the picture: pixels from the top left of a `size` view, or None
/// when it lies behind the camera.
pub fn project(camera: &Camera, size: [f64; 2], p: [f64; 3]) -> Option<[f64; 2]> {
    camera.project(size, p)
}

/// A label laid out on the picture \[px\].
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    pub label: Label,
    /// The part's point.
    pub anchor: [f64; 2],
    /// The label box: top left and size.
    pub at: [f64; 2],
    pub size: [f64; 2],
}

/// Which labels go first when a row has no room for all (issue 25: labels ran out of the view
/// and over each other): the valves' badges and the moving parts, then the passive ones. What
/// has no room is left out and counted; hovering a part still names it.
pub const PRIORITY: [Label; 16] = [
    Label::Valve1,
    Label::Valve2,
    Label::Piston,
    Label::Chamber1,
    Label::Chamber2,
    Label::Spool,
    Label::Sleeve,
    Label::Accumulator,
    Label::Conduit1,
    Label::Conduit2,
    Label::Throttle1,
    Label::Throttle2,
    Label::TravelHole,
    Label::Slot1,
    Label::Slot2,
    Label::Drains,
];

/// Lays labels out in a row above and a row below the drawing (by which side of the
/// cylinder's axis the part is on), each row within `x_range` = [left, right], its boxes in
/// the order of their anchors and pushed apart so no two overlap — so no two leader lines of
/// a row cross. Labels go in by [`PRIORITY`]: one with no room in its own row takes the
/// other row's, and what neither has room for is returned as hidden. `width_of` gives a
/// box's width for a label; `axis_y` is the axis's height in the picture; `rows` = [top,
/// bottom] of the rows' boxes.
pub fn place(
    anchors: &[(Label, [f64; 2])],
    x_range: [f64; 2],
    box_h: f64,
    rows: [f64; 2],
    axis_y: f64,
    width_of: &dyn Fn(Label) -> f64,
) -> (Vec<Placed>, Vec<Label>) {
    let gap = 0.25 * box_h;
    let room = x_range[1] - x_range[0];
    let rank = |l: Label| {
        PRIORITY
            .iter()
            .position(|p| *p == l)
            .unwrap_or(PRIORITY.len())
    };
    // the row a part's own side of the axis puts it in: 0 above, 1 below
    let side = |a: [f64; 2]| usize::from(a[1] > axis_y);
    // the width a row takes with a box of width `w` more
    let with = |row: &[Placed], w: f64| row.iter().map(|p| p.size[0] + gap).sum::<f64>() + w;
    let settle = |row: &mut Vec<Placed>| {
        row.sort_by(|a, b| a.anchor[0].total_cmp(&b.anchor[0]));
        spread(row, x_range, gap);
        untangle(row, x_range, gap);
    };
    let mut order: Vec<&(Label, [f64; 2])> = anchors.iter().collect();
    order.sort_by_key(|(l, _)| rank(*l));
    // By priority, each label into its own row (the side of the axis its part is on) while
    // that row has room, else (a part near the axis, not `kept_home`) into the other row: a
    // chamber keeps its name before a throttle keeps its side.
    let lay = |kept_home: &[Label]| {
        let (mut rows_of, mut hidden): ([Vec<Placed>; 2], Vec<Label>) = Default::default();
        for &&(label, a) in &order {
            let w = width_of(label);
            let own = side(a);
            let fits = |row: &[Placed]| with(row, w) <= room;
            // only a part near the axis crosses it: a long leader over the drawing does not
            // name a part, it hides it
            let near = (a[1] - axis_y).abs() <= 0.2 * (rows[1] - rows[0]).abs();
            let other = (near && !kept_home.contains(&label)).then_some(1 - own);
            let Some(k) = [Some(own), other]
                .into_iter()
                .flatten()
                .find(|&k| fits(&rows_of[k]))
            else {
                hidden.push(label);
                continue;
            };
            rows_of[k].push(Placed {
                label,
                anchor: a,
                at: [a[0] - 0.5 * w, rows[k]],
                size: [w, box_h],
            });
        }
        rows_of.iter_mut().for_each(settle);
        (rows_of, hidden)
    };
    // A label in the other row reaches across the axis; while such a leader crosses another
    // one, the least of them keeps to its own row and all are laid out again.
    let crosses = |p: &Placed, rows_of: &[Vec<Placed>; 2]| {
        rows_of
            .iter()
            .flatten()
            .filter(|o| o.label != p.label)
            .any(|o| cross(leader_start(p), p.anchor, leader_start(o), o.anchor))
    };
    let mut kept_home = Vec::new();
    loop {
        let (rows_of, hidden) = lay(&kept_home);
        let worst = (0..2)
            .flat_map(|k| rows_of[k].iter().map(move |p| (k, p)))
            .filter(|&(k, p)| side(p.anchor) != k && crosses(p, &rows_of))
            .max_by_key(|(_, p)| rank(p.label));
        match worst {
            Some((_, p)) if kept_home.len() < anchors.len() => kept_home.push(p.label),
            _ => {
                let [top, bottom] = rows_of;
                return (top.into_iter().chain(bottom).collect(), hidden);
            }
        }
    }
}

/// Where a placed label's leader leaves its box: the middle of the side towards its anchor.
pub fn leader_start(p: &Placed) -> [f64; 2] {
    let x = p.at[0] + 0.5 * p.size[0];
    if p.anchor[1] < p.at[1] {
        [x, p.at[1]]
    } else {
        [x, p.at[1] + p.size[1]]
    }
}

/// Whether segments a–b and c–d cross (touching does not count).
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let side = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    side(c, d, a) * side(c, d, b) < 0.0 && side(a, b, c) * side(a, b, d) < 0.0
}

/// Swaps neighbours whose leaders cross (anchors at about the same x but different depths
/// cross though the boxes keep the anchors' order) and spreads the row again, until none
/// cross (a bounded number of passes).
fn untangle(row: &mut [Placed], x_range: [f64; 2], gap: f64) {
    for _ in 0..row.len() * row.len() {
        let mut swapped = false;
        for k in 1..row.len() {
            let (a, b) = (&row[k - 1], &row[k]);
            if cross(leader_start(a), a.anchor, leader_start(b), b.anchor) {
                row.swap(k - 1, k);
                swapped = true;
            }
        }
        if !swapped {
            return;
        }
        spread(row, x_range, gap);
    }
}

/// Pushes boxes in a row apart (keeping their order) and inside `x_range`: left to right no
/// overlap, then right to left inside the range (the row fits, [`place`] saw to it).
fn spread(row: &mut [Placed], x_range: [f64; 2], gap: f64) {
    let mut x = x_range[0];
    for p in row.iter_mut() {
        p.at[0] = p.at[0].max(x);
        x = p.at[0] + p.size[0] + gap;
    }
    let mut right = x_range[1];
    for p in row.iter_mut().rev() {
        p.at[0] = p.at[0].min(right - p.size[0]);
        right = p.at[0] - gap;
    }
}

/// The labels shown for a state: the damper's only while it is connected.
pub fn shown(s: &Snapshot) -> impl Iterator<Item = Label> + '_ {
    Label::ALL
        .into_iter()
        .filter(move |l| s.controls.damper || !l.is_damper())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CameraPreset, SceneMeshes};
    use hydropos_core::model::Params;
    use hydropos_core::sim::{SimConfig, Simulation};

    #[test]
    fn labels_point_at_their_parts_and_do_not_overlap() {
        let p = Params::paper().unwrap();
        let scene = SceneMeshes::build(&p);
        let sim = Simulation::at_rest(p, Target::T3, true, SimConfig::default()).unwrap();
        let snap = sim.snapshot();
        let l = &scene.layout;
        // The piston's label moves with the piston; the chambers' sit either side of it.
        let a = anchor(Label::Piston, l, &snap);
        assert!((a[0] - snap.state.z).abs() < 1e-12);
        assert!(anchor(Label::Chamber1, l, &snap)[0] < a[0]);
        assert!(anchor(Label::Chamber2, l, &snap)[0] > a[0]);
        assert_eq!(anchor(Label::Valve2, l, &snap), l.valve_pos[1]);
        let cam = scene.camera(CameraPreset::Section);
        let view = [1280.0, 720.0];
        let axis = project(&cam, view, [0.0, 0.0, 0.0]).unwrap()[1];
        let anchors: Vec<_> = shown(&snap)
            .map(|lb| (lb, project(&cam, view, anchor(lb, l, &snap)).unwrap()))
            .collect();
        assert_eq!(anchors.len(), Label::ALL.len(), "damper on: every label");
        for (_, a) in &anchors {
            assert!((0.0..=view[0]).contains(&a[0]) && (0.0..=view[1]).contains(&a[1]));
        }
        let (placed, hidden) = place(&anchors, [0.0, view[0]], 24.0, [8.0, 680.0], axis, &|l| {
            9.0 * l.name().len() as f64
        });
        assert!(hidden.is_empty(), "{hidden:?}");
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                let apart = a.at[0] + a.size[0] <= b.at[0]
                    || b.at[0] + b.size[0] <= a.at[0]
                    || a.at[1] != b.at[1];
                assert!(apart, "{:?} and {:?} overlap", a.label, b.label);
            }
        }
    }

    /// Rows without room for all keep the first by priority, inside their range, apart:
    /// every part here is above the axis, and what its row has no room for goes below.
    #[test]
    fn a_crowded_row_keeps_the_first_labels_inside_and_apart() {
        let anchors: Vec<(Label, [f64; 2])> = Label::ALL
            .iter()
            .enumerate()
            .map(|(k, &l)| (l, [300.0 + 10.0 * k as f64, 50.0]))
            .collect();
        let (placed, hidden) = place(&anchors, [20.0, 620.0], 24.0, [8.0, 680.0], 100.0, &|_| {
            110.0
        });
        assert_eq!(placed.len() + hidden.len(), Label::ALL.len());
        assert_eq!(
            placed.len(),
            10,
            "five boxes of 110 and four gaps of 6 fit in 600 in each of the two rows"
        );
        for p in &placed {
            assert!(p.at[0] >= 20.0 && p.at[0] + p.size[0] <= 620.0, "{p:?}");
            assert!(
                PRIORITY[..10].contains(&p.label),
                "{:?} kept before a higher one",
                p.label
            );
        }
        let top: Vec<&Placed> = placed.iter().filter(|p| p.at[1] == 8.0).collect();
        assert!(
            top.iter().all(|p| PRIORITY[..5].contains(&p.label)),
            "the first five keep their own row: {top:?}"
        );
        for row in [8.0, 680.0] {
            let row: Vec<&Placed> = placed.iter().filter(|p| p.at[1] == row).collect();
            assert_eq!(row.len(), 5);
            for w in row.windows(2) {
                assert!(w[0].at[0] + w[0].size[0] <= w[1].at[0], "{w:?}");
                assert!(w[0].anchor[0] <= w[1].anchor[0], "the order of the anchors");
            }
        }
    }

    #[test]
    fn projection_puts_the_camera_target_at_the_centre() {
        let p = Params::paper().unwrap();
        let scene = SceneMeshes::build(&p);
        let cam = scene.camera(CameraPreset::Isometric);
        let c = project(&cam, [800.0, 600.0], cam.target).unwrap();
        assert!((c[0] - 400.0).abs() < 1e-3 && (c[1] - 300.0).abs() < 1e-3);
    }
}
