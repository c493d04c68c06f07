//! `rosa run`'s table, and the advice rows it shares with `rosa audit`.

/// The advice rows of the run and audit tables.
pub fn advice_rows(out: &mut String, a: &rosa_stream::advice::AdviceReport) {
    let v = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.0}"));
    let v2 = |x: Option<f64>| x.map_or("—".to_string(), |x| format!("{x:.2}"));
    let mut row = |k: &str, value: String| *out += &format!("{k:<34} {value}\n");
    row(
        "slots planned before their advice",
        format!(
            "{} of {} judged ({} below the minimum lead)",
            a.planned_before_decision, a.judged_slots, a.below_min_lead
        ),
    );
    row(
        "advice lead p5 / p50 / p95",
        format!(
            "{} / {} / {} s",
            v(a.lead_s.p5),
            v(a.lead_s.p50),
            v(a.lead_s.p95)
        ),
    );
    row(
        "wait for first advice p50/p95/max",
        format!(
            "{} / {} / {} s",
            v(a.first_advice_wait_s.p50),
            v(a.first_advice_wait_s.p95),
            v(a.first_advice_wait_s.max)
        ),
    );
    row(
        "revisions (big: runway or over 1 min)",
        format!(
            "{} ({}, {} per flight)",
            a.revisions,
            a.revisions_over_60_s,
            v2(a.big_changes_per_flight)
        ),
    );
    if let Some(by) = &a.big_changes_by_state {
        row(
            "big changes unstable/stable/super",
            format!("{} / {} / {}", by.unstable, by.stable, by.super_stable),
        );
    }
    row(
        "frozen slots changed (unfrozen first)",
        format!("{} ({})", a.frozen_changes, a.unfrozen),
    );
    row(
        "flights never advised",
        format!("{} of {}", a.never_advised, a.flights_announced),
    );
}

/// `rosa run` without `--json`.
pub fn run_table(s: &rosa_nodes::run::RunSummary) -> String {
    let time = |ms: Option<i64>| ms.map_or("—".to_string(), rosa_core::utc::format_utc);
    let budget = match (s.budget.evaluations, s.budget.wall_ms) {
        (Some(e), _) => format!("{e} evaluations per window (reproducible)"),
        (None, Some(ms)) => format!("{ms} ms per window (wall clock)"),
        _ => "none".into(),
    };
    let mut out = String::new();
    let row = |out: &mut String, k: &str, v: String| *out += &format!("{k:<34} {v}\n");
    row(
        &mut out,
        "bus time",
        format!("{} → {}", time(s.bus_start_ms), time(s.bus_end_ms)),
    );
    row(
        &mut out,
        "method / budget",
        format!("{} / {budget}", s.method),
    );
    row(&mut out, "windows decided", s.windows.to_string());
    row(&mut out, "flights advised", s.flights.to_string());
    row(
        &mut out,
        "schedules published",
        s.schedules_published.to_string(),
    );
    advice_rows(&mut out, &s.advice);
    row(
        &mut out,
        "late (could not be served in time)",
        s.late_flights.to_string(),
    );
    row(&mut out, "planned after due time", s.due_missed.to_string());
    row(&mut out, "rejected inputs", s.rejected.to_string());
    row(&mut out, "greedy fallbacks", s.fell_back.to_string());
    row(
        &mut out,
        "makespan gain vs FCFS (mean/window)",
        format!("{:+.2} %", s.makespan_gain_vs_fcfs_pct),
    );
    row(
        &mut out,
        "mean planned delay",
        format!(
            "{:.1} s (FCFS {:.1} s)",
            s.mean_delay_s, s.fcfs_mean_delay_s
        ),
    );
    row(
        &mut out,
        "compute per window",
        format!(
            "mean {:.0} ms, max {:.0} ms",
            s.timing.compute_ms_mean, s.timing.compute_ms_max
        ),
    );
    row(
        &mut out,
        "window → publication latency",
        format!(
            "p50 {:.0} ms, p99 {:.0} ms",
            s.timing.latency_ms_p50, s.timing.latency_ms_p99
        ),
    );
    row(&mut out, "deadlines missed", s.deadlines_missed.to_string());
    row(
        &mut out,
        "recording",
        match &s.recording {
            Some(p) => format!("{p} ({} messages)", s.recorded_messages),
            None => "off".into(),
        },
    );
    row(&mut out, "wall time", format!("{:.1} s", s.wall_s));
    out
}
