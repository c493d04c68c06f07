//! A generated morning with one disruption of each kind, through the real binary: the day
//! file carries them, the run answers each at once, and the recording itself shows it —
//! the closure's flights re-advised after the minimum lead and never on the closed runway
//! while it is closed, frozen slots changed only after a window unfroze them with a reason,
//! the go-around back in the sequence after its circuit, the priority flight first — and the
//! audit verifies and re-decides every window bit for bit.

mod common;
use common::*;

use std::collections::HashMap;

use serde_json::Value;

const DISRUPTIONS: &str = r#"
[[closure]]
runway = "01R"
from = "08:10"
until = "08:30"
announced = 2
reason = "debris"

[[go_around]]
near = "08:40"

[[not_ready]]
near = "08:20"
late = 6
announced = 4

[[priority]]
near = "08:25"
operation = "arrival"
level = "emergency"
announced = 10

[[reversal]]
configuration = "north"
at = "08:50"
announced = 5
"#;

fn messages(path: &str) -> Vec<(String, Value)> {
    let o = rosa(&["export", path, "--format", "jsonl"]);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).unwrap();
            let topic = v["topic"].as_str().unwrap().rsplit("iad/").next().unwrap();
            (topic.to_owned(), v["message"].clone())
        })
        .collect()
}

#[test]
fn a_disrupted_morning_is_answered_at_once_and_audits_clean() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("disruptions.toml");
    std::fs::write(&spec, DISRUPTIONS).unwrap();
    let day = dir.path().join("day.mcap");
    let day = day.to_str().unwrap();
    let o = rosa(&[
        "generate",
        "day",
        "--date",
        "2026-12-14",
        "--disruptions",
        spec.to_str().unwrap(),
        "--out",
        day,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("and 5 disruptions"), "{}", stderr(&o));
    // 06:42 to 09:12 local.
    let out = dir.path().join("run.mcap");
    let run = out.to_str().unwrap();
    let o = rosa(&[
        "run",
        "--replay",
        day,
        "--max",
        "--until",
        "9000",
        "--budget-evals",
        "300",
        "--record",
        run,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = json(&o);
    assert_eq!(summary["horizon"]["disruptions"], 4, "{summary}");
    assert_eq!(summary["horizon"]["rejected"], 0);

    let recorded = messages(run);
    let of = |topic: &'static str| {
        recorded
            .iter()
            .filter(move |(t, _)| t == topic)
            .map(|(_, m)| m)
    };
    let disruptions: Vec<&Value> = of("disruptions").collect();
    assert_eq!(disruptions.len(), 4, "recorded as they came");
    assert_eq!(of("runway-config").count(), 1);
    let windows: HashMap<i64, &Value> = of("horizon/window")
        .map(|w| (w["index"].as_i64().unwrap(), w))
        .collect();
    let decisions: HashMap<i64, &Value> = of("schedule/recommended")
        .map(|r| (r["window_index"].as_i64().unwrap(), r))
        .collect();
    let slot_of = |r: &Value, id: &str| -> Option<Value> {
        r["slots"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["flight_id"] == id)
            .cloned()
    };

    // The closure: an epoch of its own when it is announced, the closed runway in every
    // window it overlaps (as 19L, the end in use), and never used while closed.
    let closure = disruptions.iter().find(|d| d["id"] == "closure-1").unwrap();
    let c = &closure["event"]["runway-closure"];
    let (from, until) = (
        c["from_ms"].as_i64().unwrap(),
        c["until_ms"].as_i64().unwrap(),
    );
    let answer = windows
        .values()
        .find(|w| {
            w["trigger"]
                .as_str()
                .unwrap()
                .starts_with("disruption closure-1")
        })
        .expect("a window for the closure");
    assert_eq!(
        answer["header"]["bus_time_ms"],
        closure["header"]["bus_time_ms"]
    );
    let mut closed_windows = 0;
    for (i, w) in &windows {
        if w["closures"].as_array().unwrap().is_empty() {
            continue;
        }
        closed_windows += 1;
        assert!(
            w["closures"]
                .as_array()
                .unwrap()
                .iter()
                .all(|c| c["runway"] == "19L")
        );
        for s in decisions[i]["slots"].as_array().unwrap() {
            let t = s["time_ms"].as_i64().unwrap();
            assert!(
                !(s["runway"] == "19L" && (from..until).contains(&t)),
                "window {i}: {s} while 19L is closed"
            );
        }
    }
    assert!(closed_windows > 3);

    // Every unfrozen flight is re-advised in that very window, after the minimum lead; and
    // frozen slots change only after such an entry.
    let mut frozen: HashMap<String, Value> = HashMap::new();
    let mut unfrozen_reasons = Vec::new();
    let mut order: Vec<i64> = windows.keys().copied().collect();
    order.sort();
    for i in order {
        let (w, r) = (windows[&i], decisions[&i]);
        let epoch = w["start_ms"].as_i64().unwrap();
        for u in w["unfrozen"].as_array().unwrap() {
            let id = u["flight_id"].as_str().unwrap();
            assert!(
                frozen.remove(id).is_some(),
                "window {i}: {id} was not frozen"
            );
            unfrozen_reasons.push(u["reason"].as_str().unwrap().to_owned());
            let s = slot_of(r, id).unwrap_or_else(|| panic!("window {i}: {id} not re-advised"));
            let lead = w["min_lead"][format!("{}_ms", s["operation"].as_str().unwrap())]
                .as_i64()
                .unwrap();
            assert!(s["time_ms"].as_i64().unwrap() >= epoch + lead, "{s}");
        }
        for z in w["frozen"].as_array().unwrap() {
            let id = z["flight_id"].as_str().unwrap().to_owned();
            let key = serde_json::json!([z["runway"], z["time_ms"]]);
            if let Some(before) = frozen.insert(id.clone(), key.clone()) {
                assert_eq!(before, key, "window {i}: frozen {id} moved");
            }
        }
        for s in r["slots"].as_array().unwrap() {
            let id = s["flight_id"].as_str().unwrap();
            assert!(
                !frozen.contains_key(id),
                "window {i}: frozen {id} advised again"
            );
        }
    }
    for why in [
        "runway 01R closed from",
        "go-around at",
        "out of use for its operation",
    ] {
        assert!(
            unfrozen_reasons
                .iter()
                .any(|r| r.starts_with(why) || r.contains(why)),
            "{why}: {unfrozen_reasons:?}"
        );
    }

    // The go-around: planned again no earlier than its circuit after the missed approach.
    let go = disruptions
        .iter()
        .find(|d| d["id"] == "go-around-1")
        .unwrap();
    let (flight, at) = (
        go["event"]["go-around"]["flight_id"].as_str().unwrap(),
        go["event"]["go-around"]["at_ms"].as_i64().unwrap(),
    );
    let replanned: Vec<i64> = decisions
        .values()
        .filter(|r| r["header"]["bus_time_ms"].as_i64().unwrap() >= at)
        .filter_map(|r| slot_of(r, flight))
        .map(|s| s["time_ms"].as_i64().unwrap())
        .collect();
    assert!(!replanned.is_empty());
    assert!(
        replanned.iter().all(|&t| t >= at + 600_000),
        "{replanned:?}"
    );

    // The priority flight: carried by the windows, first on its runway once declared.
    let prio = disruptions
        .iter()
        .find(|d| d["id"] == "priority-1")
        .unwrap();
    let flight = prio["event"]["priority"]["flight_id"].as_str().unwrap();
    let carried: Vec<i64> = windows
        .iter()
        .filter(|(_, w)| {
            w["flights"]
                .as_array()
                .unwrap()
                .iter()
                .any(|f| f["flight_id"] == flight && f["priority"] == "emergency")
        })
        .map(|(i, _)| *i)
        .collect();
    assert!(!carried.is_empty());
    for i in carried {
        let s = slot_of(decisions[&i], flight).unwrap();
        let t = s["time_ms"].as_i64().unwrap();
        assert!(
            decisions[&i]["slots"].as_array().unwrap().iter().all(|o| {
                o["runway"] != s["runway"]
                    || o["operation"] != s["operation"]
                    || o["time_ms"].as_i64().unwrap() >= t
            }),
            "window {i}: an arrival before the priority flight on {}",
            s["runway"]
        );
    }

    // The audit: separations verified, nothing changed a state forbids, every window
    // re-decided bit for bit.
    let o = rosa(&[
        "audit",
        run,
        "--verify",
        "--redecide",
        "--no-kpis",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let audit = json(&o);
    assert_eq!(audit["verified"], true);
    assert_eq!(audit["separation_violations"], 0);
    assert_eq!(audit["redecided_identical"], audit["redecided_total"]);
    let advice = &audit["advice"];
    assert_eq!(advice["frozen_changes"], 0);
    assert!(advice["unfrozen"].as_u64().unwrap() > 0);
    assert_eq!(advice["planned_before_decision"], 0);
    assert_eq!(advice["below_min_lead"], 0);
    // The windows that answered carry the trigger and the unfrozen flights, and the report
    // lists them for a person.
    let answered: Vec<&Value> = audit["windows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| !w["unfrozen"].as_array().unwrap().is_empty())
        .collect();
    assert!(!answered.is_empty());
    let report = dir.path().join("report");
    let o = rosa(&[
        "audit",
        run,
        "--no-kpis",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    assert!(html.contains("id=\"disruptions\""));
    assert!(
        html.contains("disruption closure-1: debris"),
        "the closure's window"
    );
    assert!(
        html.contains("unfrozen from 19L at"),
        "a flight the closure released"
    );
}

fn generated(args: &[&str]) -> (u64, u64, String) {
    let o = rosa(&[&["generate", "day"], args].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stderr(&o);
    let words: Vec<&str> = said.split_whitespace().collect();
    let count = |after: &str| -> u64 {
        let i = words.iter().position(|w| *w == after).unwrap();
        words[i - 1].parse().unwrap()
    };
    (count("arrivals"), count("departures"), said)
}

#[test]
fn the_shipped_disrupted_day_is_what_its_file_generates_and_the_traffic_level_scales_a_day() {
    let dir = tempfile::tempdir().unwrap();
    let again = dir.path().join("again.mcap");
    generated(&[
        "--date",
        "2026-12-14",
        "--seed",
        "1",
        "--disruptions",
        "replay/iad-disruptions.toml",
        "--out",
        again.to_str().unwrap(),
    ]);
    let export = |path: &str| stdout(&rosa(&["export", path, "--format", "jsonl"]));
    assert_eq!(
        export(again.to_str().unwrap()),
        export("replay/iad-day-disrupted.mcap"),
        "replay/iad-day-disrupted.mcap is stale: regenerate it (replay/README.md)"
    );
    // 20 % more traffic: about 20 % more flights (Poisson draws of the scaled rates).
    let out = dir.path().join("day.mcap");
    let out = out.to_str().unwrap();
    let (a1, d1, _) = generated(&["--date", "2027-03-02", "--seed", "2", "--out", out]);
    let (a2, d2, _) = generated(&[
        "--date",
        "2027-03-02",
        "--seed",
        "2",
        "--traffic-level",
        "1.2",
        "--out",
        out,
    ]);
    let ratio = (a2 + d2) as f64 / (a1 + d1) as f64;
    assert!((1.15..1.25).contains(&ratio), "{a1}+{d1} → {a2}+{d2}");
    let said = refused(&[
        "generate",
        "day",
        "--date",
        "2027-03-02",
        "--traffic-level",
        "0",
        "--out",
        out,
    ]);
    assert!(said.contains("traffic level 0"), "{said}");
}

#[test]
fn a_bad_disruptions_file_is_refused_naming_the_entry() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("day.mcap");
    let cases = [
        (
            "[[closure]]\nrunway = \"19C\"\nfrom = \"15:20\"\nuntil = \"15:10\"\n",
            "[[closure]] 1: until 15:10 is not after from 15:20",
        ),
        (
            "[[closure]]\nrunway = \"19X\"\nfrom = \"15:20\"\nuntil = \"15:30\"\n",
            "no runway end 19X",
        ),
        (
            "[[go_around]]\nnear = \"16:00\"\noperation = \"departure\"\n",
            "[[go_around]] 1: a go_around is for an arrival",
        ),
        (
            "[[not_ready]]\nnear = \"16:00\"\n",
            "[[not_ready]] 1: late (minutes) is required",
        ),
        (
            "[[priority]]\nflight = \"A9999\"\nlevel = \"medical\"\n",
            "the day has no flight A9999",
        ),
        (
            "[[reversal]]\nconfiguration = \"east\"\nat = \"20:00\"\n",
            "no runway configuration east",
        ),
        (
            "[[closure]]\nrunway = \"19C\"\nfrom = \"15:20\"\nuntill = \"15:30\"\n",
            "untill",
        ),
    ];
    for (text, why) in cases {
        let spec = dir.path().join("bad.toml");
        std::fs::write(&spec, text).unwrap();
        let said = refused(&[
            "generate",
            "day",
            "--date",
            "2026-12-14",
            "--disruptions",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(said.contains(why), "{why}: {said}");
    }
    assert!(!out.exists(), "nothing written");
    let said = refused(&["bench", "days", "--levels", "0"]);
    assert!(said.contains("--levels: factors > 0"), "{said}");
}
