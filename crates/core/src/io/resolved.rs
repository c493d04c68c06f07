//! An instance in a solver-neutral JSON form, with everything resolved that rosa otherwise
//! reads from the airport's configuration: each flight's window, occupancy and usable runways,
//! the frozen operations, and the separation rules themselves (class tables and the rule for
//! every ordered pair of runways, or the per-pair matrix). Other solvers (the CP-SAT peer in
//! `benches/peers/`) model exactly what rosa's checker enforces from it.

use serde::Serialize;

use crate::model::{Instance, Operation, PairRule, SeparationModel, WakeClass};

#[derive(Debug, Serialize)]
pub struct Resolved {
    pub name: String,
    pub runways: Vec<String>,
    pub flights: Vec<ResolvedFlight>,
    pub frozen: Vec<ResolvedFrozen>,
    pub separation: ResolvedSeparation,
}

#[derive(Debug, Serialize)]
pub struct ResolvedFlight {
    pub id: String,
    pub operation: Operation,
    /// Index into the class list (0 for per-pair separations).
    pub class: usize,
    pub ready_s: f64,
    pub target_s: f64,
    pub due_s: f64,
    pub occupancy_s: f64,
    /// Indices of the runways that take its operation.
    pub runways: Vec<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_early: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_late: Option<f64>,
}

#[derive(Debug, Serialize)]
pub struct ResolvedFrozen {
    pub id: String,
    pub operation: Operation,
    pub class: usize,
    pub runway: usize,
    pub time_s: f64,
    pub occupancy_s: f64,
}

/// A rule between two runways for one (leader, follower) operation pair: `"same-runway"`,
/// `"independent"`, or a number of seconds.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub enum ResolvedRule {
    Named(&'static str),
    Seconds(f64),
}

#[derive(Debug, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ResolvedSeparation {
    /// `same_runway[leader op][follower op][leader class][follower class]` seconds (operation
    /// index: arrival 0, departure 1); `cross[leader runway][follower runway][leader
    /// op][follower op]` (the diagonal unused).
    Wake {
        classes: Vec<String>,
        same_runway: Vec<Vec<Vec<Vec<f64>>>>,
        cross: Vec<Vec<Vec<Vec<ResolvedRule>>>>,
    },
    /// `gaps[leader][follower]` seconds on the same runway; runways are independent.
    PerPair { gaps: Vec<Vec<f64>> },
}

pub fn resolve(instance: &Instance) -> Resolved {
    let class = |c: WakeClass| c.index();
    let flights = instance
        .flights()
        .iter()
        .enumerate()
        .map(|(i, f)| ResolvedFlight {
            id: f.id.clone(),
            operation: f.operation,
            class: class(f.wake_class),
            ready_s: f.ready_s,
            target_s: f.target_s,
            due_s: f.due_s,
            occupancy_s: instance.occupancy_s()[i],
            runways: instance.runways_for(i).collect(),
            cost_early: f.cost.map(|c| c.early),
            cost_late: f.cost.map(|c| c.late),
        })
        .collect();
    let frozen = instance
        .frozen()
        .iter()
        .map(|op| ResolvedFrozen {
            id: op.id.clone(),
            operation: op.operation,
            class: class(op.wake_class),
            runway: op.runway,
            time_s: op.time_s,
            occupancy_s: op.occupancy_s,
        })
        .collect();
    let separation = match instance.separation() {
        SeparationModel::Wake {
            tables,
            runways,
            cross,
        } => {
            let classes: Vec<WakeClass> = instance.classes().iter().collect();
            let same_runway = Operation::ALL
                .iter()
                .map(|&lop| {
                    Operation::ALL
                        .iter()
                        .map(|&fop| {
                            classes
                                .iter()
                                .map(|&lc| {
                                    classes
                                        .iter()
                                        .map(|&fc| tables.gap(lop, lc, fop, fc))
                                        .collect()
                                })
                                .collect()
                        })
                        .collect()
                })
                .collect();
            let rule = |r: PairRule| match r {
                PairRule::SameRunway => ResolvedRule::Named("same-runway"),
                PairRule::Independent => ResolvedRule::Named("independent"),
                PairRule::Fixed(s) => ResolvedRule::Seconds(s),
            };
            let cross = (0..*runways)
                .map(|a| {
                    (0..*runways)
                        .map(|b| {
                            cross[a * runways + b]
                                .rules
                                .iter()
                                .map(|row| row.iter().map(|&r| rule(r)).collect())
                                .collect()
                        })
                        .collect()
                })
                .collect();
            ResolvedSeparation::Wake {
                classes: instance.classes().names().to_vec(),
                same_runway,
                cross,
            }
        }
        SeparationModel::PerPair { flights, gaps } => ResolvedSeparation::PerPair {
            gaps: gaps.chunks(*flights.max(&1)).map(<[f64]>::to_vec).collect(),
        },
    };
    Resolved {
        name: instance.name().to_owned(),
        runways: instance.runways().iter().map(|r| r.id.clone()).collect(),
        flights,
        frozen,
        separation,
    }
}
