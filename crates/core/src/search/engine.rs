//! The hybrid Tabu/Scatter Search (SPEC §4.5).
//!
//! 1. **Diversification**: `population` solutions from the problem's generator, steered by the
//!    frequency memory.
//! 2. **Improvement**: a short tabu search from each non-dominated solution (stop after
//!    `tabu_threshold` iterations without a new best; the reverse of recent moves is tabu
//!    unless it would dominate the best), then insertion-style local search on all until no
//!    sampled neighbour dominates.
//! 3. **Reference set** of `refset` = b1 + b2: b1 by Pareto rank then crowding, each admitted
//!    only if at least `threshold_distance` from those already in (the minimum-diversity test);
//!    b2 by diversity (farthest from the set).
//! 4. **Subsets**: every pair of reference solutions not combined before (a memory of
//!    processed pairs), plus one pair drawn by binary tournament over archive ∪ reference set
//!    (rank, then crowding); **combination**; solutions already visited are never evaluated.
//! 5. **Dynamic update**: a child that beats the worst b1 member, or is more diverse than the
//!    least diverse b2 member, replaces it at once and joins the next pairs.
//! 6. **Rebuilding**: when a pass over the pairs admits nobody, b1 stays and b2 is drawn anew
//!    from fresh diversified solutions far from the set.
//! 7. **Elitism**: every evaluated solution is offered to the bounded archive.
//! 8. **Termination**: evaluation budget (every noisy sample counts) or wall-clock budget.
//!
//! An evaluation-budgeted run is a pure function of (problem, parameters, seed).

use crate::rng::SeededRng;
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{HashSet, VecDeque};
use std::time::{Duration, Instant};

use crate::search::archive::{Archive, Member};
use crate::search::pareto::{crowding_distance, dominates, non_dominated_sort};
use crate::search::problem::{FrequencyMemory, Problem, Sample};

/// Engine parameters (config `[search]`; defaults = the published benchmark tuning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchParams {
    pub population: usize,
    pub refset: usize,
    pub refset_diverse: usize,
    pub tabu_threshold: usize,
    pub tabu_tenure: usize,
    pub threshold_distance: f64,
    pub archive: usize,
    /// Neighbours sampled per tabu or local-search step.
    pub neighbours: usize,
    /// Local-search steps at most per solution.
    pub local_search_steps: usize,
    /// Iterations at most per tabu search (absent: until `tabu_threshold` idle iterations
    /// only; a descent that keeps improving, as in 30 dimensions, would take the budget).
    pub tabu_max_iterations: Option<usize>,
    /// Whether combined solutions get the local search too (the population always does).
    pub improve_combined: bool,
    /// SEDR resampling of noisy objectives (None: one sample per evaluation).
    pub sedr: Option<SedrParams>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SedrParams {
    pub t_min: u32,
    pub cap: u32,
    pub threshold: f64,
    /// Elite resampling after SEDR (absent: SEDR alone): a solution whose estimate the archive
    /// would admit gets further samples, one at a time while it still would be admitted, up
    /// to this many in all. A lucky draw is thus found out before it can push true front
    /// members out of the archive, while dominated solutions keep their few samples. SEDR's
    /// own test (error relative to the mean) cannot do this where objectives are near zero.
    #[serde(default)]
    pub elite_cap: Option<u32>,
}

impl Default for SearchParams {
    fn default() -> Self {
        SearchParams {
            population: 100,
            refset: 20,
            refset_diverse: 10,
            tabu_threshold: 7,
            tabu_tenure: 7,
            threshold_distance: 17.0,
            archive: 55,
            neighbours: 4,
            local_search_steps: 10,
            tabu_max_iterations: None,
            improve_combined: true,
            sedr: None,
        }
    }
}

/// When to stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    pub evaluations: u64,
    pub wall: Option<Duration>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Outcome<S> {
    pub archive: Vec<Member<S>>,
    pub evaluations: u64,
    pub solutions_evaluated: u64,
    pub pairs_combined: u64,
    /// The reference-set pairs combined, in order (each at most once).
    pub pair_log: Vec<(u64, u64)>,
    pub rebuilds: u64,
}

struct Search<'p, P: Problem> {
    problem: &'p P,
    params: SearchParams,
    budget: Budget,
    started: Instant,
    rng: SeededRng,
    evaluations: u64,
    solutions: u64,
    visited: HashSet<u64>,
    pairs: HashSet<(u64, u64)>,
    pair_log: Vec<(u64, u64)>,
    memory: FrequencyMemory,
    archive: Archive<P::Solution>,
    generated: usize,
}

/// Runs the search.
pub fn run<P: Problem>(
    problem: &P,
    params: &SearchParams,
    budget: Budget,
    seed: u64,
) -> Outcome<P::Solution> {
    let mut s = Search {
        problem,
        params: params.clone(),
        budget,
        started: Instant::now(),
        rng: crate::rng::seeded(seed),
        evaluations: 0,
        solutions: 0,
        visited: HashSet::new(),
        pairs: HashSet::new(),
        pair_log: Vec::new(),
        memory: FrequencyMemory::default(),
        archive: Archive::new(params.archive),
        generated: 0,
    };
    let mut rebuilds = 0;
    let population = s.diversify(params.population);
    let improved = s.improve(population);
    let mut refset = s.build_refset(improved, Vec::new());
    while !s.exhausted() {
        let entered = s.combine_pass(&mut refset);
        if s.exhausted() {
            break;
        }
        if !entered {
            rebuilds += 1;
            let b1 = refset.len().saturating_sub(params.refset_diverse).max(1);
            let keep: Vec<Member<P::Solution>> = ranked(&refset)
                .into_iter()
                .take(b1)
                .map(|i| refset[i].clone())
                .collect();
            let fresh = s.diversify(params.population / 2);
            if fresh.is_empty() {
                break; // the generator only repeats visited solutions
            }
            refset = s.build_refset(fresh, keep);
        }
    }
    Outcome {
        archive: s.archive.members().to_vec(),
        evaluations: s.evaluations,
        solutions_evaluated: s.solutions,
        pairs_combined: s.pairs.len() as u64,
        pair_log: s.pair_log,
        rebuilds,
    }
}

/// Indices ordered by Pareto rank, then by crowding (larger first), then index.
fn ranked<S>(members: &[Member<S>]) -> Vec<usize> {
    let points: Vec<Vec<f64>> = members.iter().map(|m| m.objectives.clone()).collect();
    let (fronts, _) = non_dominated_sort(&points);
    let mut order = Vec::with_capacity(members.len());
    for front in fronts {
        let crowding = crowding_distance(&points, &front);
        let mut idx: Vec<usize> = (0..front.len()).collect();
        idx.sort_by(|&a, &b| {
            crowding[b]
                .total_cmp(&crowding[a])
                .then(front[a].cmp(&front[b]))
        });
        order.extend(idx.into_iter().map(|k| front[k]));
    }
    order
}

impl<P: Problem> Search<'_, P> {
    fn exhausted(&self) -> bool {
        self.evaluations >= self.budget.evaluations
            || self
                .budget
                .wall
                .is_some_and(|w| self.started.elapsed() >= w)
    }

    /// Evaluates a solution not seen before (SEDR samples when configured) and offers it to
    /// the archive. None when visited already or out of budget.
    fn evaluate(&mut self, solution: P::Solution) -> Option<Member<P::Solution>> {
        self.evaluate_prepared(solution, None)
    }

    /// [`Self::evaluate`] with the preparation already done (by [`Self::prepare_batch`]).
    fn evaluate_prepared(
        &mut self,
        solution: P::Solution,
        prepared: Option<P::Prepared>,
    ) -> Option<Member<P::Solution>> {
        if self.exhausted() {
            return None;
        }
        let hash = self.problem.hash(&solution);
        if !self.visited.insert(hash) {
            return None;
        }
        let k = self.problem.objectives();
        let prepared = prepared.unwrap_or_else(|| self.problem.prepare(&solution));
        let exact = self.problem.exact(&prepared);
        let sedr = self.params.sedr.filter(|_| !exact);
        // The first t_min samples are due whatever they show: draw them as one batch.
        let left = self.budget.evaluations - self.evaluations;
        let first = sedr.map_or(1, |s| s.t_min.max(1).min(s.cap.max(1)) as u64);
        let keys: Vec<Sample> = (0..first.min(left).max(1))
            .map(|i| Sample {
                index: i as u32,
                global: self.evaluations + i,
            })
            .collect();
        let mut moments = Moments::new(k);
        for f in self.problem.samples(&prepared, &keys) {
            moments.add(&f);
        }
        self.evaluations += keys.len() as u64;
        while let Some(sedr) = sedr {
            if moments.n >= sedr.cap
                || self.exhausted()
                || (moments.n >= sedr.t_min.max(2) && moments.mean_rel_se() <= sedr.threshold)
            {
                break;
            }
            self.draw_sample(&prepared, &mut moments);
        }
        if let Some(cap) = sedr.and_then(|s| s.elite_cap) {
            self.sample_elite(&prepared, &mut moments, cap);
        }
        self.solutions += 1;
        let member = Member {
            objectives: moments.means(),
            samples: moments.n,
            hash,
            solution,
        };
        self.archive.offer(&member);
        Some(member)
    }

    /// The solutions of a batch, each with its preparation done on the thread pool when the
    /// problem asks for it and the solution is new (first of its hash, not visited): what
    /// [`Self::evaluate_prepared`] then takes in order, exactly as if it prepared each itself.
    fn prepare_batch(
        &self,
        solutions: Vec<P::Solution>,
    ) -> Vec<(P::Solution, Option<P::Prepared>)> {
        if !self.problem.prepare_in_parallel() || solutions.len() < 2 {
            return solutions.into_iter().map(|s| (s, None)).collect();
        }
        let mut seen = HashSet::new();
        let fresh: Vec<bool> = solutions
            .iter()
            .map(|s| {
                let hash = self.problem.hash(s);
                !self.visited.contains(&hash) && seen.insert(hash)
            })
            .collect();
        let problem = self.problem;
        let prepared: Vec<Option<P::Prepared>> = solutions
            .par_iter()
            .zip(fresh.par_iter())
            .map(|(s, &fresh)| fresh.then(|| problem.prepare(s)))
            .collect();
        solutions.into_iter().zip(prepared).collect()
    }

    /// Samples a would-be archive member further, one sample at a time while its estimate
    /// would still be admitted, up to `cap` samples in all (see [`SedrParams::elite_cap`]).
    fn sample_elite(&mut self, prepared: &P::Prepared, moments: &mut Moments, cap: u32) {
        while moments.n < cap && !self.exhausted() && self.archive.would_accept(&moments.means()) {
            self.draw_sample(prepared, moments);
        }
    }

    /// One more sample of a solution: the next index for it, counted against the budget.
    fn draw_sample(&mut self, prepared: &P::Prepared, moments: &mut Moments) {
        let key = Sample {
            index: moments.n,
            global: self.evaluations,
        };
        let f = self.problem.sample(prepared, key);
        self.evaluations += 1;
        moments.add(&f);
    }

    fn diversify(&mut self, count: usize) -> Vec<Member<P::Solution>> {
        let mut out = Vec::with_capacity(count);
        let mut attempts = 0;
        while out.len() < count && attempts < count * 20 && !self.exhausted() {
            attempts += 1;
            let solution = self
                .problem
                .generate(self.generated, &mut self.rng, &self.memory);
            self.generated += 1;
            let attributes = self.problem.attributes(&solution);
            if let Some(m) = self.evaluate(solution) {
                self.memory.record(&attributes);
                out.push(m);
            }
        }
        out
    }

    /// Tabu search on the non-dominated members, then local search on all.
    fn improve(&mut self, population: Vec<Member<P::Solution>>) -> Vec<Member<P::Solution>> {
        let points: Vec<Vec<f64>> = population.iter().map(|m| m.objectives.clone()).collect();
        let (_, rank) = non_dominated_sort(&points);
        let mut out = Vec::with_capacity(population.len());
        for (m, r) in population.into_iter().zip(rank) {
            let m = if r == 0 { self.tabu_search(m) } else { m };
            out.push(self.local_search(m));
        }
        out
    }

    /// Moves to the best admissible neighbour each step; stops after `tabu_threshold` steps
    /// without a solution that dominates the best so far.
    fn tabu_search(&mut self, start: Member<P::Solution>) -> Member<P::Solution> {
        let mut best = start.clone();
        let mut current = start;
        let mut tabu: VecDeque<u64> = VecDeque::new();
        let mut idle = 0;
        let max_steps = self.params.tabu_max_iterations.unwrap_or(usize::MAX);
        let mut steps = 0;
        while idle < self.params.tabu_threshold && !self.exhausted() && steps < max_steps {
            steps += 1;
            let moves =
                self.problem
                    .neighbours(&current.solution, self.params.neighbours, &mut self.rng);
            let (attributes, solutions): (Vec<u64>, Vec<P::Solution>) = moves.into_iter().unzip();
            let mut candidates: Vec<(u64, Member<P::Solution>)> = Vec::new();
            for (attribute, (solution, prepared)) in
                attributes.into_iter().zip(self.prepare_batch(solutions))
            {
                if let Some(m) = self.evaluate_prepared(solution, prepared) {
                    let aspiration = dominates(&m.objectives, &best.objectives);
                    if !tabu.contains(&attribute) || aspiration {
                        candidates.push((attribute, m));
                    }
                }
            }
            let Some(pick) = best_move(&current, &candidates) else {
                idle += 1;
                continue;
            };
            let (attribute, next) = candidates.swap_remove(pick);
            tabu.push_back(attribute);
            while tabu.len() > self.params.tabu_tenure {
                tabu.pop_front();
            }
            if dominates(&next.objectives, &best.objectives) {
                best = next.clone();
                idle = 0;
            } else {
                idle += 1;
            }
            current = next;
        }
        best
    }

    /// First-improvement descent: take a sampled neighbour that dominates, until none does.
    fn local_search(&mut self, start: Member<P::Solution>) -> Member<P::Solution> {
        let mut current = start;
        for _ in 0..self.params.local_search_steps {
            if self.exhausted() {
                break;
            }
            let moves =
                self.problem
                    .neighbours(&current.solution, self.params.neighbours, &mut self.rng);
            let mut improved = None;
            // First improvement: prepare one neighbour per thread at a time, so a early hit
            // wastes no more than the other threads' work.
            let mut moves = moves.into_iter().map(|(_, s)| s).peekable();
            let threads = rayon::current_num_threads().max(1);
            'descent: while moves.peek().is_some() {
                let chunk: Vec<P::Solution> = moves.by_ref().take(threads).collect();
                for (solution, prepared) in self.prepare_batch(chunk) {
                    if let Some(m) = self.evaluate_prepared(solution, prepared)
                        && dominates(&m.objectives, &current.objectives)
                    {
                        improved = Some(m);
                        break 'descent;
                    }
                }
            }
            match improved {
                Some(m) => current = m,
                None => break,
            }
        }
        current
    }

    /// b1 from `keep` ∪ candidates by rank and crowding with the minimum-diversity test, then
    /// b2 by diversity.
    fn build_refset(
        &mut self,
        candidates: Vec<Member<P::Solution>>,
        keep: Vec<Member<P::Solution>>,
    ) -> Vec<Member<P::Solution>> {
        let b = self.params.refset.max(2);
        let b2 = self.params.refset_diverse.min(b - 1);
        let b1 = b - b2;
        let mut pool = keep;
        pool.extend(candidates);
        let order = ranked(&pool);
        let mut chosen: Vec<usize> = Vec::new();
        for &i in &order {
            if chosen.len() >= b1 {
                break;
            }
            if chosen.iter().all(|&j| {
                self.problem.distance(&pool[i].solution, &pool[j].solution)
                    >= self.params.threshold_distance
            }) {
                chosen.push(i);
            }
        }
        for &i in &order {
            if chosen.len() >= b1 {
                break;
            }
            if !chosen.contains(&i) {
                chosen.push(i);
            }
        }
        while chosen.len() < b.min(pool.len()) {
            let far = (0..pool.len())
                .filter(|i| !chosen.contains(i))
                .map(|i| {
                    (
                        i,
                        self.min_distance(&pool[i].solution, chosen.iter().map(|&j| &pool[j])),
                    )
                })
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
            match far {
                Some((i, _)) => chosen.push(i),
                None => break,
            }
        }
        chosen.into_iter().map(|i| pool[i].clone()).collect()
    }

    fn min_distance<'a>(
        &self,
        s: &P::Solution,
        others: impl Iterator<Item = &'a Member<P::Solution>>,
    ) -> f64
    where
        P::Solution: 'a,
    {
        others
            .map(|o| self.problem.distance(s, &o.solution))
            .fold(f64::INFINITY, f64::min)
    }

    /// One pass over the uncombined pairs (and a tournament pair); returns whether any child
    /// entered the reference set.
    fn combine_pass(&mut self, refset: &mut [Member<P::Solution>]) -> bool {
        let mut entered = false;
        loop {
            let pair = (0..refset.len())
                .flat_map(|i| (i + 1..refset.len()).map(move |j| (i, j)))
                .find(|&(i, j)| {
                    !self
                        .pairs
                        .contains(&pair_key(refset[i].hash, refset[j].hash))
                });
            let Some((i, j)) = pair else { break };
            let key = pair_key(refset[i].hash, refset[j].hash);
            self.pairs.insert(key);
            self.pair_log.push(key);
            let (a, b) = (refset[i].solution.clone(), refset[j].solution.clone());
            entered |= self.offspring(&a, &b, refset);
            if let Some((a, b)) = self.tournament_pair(refset) {
                entered |= self.offspring(&a, &b, refset);
            }
            if self.exhausted() {
                break;
            }
        }
        entered
    }

    fn offspring(
        &mut self,
        a: &P::Solution,
        b: &P::Solution,
        refset: &mut [Member<P::Solution>],
    ) -> bool {
        let mut entered = false;
        let children = self.problem.combine(a, b, &mut self.rng);
        for (child, prepared) in self.prepare_batch(children) {
            if let Some(m) = self.evaluate_prepared(child, prepared) {
                let m = if self.params.improve_combined {
                    self.local_search(m)
                } else {
                    m
                };
                entered |= self.update_refset(m, refset);
            }
        }
        entered
    }

    /// Binary tournament (rank, then crowding) over archive ∪ reference set, twice.
    fn tournament_pair(
        &mut self,
        refset: &[Member<P::Solution>],
    ) -> Option<(P::Solution, P::Solution)> {
        let pool: Vec<&Member<P::Solution>> =
            self.archive.members().iter().chain(refset.iter()).collect();
        if pool.len() < 2 {
            return None;
        }
        let points: Vec<Vec<f64>> = pool.iter().map(|m| m.objectives.clone()).collect();
        let (fronts, rank) = non_dominated_sort(&points);
        let mut crowding = vec![0.0; pool.len()];
        for front in &fronts {
            for (k, d) in crowding_distance(&points, front).into_iter().enumerate() {
                crowding[front[k]] = d;
            }
        }
        let pick = |rng: &mut SeededRng| {
            let (x, y) = (
                rng.random_range(0..pool.len()),
                rng.random_range(0..pool.len()),
            );
            if (rank[x], -crowding[x]) <= (rank[y], -crowding[y]) {
                x
            } else {
                y
            }
        };
        let a = pick(&mut self.rng);
        let b = pick(&mut self.rng);
        (a != b).then(|| (pool[a].solution.clone(), pool[b].solution.clone()))
    }

    /// Dynamic update: the child replaces the worst b1 member if it ranks better, or the
    /// least diverse b2 member if it is more diverse.
    fn update_refset(
        &mut self,
        child: Member<P::Solution>,
        refset: &mut [Member<P::Solution>],
    ) -> bool {
        if refset.iter().any(|m| m.hash == child.hash) {
            return false;
        }
        let b2 = self
            .params
            .refset_diverse
            .min(refset.len().saturating_sub(1));
        let b1 = refset.len() - b2;
        // Quality tier: rank the b1 members with the child.
        let mut tier: Vec<Member<P::Solution>> = refset[..b1].to_vec();
        tier.push(child.clone());
        let order = ranked(&tier);
        let worst = *order.last().expect("non-empty");
        if worst != tier.len() - 1 {
            refset[worst] = child;
            return true;
        }
        // Diversity tier.
        if b2 > 0 {
            let child_gap = self.min_distance(&child.solution, refset.iter());
            let (least, least_gap) = (b1..refset.len())
                .map(|i| {
                    let gap = self.min_distance(
                        &refset[i].solution,
                        refset
                            .iter()
                            .enumerate()
                            .filter(|(j, _)| *j != i)
                            .map(|(_, m)| m),
                    );
                    (i, gap)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .expect("b2 > 0");
            if child_gap > least_gap {
                refset[least] = child;
                return true;
            }
        }
        false
    }
}

/// Running sums of a solution's samples, for SEDR's standard-error test.
struct Moments {
    sum: Vec<f64>,
    sum_sq: Vec<f64>,
    n: u32,
}

impl Moments {
    fn new(k: usize) -> Moments {
        Moments {
            sum: vec![0.0; k],
            sum_sq: vec![0.0; k],
            n: 0,
        }
    }

    fn add(&mut self, f: &[f64]) {
        self.n += 1;
        for (i, v) in f.iter().enumerate() {
            self.sum[i] += v;
            self.sum_sq[i] += v * v;
        }
    }

    fn means(&self) -> Vec<f64> {
        self.sum.iter().map(|v| v / self.n as f64).collect()
    }

    fn standard_error(&self, i: usize) -> f64 {
        let n = self.n as f64;
        let mean = self.sum[i] / n;
        let var = ((self.sum_sq[i] - n * mean * mean) / (n - 1.0)).max(0.0);
        (var / n).sqrt()
    }

    /// Mean over objectives of the standard error relative to the mean (absolute where the
    /// mean is zero).
    fn mean_rel_se(&self) -> f64 {
        let n = self.n as f64;
        let k = self.sum.len();
        (0..k)
            .map(|i| {
                let mean = self.sum[i] / n;
                let se = self.standard_error(i);
                if mean.abs() > 1e-12 {
                    se / mean.abs()
                } else {
                    se
                }
            })
            .sum::<f64>()
            / k as f64
    }
}

/// A pair of solutions regardless of order.
fn pair_key(a: u64, b: u64) -> (u64, u64) {
    (a.min(b), a.max(b))
}

/// The candidate to move to: one that dominates the current solution if any (the first
/// such), else the candidate of best Pareto rank among the candidates with the largest
/// crowding (it opens new ground).
fn best_move<S>(current: &Member<S>, candidates: &[(u64, Member<S>)]) -> Option<usize> {
    if candidates.is_empty() {
        return None;
    }
    if let Some(i) = candidates
        .iter()
        .position(|(_, m)| dominates(&m.objectives, &current.objectives))
    {
        return Some(i);
    }
    let points: Vec<Vec<f64>> = candidates
        .iter()
        .map(|(_, m)| m.objectives.clone())
        .collect();
    let (fronts, _) = non_dominated_sort(&points);
    let crowding = crowding_distance(&points, &fronts[0]);
    let k = (0..fronts[0].len())
        .max_by(|&a, &b| crowding[a].total_cmp(&crowding[b]).then(b.cmp(&a)))?;
    Some(fronts[0][k])
}
