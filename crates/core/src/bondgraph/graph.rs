//! The bond graph of the paper's Fig. 8 (Fig. 5 without the damper) as data, and each bond's
//! effort and flow at a state, computed through the model's own functions.
//!
//! # What is in the graph
//!
//! Supply `Se_p0` → 0-junction `0_p0` → per side i the throttle `R_i` on `1_Ri` (eq. 2.3) →
//! the conduit: `C_li` on `0_li` (2.5), `I_li` and `R_li` on `1_li` (2.4, 2.6) → the chamber
//! `0_pi` with `C_i` (2.7). The piston: `1_A` (common flow A·v_z) joins the two chambers and
//! feeds the transformer `TF_A` (force A·(p1 − p2)) into the piston's 1-junction `1_vz` with
//! `I_m` (m), `R_v` (viscous) and the friction `SE_c` (2.8). The slots and holes: `R_ij` is the
//! modulated resistance from chamber i through the openings drained by valve j (j = 1: valve I,
//! targets 1 and 2; j = 2: valve II, targets 3 and 4), eq. 2.1 with the areas of Fig. 3 and
//! SPEC §2; each group's openings meet in its drain channel `0_gI` / `0_gII`, which the shutoff
//! valve `V_I` / `V_II` (an MR that is a short when open and passes no flow when closed) joins
//! to the tank `Se_pz` through `0_pz`. The paper's "j-th outlet" is read as the outlet line of
//! valve j: that is how the model routes the flows (SPEC §9), and it also carries the
//! cross-leak of a closed valve's group (the two openings in series through the channel).
//! With the damper (Fig. 8, eqs. 3.1–3.5, SPEC §5): the bypass `R_ty` between the chambers on
//! `1_ty`, the damping passage `R_td` (`1_td`) and the spool-displacement path (`1_sp`) from
//! chamber 2 to the accumulator `0_pa` with `C_a` and the plug `R_a` to its own tank `Se_pza`;
//! the check-valve bridge `MTF_b` (modulus sgn(p2 − p_a), eq. 3.1: its spool side carries
//! p_t1 − p_t2 = |p2 − p_a|) and the spool area `TF_At` drive the spool's 1-junction `1_vy`
//! with `I_t`, `R_tv`, the spring `C_s`, the flow force `R_th` (3.2–3.4) and the end stops
//! `C_stop`, `R_stop` (SPEC §9, numerical).
//!
//! # Signs and causality
//!
//! Each bond points from → to; its effort and flow are signed so that e·f > 0 is power going
//! from → to. Bonds point the way power goes in normal operation (supply to tank, chamber 1
//! through the piston to chamber 2, into every one-port element). The causal stroke is at the
//! end that receives the effort ([`End`]). Storage elements have integral causality, as the
//! model integrates them, with two exceptions that follow the model's hybrid and switched
//! parts:
//! - **The piston stuck** ([`Friction::Stuck`]): the friction `SE_c` is then a flow source
//!   (kind `Sf`) imposing v_z = 0 on `1_vz`; its effort is the holding force that balances the
//!   junction, A·(p1 − p2) (|·| ≤ F_c, else the piston would slide), and the mass `I_m` is in
//!   derivative causality with effort m·dv_z/dt = 0. While sliding, `SE_c` is an effort source
//!   F_c·s (s = ±1, the sliding direction, fixed for the segment; SPEC §4) and dissipates.
//! - **A valve closed**: `V_j` imposes zero flow, so the channel `0_gj` takes its pressure from
//!   the openings: `R_1j` is in the inverse (effort-out) causality and the series pair is an
//!   algebraic loop that the model solves in closed form (effective area a1·a2/√(a1² + a2²)).
//!   The channel pressure shown is the one that law implies,
//!   p_g = p1 + (p2 − p1)·a2²/(a1² + a2²) (exact for the square-root law; p1 or p2 when only
//!   one chamber touches the channel; p_z when neither does and the channel is cut off).
//!   An open valve holds its channel at p_z.
//!
//! # How the values are computed
//!
//! Every bond's effort and flow come from the state and the model's functions
//! ([`CylinderModel::flows`], [`throttle_flow`], [`pressure_force`], [`damper::spring_force`]),
//! except the storage bonds (the flow into each C on a 0-junction, the effort on each I, and
//! the stuck friction's holding force): those are what the graph's junction laws leave, so
//! the tests can compare them with [`CylinderModel::derivatives`] — the graph re-derives the
//! model's equations and a picture that drifted from the model fails them.
//!
//! The check-valve bridge is the one element that is not exactly power-conserving: the model
//! smooths |p2 − p_a| and sgn(p2 − p_a) over p_sg = 10 kPa (SPEC §9), so its two ports differ
//! by that smoothing's loss (counted as dissipated in `model::balance`), which vanishes for
//! |p2 − p_a| ≫ p_sg.

use crate::model::controls::Controls;
use crate::model::damper;
use crate::model::hydraulics::{throttle_flow, Derived};
use crate::model::params::Params;
use crate::model::piston::{pressure_force, Friction};
use crate::model::state::State;
use crate::model::system::{CylinderModel, Flows, GroupFlows};
use crate::sim::Snapshot;

/// Kinds of bond-graph elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// Effort source.
    Se,
    /// Flow source.
    Sf,
    /// Resistance.
    R,
    /// Modulated resistance.
    MR,
    /// Capacitance.
    C,
    /// Inertance.
    I,
    /// Transformer.
    TF,
    /// Modulated transformer.
    MTF,
}

impl ElementKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ElementKind::Se => "Se",
            ElementKind::Sf => "Sf",
            ElementKind::R => "R",
            ElementKind::MR => "MR",
            ElementKind::C => "C",
            ElementKind::I => "I",
            ElementKind::TF => "TF",
            ElementKind::MTF => "MTF",
        }
    }

    /// Two-port elements (transformers); every other kind is a one-port.
    pub fn ports(self) -> usize {
        match self {
            ElementKind::TF | ElementKind::MTF => 2,
            _ => 1,
        }
    }
}

/// 0-junction (common effort, flows sum to zero) or 1-junction (common flow, efforts sum).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JunctionKind {
    Zero,
    One,
}

impl JunctionKind {
    pub fn as_str(self) -> &'static str {
        match self {
            JunctionKind::Zero => "0",
            JunctionKind::One => "1",
        }
    }
}

/// The energy domain of a bond, which fixes its units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Domain {
    /// Pressure \[Pa\] and volume flow [m³/s].
    Hydraulic,
    /// Force \[N\] and velocity [m/s].
    Mechanical,
}

impl Domain {
    /// SI units of effort and flow.
    pub fn units(self) -> (&'static str, &'static str) {
        match self {
            Domain::Hydraulic => ("Pa", "m^3/s"),
            Domain::Mechanical => ("N", "m/s"),
        }
    }
}

/// An end of a bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum End {
    From,
    To,
}

impl End {
    pub fn as_str(self) -> &'static str {
        match self {
            End::From => "from",
            End::To => "to",
        }
    }
}

/// One element of the graph: what it is, the paper's symbol, the parameter-set names it uses
/// and its equation.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub id: &'static str,
    /// The kind in the description; the friction is `Se` here and `Sf` while the piston is
    /// stuck (see [`BondValues::kinds`]).
    pub kind: ElementKind,
    /// The paper's symbol, `_` starting a subscript (`R_11`, `C_l1`).
    pub label: &'static str,
    /// What it is, in words.
    pub name: &'static str,
    /// Names in the parameter set (`assets/params/paper.toml`) that the element uses.
    pub params: &'static [&'static str],
    /// Its constitutive law with the paper's equation number.
    pub equation: &'static str,
}

/// One junction of the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct Junction {
    pub id: &'static str,
    pub kind: JunctionKind,
    /// What its common effort or flow is.
    pub name: &'static str,
    /// Indices into [`BondGraph::bonds`] of the bonds that meet here.
    pub bonds: Vec<usize>,
}

/// What a node of the graph is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    Element(usize),
    Junction(usize),
}

/// The model's values that the bond laws read, computed once per evaluation.
pub struct Ctx<'a> {
    pub p: &'a Params,
    pub d: &'a Derived,
    pub x: &'a State,
    pub f: &'a Flows,
    pub c: &'a Controls,
    pub friction: Friction,
    /// Piston velocity as the model uses it: 0 while stuck [m/s].
    pub v: f64,
    /// Pressures of the drain channels of valve I's and valve II's groups \[Pa\].
    pub p_g: [f64; 2],
    /// Flow from chamber 1 and from chamber 2 into each group's channel [m³/s]
    /// (`q_g[j][i]`, j = group, i = chamber).
    pub q_g: [[f64; 2]; 2],
}

impl Ctx<'_> {
    fn stuck(&self) -> bool {
        self.friction == Friction::Stuck
    }
    fn valve_open(&self, j: usize) -> bool {
        if j == 0 {
            self.c.valve_1
        } else {
            self.c.valve_2
        }
    }
}

/// How a bond's effort or flow comes from the model; `None` means the storage value that the
/// bond's junction law leaves (see the module doc).
pub type Law = for<'a, 'b> fn(&'b Ctx<'a>) -> Option<f64>;
/// Where a bond's causal stroke is, possibly depending on the valves and the friction regime.
pub type StrokeRule = for<'a, 'b> fn(&'b Ctx<'a>) -> End;

/// One bond: from → to, its domain, how its values come from the model, its causality.
#[derive(Clone)]
pub struct Bond {
    /// `"{from}-{to}"`, unique (at most one bond joins two nodes).
    pub id: String,
    pub from: &'static str,
    pub to: &'static str,
    pub domain: Domain,
    pub effort: Law,
    pub flow: Law,
    pub stroke: StrokeRule,
}

impl std::fmt::Debug for Bond {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bond")
            .field("id", &self.id)
            .field("domain", &self.domain)
            .finish()
    }
}

/// A bond's values at one state (SI, signed along from → to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondValue {
    /// \[Pa\] or \[N\].
    pub effort: f64,
    /// [m³/s] or [m/s].
    pub flow: f64,
    /// The end that receives the effort.
    pub stroke: End,
}

impl BondValue {
    /// e·f \[W\], positive from → to.
    pub fn power(&self) -> f64 {
        self.effort * self.flow
    }
}

/// Every bond's values at one state, in the order of [`BondGraph::bonds`].
#[derive(Debug, Clone, PartialEq)]
pub struct BondValues {
    /// Simulated time \[s\].
    pub t: f64,
    pub friction: Friction,
    pub controls: Controls,
    pub bonds: Vec<BondValue>,
    /// Each element's kind at this state (the friction is `Sf` while the piston is stuck).
    pub kinds: Vec<ElementKind>,
}

impl BondValues {
    /// The largest |e·f| of any bond \[W\].
    pub fn max_power(&self) -> f64 {
        self.bonds
            .iter()
            .map(|b| b.power().abs())
            .fold(0.0, f64::max)
    }
}

/// Why a bond graph could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BondGraphError {
    #[error(
        "the bond graph was built {} the damper but the state at t = {t} s has it {}",
        if *graph { "with" } else { "without" },
        if *state { "connected" } else { "disconnected" }
    )]
    DamperMismatch { graph: bool, state: bool, t: f64 },
    #[error("the state at t = {t} s is not finite; the bond graph has no values for it")]
    NonFinite { t: f64 },
    #[error("bond `{bond}` has no {what} at t = {t} s: its junction leaves more than one unknown")]
    Underdetermined {
        bond: String,
        what: &'static str,
        t: f64,
    },
}

/// The bond graph: elements, junctions and bonds, with or without the damper.
#[derive(Debug, Clone)]
pub struct BondGraph {
    pub damper: bool,
    pub elements: Vec<Element>,
    pub junctions: Vec<Junction>,
    pub bonds: Vec<Bond>,
}

fn at_from(_: &Ctx) -> End {
    End::From
}
fn at_to(_: &Ctx) -> End {
    End::To
}
fn storage(_: &Ctx) -> Option<f64> {
    None
}

/// Compact constructors for the tables below.
const fn el(
    id: &'static str,
    kind: ElementKind,
    label: &'static str,
    name: &'static str,
    params: &'static [&'static str],
    equation: &'static str,
) -> Element {
    Element {
        id,
        kind,
        label,
        name,
        params,
        equation,
    }
}

fn bond(
    from: &'static str,
    to: &'static str,
    domain: Domain,
    effort: Law,
    flow: Law,
    stroke: StrokeRule,
) -> Bond {
    Bond {
        id: format!("{from}-{to}"),
        from,
        to,
        domain,
        effort,
        flow,
        stroke,
    }
}

use Domain::{Hydraulic as H, Mechanical as M};
use ElementKind as K;

const SLOT_PARAMS: &[&str] = &[
    "mu",
    "rho",
    "l",
    "b",
    "x0",
    "a",
    "l_h",
    "b_h",
    "x_h",
    "holes_both_sides",
    "positions",
    "p_tr",
];
const SLOT_EQ: &str = "Q_ij = mu A_ij(z, sleeve) sqrt(2/rho) sqrtr(p_i - p_g) (eq. 2.1; A_ij of Fig. 3 and SPEC §2, A0 = l b, eq. 2.2)";

#[rustfmt::skip]
const BASE_ELEMENTS: &[Element] = &[
    el("Se_p0", K::Se, "p_0", "supply at constant pressure (SE_p)", &["p0"], "p = p0 (§2: p0 = const)"),
    el("R_1", K::R, "R_1", "throttle valve 1", &["R_th", "throttle_law", "R_1", "p_tr"], "Q_1 = sqrtr(p0 - p_l1)/R_th (eq. 2.3; (p0 - p_l1)/R_1 when throttle_law = linear)"),
    el("R_2", K::R, "R_2", "throttle valve 2", &["R_th", "throttle_law", "R_1", "p_tr"], "Q_2 = sqrtr(p0 - p_l2)/R_th (eq. 2.3; (p0 - p_l2)/R_1 when throttle_law = linear)"),
    el("C_l1", K::C, "C_l1", "capacitance of supply conduit 1", &["C_l"], "dp_l1/dt = (Q_1 - Q_l1)/C_l (eq. 2.5)"),
    el("C_l2", K::C, "C_l2", "capacitance of supply conduit 2", &["C_l"], "dp_l2/dt = (Q_2 - Q_l2)/C_l (eq. 2.5)"),
    el("I_l1", K::I, "I_l1", "inertance of supply conduit 1", &["I_l"], "dQ_l1/dt = (p_l1 - dp_l1 - p1)/I_l (eq. 2.4)"),
    el("I_l2", K::I, "I_l2", "inertance of supply conduit 2", &["I_l"], "dQ_l2/dt = (p_l2 - dp_l2 - p2)/I_l (eq. 2.4)"),
    el("R_l1", K::R, "R_l1", "resistance of supply conduit 1", &["R_l"], "dp_l1 = R_l Q_l1 (eq. 2.6)"),
    el("R_l2", K::R, "R_l2", "resistance of supply conduit 2", &["R_l"], "dp_l2 = R_l Q_l2 (eq. 2.6)"),
    el("C_1", K::C, "C_1", "capacitance of chamber 1", &["C_min", "C_max", "E_c", "A", "variable_C", "positions"], "C1 dp1/dt = Q_l1 - A v_z - Q_11 - Q_12 (+ Q_ty) (eq. 2.7); C1 = (V_d + A (z - z_lo))/E_c"),
    el("C_2", K::C, "C_2", "capacitance of chamber 2", &["C_min", "C_max", "E_c", "A", "variable_C", "positions"], "C2 dp2/dt = Q_l2 + A v_z - Q_21 - Q_22 (- Q_ty - Q_td - Q_sp) (eq. 2.7, + A v_z: SPEC §3); C2 = (V_d + A (z_hi - z))/E_c"),
    el("TF_A", K::TF, "A", "piston area: pressure difference to force", &["A"], "F = A (p1 - p2), Q = A v_z (eqs. 2.7, 2.8)"),
    el("I_m", K::I, "m", "mass of piston and load (I)", &["m"], "m dv_z/dt = A (p1 - p2) - R_v v_z - SE_c (eq. 2.8); dz/dt = v_z (eq. 2.9)"),
    el("R_v", K::R, "R_v", "viscous friction piston/sleeve", &["eta", "D_bore", "h_gap", "R_v_extra", "a", "b", "x0"], "F = R_v v_z, R_v = eta pi D_bore L_p/h_gap + R_v_extra (eq. 2.8, SPEC §1)"),
    el("SE_c", K::Se, "SE_c", "Coulomb friction (stick/slip)", &["F_c"], "sliding: F = F_c sign(v_z) (eq. 2.8, SPEC §4); stuck: v_z = 0 while |A (p1 - p2)| <= F_c"),
    el("R_11", K::MR, "R_11", "chamber 1 to valve I's openings (targets 1, 2)", SLOT_PARAMS, SLOT_EQ),
    el("R_21", K::MR, "R_21", "chamber 2 to valve I's openings (targets 1, 2)", SLOT_PARAMS, SLOT_EQ),
    el("R_12", K::MR, "R_12", "chamber 1 to valve II's openings (targets 3, 4)", SLOT_PARAMS, SLOT_EQ),
    el("R_22", K::MR, "R_22", "chamber 2 to valve II's openings (targets 3, 4)", SLOT_PARAMS, SLOT_EQ),
    el("V_I", K::MR, "V_I", "control shutoff valve I", &[], "open: p_gI = p_z (no loss); closed: Q = 0 (valve switching instantaneous, §2)"),
    el("V_II", K::MR, "V_II", "control shutoff valve II", &[], "open: p_gII = p_z (no loss); closed: Q = 0 (valve switching instantaneous, §2)"),
    el("Se_pz", K::Se, "p_z", "tank (return line)", &["p_z"], "p = p_z (§2: p_z = 0)"),
];

#[rustfmt::skip]
const DAMPER_ELEMENTS: &[Element] = &[
    el("R_ty", K::MR, "R_ty", "damper bypass, the spool's flow slot", &["w_y", "y_ov", "mu_y", "rho", "p_tr"], "Q_ty = mu_y w_y max(0, y - y_ov) sqrt(2/rho) sqrtr(p2 - p1) (Fig. 8, SPEC §5)"),
    el("R_td", K::R, "R_td", "damping passage in the spool", &["R_td"], "Q_td = (p2 - p_a)/R_td (eq. 3.5)"),
    el("MTF_b", K::MTF, "bridge", "check-valve bridge: p_t1 - p_t2 = |p2 - p_a|", &["p_sg"], "p_t1 - p_t2 = |p2 - p_a| (eq. 3.1), Q_sp = sgn(p2 - p_a) A_t v_y; smoothed over p_sg (SPEC §9)"),
    el("TF_At", K::TF, "A_t", "spool area", &["A_t"], "F = A_t (p_t1 - p_t2), Q = A_t v_y (eq. 3.2)"),
    el("I_t", K::I, "I_t", "spool mass", &["m_t"], "m_t dv_y/dt = A_t |p2 - p_a| - R_tv v_y - F_s - F_th (+ F_stop) (eq. 3.2); dy/dt = v_y (eq. 3.3)"),
    el("R_tv", K::R, "R_tv", "spool viscous friction", &["R_tv"], "F = R_tv v_y (eq. 3.2)"),
    el("C_s", K::C, "C_s", "spool spring (compliance)", &["C_s", "F_s0"], "F_s = y/C_s + F_s0 (eq. 3.4)"),
    el("R_th", K::MR, "R_th", "flow force on the spool", &["mu_y", "theta_jet", "w_y", "y_ov"], "F_th = 2 mu_y cos(theta_jet) A_y |p2 - p1| (Fig. 8, SPEC §5)"),
    el("C_stop", K::C, "k_stop", "spool end stops, spring", &["k_stop", "y_max"], "F = k_stop (y - clamp(y, 0, y_max)) (SPEC §9, numerical)"),
    el("R_stop", K::R, "c_stop", "spool end stops, damping", &["c_stop", "y_max"], "F = c_stop v_y outside [0, y_max] (SPEC §9, numerical)"),
    el("C_a", K::C, "C_a", "accumulator", &["C_a"], "C_a dp_a/dt = Q_td + Q_sp - Q_a (eq. 3.5)"),
    el("R_a", K::R, "R_a", "accumulator orifice plug", &["R_a"], "Q_a = (p_a - p_z)/R_a (eq. 3.5)"),
    el("Se_pza", K::Se, "p_z", "tank of the accumulator plug", &["p_z"], "p = p_z"),
];

#[rustfmt::skip]
const BASE_JUNCTIONS: &[(&str, JunctionKind, &str)] = &[
    ("0_p0", JunctionKind::Zero, "supply pressure p0"),
    ("1_R1", JunctionKind::One, "throttle 1 flow Q_1"),
    ("1_R2", JunctionKind::One, "throttle 2 flow Q_2"),
    ("0_l1", JunctionKind::Zero, "conduit 1 pressure p_l1"),
    ("0_l2", JunctionKind::Zero, "conduit 2 pressure p_l2"),
    ("1_l1", JunctionKind::One, "conduit 1 flow Q_l1"),
    ("1_l2", JunctionKind::One, "conduit 2 flow Q_l2"),
    ("0_p1", JunctionKind::Zero, "chamber 1 pressure p1"),
    ("0_p2", JunctionKind::Zero, "chamber 2 pressure p2"),
    ("1_A", JunctionKind::One, "swept flow A v_z"),
    ("1_vz", JunctionKind::One, "piston velocity v_z"),
    ("1_R11", JunctionKind::One, "flow Q_11"),
    ("1_R21", JunctionKind::One, "flow Q_21"),
    ("1_R12", JunctionKind::One, "flow Q_12"),
    ("1_R22", JunctionKind::One, "flow Q_22"),
    ("0_gI", JunctionKind::Zero, "drain channel of valve I"),
    ("0_gII", JunctionKind::Zero, "drain channel of valve II"),
    ("1_VI", JunctionKind::One, "flow through valve I"),
    ("1_VII", JunctionKind::One, "flow through valve II"),
    ("0_pz", JunctionKind::Zero, "return line at p_z"),
];

#[rustfmt::skip]
const DAMPER_JUNCTIONS: &[(&str, JunctionKind, &str)] = &[
    ("1_ty", JunctionKind::One, "bypass flow Q_ty"),
    ("1_td", JunctionKind::One, "damping-passage flow Q_td"),
    ("1_sp", JunctionKind::One, "spool-displacement flow Q_sp"),
    ("0_pa", JunctionKind::Zero, "accumulator pressure p_a"),
    ("1_Ra", JunctionKind::One, "plug flow Q_a"),
    ("1_vy", JunctionKind::One, "spool velocity v_y"),
];

/// The bonds without the damper, one line each: from, to, domain, effort, flow, stroke.
#[rustfmt::skip]
fn base_bonds() -> Vec<Bond> {
    vec![
        // supply and throttles (eq. 2.3)
        bond("Se_p0", "0_p0", H, |c| Some(c.p.p0), |c| Some(c.f.Q_th[0] + c.f.Q_th[1]), at_to),
        bond("0_p0", "1_R1", H, |c| Some(c.p.p0), |c| Some(c.f.Q_th[0]), at_to),
        bond("0_p0", "1_R2", H, |c| Some(c.p.p0), |c| Some(c.f.Q_th[1]), at_to),
        bond("1_R1", "R_1", H, |c| Some(c.p.p0 - c.x.p_l1), |c| Some(throttle_flow(c.p, c.x.p_l1)), at_to),
        bond("1_R2", "R_2", H, |c| Some(c.p.p0 - c.x.p_l2), |c| Some(throttle_flow(c.p, c.x.p_l2)), at_to),
        bond("1_R1", "0_l1", H, |c| Some(c.x.p_l1), |c| Some(c.f.Q_th[0]), at_from),
        bond("1_R2", "0_l2", H, |c| Some(c.x.p_l2), |c| Some(c.f.Q_th[1]), at_from),
        // conduits (eqs. 2.4-2.6)
        bond("0_l1", "C_l1", H, |c| Some(c.x.p_l1), storage, at_from),
        bond("0_l2", "C_l2", H, |c| Some(c.x.p_l2), storage, at_from),
        bond("0_l1", "1_l1", H, |c| Some(c.x.p_l1), |c| Some(c.x.Q_l1), at_to),
        bond("0_l2", "1_l2", H, |c| Some(c.x.p_l2), |c| Some(c.x.Q_l2), at_to),
        bond("1_l1", "R_l1", H, |c| Some(c.p.R_l * c.x.Q_l1), |c| Some(c.x.Q_l1), at_from),
        bond("1_l2", "R_l2", H, |c| Some(c.p.R_l * c.x.Q_l2), |c| Some(c.x.Q_l2), at_from),
        bond("1_l1", "I_l1", H, storage, |c| Some(c.x.Q_l1), at_to),
        bond("1_l2", "I_l2", H, storage, |c| Some(c.x.Q_l2), at_to),
        bond("1_l1", "0_p1", H, |c| Some(c.x.p1), |c| Some(c.x.Q_l1), at_from),
        bond("1_l2", "0_p2", H, |c| Some(c.x.p2), |c| Some(c.x.Q_l2), at_from),
        // chambers (eq. 2.7)
        bond("0_p1", "C_1", H, |c| Some(c.x.p1), storage, at_from),
        bond("0_p2", "C_2", H, |c| Some(c.x.p2), storage, at_from),
        // piston (eqs. 2.7-2.9): chamber 1 gives A v_z, chamber 2 takes it
        bond("0_p1", "1_A", H, |c| Some(c.x.p1), |c| Some(c.p.A * c.v), at_to),
        bond("1_A", "0_p2", H, |c| Some(c.x.p2), |c| Some(c.p.A * c.v), at_from),
        bond("1_A", "TF_A", H, |c| Some(c.x.p1 - c.x.p2), |c| Some(c.p.A * c.v), at_to),
        bond("TF_A", "1_vz", M, |c| Some(pressure_force(c.p, c.x.p1, c.x.p2)), |c| Some(c.v), at_to),
        bond("1_vz", "I_m", M, |c| if c.stuck() { Some(0.0) } else { None }, |c| Some(c.v),
             |c| if c.stuck() { End::From } else { End::To }),
        bond("1_vz", "R_v", M, |c| Some(c.d.r_v * c.v), |c| Some(c.v), at_from),
        bond("1_vz", "SE_c", M, |c| if c.stuck() { None } else { Some(c.p.F_c * c.friction.sign()) }, |c| Some(c.v),
             |c| if c.stuck() { End::To } else { End::From }),
        // slots and holes (eq. 2.1) into the drain channels
        bond("0_p1", "1_R11", H, |c| Some(c.x.p1), |c| Some(c.q_g[0][0]), at_to),
        bond("0_p2", "1_R21", H, |c| Some(c.x.p2), |c| Some(c.q_g[0][1]), at_to),
        bond("0_p1", "1_R12", H, |c| Some(c.x.p1), |c| Some(c.q_g[1][0]), at_to),
        bond("0_p2", "1_R22", H, |c| Some(c.x.p2), |c| Some(c.q_g[1][1]), at_to),
        bond("1_R11", "R_11", H, |c| Some(c.x.p1 - c.p_g[0]), |c| Some(c.q_g[0][0]),
             |c| if c.valve_open(0) { End::To } else { End::From }),
        bond("1_R21", "R_21", H, |c| Some(c.x.p2 - c.p_g[0]), |c| Some(c.q_g[0][1]), at_to),
        bond("1_R12", "R_12", H, |c| Some(c.x.p1 - c.p_g[1]), |c| Some(c.q_g[1][0]),
             |c| if c.valve_open(1) { End::To } else { End::From }),
        bond("1_R22", "R_22", H, |c| Some(c.x.p2 - c.p_g[1]), |c| Some(c.q_g[1][1]), at_to),
        bond("1_R11", "0_gI", H, |c| Some(c.p_g[0]), |c| Some(c.q_g[0][0]),
             |c| if c.valve_open(0) { End::From } else { End::To }),
        bond("1_R21", "0_gI", H, |c| Some(c.p_g[0]), |c| Some(c.q_g[0][1]), at_from),
        bond("1_R12", "0_gII", H, |c| Some(c.p_g[1]), |c| Some(c.q_g[1][0]),
             |c| if c.valve_open(1) { End::From } else { End::To }),
        bond("1_R22", "0_gII", H, |c| Some(c.p_g[1]), |c| Some(c.q_g[1][1]), at_from),
        // shutoff valves I and II to tank
        bond("0_gI", "1_VI", H, |c| Some(c.p_g[0]), |c| Some(c.q_g[0][0] + c.q_g[0][1]),
             |c| if c.valve_open(0) { End::From } else { End::To }),
        bond("0_gII", "1_VII", H, |c| Some(c.p_g[1]), |c| Some(c.q_g[1][0] + c.q_g[1][1]),
             |c| if c.valve_open(1) { End::From } else { End::To }),
        bond("1_VI", "V_I", H, |c| Some(c.p_g[0] - c.p.p_z), |c| Some(c.q_g[0][0] + c.q_g[0][1]),
             |c| if c.valve_open(0) { End::From } else { End::To }),
        bond("1_VII", "V_II", H, |c| Some(c.p_g[1] - c.p.p_z), |c| Some(c.q_g[1][0] + c.q_g[1][1]),
             |c| if c.valve_open(1) { End::From } else { End::To }),
        bond("1_VI", "0_pz", H, |c| Some(c.p.p_z), |c| Some(c.q_g[0][0] + c.q_g[0][1]), at_from),
        bond("1_VII", "0_pz", H, |c| Some(c.p.p_z), |c| Some(c.q_g[1][0] + c.q_g[1][1]), at_from),
        bond("0_pz", "Se_pz", H, |c| Some(c.p.p_z), |c| Some(c.f.Q_out1 + c.f.Q_out2), at_from),
    ]
}

/// The damper's bonds (Fig. 8, eqs. 3.1-3.5).
#[rustfmt::skip]
fn damper_bonds() -> Vec<Bond> {
    vec![
        // bypass between the chambers
        bond("0_p2", "1_ty", H, |c| Some(c.x.p2), |c| Some(c.f.damper.Q_ty), at_to),
        bond("1_ty", "R_ty", H, |c| Some(c.x.p2 - c.x.p1), |c| Some(c.f.damper.Q_ty), at_to),
        bond("1_ty", "0_p1", H, |c| Some(c.x.p1), |c| Some(c.f.damper.Q_ty), at_from),
        // damping passage and spool displacement into the accumulator
        bond("0_p2", "1_td", H, |c| Some(c.x.p2), |c| Some(c.f.damper.Q_td), at_to),
        bond("1_td", "R_td", H, |c| Some(c.x.p2 - c.x.p_a), |c| Some(c.f.damper.Q_td), at_to),
        bond("1_td", "0_pa", H, |c| Some(c.x.p_a), |c| Some(c.f.damper.Q_td), at_from),
        bond("0_p2", "1_sp", H, |c| Some(c.x.p2), |c| Some(c.f.damper.Q_sp), at_to),
        bond("1_sp", "MTF_b", H, |c| Some(c.x.p2 - c.x.p_a), |c| Some(c.f.damper.Q_sp), at_to),
        bond("1_sp", "0_pa", H, |c| Some(c.x.p_a), |c| Some(c.f.damper.Q_sp), at_from),
        // the bridge (eq. 3.1) and the spool (eqs. 3.2-3.4)
        bond("MTF_b", "TF_At", H, |c| Some(c.f.damper.dp_bridge), |c| Some(c.p.A_t * c.x.v_y), at_to),
        bond("TF_At", "1_vy", M, |c| Some(c.p.A_t * c.f.damper.dp_bridge), |c| Some(c.x.v_y), at_to),
        bond("1_vy", "I_t", M, storage, |c| Some(c.x.v_y), at_to),
        bond("1_vy", "R_tv", M, |c| Some(c.p.R_tv * c.x.v_y), |c| Some(c.x.v_y), at_from),
        bond("1_vy", "C_s", M, |c| Some(damper::spring_force(c.p, c.x.y)), |c| Some(c.x.v_y), at_from),
        bond("1_vy", "R_th", M, |c| Some(c.f.damper.F_th), |c| Some(c.x.v_y), at_from),
        bond("1_vy", "C_stop", M, |c| Some(c.p.k_stop * stop_penetration(c.p, c.x.y)), |c| Some(c.x.v_y), at_from),
        bond("1_vy", "R_stop", M, |c| Some(stop_damping(c.p, c.x.y, c.x.v_y)), |c| Some(c.x.v_y), at_from),
        // accumulator (eq. 3.5)
        bond("0_pa", "C_a", H, |c| Some(c.x.p_a), storage, at_from),
        bond("0_pa", "1_Ra", H, |c| Some(c.x.p_a), |c| Some(c.f.damper.Q_a), at_to),
        bond("1_Ra", "R_a", H, |c| Some(c.x.p_a - c.p.p_z), |c| Some(c.f.damper.Q_a), at_to),
        bond("1_Ra", "Se_pza", H, |c| Some(c.p.p_z), |c| Some(c.f.damper.Q_a), at_from),
    ]
}

/// How far the spool is beyond an end stop [m] (SPEC §9).
fn stop_penetration(p: &Params, y: f64) -> f64 {
    if y < 0.0 {
        y
    } else if y > p.y_max {
        y - p.y_max
    } else {
        0.0
    }
}

/// The end stops' damping force, c_stop·v_y beyond a stop [N] (SPEC §9).
fn stop_damping(p: &Params, y: f64, v_y: f64) -> f64 {
    if y < 0.0 || y > p.y_max {
        p.c_stop * v_y
    } else {
        0.0
    }
}

/// The drain channel's pressure and the flows from chambers 1 and 2 into it (see the
/// module doc: an open valve holds the channel at p_z; a closed one passes the cross-leak).
fn channel(g: &GroupFlows, open: bool, x: &State, p_z: f64) -> (f64, [f64; 2]) {
    if open {
        return (p_z, g.to_tank);
    }
    let [a1, a2] = g.area;
    let p_g = if a1 > 0.0 && a2 > 0.0 {
        x.p1 + (x.p2 - x.p1) * a2 * a2 / (a1 * a1 + a2 * a2)
    } else if a1 > 0.0 {
        x.p1
    } else if a2 > 0.0 {
        x.p2
    } else {
        p_z
    };
    (p_g, [-g.cross, g.cross])
}

impl BondGraph {
    /// The graph of Fig. 5 (`damper = false`) or Fig. 8 (`damper = true`).
    pub fn new(damper: bool) -> Self {
        let mut elements: Vec<Element> = BASE_ELEMENTS.to_vec();
        let mut bonds = base_bonds();
        let mut js: Vec<(&'static str, JunctionKind, &'static str)> = BASE_JUNCTIONS.to_vec();
        if damper {
            elements.extend_from_slice(DAMPER_ELEMENTS);
            bonds.extend(damper_bonds());
            js.extend_from_slice(DAMPER_JUNCTIONS);
        }
        let junctions = js
            .into_iter()
            .map(|(id, kind, name)| Junction {
                id,
                kind,
                name,
                bonds: bonds
                    .iter()
                    .enumerate()
                    .filter(|(_, b)| b.from == id || b.to == id)
                    .map(|(i, _)| i)
                    .collect(),
            })
            .collect();
        Self {
            damper,
            elements,
            junctions,
            bonds,
        }
    }

    /// Whether element `i` belongs to the damper (Fig. 8's part 4).
    pub fn is_damper_element(&self, i: usize) -> bool {
        self.elements
            .get(i)
            .is_some_and(|e| DAMPER_ELEMENTS.iter().any(|d| d.id == e.id))
    }

    /// The node with this id.
    pub fn node(&self, id: &str) -> Option<Node> {
        if let Some(i) = self.elements.iter().position(|e| e.id == id) {
            return Some(Node::Element(i));
        }
        self.junctions
            .iter()
            .position(|j| j.id == id)
            .map(Node::Junction)
    }

    /// Index of the bond with this id.
    pub fn bond_index(&self, id: &str) -> Option<usize> {
        self.bonds.iter().position(|b| b.id == id)
    }

    /// Index of the bond attached to element `id` (its first port for a transformer).
    pub fn element_bond(&self, id: &str) -> Option<usize> {
        self.bonds.iter().position(|b| b.from == id || b.to == id)
    }

    /// The bonds attached to element `i`.
    pub fn element_bonds(&self, i: usize) -> Vec<usize> {
        let id = self.elements.get(i).map_or("", |e| e.id);
        self.bonds
            .iter()
            .enumerate()
            .filter(|(_, b)| b.from == id || b.to == id)
            .map(|(k, _)| k)
            .collect()
    }

    /// Every bond's effort and flow at the snapshot's state, through the model's functions.
    pub fn evaluate(
        &self,
        model: &CylinderModel,
        snap: &Snapshot,
    ) -> Result<BondValues, BondGraphError> {
        let t = snap.t;
        if snap.controls.damper != self.damper {
            return Err(BondGraphError::DamperMismatch {
                graph: self.damper,
                state: snap.controls.damper,
                t,
            });
        }
        let x = &snap.state;
        if !x.is_finite() {
            return Err(BondGraphError::NonFinite { t });
        }
        let p = &model.params;
        let f = model.flows(x, &snap.controls);
        let (pg1, q1) = channel(&f.left, snap.controls.valve_1, x, p.p_z);
        let (pg2, q2) = channel(&f.right, snap.controls.valve_2, x, p.p_z);
        let ctx = Ctx {
            p,
            d: &model.derived,
            x,
            f: &f,
            c: &snap.controls,
            friction: snap.friction,
            v: if snap.friction == Friction::Stuck {
                0.0
            } else {
                x.v_z
            },
            p_g: [pg1, pg2],
            q_g: [q1, q2],
        };
        let known: Vec<(Option<f64>, Option<f64>)> = self
            .bonds
            .iter()
            .map(|b| ((b.effort)(&ctx), (b.flow)(&ctx)))
            .collect();
        let mut bonds = Vec::with_capacity(self.bonds.len());
        for (i, b) in self.bonds.iter().enumerate() {
            let (e, fl) = known[i];
            let effort = match e {
                Some(v) => v,
                None => self.residual(i, JunctionKind::One, &known, t)?,
            };
            let flow = match fl {
                Some(v) => v,
                None => self.residual(i, JunctionKind::Zero, &known, t)?,
            };
            bonds.push(BondValue {
                effort,
                flow,
                stroke: (b.stroke)(&ctx),
            });
        }
        let kinds = self
            .elements
            .iter()
            .map(|e| {
                if e.id == "SE_c" && snap.friction == Friction::Stuck {
                    ElementKind::Sf
                } else {
                    e.kind
                }
            })
            .collect();
        Ok(BondValues {
            t,
            friction: snap.friction,
            controls: snap.controls,
            bonds,
            kinds,
        })
    }

    /// The effort (at a 1-junction) or flow (at a 0-junction) of bond `i` that balances the
    /// junction of that kind at one of its ends, from the other bonds' known values.
    fn residual(
        &self,
        i: usize,
        kind: JunctionKind,
        known: &[(Option<f64>, Option<f64>)],
        t: f64,
    ) -> Result<f64, BondGraphError> {
        let b = &self.bonds[i];
        let what = match kind {
            JunctionKind::One => "effort",
            JunctionKind::Zero => "flow",
        };
        let under = || BondGraphError::Underdetermined {
            bond: b.id.clone(),
            what,
            t,
        };
        let j = self
            .junctions
            .iter()
            .find(|j| j.kind == kind && (j.id == b.from || j.id == b.to))
            .ok_or_else(under)?;
        // Σ into the junction = Σ out of it; solve for bond i.
        let mut sum = 0.0;
        for &k in &j.bonds {
            if k == i {
                continue;
            }
            let v = match kind {
                JunctionKind::One => known[k].0,
                JunctionKind::Zero => known[k].1,
            }
            .ok_or_else(under)?;
            let bk = &self.bonds[k];
            sum += if bk.to == j.id { v } else { -v };
        }
        Ok(if b.from == j.id { sum } else { -sum })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn every_bond_joins_known_nodes_and_ports_match_kinds() {
        for damper in [false, true] {
            let g = BondGraph::new(damper);
            let mut ids = HashSet::new();
            for b in &g.bonds {
                assert!(g.node(b.from).is_some(), "{}: unknown from", b.id);
                assert!(g.node(b.to).is_some(), "{}: unknown to", b.id);
                assert!(ids.insert(b.id.clone()), "{}: duplicate", b.id);
            }
            for (i, e) in g.elements.iter().enumerate() {
                assert_eq!(g.element_bonds(i).len(), e.kind.ports(), "{}", e.id);
            }
            for j in &g.junctions {
                assert!(j.bonds.len() >= 2, "{} has {} bonds", j.id, j.bonds.len());
            }
            let mut names = HashSet::new();
            for e in &g.elements {
                assert!(names.insert(e.id), "{} twice", e.id);
                for p in e.params {
                    let known = crate::model::params::spec_of(p).is_some()
                        || matches!(
                            *p,
                            "throttle_law" | "holes_both_sides" | "variable_C" | "positions"
                        );
                    assert!(known, "{}: `{p}` is not a parameter", e.id);
                }
            }
            for j in &g.junctions {
                assert!(names.insert(j.id), "{} twice", j.id);
            }
        }
    }
}
