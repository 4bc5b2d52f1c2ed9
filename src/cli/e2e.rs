//! `migu run`, `migu render` and `migu bench e2e`: from an instruction and a pointing
//! gesture to a validated plan, observations rendered from scenes, and the four-variant
//! planning table.

use super::CliError;
use super::contract::{self, NO_RESULT, QUESTION_UNANSWERED};
use super::ground::{Answer, CliAnswers, NoiseArgs, describe, warn_unread};
use super::output::{PageArgs, ReportArgs, emit, provenance};
use super::shards::{self, Children, Manifest, Provenance, ShardArgs};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use migu::e2e::bench::{TaskRun, VARIANTS, evaluate, result_of, table};
use migu::e2e::contract::bind;
use migu::e2e::llm::LlmConfig;
use migu::e2e::run::{RunOptions, RunStatus, run};
use migu::e2e::truth::Task;
use migu::render::{RenderOptions, RenderRequest, render};
use migu::view::report::{Curves, Report, Row, RunPoint, Table};
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::Settings;
use migu_tamp::manipulation::{BaseSampler, PlanningOptions};
use migu_tamp::scene::Scene;
use migu_tamp::solver::{SolverAlgorithm, SolverConfig};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Planner settings shared by `run` and `bench e2e`.
#[derive(Debug, Clone, Args)]
pub struct PlannerArgs {
    /// Seed of every sampler.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Planning time limit (s), positive and finite.
    #[arg(long, value_name = "SECONDS", default_value_t = contract::DEFAULT_TIME_LIMIT, value_parser = contract::seconds)]
    time_limit: f64,
    /// `adaptive` or `incremental`.
    #[arg(long, default_value = "adaptive")]
    algorithm: SolverAlgorithm,
    /// Base-pose candidates in the mobile domain: `irm` or `annulus`.
    #[arg(long, default_value = "irm")]
    base_sampler: BaseSampler,
    /// Time trajectories through their waypoints, stopping at each, instead of blending
    /// their corners and timing them optimally.
    #[arg(long)]
    stop_at_waypoints: bool,
}

impl PlannerArgs {
    /// The solver's settings.
    pub fn solver(&self) -> SolverConfig {
        SolverConfig {
            seed: self.seed,
            algorithm: self.algorithm,
            time_limit: Duration::from_secs_f64(self.time_limit),
            ..Default::default()
        }
    }

    /// The manipulation streams' settings.
    pub fn planning(&self) -> PlanningOptions {
        PlanningOptions {
            base_sampler: self.base_sampler,
            stop_at_waypoints: self.stop_at_waypoints,
        }
    }
}

/// Arguments of `migu run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scene the person and the robot are in.
    scene: PathBuf,
    /// The observation: camera (posed in the scene or naming a scene camera), depth, hand
    /// landmarks, instruction, and VLM candidates naming scene ids.
    observation: PathBuf,
    /// Answers to clarification questions, in the order they are asked (repeatable); on a
    /// terminal, questions left are asked there.
    #[arg(long)]
    answer: Vec<Answer>,
    /// The report (belief, decision, questions, goal, plan) as JSON.
    #[command(flatten)]
    report: ReportArgs,
    /// Also write the run as a page: the grounding (pointing ray, candidates by belief,
    /// questions and answers) and the plan replayed in 3D (one offline HTML file).
    #[arg(long, value_name = "HTML")]
    view: Option<PathBuf>,
    #[command(flatten)]
    planner: PlannerArgs,
    #[command(flatten)]
    noise: NoiseArgs,
    /// An OpenAI-compatible chat endpoint (base URL, such as `http://127.0.0.1:8080/v1`) that
    /// splits the instruction and scores the candidates; also `MIGU_LLM_URL`. The key, for
    /// hosted APIs, comes from `MIGU_LLM_API_KEY` only.
    #[arg(long)]
    llm_url: Option<String>,
    /// The model name the endpoint expects (also `MIGU_LLM_MODEL`).
    #[arg(long)]
    llm_model: Option<String>,
}

/// Runs `migu run`: exit 0 with a replayed plan, 1 without one (no plan, or a goal the
/// domain cannot express), 2 on bad input, 3 when a question has no answer.
pub fn run_command(a: &RunArgs) -> Result<ExitCode, CliError> {
    let scene = Scene::load(&a.scene)?;
    let mut obs = Observation::load(&a.observation)?;
    bind(&mut obs, &scene, &a.observation.display().to_string())?;
    let options = RunOptions {
        grounding: Settings {
            noise: a.noise.noise(),
            ..Settings::default()
        },
        solver: a.planner.solver(),
        planning: a.planner.planning(),
        llm: LlmConfig::from_args_or_env(a.llm_url.as_deref(), a.llm_model.as_deref()),
    };
    let mut answers = CliAnswers::new(&a.answer);
    let report = run(&scene, &obs, &options, &mut answers)?;
    answers.warn_left();
    if !a.report.json {
        warn_unread(&report.detail);
    }
    // The report names its inputs, so that `migu view` finds the scene.
    let mut json = serde_json::to_value(&report)?;
    json["scene"] = a.scene.display().to_string().into();
    json["observation"] = a.observation.display().to_string().into();
    if let Some(html) = &a.view {
        super::view::write_page_of(&json, &scene, &a.scene.display().to_string(), html)?;
    }
    a.report.report(&json, || {
        let mut text = describe(&report.detail);
        if let Some(goal) = &report.goal {
            for (name, p) in &goal.points {
                text += &format!(
                    "planned goal: {} with {name} = [{:.3}, {:.3}, {:.3}], radius {:.3} m\n",
                    goal.literals.join(" "),
                    p.xyz[0],
                    p.xyz[1],
                    p.xyz[2],
                    p.radius
                );
            }
            if goal.points.is_empty() {
                text += &format!("planned goal: {}\n", goal.literals.join(" "));
            }
        }
        match &report.plan {
            Some(p) => {
                text += &format!("plan: {} steps, replay passed\n", p.steps.len());
                for s in &p.steps {
                    text += &format!("  ({} {})\n", s.action, s.args.join(" "));
                }
            }
            None => {
                text += &format!(
                    "no plan: {}\n",
                    report.reason.as_deref().unwrap_or("(no reason)")
                )
            }
        }
        text += &format!(
            "time: grounding {:.3} s, planning {:.3} s\n",
            report.timing.grounding_s, report.timing.planning_s
        );
        text
    })?;
    Ok(match report.status {
        RunStatus::Planned => ExitCode::SUCCESS,
        RunStatus::Question => {
            eprintln!(
                "question unanswered: {} (answer with --answer yes|no)",
                report.reason.as_deref().unwrap_or("")
            );
            ExitCode::from(QUESTION_UNANSWERED)
        }
        _ => ExitCode::from(NO_RESULT),
    })
}

/// Arguments of `migu render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene.
    scene: PathBuf,
    /// What the person means: the object to pick up, or (with `--moved`) the surface or
    /// object it goes on or next to.
    #[arg(long)]
    target: String,
    /// The object to move to the target.
    #[arg(long)]
    moved: Option<String>,
    /// Point at the moved object too ("put this there") instead of naming it.
    #[arg(long)]
    point_moved: bool,
    /// Seed of every draw (the person's place and aim, the VLM's scores).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// How informative the VLM's confidences are, 0 (uninformative) to 1.
    #[arg(long, default_value_t = RenderOptions::default().informativeness)]
    informativeness: f64,
    /// The person's systematic upward pointing error (degrees).
    #[arg(long, default_value_t = RenderOptions::default().pointer.vertical_bias_deg, allow_negative_numbers = true)]
    vertical_bias_deg: f64,
    /// The simulated hand detector's landmark noise (px).
    #[arg(long, default_value_t = RenderOptions::default().pointer.landmark_noise_px, allow_negative_numbers = true)]
    landmark_noise_px: f64,
    /// Output folder: observation.json, depth.png, hold_K.png, truth.json.
    #[arg(long)]
    out: PathBuf,
}

/// Checks the simulated VLM's informativeness (0 to 1), the person's bias (±45°) and the
/// detector's landmark noise (0 to 20 px).
pub fn check_person(
    informativeness: f64,
    vertical_bias_deg: f64,
    landmark_noise_px: f64,
) -> Result<(), CliError> {
    if !(0.0..=20.0).contains(&landmark_noise_px) {
        return Err(CliError::invalid(
            "--landmark-noise-px",
            format!("expected pixels in [0, 20], got {landmark_noise_px}"),
        ));
    }
    if !(0.0..=1.0).contains(&informativeness) {
        return Err(CliError::invalid(
            "--informativeness",
            format!("expected a number in [0, 1], got {informativeness}"),
        ));
    }
    if !vertical_bias_deg.is_finite() || vertical_bias_deg.abs() > 45.0 {
        return Err(CliError::invalid(
            "--vertical-bias-deg",
            format!("expected degrees within ±45, got {vertical_bias_deg}"),
        ));
    }
    Ok(())
}

/// Runs `migu render`.
pub fn render_command(a: &RenderArgs) -> Result<ExitCode, CliError> {
    check_person(a.informativeness, a.vertical_bias_deg, a.landmark_noise_px)?;
    let scene = Scene::load(&a.scene)?;
    let mut options = RenderOptions {
        seed: a.seed,
        informativeness: a.informativeness,
        ..RenderOptions::default()
    };
    options.pointer.vertical_bias_deg = a.vertical_bias_deg;
    options.pointer.landmark_noise_px = a.landmark_noise_px;
    let req = RenderRequest {
        target: a.target.clone(),
        moved: a.moved.clone(),
        point_moved: a.point_moved,
    };
    let r = render(&scene, &a.scene, &req, &options, &a.out)?;
    eprintln!(
        "{}: \"{}\", {} candidates; true goal {}",
        a.out.display(),
        r.instruction,
        r.candidates,
        r.truth.goal.join(" ")
    );
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `migu bench e2e`.
#[derive(Debug, Args)]
pub struct BenchE2eArgs {
    /// Folder searched for tasks (folders with observation.json and truth.json).
    dir: PathBuf,
    #[command(flatten)]
    report: ReportArgs,
    #[command(flatten)]
    page: PageArgs,
    #[command(flatten)]
    shards: ShardArgs,
    /// Tasks run in parallel (at least 1).
    #[arg(long, default_value_t = 1, value_parser = contract::jobs)]
    jobs: usize,
    #[command(flatten)]
    planner: PlannerArgs,
    #[command(flatten)]
    noise: NoiseArgs,
}

/// Runs `migu bench e2e`.
pub fn bench_e2e(a: &BenchE2eArgs) -> Result<ExitCode, CliError> {
    let tasks = Task::find(&a.dir)?;
    let ids: Vec<String> = tasks
        .iter()
        .map(|t| {
            let rel = t.dir.strip_prefix(&a.dir).unwrap_or(&t.dir);
            match rel.display().to_string() {
                s if s.is_empty() => t.dir.display().to_string(),
                s => s,
            }
        })
        .collect();
    let Some(selected) = a.shards.select(&ids) else {
        return Ok(ExitCode::SUCCESS);
    };
    let bar = ProgressBar::new(selected.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} tasks {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let base = Settings {
        noise: a.noise.noise(),
        ..Settings::default()
    };
    let chosen = |ks: &[usize]| -> Vec<Task> { ks.iter().map(|&k| tasks[k].clone()).collect() };
    if let Some(id) = &a.shards.run_id {
        let k = shards::run_index(&ids, id, "a task of this folder")?;
        let r = evaluate(
            &chosen(&[k]),
            &base,
            &a.planner.solver(),
            &a.planner.planning(),
            1,
            &|| {},
        )?;
        emit(&format!("{}\n", serde_json::to_string(&r.runs)?));
        return Ok(ExitCode::SUCCESS);
    }
    let r = match &a.shards.results {
        None => {
            let r = evaluate(
                &chosen(&selected),
                &base,
                &a.planner.solver(),
                &a.planner.planning(),
                a.jobs,
                &|| bar.inc(1),
            )?;
            bar.finish_and_clear();
            r
        }
        Some(dir) => {
            let run_args = shards::run_arguments();
            let manifest = Manifest {
                provenance: Provenance::new(serde_json::json!({
                    "command": BENCH_E2E,
                    "arguments": run_args.iter().map(|a| a.to_string_lossy().into_owned()).collect::<Vec<_>>(),
                })),
                ids: ids.clone(),
            };
            let child = |id: &str| -> Vec<std::ffi::OsString> {
                let mut v = run_args.clone();
                v.push("--run-id".into());
                v.push(id.into());
                v
            };
            let failed = |id: &str, ended: &str| {
                let k = ids.iter().position(|x| x == id).unwrap_or(0);
                let t = &tasks[k];
                serde_json::to_value(
                    VARIANTS
                        .iter()
                        .map(|v| TaskRun {
                            task: t.dir.display().to_string(),
                            kind: t.truth.kind.clone(),
                            variant: v.to_string(),
                            success: false,
                            grounded_right: false,
                            asked: false,
                            goal: Vec::new(),
                            reason: Some(format!("the run's process ended: {ended}")),
                            seconds: a.planner.solver().time_limit.as_secs_f64(),
                        })
                        .collect::<Vec<_>>(),
                )
                .unwrap_or_default()
            };
            let exe = std::env::current_exe()
                .map_err(|e| CliError::read(std::path::Path::new("migu"), e))?;
            let children = Children {
                exe,
                args: &child,
                failed: &failed,
                limits: a
                    .shards
                    .limits(a.planner.solver().time_limit.as_secs_f64() * VARIANTS_PER_TASK),
            };
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(a.jobs)
                .build()?;
            let wanted: Vec<&str> = selected.iter().map(|&k| ids[k].as_str()).collect();
            let records = shards::run_missing(dir, &manifest, &wanted, &children, &pool, &bar)?;
            bar.finish_and_clear();
            let per_task: Vec<Vec<TaskRun>> = shards::results_of(records.iter(), dir)?;
            result_of(selected.len(), per_task.into_iter().flatten().collect())
        }
    };
    e2e_finish(
        r,
        &a.report,
        &a.page,
        format!("migu bench e2e {}", a.dir.display()),
        provenance(&format!(
            "{} tasks · seed {} · {} jobs",
            selected.len(),
            a.planner.solver().seed,
            a.jobs
        )),
    )
}

/// The settings' name of the end-to-end benchmark in a results manifest.
pub const BENCH_E2E: &str = "bench-e2e";

/// A task's four variants plan in one process: its limits cover four planning runs.
const VARIANTS_PER_TASK: f64 = 4.0;

/// `migu suite merge` of an end-to-end benchmark's results folders.
pub fn merged(
    dirs: &[PathBuf],
    manifest: &Manifest,
    records: &[shards::RunRecord],
    report: &ReportArgs,
    page: &PageArgs,
) -> Result<ExitCode, CliError> {
    let per_task: Vec<Vec<TaskRun>> = shards::results_of(records.iter(), &dirs[0])?;
    let r = result_of(per_task.len(), per_task.into_iter().flatten().collect());
    e2e_finish(
        r,
        report,
        page,
        "migu bench e2e (merged)".into(),
        shards::merged_line(dirs.len(), manifest),
    )
}

/// The four-variant table (or JSON) and the report page; exit 1 when a plan failed the
/// replay.
fn e2e_finish(
    r: migu::e2e::bench::E2eResult,
    report: &ReportArgs,
    page: &PageArgs,
    title: String,
    meta: String,
) -> Result<ExitCode, CliError> {
    report.report(&r, || table(&r))?;
    page.write(|| Report {
        title,
        meta,
        group_name: "task".into(),
        runs: r
            .runs
            .iter()
            .map(|x| RunPoint {
                group: x.task.clone(),
                series: x.variant.clone(),
                seconds: x.seconds,
                right: x.success,
            })
            .collect(),
        curves: Curves::BySeries,
        tables: vec![Table {
            caption: "Variants".into(),
            header: ["variant", "success", "grounded right", "asked"]
                .map(String::from)
                .to_vec(),
            rows: r
                .variants
                .iter()
                .map(|(name, v)| Row {
                    cells: vec![
                        name.clone(),
                        format!("{:.1}%", 100.0 * v.success),
                        format!("{:.1}%", 100.0 * v.grounded),
                        format!("{:.1}%", 100.0 * v.asked),
                    ],
                    link: None,
                    failed: false,
                })
                .collect(),
        }],
    })?;
    // The variants' failures are the measurement; a plan the replay rejects is a bug.
    Ok(match r.replay_failures() {
        0 => ExitCode::SUCCESS,
        n => {
            eprintln!("{n} plans failed the independent replay");
            ExitCode::from(NO_RESULT)
        }
    })
}
