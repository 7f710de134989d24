//! `[comms]` (issue 21): the links of a step, over the whole range validation
//! accepts (proptest), drawn from a stream of their own (tests/beliefs.rs:
//! what the UAVs' own maps make of them).

use proptest::prelude::*;
use uavsearch_core::mission::{run_mission, MissionOptions};
use uavsearch_core::planner::build;
use uavsearch_core::rng::{stream, Stream};
use uavsearch_core::scenario::{CommsParams, Topology};
use uavsearch_core::world::comms::{draw_links, may_talk};
use uavsearch_core::{Scenario, World};

fn topology() -> impl Strategy<Value = Topology> {
    prop_oneof![Just(Topology::Range), Just(Topology::Full), Just(Topology::Ring)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn links_follow_the_topology_and_messages_follow_the_links(
        pos in prop::collection::vec((0.0f64..4000.0, 0.0f64..4000.0), 1..9),
        range in 1.0f64..6000.0,
        p_loss in 0.0f64..=1.0,
        topology in topology(),
        hops in prop::option::of(1usize..6),
        seed in any::<u64>(),
    ) {
        let positions: Vec<[f64; 2]> = pos.iter().map(|&(x, y)| [x, y]).collect();
        let n = positions.len();
        let c = CommsParams { range, p_loss, topology, ..CommsParams::default() };
        let scenario = Scenario { comms: Some(c.clone()), ..Scenario::paper() };
        prop_assert!(scenario.validate().is_ok());
        let l = draw_links(&c, &positions, &[], &mut stream(seed, Stream::Comms));
        prop_assert_eq!(l, draw_links(&c, &positions, &[], &mut stream(seed, Stream::Comms)), "deterministic");
        let l = draw_links(&c, &positions, &[], &mut stream(seed, Stream::Comms));
        for i in 0..n {
            for j in 0..n {
                // A link is a pair that may talk and a message that was not lost.
                prop_assert!(!l.direct(i, j) || may_talk(&c, &positions, i, j));
                if p_loss == 0.0 {
                    prop_assert_eq!(l.direct(i, j), may_talk(&c, &positions, i, j));
                }
                if p_loss == 1.0 {
                    prop_assert!(!l.direct(i, j));
                }
            }
            // Breadth first: each hop count is one more than a neighbour's, within the limit,
            // and nothing a reached UAV links to within the limit is left out.
            let h = l.hops_from(i, hops);
            prop_assert_eq!(h[i], Some(0));
            for j in 0..n {
                if let Some(k) = h[j] {
                    prop_assert!(k <= hops.unwrap_or(n));
                    if k > 0 {
                        prop_assert!((0..n).any(|m| h[m] == Some(k - 1) && l.direct(m, j)));
                    }
                    for m in 0..n {
                        if l.direct(j, m) && k < hops.unwrap_or(usize::MAX) {
                            prop_assert!(h[m].is_some_and(|x| x <= k + 1));
                        }
                    }
                }
            }
            // More hops reach at least as far.
            let (one, any) = (l.reach(Some(1)), l.reach(None));
            prop_assert!(one.iter().zip(&any).all(|(a, b)| !a || *b));
        }
    }
}

#[test]
fn the_comms_stream_moves_no_other_and_restored_worlds_draw_the_same_links() {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.igafa.n_it = 6;
    let mut with = s.clone();
    with.comms = Some(CommsParams { range: 1e5, p_loss: 0.2, delay: 2, hops: Some(2), topology: Topology::Range });
    // Central planning on the pooled maps (decentralised planning differs from the first step).
    with.planner.coordination = Some(uavsearch_core::scenario::Coordination::Central);
    let opts = MissionOptions { steps: Some(1), record: true };
    for method in ["csmtpe", "greedy"] {
        // The first step (before any lock can read a UAV's own maps) is the same.
        let a = run_mission(&s, build(method, &s).unwrap(), 2, &opts).unwrap();
        let b = run_mission(&with, build(method, &with).unwrap(), 2, &opts).unwrap();
        assert_eq!((&a.trajectories, &a.target_trajectories, &a.found_per_step), (&b.trajectories, &b.target_trajectories, &b.found_per_step));
        assert_eq!(a.records.last().unwrap().prob, b.records.last().unwrap().prob);
    }
    // The world draws the links of each step; without [comms] it draws none.
    let mut w = World::new(with.clone(), 5).unwrap();
    assert!(w.links.is_none());
    w.step(&[0, 1, 2]).unwrap();
    let first = w.links.clone().unwrap();
    assert_eq!(first.n, 3);
    let mut again = World::from_state(&w.to_state()).unwrap();
    assert_eq!(again.links, w.links);
    w.step(&[0, 1, 2]).unwrap();
    again.step(&[0, 1, 2]).unwrap();
    assert_eq!(again.links, w.links, "a restored world draws the same links");
    let mut plain = World::new(s, 5).unwrap();
    plain.step(&[0, 1, 2]).unwrap();
    assert!(plain.links.is_none());
}

#[test]
fn bad_comms_values_are_refused_naming_the_field() {
    let with = |c: CommsParams| Scenario { comms: Some(c), ..Scenario::paper() }.validate().unwrap_err().to_string();
    let d = CommsParams::default();
    assert!(with(CommsParams { range: 0.0, ..d.clone() }).contains("comms.range"));
    assert!(with(CommsParams { range: f64::INFINITY, ..d.clone() }).contains("comms.range"));
    assert!(with(CommsParams { p_loss: 1.5, ..d.clone() }).contains("comms.p_loss = 1.5 is out of range: must be in [0, 1]"));
    assert!(with(CommsParams { delay: -1, ..d.clone() }).contains("comms.delay = -1 is out of range: must be an integer in [0, 1000]"));
    assert!(with(CommsParams { hops: Some(0), ..d.clone() }).contains("comms.hops = 0 is out of range: must be an integer in [1, 1000]"));
    let e = Scenario::from_json(r#"{"comms": {"topology": "star"}}"#).unwrap_err().to_string();
    assert!(e.contains("comms.topology") && e.contains("range"), "{e}");
    // Absent, it is left out of the JSON (the hash of every scenario without it stays).
    assert!(!Scenario::paper().to_json().contains("comms"));
    let s = Scenario::from_json(r#"{"comms": {"range": 800.0}}"#).unwrap();
    assert_eq!(s.comms, Some(CommsParams { range: 800.0, ..CommsParams::default() }));
}
