//! The values of an element's parameters, with their units, for hover texts: each name the
//! element lists ([`super::Element::params`]) looked up in the parameter set in use.

use super::graph::Element;
use crate::model::params::{spec_of, Params, ThrottleLaw};

/// One parameter of an element: its name and its value with the unit (SI, as in the
/// parameter file), e.g. `("R_l", "3.2e9 Pa s/m^3")`.
pub type ParamValue = (&'static str, String);

/// A number with five significant digits, in exponent form outside 0.01 ..= 1e5.
fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-2..1e5).contains(&a) {
        let digits = if v == 0.0 {
            0
        } else {
            (4 - a.log10().floor() as i32).clamp(0, 6) as usize
        };
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.4e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

/// The value of parameter `name` of `p` with its unit; `None` for a name the set does not
/// have (a test keeps every element's names known).
pub fn param_value(p: &Params, name: &str) -> Option<String> {
    if let (Some(v), Some(spec)) = (p.scalar(name), spec_of(name)) {
        return Some(if spec.unit.is_empty() || spec.unit == "-" {
            number(v)
        } else {
            format!("{} {}", number(v), spec.unit)
        });
    }
    Some(match name {
        "throttle_law" => match p.throttle_law {
            ThrottleLaw::Sqrt => "sqrt (Q = sqrtr(dp)/R_th)".to_string(),
            ThrottleLaw::Linear => "linear (Q = dp/R_1)".to_string(),
        },
        "holes_both_sides" => p.holes_both_sides.to_string(),
        "variable_C" => p.variable_C.to_string(),
        "positions" => {
            let q = &p.positions;
            format!(
                "targets 1..4 at {}, {}, {}, {} m",
                number(q.p1),
                number(q.p2),
                number(q.p3),
                number(q.p4)
            )
        }
        _ => return None,
    })
}

/// Every parameter of `e` with its value in `p`.
pub fn element_params(p: &Params, e: &Element) -> Vec<ParamValue> {
    e.params
        .iter()
        .map(|&n| (n, param_value(p, n).unwrap_or_else(|| "?".into())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bondgraph::BondGraph;

    #[test]
    fn every_parameter_of_every_element_has_a_value_and_a_unit() {
        let p = Params::paper().unwrap();
        for e in &BondGraph::new(true).elements {
            for (name, v) in element_params(&p, e) {
                assert!(v != "?", "{}: `{name}` has no value", e.id);
                if let Some(spec) = spec_of(name).filter(|s| s.unit != "-") {
                    assert!(v.ends_with(spec.unit), "{}: `{name}` = {v}", e.id);
                }
            }
        }
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(1500.0), "1500");
        assert_eq!(number(2.5e-11), "2.5e-11");
        assert_eq!(number(8.95e8), "8.95e8");
        assert_eq!(number(0.0), "0");
    }
}
