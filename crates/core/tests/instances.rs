//! Instance formats: the shipped OR-Library airland1–8 load and schedule safely at every
//! runway count with a known optimum; malformed airland and rosa JSON files are refused with
//! the file, line or field and the reason.

use std::path::{Path, PathBuf};

use rosa_core::bench::known_optima;
use rosa_core::checker::check;
use rosa_core::io::{Format, load_instance};
use rosa_core::settings::CoreConfig;
use rosa_core::solve::{Method, Objective, Request, solve};

fn airland_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/airland");
    assert!(
        dir.join("README.md").is_file(),
        "the shared airland data is missing at {}",
        dir.display()
    );
    dir
}

fn config() -> CoreConfig {
    CoreConfig::load_sections(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/rosa.toml"))
        .unwrap()
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn airland_instances_schedule_safely_and_never_beat_the_optimum() {
    let dir = airland_dir();
    let optima = known_optima(&std::fs::read_to_string(dir.join("README.md")).unwrap());
    assert_eq!(optima.len(), 8, "airland1–8 in the README table");
    let config = config();
    let mut runs = 0;
    for (name, per_runways) in &optima {
        let max_runways = per_runways.iter().map(|(r, _)| *r).max().unwrap();
        for runways in 1..=max_runways {
            let instance = load_instance(
                &dir.join(format!("{name}.txt")),
                Format::Auto,
                Some(runways),
                &config,
            )
            .unwrap();
            assert_eq!(instance.runways().len(), runways);
            assert_eq!(instance.flights()[0].id, "1");
            let optimum = per_runways
                .iter()
                .find(|(r, _)| *r == runways)
                .map(|(_, v)| *v)
                .unwrap();
            for method in [Method::Fcfs, Method::Greedy] {
                let outcome = solve(
                    &instance,
                    &Request::simple(method, Objective::EtCost),
                    &config,
                )
                .unwrap();
                assert!(
                    check(&instance, &outcome.timetable.schedule).is_empty(),
                    "{name} R={runways} {method:?} failed the checker"
                );
                assert!(
                    outcome.feasible(),
                    "{name} R={runways} {method:?} infeasible"
                );
                let cost = outcome.objectives.et_cost.unwrap();
                assert!(
                    cost >= optimum - 1e-6,
                    "{name} R={runways} {method:?}: cost {cost} below the optimum {optimum}"
                );
                runs += 1;
            }
        }
    }
    assert_eq!(runs, 2 * 25);
}

#[test]
fn airland1_reads_as_published() {
    let instance = load_instance(
        &airland_dir().join("airland1.txt"),
        Format::Airland,
        None,
        &config(),
    )
    .unwrap();
    assert_eq!(instance.flights().len(), 10);
    let f = &instance.flights()[2];
    assert_eq!(
        (f.system_arrival_s, f.ready_s, f.target_s, f.due_s),
        (14.0, 89.0, 98.0, 510.0)
    );
    assert_eq!(f.cost.unwrap().late, 30.0);
    let view = |i| instance.op_ref(i, 0);
    assert_eq!(
        instance.separation().required_gap(&view(0), &view(1)),
        Some(3.0)
    );
    assert_eq!(
        instance.separation().required_gap(&view(2), &view(3)),
        Some(8.0)
    );
    // Beasley's convention: no separation across runways.
    let two = load_instance(
        &airland_dir().join("airland1.txt"),
        Format::Airland,
        Some(2),
        &config(),
    )
    .unwrap();
    assert_eq!(
        two.separation()
            .required_gap(&two.op_ref(0, 0), &two.op_ref(1, 1)),
        None
    );
}

fn airland_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = write(&dir, "bad.txt", text);
    let err = load_instance(&path, Format::Airland, None, &config())
        .expect_err("must be refused")
        .to_string();
    assert!(err.contains("bad.txt"), "no file name in {err}");
    err
}

const TWO_PLANES: &str = "2 0\n1 10 20 30 1 1\n99999 5\n2 15 25 35 1 1\n5 99999\n";

#[test]
fn malformed_airland_files_are_refused() {
    let e = airland_error("2 0\n1 10 20 30 1 1\n99999 5\n2 15 25 35 1 1\n5\n");
    assert!(
        e.contains("bad.txt:5")
            && e.contains("plane 2, separation before plane 2")
            && e.contains("ends"),
        "{e}"
    );
    let e = airland_error(&format!("{TWO_PLANES}7\n"));
    assert!(
        e.contains("bad.txt:6") && e.contains("unexpected `7`"),
        "{e}"
    );
    let e = airland_error("2 0\n1 10 twenty 30 1 1\n99999 5\n2 15 25 35 1 1\n5 99999\n");
    assert!(
        e.contains("bad.txt:2") && e.contains("plane 1, target") && e.contains("`twenty`"),
        "{e}"
    );
    let e = airland_error("2 0\n1 40 20 30 1 1\n99999 5\n2 15 25 35 1 1\n5 99999\n");
    assert!(
        e.contains("bad.txt:2") && e.contains("earliest 40 is after latest 30"),
        "{e}"
    );
    let e = airland_error("2 0\n1 10 20 NaN 1 1\n99999 5\n2 15 25 35 1 1\n5 99999\n");
    assert!(e.contains("plane 1, latest") && e.contains("finite"), "{e}");
    let e = airland_error("2 0\n1 10 20 30 1 1\n99999 -5\n2 15 25 35 1 1\n5 99999\n");
    assert!(e.contains("bad.txt:3") && e.contains("≥ 0"), "{e}");
    let e = airland_error("");
    assert!(e.contains("number of planes"), "{e}");
    // A header announcing far more planes than the file holds: an error, not an allocation.
    let e = airland_error("100000 0\n1 10 20 30 1 1\n");
    assert!(
        e.contains("bad.txt:2") && e.contains("plane 1, separation before plane 1"),
        "{e}"
    );
}

fn rosa_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = write(&dir, "bad.json", text);
    let err = load_instance(&path, Format::Auto, None, &config())
        .expect_err("must be refused")
        .to_string();
    assert!(err.contains("bad.json"), "no file name in {err}");
    err
}

fn iad_instance(flights: &str) -> String {
    format!(
        r#"{{"rosa_instance": 1, "airport": "iad",
  "runways": [{{"id": "19C", "operations": ["arrival"]}}, {{"id": "30", "operations": ["departure"]}}],
  "flights": [
{flights}
  ]}}"#
    )
}

#[test]
fn rosa_instances_load_with_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let text = iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "H", "target_s": 100},
    {"id": "D1", "operation": "departure", "wake_class": "S", "ready_s": 50, "target_s": 90, "due_s": 200}"#,
    );
    let instance = load_instance(
        &write(&dir, "ok.json", &text),
        Format::Auto,
        None,
        &config(),
    )
    .unwrap();
    let a1 = &instance.flights()[0];
    assert_eq!(
        (a1.ready_s, a1.target_s, a1.due_s, a1.system_arrival_s),
        (100.0, 100.0, 700.0, 100.0)
    );
    assert_eq!(instance.occupancy_s(), vec![40.0, 30.0]);
    assert_eq!(instance.name(), "ok");
}

#[test]
fn malformed_rosa_instances_are_refused() {
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "X", "target_s": 100}"#,
    ));
    assert!(
        e.contains("bad.json:4") && e.contains("unknown wake class \"X\""),
        "{e}"
    );
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "H", "target_s": 100},
    {"id": "A1", "operation": "arrival", "wake_class": "L", "target_s": 200}"#,
    ));
    assert!(e.contains("duplicated flight id"), "{e}");
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "H", "target_s": 100, "ready_s": 900}"#,
    ));
    assert!(e.contains("ready time 900 is after due time 700"), "{e}");
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "H", "target_s": NaN}"#,
    ));
    assert!(e.contains("bad.json:4"), "{e}");
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "H", "target_s": "soon"}"#,
    ));
    assert!(
        e.contains("bad.json:4") && e.contains("expected f64"),
        "{e}"
    );
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "arrival", "wake_class": "H", "target": 100}"#,
    ));
    assert!(e.contains("unknown field `target`"), "{e}");
    let e = rosa_error(&iad_instance(
        r#"    {"id": "A1", "operation": "hover", "wake_class": "H", "target_s": 100}"#,
    ));
    assert!(
        e.contains("flights[0] (id A1).operation") && e.contains("hover"),
        "{e}"
    );
    // A flight no runway can take.
    let e = rosa_error(
        r#"{"rosa_instance": 1, "airport": "iad", "runways": [{"id": "19C", "operations": ["arrival"]}],
  "flights": [{"id": "D1", "operation": "departure", "wake_class": "L", "target_s": 100}]}"#,
    );
    assert!(
        e.contains("flight D1") && e.contains("no runway takes departures"),
        "{e}"
    );
    // An unknown runway, and a runway asked for an operation it does not take.
    let e = rosa_error(
        r#"{"rosa_instance": 1, "airport": "iad", "runways": [{"id": "28", "operations": ["arrival"]}], "flights": []}"#,
    );
    assert!(e.contains("unknown runway \"28\""), "{e}");
    // IAD's 30 takes both; an airport file beside the instance where it takes departures only.
    let dir = tempfile::tempdir().unwrap();
    let iad = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/airports/iad.toml"),
    )
    .unwrap();
    let restricted = iad.replacen(
        "operations = [[\"arrival\", \"departure\"], [\"arrival\", \"departure\"]]\n\n# How",
        "operations = [[\"arrival\", \"departure\"], [\"departure\"]]\n\n# How",
        1,
    );
    assert_ne!(restricted, iad);
    // (Its configurations landing on 30 go too.)
    let restricted = restricted.replace("arrival_runways = [\"30\"]", "arrival_runways = [\"12\"]");
    write(&dir, "restricted.toml", &restricted);
    let path = write(
        &dir,
        "bad.json",
        r#"{"rosa_instance": 1, "airport": "restricted.toml", "runways": [{"id": "30", "operations": ["arrival"]}], "flights": []}"#,
    );
    let e = load_instance(&path, Format::Auto, None, &config())
        .expect_err("must be refused")
        .to_string();
    assert!(e.contains("runway 30 does not take"), "{e}");
    let e = rosa_error(r#"{"rosa_instance": 2, "airport": "iad", "runways": [], "flights": []}"#);
    assert!(e.contains("format version 1"), "{e}");
    let e = rosa_error(
        r#"{"rosa_instance": 1, "runways": [{"id": "1", "operations": ["arrival"]}], "flights": []}"#,
    );
    assert!(e.contains("`airport`"), "{e}");
    let e = rosa_error(
        r#"{"rosa_instance": 1, "runways": [{"id": "1", "operations": ["arrival"]}], "separation_s": [[0, 1]],
  "flights": [{"id": "a", "operation": "arrival", "target_s": 1}, {"id": "b", "operation": "arrival", "target_s": 2}]}"#,
    );
    assert!(e.contains("2×2 matrix"), "{e}");
}

#[test]
fn inline_separation_instances_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"{"rosa_instance": 1, "runways": [{"id": "1", "operations": ["arrival"]}],
  "separation_s": [[0, 90], [30, 0]],
  "flights": [{"id": "a", "operation": "arrival", "target_s": 0}, {"id": "b", "operation": "arrival", "target_s": 10, "ready_s": 0}]}"#;
    let instance = load_instance(
        &write(&dir, "inline.json", text),
        Format::Rosa,
        None,
        &config(),
    )
    .unwrap();
    let outcome = solve(
        &instance,
        &Request::simple(Method::Fcfs, Objective::Makespan),
        &config(),
    )
    .unwrap();
    // FCFS by system arrival (= ready): a (0) then b (0, tie by index): b waits 90 s.
    let times: Vec<f64> = outcome
        .timetable
        .schedule
        .slots
        .iter()
        .map(|s| s.time_s)
        .collect();
    assert_eq!(times, vec![0.0, 90.0]);
    assert_eq!(outcome.objectives.makespan_s, 90.0);
}
