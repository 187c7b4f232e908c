//! Every colour of the program, each under one name: the window's texts and plot markers, the
//! 3D scene's materials and backgrounds, the pressure colour map's table, the figures' lines,
//! and the conversions into the colour types egui, plotters and Rerun take.
//!
//! Colour constructors (`Color32::from_rgb`, plotters' `RGBColor`, Rerun's `Rgba32::from_…`)
//! are disallowed everywhere else by `clippy.toml`, so a new colour has to be named here.
//!
//! The table carries no backend: each backend's conversions are behind its feature (`egui`,
//! `plotters`, `rerun`), so the model's crates take the table without any of them.
#![allow(clippy::disallowed_methods, clippy::disallowed_types)]

/// An sRGB colour in bytes (the bond graph's SVG and PNG).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// sRGB transfer function: an sRGB component in [0, 1] → linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear → sRGB component in [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB components in [0, 1].
pub type Srgb = [f32; 3];

/// The 3D cutaway's materials (sRGB; the scene makes them linear), its backgrounds and arrows.
pub mod scene {
    use super::Srgb;

    pub const STEEL: Srgb = [0.72, 0.74, 0.78];
    pub const BODY: Srgb = [0.55, 0.58, 0.62];
    pub const BRONZE: Srgb = [0.80, 0.58, 0.30];
    pub const BRASS: Srgb = [0.78, 0.68, 0.35];
    pub const DAMPER: Srgb = [0.50, 0.56, 0.66];
    /// A valve lever that is open.
    pub const OPEN: Srgb = [0.20, 0.75, 0.30];
    /// A valve lever that is closed.
    pub const CLOSED: Srgb = [0.85, 0.20, 0.20];
    /// Oil and parts that are out of the circuit (the damper when off), and dry metal.
    pub const OFF: Srgb = [0.45, 0.45, 0.45];
    /// The flow arrows, linear RGB + alpha.
    pub const ARROW_LINEAR: [f32; 4] = [0.95, 0.95, 0.95, 1.0];
    /// Background of the dark theme, linear RGB.
    pub const BACKGROUND_DARK_LINEAR: [f32; 3] = [0.012, 0.014, 0.020];
    /// Background of the light theme, linear RGB.
    pub const BACKGROUND_LIGHT_LINEAR: [f32; 3] = [0.70, 0.72, 0.76];
}

/// Viridis, sampled at 9 evenly spaced points (sRGB, from matplotlib's table): the pressure
/// colour map of `hydropos_scene::colormap`.
pub const VIRIDIS_SRGB: [Srgb; 9] = [
    [0.267, 0.005, 0.329],
    [0.283, 0.141, 0.458],
    [0.254, 0.265, 0.530],
    [0.207, 0.372, 0.553],
    [0.164, 0.471, 0.558],
    [0.128, 0.567, 0.551],
    [0.135, 0.659, 0.518],
    [0.267, 0.749, 0.441],
    [0.993, 0.906, 0.144],
];

/// Cool–warm (Moreland's diverging map, as matplotlib's "coolwarm"), sampled at 9 evenly
/// spaced points (sRGB): the pressure colours relative to the chambers' mean, blue below it,
/// the neutral grey at it (the middle entry), red above.
pub const DIVERGING_SRGB: [Srgb; 9] = [
    [0.230, 0.299, 0.754],
    [0.384, 0.510, 0.918],
    [0.553, 0.690, 0.996],
    [0.722, 0.816, 0.976],
    [0.867, 0.867, 0.867],
    [0.961, 0.769, 0.678],
    [0.957, 0.604, 0.482],
    [0.871, 0.376, 0.302],
    [0.706, 0.016, 0.150],
];

/// The window (egui).
#[cfg(feature = "egui")]
pub mod ui {
    use eframe::egui::Color32;

    /// Every error: refused input, a failed recording, a failed save.
    pub const ERROR: Color32 = Color32::from_rgb(235, 80, 80);
    /// The simulation cannot keep up with the asked time scale.
    pub const WARNING: Color32 = Color32::from_rgb(230, 120, 40);
    /// A recording in progress (the red of a record lamp: the error red).
    pub const RECORDING: Color32 = ERROR;
    /// The z plot's target line.
    pub const TARGET: Color32 = Color32::from_rgb(120, 200, 120);
    /// The z plot's 2 % band.
    pub const BAND: Color32 = Color32::GRAY;
    /// The z plot's time-constant marker T.
    pub const TIME_CONSTANT: Color32 = Color32::from_rgb(230, 170, 60);
    /// The z plot's setting-time marker t_p.
    pub const SETTING_TIME: Color32 = Color32::from_rgb(200, 120, 220);
    /// The z plot's overshoot line.
    pub const OVERSHOOT: Color32 = Color32::from_rgb(230, 90, 90);
    /// The z − z_target pane's ±2 % band and the friction dead band (translucent fills).
    pub const BAND_FILL: Color32 = Color32::from_rgba_premultiplied(60, 60, 60, 60);
    pub const DEAD_BAND_FILL: Color32 = Color32::from_rgba_premultiplied(20, 70, 70, 70);
    pub const DEAD_BAND: Color32 = Color32::from_rgb(60, 180, 180);
    /// Each pane's curve (the same in both themes: saturated enough on black and on white).
    pub const CURVE: Color32 = Color32::from_rgb(31, 119, 180);
    pub const CURVE_DARK: Color32 = Color32::from_rgb(120, 170, 255);
    /// The hover cursor's value marks and their text backing.
    pub const CURSOR_MARK: Color32 = Color32::from_rgb(235, 60, 200);
    /// A parameter whose value differs from the paper's (its row in the panel).
    pub const CHANGED: Color32 = Color32::from_rgb(230, 120, 40);
    /// The panels' fill on the real window: none, the frame is cleared to their colour.
    pub const PANEL_ON_CLEAR: Color32 = Color32::TRANSPARENT;
    /// Where the 3D view would be without a GPU renderer, and its text.
    pub const NO_VIEW_BACKGROUND: Color32 = Color32::from_gray(30);
    pub const NO_VIEW_TEXT: Color32 = Color32::LIGHT_GRAY;
    /// The legend over the 3D view: its text and its translucent backing.
    pub const LEGEND_TEXT: Color32 = Color32::from_gray(220);
    pub const LEGEND_BACKGROUND: Color32 = Color32::from_black_alpha(140);

    /// The time cursor (a past instant shown) on the plots and the timeline.
    pub const CURSOR: Color32 = Color32::from_rgb(255, 210, 60);
    /// The timeline's track and the span the history covers.
    pub const TIMELINE_TRACK: Color32 = Color32::from_gray(70);
    pub const TIMELINE_HISTORY: Color32 = Color32::from_rgb(60, 110, 170);
    /// The model's event markers, by family: the controls (valves, sleeve, damper), the
    /// moves, the friction (slip, turn, stick), the openings (holes, slots), the damper's
    /// spool (bypass, end stop).
    pub const EVENT_CONTROL: Color32 = Color32::from_rgb(120, 200, 255);
    pub const EVENT_MOVE: Color32 = Color32::from_rgb(120, 200, 120);
    pub const EVENT_FRICTION: Color32 = Color32::from_rgb(240, 140, 60);
    pub const EVENT_OPENING: Color32 = Color32::from_rgb(200, 120, 220);
    pub const EVENT_SPOOL: Color32 = Color32::from_rgb(230, 90, 90);
    /// Pinned reference runs, in the order they were pinned (dashed over the live run).
    pub const PINS: [Color32; 4] = [
        Color32::from_rgb(255, 160, 60),
        Color32::from_rgb(220, 100, 220),
        Color32::from_rgb(110, 220, 200),
        Color32::from_rgb(200, 200, 90),
    ];
    /// A pinned run's ghost in the 3D view: its pin's colour at this opacity (the outline
    /// and the ends are drawn more opaque by the shader).
    pub const GHOST_OPACITY: f32 = 0.3;

    /// A pin's colour as the 3D view's ghost colour: linear RGB + [`GHOST_OPACITY`].
    pub fn ghost_linear(c: Color32) -> [f32; 4] {
        let l = |v: u8| crate::srgb_to_linear(f32::from(v) / 255.0);
        [l(c.r()), l(c.g()), l(c.b()), GHOST_OPACITY]
    }

    /// A loaded measurement's points in the plot panes (issue 12), on the dark and the
    /// light theme: grey dots, as the PNG figures draw them, apart from every curve's hue.
    pub const MEASURED_DARK: Color32 = Color32::from_rgb(225, 225, 225);
    pub const MEASURED_LIGHT: Color32 = Color32::from_rgb(50, 50, 50);
    /// The Study panel: the paper's value and the current value of the varied parameter
    /// (vertical), the paper's reported factor (horizontal); failed runs in [`ERROR`].
    pub const STUDY_PAPER: Color32 = Color32::from_rgb(255, 127, 14);
    pub const STUDY_CURRENT: Color32 = Color32::from_rgb(120, 200, 120);
    /// The cutaway's labels (`L`): boxes, their text, the leader lines.
    pub const LABEL_BACKGROUND: Color32 = Color32::from_black_alpha(190);
    pub const LABEL_TEXT: Color32 = Color32::from_gray(245);
    pub const LEADER: Color32 = Color32::from_gray(235);
    /// A target's mark on the stroke; the active target's.
    pub const TARGET_MARK: Color32 = Color32::from_gray(150);
    pub const TARGET_ACTIVE: Color32 = TARGET;
    /// Valve badges: open, closed (the handles' green and red, darkened for white text).
    pub const BADGE_OPEN: Color32 = Color32::from_rgb(30, 140, 50);
    pub const BADGE_CLOSED: Color32 = Color32::from_rgb(190, 35, 35);
    pub const BADGE_TEXT: Color32 = Color32::WHITE;
    /// The number on a target's coloured dot.
    pub const MARK_NUMBER: Color32 = Color32::BLACK;
    /// The Modes panel (O): each family of modes (`analysis::modes::naming::FAMILIES`:
    /// conduit, chambers, piston, positioning loop, damper spool, accumulator) in the pole
    /// map, the table and the strip; the animated mode's ring.
    pub const MODE_FAMILIES: [Color32; 6] = [
        Color32::from_rgb(80, 160, 255),
        Color32::from_rgb(240, 120, 60),
        Color32::from_rgb(120, 200, 120),
        Color32::from_rgb(230, 200, 60),
        Color32::from_rgb(220, 100, 220),
        Color32::from_rgb(110, 220, 200),
    ];
    pub const MODE_ANIMATED: Color32 = Color32::from_rgb(255, 80, 80);
    /// The root locus in the pole map: each mode's path, and its poles at the slider's value.
    pub const LOCUS_PATH: Color32 = Color32::from_gray(140);
    pub const LOCUS_AT: Color32 = Color32::from_rgb(255, 120, 200);
    /// The z − z_target gauge's needle.
    pub const NEEDLE: Color32 = Color32::from_rgb(255, 210, 80);

    /// An sRGB colour in [0, 1] as egui's bytes (truncated, as the legend always drew them).
    pub fn color32(c: super::Srgb) -> Color32 {
        let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0) as u8;
        Color32::from_rgb(byte(c[0]), byte(c[1]), byte(c[2]))
    }
}

/// The PNG figures (plotters).
#[cfg(feature = "plotters")]
pub mod figure {
    use plotters::style::RGBColor;

    pub const BACKGROUND: RGBColor = RGBColor(255, 255, 255);
    /// Text, borders and measured points.
    pub const INK: RGBColor = RGBColor(0, 0, 0);
    /// The first (or only) curve of a pane: matplotlib's blue.
    pub const LINE: RGBColor = RGBColor(31, 119, 180);
    /// The second case beside the first: matplotlib's red.
    pub const SECOND_LINE: RGBColor = RGBColor(214, 39, 40);
    /// A colour of the figures, for signatures (the type itself is kept to this module).
    pub type Colour = RGBColor;
    /// Marks and lines of the studies: the model's points, a failed run, the paper's value,
    /// the nominal and the notes.
    pub const MODEL: RGBColor = LINE;
    pub const FAILED: RGBColor = SECOND_LINE;
    pub const PAPER: RGBColor = RGBColor(255, 127, 14);
    pub const NOTE: RGBColor = RGBColor(110, 110, 110);
    /// A heat-map cell without a value (the run failed).
    pub const NO_VALUE: RGBColor = RGBColor(220, 220, 220);
    /// The window's pinned runs in a saved figure (the same hues as [`super::ui::PINS`]).
    pub const REFERENCES: [RGBColor; 4] = [
        RGBColor(230, 130, 30),
        RGBColor(190, 60, 190),
        RGBColor(40, 170, 150),
        RGBColor(160, 160, 40),
    ];

    /// A heat-map cell's colour from the scene's viridis map (sRGB in 0..1).
    pub fn srgb(c: super::Srgb) -> RGBColor {
        let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        RGBColor(byte(c[0]), byte(c[1]), byte(c[2]))
    }
}

/// The overlay drawn over clip frames and stills (`render --overlay`): light marks on a
/// dark translucent panel, readable over the dark and the light background alike.
#[cfg(feature = "plotters")]
pub mod overlay {
    use plotters::style::{RGBAColor, RGBColor};

    /// The panels behind text and the strip plot.
    pub const PANEL: RGBAColor = RGBAColor(10, 12, 18, 0.72);
    pub const TEXT: RGBColor = RGBColor(238, 238, 238);
    /// Secondary text: units, tick labels.
    pub const DIM: RGBColor = RGBColor(170, 176, 186);
    /// z in the strip: a light blue.
    pub const Z: RGBColor = RGBColor(110, 185, 255);
    /// p1 − p2 in the strip: a light orange.
    pub const DP: RGBColor = RGBColor(255, 160, 80);
    /// The strip's cursor (now).
    pub const CURSOR: RGBColor = RGBColor(255, 255, 255);
    /// The caption's accent.
    pub const CAPTION: RGBColor = RGBColor(255, 225, 120);
    /// A colour of the overlay, for signatures.
    pub type Colour = RGBColor;

    /// A viridis swatch (sRGB in 0..1).
    pub fn srgb(c: super::Srgb) -> RGBColor {
        super::figure::srgb(c)
    }
}

/// The bond graph's picture (SVG and PNG, `hydropos bondgraph`).
pub mod bondgraph {
    use crate::Rgb;
    pub const BACKGROUND: Rgb = Rgb(255, 255, 255);
    pub const TEXT: Rgb = Rgb(20, 20, 20);
    pub const VALUE: Rgb = Rgb(40, 40, 40);
    pub const MUTED: Rgb = Rgb(100, 100, 100);
    pub const JUNCTION: Rgb = Rgb(0, 0, 0);
    pub const STROKE: Rgb = Rgb(0, 0, 0);
    pub const DAMPER_BOX: Rgb = Rgb(245, 247, 250);
    pub const DAMPER_EDGE: Rgb = Rgb(190, 195, 205);
    pub const STUCK: Rgb = Rgb(180, 40, 40);
    /// Labels of the damper's elements.
    pub const DAMPER: Rgb = Rgb(0, 95, 110);
    /// Bond colour from the smallest to the largest power shown (sRGB stops).
    pub const POWER: [Rgb; 5] = [
        Rgb(185, 190, 198),
        Rgb(90, 150, 200),
        Rgb(40, 110, 190),
        Rgb(235, 140, 30),
        Rgb(200, 30, 30),
    ];
    /// The window panel: under the bond or element the pointer is over ...
    pub const HOVER: Rgb = Rgb(255, 215, 90);
    /// ... and under each probed bond (its panes are in the plots).
    pub const PROBED: Rgb = Rgb(235, 60, 200);

    /// A bond-graph colour as egui takes it.
    #[cfg(feature = "egui")]
    pub fn egui(c: Rgb) -> eframe::egui::Color32 {
        eframe::egui::Color32::from_rgb(c.0, c.1, c.2)
    }
}

/// The recordings (Rerun).
#[cfg(feature = "rerun")]
pub mod recording {
    use crate::linear_to_srgb;

    /// Linear RGB + alpha → the sRGB bytes Rerun takes.
    pub fn rgba(c: [f32; 4]) -> rerun::datatypes::Rgba32 {
        let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        let s = |v: f32| byte(linear_to_srgb(v));
        rerun::datatypes::Rgba32::from_unmultiplied_rgba(s(c[0]), s(c[1]), s(c[2]), byte(c[3]))
    }
}
