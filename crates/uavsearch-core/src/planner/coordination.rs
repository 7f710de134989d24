//! Decentralised planning (`planner.coordination = "decentralised"`; beyond
//! the paper, whose planner is central). docs/assumptions.md, "Communication".
//!
//! Each searching UAV plans its own controls on its own maps
//! ([`crate::maps::beliefs`]), with what it has heard of the others: the pose
//! and plan of each one's last message. A message of step t carries the pose
//! after the move of step t and the plan made for step t (its first control
//! applied in it), so at the planning of step k the UAV dead-reckons the
//! other along that plan through the steps it has not heard of (t + 1 to
//! k - 1; a move the grid refuses is a stay) and expects the rest of it from
//! step k on, staying at its end. The others it believes search take part
//! in the objective with those expected plans held fixed (Eq 20-25 over every
//! UAV's windows, so a UAV does not count cells another will cover); every
//! other UAV holds its expected cell, which no plan enters (the collision rule
//! on what the UAV knows). The world resolves what the UAVs did not know: a
//! move into a cell an earlier UAV takes or still holds is a stay
//! ([`crate::mission::resolve_controls`]).

use super::{PlanOutput, PlanRequest, Planner};
use crate::grid::STAY;
use crate::maps::{SearchMaps, UavPose};
use crate::world::World;

/// What one UAV knows when it plans.
#[derive(Clone, Debug)]
pub struct UavView<'a> {
    /// The UAV that plans.
    pub uav: usize,
    /// Its own maps.
    pub maps: &'a SearchMaps,
    /// Every UAV's pose as it knows it (its own exact, the others expected).
    pub poses: Vec<UavPose>,
    /// The others it believes search, in UAV order.
    pub others: Vec<usize>,
    /// Their expected controls from now over the horizon, `plans[o * horizon + q]`
    /// (legal on the grid from their expected cells).
    pub plans: Vec<u8>,
    /// Which UAVs fly in the coming step (the scenario says; every UAV knows).
    pub active: Vec<bool>,
}

/// UAV `uav`'s view of `world` for a horizon of `horizon` steps.
pub fn view_of(world: &World, uav: usize, horizon: usize) -> UavView<'_> {
    let n = world.n_uavs();
    let k = world.step;
    let active = world.active();
    let mut poses = world.poses();
    let mut others = Vec::new();
    let mut plans = Vec::new();
    let Some(b) = world.beliefs.as_ref() else {
        // No beliefs (never with decentralised planning): the world as it is.
        return UavView { uav, maps: &world.maps, poses, others, plans, active };
    };
    for (j, known) in b.known(uav).iter().enumerate() {
        if j == uav {
            continue;
        }
        let mut cell = known.pose.cell;
        let mut control = known.pose.control;
        // The plan's controls after the one applied in the message's step.
        let ahead: &[u8] = match known.step {
            Some(t) => known.plan.get(1..).unwrap_or(&[]).get(k.saturating_sub(t + 1)..).unwrap_or(&[]),
            None => &[],
        };
        if let Some(t) = known.step {
            // Dead reckoning through the steps not heard of.
            for &u in known.plan.iter().skip(1).take(k.saturating_sub(t + 1)) {
                if let Some(to) = world.grid.apply(cell, u as usize) {
                    cell = to;
                    control = u as usize;
                }
            }
        }
        poses[j] = UavPose { cell, control };
        if known.searching && active[j] {
            others.push(j);
            let mut at = cell;
            for q in 0..horizon {
                let u = ahead.get(q).map_or(STAY, |&u| u as usize);
                let u = match world.grid.apply(at, u) {
                    Some(to) => {
                        at = to;
                        u
                    }
                    None => STAY,
                };
                plans.push(u as u8);
            }
        }
    }
    debug_assert_eq!(poses.len(), n);
    UavView { uav, maps: b.maps(uav), poses, others, plans, active }
}

/// One planning step with each searching UAV planning for itself (in UAV
/// order, each on its own view); the returned controls are each UAV's first
/// control as planned, in `searching` order (the mission resolves conflicts).
/// Evaluations and the best J are summed over the UAVs; the convergence curve
/// is the sum of theirs point by point (the last value held).
pub fn plan_each(planner: &mut dyn Planner, world: &World, searching: &[usize], step: usize, seed: u64) -> PlanOutput {
    let horizon = world.scenario.horizon() as usize;
    let mut out = PlanOutput::default();
    for &uav in searching {
        let view = view_of(world, uav, horizon);
        let o = planner.plan(&PlanRequest { world, searching: &[uav], step, seed, view: Some(&view) });
        out.controls.push(o.controls.first().copied().unwrap_or(STAY));
        out.horizon = o.horizon;
        out.plan.extend(o.plan.iter().take(o.horizon));
        out.evaluations += o.evaluations;
        out.objective_calls += o.objective_calls;
        out.steps_shared += o.steps_shared;
        out.steps_computed += o.steps_computed;
        out.best += o.best;
        add_curves(&mut out.convergence, &o.convergence);
        add_curves(&mut out.convergence_evaluations, &o.convergence_evaluations);
    }
    out
}

/// `acc += other` point by point, the shorter curve holding its last value.
fn add_curves<T: Copy + std::ops::Add<Output = T> + Default>(acc: &mut Vec<T>, other: &[T]) {
    let n = acc.len().max(other.len());
    let at = |v: &[T], i: usize| v.get(i).or(v.last()).copied().unwrap_or_default();
    *acc = (0..n).map(|i| at(acc, i) + at(other, i)).collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_add_point_by_point_holding_the_last_value() {
        let mut a = vec![1.0, 2.0];
        add_curves(&mut a, &[10.0, 20.0, 30.0]);
        assert_eq!(a, [11.0, 22.0, 32.0]);
        let mut e: Vec<usize> = Vec::new();
        add_curves(&mut e, &[3, 4]);
        assert_eq!(e, [3, 4]);
    }
}
