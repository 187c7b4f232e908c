//! modelDescription.xml, written from [`crate::variables::table`] and a parameter set (whose
//! values are the parameters' start values).

use std::collections::BTreeSet;
use std::fmt::Write as _;

use hydropos_core::model::Params;

use crate::variables::{start_value, table, token, Causality, Kind, Value};

/// The model identifier: the shared library's name in `binaries/<platform>/`.
pub const MODEL_IDENTIFIER: &str = "hydropos";

/// The communication step the FMU suggests \[s\] (the paper's figures are read at 1 ms).
pub const DEFAULT_STEP: f64 = 1e-3;
/// The run the FMU suggests \[s\]: the paper's move.
pub const DEFAULT_STOP: f64 = 0.3;

/// `&`, `<`, `>`, `"` and `'` as XML entities.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The whole modelDescription.xml for a parameter set.
pub fn model_description(params: &Params) -> String {
    let vars = table();
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    // Writing to a String cannot fail.
    let _ = writeln!(
        x,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"hydropos\" \
         description=\"Bond-graph model of a hydraulic positional cylinder (the bond graph of the paper's Figs. 5 and 8): \
         the piston, its chambers, supply lines, metering slots, travel holes and the damper, \
         solved by the project's Radau IIA with its stick/slip and hole events\" \
         generationTool=\"hydropos {}\" instantiationToken=\"{}\" \
         variableNamingConvention=\"flat\">",
        env!("CARGO_PKG_VERSION"),
        escape(&token())
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" \
         canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"false\" hasEventMode=\"false\" \
         providesIntermediateUpdate=\"false\"/>"
    );
    let units: BTreeSet<&str> = vars.iter().filter_map(|v| v.unit).collect();
    x.push_str("  <UnitDefinitions>\n");
    for u in units {
        let _ = writeln!(x, "    <Unit name=\"{}\"/>", escape(u));
    }
    x.push_str("  </UnitDefinitions>\n");
    x.push_str(
        "  <LogCategories>\n    <Category name=\"logEvents\" description=\"The model's \
         events: valves, sleeve, stick and slip, holes covered, moves and their quality factors\"/>\n    \
         <Category name=\"logStatusError\" description=\"Errors: refused parameters and inputs, \
         a failed step\"/>\n  </LogCategories>\n",
    );
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"0\" stopTime=\"{DEFAULT_STOP}\" \
         tolerance=\"{:e}\" stepSize=\"{DEFAULT_STEP}\"/>",
        hydropos_core::sim::DEFAULT_RTOL
    );
    x.push_str("  <ModelVariables>\n");
    for v in vars {
        let _ = write!(
            x,
            "    <{} name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            v.kind.element(),
            escape(&v.name),
            v.vr,
            escape(&v.description),
            v.causality.name(),
            v.variability
        );
        if let Some(u) = v.unit {
            let _ = write!(x, " unit=\"{}\"", escape(u));
        }
        if v.var == crate::variables::Var::StartPosition {
            x.push_str(" min=\"1\" max=\"4\"");
        }
        match start_value(v, params) {
            Some(Value::S(s)) => {
                let _ = writeln!(
                    x,
                    ">\n      <Start value=\"{}\"/>\n    </String>",
                    escape(&s)
                );
            }
            Some(s) => {
                let _ = writeln!(x, " start=\"{}\"/>", escape(&s.start_text()));
            }
            None => x.push_str("/>\n"),
        }
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(x, "    <Output valueReference=\"{}\"/>", v.vr);
    }
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        let _ = writeln!(x, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    debug_assert!(vars
        .iter()
        .all(|v| v.kind != Kind::String || v.causality == Causality::Parameter));
    x
}
