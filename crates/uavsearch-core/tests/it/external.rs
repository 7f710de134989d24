//! Table 2 with outside controls: the same process as the built-in missions
//! (one lock rule), errors that name the step, UAV and control, the envs'
//! resolution of requested controls, and batched envs equal to single ones.

use proptest::prelude::*;
use uavsearch_core::env::{EnvBatch, EnvOptions, InvalidAction, SearchEnv};
use uavsearch_core::grid::{control_of_step, Grid, STAY};
use uavsearch_core::mission::{resolve_controls, run_mission, Mission, MissionOptions, MissionResult};
use uavsearch_core::planner::{build, PlanOutput};
use uavsearch_core::{PlannerError, Scenario};

fn fast() -> Scenario {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.igafa.n_p = 12;
    s.igafa.n_it = 4;
    s
}

/// Each step's control of every UAV, read off the trajectories.
fn controls_of(g: &Grid, r: &MissionResult) -> Vec<Vec<i64>> {
    r.trajectories
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(&a, &b)| {
                    let ((ra, ca), (rb, cb)) = (g.row_col(a), g.row_col(b));
                    control_of_step(cb as i32 - ca as i32, rb as i32 - ra as i32) as i64
                })
                .collect()
        })
        .collect()
}

#[test]
fn an_env_driven_by_a_planners_controls_finds_what_its_mission_found() {
    let s = fast();
    let g = Grid::new(&s.area);
    let opts = MissionOptions { record: false, steps: Some(60) };
    for (method, seed) in [("csmtpe", 3), ("greedy", 1), ("parallel", 0), ("random", 2), ("csmtpe", 7)] {
        let planned = run_mission(&s, build(method, &s).unwrap(), seed, &opts).unwrap();
        let mut env = SearchEnv::new(&s, EnvOptions { steps: Some(60), ..EnvOptions::default() }, seed).unwrap();
        let mut found = vec![0];
        for c in controls_of(&g, &planned) {
            let o = env.step(&c).unwrap();
            found.push(o.found);
        }
        let last = *found.last().unwrap();
        found.resize(61, last);
        assert_eq!(found, planned.found_per_step, "{method} seed {seed}");
        let m = env.mission();
        assert_eq!(m.result.trajectories, planned.trajectories, "{method} seed {seed}");
        assert_eq!(m.result.false_locks, planned.false_locks);
        assert_eq!(m.result.found_step, planned.found_step);
    }
}

#[test]
fn outside_controls_give_the_planned_mission() {
    // Mission::step_with with the searching UAVs' controls = Mission::step.
    let s = fast();
    let g = Grid::new(&s.area);
    let opts = MissionOptions { record: true, steps: Some(40) };
    let planned = run_mission(&s, build("greedy", &s).unwrap(), 4, &opts).unwrap();
    let mut m = Mission::external(&s, 4, &opts).unwrap();
    for c in controls_of(&g, &planned) {
        let searching = m.searching();
        let mine: Vec<i64> = searching.iter().map(|&i| c[i]).collect();
        assert!(m.step_with(&mine, PlanOutput::default(), 0.0).unwrap());
    }
    let r = m.finish();
    assert_eq!(r.found_per_step, planned.found_per_step);
    assert_eq!(r.target_trajectories, planned.target_trajectories);
    assert_eq!(r.records.len(), planned.records.len());
    assert_eq!(r.records.last().unwrap().prob, planned.records.last().unwrap().prob);
}

#[test]
fn bad_outside_controls_name_the_step_uav_and_control_and_change_nothing() {
    let mut s = fast();
    s.uavs = vec![[50.0, 50.0].into(), [150.0, 50.0].into(), [2050.0, 2050.0].into()];
    let mut m = Mission::external(&s, 1, &MissionOptions::default()).unwrap();
    m.step_with(&[8, 8, 8], PlanOutput::default(), 0.0).unwrap();
    let before = (m.world.uav_cells.clone(), m.world.maps.clone(), m.result.clone());
    let cases: [(&[i64], &str); 4] = [
        (&[8, 8], "step 1: expected one control per searching UAV (3: UAVs [0, 1, 2]), got 2"),
        (&[8, 9, 8], "step 1: control 9 for UAV 1 is out of range"),
        (&[5, 8, 8], "step 1: control 5 for UAV 0 moves UAV 0 out of the mission grid"),
        (&[0, 8, 8], "step 1: control 0 for UAV 0 moves UAV 0 into mission cell 1, which UAV 1"),
    ];
    for (controls, msg) in cases {
        let e = m.step_with(controls, PlanOutput::default(), 0.0).unwrap_err().to_string();
        assert!(e.starts_with(msg), "{e}");
    }
    assert_eq!((m.world.uav_cells.clone(), m.world.maps.clone(), m.result.clone()), before);
    // Two UAVs into one free cell: the later one is named.
    let e = m.step_with(&[2, 3, 8], PlanOutput::default(), 0.0).unwrap_err();
    assert!(matches!(e, PlannerError::IllegalControl { uav: 1, control: 3, step: 1, .. }), "{e}");
}

#[test]
fn masked_actions_raise_when_asked_to() {
    let mut s = fast();
    s.uavs = vec![[50.0, 50.0].into(), [150.0, 50.0].into(), [2050.0, 2050.0].into()];
    let raise = EnvOptions { invalid: InvalidAction::Raise, ..EnvOptions::default() };
    let mut env = SearchEnv::new(&s, raise, 0).unwrap();
    let e = env.step(&[0, 8, 8]).unwrap_err();
    assert!(matches!(e, PlannerError::IllegalControl { uav: 0, control: 0, .. }), "{e}");
    assert!(env.step(&[8, 8, 9]).is_err());
    let mut stay = SearchEnv::new(&s, EnvOptions::default(), 0).unwrap();
    stay.step(&[0, 8, 5]).unwrap(); // UAV 0 into UAV 1's cell, UAV 2 fine: UAV 0 stays
    assert_eq!(stay.mission().world.uav_cells[0], 0);
    let mut masks = vec![0u8; 27];
    stay.masks(&mut masks);
    assert_eq!(&masks[..9], &[0, 1, 1, 0, 0, 0, 0, 0, 1]);
}

#[test]
fn a_batch_steps_as_its_envs_do_alone_and_resets_itself() {
    let s = fast();
    let opts = EnvOptions { steps: Some(12), ..EnvOptions::default() };
    let seeds = [5u64, 6, 7];
    let mut batch = EnvBatch::new(&s, opts.clone(), &seeds).unwrap();
    let mut fused = EnvBatch::new(&s, opts.clone(), &seeds).unwrap();
    let mut alone: Vec<SearchEnv> = seeds.iter().map(|&k| SearchEnv::new(&s, opts.clone(), k).unwrap()).collect();
    let per = alone[0].obs_len(uavsearch_core::env::Layout::Agents);
    for t in 0..12 {
        let actions: Vec<i64> = (0..9).map(|i| ((i * 7 + t * 3) % 9) as i64).collect();
        let out = batch.step(&actions).unwrap();
        for (i, e) in alone.iter_mut().enumerate() {
            assert_eq!(out[i].0, e.step(&actions[i * 3..i * 3 + 3]).unwrap());
        }
        let mut obs = vec![0f32; 3 * per];
        batch.observe(uavsearch_core::env::Layout::Agents, &mut obs);
        // Stepping and observing in one pass gives the same.
        let mut obs2 = vec![0f32; 3 * per];
        let out2 = fused.step_observe(&actions, Some((uavsearch_core::env::Layout::Agents, &mut obs2))).unwrap();
        assert_eq!(out2, out);
        assert_eq!(obs2, obs);
        let mut one = vec![0f32; per];
        alone[2].observe(uavsearch_core::env::Layout::Agents, &mut one);
        assert_eq!(&obs[2 * per..], &one[..]);
    }
    assert!(batch.envs.iter().all(SearchEnv::done));
    // The step after the end resets each env on the next seed of its chain.
    let out = batch.step(&[8; 9]).unwrap();
    assert!(out.iter().all(|o| o.1));
    assert_eq!(batch.envs[0].seed, uavsearch_core::env::batch::next_seed(5));
    assert_eq!(batch.envs[0].mission().result.steps_run, 0);
}

#[test]
fn a_same_step_batch_resets_in_the_step_that_ends_an_episode_and_keeps_its_last_observation() {
    use uavsearch_core::env::{Autoreset, Layout};
    let s = fast();
    let opts = EnvOptions { steps: Some(5), ..EnvOptions::default() };
    let mut next = EnvBatch::new(&s, opts.clone(), &[3, 4]).unwrap();
    let mut same = EnvBatch::new(&s, opts.clone(), &[3, 4]).unwrap().with_autoreset(Autoreset::SameStep);
    let per = next.envs[0].obs_len(Layout::Central);
    let actions = [0i64, 2, 4, 6, 8, 1];
    for t in 0..5 {
        let (mut a, mut b) = (vec![0f32; 2 * per], vec![0f32; 2 * per]);
        let on = next.step_observe(&actions, Some((Layout::Central, &mut a))).unwrap();
        let os = same.step_observe(&actions, Some((Layout::Central, &mut b))).unwrap();
        assert_eq!(on.iter().map(|o| o.0).collect::<Vec<_>>(), os.iter().map(|o| o.0).collect::<Vec<_>>());
        if t < 4 {
            assert_eq!(a, b);
            assert!(os.iter().all(|o| !o.1) && same.final_observations().iter().all(Option::is_none));
        } else {
            // The step limit: same-step has reset already, next-step keeps the last observation.
            assert!(os.iter().all(|o| o.1 && o.0.truncated));
            let finals: Vec<f32> = same.final_observations().iter().flat_map(|f| f.clone().unwrap()).collect();
            assert_eq!(finals, a);
            assert_eq!(same.envs[0].seed, uavsearch_core::env::batch::next_seed(3));
            assert_eq!(same.envs[0].mission().result.steps_run, 0);
        }
    }
    // Next-step resets now, to the same episodes same-step began.
    let (mut a, mut b) = (vec![0f32; 2 * per], vec![0f32; 2 * per]);
    next.step_observe(&actions, Some((Layout::Central, &mut a))).unwrap();
    same.observe(Layout::Central, &mut b);
    assert_eq!(a, b);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Whatever is requested, the resolved controls can be applied.
    #[test]
    fn resolved_controls_are_always_legal(seed in 0u64..1000, requests in proptest::collection::vec(0i64..12, 40 * 4)) {
        let mut s = fast();
        s.uavs = vec![[50.0, 50.0].into(), [150.0, 50.0].into(), [150.0, 150.0].into(), [50.0, 150.0].into()];
        let mut m = Mission::external(&s, seed, &MissionOptions { record: false, steps: Some(40) }).unwrap();
        for req in requests.chunks(4) {
            if m.finished() { break; }
            let searching = m.searching();
            let c = resolve_controls(&m.world.grid, &m.world.uav_cells, &searching, req);
            for (k, &uav) in searching.iter().enumerate() {
                let asked = req[uav];
                prop_assert!(c[k] == asked || c[k] == STAY as i64);
            }
            prop_assert!(m.step_with(&c, PlanOutput::default(), 0.0).is_ok());
        }
    }
}
