//! One recorded decision, pinned: window 60 of the shipped day as `rosa run` recorded it
//! (tests/data/golden-window.json, exported with `rosa export --format jsonl`) and the
//! decision it published (golden-decision.json). Deciding the window again must give the
//! same schedule, Pareto set, objectives and statistics, bit for bit: a change of the seeded
//! streams (a `rand` or `rand_chacha` upgrade, a new sampling algorithm) or of the search
//! fails here, before it silently changes what `rosa audit --redecide` finds a year later.
//! A deliberate change of the decision re-pins it: `ROSA_WRITE_GOLDEN=1 cargo test -p
//! rosa-stream --test golden_decision` (say why in the change).

use std::path::Path;

use rosa_bus::messages::{PlanningWindow, RecommendedSchedule};
use rosa_stream::config::RosaConfig;
use rosa_stream::decide::{DecisionContext, decide};
use serde_json::Value;

/// The decision without what is not a function of the window: compute time, whether the
/// deadline was met, and the code version and config digest of the provenance.
fn pinned(decision: &RecommendedSchedule) -> Value {
    let mut v = serde_json::to_value(decision).unwrap();
    v["stats"]["compute_ms"] = Value::Null;
    v["stats"]["deadline_met"] = Value::Null;
    v["provenance"]["code_version"] = Value::Null;
    v["provenance"]["config_digest"] = Value::Null;
    v
}

#[test]
fn a_recorded_decision_is_decided_again_bit_for_bit() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let read = |name: &str| std::fs::read_to_string(data.join(name)).unwrap();
    let window: PlanningWindow = serde_json::from_str(&read("golden-window.json")).unwrap();
    let recorded: RecommendedSchedule =
        serde_json::from_str(&read("golden-decision.json")).unwrap();
    assert_eq!(
        window.budget.evaluations,
        Some(1500),
        "an evaluation budget"
    );
    assert!(recorded.pareto.len() > 2 && !recorded.slots.is_empty());

    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml");
    let config = RosaConfig::load(&shipped).unwrap();
    let airport = config.airport("iad", None).unwrap();
    let again = decide(&window, &DecisionContext::new(config, airport)).unwrap();
    if std::env::var_os("ROSA_WRITE_GOLDEN").is_some() {
        let text = serde_json::to_string_pretty(&again).unwrap() + "\n";
        std::fs::write(data.join("golden-decision.json"), text).unwrap();
        return;
    }
    assert_eq!(
        pinned(&again),
        pinned(&recorded),
        "window {} decided differently",
        window.index
    );
}
