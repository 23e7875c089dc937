//! `curve.svg`: each run's best so far and best in population against evaluations,
//! one colour per run; and over all runs, the mean, median, quartile band and min-max
//! band of the best in population, with the median best so far, against the same
//! evaluations (thesis Fig. 5.3, which counts generations: runs in step spend the
//! same evaluations per generation). Also the mean curves of several experiments in one plot, to
//! compare them. `egc evolve` draws its runs with the same [`runs_chart`].

use crate::learn::Learner;
use crate::learn::stats::{self, Summary};
use crate::plot::{self, Band, Chart, PALETTE, Series, Stroke};

use super::Plan;

/// The size of one panel of `curve.svg`.
pub(crate) const PANEL: (f64, f64) = (760.0, 340.0);

/// One run's learning curves, against evaluations.
pub struct RunCurve {
    /// Its index (its legend entry counts from 1).
    pub run: usize,
    pub best_so_far: Vec<(f64, f64)>,
    /// The best in each generation's population, where the search has one.
    pub population_best: Option<Vec<(f64, f64)>>,
}

/// What the strokes of [`runs_chart`] and [`mean_curves_svg`] mean.
fn strokes(population: bool) -> Vec<(String, Stroke)> {
    let mut keys = vec![("best so far".to_string(), Stroke::Solid)];
    if population {
        keys.push(("best in population".into(), Stroke::Dashed));
    }
    keys
}

/// Every run in its own colour: its best so far solid, its best in population (if it
/// has one) dashed.
pub fn runs_chart(title: String, runs: &[RunCurve]) -> Chart {
    let colors = plot::colors(runs.len());
    let mut series = Vec::new();
    for (r, color) in runs.iter().zip(colors) {
        series.push(Series {
            name: format!("run {}", r.run + 1),
            points: r.best_so_far.clone(),
            color: color.clone(),
            stroke: Stroke::Solid,
        });
        if let Some(points) = &r.population_best {
            series.push(Series {
                name: String::new(),
                points: points.clone(),
                color,
                stroke: Stroke::Dashed,
            });
        }
    }
    Chart {
        title,
        x_label: "evaluations".into(),
        y_label: "objective".into(),
        series,
        strokes: strokes(runs.iter().any(|r| r.population_best.is_some())),
        ..Chart::default()
    }
}

/// A file's name without its directories: a picture carries no path of the machine
/// it was made on.
pub fn file_name(file: &str) -> String {
    std::path::Path::new(file)
        .file_name()
        .map_or(file.to_string(), |n| n.to_string_lossy().into_owned())
}

/// One generation over all runs: the evaluations spent by then (the mean over the
/// runs that reached it: runs in step spend the same), and the statistics over runs of
/// the best in population and of the best so far.
struct Row {
    evaluations: f64,
    population: Summary,
    best_so_far: Summary,
}

pub fn curve_svg(plan: &Plan, learners: &[Learner]) -> svg::Document {
    let name = file_name(&plan.file);
    let optimizer = plan.optimizer.name();
    let curves: Vec<RunCurve> = learners
        .iter()
        .map(|l| {
            let at = |value: fn(&crate::learn::GenerationSummary) -> f64| {
                l.history()
                    .iter()
                    .map(|h| (h.evaluations as f64, value(h)))
                    .collect()
            };
            RunCurve {
                run: l.run(),
                best_so_far: at(|h| h.best),
                population_best: Some(at(|h| h.population_best)),
            }
        })
        .collect();
    let each = runs_chart(format!("{name}: each run ({optimizer})"), &curves);

    let len = learners
        .iter()
        .map(|l| l.history().len())
        .max()
        .unwrap_or(0);
    let mut rows: Vec<Row> = Vec::new();
    for g in 0..len {
        let at_g = || learners.iter().filter_map(|l| l.history().get(g));
        let finite = |v: &f64| v.is_finite();
        let population: Vec<f64> = at_g().map(|h| h.population_best).filter(finite).collect();
        let best: Vec<f64> = at_g().map(|h| h.best).filter(finite).collect();
        let spent: Vec<f64> = at_g().map(|h| h.evaluations as f64).collect();
        if !population.is_empty() {
            rows.push(Row {
                evaluations: spent.iter().sum::<f64>() / spent.len() as f64,
                population: stats::summary(&population),
                best_so_far: stats::summary(&best),
            });
        }
    }
    let line = |name: &str, value: fn(&Row) -> f64, color: &str, stroke| Series {
        name: name.into(),
        points: rows.iter().map(|r| (r.evaluations, value(r))).collect(),
        color: color.into(),
        stroke,
    };
    let band = |name: &str, value: fn(&Row) -> (f64, f64), color: &str| Band {
        name: name.into(),
        points: rows
            .iter()
            .map(|r| {
                let (lo, hi) = value(r);
                (r.evaluations, lo, hi)
            })
            .collect(),
        color: color.into(),
    };
    let over_runs = Chart {
        title: format!("{name}: over {} runs ({optimizer})", learners.len()),
        // The same x axis as the panel above, so that the two read together.
        x_label: "evaluations".into(),
        y_label: "objective".into(),
        series: vec![
            line(
                "median best",
                |r| r.best_so_far.median,
                PALETTE[2],
                Stroke::Solid,
            ),
            line(
                "pop. mean",
                |r| r.population.mean,
                PALETTE[0],
                Stroke::Dashed,
            ),
            line(
                "pop. median",
                |r| r.population.median,
                PALETTE[1],
                Stroke::Dashed,
            ),
        ],
        bands: vec![
            band(
                "pop. quartiles",
                |r| (r.population.q1, r.population.q3),
                PALETTE[1],
            ),
            band(
                "pop. min-max",
                |r| (r.population.min, r.population.max),
                PALETTE[0],
            ),
        ],
        ..Chart::default()
    };
    let mut charts = [each, over_runs];
    let most = learners
        .iter()
        .filter_map(|l| l.history().last())
        .map(|h| h.evaluations as f64)
        .fold(0.0, f64::max);
    if most > 0.0 {
        for c in &mut charts {
            c.x_range = Some((0.0, most));
        }
    }
    panels(&charts)
}

/// Charts one above the other, each a [`PANEL`].
pub fn panels(charts: &[Chart]) -> svg::Document {
    let (w, h) = PANEL;
    plot::stack(
        charts
            .iter()
            .map(|c| (c.render(0.0, 0.0, w, h), w, h))
            .collect(),
    )
}

/// An experiment's mean curves over its runs, against evaluations, for `compare`.
pub struct MeanCurves<'a> {
    pub name: &'a str,
    pub best_so_far: &'a [(f64, f64)],
    /// None for an evolution: it keeps its runs' best so far only.
    pub population_best: Option<&'a [(f64, f64)]>,
}

/// Each experiment in its own colour: its mean best so far solid, its mean best in
/// population (where it has one) dashed.
pub fn mean_curves_svg(curves: &[MeanCurves]) -> svg::Document {
    let colors = plot::colors(curves.len());
    let mut series = Vec::new();
    for (c, color) in curves.iter().zip(colors) {
        series.push(Series {
            name: c.name.to_string(),
            points: c.best_so_far.to_vec(),
            color: color.clone(),
            stroke: Stroke::Solid,
        });
        if let Some(points) = c.population_best {
            series.push(Series {
                name: String::new(),
                points: points.to_vec(),
                color,
                stroke: Stroke::Dashed,
            });
        }
    }
    let chart = Chart {
        title: "mean over each experiment's runs (best so far: over the same runs throughout)"
            .into(),
        x_label: "evaluations".into(),
        y_label: "objective".into(),
        series,
        strokes: strokes(curves.iter().any(|c| c.population_best.is_some())),
        ..Chart::default()
    };
    let (w, h) = (900.0, 380.0);
    plot::stack(vec![(chart.render(0.0, 0.0, w, h), w, h)])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(run: usize, population: bool) -> RunCurve {
        let points = vec![(0.0, run as f64), (10.0, run as f64 + 1.0)];
        RunCurve {
            run,
            best_so_far: points.clone(),
            population_best: population.then_some(points),
        }
    }

    #[test]
    fn every_run_has_its_own_colour_and_a_legend_entry_counted_from_one() {
        for n in [3, 15] {
            let runs: Vec<RunCurve> = (0..n).map(|r| curve(r, true)).collect();
            let chart = runs_chart("t".into(), &runs);
            let solid: Vec<&Series> = chart
                .series
                .iter()
                .filter(|s| s.stroke == Stroke::Solid)
                .collect();
            assert_eq!(solid.len(), n);
            let mut colors: Vec<&str> = solid.iter().map(|s| s.color.as_str()).collect();
            colors.sort();
            colors.dedup();
            assert_eq!(colors.len(), n, "distinct colours");
            assert_eq!(solid[0].name, "run 1");
            assert_eq!(solid[n - 1].name, format!("run {n}"));
            // Each run's best in population: dashed, in its colour, not in the legend.
            for pair in chart.series.chunks(2) {
                assert_eq!(pair[1].stroke, Stroke::Dashed);
                assert_eq!(pair[0].color, pair[1].color);
                assert!(pair[1].name.is_empty());
            }
            let svg = panels(&[chart]).to_string();
            assert!(svg.contains("\nbest so far\n") && svg.contains("\nbest in population\n"));
            assert_eq!(svg.matches(r#"stroke-dasharray="5 3""#).count(), n + 1);
        }
    }

    #[test]
    fn a_search_without_a_population_says_nothing_of_one() {
        let chart = runs_chart("t".into(), &[curve(0, false), curve(1, false)]);
        assert_eq!(chart.series.len(), 2);
        let svg = panels(&[chart]).to_string();
        assert!(!svg.contains("population"), "{svg}");
    }

    #[test]
    fn pictures_name_files_without_their_directories() {
        assert_eq!(file_name("/home/someone/robots/hop.egraph"), "hop.egraph");
        assert_eq!(file_name("hop.egraph"), "hop.egraph");
    }
}
