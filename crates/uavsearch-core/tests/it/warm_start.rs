//! The warm start (`planner.warm_start`, not in the paper): IGAFA's first
//! batch holds the seeds it is given, and the MPC seeds it with the previous
//! step's best genome, so the next step's first batch is never worse than
//! that genome decoded from the new state.

use std::collections::HashMap;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use uavsearch_core::encoding::decode_priority;
use uavsearch_core::mission::{run_mission, MissionOptions};
use uavsearch_core::objective::{EvalScratch, PlanProblem};
use uavsearch_core::optim::{Genome, Igafa, Optimizer, SearchSpace};
use uavsearch_core::planner::mpc::shifted_plan;
use uavsearch_core::planner::{build, MpcPlanner, PlanRequest, Planner};
use uavsearch_core::scenario::WarmStart;
use uavsearch_core::{Scenario, World};

#[test]
fn igafa_puts_its_seeds_first_cut_or_padded_to_n_l() {
    let s = Scenario::paper();
    let w = World::new(s.clone(), 0).unwrap();
    let space = SearchSpace::new(&w.grid, w.uav_cells.clone(), 10, s.igafa.n_l as usize);
    let n_l = space.n_l;
    let long: Vec<u32> = space.reachable.iter().cycle().take(n_l + 5).copied().collect();
    let short: Vec<u32> = space.reachable[..3].to_vec();
    let mut opt = Igafa::new(s.igafa.clone());
    opt.seed(vec![Genome::Priority(long.clone()), Genome::Motion(vec![0; 4]), Genome::Priority(short.clone())]);
    let batch = opt.ask(&space, &mut Pcg64::seed_from_u64(1));
    assert_eq!(batch.len(), s.igafa.n_p as usize);
    let genes = |g: &Genome| match g {
        Genome::Priority(v) => v.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(genes(&batch[0]), long[..n_l].to_vec()); // cut to N_L
    let padded = genes(&batch[1]); // the motion genome is not IGAFA's: ignored
    assert_eq!(padded.len(), n_l);
    assert_eq!(padded[..3], short[..]);
    assert!(padded.iter().all(|g| space.reachable.contains(g)));
    assert!(batch.iter().all(|g| genes(g).len() == n_l));
}

fn igafa(s: &Scenario) -> Box<dyn Optimizer> {
    Box::new(Igafa::new(s.igafa.clone()))
}

#[test]
fn the_next_steps_first_batch_is_no_worse_than_the_previous_best() {
    for (seed, mode) in [(0, WarmStart::Shifted), (1, WarmStart::Both), (2, WarmStart::Shifted)] {
        let mut s = Scenario::paper();
        s.planner.horizon = Some(8);
        s.igafa.n_it = 4;
        s.planner.warm_start = mode;
        let mut w = World::new(s.clone(), seed).unwrap();
        let mut p = MpcPlanner::new("t", s.clone(), Box::new(igafa));
        let searching = [0usize, 1, 2];
        let nk = 8;
        for step in 0..4 {
            let o = p.plan(&PlanRequest { world: &w, searching: &searching, step, seed, view: None });
            let genome = match p.previous_genome() {
                Some(Genome::Priority(g)) => g.clone(),
                other => panic!("{other:?}"),
            };
            let previous: HashMap<usize, Vec<u8>> =
                searching.iter().enumerate().map(|(i, &u)| (u, o.plan[i * nk..(i + 1) * nk].to_vec())).collect();
            w.step(&o.controls.iter().map(|&u| u as i64).collect::<Vec<_>>()).unwrap();
            // J of the previous best genome from the new state, as the next step scores it.
            let driving = shifted_plan(&previous, &searching, nk);
            let pb = PlanProblem::new(&s, &w.grid, w.field.clone(), &w.maps, w.poses(), searching.to_vec(), &w.active(), driving.as_deref());
            let mut controls = Vec::new();
            decode_priority(&w.grid, &w.uav_cells, &searching, nk, &genome, &mut controls);
            let j = pb.evaluate(&controls, &mut EvalScratch::default());
            let next = p.plan(&PlanRequest { world: &w, searching: &searching, step: step + 1, seed, view: None });
            assert!(next.convergence[0] <= j + 1e-9 * j.abs().max(1.0), "step {step}: {} > {j}", next.convergence[0]);
            // The next round starts from this state with a fresh planner (a first plan, then its successor).
            p = MpcPlanner::new("t", s.clone(), Box::new(igafa));
        }
    }
}

#[test]
fn off_is_the_paper_and_every_mode_is_deterministic() {
    let run = |mode: WarmStart| {
        let mut s = Scenario::paper();
        s.planner.horizon = Some(6);
        s.igafa.n_it = 3;
        s.planner.warm_start = mode;
        let p = build("csmtpe", &s).unwrap();
        run_mission(&s, p, 5, &MissionOptions { steps: Some(8), record: false }).unwrap().trajectories
    };
    for mode in [WarmStart::Shifted, WarmStart::Greedy, WarmStart::Both, WarmStart::Hold] {
        assert_eq!(run(mode), run(mode));
    }
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.igafa.n_it = 3;
    let p = build("csmtpe", &s).unwrap();
    let paper = run_mission(&s, p, 5, &MissionOptions { steps: Some(8), record: false }).unwrap().trajectories;
    assert_eq!(run(WarmStart::Off), paper);
}

#[test]
fn decentralised_a_warm_start_keeps_each_uavs_own_previous_best() {
    use uavsearch_core::scenario::{CommsParams, Coordination, Topology};
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.igafa.n_it = 3;
    s.planner.warm_start = WarmStart::Both;
    let opts = MissionOptions { steps: Some(10), record: false };
    // A lone UAV plans decentralised exactly as the central planner, warm start included.
    let mut lone = s.clone();
    lone.uavs.truncate(1);
    let mut d = Scenario { comms: Some(CommsParams { topology: Topology::Full, ..CommsParams::default() }), ..lone.clone() };
    d.planner.coordination = Some(Coordination::Decentralised);
    let a = run_mission(&lone, build("csmtpe", &lone).unwrap(), 4, &opts).unwrap();
    let b = run_mission(&d, build("csmtpe", &d).unwrap(), 4, &opts).unwrap();
    assert_eq!((&a.trajectories, &a.convergence), (&b.trajectories, &b.convergence));
    // Three UAVs decentralised with a warm start: deterministic, and not the cold start's missions.
    let mut three = Scenario { comms: Some(CommsParams { range: 800.0, ..CommsParams::default() }), ..s.clone() };
    three.planner.coordination = Some(Coordination::Decentralised);
    let run = |sc: &Scenario| run_mission(sc, build("csmtpe", sc).unwrap(), 4, &opts).unwrap().convergence;
    assert_eq!(run(&three), run(&three));
    let mut cold = three.clone();
    cold.planner.warm_start = WarmStart::Off;
    assert_ne!(run(&three), run(&cold));
}

#[test]
fn hold_seeds_the_straight_run_along_each_uavs_last_control() {
    use uavsearch_core::grid::STAY;
    use uavsearch_core::planner::mpc::hold_seed;
    let mut s = Scenario::paper();
    s.planner.horizon = Some(8);
    s.igafa.n_it = 3;
    s.planner.warm_start = WarmStart::Hold;
    let nk = 8;
    let searching = [0usize, 1, 2];
    let mut w = World::new(s.clone(), 3).unwrap();
    let pb = |w: &World| PlanProblem::new(&s, &w.grid, w.field.clone(), &w.maps, w.poses(), searching.to_vec(), &w.active(), None);
    // At the start every UAV stays: no seed.
    assert!(hold_seed(&pb(&w), &searching).is_none());
    // Each UAV on its own course (E, N, NE), then the seed flies each straight on.
    let courses = [0i64, 2, 1];
    w.step(&courses).unwrap();
    let genome = hold_seed(&pb(&w), &searching).expect("every UAV moves");
    let genes = match &genome {
        Genome::Priority(g) => g.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(genes.len(), 3);
    let mut controls = Vec::new();
    decode_priority(&w.grid, &w.uav_cells, &searching, nk, &genes, &mut controls);
    for (i, &u) in courses.iter().enumerate() {
        // Straight on until the run's end (the border may cut it short), then in place.
        let run = &controls[i * nk..(i + 1) * nk];
        let moving = run.iter().take_while(|&&c| c as i64 == u).count();
        assert!(moving >= 1 && run[moving..].iter().all(|&c| c as usize == STAY), "uav {i}: {run:?}");
        let mut cell = w.uav_cells[i];
        for _ in 0..moving {
            cell = w.grid.apply(cell, u as usize).unwrap();
        }
        assert_eq!(cell, genes[i] as usize);
        assert!(moving == nk || w.grid.apply(cell, u as usize).is_none(), "uav {i} stopped short of the border");
    }
    // The plan is never worse under J than the held course (the seed is in the first batch).
    let j = pb(&w).evaluate(&controls, &mut EvalScratch::default());
    let mut p = MpcPlanner::new("t", s.clone(), Box::new(igafa));
    let o = p.plan(&PlanRequest { world: &w, searching: &searching, step: 1, seed: 3, view: None });
    assert!(o.best <= j + 1e-9 * j.abs().max(1.0), "{} > {j}", o.best);
    // A UAV that stays: no seed.
    w.step(&[0, STAY as i64, 1]).unwrap();
    assert!(hold_seed(&pb(&w), &searching).is_none());
}

#[test]
fn auto_holds_the_course_with_a_prior_and_starts_cold_on_a_flat_map() {
    use uavsearch_core::scenario::{MapPrior, Prior};
    let user = Scenario::default();
    assert_eq!(user.planner.warm_start, WarmStart::Auto);
    assert!(!user.map_is_flat());
    assert_eq!(user.warm_start(), WarmStart::Hold);
    let mut flat = user.clone();
    flat.maps.prior = MapPrior::Uniform;
    assert_eq!(flat.warm_start(), WarmStart::Off);
    let mut uniform_targets = user.clone();
    uniform_targets.targets = vec![Prior::Uniform; 2];
    assert_eq!(uniform_targets.warm_start(), WarmStart::Off);
    // The paper's method starts cold; a value set is the value used.
    assert_eq!(Scenario::paper().warm_start(), WarmStart::Off);
    for w in [WarmStart::Off, WarmStart::Shifted, WarmStart::Greedy, WarmStart::Both, WarmStart::Hold] {
        let mut s = flat.clone();
        s.planner.warm_start = w;
        assert_eq!(s.warm_start(), w);
    }
    // auto plans as hold with a prior, and as off on a flat map, mission for mission.
    let opts = MissionOptions { steps: Some(6), record: false };
    let run = |sc: &Scenario| {
        let mut sc = sc.clone();
        sc.planner.horizon = Some(6);
        sc.igafa.n_it = 3;
        run_mission(&sc, build("csmtpe", &sc).unwrap(), 2, &opts).unwrap().convergence
    };
    let with = |sc: &Scenario, w: WarmStart| Scenario { planner: uavsearch_core::scenario::PlannerParams { warm_start: w, ..sc.planner.clone() }, ..sc.clone() };
    assert_eq!(run(&user), run(&with(&user, WarmStart::Hold)));
    assert_ne!(run(&user), run(&with(&user, WarmStart::Off)));
    assert_eq!(run(&flat), run(&with(&flat, WarmStart::Off)));
}
