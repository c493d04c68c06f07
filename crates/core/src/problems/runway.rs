//! Runway scheduling as a search problem for the Tabu/Scatter Search (SPEC §4.5, §4.6).
//!
//! A solution gives every flight a runway and a place in one priority order; a runway's
//! sequence is the priority order restricted to its flights (so "runway + position per
//! flight", SPEC's representation). Candidates are timetabled by the same builder as every
//! other scheduler, so their times always respect separation and occupancy, and are then
//! scored:
//! - **simulated** (SbO): f1 makespan and f2 unfairness, each the mean over replications of
//!   the discrete-event simulation; the k-th sample of every candidate uses the same random
//!   streams (common random numbers), an antithetic pair per sample when configured;
//! - **deterministic** (the baseline): one objective on the timetable itself, total
//!   |t − δ| or the OR-Library earliness/tardiness cost.
//!
//! Where the instance has anchors (the previous advice, [`crate::stability`]), f1 also pays
//! for each big change of it, in seconds of planned delay spread over the window's flights
//! the way the mean delay weighs them: the search trades stability against delay in one
//! currency. The reported mean delays and makespans are the plans' own, without it.
//!
//! A candidate whose timetable misses a due time or breaks the position-shift limit is
//! *rejected*: it gets its deterministic objectives plus a penalty per offending flight
//! without being simulated. A replication that breaks the holding limits or a due time adds
//! the penalty to that replication. Penalties steer the search away; the optimizer never
//! returns a rejected candidate.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::rng::SeededRng;
use rand::Rng;
use rayon::prelude::*;

use crate::model::{Instance, Schedule};
use crate::objectives::{Objectives, evaluate, position_shifts};
use crate::search::{FrequencyMemory, Problem, Sample};
use crate::sim::engine::{Scratch, Simulator};
use crate::sim::metrics::RepMetrics;
use crate::sim::model::{SimLaws, SimModel};
use crate::sim::random::{Stream, mix64};
use crate::timetable::{Timetable, TimingPolicy, timetable_sequences};

/// A candidate: each flight's runway, and one priority order of all flights.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunwaySolution {
    pub runway: Vec<u8>,
    pub order: Vec<u16>,
}

impl RunwaySolution {
    /// The solution whose sequences are those of `schedule` (priority = realised order).
    pub fn from_schedule(schedule: &Schedule, flights: usize) -> RunwaySolution {
        let mut runway = vec![0u8; flights];
        for slot in &schedule.slots {
            runway[slot.flight] = slot.runway as u8;
        }
        RunwaySolution {
            runway,
            order: schedule
                .realised_order()
                .into_iter()
                .map(|f| f as u16)
                .collect(),
        }
    }

    /// Flight indices per runway in sequence order.
    pub fn sequences(&self, runways: usize) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); runways];
        for &f in &self.order {
            out[self.runway[f as usize] as usize].push(f as usize);
        }
        out
    }

    /// Each flight's position in its runway's sequence.
    fn positions(&self) -> Vec<usize> {
        let mut next = [0usize; 256];
        let mut pos = vec![0; self.runway.len()];
        for &f in &self.order {
            let r = self.runway[f as usize] as usize;
            pos[f as usize] = next[r];
            next[r] += 1;
        }
        pos
    }
}

/// What a candidate is scored on.
#[derive(Debug, Clone)]
pub enum Scoring {
    /// SbO: [makespan, unfairness] means over simulated replications.
    Simulated {
        laws: Arc<SimLaws>,
        seed: u64,
        antithetic: bool,
    },
    /// Baseline: [total |t − δ|] on the deterministic timetable.
    Deviation,
    /// Throughput: [makespan] on the deterministic timetable, ties broken towards earlier
    /// operations overall (the term stays under a millisecond, so it never outweighs a real
    /// makespan difference; it gives the search a slope on makespan's plateaus).
    Makespan,
    /// Baseline: [OR-Library earliness/tardiness cost] on the deterministic timetable.
    EtCost,
}

/// SbO's first objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Throughput {
    /// Start of the window's last operation (SPEC §1's f1).
    Makespan,
    /// Mean delay (start − target) over the window's flights.
    MeanDelay,
}

/// Problem settings (config `[optimizer]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunwaySettings {
    /// What SbO's f1 measures.
    pub throughput: Throughput,
    /// How far (in positions of its runway's sequence) a move takes a flight.
    pub move_span: usize,
    /// Constrained position shifting: |realised − FCFS position| ≤ this, when set.
    pub max_position_shift: Option<usize>,
    /// A second of landing delay against a second of take-off delay in the mean-delay
    /// throughput (airborne holding burns more than a wait at the holding point).
    pub arrival_delay_weight: f64,
    /// Added to the makespan (and its square to the unfairness or cost) per offending flight
    /// or infeasible replication.
    pub penalty_s: f64,
}

pub struct RunwayProblem<'a> {
    instance: &'a Instance,
    scoring: Scoring,
    policy: TimingPolicy,
    settings: RunwaySettings,
    /// Diversification starts from these (greedy first).
    seeds: Vec<RunwaySolution>,
    /// Per flight: the runways that take its operation.
    runways_for: Vec<Vec<u8>>,
    replications: AtomicU64,
    /// Arrivals and departures in the instance (weights of the mean delay).
    operations: (f64, f64),
    /// Per runway, its independent group: runways are grouped when one constrains the
    /// other or a flight may use either, so no flight and no separation links two groups.
    groups: Vec<usize>,
    /// Preparations timed so far and their total nanoseconds (whether batches are worth
    /// handing to other threads; the results never depend on it).
    prepare_timing: (AtomicU64, AtomicU64),
    /// Per flight: the latest start the delay cap allows (its FCFS start plus the cap);
    /// empty when there is no cap.
    latest_over_fcfs: Vec<f64>,
    /// Per flight: its previous advice, where it has one (see the module).
    anchors: Vec<Option<crate::stability::Resolved>>,
    /// A move beyond this is a big change of an anchor.
    max_move_s: f64,
}

/// Preparations timed before deciding, and the mean a preparation must take for a batch to
/// go to the thread pool: waking a worker costs tens of microseconds on this machine, so
/// airland8 on one runway (≈ 120 µs, mostly the linear program) gains and on two runways
/// (≈ 40 µs, the chain) loses.
const PREPARE_SAMPLE: u64 = 64;
const PARALLEL_PREPARE_NS: u64 = 80_000;

/// Why a candidate was rejected before simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rejection {
    pub late: usize,
    pub over_shift: usize,
    /// Flights later than their FCFS start plus `max_delay_over_fcfs_s`.
    pub over_fcfs: usize,
}

impl Rejection {
    pub fn count(&self) -> usize {
        self.late + self.over_shift + self.over_fcfs
    }
}

/// A timetabled candidate, ready to sample.
pub struct Prepared {
    pub timetable: Timetable,
    pub objectives: Objectives,
    pub rejection: Rejection,
    /// The simulation model (simulated scoring, candidates not rejected).
    pub model: Option<SimModel>,
    /// What its big changes of the previous advice cost, in f1's units.
    pub change_cost: f64,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

impl<'a> RunwayProblem<'a> {
    /// `seeds` are schedules of `instance` that diversification starts from (the greedy one
    /// first); at least one.
    pub fn new(
        instance: &'a Instance,
        scoring: Scoring,
        policy: TimingPolicy,
        settings: RunwaySettings,
        seeds: &[&Schedule],
    ) -> RunwayProblem<'a> {
        assert!(
            !seeds.is_empty(),
            "the runway problem needs a seed schedule"
        );
        // Instance::new holds these limits (MAX_RUNWAYS, MAX_FLIGHTS).
        debug_assert!(
            instance.runways().len() <= 256 && instance.flights().len() <= u16::MAX as usize
        );
        let n = instance.flights().len();
        let runways_for: Vec<Vec<u8>> = (0..n)
            .map(|f| instance.runways_for(f).map(|r| r as u8).collect())
            .collect();
        let groups = instance.runway_groups();
        let (anchors, max_move_s) = match instance.anchors() {
            Some(a) => (crate::stability::resolve(a, instance), a.costs().max_move_s),
            None => (Vec::new(), f64::INFINITY),
        };
        RunwayProblem {
            latest_over_fcfs: Vec::new(),
            anchors,
            max_move_s,
            instance,
            scoring,
            policy,
            settings,
            seeds: seeds
                .iter()
                .map(|s| RunwaySolution::from_schedule(s, n))
                .collect(),
            runways_for,
            replications: AtomicU64::new(0),
            prepare_timing: (AtomicU64::new(0), AtomicU64::new(0)),
            operations: (
                instance
                    .flights()
                    .iter()
                    .filter(|f| f.operation == crate::model::Operation::Arrival)
                    .count() as f64,
                instance
                    .flights()
                    .iter()
                    .filter(|f| f.operation == crate::model::Operation::Departure)
                    .count() as f64,
            ),
            groups,
        }
    }

    /// The seed solutions (greedy first).
    pub fn seed_solutions(&self) -> &[RunwaySolution] {
        &self.seeds
    }

    /// The independent group of `runway`.
    pub fn group_of(&self, runway: usize) -> usize {
        self.groups[runway]
    }

    /// How many independent runway groups the instance has.
    pub fn group_count(&self) -> usize {
        self.groups.iter().max().map_or(0, |g| g + 1)
    }

    /// `base` with the runways and sequences of group `group` taken from `donor`: the other
    /// groups' flights keep their places. None when that changes nothing. Groups share no
    /// flight and no separation, so this is a legal solution and its other groups'
    /// timetables are unchanged.
    pub fn transplant(
        &self,
        base: &RunwaySolution,
        donor: &RunwaySolution,
        group: usize,
    ) -> Option<RunwaySolution> {
        let in_group =
            |s: &RunwaySolution, f: u16| self.groups[s.runway[f as usize] as usize] == group;
        let mut child = base.clone();
        let mut from_donor = donor.order.iter().copied().filter(|&f| in_group(donor, f));
        for slot in child.order.iter_mut() {
            if in_group(base, *slot) {
                *slot = from_donor.next().expect("both hold the group's flights");
            }
        }
        for &f in &child.order {
            if in_group(donor, f) {
                child.runway[f as usize] = donor.runway[f as usize];
            }
        }
        (self.hash(&child) != self.hash(base)).then_some(child)
    }

    /// Simulation replications run so far.
    pub fn replications_run(&self) -> u64 {
        self.replications.load(Ordering::Relaxed)
    }

    pub fn instance(&self) -> &Instance {
        self.instance
    }

    pub fn seed_solution(&self) -> &RunwaySolution {
        &self.seeds[0]
    }

    fn simulated(&self) -> bool {
        matches!(self.scoring, Scoring::Simulated { .. })
    }

    /// The objectives of a timetable that was not simulated, penalised per offending flight,
    /// f1 with the cost of its changes of the previous advice.
    fn fixed_objectives(&self, p: &Prepared) -> Vec<f64> {
        let (objectives, rejection, change) = (&p.objectives, p.rejection, p.change_cost);
        let p = self.settings.penalty_s * rejection.count() as f64;
        let p2 = self.settings.penalty_s * p;
        match self.scoring {
            Scoring::Simulated { .. } => {
                vec![
                    objectives.makespan_s + p + change,
                    objectives.unfairness + p2,
                ]
            }
            Scoring::Deviation => vec![objectives.total_deviation_s + p + change],
            Scoring::Makespan => {
                vec![objectives.makespan_s + p + change + Self::earliness_tie(objectives)]
            }
            Scoring::EtCost => {
                vec![objectives.et_cost.unwrap_or(objectives.total_deviation_s) + p2]
            }
        }
    }

    /// Makespan's tie-breaker: increasing in the mean delay (the mean start less a constant
    /// of the instance), squeezed into (0, 0.001) s.
    fn earliness_tie(objectives: &Objectives) -> f64 {
        1e-3 * (0.5 + (objectives.mean_delay_s / 600.0).atan() / std::f64::consts::PI)
    }

    /// What `schedule`'s big changes of the previous advice cost, in f1's units: seconds of
    /// planned delay, spread over the flights as the mean delay weighs them (the deviation
    /// objective is a total: there, whole seconds).
    pub fn change_cost(&self, schedule: &Schedule) -> f64 {
        if self.anchors.is_empty() {
            return 0.0;
        }
        let total = crate::stability::change_cost(&self.anchors, schedule, self.max_move_s);
        match self.scoring {
            Scoring::Deviation | Scoring::EtCost => total,
            _ => {
                let (a, d) = self.operations;
                total / (a * self.settings.arrival_delay_weight + d).max(1.0)
            }
        }
    }

    /// One replication's [makespan, unfairness], penalised when infeasible.
    fn replicate(&self, model: &SimModel, rep: u64, scratch: &mut Scratch) -> [f64; 2] {
        let Scoring::Simulated {
            seed, antithetic, ..
        } = self.scoring
        else {
            unreachable!("only simulated scoring replicates")
        };
        self.replications.fetch_add(1, Ordering::Relaxed);
        let sim = Simulator::new(self.instance, model);
        let m = sim.run(&Stream::new(seed, rep, antithetic), scratch);
        let p = if m.infeasible {
            self.settings.penalty_s
        } else {
            0.0
        };
        [
            self.throughput(&m) + p,
            m.unfairness + p * self.settings.penalty_s,
        ]
    }

    /// SbO's f1 of one replication, as `settings.throughput` says.
    pub fn throughput(&self, m: &RepMetrics) -> f64 {
        match self.settings.throughput {
            Throughput::Makespan => m.makespan_s,
            Throughput::MeanDelay => {
                let (a, d) = self.operations;
                let w = self.settings.arrival_delay_weight;
                (m.avg_landing_delay_s * a * w + m.avg_takeoff_delay_s * d) / (a * w + d).max(1.0)
            }
        }
    }

    /// Mean delay over the window's flights of one replication, from its per-operation means.
    pub fn mean_delay(&self, m: &RepMetrics) -> f64 {
        let (a, d) = self.operations;
        (m.avg_landing_delay_s * a + m.avg_takeoff_delay_s * d) / (a + d).max(1.0)
    }

    /// Sample k: replication k, or the mean of the antithetic pair 2k, 2k + 1.
    fn simulate_sample(&self, model: &SimModel, index: u32, scratch: &mut Scratch) -> Vec<f64> {
        let Scoring::Simulated { antithetic, .. } = self.scoring else {
            unreachable!("only simulated scoring replicates")
        };
        if antithetic {
            let a = self.replicate(model, 2 * index as u64, scratch);
            let b = self.replicate(model, 2 * index as u64 + 1, scratch);
            vec![(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
        } else {
            self.replicate(model, index as u64, scratch).to_vec()
        }
    }

    /// Rejects every candidate that starts a flight later than in `fcfs` (the instance's
    /// first-come-first-served schedule) plus `cap_s` of its operation: a re-sequence may
    /// not buy the window's mean delay with one flight's long wait. FCFS itself passes, and
    /// so does a flight kept at its previous advice (up to a time shift): staying where it was
    /// advised is not a wait this plan imposes, and the cap must not force a change. That
    /// leeway never reaches past FCFS plus the cap plus one time shift: otherwise a flight
    /// could drift a time shift later at every re-plan, each move within the leeway of the
    /// last advice.
    pub fn with_delay_cap_over_fcfs(
        mut self,
        fcfs: &Schedule,
        cap_s: impl Fn(crate::model::Operation) -> f64,
    ) -> Self {
        self.latest_over_fcfs = vec![f64::INFINITY; self.instance.flights().len()];
        for s in &fcfs.slots {
            let operation = self.instance.flights()[s.flight].operation;
            self.latest_over_fcfs[s.flight] = s.time_s + cap_s(operation);
        }
        for (latest, anchor) in self.latest_over_fcfs.iter_mut().zip(&self.anchors) {
            if let Some(a) = anchor {
                let kept = (a.time_s + self.max_move_s).min(*latest + self.max_move_s);
                *latest = latest.max(kept);
            }
        }
        self
    }

    /// Why `timetable` is rejected before simulation, if it is.
    fn rejection(&self, timetable: &Timetable) -> Rejection {
        let over_shift = self.settings.max_position_shift.map_or(0, |mps| {
            position_shifts(self.instance, &timetable.schedule)
                .iter()
                .filter(|d| d.unsigned_abs() as usize > mps)
                .count()
        });
        let over_fcfs = if self.latest_over_fcfs.is_empty() {
            0
        } else {
            timetable
                .schedule
                .slots
                .iter()
                .filter(|s| s.time_s > self.latest_over_fcfs[s.flight] + 1e-6)
                .count()
        };
        Rejection {
            late: timetable.late.len(),
            over_shift,
            over_fcfs,
        }
    }

    /// What a re-plan's timetable costs as planned, in f1's units: its rejections first, then
    /// its changes of the previous advice plus its planned mean delay (landings weighted).
    fn planned_cost(&self, timetable: &Timetable) -> (usize, f64) {
        let w = self.settings.arrival_delay_weight;
        let delays = crate::objectives::delays(self.instance, &timetable.schedule);
        let weighted: f64 = delays
            .iter()
            .zip(self.instance.flights())
            .map(|(d, f)| match f.operation {
                crate::model::Operation::Arrival => w * d,
                crate::model::Operation::Departure => *d,
            })
            .sum();
        let (a, d) = self.operations;
        let mean = weighted / (a * w + d).max(1.0);
        (
            self.rejection(timetable).count(),
            mean + self.change_cost(&timetable.schedule),
        )
    }

    /// A warm start completed for a re-plan: the advised flights (those with an anchor) keep
    /// their runways and order, and each flight new to the plan, in FCFS order, goes to the
    /// runway and place where the whole plan costs least as planned (fewest rejections, then
    /// changes plus planned delay). The warm start as built merges new flights by time, which
    /// can leave one behind advised flights past its delay cap, and one such flight rejects
    /// the whole held plan: the search then starts from plans that change the advice.
    /// Without anchors, `warm` comes back as it is.
    pub fn with_new_flights_placed(&self, warm: &Timetable) -> Timetable {
        let n = self.instance.flights().len();
        let new: Vec<usize> = if self.anchors.is_empty() {
            Vec::new()
        } else {
            self.instance
                .fcfs_order()
                .into_iter()
                .filter(|&f| self.anchors[f].is_none())
                .collect()
        };
        if new.is_empty() {
            return warm.clone();
        }
        let runways = self.instance.runways().len();
        let mut sequences = RunwaySolution::from_schedule(&warm.schedule, n).sequences(runways);
        let mut best = (warm.clone(), self.planned_cost(warm));
        for f in new {
            let Some(at) = sequences.iter().position(|s| s.contains(&f)) else {
                continue;
            };
            let mut without = sequences.clone();
            without[at].retain(|&x| x != f);
            for &r in &self.runways_for[f] {
                let r = r as usize;
                for place in 0..=without[r].len() {
                    let mut trial = without.clone();
                    trial[r].insert(place, f);
                    let Ok(timetable) =
                        crate::timetable::timetable_sequences(self.instance, &trial, self.policy)
                    else {
                        continue;
                    };
                    let cost = self.planned_cost(&timetable);
                    if cost.0 < best.1.0 || cost.0 == best.1.0 && cost.1 < best.1.1 - 1e-9 {
                        best = (timetable, cost);
                        sequences = trial;
                    }
                }
            }
        }
        best.0
    }

    /// Scores a timetable of the instance (from a candidate, or a seed schedule as the
    /// constructive method timed it): its objectives, why it is rejected if it is, and its
    /// simulation model if it is not.
    pub fn assess(&self, timetable: Timetable) -> Prepared {
        // The OR-Library cost: the cheapest times for these sequences, not the greedy ones.
        let timetable = match self.scoring {
            Scoring::EtCost => {
                crate::retime::retime_et_cost(self.instance, &timetable).unwrap_or(timetable)
            }
            _ => timetable,
        };
        let objectives = evaluate(self.instance, &timetable.schedule);
        let rejection = self.rejection(&timetable);
        let model = match &self.scoring {
            Scoring::Simulated { laws, .. } if rejection.count() == 0 => Some(
                SimModel::with_laws(self.instance, &timetable.schedule, laws.clone())
                    .expect("a complete timetable of the instance"),
            ),
            _ => None,
        };
        let change_cost = self.change_cost(&timetable.schedule);
        Prepared {
            timetable,
            objectives,
            rejection,
            model,
            change_cost,
        }
    }

    /// The deterministic objective values of a prepared candidate (with penalties).
    pub fn deterministic_score(&self, p: &Prepared) -> Vec<f64> {
        self.fixed_objectives(p)
    }

    /// Replications one sample stands for.
    pub fn replications_per_sample(&self) -> u64 {
        match self.scoring {
            Scoring::Simulated {
                antithetic: true, ..
            } => 2,
            Scoring::Simulated { .. } => 1,
            _ => 0,
        }
    }

    /// Moves `flight` within its runway's sequence to the position of `target` (another
    /// flight of that runway), shifting the flights in between.
    fn insert_at(s: &mut RunwaySolution, flight: u16, target: u16) {
        let from = s.order.iter().position(|&f| f == flight).expect("in order");
        let to = s.order.iter().position(|&f| f == target).expect("in order");
        let f = s.order.remove(from);
        // Moving later, `to` now indexes the slot just after target; moving earlier, target's.
        s.order.insert(to, f);
    }

    /// A random move: (attribute for the tabu list, new solution), or None if the drawn flight
    /// has nowhere to go.
    fn random_move(
        &self,
        s: &RunwaySolution,
        sequences: &[Vec<usize>],
        positions: &[usize],
        rng: &mut SeededRng,
    ) -> Option<(u64, RunwaySolution)> {
        let n = s.runway.len();
        if n == 0 {
            return None;
        }
        let f = rng.random_range(0..n);
        let r = s.runway[f] as usize;
        let seq = &sequences[r];
        let pos = positions[f];
        let kind = rng.random_range(0..3u8);
        let alternatives = &self.runways_for[f];
        let mut next = s.clone();
        match kind {
            // Change runway: keep the priority, join the other runway's sequence there.
            2 if alternatives.len() > 1 => {
                let others: Vec<u8> = alternatives
                    .iter()
                    .copied()
                    .filter(|&x| x as usize != r)
                    .collect();
                next.runway[f] = others[rng.random_range(0..others.len())];
            }
            _ => {
                let span = self.settings.move_span.max(1);
                let lo = pos.saturating_sub(span);
                let hi = (pos + span).min(seq.len() - 1);
                if hi == lo {
                    return None;
                }
                let mut other = rng.random_range(lo..hi);
                if other >= pos {
                    other += 1;
                }
                let g = seq[other];
                if kind == 0 {
                    // Swap the two flights' priorities.
                    let a = next.order.iter().position(|&x| x as usize == f)?;
                    let b = next.order.iter().position(|&x| x as usize == g)?;
                    next.order.swap(a, b);
                } else {
                    Self::insert_at(&mut next, f as u16, g as u16);
                }
            }
        }
        Some((mix64((f as u64) << 8 | kind as u64), next))
    }

    /// The frequency-memory attribute of a flight on a runway at a position.
    fn attribute(flight: usize, runway: u8, position: usize) -> u64 {
        mix64(((flight as u64) << 32) | ((runway as u64) << 24) | position as u64)
    }
}

impl Problem for RunwayProblem<'_> {
    type Solution = RunwaySolution;
    type Prepared = Prepared;

    fn objectives(&self) -> usize {
        if self.simulated() { 2 } else { 1 }
    }

    /// Only for the exact E/T retiming, and only once preparations prove slow enough to be
    /// worth a thread hand-off; elsewhere timetabling is cheap next to the simulation.
    fn prepare_in_parallel(&self) -> bool {
        let (count, total) = &self.prepare_timing;
        let n = count.load(Ordering::Relaxed);
        matches!(self.scoring, Scoring::EtCost)
            && n >= PREPARE_SAMPLE
            && total.load(Ordering::Relaxed) / n >= PARALLEL_PREPARE_NS
    }

    /// The seeds first, then each seed perturbed by a few moves, every move the least
    /// frequent (by the memory) of three drawn.
    fn generate(
        &self,
        index: usize,
        rng: &mut SeededRng,
        memory: &FrequencyMemory,
    ) -> RunwaySolution {
        if index < self.seeds.len() {
            return self.seeds[index].clone();
        }
        let mut s = self.seeds[index % self.seeds.len()].clone();
        let n = s.runway.len();
        let moves = 1 + rng.random_range(0..(n / 6).max(3));
        let runways = self.instance.runways().len();
        for _ in 0..moves {
            let sequences = s.sequences(runways);
            let positions = s.positions();
            let mut best: Option<(u32, RunwaySolution)> = None;
            for _ in 0..3 {
                let Some((_, cand)) = self.random_move(&s, &sequences, &positions, rng) else {
                    continue;
                };
                let cand_pos = cand.positions();
                // The frequency of the attributes this move created.
                let score: u32 = (0..n)
                    .filter(|&f| cand_pos[f] != positions[f] || cand.runway[f] != s.runway[f])
                    .map(|f| memory.count(Self::attribute(f, cand.runway[f], cand_pos[f])))
                    .sum();
                if best.as_ref().is_none_or(|(b, _)| score < *b) {
                    best = Some((score, cand));
                }
            }
            if let Some((_, cand)) = best {
                s = cand;
            }
        }
        s
    }

    fn attributes(&self, s: &RunwaySolution) -> Vec<u64> {
        let pos = s.positions();
        (0..s.runway.len())
            .map(|f| Self::attribute(f, s.runway[f], pos[f]))
            .collect()
    }

    /// Σ over flights of the difference in sequence position, plus one per runway change.
    fn distance(&self, a: &RunwaySolution, b: &RunwaySolution) -> f64 {
        let (pa, pb) = (a.positions(), b.positions());
        (0..a.runway.len())
            .map(|f| pa[f].abs_diff(pb[f]) as f64 + (a.runway[f] != b.runway[f]) as u8 as f64)
            .sum()
    }

    /// Position-based combination, both ways: the child keeps one parent's flights at a random
    /// half of the priority positions (with their runways) and fills the others in the other
    /// parent's order and runways.
    fn combine(
        &self,
        a: &RunwaySolution,
        b: &RunwaySolution,
        rng: &mut SeededRng,
    ) -> Vec<RunwaySolution> {
        let n = a.order.len();
        let keep: Vec<bool> = (0..n).map(|_| rng.random_bool(0.5)).collect();
        [(a, b), (b, a)]
            .into_iter()
            .map(|(p, q)| {
                let mut kept = vec![false; n];
                let mut order = vec![u16::MAX; n];
                let mut runway = q.runway.clone();
                for i in 0..n {
                    if keep[i] {
                        let f = p.order[i];
                        order[i] = f;
                        kept[f as usize] = true;
                        runway[f as usize] = p.runway[f as usize];
                    }
                }
                let mut fill = q.order.iter().filter(|&&f| !kept[f as usize]);
                for slot in order.iter_mut().filter(|x| **x == u16::MAX) {
                    *slot = *fill.next().expect("as many left as free positions");
                }
                RunwaySolution { runway, order }
            })
            .collect()
    }

    fn neighbours(
        &self,
        s: &RunwaySolution,
        count: usize,
        rng: &mut SeededRng,
    ) -> Vec<(u64, RunwaySolution)> {
        let sequences = s.sequences(self.instance.runways().len());
        let positions = s.positions();
        let mut out = Vec::with_capacity(count);
        let mut attempts = 0;
        while out.len() < count && attempts < count * 4 {
            attempts += 1;
            if let Some(m) = self.random_move(s, &sequences, &positions, rng) {
                out.push(m);
            }
        }
        out
    }

    /// The runway sequences identify the schedule (the interleaving of independent
    /// runways' priorities does not change it).
    fn hash(&self, s: &RunwaySolution) -> u64 {
        let mut h = 0x9E37_79B9_7F4A_7C15u64;
        for (r, seq) in s
            .sequences(self.instance.runways().len())
            .iter()
            .enumerate()
        {
            h = mix64(h ^ (0xFFFF_0000 | r as u64));
            for &f in seq {
                h = mix64(h ^ f as u64);
            }
        }
        h
    }

    fn prepare(&self, s: &RunwaySolution) -> Prepared {
        let started = std::time::Instant::now();
        let sequences = s.sequences(self.instance.runways().len());
        let timetable = timetable_sequences(self.instance, &sequences, self.policy)
            .expect("solutions keep every flight once on a runway that takes it");
        let prepared = self.assess(timetable);
        let (count, total) = &self.prepare_timing;
        count.fetch_add(1, Ordering::Relaxed);
        total.fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
        prepared
    }

    fn exact(&self, p: &Prepared) -> bool {
        p.model.is_none()
    }

    fn sample(&self, p: &Prepared, sample: Sample) -> Vec<f64> {
        match &p.model {
            None => self.fixed_objectives(p),
            Some(model) => {
                let mut v = SCRATCH
                    .with(|s| self.simulate_sample(model, sample.index, &mut s.borrow_mut()));
                v[0] += p.change_cost;
                v
            }
        }
    }

    /// Simulated samples run in parallel; each is a pure function of its index.
    fn samples(&self, p: &Prepared, samples: &[Sample]) -> Vec<Vec<f64>> {
        match &p.model {
            None => samples.iter().map(|_| self.fixed_objectives(p)).collect(),
            Some(model) => samples
                .par_iter()
                .map_init(Scratch::default, |scratch, s| {
                    let mut v = self.simulate_sample(model, s.index, scratch);
                    v[0] += p.change_cost;
                    v
                })
                .collect(),
        }
    }
}
