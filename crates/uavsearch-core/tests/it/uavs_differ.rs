//! UAVs that differ (`uavs` tables, issue 21): each UAV's own window, Eq 6
//! and p^F in the world and the objective, and its time in the mission.

use uavsearch_core::api::plan::objective;
use uavsearch_core::mission::{run_mission, Mission, MissionOptions};
use uavsearch_core::planner::build;
use uavsearch_core::scenario::{EvalMode, UavParams, UavSpec};
use uavsearch_core::{Scenario, World};

fn table(p: [f64; 2]) -> UavParams {
    UavParams { position: p, ..UavParams::default() }
}

fn with_table(i: usize, t: impl FnOnce(&mut UavParams)) -> Scenario {
    let mut s = Scenario::paper();
    let mut u = table(s.uav_position(i));
    t(&mut u);
    s.uavs[i] = UavSpec::Table(u);
    s
}

#[test]
fn errors_name_the_uavs_field_and_its_range() {
    let cases: Vec<(Scenario, &str, &str)> = vec![
        (with_table(1, |u| u.gamma_d = Some(4)), "uavs[1].gamma_d", "odd"),
        (with_table(0, |u| u.p_max = Some(1.5)), "uavs[0].p_max", "[0, 1]"),
        (with_table(2, |u| u.p_min = Some(0.99)), "uavs[2].p_min", "<= uavs[2].p_max"),
        (with_table(0, |u| u.d_min = Some(900.0)), "uavs[0].d_min", "< uavs[0].d_max"),
        (with_table(1, |u| u.p_false = Some(-0.1)), "uavs[1].p_false", "[0, 1]"),
        (with_table(1, |u| u.endurance = Some(0)), "uavs[1].endurance", "[1, 1000000]"),
        (with_table(1, |u| u.start_step = Some(-2)), "uavs[1].start_step", "[0, 1000000]"),
        (with_table(1, |u| u.position = [5000.0, 10.0]), "uavs[1].position", "inside the area"),
    ];
    for (s, field, range) in cases {
        let e = s.validate().expect_err(field).to_string();
        assert!(e.contains(field) && e.contains(range), "{field}: {e}");
    }
    let e = Scenario::from_json(r#"{"uavs": [{"position": [50.0, 50.0], "gamma": 3}]}"#).unwrap_err().to_string();
    assert!(e.contains("uavs[0]") && e.contains("gamma"), "{e}");
    let e = Scenario::from_json(r#"{"uavs": [{"gamma_d": 3}]}"#).unwrap_err().to_string();
    assert!(e.contains("uavs[0]") && e.contains("position"), "{e}");
}

#[test]
fn a_table_with_nothing_set_is_the_plain_uav() {
    let plain = Scenario::paper();
    let mut tables = plain.clone();
    tables.uavs = (0..3).map(|i| UavSpec::Table(table(plain.uav_position(i)))).collect();
    let opts = MissionOptions { steps: Some(6), record: true };
    let a = run_mission(&plain, build("csmtpe", &plain).unwrap(), 4, &opts).unwrap();
    let b = run_mission(&tables, build("csmtpe", &tables).unwrap(), 4, &opts).unwrap();
    assert_eq!((&a.trajectories, &a.target_trajectories, &a.found_per_step), (&b.trajectories, &b.target_trajectories, &b.found_per_step));
    assert_eq!(a.convergence, b.convergence);
    for (x, y) in a.records.iter().zip(&b.records) {
        assert_eq!((&x.prob, &x.certainty, &x.response, &x.alarms), (&y.prob, &y.certainty, &y.response, &y.alarms));
    }
}

#[test]
fn each_uav_reads_with_its_own_window_and_p_false() {
    let mut s = with_table(1, |u| {
        u.gamma_d = Some(7);
        u.p_false = Some(1.0);
    });
    s.sensing.p_false = 0.0;
    let mut w = World::new(s.clone(), 2).unwrap();
    assert_eq!((w.windows[0].side(), w.windows[1].side()), (5, 7));
    w.step(&[8, 8, 8]).unwrap();
    let count = |u: usize| w.observations.iter().filter(|o| o.uav == u).count();
    let alarms = |u: usize| w.observations.iter().filter(|o| o.uav == u && o.alarm).count();
    // UAV 1 at (35, 18) sees all 49 cells; the others their 25.
    assert_eq!((count(0), count(1), count(2)), (25, 49, 25));
    // p^F = 1 for UAV 1 only: one false alarm a step (per UAV), none for the others (no target in their windows).
    assert_eq!(alarms(1), 1);
    let t0 = w.target_cells();
    let near = |u: usize| w.windows[u].cells_around(&w.grid, w.uav_cells[u]).any(|(_, c, _)| t0.contains(&c));
    for u in [0, 2] {
        if !near(u) {
            assert_eq!(alarms(u), 0);
        }
    }
    // The filter takes each UAV's own p^F (Eq 11-12, paper likelihood, p_filter unset).
    assert!(w.observations.iter().all(|o| o.p_false == if o.uav == 1 { 1.0 } else { 0.0 }));
    assert_eq!(w.alarm_windows().len(), 3 * 49);
}

#[test]
fn the_objective_reads_each_uavs_own_sensor() {
    // J of UAV 1 planning alone with its own gamma_D = 7 and Eq 6 equals J with
    // those values as the scenario's, in both modes.
    let own = with_table(1, |u| {
        u.gamma_d = Some(7);
        u.p_max = Some(0.8);
        u.d_max = Some(600.0);
    });
    let mut everyone = Scenario::paper();
    everyone.sensing.gamma_d = 7;
    everyone.sensing.p_max = 0.8;
    everyone.sensing.d_max = 600.0;
    let (a, b) = (World::new(own, 0).unwrap(), World::new(everyone, 0).unwrap());
    let plan: Vec<u8> = (0..20).map(|q| [0u8, 1, 2, 3, 4, 5, 6, 7, 8, 0][q % 10]).collect();
    for mode in [EvalMode::Shared, EvalMode::Rollout] {
        let ja = objective(&a, &[1], &plan, mode, None).unwrap();
        let jb = objective(&b, &[1], &plan, mode, None).unwrap();
        assert_eq!(ja, jb, "{mode:?}");
        let plain = objective(&World::new(Scenario::paper(), 0).unwrap(), &[1], &plan, mode, None).unwrap();
        assert_ne!(ja, plain, "{mode:?}: the own sensor changes J");
    }
}

#[test]
fn a_uav_flies_from_its_start_step_for_its_endurance() {
    let s = with_table(2, |u| {
        u.start_step = Some(3);
        u.endurance = Some(4);
    });
    let mut m = Mission::new(&s, build("greedy", &s).unwrap(), 1, &MissionOptions { steps: Some(12), record: true }).unwrap();
    let start = m.world.uav_cells[2];
    let mut flew = Vec::new();
    while m.step() {
        let k = m.result.steps_run - 1;
        let sensed = m.world.observations.iter().any(|o| o.uav == 2);
        flew.push(sensed);
        if !(3..7).contains(&k) {
            assert!(m.result.records[k].planned[2].is_empty(), "step {k}: an inactive UAV is not planned");
        }
    }
    assert_eq!(flew, [false, false, false, true, true, true, true, false, false, false, false, false]);
    let t = &m.result.trajectories;
    assert!(t[..4].iter().all(|c| c[2] == start), "it holds its start cell before step 3");
    assert!(t[7..].iter().all(|c| c[2] == t[7][2]), "it holds its cell after it left");
    assert!(m.world.has_left(2) && !m.world.has_left(0));
}

#[test]
fn a_mission_whose_uavs_have_all_left_ends() {
    let mut s = Scenario::paper();
    s.uavs = (0..3)
        .map(|i| UavSpec::Table(UavParams { endurance: Some(2 + i as i64), ..table(Scenario::paper().uav_position(i)) }))
        .collect();
    s.sensing.p_thold = 1.0; // no target is found
    let r = run_mission(&s, build("random", &s).unwrap(), 0, &MissionOptions { steps: Some(20), record: false }).unwrap();
    assert_eq!(r.steps_run, 4);
    assert_eq!(r.found_per_step.len(), 21);
}

#[test]
fn the_targets_do_not_see_a_uav_out_of_the_mission() {
    // UAV 0 next to a target: with it out of the mission the targets move as without it.
    let mut near = Scenario::paper();
    near.uavs = vec![[2450.0, 1450.0].into(), [150.0, 150.0].into()];
    // No false alarms, and UAV 1 far from the targets: its readings do not depend on the noise.
    near.sensing.p_false = 0.0;
    let mut away = near.clone();
    away.uavs[0] = UavSpec::Table(UavParams { start_step: Some(50), ..table([2450.0, 1450.0]) });
    let mut alone = near.clone();
    alone.uavs = vec![[150.0, 150.0].into()];
    let run = |s: &Scenario, controls: &[i64]| {
        let mut w = World::new(s.clone(), 9).unwrap();
        for _ in 0..5 {
            w.step(controls).unwrap();
        }
        (w.targets.clone(), w.maps.prob.clone())
    };
    let (t_away, p_away) = run(&away, &[1, 8]);
    let (t_alone, p_alone) = run(&alone, &[8]);
    assert_eq!(t_away, t_alone);
    assert_eq!(p_away, p_alone, "Eq 10 does not see it either");
    assert_ne!(run(&near, &[1, 8]).0, t_away);
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Over the whole range validation accepts: a UAV's readings carry its own
        /// Eq 6 (p^D in [p_min, p_max], a window of at most gamma_D^2 cells) and
        /// its own p^F, only while it flies, and the maps stay probabilities.
        #[test]
        fn a_uav_reads_with_its_own_sensor_while_it_flies(
            half in 0i64..5,
            p_max in 0.0f64..=1.0,
            p_min_frac in 0.0f64..=1.0,
            d_min in 0.0f64..800.0,
            d_span in 1.0f64..800.0,
            p_false in 0.0f64..=1.0,
            start in 0i64..4,
            endurance in 1i64..4,
            likelihood_paper in any::<bool>(),
        ) {
            let p_min = p_max * p_min_frac;
            let mut s = with_table(1, |u| {
                u.gamma_d = Some(2 * half + 1);
                u.p_max = Some(p_max);
                u.p_min = Some(p_min);
                u.d_min = Some(d_min);
                u.d_max = Some(d_min + d_span);
                u.p_false = Some(p_false);
                u.start_step = Some(start);
                u.endurance = Some(endurance);
            });
            if !likelihood_paper {
                s.sensing.likelihood = uavsearch_core::scenario::LikelihoodModel::Consistent;
            }
            prop_assert!(s.validate().is_ok());
            let mut w = World::new(s.clone(), 3).unwrap();
            for k in 0..8usize {
                w.step(&[0, 2, 4]).unwrap();
                let own: Vec<_> = w.observations.iter().filter(|o| o.uav == 1).collect();
                let flies = (start as usize..(start + endurance) as usize).contains(&k);
                prop_assert_eq!(!own.is_empty(), flies, "step {}", k);
                prop_assert!(own.len() <= ((2 * half + 1) * (2 * half + 1)) as usize);
                for o in &own {
                    prop_assert!(o.p_d >= p_min - 1e-12 && o.p_d <= p_max + 1e-12);
                    if likelihood_paper {
                        prop_assert_eq!(o.p_false, p_false);
                    }
                }
                prop_assert!(w.maps.prob.iter().all(|&p| (0.0..=1.0).contains(&p)));
            }
            // J of a plan that includes it (in or out of the mission) is finite in both modes.
            for mode in [EvalMode::Shared, EvalMode::Rollout] {
                let nk = s.horizon() as usize;
                let j = objective(&w, &[0, 1], &vec![8u8; 2 * nk], mode, None).unwrap();
                prop_assert!(j.is_finite());
            }
        }
    }
}
