//! SVG plots of a study (plotters, SVG backend): the normalised Pareto front of each window,
//! the average delay over time per method, and each method's runway Gantt chart.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::model::Operation;
use crate::optimizer::ParetoPoint;
use crate::study::Study;

type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Writes every plot of the study into `dir` (created if missing); returns the files.
pub fn study_plots(study: &Study, dir: &Path) -> PlotResult<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut written = Vec::new();
    let pareto = dir.join("pareto.svg");
    pareto_plot(study, &pareto)?;
    written.push(pareto);
    let delay = dir.join("delay.svg");
    delay_plot(study, &delay)?;
    written.push(delay);
    for m in &study.methods {
        let path = dir.join(format!("gantt-{}.svg", m.method.name()));
        gantt_plot(study, m, &path)?;
        written.push(path);
    }
    Ok(written)
}

type Chart2d<'a> = ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the series legend and writes the file.
fn finish(chart: &mut Chart2d<'_>, root: &DrawingArea<SVGBackend<'_>, Shift>) -> PlotResult<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Objectives normalised to [0, 1] over the set (a flat objective maps to 0).
fn normalised(points: &[ParetoPoint]) -> Vec<(f64, f64, bool)> {
    let range = |f: fn(&ParetoPoint) -> f64| {
        let lo = points.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi - lo)
    };
    let (l1, s1) = range(|p| p.makespan_s);
    let (l2, s2) = range(|p| p.unfairness);
    let scale = |v: f64, lo: f64, span: f64| if span > 0.0 { (v - lo) / span } else { 0.0 };
    points
        .iter()
        .map(|p| {
            (
                scale(p.makespan_s, l1, s1),
                scale(p.unfairness, l2, s2),
                p.recommended,
            )
        })
        .collect()
}

fn pareto_plot(study: &Study, path: &Path) -> PlotResult<()> {
    let root = SVGBackend::new(path, (720, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "SbO Pareto fronts per window, scenario {} (normalised; ring = recommended)",
                study.params.scenario
            ),
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.05f64..1.05f64, -0.05f64..1.05f64)?;
    chart
        .configure_mesh()
        .x_desc("makespan (normalised)")
        .y_desc("unfairness (normalised)")
        .draw()?;
    if let Some(sbo) = study
        .methods
        .iter()
        .find(|m| m.method == crate::solve::Method::Sbo)
    {
        for (k, w) in sbo.windows.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let mut pts = normalised(&w.pareto);
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            chart
                .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), colour))?
                .label(format!(
                    "window {} ({} flights, {} points)",
                    w.index,
                    w.flights,
                    w.pareto.len()
                ))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            chart.draw_series(
                pts.iter()
                    .map(|p| Circle::new((p.0, p.1), 4, colour.filled())),
            )?;
            chart.draw_series(
                pts.iter()
                    .filter(|p| p.2)
                    .map(|p| Circle::new((p.0, p.1), 9, colour.stroke_width(2))),
            )?;
        }
    }
    finish(&mut chart, &root)
}

/// Average simulated delay (mean start − target) of the period's flights per 5-minute bin
/// of target time, per method.
fn delay_plot(study: &Study, path: &Path) -> PlotResult<()> {
    let period = study
        .day
        .flights
        .iter()
        .zip(&study.in_period)
        .filter(|(_, m)| **m)
        .map(|(f, _)| f.target_s)
        .fold(0.0f64, f64::max);
    let bin = 300.0;
    let bins = (period / bin).floor() as usize + 1;
    let mut series = Vec::new();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for m in &study.methods {
        let mut sum = vec![0.0; bins];
        let mut count = vec![0usize; bins];
        for (i, f) in study.day.flights.iter().enumerate() {
            if !study.in_period[i] {
                continue;
            }
            let b = ((f.target_s / bin).floor() as usize).min(bins - 1);
            sum[b] += m.evaluation.mean_delay_s[i];
            count[b] += 1;
        }
        let points: Vec<(f64, f64)> = (0..bins)
            .filter(|&b| count[b] > 0)
            .map(|b| ((b as f64 + 0.5) * bin / 60.0, sum[b] / count[b] as f64))
            .collect();
        for p in &points {
            lo = lo.min(p.1);
            hi = hi.max(p.1);
        }
        series.push((m.method.name(), points));
    }
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Average delay by target time, scenario {} ({} replications)",
                study.params.scenario, study.params.replications
            ),
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..(bins as f64 * bin / 60.0), (lo - 10.0)..(hi + 10.0))?;
    chart
        .configure_mesh()
        .x_desc("minutes into the period (5-minute bins of target time)")
        .y_desc("mean delay, s")
        .draw()?;
    for (k, (name, points)) in series.into_iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        chart.draw_series(points.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
    }
    finish(&mut chart, &root)
}

/// Each runway's planned operations over the period: a bar from start to start + ROT,
/// blue for landings, orange for take-offs.
fn gantt_plot(study: &Study, m: &crate::study::MethodResult, path: &Path) -> PlotResult<()> {
    let day = &study.day;
    let runways = day.runways.len();
    let slots: Vec<_> = m
        .schedule
        .slots
        .iter()
        .filter(|s| study.in_period[s.flight])
        .collect();
    let t0 = slots
        .iter()
        .map(|s| s.time_s)
        .fold(f64::INFINITY, f64::min)
        .min(0.0)
        / 60.0;
    let t1 = slots
        .iter()
        .map(|s| s.time_s + day.occupancy_s[s.flight])
        .fold(0.0f64, f64::max)
        / 60.0;
    let root = SVGBackend::new(path, (1100, 120 + 70 * runways as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Runway schedule, {} (scenario {}; blue = landing, orange = take-off)",
                m.method.name(),
                study.params.scenario
            ),
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1 + 1.0, 0.0..runways as f64)?;
    let names: Vec<String> = day.runways.iter().map(|r| r.id.clone()).collect();
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(runways * 2 + 1)
        .y_label_formatter(&|y| {
            let k = (y - 0.5).round();
            if (y - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
                names[k as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc("minutes")
        .draw()?;
    chart.draw_series(slots.iter().map(|s| {
        let colour = match day.flights[s.flight].operation {
            Operation::Arrival => PALETTE[0],
            Operation::Departure => PALETTE[1],
        };
        let (x0, x1) = (
            s.time_s / 60.0,
            (s.time_s + day.occupancy_s[s.flight].max(5.0)) / 60.0,
        );
        let y = s.runway as f64;
        Rectangle::new([(x0, y + 0.2), (x1, y + 0.8)], colour.filled())
    }))?;
    root.present()?;
    Ok(())
}
