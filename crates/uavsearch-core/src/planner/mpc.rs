//! The MPC planner of Section 4 (Eq 19): an optimizer minimises J (Eq 25)
//! over candidates, and the first control of the best is applied.

use super::{BatchScorer, Greedy, PlanOutput, PlanRequest, Planner};
use crate::encoding::decode_priority;
use crate::grid::STAY;
use crate::maps::UavPose;
use crate::objective::PlanProblem;
use crate::optim::{Genome, Optimizer, SearchSpace};
use crate::rng::sub_stream;
use crate::scenario::{EvalMode, Scenario, WarmStart};
use std::collections::HashMap;

/// Builds a fresh optimizer for each planning step.
pub type OptimizerFactory = Box<dyn Fn(&Scenario) -> Box<dyn Optimizer> + Send + Sync>;

pub struct MpcPlanner {
    name: String,
    scenario: Scenario,
    factory: OptimizerFactory,
    /// The previous best plan, per UAV: the controls it had not yet applied.
    previous: HashMap<usize, Vec<u8>>,
    scorer: BatchScorer,
    /// With `planner.warm_start`: the previous step's best genome, per
    /// planning UAV when decentralised (key `Some(uav)`), else under `None`.
    previous_genome: HashMap<Option<usize>, Genome>,
    /// With `planner.warm_start` greedy or both: the greedy method, for its next moves.
    greedy: Option<Greedy>,
}

impl MpcPlanner {
    pub fn new(name: impl Into<String>, scenario: Scenario, factory: OptimizerFactory) -> Self {
        let scorer = BatchScorer::new(scenario.planner.threads);
        let greedy = matches!(scenario.warm_start(), WarmStart::Greedy | WarmStart::Both).then(|| Greedy::new(&scenario));
        MpcPlanner { name: name.into(), scenario, factory, previous: HashMap::new(), scorer, previous_genome: HashMap::new(), greedy }
    }

    /// The previous step's best genome of the central planner, kept with
    /// `planner.warm_start` (None without it, or before the first step).
    pub fn previous_genome(&self) -> Option<&Genome> {
        self.previous_genome.get(&None)
    }

    /// The warm start's seeds (`planner.warm_start`): the previous best
    /// genome, and the greedy genome (each searching UAV's greedy next cell,
    /// in UAV order, as the decoder takes genes at the first step, then the
    /// previous best's genes). A UAV the greedy method holds in place gets no
    /// gene (a gene at its own cell is skipped by the decoder), so the later
    /// UAVs' first destinations then shift: the seed is a candidate like any
    /// other, scored by J. Priority genomes only.
    fn seeds(&mut self, req: &PlanRequest<'_>) -> Vec<Genome> {
        let mode = self.scenario.warm_start();
        let previous = match self.previous_genome.get(&req.view.map(|v| v.uav)) {
            Some(Genome::Priority(g)) => Some(g.clone()),
            _ => None,
        };
        let mut out = Vec::new();
        if matches!(mode, WarmStart::Shifted | WarmStart::Both) {
            if let Some(g) = &previous {
                out.push(Genome::Priority(g.clone()));
            }
        }
        if let Some(greedy) = self.greedy.as_mut() {
            let w = req.world;
            let moves = greedy.plan(req).controls;
            let mut genes: Vec<u32> = req
                .searching
                .iter()
                .zip(&moves)
                .filter(|&(_, &u)| u != STAY)
                .filter_map(|(&uav, &u)| w.grid.apply(w.uav_cells[uav], u).map(|c| c as u32))
                .collect();
            genes.extend(previous.unwrap_or_default());
            out.push(Genome::Priority(genes));
        }
        out
    }

    /// The previous plan shifted by one step (staying at its end), in the
    /// candidate layout for `searching`; `None` if there is none.
    fn driving(&self, searching: &[usize], nk: usize) -> Option<Vec<u8>> {
        shifted_plan(&self.previous, searching, nk)
    }

    /// The controls a genome stands for, or None if a motion genome has an
    /// illegal move: such a candidate gets the worst fitness, as its authors
    /// did (Phung and Ha's MPSO scores an invalid path as the worst).
    ///
    /// `planned` are the UAVs the genome is for: `pb.searching` centrally;
    /// decentralised, the one planning UAV, the first of `pb.searching`,
    /// whose controls are followed by the others' fixed ones (`fixed`).
    fn controls_of(&self, pb: &PlanProblem, planned: &[usize], fixed: &[u8], space: &SearchSpace, g: &Genome) -> Option<Vec<u8>> {
        let cells: Vec<usize> = pb.uavs.iter().map(|u| u.cell).collect();
        let mut out = Vec::new();
        match g {
            Genome::Priority(genes) => decode_priority(&pb.grid, &cells, planned, pb.horizon, genes, &mut out),
            Genome::Real(x) => {
                let genes = space.real_to_priority(x);
                decode_priority(&pb.grid, &cells, planned, pb.horizon, &genes, &mut out)
            }
            Genome::Motion(u) => out = self.legal_motion(pb, planned, &cells, u.clone())?,
            Genome::MotionReal(x) => out = self.legal_motion(pb, planned, &cells, SearchSpace::motion_vectors_to_controls(x))?,
        }
        out.extend_from_slice(fixed);
        Some(out)
    }

    /// A motion genome's controls if its moves are legal (and, with
    /// `baselines.me_reject_revisits`, no UAV revisits a cell, as in Phung and Ha).
    fn legal_motion(&self, pb: &PlanProblem, planned: &[usize], cells: &[usize], u: Vec<u8>) -> Option<Vec<u8>> {
        use crate::encoding::motion::{is_legal, revisits};
        if !is_legal(&pb.grid, cells, planned, pb.horizon, &u) {
            return None;
        }
        if self.scenario.baselines.me_reject_revisits && revisits(&pb.grid, cells, planned, pb.horizon, &u) {
            return None;
        }
        Some(u)
    }
}

/// The seed of `planner.warm_start = "hold"`: the priority genome whose
/// decoding flies each planned UAV (`planned`, indices into `pb.uavs`)
/// straight on along its last control for the horizon: one destination per
/// UAV, in UAV order (the decoder's order at the first step), the last cell
/// of the run of up to N_K moves along that control. None if a planned UAV's
/// last control is to stay or its first move is not free.
pub fn hold_seed(pb: &PlanProblem, planned: &[usize]) -> Option<Genome> {
    let mut genes = Vec::with_capacity(planned.len());
    for &i in planned {
        let UavPose { cell, control } = pb.uavs[i];
        if control == STAY {
            return None;
        }
        let mut end = cell;
        for _ in 0..pb.horizon {
            match pb.grid.apply(end, control) {
                Some(next) => end = next,
                None => break,
            }
        }
        if end == cell {
            return None;
        }
        genes.push(end as u32);
    }
    Some(Genome::Priority(genes))
}

/// The plan that drives the shared prediction (Section 4, shared mode): the
/// previous step's best plan of each UAV (`previous[uav]`) shifted by one
/// step, staying at its end, in the candidate layout for `searching`; `None`
/// if there is no previous plan.
pub fn shifted_plan(previous: &HashMap<usize, Vec<u8>>, searching: &[usize], nk: usize) -> Option<Vec<u8>> {
    if previous.is_empty() {
        return None;
    }
    let mut out = vec![STAY as u8; searching.len() * nk];
    for (s, uav) in searching.iter().enumerate() {
        if let Some(rest) = previous.get(uav) {
            for (q, &u) in rest.iter().skip(1).take(nk).enumerate() {
                out[s * nk + q] = u;
            }
        }
    }
    Some(out)
}

impl Planner for MpcPlanner {
    fn name(&self) -> &str {
        &self.name
    }

    fn reads_beliefs(&self) -> bool {
        true
    }

    fn plan(&mut self, req: &PlanRequest<'_>) -> PlanOutput {
        let s = &self.scenario;
        let nk = s.horizon() as usize;
        let w = req.world;
        let shared = s.planner.mode == EvalMode::Shared;
        let (pb, fixed, cells, others, mut rng) = match req.view {
            None => {
                let driving = if shared { self.driving(req.searching, nk) } else { None };
                let pb = PlanProblem::new(s, &w.grid, w.field.clone(), &w.maps, w.poses(), req.searching.to_vec(), &w.active(), driving.as_deref());
                let cells: Vec<usize> = req.searching.iter().map(|&i| w.uav_cells[i]).collect();
                let others: Vec<usize> = (0..w.n_uavs()).filter(|i| !req.searching.contains(i)).map(|i| w.uav_cells[i]).collect();
                (pb, Vec::new(), cells, others, sub_stream(req.seed, 0x5EA2_0000 + req.step as u64))
            }
            Some(v) => {
                // Decentralised (planner/coordination.rs): this UAV's controls
                // first, then the others' expected plans, held fixed.
                let mut joint = vec![v.uav];
                joint.extend(&v.others);
                let own = self.driving(&[v.uav], nk);
                let driving = (shared && (own.is_some() || !v.others.is_empty())).then(|| {
                    let mut d = own.unwrap_or_else(|| vec![STAY as u8; nk]);
                    d.extend_from_slice(&v.plans);
                    d
                });
                let pb = PlanProblem::new(s, &w.grid, w.field.clone(), v.maps, v.poses.clone(), joint, &v.active, driving.as_deref());
                let here = v.poses[v.uav].cell;
                let others: Vec<usize> = (0..v.poses.len()).filter(|&j| j != v.uav && v.poses[j].cell != here).map(|j| v.poses[j].cell).collect();
                // A stream of its own per UAV and step (UAV 0's is the central
                // one: a lone UAV plans as the central planner would).
                let id = 0x5EA2_0000 + req.step as u64 + ((v.uav as u64) << 40);
                (pb, v.plans.clone(), vec![here], others, sub_stream(req.seed, id))
            }
        };
        let planned = &pb.searching[..cells.len()];
        let mut space = SearchSpace::with_obstacles(&w.grid, cells.clone(), others, nk, s.igafa.n_l as usize);
        space.self_avoiding = s.baselines.me_reject_revisits;
        let mut opt = (self.factory)(s);
        let warm_start = s.warm_start();
        let warm = warm_start != WarmStart::Off;
        if warm {
            let seeds = if warm_start == WarmStart::Hold { hold_seed(&pb, planned).into_iter().collect() } else { self.seeds(req) };
            opt.seed(seeds);
        }
        self.scorer.reset();
        let mut best_genome: Option<(f64, Genome)> = None;
        while !opt.done() {
            let batch = opt.ask(&space, &mut rng);
            if batch.is_empty() {
                break;
            }
            let controls: Vec<Option<Vec<u8>>> = batch.iter().map(|g| self.controls_of(&pb, planned, &fixed, &space, g)).collect();
            let fitness = self.scorer.score(&pb, &controls);
            if warm {
                // The first of the batch's best, as the scorer keeps the first best plan.
                if let Some((i, &f)) = fitness.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) {
                    if best_genome.as_ref().is_none_or(|(b, _)| f < *b) {
                        best_genome = Some((f, batch[i].clone()));
                    }
                }
            }
            opt.tell(&space, batch, fitness, &mut rng);
        }
        if warm {
            let key = req.view.map(|v| v.uav);
            match best_genome {
                Some((_, g)) => self.previous_genome.insert(key, g),
                None => self.previous_genome.remove(&key),
            };
        }
        let sc = &mut self.scorer;
        let (steps_shared, steps_computed) = sc.steps_shared_and_computed();
        let mut out = PlanOutput {
            horizon: nk,
            best: sc.best,
            plan: std::mem::take(&mut sc.best_plan),
            evaluations: sc.evaluations,
            objective_calls: sc.objective_calls,
            steps_shared,
            steps_computed,
            convergence: std::mem::take(&mut sc.convergence),
            convergence_evaluations: std::mem::take(&mut sc.convergence_evaluations),
            ..PlanOutput::default()
        };
        if out.plan.is_empty() {
            out.plan = vec![STAY as u8; req.searching.len() * nk];
        }
        // Decentralised: only this UAV's part of the joint plan is its plan.
        out.plan.truncate(req.searching.len() * nk);
        out.controls = (0..req.searching.len()).map(|s| out.plan[s * nk] as usize).collect();
        let mine = req.searching.iter().enumerate().map(|(s, &uav)| (uav, out.plan[s * nk..(s + 1) * nk].to_vec()));
        match req.view {
            None => self.previous = mine.collect(),
            Some(_) => self.previous.extend(mine),
        }
        out
    }
}
