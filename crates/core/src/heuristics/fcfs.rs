//! FCFS: flights take the runway in first-come-first-served order, each on the runway where
//! it can start first, at its earliest feasible time.

use crate::model::Instance;
use crate::timetable::{Timetable, TimetableBuilder, TimingPolicy};

pub fn fcfs(instance: &Instance, policy: TimingPolicy) -> Timetable {
    let mut builder = TimetableBuilder::new(instance, policy);
    for flight in instance.fcfs_order() {
        let placement = builder.best_runway(flight);
        builder.commit(flight, placement);
    }
    builder.finish()
}
