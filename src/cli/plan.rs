//! `migu plan` and `migu suite`: the TAMP solver on scenes of the tabletop and mobile domains.

use super::CliError;
use super::contract::{self, NO_RESULT};
use super::e2e::PlannerArgs;
use super::output::{ReportArgs, emit_json};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use migu_tamp::benchmark::{BenchmarkFiles, BenchmarkProblem};
use migu_tamp::manipulation::{
    BaseSampler, PlanningOptions, SceneOutcome, ScenePlan, Value, plan_scene,
};
use migu_tamp::scene::Scene;
use migu_tamp::solver::{SolverAlgorithm, SolverConfig};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The demo scene built into the program.
const DEMO: &str = include_str!("../../domains/tabletop/scenes/01_pick_place.json");

/// Arguments of `migu plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The scene file (`.json`), or a TAMP-benchmark scene (`.xml`, with its PDDL and meshes
    /// found beside it); without it, a built-in demo (pick a bottle, place it on the left).
    scene: Option<PathBuf>,
    #[command(flatten)]
    benchmark: BenchmarkArgs,
    #[command(flatten)]
    report: ReportArgs,
    /// Also write the plan as a page that replays it in 3D (one offline HTML file).
    #[arg(long, value_name = "HTML")]
    view: Option<PathBuf>,
    #[command(flatten)]
    planner: PlannerArgs,
}

/// How a TAMP-benchmark problem's files are found, when not as published.
#[derive(Debug, Clone, Default, Args)]
pub struct BenchmarkArgs {
    /// The benchmark problem's PDDL domain (by default the domain file beside the XML or one
    /// folder up).
    #[arg(long, value_name = "PDDL")]
    domain: Option<PathBuf>,
    /// The benchmark problem's PDDL problem (by default the one whose name ends as the
    /// XML's does: `hanoi_pb_3.pddl` for `hanoi3.xml`).
    #[arg(long, value_name = "PDDL")]
    problem: Option<PathBuf>,
    /// A PDDL object's scene object, when the names do not match by themselves
    /// (`--name d1=disc1`; repeatable).
    #[arg(long = "name", value_name = "PDDL=XML", value_parser = name_pair)]
    names: Vec<(String, String)>,
    /// Also write the scene the benchmark problem becomes (JSON), to inspect or edit.
    #[arg(long, value_name = "PATH")]
    write_scene: Option<PathBuf>,
}

impl BenchmarkArgs {
    /// Refuses these flags for a scene that is not a TAMP-benchmark problem, naming the flag.
    fn refuse_unused(&self) -> Result<(), CliError> {
        let given = [
            ("--domain", self.domain.is_some()),
            ("--problem", self.problem.is_some()),
            ("--name", !self.names.is_empty()),
            ("--write-scene", self.write_scene.is_some()),
        ];
        match given.iter().find(|(_, set)| *set) {
            Some((flag, _)) => Err(CliError::invalid(
                flag,
                "applies to a TAMP-benchmark scene (`.xml`) only",
            )),
            None => Ok(()),
        }
    }
}

fn name_pair(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((p, x)) if !p.trim().is_empty() && !x.trim().is_empty() => {
            Ok((p.trim().to_lowercase(), x.trim().to_string()))
        }
        _ => Err(format!("expected PDDL=XML, such as d1=disc1, found `{s}`")),
    }
}

/// Whether a path is a TAMP-benchmark scene (by its extension).
pub fn is_benchmark(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xml"))
}

/// Reads a TAMP-benchmark problem, its warnings and the robot's placement on stderr.
pub fn load_benchmark(
    path: &Path,
    args: &BenchmarkArgs,
    quiet: bool,
) -> Result<BenchmarkProblem, CliError> {
    let files = BenchmarkFiles::discover(path, args.domain.as_deref(), args.problem.as_deref())
        .map_err(migu_tamp::TampError::from)?;
    let names = args.names.iter().cloned().collect();
    let b = migu_tamp::benchmark::load(&files, &names).map_err(migu_tamp::TampError::from)?;
    if let Some(out) = &args.write_scene {
        let text = serde_json::to_string_pretty(&b.scene)?;
        super::output::write_atomic(out, text.as_bytes())?;
    }
    if !quiet {
        for w in &b.warnings {
            eprintln!("warning: {w}");
        }
        eprintln!(
            "{}: {} and {}; {}",
            path.display(),
            files.domain.display(),
            files.problem.display(),
            b.placement
        );
    }
    Ok(b)
}

/// The built-in demo scene.
pub fn demo_scene() -> Result<Scene, CliError> {
    Ok(Scene::from_json("<demo>", DEMO)?)
}

fn load(path: Option<&Path>) -> Result<(String, Scene), CliError> {
    match path {
        Some(p) => Ok((p.display().to_string(), Scene::load(p)?)),
        None => Ok(("<demo>".into(), demo_scene()?)),
    }
}

fn config(seed: u64, time_limit: f64, algorithm: SolverAlgorithm) -> SolverConfig {
    SolverConfig {
        seed,
        algorithm,
        time_limit: Duration::from_secs_f64(time_limit),
        ..Default::default()
    }
}

/// A scene refused as it is planned (its start in collision, a goal not of its domain),
/// named by its file.
fn refused(scene: &str, e: migu_tamp::TampError) -> CliError {
    match e {
        e @ (migu_tamp::TampError::Query(_) | migu_tamp::TampError::Goal { .. }) => {
            CliError::invalid(scene, e)
        }
        other => CliError::Tamp(other),
    }
}

/// A plan one action a line, each argument with a value in a few words, then the statistics.
fn describe(name: &str, p: &ScenePlan, seconds: f64) -> String {
    let mut out = format!(
        "{name}: plan of {} steps in the {} domain, cost {}\n",
        p.steps.len(),
        p.domain,
        p.cost
    );
    for (i, s) in p.steps.iter().enumerate() {
        // Configurations are long vectors: the JSON has them; the line names the rest.
        let key: Vec<String> = s
            .args
            .iter()
            .filter_map(|a| s.values.get(a).map(|v| (a, v)))
            .filter(|(_, v)| !matches!(v, Value::Conf { .. }))
            .map(|(a, v)| format!("{a} {}", v.summary()))
            .collect();
        out += &format!(
            "{:3}. ({} {})   {}\n",
            i + 1,
            s.action,
            s.args.join(" "),
            key.join("; ")
        );
    }
    out += &format!(
        "solved in {seconds:.3} s: {} searches, {} skeletons, {} stream calls; replay passed\n",
        p.statistics.searches,
        p.statistics.skeletons,
        p.statistics
            .evaluations
            .values()
            .map(|e| e.0)
            .sum::<usize>()
    );
    out
}

/// Runs `migu plan`: exit 0 with a plan, 1 without one.
pub fn plan(a: &PlanArgs) -> Result<ExitCode, CliError> {
    let benchmark = match a.scene.as_deref() {
        Some(p) if is_benchmark(p) => Some(load_benchmark(p, &a.benchmark, false)?),
        _ => {
            a.benchmark.refuse_unused()?;
            None
        }
    };
    let (name, scene) = match &benchmark {
        Some(b) => (
            a.scene
                .as_deref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            b.scene.clone(),
        ),
        None => load(a.scene.as_deref())?,
    };
    let t = Instant::now();
    let solver = a.planner.solver();
    let mut outcome =
        plan_scene(&scene, &solver, &a.planner.planning()).map_err(|e| refused(&name, e))?;
    // A benchmark plan is also re-checked against the benchmark's own PDDL model.
    let check = match (&benchmark, &outcome) {
        (Some(b), SceneOutcome::Plan(p)) => Some(b.check_plan(p)),
        _ => None,
    };
    if let Some(c) = check.as_ref().filter(|c| !c.valid) {
        outcome = SceneOutcome::ReplayFailed(migu_tamp::ReplayError(format!(
            "the benchmark's PDDL model refuses it: {}",
            c.reason.clone().unwrap_or_default()
        )));
    }
    let seconds = t.elapsed().as_secs_f64();
    let (report, code) = match &outcome {
        SceneOutcome::Plan(p) => {
            let mut json = serde_json::json!({
                "scene": name, "status": "planned", "domain": p.domain,
                "algorithm": solver.algorithm, "seed": solver.seed,
                "steps": p.steps, "cost": p.cost, "statistics": p.statistics,
                "replay": "passed",
            });
            if let (Some(b), Some(c)) = (&benchmark, &check) {
                json["benchmark"] = serde_json::json!({
                    "instance": b.name, "placement": b.placement, "warnings": b.warnings,
                    "names": b.names, "init": b.init, "plan": c.steps, "valid": c.valid,
                });
            }
            (json, ExitCode::SUCCESS)
        }
        SceneOutcome::NoPlan(f) => {
            eprintln!("{name}: no plan ({seconds:.3} s): {}", f.reason);
            let json = serde_json::json!({
                "scene": name, "status": "no_plan", "reason": f.reason,
                "statistics": f.statistics,
            });
            (json, ExitCode::from(NO_RESULT))
        }
        SceneOutcome::ReplayFailed(why) => {
            eprintln!("{name}: the plan failed the independent replay, not written: {why}");
            let json = serde_json::json!({
                "scene": name, "status": "replay_failed", "reason": why.to_string(),
            });
            (json, ExitCode::from(NO_RESULT))
        }
    };
    // Only a replayed plan is written (and viewed); `--json` reports the outcome either way.
    if let (SceneOutcome::Plan(_), Some(html)) = (&outcome, &a.view) {
        super::view::write_page_of(&report, &scene, &name, html)?;
    }
    match &outcome {
        SceneOutcome::Plan(p) => a.report.report(&report, || {
            let mut text = describe(&name, p, seconds);
            if let Some(c) = &check {
                text += &format!(
                    "in the benchmark's actions ({} steps, valid against its PDDL model from the geometric start):\n",
                    c.steps.len()
                );
                for (i, s) in c.steps.iter().enumerate() {
                    text += &format!("{:3}. {s}\n", i + 1);
                }
            }
            text
        })?,
        _ if a.report.json => emit_json(&report)?,
        _ => {}
    }
    Ok(code)
}

/// Arguments of `migu suite`.
#[derive(Debug, Args)]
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
                bar.inc(1);
                let seconds = t.elapsed().as_secs_f64();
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
    let mut table = format!(
        "{:<42} {:<11} {:>8} {:>9} {:>8} {:>6} {:>7} {:>7} {:>8}\n",
        "scene",
        "algorithm",
        "ok/runs",
        "median s",
        "worst s",
        "steps",
        "actions",
        "evals",
        "recheck"
    );
    let mut all_right = true;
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
            let right = mine
                .iter()
                .filter(|r| {
                    if scene.feasible {
                        r.solved
                    } else {
                        !r.solved && !r.recheck_failure
                    }
                })
                .count();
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
            table.push_str(&format!(
                "{:<42} {:<11} {:>8} {:>9.3} {:>8.3} {:>6} {:>7} {:>7} {:>8}\n",
                path.file_name()
                    .map_or(String::new(), |f| f.to_string_lossy().to_string()),
                format!("{al:?}").to_lowercase(),
                format!("{}/{}", row.solved, row.runs),
                row.median_s,
                row.max_s,
                median(solved.iter().map(|r| r.steps as f64).collect()),
                if actions.is_empty() {
                    "-".to_string()
                } else {
                    median(actions.clone()).to_string()
                },
                median(mine.iter().map(|r| r.evaluations as f64).collect()),
                failures
            ));
            rows.push(row);
        }
    }
    let report = serde_json::json!({ "scenes": rows });
    a.report.report(&report, || table)?;
    Ok(if all_right {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(NO_RESULT)
    })
}
