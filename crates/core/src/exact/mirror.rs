//! "Can every flight start by `T`?" as a search for any schedule of the instance mirrored in
//! time about `T`, for the makespan windows the tree and the flow bound leave open.
//!
//! Reading time backwards from `T`, a flight ready at `r` and due at `d` becomes one ready at
//! `T − min(d, T)` and due at `T − r`, and a follower that needed `g` after its leader becomes
//! a leader that its old leader needs `g` after: the same-runway tables are transposed, with
//! each leader's occupancy folded into its rows first (the mirrored occupancies are zero). A
//! schedule of the mirror is a schedule of the instance ending by `T`, time for time, and
//! back. Searched forward, the mirror places the instance's last operations first, where a
//! congested window's makespan is decided, and its due times are tight: the tree's capacity
//! check ([`super::capacity`]) cuts there what the forward search only finds out flights later
//! (IAD scenario 3 seed 5 window 1: no schedule ends by 2 299.1 s, 3.6 M nodes of the mirror;
//! the forward tree cut off there does not settle it in 20 M; the mirror of its 34
//! latest-ready flights alone, which [`super::ends_by`] tries first, in 81 716).
//!
//! The mirror applies where nothing is frozen, the runways do not constrain each other and
//! the flights of one operation and class occupy the runway alike (the class tables then say
//! everything).

use crate::model::{Flight, Instance, Operation, Seconds, SeparationModel, WakeClass, WakeTables};

/// The instance mirrored about `horizon`, or None where the mirror does not apply or some
/// flight cannot start by `horizon` at all.
pub(super) fn mirrored(instance: &Instance, horizon: Seconds) -> Option<Instance> {
    let SeparationModel::Wake {
        tables,
        runways,
        cross,
    } = instance.separation()
    else {
        return None;
    };
    if !instance.nothing_fixed() || !cross.iter().all(|c| c.is_independent()) {
        return None;
    }
    let classes = tables.classes();
    let occupancy = class_occupancy(instance, classes)?;
    let gaps = Operation::ALL.map(|leader| {
        Operation::ALL.map(|follower| {
            // The mirrored leader is the old follower and the other way round.
            (0..classes * classes)
                .map(|cell| {
                    let (lc, fc) = (
                        WakeClass((cell / classes) as u8),
                        WakeClass((cell % classes) as u8),
                    );
                    let old = tables.gap(follower, fc, leader, lc);
                    old.max(occupancy[follower.index()][fc.index()])
                })
                .collect()
        })
    });
    let tables = WakeTables::new(classes, gaps).ok()?;
    let flights: Option<Vec<Flight>> = instance
        .flights()
        .iter()
        .map(|f| {
            let ready = horizon - f.due_s.min(horizon);
            let due = horizon - f.ready_s;
            (ready <= due).then(|| Flight {
                system_arrival_s: ready,
                ready_s: ready,
                target_s: ready,
                due_s: due,
                cost: None,
                ..f.clone()
            })
        })
        .collect();
    Instance::new(
        format!("{} mirrored about {horizon} s", instance.name()),
        instance.classes().clone(),
        instance.runways().to_vec(),
        flights?,
        Vec::new(),
        SeparationModel::Wake {
            tables,
            runways: *runways,
            cross: cross.clone(),
        },
        vec![0.0; instance.flights().len()],
        None,
    )
    .ok()
}

/// Whether [`mirrored`] takes `instance` (at a horizon every flight can keep).
pub(super) fn applies(instance: &Instance) -> bool {
    let latest = instance
        .flights()
        .iter()
        .map(|f| f.ready_s)
        .fold(0.0, f64::max);
    mirrored(instance, latest).is_some()
}

/// Per operation and class, the occupancy its flights share (zero for a class without
/// flights), or None where two flights of one operation and class differ.
fn class_occupancy(instance: &Instance, classes: usize) -> Option<[Vec<Seconds>; 2]> {
    let mut seen: [Vec<Option<Seconds>>; 2] = [vec![None; classes], vec![None; classes]];
    for (f, &rot) in instance.flights().iter().zip(instance.occupancy_s()) {
        let cell = &mut seen[f.operation.index()][f.wake_class.index()];
        match cell {
            Some(known) if *known != rot => return None,
            _ => *cell = Some(rot),
        }
    }
    Some(seen.map(|row| row.into_iter().map(|v| v.unwrap_or(0.0)).collect()))
}
