//! Each UAV's own maps fed by the links (`[comms]`, issue 21): with ideal
//! links they are the shared maps bit for bit and missions are those without
//! `[comms]`; with a delay, late readings replayed at their own step give the
//! shared maps of `delay` steps before; beliefs stay probabilities over the
//! whole range validation accepts (proptest).

use proptest::prelude::*;
use uavsearch_core::maps::SearchMaps;
use uavsearch_core::mission::{run_mission, Mission, MissionOptions};
use uavsearch_core::planner::build;
use uavsearch_core::rng::{stream, Stream};
use uavsearch_core::scenario::{CommsParams, Coordination, Topology};
use uavsearch_core::{Scenario, World};
use rand::RngExt;

fn small() -> Scenario {
    let mut s = Scenario::paper();
    s.planner.horizon = Some(6);
    s.igafa.n_it = 6;
    s
}

/// Central planning on the shared maps (the default with `[comms]` is decentralised).
fn central(mut s: Scenario) -> Scenario {
    s.planner.coordination = Some(Coordination::Central);
    s
}

fn ideal() -> CommsParams {
    CommsParams { topology: Topology::Full, p_loss: 0.0, delay: 0, ..CommsParams::default() }
}

/// Random legal controls for every UAV of `w` (resolved in UAV order).
fn random_controls(w: &World, rng: &mut impl RngExt) -> Vec<i64> {
    let mut cells = w.uav_cells.clone();
    (0..w.n_uavs())
        .map(|i| {
            let legal: Vec<usize> = (0..9).filter(|&u| w.grid.legal(&cells, i, u)).collect();
            let u = legal[rng.random_range(0..legal.len())];
            cells[i] = w.grid.apply(cells[i], u).unwrap();
            u as i64
        })
        .collect()
}

#[test]
fn with_ideal_links_missions_are_those_without_comms() {
    let s = small();
    let opts = MissionOptions { steps: Some(40), record: true };
    let range = CommsParams { range: 1e5, ..ideal() };
    for (method, seeds) in [("greedy", 1..7u64), ("csmtpe", 1..3u64)] {
        for seed in seeds {
            let a = run_mission(&s, build(method, &s).unwrap(), seed, &opts).unwrap();
            for c in [ideal(), range.clone()] {
                let with = central(Scenario { comms: Some(c), ..s.clone() });
                let b = run_mission(&with, build(method, &with).unwrap(), seed, &opts).unwrap();
                assert_eq!((&a.trajectories, &a.found_step, a.false_locks), (&b.trajectories, &b.found_step, b.false_locks), "{method} {seed}");
                assert_eq!(a.target_trajectories, b.target_trajectories);
                for (x, y) in a.records.iter().zip(&b.records) {
                    assert_eq!((&x.prob, &x.certainty, &x.response), (&y.prob, &y.certainty, &y.response));
                }
            }
        }
    }
}

#[test]
fn with_ideal_links_every_uav_holds_the_shared_maps_bit_for_bit() {
    let s = Scenario { comms: Some(ideal()), ..Scenario::paper() };
    let mut rng = stream(3, Stream::Planner);
    let mut w = World::new(s, 3).unwrap();
    for _ in 0..25 {
        let u = random_controls(&w, &mut rng);
        w.step(&u).unwrap();
        for i in 0..w.n_uavs() {
            assert!(w.belief(i) == &w.maps, "UAV {i} at step {}", w.step);
        }
    }
}

/// Runs a mission and checks at every step that each UAV's settled belief is
/// the shared maps of `delay` steps before (every message delivered, late).
fn settled_is_shared_of_delay_before(seed: u64, delay: usize, steps: usize, method: &str) -> Result<usize, TestCaseError> {
    let mut s = central(small());
    s.comms = Some(CommsParams { delay: delay as i64, ..ideal() });
    let mut m = Mission::new(&s, build(method, &s).unwrap(), seed, &MissionOptions { steps: Some(steps), record: false }).unwrap();
    let mut shared: Vec<SearchMaps> = Vec::new();
    while m.step() {
        shared.push(m.world.maps.clone());
        let b = m.world.beliefs.as_ref().unwrap();
        for i in 0..m.world.n_uavs() {
            let (settled, at) = b.settled(i);
            match at {
                Some(t) => prop_assert!(settled == &shared[t], "UAV {} settled at step {} (world step {})", i, t, m.world.step),
                None => prop_assert!(m.world.step <= delay),
            }
        }
    }
    Ok(m.result.found_step.iter().flatten().count() + m.result.false_locks)
}

#[test]
fn late_readings_replayed_at_their_step_give_the_shared_maps_of_delay_steps_before() {
    // Greedy finds targets and makes locks within 80 steps on these seeds:
    // the clears of locks, found targets and held cells travel late too.
    let mut events = 0;
    for (seed, delay) in [(1, 1), (2, 3), (3, 5)] {
        events += settled_is_shared_of_delay_before(seed, delay, 80, "greedy").unwrap();
    }
    assert!(events > 0, "the missions locked on something");
}

#[test]
fn a_uav_that_hears_nothing_knows_only_its_own_readings() {
    let s = Scenario { comms: Some(CommsParams { p_loss: 1.0, ..ideal() }), ..Scenario::paper() };
    let mut rng = stream(4, Stream::Planner);
    let mut w = World::new(s, 4).unwrap();
    let mut seen = vec![vec![false; w.grid.n_cells()]; w.n_uavs()];
    for _ in 0..15 {
        let u = random_controls(&w, &mut rng);
        w.step(&u).unwrap();
        for o in &w.observations {
            seen[o.uav][o.cell] = true;
        }
    }
    for (i, own) in seen.iter().enumerate() {
        let chi = &w.belief(i).certainty;
        // Certainty (Eq 14-15) rises only where a reading was applied.
        assert!(chi.iter().zip(own).all(|(&c, &s)| s || c == 0.0), "UAV {i}");
        assert!(chi.iter().zip(own).any(|(&c, &s)| s && c > 0.0));
        assert!(w.belief(i) != &w.maps);
    }
}

#[test]
fn a_restored_world_keeps_each_uavs_maps_and_the_messages_on_their_way() {
    let s = Scenario { comms: Some(CommsParams { p_loss: 0.3, delay: 2, ..ideal() }), ..Scenario::paper() };
    let mut rng = stream(5, Stream::Planner);
    let mut a = World::new(s.clone(), 5).unwrap();
    for _ in 0..4 {
        let u = random_controls(&a, &mut rng);
        a.step(&u).unwrap();
    }
    let mut b = World::from_state(&a.to_state()).unwrap();
    for _ in 0..5 {
        let u = random_controls(&a, &mut rng);
        a.step(&u).unwrap();
        b.step(&u).unwrap();
        for i in 0..a.n_uavs() {
            assert!(a.belief(i) == b.belief(i));
            assert_eq!(a.beliefs.as_ref().unwrap().known(i), b.beliefs.as_ref().unwrap().known(i));
        }
    }
    // A state without the UAVs' maps is refused for a scenario with [comms].
    let state = a.to_state();
    assert!(state.contains("\"beliefs\":{"));
    let e = World::from_state(&state.replace("\"beliefs\":{", "\"unknown\":{")).unwrap_err().to_string();
    assert!(e.contains("each UAV's maps"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn beliefs_stay_probabilities(
        p_loss in 0.0f64..=1.0,
        delay in 0i64..4,
        range in 50.0f64..3000.0,
        hops in prop::option::of(1i64..3),
        seed in any::<u64>(),
    ) {
        let c = CommsParams { range, p_loss, delay, hops, topology: Topology::Range };
        let s = Scenario { comms: Some(c), ..Scenario::paper() };
        prop_assert!(s.validate().is_ok());
        let mut rng = stream(seed, Stream::Planner);
        let mut w = World::new(s, seed).unwrap();
        for _ in 0..8 {
            let u = random_controls(&w, &mut rng);
            w.step(&u).unwrap();
        }
        for i in 0..w.n_uavs() {
            let m = w.belief(i);
            let bad = m.prob.iter().chain(&m.certainty).chain(&m.response).filter(|v| !(0.0..=1.0).contains(*v)).count();
            prop_assert_eq!(bad, 0, "UAV {}", i);
        }
    }

    #[test]
    fn late_readings_equal_on_time_readings_at_any_delay(seed in 0u64..1000, delay in 1usize..5) {
        settled_is_shared_of_delay_before(seed, delay, 20, "greedy")?;
    }
}

#[test]
fn each_agent_observes_its_own_maps_and_the_others_where_it_last_heard_of_them() {
    use uavsearch_core::env::{EnvOptions, Layout, SearchEnv};
    let observe = |s: &Scenario, window: Option<usize>, steps: usize| {
        let mut env = SearchEnv::new(s, EnvOptions { window, ..EnvOptions::default() }, 6).unwrap();
        for k in 0..steps {
            env.step(&[(k % 8) as i64, 6, 4]).unwrap();
        }
        let mut out = vec![0.0f32; env.obs_len(Layout::Agents)];
        env.observe(Layout::Agents, &mut out);
        (out, env)
    };
    let plain = Scenario::paper();
    for window in [None, Some(3)] {
        // Ideal links: the observations without [comms].
        let ideal_s = Scenario { comms: Some(ideal()), ..plain.clone() };
        assert_eq!(observe(&plain, window, 6).0, observe(&ideal_s, window, 6).0);
    }
    // Nothing heard: each agent's maps are its own, the others at their start cells.
    let deaf = Scenario { comms: Some(CommsParams { p_loss: 1.0, ..ideal() }), ..plain.clone() };
    let (out, env) = observe(&deaf, None, 6);
    let w = &env.mission().world;
    let plane = w.grid.n_cells();
    let per = 5 * plane;
    for i in 0..3 {
        let obs = &out[i * per..(i + 1) * per];
        let chi: Vec<f32> = w.belief(i).certainty.iter().map(|&v| v as f32).collect();
        assert_eq!(&obs[plane..2 * plane], &chi[..]);
        assert_eq!(obs[3 * plane + w.uav_cells[i]], 1.0);
        for j in (0..3).filter(|&j| j != i) {
            let start = World::new(deaf.clone(), 6).unwrap().uav_cells[j];
            assert_eq!(obs[4 * plane + start], 1.0, "agent {i} sees UAV {j} at its start");
            assert_eq!(obs[4 * plane + w.uav_cells[j]], 0.0);
        }
    }
    assert_ne!(&out[plane..2 * plane], &out[per + plane..per + 2 * plane]);
}

#[test]
fn the_shared_maps_option_observes_the_shared_maps_and_the_true_cells() {
    use uavsearch_core::env::{EnvOptions, Layout, Maps, SearchEnv};
    let deaf = Scenario { comms: Some(CommsParams { p_loss: 1.0, ..ideal() }), ..Scenario::paper() };
    let run = |maps: Maps| {
        let mut env = SearchEnv::new(&deaf, EnvOptions { maps, ..EnvOptions::default() }, 6).unwrap();
        for k in 0..6 {
            env.step(&[(k % 8) as i64, 6, 4]).unwrap();
        }
        let mut out = vec![0.0f32; env.obs_len(Layout::Agents)];
        env.observe(Layout::Agents, &mut out);
        (out, env)
    };
    let (shared, env) = run(Maps::Shared);
    let (own, _) = run(Maps::Own);
    let w = &env.mission().world;
    let plane = w.grid.n_cells();
    let per = 5 * plane;
    let chi: Vec<f32> = w.maps.certainty.iter().map(|&v| v as f32).collect();
    for i in 0..3 {
        let obs = &shared[i * per..(i + 1) * per];
        assert_eq!(&obs[plane..2 * plane], &chi[..], "agent {i} sees the shared certainty");
        for j in (0..3).filter(|&j| j != i) {
            assert_eq!(obs[4 * plane + w.uav_cells[j]], 1.0, "agent {i} sees UAV {j} where it is");
        }
        assert_ne!(&own[i * per + plane..i * per + 2 * plane], &chi[..], "its own certainty is not the shared one");
    }
    // The option changes what is observed, not the mission.
    assert_eq!(run(Maps::Own).1.mission().world.uav_cells, w.uav_cells);
    let restored = SearchEnv::from_state(&env.to_state()).unwrap();
    assert_eq!(restored.options.maps, Maps::Shared);
}
