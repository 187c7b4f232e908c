//! Comparing runs: a pinned run (its samples, events, moves, parameters and controls) kept as
//! a reference, drawn dashed over the live or replayed run and labelled by what differs.

use hydropos_core::analysis::modes::{sink::EVERY_S, ModesAlong};
use hydropos_core::model::{Controls, CylinderModel, Params};
use hydropos_core::run::{run_scenario, Fanout, Log, ModelEvent, Sink};
use hydropos_core::scenario::moves::Move;
use hydropos_core::sim::SimConfig;

use super::history::{History, HISTORY_DT};

/// The most pins kept at once (one colour each).
pub const MAX_PINS: usize = hydropos_palette::ui::PINS.len();

/// A reference run.
#[derive(Debug, Clone)]
pub struct Pin {
    /// "A", "B", … in the order pinned.
    pub name: String,
    /// Where it came from: the scenario's name or "session".
    pub source: String,
    pub history: History,
    /// The modes along it (the Modes panel shows them beside the live run's).
    pub modes: ModesAlong,
    pub events: Vec<ModelEvent>,
    pub moves: Vec<Move>,
    pub params: Params,
    /// The controls at its end (the damper, the target).
    pub controls: Controls,
    /// The move in progress at its end, if any (factors so far).
    pub open_move: Option<Move>,
    pub color: eframe::egui::Color32,
    pub visible: bool,
}

impl Pin {
    /// The factors to compare: its last finished move, else the one it ended in.
    pub fn factors(&self) -> Option<Move> {
        self.moves.last().copied().or(self.open_move)
    }

    pub fn damper(&self) -> bool {
        self.controls.damper
    }
}

/// Every pin, and what each differs by.
#[derive(Debug, Clone, Default)]
pub struct Pins {
    pub pins: Vec<Pin>,
    next_letter: u8,
}

/// "F_c 100 → 50 N, damper off → on": what differs from `a` (params, damper) to `b`.
pub fn differences(a: (&Params, bool), b: (&Params, bool)) -> String {
    let mut parts: Vec<String> = hydropos_core::model::params::PARAM_SPECS
        .iter()
        .filter_map(|s| match (a.0.scalar(s.name), b.0.scalar(s.name)) {
            (Some(x), Some(y)) if x != y => Some(format!("{} {x} → {y} {}", s.name, s.unit)),
            _ => None,
        })
        .map(|s| s.trim_end().to_string())
        .collect();
    if a.1 != b.1 {
        let w = |d: bool| if d { "on" } else { "off" };
        parts.push(format!("damper {} → {}", w(a.1), w(b.1)));
    }
    parts.join(", ")
}

impl Pins {
    /// Each pin's legend: its name and its value of whatever differs among the pins and the
    /// live run (`live`: its parameters and damper), e.g. "A: damper off", "B: F_c 50 N".
    pub fn labels(&self, live: (&Params, bool)) -> Vec<String> {
        let runs: Vec<(&Params, bool)> = self
            .pins
            .iter()
            .map(|p| (&p.params, p.damper()))
            .chain(std::iter::once(live))
            .collect();
        let varying: Vec<&hydropos_core::model::params::ParamSpec> =
            hydropos_core::model::params::PARAM_SPECS
                .iter()
                .filter(|s| {
                    let v: Vec<Option<f64>> = runs.iter().map(|r| r.0.scalar(s.name)).collect();
                    v.windows(2).any(|w| w[0] != w[1])
                })
                .collect();
        let damper_varies = runs.windows(2).any(|w| w[0].1 != w[1].1);
        self.pins
            .iter()
            .map(|p| {
                let mut parts: Vec<String> = varying
                    .iter()
                    .filter_map(|s| {
                        p.params
                            .scalar(s.name)
                            .map(|v| format!("{} {v} {}", s.name, s.unit).trim_end().to_string())
                    })
                    .collect();
                if damper_varies || parts.is_empty() {
                    parts.push(format!("damper {}", if p.damper() { "on" } else { "off" }));
                }
                format!("{}: {}", p.name, parts.join(" · "))
            })
            .collect()
    }

    pub fn len(&self) -> usize {
        self.pins.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pins.is_empty()
    }

    /// Pins a run; when all colours are taken the oldest pin gives its place.
    #[allow(clippy::too_many_arguments)]
    pub fn pin(
        &mut self,
        source: &str,
        history: History,
        log: &Log,
        modes: ModesAlong,
        params: &Params,
        controls: Controls,
        open_move: Option<Move>,
    ) -> &Pin {
        if self.pins.len() >= MAX_PINS {
            self.pins.remove(0);
        }
        let letter = (b'A' + self.next_letter % 26) as char;
        self.next_letter = self.next_letter.wrapping_add(1);
        let used: Vec<_> = self.pins.iter().map(|p| p.color).collect();
        let color = hydropos_palette::ui::PINS
            .iter()
            .copied()
            .find(|c| !used.contains(c))
            .unwrap_or(hydropos_palette::ui::PINS[0]);
        self.pins.push(Pin {
            name: letter.to_string(),
            source: source.to_string(),
            history,
            modes,
            events: log.events.clone(),
            moves: log.moves.clone(),
            params: params.clone(),
            controls,
            open_move,
            color,
            visible: true,
        });
        let n = self.pins.len() - 1;
        &self.pins[n]
    }

    /// The visible pins, each with its legend ([`Self::labels`] against the live run).
    pub fn visible_labelled(&self, live: (&Params, bool)) -> Vec<(&Pin, String)> {
        let labels = self.labels(live);
        self.pins
            .iter()
            .zip(labels)
            .filter(|(p, _)| p.visible)
            .collect()
    }

    pub fn remove(&mut self, i: usize) {
        if i < self.pins.len() {
            self.pins.remove(i);
        }
    }

    pub fn clear(&mut self) {
        self.pins.clear();
        self.next_letter = 0;
    }
}

/// What a batch run leaves for a pin.
pub struct Batch {
    /// The scenario's name.
    pub name: String,
    pub history: History,
    pub log: Log,
    pub modes: ModesAlong,
    /// The controls at its end.
    pub controls: Controls,
}

/// Runs one of the shipped scenarios as a batch (history sampled as the window's) for a pin:
/// its history, its log, the modes along it, its end controls.
pub fn batch_for_pin(params: &Params, scenario_file: &str) -> anyhow::Result<Batch> {
    let sc = hydropos_core::scenario::builtin(scenario_file)
        .ok_or_else(|| anyhow::anyhow!("no shipped scenario `{scenario_file}`"))?;
    batch_of_scenario(params, &sc)
}

/// [`batch_for_pin`] of any scenario (the Study panel pins a study's run with it).
pub fn batch_of_scenario(
    params: &Params,
    sc: &hydropos_core::scenario::Scenario,
) -> anyhow::Result<Batch> {
    let mut history = History::default();
    let mut log = Log::default();
    let mut modes = ModesAlong::new(CylinderModel::new(params.clone()), EVERY_S);
    let mut sinks: [&mut dyn Sink; 3] = [&mut history, &mut log, &mut modes];
    let r = run_scenario(
        params,
        sc,
        SimConfig::default(),
        Some(HISTORY_DT),
        &mut Fanout(&mut sinks),
    )
    .map_err(|f| anyhow::anyhow!("scenario `{}`: {}", sc.name, f.error))?;
    Ok(Batch {
        name: sc.name.clone(),
        history,
        log,
        modes,
        controls: r.last.controls,
    })
}
