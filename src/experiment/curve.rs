//! `curve.svg`: mean, median, quartile band and min-max band of the runs' best in
//! population, against generations and against evaluations (thesis Fig. 5.3); and the
//! mean curves of several experiments in one plot, to compare them.

use crate::learn::Learner;
use crate::learn::stats::{self, Summary};
use crate::plot::{self, Band, Chart, PALETTE, Series};

use super::Plan;

/// One generation over all runs: (generation, evaluations, statistics over runs).
type Row = (f64, f64, Summary);

pub fn curve_svg(plan: &Plan, learners: &[Learner]) -> svg::Document {
    let len = learners
        .iter()
        .map(|l| l.history().len())
        .max()
        .unwrap_or(0);
    let mut rows: Vec<Row> = Vec::new();
    for g in 0..len {
        let at_g = || learners.iter().filter_map(|l| l.history().get(g));
        let values: Vec<f64> = at_g()
            .map(|h| h.population_best)
            .filter(|v| v.is_finite())
            .collect();
        let evals = at_g().map(|h| h.evaluations).max().unwrap_or(0);
        if !values.is_empty() {
            rows.push((g as f64, evals as f64, stats::summary(&values)));
        }
    }
    let chart = |x_of: &dyn Fn(&Row) -> f64, x_label: &str| Chart {
        title: format!(
            "{}: best in population over {} runs ({})",
            // The file's name only: a picture carries no path of the machine it was made on.
            std::path::Path::new(&plan.file)
                .file_name()
                .map_or(plan.file.clone(), |n| n.to_string_lossy().into_owned()),
            learners.len(),
            plan.optimizer.name()
        ),
        x_label: x_label.into(),
        y_label: "objective".into(),
        series: vec![
            Series {
                name: "mean".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.mean)).collect(),
                color: PALETTE[0].into(),
            },
            Series {
                name: "median".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.median)).collect(),
                color: PALETTE[1].into(),
            },
        ],
        bands: vec![
            Band {
                name: "quartiles".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.q1, r.2.q3)).collect(),
                color: PALETTE[1].into(),
            },
            Band {
                name: "min-max".into(),
                points: rows.iter().map(|r| (x_of(r), r.2.min, r.2.max)).collect(),
                color: PALETTE[0].into(),
            },
        ],
        ..Chart::default()
    };
    let (w, h) = (760.0, 340.0);
    plot::stack(vec![
        (chart(&|r| r.0, "generation").render(0.0, 0.0, w, h), w, h),
        (chart(&|r| r.1, "evaluations").render(0.0, 0.0, w, h), w, h),
    ])
}

/// Each experiment's mean best in population against evaluations, by name.
pub fn mean_curves_svg(curves: &[(&str, &[(f64, f64)])]) -> svg::Document {
    let chart = Chart {
        title: "mean best in population over runs".into(),
        x_label: "evaluations".into(),
        y_label: "objective".into(),
        series: curves
            .iter()
            .enumerate()
            .map(|(i, (name, points))| Series {
                name: name.to_string(),
                points: points.to_vec(),
                color: PALETTE[i % PALETTE.len()].into(),
            })
            .collect(),
        ..Chart::default()
    };
    let (w, h) = (900.0, 380.0);
    plot::stack(vec![(chart.render(0.0, 0.0, w, h), w, h)])
}
