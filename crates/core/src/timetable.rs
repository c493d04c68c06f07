//! Timetabling: turns runway sequences into the earliest feasible start times.
//!
//! A flight's start must respect its ready time (or its target, under
//! [`TimingPolicy::NotBeforeTarget`]), the runway occupancy of the operation before it on its
//! runway, and the separation from *every* operation that constrains it on the same or a
//! dependent runway — separations are not triangular, so the one directly before is not
//! enough. Operations on dependent runways may interleave in either order: each placed
//! operation forbids the open interval `(t_k − gap(new→k), t_k + gap(k→new))` for the new
//! one, and the new start is the earliest time outside all of them. Operations frozen by
//! earlier windows are fixed in time, not in sequence: on their own runway they forbid the
//! same kind of interval, widened by both occupancies, so a flight announced late can use a
//! gap before them instead of waiting behind the whole committed sequence.
//!
//! The builder is incremental so that FCFS and the greedy rule place one flight at a time
//! with the same rules. A start after the due time is placed all the same and reported as
//! [`Lateness`], naming the constraint that pushed it there. The independent check of any
//! schedule lives in [`crate::checker`].

use std::fmt;

use crate::model::{Instance, OpRef, Schedule, Seconds, Slot};

pub use crate::model::TIME_EPS;

/// When a flight may start at the earliest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimingPolicy {
    /// From its ready time (throughput: makespan objective).
    Earliest,
    /// Never before its target (earliness costs: deviation and et-cost objectives).
    NotBeforeTarget,
}

/// An operation already on the timetable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpId {
    Flight(usize),
    Frozen(usize),
}

/// What fixed a start time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cause {
    Ready,
    Target,
    Separation {
        leader: OpId,
        required_s: Seconds,
    },
    Occupancy {
        leader: OpId,
        required_s: Seconds,
    },
    /// The runway is closed until this time.
    Closure {
        until_s: Seconds,
    },
}

/// Where a flight can start on a runway, and why not earlier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub runway: usize,
    pub time_s: Seconds,
    pub cause: Cause,
    /// Start time of the binding leader, when the cause is one.
    pub leader_time_s: Option<Seconds>,
}

/// A flight that cannot start by its due time.
#[derive(Debug, Clone, PartialEq)]
pub struct Lateness {
    pub flight: usize,
    pub placement: Placement,
    pub due_s: Seconds,
}

impl Lateness {
    /// A sentence naming the flight, the binding pair, the required and the available gap.
    pub fn describe(&self, instance: &Instance) -> String {
        let flight = &instance.flights()[self.flight];
        let p = &self.placement;
        let runway = &instance.runways()[p.runway].id;
        let head = format!(
            "flight {} ({}) cannot start on runway {runway} by its due time {:.1} s: the earliest is {:.1} s",
            flight.id, flight.operation, self.due_s, p.time_s
        );
        let leader_name = |leader: OpId| match leader {
            OpId::Flight(i) => format!("flight {}", instance.flights()[i].id),
            OpId::Frozen(i) => format!("frozen operation {}", instance.frozen()[i].id),
        };
        match (p.cause, p.leader_time_s) {
            (Cause::Separation { leader, required_s }, Some(t)) => format!(
                "{head}; separation after {} requires {required_s:.1} s but only {:.1} s remain before the due time",
                leader_name(leader),
                self.due_s - t
            ),
            (Cause::Occupancy { leader, required_s }, Some(t)) => format!(
                "{head}; {} occupies the runway for {required_s:.1} s but only {:.1} s remain before the due time",
                leader_name(leader),
                self.due_s - t
            ),
            (Cause::Target, _) => format!("{head}; its target time is after its due time"),
            (Cause::Closure { until_s }, _) => {
                format!("{head}; the runway is closed until {until_s:.1} s")
            }
            _ => format!("{head}; its ready time is after its due time"),
        }
    }
}

/// A complete timetable: one slot per flight, in flight order, and any late flights.
#[derive(Debug, Clone, PartialEq)]
pub struct Timetable {
    pub schedule: Schedule,
    pub late: Vec<Lateness>,
}

impl Timetable {
    pub fn is_feasible(&self) -> bool {
        self.late.is_empty()
    }
}

/// Runway sequences that cannot be timetabled because they are malformed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SequenceError {
    #[error("{given} runway sequences for {expected} runways")]
    RunwayCount { given: usize, expected: usize },
    #[error("flight index {0} does not exist")]
    UnknownFlight(usize),
    #[error("flight {0} appears more than once")]
    Duplicate(String),
    #[error("flight {0} is in no sequence")]
    Missing(String),
    #[error("runway {runway} does not take flight {flight}'s operation")]
    RunwayRule { flight: String, runway: String },
}

/// An operation on the timetable: its separation view, start and occupancy.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Placed {
    pub(crate) op: OpRef,
    pub(crate) id: OpId,
    pub(crate) time_s: Seconds,
    pub(crate) occupancy_s: Seconds,
}

/// The instance's frozen operations on each runway, in time order.
pub(crate) fn frozen_by_runway(instance: &Instance) -> Vec<Vec<Placed>> {
    let mut frozen: Vec<(usize, &crate::model::FrozenOp)> =
        instance.frozen().iter().enumerate().collect();
    frozen.sort_by(|a, b| a.1.time_s.total_cmp(&b.1.time_s));
    let mut fixed = vec![Vec::new(); instance.runways().len()];
    for (i, op) in frozen {
        fixed[op.runway].push(Placed {
            op: instance.frozen_ref(op),
            id: OpId::Frozen(i),
            time_s: op.time_s,
            occupancy_s: op.occupancy_s,
        });
    }
    fixed
}

/// Moves `best` (a start of `flight` on `best.runway`) past every operation that holds it
/// and is fixed in time rather than in sequence: `lists` are such operations in time order,
/// each flagged when it is on the flight's own runway. Each forbids the open interval
/// `(t_k − gap(new→k), t_k + gap(k→new))`; on the same runway the interval also keeps the
/// runway clear (occupancy) both ways. A closure of the runway forbids starting in it or
/// occupying the runway into it. Repeats until no interval holds the time.
pub(crate) fn step_past_fixed<'p>(
    instance: &Instance,
    flight: usize,
    mut best: Placement,
    lists: impl Iterator<Item = (&'p [Placed], bool)> + Clone,
) -> Placement {
    let sep = instance.separation();
    let reach_s = instance.reach_s();
    let me = instance.op_ref(flight, best.runway);
    let own_occupancy = instance.occupancy_s()[flight];
    loop {
        let mut moved = false;
        for (ops, same) in lists.clone() {
            let first = ops.partition_point(|k| k.time_s + reach_s <= best.time_s);
            for k in &ops[first..] {
                if k.time_s >= best.time_s + reach_s {
                    break;
                }
                let mut ahead = sep.required_gap(&k.op, &me);
                let mut behind = sep.required_gap(&me, &k.op);
                if same {
                    ahead = Some(ahead.unwrap_or(0.0).max(k.occupancy_s));
                    behind = Some(behind.unwrap_or(0.0).max(own_occupancy));
                }
                if ahead.is_none() && behind.is_none() {
                    continue;
                }
                let lo = k.time_s - behind.unwrap_or(0.0);
                let hi = k.time_s + ahead.unwrap_or(0.0);
                // A tie with a frozen operation on the same runway counts as following
                // it (as the checker reads it), so it needs the gap ahead.
                let inside = best.time_s > lo + TIME_EPS && best.time_s < hi - TIME_EPS
                    || same
                        && (best.time_s - k.time_s).abs() <= TIME_EPS
                        && hi > k.time_s + TIME_EPS;
                if inside {
                    let occupancy_binds =
                        same && k.occupancy_s >= sep.required_gap(&k.op, &me).unwrap_or(0.0);
                    best = Placement {
                        runway: best.runway,
                        time_s: hi,
                        cause: if occupancy_binds {
                            Cause::Occupancy {
                                leader: k.id,
                                required_s: k.occupancy_s,
                            }
                        } else {
                            Cause::Separation {
                                leader: k.id,
                                required_s: ahead.unwrap_or(0.0),
                            }
                        },
                        leader_time_s: Some(k.time_s),
                    };
                    moved = true;
                }
            }
        }
        for c in instance.closures_on(best.runway) {
            if c.blocks(best.time_s, own_occupancy) {
                best = Placement {
                    runway: best.runway,
                    time_s: c.until_s,
                    cause: Cause::Closure { until_s: c.until_s },
                    leader_time_s: None,
                };
                moved = true;
            }
        }
        if !moved {
            return best;
        }
    }
}

/// Places flights one at a time at their earliest feasible start.
#[derive(Debug, Clone)]
pub struct TimetableBuilder<'a> {
    instance: &'a Instance,
    policy: TimingPolicy,
    /// Flights placed on each runway, in sequence (and so time) order.
    placed: Vec<Vec<Placed>>,
    /// Operations committed by earlier windows on each runway, in time order. They are fixed
    /// in time, not in sequence: a new flight may start before one if both gaps hold.
    frozen: Vec<Vec<Placed>>,
    slots: Vec<Option<Slot>>,
    late: Vec<Lateness>,
}

impl<'a> TimetableBuilder<'a> {
    /// Starts an empty timetable holding the instance's frozen operations.
    pub fn new(instance: &'a Instance, policy: TimingPolicy) -> TimetableBuilder<'a> {
        TimetableBuilder {
            instance,
            policy,
            placed: vec![Vec::new(); instance.runways().len()],
            frozen: frozen_by_runway(instance),
            slots: vec![None; instance.flights().len()],
            late: Vec::new(),
        }
    }

    pub fn instance(&self) -> &'a Instance {
        self.instance
    }

    /// The latest-starting operation on a runway (placed or frozen): its separation view,
    /// start and occupancy.
    pub fn last_on(&self, runway: usize) -> Option<(OpRef, Seconds, Seconds)> {
        [self.placed[runway].last(), self.frozen[runway].last()]
            .into_iter()
            .flatten()
            .max_by(|a, b| a.time_s.total_cmp(&b.time_s))
            .map(|p| (p.op, p.time_s, p.occupancy_s))
    }

    /// The earliest start of `flight` appended to `runway`'s sequence (no state change).
    pub fn earliest(&self, flight: usize, runway: usize) -> Placement {
        let inst = self.instance;
        let f = &inst.flights()[flight];
        let me = inst.op_ref(flight, runway);
        let mut best = Placement {
            runway,
            time_s: f.ready_s,
            cause: Cause::Ready,
            leader_time_s: None,
        };
        if self.policy == TimingPolicy::NotBeforeTarget && f.target_s > best.time_s {
            best.time_s = f.target_s;
            best.cause = Cause::Target;
        }
        let sep = &inst.separation();
        let reach_s = inst.reach_s();
        // Same runway: every placed flight is a leader; scan back until nothing can bind.
        for k in self.placed[runway].iter().rev() {
            if k.time_s + reach_s <= best.time_s {
                break;
            }
            if let Some(gap) = sep.required_gap(&k.op, &me)
                && k.time_s + gap > best.time_s
            {
                best = Placement {
                    runway,
                    time_s: k.time_s + gap,
                    cause: Cause::Separation {
                        leader: k.id,
                        required_s: gap,
                    },
                    leader_time_s: Some(k.time_s),
                };
            }
            if k.time_s + k.occupancy_s > best.time_s {
                best = Placement {
                    runway,
                    time_s: k.time_s + k.occupancy_s,
                    cause: Cause::Occupancy {
                        leader: k.id,
                        required_s: k.occupancy_s,
                    },
                    leader_time_s: Some(k.time_s),
                };
            }
        }
        // Frozen operations on this runway, and everything on dependent runways, are fixed
        // in time: the new flight may go before or after each.
        let lists = std::iter::once((self.frozen[runway].as_slice(), true)).chain(
            inst.dependent_runways(runway).iter().flat_map(|&o| {
                [
                    (self.placed[o].as_slice(), false),
                    (self.frozen[o].as_slice(), false),
                ]
            }),
        );
        step_past_fixed(inst, flight, best, lists)
    }

    /// The runway (among those taking the flight) with the earliest start; ties go to the
    /// lower runway index.
    pub fn best_runway(&self, flight: usize) -> Placement {
        self.instance
            .runways_for(flight)
            .map(|r| self.earliest(flight, r))
            .reduce(|a, b| if b.time_s < a.time_s - TIME_EPS { b } else { a })
            .expect("instances guarantee a runway for every flight")
    }

    /// Appends a flight to a runway at its earliest start and returns the placement.
    pub fn place(&mut self, flight: usize, runway: usize) -> Placement {
        let placement = self.earliest(flight, runway);
        self.commit(flight, placement);
        placement
    }

    /// Commits a placement computed by [`Self::earliest`] or [`Self::best_runway`] with no
    /// placement in between.
    pub fn commit(&mut self, flight: usize, placement: Placement) {
        let inst = self.instance;
        let runway = placement.runway;
        let due_s = inst.flights()[flight].due_s;
        if placement.time_s > due_s + TIME_EPS {
            self.late.push(Lateness {
                flight,
                placement,
                due_s,
            });
        }
        self.slots[flight] = Some(Slot {
            flight,
            runway,
            position: self.placed[runway].len(),
            time_s: placement.time_s,
        });
        self.placed[runway].push(Placed {
            op: inst.op_ref(flight, runway),
            id: OpId::Flight(flight),
            time_s: placement.time_s,
            occupancy_s: inst.occupancy_s()[flight],
        });
    }

    /// The timetable so far. Panics if a flight was never placed (a scheduler bug).
    pub fn finish(self) -> Timetable {
        let slots = self
            .slots
            .into_iter()
            .enumerate()
            .map(|(i, s)| s.unwrap_or_else(|| panic!("flight index {i} was never placed")))
            .collect();
        Timetable {
            schedule: Schedule { slots },
            late: self.late,
        }
    }
}

/// Times given runway sequences. Operations on dependent runways are merged by taking, at
/// each step, the runway head that can start first (ties to the lower runway index).
pub fn timetable_sequences(
    instance: &Instance,
    sequences: &[Vec<usize>],
    policy: TimingPolicy,
) -> Result<Timetable, SequenceError> {
    validate_sequences(instance, sequences)?;
    let mut builder = TimetableBuilder::new(instance, policy);
    let mut next = vec![0usize; sequences.len()];
    loop {
        let mut best: Option<Placement> = None;
        let mut best_flight = 0;
        for (runway, sequence) in sequences.iter().enumerate() {
            if let Some(&flight) = sequence.get(next[runway]) {
                let p = builder.earliest(flight, runway);
                if best.is_none_or(|b| p.time_s < b.time_s - TIME_EPS) {
                    best = Some(p);
                    best_flight = flight;
                }
            }
        }
        let Some(placement) = best else { break };
        builder.commit(best_flight, placement);
        next[placement.runway] += 1;
    }
    Ok(builder.finish())
}

fn validate_sequences(instance: &Instance, sequences: &[Vec<usize>]) -> Result<(), SequenceError> {
    if sequences.len() != instance.runways().len() {
        return Err(SequenceError::RunwayCount {
            given: sequences.len(),
            expected: instance.runways().len(),
        });
    }
    let mut seen = vec![false; instance.flights().len()];
    for (runway, sequence) in sequences.iter().enumerate() {
        for &flight in sequence {
            let Some(f) = instance.flights().get(flight) else {
                return Err(SequenceError::UnknownFlight(flight));
            };
            if std::mem::replace(&mut seen[flight], true) {
                return Err(SequenceError::Duplicate(f.id.clone()));
            }
            if !instance.runways()[runway].takes(f.operation) {
                return Err(SequenceError::RunwayRule {
                    flight: f.id.clone(),
                    runway: instance.runways()[runway].id.clone(),
                });
            }
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(SequenceError::Missing(
            instance.flights()[missing].id.clone(),
        ));
    }
    Ok(())
}

impl fmt::Display for TimingPolicy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TimingPolicy::Earliest => "earliest",
            TimingPolicy::NotBeforeTarget => "not-before-target",
        })
    }
}
