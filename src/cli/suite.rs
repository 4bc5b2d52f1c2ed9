//! `migu suite`: every scene below a folder, several seeds each, tabulated; with `--report`
//! the run as one page with plots, with `--plans` every plan written and viewable; with
//! `--list`, `--shard` and `--results` across machines, and `migu suite merge` to put the
//! shards' results back together.

mod table;

use super::CliError;
use super::contract::{self, NO_RESULT};
use super::output::{PageArgs, ReportArgs, emit, provenance, relative_link};
use super::plan::{BenchmarkArgs, config, is_benchmark, load_benchmark, refused};
use super::shards::{self, Children, Manifest, Provenance, ShardArgs};
use clap::{Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use migu_tamp::benchmark::BenchmarkProblem;
use migu_tamp::manipulation::{BaseSampler, PlanningOptions, SceneOutcome, plan_scene};
use migu_tamp::scene::Scene;
use migu_tamp::solver::SolverAlgorithm;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// `migu suite DIR ...` or `migu suite merge RESULTS...`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SuiteCli {
    #[command(subcommand)]
    command: Option<SuiteCommand>,
    #[command(flatten)]
    args: SuiteArgs,
}

#[derive(Debug, Subcommand)]
enum SuiteCommand {
    /// Merges the results folders of the shards (`--results`) of a suite or a `pddl bench`
    /// into the table one run on one machine prints: refuses duplicates, missing runs and
    /// mixed provenance.
    Merge(MergeArgs),
}

/// Arguments of `migu suite merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The results folders, every shard's.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    #[command(flatten)]
    report: ReportArgs,
    #[command(flatten)]
    page: PageArgs,
}

/// Arguments of `migu suite`.
#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// Folder searched for scene files (`*.json`) and TAMP-benchmark scenes (`*.xml`, their
    /// PDDL and meshes found beside them), or one such file.
    #[arg(required = true)]
    dir: Option<PathBuf>,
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
    /// Time trajectories through their waypoints, stopping at each, instead of blending
    /// their corners and timing them optimally.
    #[arg(long)]
    stop_at_waypoints: bool,
    #[command(flatten)]
    shards: ShardArgs,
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

/// One run: its id, its scene and how it ended.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Run {
    /// `SCENE/ALGORITHM/sSEED`, the scene by its path below the suite's folder.
    id: String,
    /// The scene file, as listed.
    scene: String,
    domain: String,
    feasible: bool,
    algorithm: String,
    seed: u64,
    solved: bool,
    reason: Option<String>,
    recheck_failure: bool,
    seconds: f64,
    steps: usize,
    /// The plan's length in the TAMP benchmark's own actions (benchmark problems only).
    actions: Option<usize>,
    evaluations: usize,
    /// SHA-256 of the plan's steps and values as written (`None`: no plan).
    plan: Option<String>,
}

/// A run to make: scene (index), algorithm, seed, id.
struct Job {
    scene: usize,
    algorithm: SolverAlgorithm,
    seed: u64,
    id: String,
}

fn name_of(al: SolverAlgorithm) -> String {
    format!("{al:?}").to_lowercase()
}

/// The suite's scenes, loaded, and its runs in order.
struct Suite {
    dir: PathBuf,
    scenes: Vec<(PathBuf, Scene)>,
    benchmarks: Vec<Option<BenchmarkProblem>>,
    stems: Vec<String>,
    jobs: Vec<Job>,
}

impl Suite {
    fn load(a: &SuiteArgs, dir: &Path) -> Result<Suite, CliError> {
        let algorithms: Vec<SolverAlgorithm> = match a.algorithm {
            SuiteAlgorithm::Both => vec![SolverAlgorithm::Adaptive, SolverAlgorithm::Incremental],
            SuiteAlgorithm::Adaptive => vec![SolverAlgorithm::Adaptive],
            SuiteAlgorithm::Incremental => vec![SolverAlgorithm::Incremental],
        };
        let mut paths = Vec::new();
        scenes_in(dir, &mut paths).map_err(|e| CliError::read(dir, e))?;
        if paths.is_empty() {
            return Err(CliError::invalid(
                dir.display(),
                "no scene files (*.json) or TAMP-benchmark scenes (*.xml) in this folder",
            ));
        }
        // A scene's id: its path below the folder, without the extension.
        let scene_id = |p: &Path| {
            let rel: Vec<String> = p
                .strip_prefix(dir)
                .unwrap_or(p)
                .with_extension("")
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if rel.is_empty() || dir.is_file() {
                stem(dir, p)
            } else {
                rel.join("/")
            }
        };
        // A child making one run reads only that run's scene.
        if let Some(id) = &a.shards.run_id {
            let scene_of_run = id.rsplitn(3, '/').nth(2).unwrap_or("");
            paths.retain(|p| scene_id(p) == scene_of_run);
        }
        let quiet = a.shards.run_id.is_some() || a.shards.list;
        let mut scenes: Vec<(PathBuf, Scene)> = Vec::new();
        let mut benchmarks: Vec<Option<BenchmarkProblem>> = Vec::new();
        for p in paths {
            if is_benchmark(&p) {
                let b = load_benchmark(&p, &BenchmarkArgs::default(), quiet)?;
                scenes.push((p, b.scene.clone()));
                benchmarks.push(Some(b));
            } else {
                scenes.push((p.clone(), Scene::load(&p)?));
                benchmarks.push(None);
            }
        }
        let stems: Vec<String> = scenes.iter().map(|(p, _)| stem(dir, p)).collect();
        let mut jobs = Vec::new();
        for (i, (p, _)) in scenes.iter().enumerate() {
            let scene_id = scene_id(p);
            for &al in &algorithms {
                for seed in 0..a.seeds as u64 {
                    jobs.push(Job {
                        scene: i,
                        algorithm: al,
                        seed,
                        id: format!("{scene_id}/{}/s{seed}", name_of(al)),
                    });
                }
            }
        }
        Ok(Suite {
            dir: dir.to_path_buf(),
            scenes,
            benchmarks,
            stems,
            jobs,
        })
    }

    /// Plans one run in this process.
    fn execute(&self, a: &SuiteArgs, job: &Job) -> Result<Run, CliError> {
        let (scenes, benchmarks, stems) = (&self.scenes, &self.benchmarks, &self.stems);
        let (i, al, seed) = (job.scene, job.algorithm, job.seed);
        let scene = &scenes[i].1;
        let base = Run {
            id: job.id.clone(),
            scene: scenes[i].0.display().to_string(),
            domain: format!("{:?}", scene.domain).to_lowercase(),
            feasible: scene.feasible,
            algorithm: name_of(al),
            seed,
            ..Run::default()
        };
        let t = Instant::now();
        let options = PlanningOptions {
            base_sampler: a.base_sampler,
            stop_at_waypoints: a.stop_at_waypoints,
        };
        let config = config(seed, a.time_limit, al);
        let out = match &benchmarks[i] {
            Some(b) => b.plan(&config, &options),
            None => plan_scene(&scenes[i].1, &config, &options),
        };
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
                ..base.clone()
            },
            SceneOutcome::Plan(p) => Run {
                plan: Some(shards::sha256_hex(
                    serde_json::to_string(&p.steps)
                        .unwrap_or_default()
                        .as_bytes(),
                )),
                solved: true,
                reason: None,
                recheck_failure: false,
                seconds,
                steps: p.steps.len(),
                actions: check.as_ref().map(|c| c.steps.len()),
                evaluations: p.statistics.evaluations.values().map(|e| e.0).sum(),
                ..base.clone()
            },
            SceneOutcome::NoPlan(f) => Run {
                solved: false,
                reason: Some(f.reason.clone()),
                recheck_failure: false,
                seconds,
                evaluations: f.statistics.evaluations.values().map(|e| e.0).sum(),
                ..base.clone()
            },
            SceneOutcome::ReplayFailed(why) => Run {
                solved: false,
                reason: Some(format!("replay failed: {why}")),
                recheck_failure: true,
                seconds,
                ..base.clone()
            },
        })
        .map_err(|e| refused(&scenes[i].0.display().to_string(), e))
    }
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
    format!("{stem}-{}-s{seed}", name_of(algorithm))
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

/// The experiment's settings: what makes two runs comparable (not `--jobs`, not where
/// results or plans go).
fn settings(a: &SuiteArgs, dir: &Path) -> serde_json::Value {
    serde_json::json!({
        "command": "suite",
        "dir": dir.display().to_string(),
        "seeds": a.seeds,
        "algorithm": a.algorithm.to_possible_value().map(|v| v.get_name().to_string()),
        "time_limit": a.time_limit,
        "base_sampler": serde_json::to_value(a.base_sampler).unwrap_or_default(),
        "stop_at_waypoints": a.stop_at_waypoints,
    })
}

/// The arguments of the child process that makes run `id`.
fn child_args(a: &SuiteArgs, dir: &Path, id: &str) -> Vec<OsString> {
    let mut v: Vec<OsString> = vec!["suite".into(), dir.into()];
    let pairs = [
        ("--seeds", a.seeds.to_string()),
        (
            "--algorithm",
            a.algorithm
                .to_possible_value()
                .map_or("adaptive".into(), |v| v.get_name().to_string()),
        ),
        ("--time-limit", a.time_limit.to_string()),
        (
            "--base-sampler",
            serde_json::to_value(a.base_sampler)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_else(|| "irm".into()),
        ),
    ];
    for (flag, value) in pairs {
        v.push(flag.into());
        v.push(value.into());
    }
    if a.stop_at_waypoints {
        v.push("--stop-at-waypoints".into());
    }
    if let Some(p) = &a.plans {
        v.push("--plans".into());
        v.push(p.into());
    }
    v.push("--run-id".into());
    v.push(id.into());
    v
}

/// Prints the table (or JSON) of `runs` and writes the report; exit 0 when every run ended as
/// its scene declares.
fn finish(
    runs: Vec<Run>,
    report: &ReportArgs,
    page: &PageArgs,
    title: String,
    meta: String,
    link: &dyn Fn(&str, &str) -> Option<String>,
    extra: serde_json::Value,
) -> Result<ExitCode, CliError> {
    let t = table::tabulate(&runs);
    let mut json = serde_json::json!({ "scenes": t.rows, "runs": runs });
    if let (Some(o), Some(e)) = (json.as_object_mut(), extra.as_object()) {
        o.extend(e.clone());
    }
    let text = t.text.clone();
    report.report(&json, || text)?;
    let all_right = t.all_right;
    let rows: Vec<_> = t
        .page_rows
        .iter()
        .map(|(row, scene, al)| {
            let mut r = row.clone();
            r.link = link(scene, al);
            r
        })
        .collect();
    page.write(|| table::page(title, meta, t, rows))?;
    Ok(if all_right {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(NO_RESULT)
    })
}

/// Runs `migu suite` or `migu suite merge`.
pub fn run(cli: &SuiteCli) -> Result<ExitCode, CliError> {
    match &cli.command {
        Some(SuiteCommand::Merge(m)) => merge(m),
        None => suite(&cli.args),
    }
}

/// Runs `migu suite`: exit 0 when every run ended as its scene declares, 1 otherwise.
fn suite(a: &SuiteArgs) -> Result<ExitCode, CliError> {
    let dir = a.dir.clone().unwrap_or_default();
    let s = Suite::load(a, &dir)?;
    let selected: Vec<&Job> = s
        .jobs
        .iter()
        .filter(|j| a.shards.shard.is_none_or(|sh| sh.holds(&j.id)))
        .collect();
    if a.shards.list {
        emit(
            &selected
                .iter()
                .map(|j| format!("{}\n", j.id))
                .collect::<String>(),
        );
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(id) = &a.shards.run_id {
        let job = s.jobs.iter().find(|j| &j.id == id).ok_or_else(|| {
            CliError::invalid(
                "--run-id",
                format!("`{id}` is not a run of this suite (see --list)"),
            )
        })?;
        let run = s.execute(a, job)?;
        emit(&format!("{}\n", serde_json::to_string(&run)?));
        return Ok(ExitCode::SUCCESS);
    }
    let bar = ProgressBar::new(selected.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs)
        .build()?;
    let runs: Vec<Run> = match &a.shards.results {
        Some(results) => {
            let manifest = Manifest {
                provenance: Provenance::new(settings(a, &dir)),
                ids: s.jobs.iter().map(|j| j.id.clone()).collect(),
            };
            let exe = std::env::current_exe().map_err(|e| CliError::read(Path::new("migu"), e))?;
            let args = |id: &str| child_args(a, &dir, id);
            let failed = |id: &str, ended: &str| {
                let job = s.jobs.iter().find(|j| j.id == id).expect("a listed id");
                let scene = &s.scenes[job.scene];
                serde_json::to_value(Run {
                    id: id.to_string(),
                    scene: scene.0.display().to_string(),
                    domain: format!("{:?}", scene.1.domain).to_lowercase(),
                    feasible: scene.1.feasible,
                    algorithm: name_of(job.algorithm),
                    seed: job.seed,
                    reason: Some(format!("the run's process ended: {ended}")),
                    seconds: a.time_limit,
                    ..Run::default()
                })
                .unwrap_or_default()
            };
            let children = Children {
                exe,
                args: &args,
                failed: &failed,
                limits: a.shards.limits(a.time_limit),
            };
            let ids: Vec<&str> = selected.iter().map(|j| j.id.as_str()).collect();
            let records = shards::run_missing(results, &manifest, &ids, &children, &pool, &bar)?;
            shards::results_of(records.iter(), results)?
        }
        None => {
            let runs: Vec<Result<Run, CliError>> = pool.install(|| {
                selected
                    .par_iter()
                    .map(|j| {
                        let r = s.execute(a, j);
                        bar.inc(1);
                        r
                    })
                    .collect()
            });
            runs.into_iter().collect::<Result<_, _>>()?
        }
    };
    bar.finish_and_clear();
    let link = |scene: &str, al: &str| {
        let dir = a.plans.as_ref()?;
        let i = s
            .scenes
            .iter()
            .position(|(p, _)| p.display().to_string() == scene)?;
        let view = dir.join(format!("{}-{al}-s0.html", s.stems[i]));
        view.exists()
            .then(|| relative_link(a.page.report.as_deref(), &view))
    };
    finish(
        runs,
        &a.report,
        &a.page,
        format!("migu suite {}", s.dir.display()),
        provenance(&format!(
            "{} seeds per scene · time limit {} s · {} jobs · base sampler {:?}",
            a.seeds, a.time_limit, a.jobs, a.base_sampler
        )),
        &link,
        serde_json::json!({}),
    )
}

/// Runs `migu suite merge`.
fn merge(m: &MergeArgs) -> Result<ExitCode, CliError> {
    let (manifest, records) = shards::load(&m.dirs, true)?;
    let command = &manifest.provenance.settings["command"];
    if command == super::bench::PDDL_BENCH {
        return super::bench::merged(&m.dirs, &manifest, &records, &m.report, &m.page);
    }
    if command == super::e2e::BENCH_E2E {
        return super::e2e::merged(&m.dirs, &manifest, &records, &m.report, &m.page);
    }
    if command == super::motion::BENCH_MBM {
        return super::motion::merged(&m.dirs, &manifest, &records, &m.report, &m.page);
    }
    let runs = shards::results_of(records.iter(), &m.dirs[0])?;
    let hosts: std::collections::BTreeSet<&str> = records.iter().map(|r| r.host.as_str()).collect();
    let settings = &manifest.provenance.settings;
    finish(
        runs,
        &m.report,
        &m.page,
        format!("migu suite {}", settings["dir"].as_str().unwrap_or("")),
        provenance(&format!(
            "merged from {} folders, {} runs on {} hosts · revision {} · settings {}",
            m.dirs.len(),
            records.len(),
            hosts.len(),
            manifest.provenance.revision,
            settings
        )),
        &|_, _| None,
        serde_json::json!({ "provenance": manifest.provenance }),
    )
}
