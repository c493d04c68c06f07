//! Objectives and per-flight measures of a schedule (SPEC §1).
//!
//! - f1 makespan: start of the last runway operation;
//! - f2 unfairness: `Σ |shift_j| · (t_j − δ_j)²`, shift = realised position − FCFS position;
//! - total deviation `Σ |t_j − δ_j|` (the deterministic baseline's objective) and mean delay;
//! - OR-Library cost `Σ g_j·max(0, δ_j − t_j) + h_j·max(0, t_j − δ_j)`.

use serde::Serialize;

use crate::model::{Instance, Schedule, Seconds};

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Objectives {
    pub makespan_s: Seconds,
    pub unfairness: f64,
    pub total_deviation_s: Seconds,
    /// Mean of t − δ (negative = early on average).
    pub mean_delay_s: Seconds,
    /// Present when every flight has cost weights.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub et_cost: Option<f64>,
}

/// Start time of each flight (NaN where the schedule has no slot for it).
fn times(instance: &Instance, schedule: &Schedule) -> Vec<Seconds> {
    let mut t = vec![f64::NAN; instance.flights().len()];
    for slot in &schedule.slots {
        if let Some(x) = t.get_mut(slot.flight) {
            *x = slot.time_s;
        }
    }
    t
}

/// Per flight: actual start minus target (positive = delayed).
pub fn delays(instance: &Instance, schedule: &Schedule) -> Vec<Seconds> {
    times(instance, schedule)
        .iter()
        .zip(instance.flights())
        .map(|(t, f)| t - f.target_s)
        .collect()
}

/// Per flight: position in the realised order minus position in the FCFS order.
pub fn position_shifts(instance: &Instance, schedule: &Schedule) -> Vec<i64> {
    let n = instance.flights().len();
    let mut fcfs_rank = vec![0i64; n];
    for (rank, &f) in instance.fcfs_order().iter().enumerate() {
        fcfs_rank[f] = rank as i64;
    }
    let mut shift = vec![0i64; n];
    for (rank, f) in schedule.realised_order().into_iter().enumerate() {
        if f < n {
            shift[f] = rank as i64 - fcfs_rank[f];
        }
    }
    shift
}

pub fn evaluate(instance: &Instance, schedule: &Schedule) -> Objectives {
    let t = times(instance, schedule);
    let makespan_s = schedule.slots.iter().map(|s| s.time_s).fold(0.0, f64::max);
    let shifts = position_shifts(instance, schedule);
    let unfairness = instance
        .flights()
        .iter()
        .enumerate()
        .map(|(j, f)| shifts[j].unsigned_abs() as f64 * (t[j] - f.target_s).powi(2))
        .sum();
    let total_deviation_s = instance
        .flights()
        .iter()
        .zip(&t)
        .map(|(f, t)| (t - f.target_s).abs())
        .sum();
    let mean_delay_s = instance
        .flights()
        .iter()
        .zip(&t)
        .map(|(f, t)| t - f.target_s)
        .sum::<f64>()
        / instance.flights().len().max(1) as f64;
    let et_cost = instance.has_cost_weights().then(|| {
        instance
            .flights()
            .iter()
            .zip(&t)
            .map(|(f, t)| {
                let w = f.cost.expect("checked by has_cost_weights");
                w.early * (f.target_s - t).max(0.0) + w.late * (t - f.target_s).max(0.0)
            })
            .sum()
    });
    Objectives {
        makespan_s,
        unfairness,
        total_deviation_s,
        mean_delay_s,
        et_cost,
    }
}

/// What the schedule is optimised for; for the constructive methods it sets the timing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// Throughput: every operation as early as it can go.
    Makespan,
    /// OR-Library weighted earliness/tardiness cost: never before target.
    EtCost,
    /// Total |t − δ|: never before target.
    Deviation,
}

impl Objective {
    pub fn name(self) -> &'static str {
        match self {
            Objective::Makespan => "makespan",
            Objective::EtCost => "et-cost",
            Objective::Deviation => "deviation",
        }
    }

    /// et-cost where every flight has cost weights, else makespan.
    pub fn default_for(instance: &Instance) -> Objective {
        if instance.has_cost_weights() {
            Objective::EtCost
        } else {
            Objective::Makespan
        }
    }

    /// The schedule's value on this objective (lower is better; et-cost needs cost weights).
    pub fn value(self, instance: &Instance, schedule: &Schedule) -> f64 {
        let o = evaluate(instance, schedule);
        match self {
            Objective::Makespan => o.makespan_s,
            Objective::Deviation => o.total_deviation_s,
            Objective::EtCost => o.et_cost.unwrap_or(f64::INFINITY),
        }
    }

    pub fn timing(self) -> crate::timetable::TimingPolicy {
        use crate::timetable::TimingPolicy;
        match self {
            Objective::Makespan => TimingPolicy::Earliest,
            Objective::EtCost | Objective::Deviation => TimingPolicy::NotBeforeTarget,
        }
    }
}
