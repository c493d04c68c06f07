//! Stability of the advice across re-plans: each flight's previous advice (its anchor) and
//! what the search pays, in seconds of planned delay, for a big change of it — a runway
//! change or a move of more than `max_move_s`, as a controller counts a change worth
//! telling. An unstable flight (far from its slot) changes cheaply, a stable one only for a
//! real gain (hysteresis), a super-stable one only when nothing else serves. Frozen flights
//! are not anchors: the horizon holds them as fixed operations.

pub use crate::model::{AdviceState, Anchor, Anchors, ChangeCosts};
use crate::model::{Instance, Schedule, Seconds};

/// An anchor against an instance's indices: its runway (None: one the instance lacks, so
/// any slot is a change), time and the cost of a big change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    pub runway: Option<usize>,
    pub time_s: Seconds,
    pub cost_s: Seconds,
}

/// Per flight of `instance`, its anchor in `anchors` resolved to the instance's indices.
pub fn resolve(anchors: &Anchors, instance: &Instance) -> Vec<Option<Resolved>> {
    instance
        .flights()
        .iter()
        .map(|f| {
            let a = anchors.get(&f.id)?;
            Some(Resolved {
                runway: instance.runway_index(&a.runway),
                time_s: a.time_s,
                cost_s: anchors.costs().of(a.state),
            })
        })
        .collect()
}

/// Whether a slot on `runway` at `time_s` is a big change of `anchor`.
pub fn is_big_change(
    anchor: &Resolved,
    runway: usize,
    time_s: Seconds,
    max_move_s: Seconds,
) -> bool {
    anchor.runway != Some(runway) || (time_s - anchor.time_s).abs() > max_move_s + 1e-6
}

/// What `schedule`'s big changes of the anchors `resolved` cost, seconds of planned delay.
pub fn change_cost(resolved: &[Option<Resolved>], schedule: &Schedule, max_move_s: Seconds) -> f64 {
    schedule
        .slots
        .iter()
        .filter_map(|s| {
            let a = resolved.get(s.flight).copied().flatten()?;
            is_big_change(&a, s.runway, s.time_s, max_move_s).then_some(a.cost_s)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Slot;

    fn anchor(runway: Option<usize>, time_s: f64, cost_s: f64) -> Option<Resolved> {
        Some(Resolved {
            runway,
            time_s,
            cost_s,
        })
    }

    fn slot(flight: usize, runway: usize, time_s: f64) -> Slot {
        Slot {
            flight,
            runway,
            position: 0,
            time_s,
        }
    }

    #[test]
    fn only_a_runway_change_or_a_move_past_the_bound_costs() {
        let resolved = [
            anchor(Some(0), 100.0, 30.0),
            anchor(Some(1), 200.0, 120.0),
            None,
        ];
        let cost = |slots: Vec<Slot>| change_cost(&resolved, &Schedule { slots }, 60.0);
        // Small moves and unanchored flights are free.
        assert_eq!(
            cost(vec![slot(0, 0, 160.0), slot(1, 1, 141.0), slot(2, 1, 0.0)]),
            0.0
        );
        // A move past the bound, or another runway, costs the state's price.
        assert_eq!(cost(vec![slot(0, 0, 160.5), slot(1, 1, 200.0)]), 30.0);
        assert_eq!(cost(vec![slot(0, 0, 100.0), slot(1, 0, 200.0)]), 120.0);
        // An anchor on a runway the instance lacks is a change wherever the flight goes.
        let gone = [anchor(None, 100.0, 30.0)];
        assert_eq!(
            change_cost(
                &gone,
                &Schedule {
                    slots: vec![slot(0, 0, 100.0)]
                },
                60.0
            ),
            30.0
        );
    }
}
