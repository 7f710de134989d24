//! Each UAV's own maps when links are limited (`[comms]`; beyond the paper,
//! whose convention (ii) of Section 2.3 is ideal communication with no delay).
//! docs/assumptions.md, "Communication".
//!
//! Every step each UAV in the mission sends one [`Message`]: its pose after
//! the move, its readings of the step (cell, alarm or not, p^D of Eq 6, the
//! filter's P(alarm | no target)), the cells it clears (Table 2, line 11: the
//! cell of the target it tracks, the cell it holds after a false lock, a cell
//! it locks on), its plan and whether it searches. The message of step t
//! reaches the UAVs the links of step t lead to (world/comms.rs) at step
//! t + delay; a message is sent once, and what the links lose is lost.
//!
//! **Late readings are applied exactly, at their own step.** UAV i keeps a
//! *settled* belief: its maps at step k - delay, with everything it will ever
//! receive of the steps up to k - delay. When the messages of step t arrive
//! (at step t + delay) the settled belief takes step t with them: Eq 10 from
//! the poses of step t as UAV i knows them, Eq 11-18 with every reading of
//! step t it has (its own and those received, in UAV order, as the shared
//! maps take them), then the step's clears. Its *current* belief, which it
//! locks and plans with, is the settled one replayed through the last `delay`
//! steps with its own messages (own readings and clears; the others' poses as
//! last heard). So a reading that arrives d steps late changes the belief as
//! if it had been applied at its own step with the d predictions after it
//! replayed: the exact Bayes filter of the model on the readings received.
//! The cost is delay + 1 predictions of Eq 10 per UAV and step.
//!
//! With every message delivered and no delay, each UAV's maps are the shared
//! maps of [`SearchMaps::update`] bit for bit (the same operations in the
//! same order); with every message delivered and a delay, each settled
//! belief is the shared maps of `delay` steps before.

use super::{cap_at_one, FieldPrediction, ForceField, Observation, RowScratch, SearchMaps, UavPose};
use crate::grid::Grid;
use crate::scenario::{LikelihoodModel, MapParams, UavSpec};
use std::collections::VecDeque;

/// What one UAV sends in one step.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// Its cell and control after the step's move.
    pub pose: UavPose,
    /// Its readings of the step, in window order.
    pub obs: Vec<Observation>,
    /// The mission cells it clears this step (Table 2, line 11).
    pub clears: Vec<usize>,
    /// Its plan made for the step (the first control was applied in it);
    /// empty when it did not plan.
    pub plan: Vec<u8>,
    /// Whether it searched in the step (not tracking, not holding a cell).
    pub searching: bool,
}

/// What a UAV knows of another (or of itself) from its last message heard.
#[derive(Clone, Debug, PartialEq)]
pub struct Known {
    /// The pose of that message; the start cell before any.
    pub pose: UavPose,
    /// The step of that message; None before any.
    pub step: Option<usize>,
    /// [`Message::plan`] of that message.
    pub plan: Vec<u8>,
    /// [`Message::searching`] of that message; true before any.
    pub searching: bool,
}

/// The messages of one step and who hears whom.
#[derive(Clone, Debug, PartialEq)]
struct Sent {
    step: usize,
    /// By sender; None for a UAV out of the mission (it sends nothing).
    msgs: Vec<Option<Message>>,
    /// `reach[from * n + to]` (world/comms.rs, `Links::reach`).
    reach: Vec<bool>,
}

impl Sent {
    /// The senders UAV `to` hears in this step, itself included, in UAV order.
    fn heard_by(&self, to: usize) -> impl Iterator<Item = (usize, &Message)> + '_ {
        let n = self.msgs.len();
        self.msgs
            .iter()
            .enumerate()
            .filter(move |(from, _)| *from == to || self.reach[from * n + to])
            .filter_map(|(from, m)| m.as_ref().map(|m| (from, m)))
    }
}

/// One UAV's belief.
#[derive(Clone, Debug, PartialEq)]
struct Belief {
    settled: SearchMaps,
    /// The current maps; None while they are the settled ones (delay 0).
    current: Option<SearchMaps>,
    /// What it knows of every UAV as of the settled step.
    known: Vec<Known>,
}

/// What a belief's step reads of the world: the grid, Eq 10's tables and
/// parameters, the map parameters of Eq 11-18 and who flies when.
pub struct Fusion<'a> {
    pub grid: &'a Grid,
    pub field: &'a ForceField,
    pub params: &'a MapParams,
    pub model: LikelihoodModel,
    pub l_tmax: f64,
    /// The scenario's UAVs: Eq 10 sees UAV j at step t if `uavs[j].active_in(t)`.
    pub uavs: &'a [UavSpec],
}

/// The beliefs of every UAV and the messages still on their way.
#[derive(Clone, Debug)]
pub struct Beliefs {
    delay: usize,
    uavs: Vec<Belief>,
    /// Messages of the last `delay` steps (not yet delivered), oldest first.
    sent: VecDeque<Sent>,
    /// The reach of the last step (lock clears at delay 0 travel over it).
    last_reach: Vec<bool>,
    /// The last step taken; None before the first.
    last_step: Option<usize>,
    scratch: Vec<f64>,
    rows: RowScratch,
}

impl Beliefs {
    /// Every UAV starting from `maps` (the prior), knowing every start pose.
    pub fn new(maps: &SearchMaps, start: &[UavPose], delay: usize) -> Self {
        let known: Vec<Known> = start.iter().map(|&pose| Known { pose, step: None, plan: Vec::new(), searching: true }).collect();
        let one = Belief { settled: maps.clone(), current: None, known };
        Beliefs {
            delay,
            uavs: vec![one; start.len()],
            sent: VecDeque::new(),
            last_reach: Vec::new(),
            last_step: None,
            scratch: vec![0.0; maps.prob.len()],
            rows: RowScratch::default(),
        }
    }

    pub fn n_uavs(&self) -> usize {
        self.uavs.len()
    }

    pub fn delay(&self) -> usize {
        self.delay
    }

    /// UAV `uav`'s current maps (the ones it locks and plans with).
    pub fn maps(&self, uav: usize) -> &SearchMaps {
        let b = &self.uavs[uav];
        b.current.as_ref().unwrap_or(&b.settled)
    }

    /// UAV `uav`'s settled maps and the step they stand at (None: the prior).
    pub fn settled(&self, uav: usize) -> (&SearchMaps, Option<usize>) {
        let step = self.last_step.and_then(|k| k.checked_sub(self.delay));
        (&self.uavs[uav].settled, step)
    }

    /// What UAV `uav` knows of every UAV (itself included) as of its settled step.
    pub fn known(&self, uav: usize) -> &[Known] {
        &self.uavs[uav].known
    }

    /// UAV `uav`'s own messages not yet settled, oldest first (its steps
    /// after the settled one).
    pub fn own_pending(&self, uav: usize) -> impl Iterator<Item = (usize, &Message)> + '_ {
        self.sent.iter().filter_map(move |s| s.msgs[uav].as_ref().map(|m| (s.step, m)))
    }

    /// Step `step`: its messages (`msgs[uav]`, None for a UAV out of the
    /// mission) and who hears whom (`reach[from * n + to]`). Settles the
    /// messages due (those of step `step - delay`), then replays each
    /// current belief through the steps still pending.
    pub fn step(&mut self, f: &Fusion<'_>, step: usize, msgs: Vec<Option<Message>>, reach: Vec<bool>) {
        let n = self.uavs.len();
        assert!(msgs.len() == n && reach.len() == n * n, "one message slot per UAV and an n x n reach");
        self.last_reach = reach.clone();
        self.last_step = Some(step);
        self.sent.push_back(Sent { step, msgs, reach });
        while self.sent.front().is_some_and(|s| s.step + self.delay <= step) {
            let due = self.sent.pop_front().expect("a message due");
            for i in 0..n {
                settle(f, &mut self.uavs[i], i, &due, &mut self.scratch, &mut self.rows);
            }
        }
        for i in 0..n {
            self.uavs[i].current = self.replay(f, i);
        }
    }

    /// The settled belief of UAV `uav` carried through its pending steps
    /// with its own messages; None when nothing is pending.
    fn replay(&mut self, f: &Fusion<'_>, uav: usize) -> Option<SearchMaps> {
        if self.sent.is_empty() {
            return None;
        }
        let b = &self.uavs[uav];
        let mut maps = b.settled.clone();
        let mut poses: Vec<UavPose> = b.known.iter().map(|k| k.pose).collect();
        for s in &self.sent {
            let own = s.msgs[uav].as_ref();
            if let Some(m) = own {
                poses[uav] = m.pose;
            }
            predict(f, &mut maps, &poses, s.step, &mut self.scratch, &mut self.rows);
            let obs: &[Observation] = own.map_or(&[], |m| &m.obs);
            maps.update(obs, f.params, f.model);
            for &c in own.map_or(&[][..], |m| &m.clears) {
                maps.clear_cell(c);
            }
        }
        Some(maps)
    }

    /// UAV `uav` locks on `cell` in the last step (Table 2, lines 9-11): it
    /// clears the cell in its current maps and sends the clear with the
    /// step's message; with no delay the UAVs that hear it clear it at once.
    pub fn lock(&mut self, uav: usize, cell: usize) {
        let n = self.uavs.len();
        match self.uavs[uav].current.as_mut() {
            Some(m) => m.clear_cell(cell),
            None => self.uavs[uav].settled.clear_cell(cell),
        }
        if self.delay > 0 {
            // The step's message is still on its way: it carries the clear.
            if let Some(m) = self.sent.back_mut().and_then(|s| s.msgs[uav].as_mut()) {
                m.clears.push(cell);
            }
            return;
        }
        for to in (0..n).filter(|&to| to != uav && self.last_reach.get(uav * n + to).copied().unwrap_or(false)) {
            let b = &mut self.uavs[to];
            b.current.as_mut().unwrap_or(&mut b.settled).clear_cell(cell);
        }
    }

    /// The whole state, for [`crate::world::World::to_state`].
    pub fn parts(&self) -> BeliefParts {
        BeliefParts {
            delay: self.delay,
            maps: self.uavs.iter().map(|b| (b.settled.clone(), b.current.clone(), b.known.clone())).collect(),
            sent: self.sent.iter().map(|s| (s.step, s.msgs.clone(), s.reach.clone())).collect(),
            last_reach: self.last_reach.clone(),
            last_step: self.last_step,
        }
    }

    /// Beliefs from [`Self::parts`].
    pub fn from_parts(p: BeliefParts) -> Self {
        let n_fine = p.maps.first().map_or(0, |m| m.0.prob.len());
        Beliefs {
            delay: p.delay,
            uavs: p.maps.into_iter().map(|(settled, current, known)| Belief { settled, current, known }).collect(),
            sent: p.sent.into_iter().map(|(step, msgs, reach)| Sent { step, msgs, reach }).collect(),
            last_reach: p.last_reach,
            last_step: p.last_step,
            scratch: vec![0.0; n_fine],
            rows: RowScratch::default(),
        }
    }
}

/// [`Beliefs`] taken apart (for serialising a world's state).
#[derive(Clone, Debug, PartialEq)]
pub struct BeliefParts {
    pub delay: usize,
    /// Per UAV: settled maps, current maps, what it knows.
    pub maps: Vec<(SearchMaps, Option<SearchMaps>, Vec<Known>)>,
    /// Per pending step: step, messages, reach.
    pub sent: Vec<(usize, Vec<Option<Message>>, Vec<bool>)>,
    pub last_reach: Vec<bool>,
    pub last_step: Option<usize>,
}

/// Eq 10 on `maps` from `poses` (every UAV, as known), seen by the targets
/// if the UAV flies in step `step`; capped at 1 as the shared maps are.
fn predict(f: &Fusion<'_>, maps: &mut SearchMaps, poses: &[UavPose], step: usize, scratch: &mut Vec<f64>, rows: &mut RowScratch) {
    if !f.params.predict {
        return;
    }
    let seen: Vec<UavPose> = poses.iter().zip(f.uavs).filter(|(_, u)| u.active_in(step)).map(|(p, _)| *p).collect();
    FieldPrediction { grid: f.grid, field: f.field, uavs: &seen, l_tmax: f.l_tmax, cutoff: f.params.force_cutoff }.run(&maps.prob, scratch, rows);
    std::mem::swap(&mut maps.prob, scratch);
    cap_at_one(&mut maps.prob);
}

/// The settled belief of UAV `uav` takes step `s.step` with what it hears of it.
fn settle(f: &Fusion<'_>, b: &mut Belief, uav: usize, s: &Sent, scratch: &mut Vec<f64>, rows: &mut RowScratch) {
    for (from, m) in s.heard_by(uav) {
        b.known[from] = Known { pose: m.pose, step: Some(s.step), plan: m.plan.clone(), searching: m.searching };
    }
    let poses: Vec<UavPose> = b.known.iter().map(|k| k.pose).collect();
    predict(f, &mut b.settled, &poses, s.step, scratch, rows);
    let obs: Vec<Observation> = s.heard_by(uav).flat_map(|(_, m)| m.obs.iter().copied()).collect();
    b.settled.update(&obs, f.params, f.model);
    for (_, m) in s.heard_by(uav) {
        for &c in &m.clears {
            b.settled.clear_cell(c);
        }
    }
}
