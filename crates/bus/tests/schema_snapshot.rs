//! The layout of every bus message type — field order and types, enum variants: what
//! bincode's bytes depend on — traced through serde and compared with the snapshot of the
//! schema version this build writes. A change to any type fails here until the version is
//! bumped, the old layouts frozen in `crates/bus/src/legacy.rs` (with the changed types'
//! `LAYOUT_SINCE`) and the new snapshot written:
//! `ROSA_WRITE_SCHEMA_SNAPSHOT=1 cargo test -p rosa-bus --test schema_snapshot`.
//! Without this, a changed type would misread every older recording of it.

use std::path::PathBuf;

use rosa_bus::BusMessage;
use rosa_bus::legacy;
use rosa_bus::messages::*;
use serde_reflection::{Registry, Tracer, TracerConfig};

/// The layouts this build reads messages of schema `version` in.
fn traced(version: u16) -> Registry {
    let mut tracer = Tracer::new(TracerConfig::default());
    macro_rules! trace {
        ($($t:ty),* $(,)?) => {
            $(tracer.trace_simple_type::<$t>().unwrap_or_else(|e| {
                panic!("{}: {e}", stringify!($t))
            });)*
        };
    }
    // Types read in their own layout at this version.
    macro_rules! current {
        ($($t:ty),* $(,)?) => {
            $(assert!(<$t as BusMessage>::LAYOUT_SINCE <= version, "{}", stringify!($t));)*
            trace!($($t),*);
        };
    }
    // Enums nested in the messages first: each is traced variant by variant at its root.
    trace!(
        OperationKind,
        rosa_core::settings::DueTerm,
        rosa_core::settings::FcfsTiming,
        rosa_core::problems::runway::Throughput,
    );
    rosa_bus::with_unchanged_message_types!(current);
    assert_eq!(RecommendedSchedule::LAYOUT_SINCE, 4);
    assert_eq!(PlanningWindow::LAYOUT_SINCE, 4);
    assert_eq!(ParetoSet::LAYOUT_SINCE, 3);
    match version {
        4.. => {
            trace!(SlotState, PriorityLevel, DisruptionEvent);
            current!(RecommendedSchedule, ParetoSet, PlanningWindow, Disruption);
        }
        3 => {
            current!(ParetoSet);
            trace!(legacy::RecommendedScheduleV3, legacy::PlanningWindowV3);
        }
        _ => {
            trace!(
                legacy::RecommendedScheduleV2,
                legacy::ParetoSetV2,
                legacy::PlanningWindowV3
            );
        }
    }
    tracer.registry().expect("every type traced completely")
}

fn snapshot_path(version: u16) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("schema/v{version}.json"))
}

#[test]
fn every_readable_version_is_read_in_the_layout_of_its_snapshot() {
    for version in OLDEST_READABLE_SCHEMA..=SCHEMA_VERSION {
        compare_with_snapshot(version);
    }
}

fn compare_with_snapshot(version: u16) {
    let now = serde_json::to_string_pretty(&traced(version)).unwrap() + "\n";
    let path = snapshot_path(version);
    if std::env::var_os("ROSA_WRITE_SCHEMA_SNAPSHOT").is_some() && version == SCHEMA_VERSION {
        std::fs::write(&path, &now).unwrap();
    }
    let Ok(recorded) = std::fs::read_to_string(&path) else {
        panic!(
            "no layout snapshot for schema version {version} ({}): write it with \
             ROSA_WRITE_SCHEMA_SNAPSHOT=1 once the older layouts are frozen in legacy.rs",
            path.display()
        );
    };
    if recorded != now {
        let first = recorded
            .lines()
            .zip(now.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(recorded.lines().count().min(now.lines().count()));
        panic!(
            "the layouts read as schema version {version} differ from its snapshot ({}, from \
             line {}: {:?} now {:?}). A changed message type: bump SCHEMA_VERSION, freeze the \
             old layouts in crates/bus/src/legacy.rs, set the changed types' LAYOUT_SINCE, and \
             write the new version's snapshot with ROSA_WRITE_SCHEMA_SNAPSHOT=1",
            path.display(),
            first + 1,
            recorded.lines().nth(first).unwrap_or(""),
            now.lines().nth(first).unwrap_or(""),
        );
    }
}
