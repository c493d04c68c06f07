//! The separation model every scheduler, the timetabler and the checker share: the minimum
//! time between the start of a leader's runway operation and the start of a follower's.
//!
//! Two kinds exist. Wake separations come from an airport's class tables (leader op and class
//! → follower op and class) plus a rule per pair of active runways (same-runway values, a
//! fixed gap, or independent). Per-pair separations (OR-Library) give one time for every
//! ordered pair of flights on the same runway; different runways are independent.

use super::{ModelError, Operation, WakeClass};

/// What a separation lookup needs to know about one operation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpRef {
    /// Flight index in the instance (only per-pair separations use it).
    pub index: usize,
    pub operation: Operation,
    pub class: WakeClass,
    /// Active runway index in the instance.
    pub runway: usize,
}

/// How two operations on different runways constrain each other, for one op pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PairRule {
    /// As if both were on the same runway (close parallels).
    SameRunway,
    /// No constraint.
    Independent,
    /// A fixed minimum gap in seconds, whatever the classes.
    Fixed(f64),
}

/// The rules between two different active runways, indexed `[leader op][follower op]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossRule {
    pub rules: [[PairRule; 2]; 2],
}

impl CrossRule {
    pub const INDEPENDENT: CrossRule = CrossRule {
        rules: [[PairRule::Independent; 2]; 2],
    };

    pub fn is_independent(&self) -> bool {
        self.rules
            .iter()
            .flatten()
            .all(|r| *r == PairRule::Independent)
    }
}

/// Same-runway wake separations, seconds, `[leader op][follower op][leader class][follower class]`.
#[derive(Debug, Clone, PartialEq)]
pub struct WakeTables {
    classes: usize,
    gaps: [[Vec<f64>; 2]; 2],
}

impl WakeTables {
    /// `gaps[l][f]` is a row-major `classes × classes` matrix (leader row, follower column).
    /// Refuses matrices of the wrong size and negative or non-finite entries.
    pub fn new(classes: usize, gaps: [[Vec<f64>; 2]; 2]) -> Result<WakeTables, ModelError> {
        for leader in Operation::ALL {
            for follower in Operation::ALL {
                let m = &gaps[leader.index()][follower.index()];
                if m.len() != classes * classes {
                    return Err(ModelError::TableSize {
                        leader,
                        follower,
                        found: m.len(),
                        expected: classes * classes,
                    });
                }
                if let Some(&value) = m.iter().find(|v| !v.is_finite() || **v < 0.0) {
                    return Err(ModelError::TableEntry {
                        leader,
                        follower,
                        value,
                    });
                }
            }
        }
        Ok(WakeTables { classes, gaps })
    }

    pub fn classes(&self) -> usize {
        self.classes
    }

    pub fn gap(&self, lop: Operation, lc: WakeClass, fop: Operation, fc: WakeClass) -> f64 {
        self.gaps[lop.index()][fop.index()][lc.index() * self.classes + fc.index()]
    }

    fn max(&self) -> f64 {
        self.gaps
            .iter()
            .flatten()
            .flatten()
            .copied()
            .fold(0.0, f64::max)
    }
}

/// The separation model of one instance.
#[derive(Debug, Clone, PartialEq)]
pub enum SeparationModel {
    /// Class tables plus a rule for every ordered pair of active runways
    /// (`cross[leader_runway * runways + follower_runway]`; the diagonal is unused).
    Wake {
        tables: WakeTables,
        runways: usize,
        cross: Vec<CrossRule>,
    },
    /// `gaps[leader * flights + follower]` seconds on the same runway; zero across runways.
    PerPair { flights: usize, gaps: Vec<f64> },
}

impl SeparationModel {
    /// The minimum gap from the leader's start to the follower's, or `None` when the leader
    /// does not constrain the follower at all.
    #[inline]
    pub fn required_gap(&self, leader: &OpRef, follower: &OpRef) -> Option<f64> {
        match self {
            SeparationModel::Wake {
                tables,
                runways,
                cross,
            } => {
                let same = || {
                    tables.gap(
                        leader.operation,
                        leader.class,
                        follower.operation,
                        follower.class,
                    )
                };
                if leader.runway == follower.runway {
                    return Some(same());
                }
                let rule = cross[leader.runway * runways + follower.runway].rules
                    [leader.operation.index()][follower.operation.index()];
                match rule {
                    PairRule::SameRunway => Some(same()),
                    PairRule::Independent => None,
                    PairRule::Fixed(s) => Some(s),
                }
            }
            SeparationModel::PerPair { flights, gaps } => (leader.runway == follower.runway)
                .then(|| gaps[leader.index * flights + follower.index]),
        }
    }

    /// Whether any operation on runway `a` can constrain one on runway `b` or vice versa.
    pub fn runways_interact(&self, a: usize, b: usize) -> bool {
        if a == b {
            return true;
        }
        match self {
            SeparationModel::Wake { runways, cross, .. } => {
                !cross[a * runways + b].is_independent() || !cross[b * runways + a].is_independent()
            }
            SeparationModel::PerPair { .. } => false,
        }
    }

    /// An upper bound on any required gap (lets scans stop early).
    pub fn max_gap(&self) -> f64 {
        match self {
            SeparationModel::Wake { tables, cross, .. } => {
                let fixed = cross
                    .iter()
                    .flat_map(|c| c.rules.iter().flatten())
                    .filter_map(|r| match r {
                        PairRule::Fixed(s) => Some(*s),
                        _ => None,
                    })
                    .fold(0.0, f64::max);
                tables.max().max(fixed)
            }
            SeparationModel::PerPair { flights, gaps } => {
                let mut max: f64 = 0.0;
                for i in 0..*flights {
                    for j in 0..*flights {
                        if i != j {
                            max = max.max(gaps[i * flights + j]);
                        }
                    }
                }
                max
            }
        }
    }
}
