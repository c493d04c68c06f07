//! Constructive schedulers: first-come-first-served (SPEC §4.1) and the greedy composite
//! dispatching rule (SPEC §4.2). Both place flights through the shared
//! [`TimetableBuilder`](crate::timetable::TimetableBuilder), so their schedules obey the same
//! rules the checker enforces; a flight that cannot meet its due time is reported in the
//! timetable's `late` list.

mod fcfs;
mod greedy;

pub use fcfs::fcfs;
pub use greedy::{greedy, mean_separation};
