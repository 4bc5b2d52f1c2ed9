//! A suite's runs tabulated per scene and algorithm: the table printed, the JSON rows and the
//! report page, the same for a run on one machine and for a merge of shards.

use super::Run;
use migu::view::report::{Curves, Report, Row, RunPoint, Table};
use serde::Serialize;

/// The columns of the suite's table (stream calls as `evals`, re-check failures as
/// `recheck`).
pub const COLUMNS: [&str; 9] = [
    "scene",
    "algorithm",
    "ok/runs",
    "median s",
    "worst s",
    "steps",
    "actions",
    "evals",
    "recheck",
];

/// One scene and algorithm, summarised.
#[derive(Debug, Serialize)]
pub struct SceneRow {
    path: String,
    domain: String,
    algorithm: String,
    feasible: bool,
    runs: usize,
    solved: usize,
    recheck_failures: usize,
    median_s: f64,
    max_s: f64,
    /// Median plan length of the solved runs (the domain's actions).
    median_steps: f64,
    /// Median plan length in the TAMP benchmark's own actions (benchmark problems only).
    median_actions: Option<f64>,
    /// Median stream evaluations per run.
    median_stream_calls: f64,
    /// The distinct reasons runs ended without a plan.
    no_plan_reasons: Vec<String>,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Whether a run ended as its scene declares: an infeasible scene is right without a plan.
pub fn is_right(r: &Run) -> bool {
    if r.feasible {
        r.solved
    } else {
        !r.solved && !r.recheck_failure
    }
}

/// The tabulation of `runs` (in run-id order).
pub struct Tabulated {
    /// The table as printed.
    pub text: String,
    /// The rows as JSON writes them.
    pub rows: Vec<SceneRow>,
    /// The rows as the report page shows them (the link to a view added by the caller).
    pub page_rows: Vec<(Row, String, String)>,
    /// Every run as the report's plots take it.
    pub points: Vec<RunPoint>,
    /// Whether every run ended as its scene declares.
    pub all_right: bool,
}

/// Groups `runs` by scene and algorithm, in order of first appearance.
pub fn tabulate(runs: &[Run]) -> Tabulated {
    let c = COLUMNS;
    let mut text = format!(
        "{:<42} {:<11} {:>8} {:>9} {:>8} {:>6} {:>7} {:>7} {:>8}\n",
        c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]
    );
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in runs {
        if !keys.contains(&(r.scene.as_str(), r.algorithm.as_str())) {
            keys.push((r.scene.as_str(), r.algorithm.as_str()));
        }
    }
    let (mut rows, mut page_rows, mut points) = (Vec::new(), Vec::new(), Vec::new());
    let mut all_right = true;
    for (scene, algorithm) in keys {
        let mine: Vec<&Run> = runs
            .iter()
            .filter(|r| r.scene == scene && r.algorithm == algorithm)
            .collect();
        let first = mine[0];
        let right = mine.iter().filter(|r| is_right(r)).count();
        all_right &= right == mine.len();
        let failures = mine.iter().filter(|r| r.recheck_failure).count();
        let file_name = std::path::Path::new(scene)
            .file_name()
            .map_or(scene.to_string(), |f| f.to_string_lossy().into_owned());
        points.extend(mine.iter().map(|r| RunPoint {
            group: file_name.clone(),
            series: algorithm.to_string(),
            seconds: r.seconds,
            right: is_right(r),
        }));
        let times: Vec<f64> = mine.iter().map(|r| r.seconds).collect();
        let mut reasons: Vec<String> = mine.iter().filter_map(|r| r.reason.clone()).collect();
        reasons.sort();
        reasons.dedup();
        let solved: Vec<&&Run> = mine.iter().filter(|r| r.solved).collect();
        let actions: Vec<f64> = solved
            .iter()
            .filter_map(|r| r.actions)
            .map(|n| n as f64)
            .collect();
        let row = SceneRow {
            path: scene.to_string(),
            domain: first.domain.clone(),
            algorithm: algorithm.to_string(),
            feasible: first.feasible,
            runs: mine.len(),
            solved: right,
            recheck_failures: failures,
            median_s: median(times.clone()),
            max_s: times.iter().copied().fold(0.0, f64::max),
            median_steps: median(solved.iter().map(|r| r.steps as f64).collect()),
            median_actions: mine
                .iter()
                .any(|r| r.actions.is_some())
                .then(|| median(actions.clone())),
            median_stream_calls: median(mine.iter().map(|r| r.evaluations as f64).collect()),
            no_plan_reasons: reasons,
        };
        let cells = vec![
            file_name,
            algorithm.to_string(),
            format!("{}/{}", row.solved, row.runs),
            format!("{:.3}", row.median_s),
            format!("{:.3}", row.max_s),
            row.median_steps.to_string(),
            if actions.is_empty() {
                "-".to_string()
            } else {
                median(actions).to_string()
            },
            row.median_stream_calls.to_string(),
            failures.to_string(),
        ];
        text.push_str(&format!(
            "{:<42} {:<11} {:>8} {:>9} {:>8} {:>6} {:>7} {:>7} {:>8}\n",
            cells[0],
            cells[1],
            cells[2],
            cells[3],
            cells[4],
            cells[5],
            cells[6],
            cells[7],
            cells[8]
        ));
        page_rows.push((
            Row {
                cells,
                link: None,
                failed: right != mine.len(),
            },
            scene.to_string(),
            algorithm.to_string(),
        ));
        rows.push(row);
    }
    Tabulated {
        text,
        rows,
        page_rows,
        points,
        all_right,
    }
}

/// The report page of a tabulated suite.
pub fn page(title: String, meta: String, t: Tabulated, rows: Vec<Row>) -> Report {
    Report {
        title,
        meta,
        group_name: "scene".into(),
        runs: t.points,
        curves: Curves::BySeries,
        tables: vec![Table {
            caption: "Scenes".into(),
            header: COLUMNS.map(String::from).to_vec(),
            rows,
        }],
    }
}
