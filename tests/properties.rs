//! Property tests: random sequences of valve, sleeve and damper events keep the state
//! physical.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::paper;
use hydropos::model::Target;
use hydropos::sim::{ControlChange, SimConfig, Simulation};
use proptest::prelude::*;

fn change() -> impl Strategy<Value = ControlChange> {
    prop_oneof![
        any::<bool>().prop_map(ControlChange::Valve1),
        any::<bool>().prop_map(ControlChange::Valve2),
        prop_oneof![
            Just(0.0),
            Just(90.0),
            Just(180.0),
            Just(270.0),
            -360.0..720.0f64
        ]
        .prop_map(ControlChange::SleeveDeg),
        any::<bool>().prop_map(ControlChange::Damper),
        (1u8..=4).prop_map(|n| ControlChange::Target(Target::from_number(n).unwrap())),
        Just(ControlChange::ReverseValves),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_controls_keep_the_state_physical(
        start in 1u8..=4,
        damper in any::<bool>(),
        events in prop::collection::vec((0.0..0.25f64, change()), 1..8),
    ) {
        let params = paper();
        let p0 = params.p0;
        let mut sim = Simulation::at_rest(params, Target::from_number(start).unwrap(), damper, SimConfig::default()).unwrap();
        let (lo, hi) = sim.model().derived.stroke(sim.params());
        let mut events = events;
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        let check = |sim: &Simulation| -> Result<(), TestCaseError> {
            let x = sim.state();
            prop_assert!(x.is_finite(), "non-finite state {x:?}");
            prop_assert!(lo <= x.z && x.z <= hi, "z = {} outside the stroke [{lo}, {hi}]", x.z);
            for p in [x.p1, x.p2, x.p_l1, x.p_l2, x.p_a] {
                prop_assert!((-1e6..=2.0 * p0).contains(&p), "pressure {p} Pa out of range in {x:?}");
            }
            Ok(())
        };
        for (t, c) in events {
            let mut bad = None;
            let goal = t.max(sim.time());
            common::pieces_to(&mut sim, goal, &mut |v| {
                let x = v.state_at(v.t1());
                if bad.is_none() && !(x.is_finite() && lo <= x.z && x.z <= hi) {
                    bad = Some(x);
                }
            }).unwrap();
            prop_assert!(bad.is_none(), "left the physical range inside a step: {bad:?}");
            check(&sim)?;
            sim.apply(c).unwrap();
        }
        common::pieces_to(&mut sim, 0.3, &mut |_| {}).unwrap();
        check(&sim)?;
    }
}
