//! Decentralised planning (`planner.coordination`, issue 21): each UAV plans
//! on its own maps with the others as it has heard of them; a lone UAV plans
//! as the central planner; runs are deterministic on any thread count; moves
//! stay legal over the comms settings validation accepts (proptest).

use proptest::prelude::*;
use uavsearch_core::grid::STAY;
use uavsearch_core::mission::{run_mission, MissionOptions};
use uavsearch_core::planner::build;
use uavsearch_core::planner::coordination::view_of;
use uavsearch_core::scenario::{CommsParams, Coordination, EvalMode, Topology};
use uavsearch_core::world::Intent;
use uavsearch_core::{Scenario, World};

fn small() -> Scenario {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.igafa.n_it = 6;
    s
}

fn full(delay: i64, p_loss: f64) -> CommsParams {
    CommsParams { topology: Topology::Full, delay, p_loss, ..CommsParams::default() }
}

#[test]
fn unset_coordination_is_decentralised_with_comms_and_central_without() {
    let s = Scenario::paper();
    assert_eq!(s.coordination(), Coordination::Central);
    assert!(!s.beliefs_per_uav());
    let with = Scenario { comms: Some(full(0, 0.0)), ..s.clone() };
    assert_eq!(with.coordination(), Coordination::Decentralised);
    let mut alone = s.clone();
    alone.planner.coordination = Some(Coordination::Decentralised);
    assert!(alone.beliefs_per_uav(), "decentralised without [comms]: ideal links, own maps");
    assert!(!s.to_json().contains("coordination"), "unset, it stays out of the JSON and the hash");
    let e = Scenario::from_json(r#"{"planner": {"coordination": "distributed"}}"#).unwrap_err().to_string();
    assert!(e.contains("planner.coordination") && e.contains("decentralised"), "{e}");
}

#[test]
fn a_lone_uav_plans_as_the_central_planner() {
    let mut s = small();
    s.uavs.truncate(1);
    let opts = MissionOptions { steps: Some(25), record: true };
    for mode in [EvalMode::Shared, EvalMode::Rollout] {
        s.planner.mode = mode;
        let mut d = Scenario { comms: Some(full(0, 0.0)), ..s.clone() };
        d.planner.coordination = Some(Coordination::Decentralised);
        for method in ["csmtpe", "greedy"] {
            let a = run_mission(&s, build(method, &s).unwrap(), 3, &opts).unwrap();
            let b = run_mission(&d, build(method, &d).unwrap(), 3, &opts).unwrap();
            assert_eq!((&a.trajectories, &a.found_step, &a.convergence), (&b.trajectories, &b.found_step, &b.convergence), "{method} {mode:?}");
            assert_eq!(a.records.iter().map(|r| &r.planned).collect::<Vec<_>>(), b.records.iter().map(|r| &r.planned).collect::<Vec<_>>());
        }
    }
}

#[test]
fn decentralised_missions_are_deterministic_on_any_thread_count() {
    let mut s = small();
    s.comms = Some(CommsParams { range: 800.0, p_loss: 0.2, delay: 2, ..CommsParams::default() });
    let opts = MissionOptions { steps: Some(20), record: false };
    let a = run_mission(&s, build("csmtpe", &s).unwrap(), 7, &opts).unwrap();
    let mut t = s.clone();
    t.planner.threads = 2;
    let b = run_mission(&t, build("csmtpe", &t).unwrap(), 7, &opts).unwrap();
    assert_eq!((&a.trajectories, &a.convergence, &a.found_step), (&b.trajectories, &b.convergence, &b.found_step));
    // It plans differently from the central planner on the pooled maps.
    let mut c = s.clone();
    c.planner.coordination = Some(Coordination::Central);
    let central = run_mission(&c, build("csmtpe", &c).unwrap(), 7, &opts).unwrap();
    assert_ne!(a.trajectories, central.trajectories);
    assert_eq!(a.planning_ms.len(), central.planning_ms.len());
}

#[test]
fn each_uav_sees_the_others_where_their_last_heard_plans_lead() {
    let nk = 6usize;
    let mut s = small();
    s.comms = Some(full(2, 0.0));
    let mut w = World::new(s, 1).unwrap();
    // Every UAV follows its plan: east (0) for UAV 0, south (6) for the others.
    let plan = |i: usize| vec![if i == 0 { 0u8 } else { 6 }; nk];
    for _ in 0..5 {
        let intents = (0..3).map(|i| Intent { plan: plan(i), searching: true, ..Intent::default() }).collect();
        w.set_intents(intents).unwrap();
        let controls: Vec<i64> = (0..3).map(|i| plan(i)[0] as i64).collect();
        w.step(&controls).unwrap();
    }
    let v = view_of(&w, 0, nk);
    // Heard up to step 2 of 0..=4: dead reckoning through steps 3 and 4.
    assert_eq!(w.beliefs.as_ref().unwrap().known(0)[1].step, Some(2));
    assert_eq!(v.poses.iter().map(|p| p.cell).collect::<Vec<_>>(), w.uav_cells);
    assert_eq!(v.others, [1, 2]);
    // The rest of the plan of step 2 from step 5: plan[3..6], then stays.
    let expect: Vec<u8> = [6, 6, 6, STAY as u8, STAY as u8, STAY as u8].repeat(2);
    assert_eq!(v.plans, expect);
    assert!(std::ptr::eq(v.maps, w.belief(0)));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn decentralised_moves_are_legal_whatever_the_links(
        p_loss in 0.0f64..=1.0,
        delay in 0i64..6,
        range in 50.0f64..3000.0,
        seed in 0u64..1000,
    ) {
        let mut s = small();
        s.uavs = vec![[50.0, 50.0].into(), [150.0, 50.0].into(), [250.0, 50.0].into(), [50.0, 150.0].into()];
        s.comms = Some(CommsParams { range, p_loss, delay, ..CommsParams::default() });
        let r = run_mission(&s, build("greedy", &s).unwrap(), seed, &MissionOptions { steps: Some(30), record: false }).unwrap();
        let w = World::new(s, seed).unwrap();
        for pair in r.trajectories.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            for i in 0..a.len() {
                prop_assert!((0..9).any(|u| w.grid.apply(a[i], u) == Some(b[i])), "a legal move");
                prop_assert!(!b[..i].contains(&b[i]), "no two UAVs in one cell");
            }
        }
    }
}
