//! The independent separation checker: takes *any* schedule — built by rosa or read from a
//! file — and lists every rule it breaks. It shares no code with the timetabler beyond the
//! separation tables, so one catches the other's mistakes.
//!
//! Rules: each flight scheduled exactly once, on an existing runway that takes its
//! operation, at a finite time inside `[ready, due]`; positions on a runway unique and in
//! time order; runway occupancy between every earlier and later operation on a runway; and
//! the separation between every pair of operations on the same or dependent runways in the
//! order they actually happen (on different runways a tie may go either way). Frozen
//! operations from earlier windows count as operations too; they are fixed in time, so a
//! flight may come before one on its runway if both gaps and the occupancy hold.

use std::fmt;

use crate::model::{Instance, OpRef, Schedule, Seconds};
use crate::timetable::TIME_EPS;

/// One broken rule, with the names needed to act on it.
#[derive(Debug, Clone, PartialEq)]
pub enum Violation {
    UnknownFlight {
        slot: usize,
        flight: usize,
    },
    UnknownRunway {
        flight: String,
        runway: usize,
    },
    Missing {
        flight: String,
    },
    Duplicate {
        flight: String,
    },
    RunwayRule {
        flight: String,
        runway: String,
    },
    NonFiniteTime {
        flight: String,
    },
    BeforeReady {
        flight: String,
        time_s: Seconds,
        ready_s: Seconds,
    },
    AfterDue {
        flight: String,
        time_s: Seconds,
        due_s: Seconds,
    },
    PositionClash {
        runway: String,
        position: usize,
        flights: (String, String),
    },
    OutOfOrder {
        runway: String,
        earlier: String,
        later: String,
    },
    Separation {
        leader: String,
        follower: String,
        required_s: Seconds,
        actual_s: Seconds,
    },
    Occupancy {
        leader: String,
        follower: String,
        required_s: Seconds,
        actual_s: Seconds,
    },
    /// The flight uses its runway while it is closed.
    Closed {
        flight: String,
        runway: String,
        time_s: Seconds,
        from_s: Seconds,
        until_s: Seconds,
    },
}

impl Violation {
    /// The (leader, follower) pair of a gap violation.
    pub fn pair(&self) -> Option<(&str, &str)> {
        match self {
            Violation::Separation {
                leader, follower, ..
            }
            | Violation::Occupancy {
                leader, follower, ..
            } => Some((leader, follower)),
            _ => None,
        }
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Violation::UnknownFlight { slot, flight } => write!(
                f,
                "slot {slot}: flight index {flight} is not in the instance"
            ),
            Violation::UnknownRunway { flight, runway } => write!(
                f,
                "flight {flight}: runway index {runway} is not in the instance"
            ),
            Violation::Missing { flight } => write!(f, "flight {flight} is not scheduled"),
            Violation::Duplicate { flight } => {
                write!(f, "flight {flight} is scheduled more than once")
            }
            Violation::RunwayRule { flight, runway } => write!(
                f,
                "flight {flight}: runway {runway} does not take its operation"
            ),
            Violation::NonFiniteTime { flight } => {
                write!(f, "flight {flight}: start time is not a finite number")
            }
            Violation::Closed {
                flight,
                runway,
                time_s,
                from_s,
                until_s,
            } => write!(
                f,
                "flight {flight} uses runway {runway} at {time_s:.1} s, while it is closed \
                 from {from_s:.1} s until {until_s:.1} s"
            ),
            Violation::BeforeReady {
                flight,
                time_s,
                ready_s,
            } => {
                write!(
                    f,
                    "flight {flight} starts at {time_s:.1} s, before its ready time {ready_s:.1} s"
                )
            }
            Violation::AfterDue {
                flight,
                time_s,
                due_s,
            } => {
                write!(
                    f,
                    "flight {flight} starts at {time_s:.1} s, after its due time {due_s:.1} s"
                )
            }
            Violation::PositionClash {
                runway,
                position,
                flights,
            } => write!(
                f,
                "runway {runway}: flights {} and {} share position {}",
                flights.0,
                flights.1,
                position + 1
            ),
            Violation::OutOfOrder {
                runway,
                earlier,
                later,
            } => write!(
                f,
                "runway {runway}: flight {later} is sequenced after {earlier} but starts before it"
            ),
            Violation::Separation {
                leader,
                follower,
                required_s,
                actual_s,
            } => write!(
                f,
                "{leader} → {follower}: separation {required_s:.1} s required, {actual_s:.1} s given"
            ),
            Violation::Occupancy {
                leader,
                follower,
                required_s,
                actual_s,
            } => write!(
                f,
                "{leader} → {follower}: runway occupied for {required_s:.1} s, follower starts {actual_s:.1} s after"
            ),
        }
    }
}

/// One operation as the checker sees it.
struct Op {
    name: String,
    view: OpRef,
    time_s: Seconds,
    occupancy_s: Seconds,
    /// (0, n) for frozen operations, (1, position) for flights: flights are checked in
    /// sequence order, frozen ones against flights in time order.
    rank: (u8, usize),
}

/// Lists every violation of the instance's rules in the schedule (empty = safe).
pub fn check(instance: &Instance, schedule: &Schedule) -> Vec<Violation> {
    let mut violations = Vec::new();
    let mut count = vec![0usize; instance.flights().len()];
    let mut ops: Vec<Op> = Vec::new();

    for (n, op) in instance.frozen().iter().enumerate() {
        ops.push(Op {
            name: format!("frozen {}", op.id),
            view: instance.frozen_ref(op),
            time_s: op.time_s,
            occupancy_s: op.occupancy_s,
            rank: (0, n),
        });
    }
    for (n, slot) in schedule.slots.iter().enumerate() {
        let Some(flight) = instance.flights().get(slot.flight) else {
            violations.push(Violation::UnknownFlight {
                slot: n,
                flight: slot.flight,
            });
            continue;
        };
        let name = flight.id.clone();
        count[slot.flight] += 1;
        if count[slot.flight] == 2 {
            violations.push(Violation::Duplicate {
                flight: name.clone(),
            });
        }
        let Some(runway) = instance.runways().get(slot.runway) else {
            violations.push(Violation::UnknownRunway {
                flight: name,
                runway: slot.runway,
            });
            continue;
        };
        if !runway.takes(flight.operation) {
            violations.push(Violation::RunwayRule {
                flight: name.clone(),
                runway: runway.id.clone(),
            });
        }
        if !slot.time_s.is_finite() {
            violations.push(Violation::NonFiniteTime { flight: name });
            continue;
        }
        if slot.time_s < flight.ready_s - TIME_EPS {
            violations.push(Violation::BeforeReady {
                flight: name.clone(),
                time_s: slot.time_s,
                ready_s: flight.ready_s,
            });
        }
        if slot.time_s > flight.due_s + TIME_EPS {
            violations.push(Violation::AfterDue {
                flight: name.clone(),
                time_s: slot.time_s,
                due_s: flight.due_s,
            });
        }
        let occupancy_s = instance.occupancy_s()[slot.flight];
        for c in instance.closures_on(slot.runway) {
            if c.blocks(slot.time_s, occupancy_s) {
                violations.push(Violation::Closed {
                    flight: name.clone(),
                    runway: runway.id.clone(),
                    time_s: slot.time_s,
                    from_s: c.from_s,
                    until_s: c.until_s,
                });
            }
        }
        ops.push(Op {
            name,
            view: OpRef {
                index: slot.flight,
                operation: flight.operation,
                class: flight.wake_class,
                runway: slot.runway,
            },
            time_s: slot.time_s,
            occupancy_s,
            rank: (1, slot.position),
        });
    }
    for (i, c) in count.iter().enumerate() {
        if *c == 0 {
            violations.push(Violation::Missing {
                flight: instance.flights()[i].id.clone(),
            });
        }
    }

    let sep = &instance.separation();
    for (a, x) in ops.iter().enumerate() {
        for y in &ops[a + 1..] {
            if x.rank.0 == 0 && y.rank.0 == 0 {
                continue; // frozen among themselves were checked when they were decided
            }
            if x.view.runway == y.view.runway {
                let runway = &instance.runways()[x.view.runway].id;
                if x.rank == y.rank {
                    violations.push(Violation::PositionClash {
                        runway: runway.clone(),
                        position: x.rank.1,
                        flights: (x.name.clone(), y.name.clone()),
                    });
                    continue;
                }
                // Flights keep their sequence; a frozen operation is fixed in time, so
                // against a flight the earlier one leads (a tie: the frozen one).
                let by_time = x.rank.0 != y.rank.0;
                let x_first = if by_time {
                    x.time_s < y.time_s - TIME_EPS
                        || ((x.time_s - y.time_s).abs() <= TIME_EPS && x.rank.0 == 0)
                } else {
                    x.rank < y.rank
                };
                let (lead, follow) = if x_first { (x, y) } else { (y, x) };
                let actual = follow.time_s - lead.time_s;
                if actual < -TIME_EPS {
                    violations.push(Violation::OutOfOrder {
                        runway: runway.clone(),
                        earlier: lead.name.clone(),
                        later: follow.name.clone(),
                    });
                    continue;
                }
                gap_rule(
                    &mut violations,
                    sep.required_gap(&lead.view, &follow.view),
                    lead,
                    follow,
                    actual,
                );
                if actual < lead.occupancy_s - TIME_EPS {
                    violations.push(Violation::Occupancy {
                        leader: lead.name.clone(),
                        follower: follow.name.clone(),
                        required_s: lead.occupancy_s,
                        actual_s: actual,
                    });
                }
            } else {
                let xy = sep.required_gap(&x.view, &y.view);
                let yx = sep.required_gap(&y.view, &x.view);
                let d = y.time_s - x.time_s;
                if d.abs() <= TIME_EPS {
                    // A tie on different runways is safe if either order is.
                    let ok = |g: Option<f64>| g.is_none_or(|g| g <= TIME_EPS);
                    if !ok(xy) && !ok(yx) {
                        gap_rule(&mut violations, xy, x, y, 0.0);
                    }
                } else if d > 0.0 {
                    gap_rule(&mut violations, xy, x, y, d);
                } else {
                    gap_rule(&mut violations, yx, y, x, -d);
                }
            }
        }
    }
    violations
}

fn gap_rule(
    out: &mut Vec<Violation>,
    required: Option<Seconds>,
    lead: &Op,
    follow: &Op,
    actual: Seconds,
) {
    if let Some(required_s) = required
        && actual < required_s - TIME_EPS
    {
        out.push(Violation::Separation {
            leader: lead.name.clone(),
            follower: follow.name.clone(),
            required_s,
            actual_s: actual,
        });
    }
}
