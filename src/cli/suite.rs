//! `migu suite`: every scene below a folder, several seeds each, tabulated; with `--report`
//! the run as one page with plots, with `--plans` every plan written and viewable.

use super::CliError;
use super::contract::{self, NO_RESULT};
use super::output::{PageArgs, ReportArgs, provenance, relative_link};
use super::plan::{BenchmarkArgs, config, is_benchmark, load_benchmark, refused};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use migu::view::report::{Curves, Report, Row, RunPoint, Table};
use migu_tamp::benchmark::BenchmarkProblem;
use migu_tamp::manipulation::{BaseSampler, PlanningOptions, SceneOutcome, plan_scene};
use migu_tamp::scene::Scene;
use migu_tamp::solver::SolverAlgorithm;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `migu suite`.
#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// Folder searched for scene files (`*.json`) and TAMP-benchmark scenes (`*.xml`, their
    /// PDDL and meshes found beside them), or one such file.
    dir: PathBuf,
    /// Runs per scene (seeds 0..K).
    #[arg(long, default_value_t = 10, value_parser = contract::count)]
    seeds: usize,
    /// Parallel runs (at least 1).
    #[arg(long, default_value_t = 1, value_parser = contract::jobs)]
    jobs: usize,
    /// Time limit per run (s), positive and finite.
    #[arg(long, value_name = "SECONDS", default_value_t = contract::DEFAULT_TIME_LIMIT, value_parser = contract::seconds)]
    time_limit: f64,
    /// The algorithm, or both side by side.
    #[arg(long, value_enum, default_value_t = SuiteAlgorithm::Adaptive)]
    algorithm: SuiteAlgorithm,
    #[command(flatten)]
    report: ReportArgs,
    #[command(flatten)]
    page: PageArgs,
    /// Write every plan found here as JSON (`SCENE-ALGORITHM-sSEED.json`, as `migu plan --out`
    /// writes it), and the view of each scene's seed-0 plan beside it (`.html`), which the
    /// report links to.
    #[arg(long, value_name = "DIR")]
    plans: Option<PathBuf>,
    /// Base-pose candidates in the mobile domain: `irm` or `annulus`.
    #[arg(long, default_value = "irm")]
    base_sampler: BaseSampler,
}

/// The algorithms a suite runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SuiteAlgorithm {
    /// The adaptive solver.
    Adaptive,
    /// The incremental solver.
    Incremental,
    /// Both, side by side.
    Both,
}

#[derive(Debug, Clone, Default, Serialize)]
struct Run {
    solved: bool,
    reason: Option<String>,
    recheck_failure: bool,
    seconds: f64,
    steps: usize,
    /// The plan's length in the TAMP benchmark's own actions (benchmark problems only).
    actions: Option<usize>,
    evaluations: usize,
}

#[derive(Debug, Serialize)]
struct SceneRow {
    path: String,
    domain: String,
    algorithm: SolverAlgorithm,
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

fn scenes_in(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    // One scene file is a suite of one.
    if dir.is_file() {
        out.push(dir.to_path_buf());
        return Ok(());
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<std::io::Result<_>>()?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            scenes_in(&p, out)?;
        } else if p.extension().is_some_and(|e| e == "json") || is_benchmark(&p) {
            out.push(p);
        }
    }
    Ok(())
}

/// The columns of the suite's table (stream calls as `evals`, re-check failures as
/// `recheck`).
const COLUMNS: [&str; 9] = [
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

/// A scene's name in the plans folder: its path below the suite's folder, `/` as `-`, no
/// extension.
fn stem(dir: &Path, scene: &Path) -> String {
    let rel = scene.strip_prefix(dir).unwrap_or(scene).with_extension("");
    let name = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("-");
    if name.is_empty() {
        scene
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
    } else {
        name
    }
}

/// The file name of a run's plan in the plans folder (`.json`; its view `.html`).
fn plan_file(stem: &str, algorithm: SolverAlgorithm, seed: u64) -> String {
    format!("{stem}-{}-s{seed}", format!("{algorithm:?}").to_lowercase())
}

/// Writes a run's plan, and its view for seed 0.
fn save_plan(
    dir: &Path,
    stem: &str,
    name: &str,
    scene: &Scene,
    p: &migu_tamp::manipulation::ScenePlan,
    algorithm: SolverAlgorithm,
    seed: u64,
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::Output {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let file = plan_file(stem, algorithm, seed);
    let json = super::plan::planned_json(name, p, algorithm, seed);
    super::output::write_json(&dir.join(format!("{file}.json")), &json)?;
    if seed == 0 {
        super::view::write_page_of(&json, scene, name, &dir.join(format!("{file}.html")))?;
    }
    Ok(())
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs `migu suite`: exit 0 when every run ended as its scene declares, 1 otherwise.
pub fn suite(a: &SuiteArgs) -> Result<ExitCode, CliError> {
    let algorithms: Vec<SolverAlgorithm> = match a.algorithm {
        SuiteAlgorithm::Both => vec![SolverAlgorithm::Adaptive, SolverAlgorithm::Incremental],
        SuiteAlgorithm::Adaptive => vec![SolverAlgorithm::Adaptive],
        SuiteAlgorithm::Incremental => vec![SolverAlgorithm::Incremental],
    };
    let mut paths = Vec::new();
    scenes_in(&a.dir, &mut paths).map_err(|e| CliError::read(&a.dir, e))?;
    if paths.is_empty() {
        return Err(CliError::invalid(
            a.dir.display(),
            "no scene files (*.json) or TAMP-benchmark scenes (*.xml) in this folder",
        ));
    }
    let mut scenes: Vec<(PathBuf, Scene)> = Vec::new();
    let mut benchmarks: Vec<Option<BenchmarkProblem>> = Vec::new();
    for p in paths {
        if is_benchmark(&p) {
            let b = load_benchmark(&p, &BenchmarkArgs::default(), false)?;
            scenes.push((p, b.scene.clone()));
            benchmarks.push(Some(b));
        } else {
            scenes.push((p.clone(), Scene::load(&p)?));
            benchmarks.push(None);
        }
    }
    let stems: Vec<String> = scenes.iter().map(|(p, _)| stem(&a.dir, p)).collect();
    let jobs: Vec<(usize, SolverAlgorithm, u64)> = (0..scenes.len())
        .flat_map(|i| {
            algorithms
                .iter()
                .flat_map(move |&al| (0..a.seeds as u64).map(move |s| (i, al, s)))
        })
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs)
        .build()?;
    let mut runs: Vec<Result<Run, CliError>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, al, seed)| {
                let t = Instant::now();
                let options = PlanningOptions {
                    base_sampler: a.base_sampler,
                };
                let out = plan_scene(&scenes[i].1, &config(seed, a.time_limit, al), &options);
                // A benchmark plan is also re-checked against the benchmark's PDDL model.
                let check = match (&benchmarks[i], &out) {
                    (Some(b), Ok(SceneOutcome::Plan(p))) => Some(b.check_plan(p)),
                    _ => None,
                };
                let seconds = t.elapsed().as_secs_f64();
                if let (Some(dir), Ok(SceneOutcome::Plan(p))) = (&a.plans, &out)
                    && check.as_ref().is_none_or(|c| c.valid)
                {
                    let name = scenes[i].0.display().to_string();
                    save_plan(dir, &stems[i], &name, &scenes[i].1, p, al, seed)?;
                }
                bar.inc(1);
                out.map(|o| match o {
                    SceneOutcome::Plan(_) if check.as_ref().is_some_and(|c| !c.valid) => Run {
                        solved: false,
                        reason: check.as_ref().map(|c| {
                            format!(
                                "the benchmark's PDDL model refuses the plan: {}",
                                c.reason.clone().unwrap_or_default()
                            )
                        }),
                        recheck_failure: true,
                        seconds,
                        ..Run::default()
                    },
                    SceneOutcome::Plan(p) => Run {
                        solved: true,
                        reason: None,
                        recheck_failure: false,
                        seconds,
                        steps: p.steps.len(),
                        actions: check.as_ref().map(|c| c.steps.len()),
                        evaluations: p.statistics.evaluations.values().map(|e| e.0).sum(),
                    },
                    SceneOutcome::NoPlan(f) => Run {
                        solved: false,
                        reason: Some(f.reason.clone()),
                        recheck_failure: false,
                        seconds,
                        evaluations: f.statistics.evaluations.values().map(|e| e.0).sum(),
                        ..Run::default()
                    },
                    SceneOutcome::ReplayFailed(why) => Run {
                        solved: false,
                        reason: Some(format!("replay failed: {why}")),
                        recheck_failure: true,
                        seconds,
                        ..Run::default()
                    },
                })
                .map_err(|e| refused(&scenes[i].0.display().to_string(), e))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut rows = Vec::new();
    let c = COLUMNS;
    let mut table = format!(
        "{:<42} {:<11} {:>8} {:>9} {:>8} {:>6} {:>7} {:>7} {:>8}\n",
        c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]
    );
    let mut all_right = true;
    let mut points = Vec::new();
    let mut page_rows = Vec::new();
    for (i, (path, scene)) in scenes.iter().enumerate() {
        for &al in &algorithms {
            let mut mine: Vec<Run> = Vec::new();
            for (_, r) in jobs
                .iter()
                .zip(&mut runs)
                .filter(|((j, a2, _), _)| *j == i && *a2 == al)
            {
                match std::mem::replace(r, Ok(Run::default())) {
                    Ok(run) => mine.push(run),
                    Err(e) => return Err(e),
                }
            }
            // An infeasible scene is right when it ends without a plan.
            let is_right = |r: &Run| {
                if scene.feasible {
                    r.solved
                } else {
                    !r.solved && !r.recheck_failure
                }
            };
            let right = mine.iter().filter(|r| is_right(r)).count();
            let file_name = path
                .file_name()
                .map_or(String::new(), |f| f.to_string_lossy().to_string());
            points.extend(mine.iter().map(|r| RunPoint {
                group: file_name.clone(),
                series: format!("{al:?}").to_lowercase(),
                seconds: r.seconds,
                right: is_right(r),
            }));
            let failures = mine.iter().filter(|r| r.recheck_failure).count();
            all_right &= right == mine.len();
            let times: Vec<f64> = mine.iter().map(|r| r.seconds).collect();
            let mut reasons: Vec<String> = mine.iter().filter_map(|r| r.reason.clone()).collect();
            reasons.sort();
            reasons.dedup();
            let row = SceneRow {
                path: path.display().to_string(),
                domain: format!("{:?}", scene.domain).to_lowercase(),
                no_plan_reasons: reasons,
                algorithm: al,
                feasible: scene.feasible,
                runs: mine.len(),
                solved: right,
                recheck_failures: failures,
                median_s: median(times.clone()),
                max_s: times.iter().copied().fold(0.0, f64::max),
                median_steps: median(
                    mine.iter()
                        .filter(|r| r.solved)
                        .map(|r| r.steps as f64)
                        .collect(),
                ),
                median_actions: mine.iter().any(|r| r.actions.is_some()).then(|| {
                    median(
                        mine.iter()
                            .filter_map(|r| r.actions)
                            .map(|n| n as f64)
                            .collect(),
                    )
                }),
                median_stream_calls: median(mine.iter().map(|r| r.evaluations as f64).collect()),
            };
            let solved: Vec<&Run> = mine.iter().filter(|r| r.solved).collect();
            let actions: Vec<f64> = solved
                .iter()
                .filter_map(|r| r.actions)
                .map(|n| n as f64)
                .collect();
            let cells = vec![
                file_name.clone(),
                format!("{al:?}").to_lowercase(),
                format!("{}/{}", row.solved, row.runs),
                format!("{:.3}", row.median_s),
                format!("{:.3}", row.max_s),
                median(solved.iter().map(|r| r.steps as f64).collect()).to_string(),
                if actions.is_empty() {
                    "-".to_string()
                } else {
                    median(actions.clone()).to_string()
                },
                median(mine.iter().map(|r| r.evaluations as f64).collect()).to_string(),
                failures.to_string(),
            ];
            table.push_str(&format!(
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
            // The report links a scene to its seed-0 plan's view, when one was written.
            let link = a.plans.as_ref().and_then(|dir| {
                let view = dir.join(format!("{}.html", plan_file(&stems[i], al, 0)));
                view.exists()
                    .then(|| relative_link(a.page.report.as_deref(), &view))
            });
            page_rows.push(Row {
                cells,
                link,
                failed: right != mine.len(),
            });
            rows.push(row);
        }
    }
    let report = serde_json::json!({ "scenes": rows });
    a.report.report(&report, || table)?;
    a.page.write(|| Report {
        title: format!("migu suite {}", a.dir.display()),
        meta: provenance(&format!(
            "{} seeds per scene · time limit {} s · {} jobs · base sampler {:?}",
            a.seeds, a.time_limit, a.jobs, a.base_sampler
        )),
        group_name: "scene".into(),
        runs: points,
        curves: Curves::BySeries,
        tables: vec![Table {
            caption: "Scenes".into(),
            header: COLUMNS.map(String::from).to_vec(),
            rows: page_rows,
        }],
    })?;
    Ok(if all_right {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(NO_RESULT)
    })
}
