//! `migu plan` and `migu suite`: the TAMP solver on scenes of the tabletop and mobile domains.

use super::CliError;
use super::contract::NO_RESULT;
use super::e2e::PlannerArgs;
use super::output::{ReportArgs, emit_json};
use clap::Args;
use migu_tamp::benchmark::{BenchmarkFiles, BenchmarkProblem};
use migu_tamp::manipulation::{SceneOutcome, ScenePlan, Value, plan_scene};
use migu_tamp::scene::Scene;
use migu_tamp::solver::{SolverAlgorithm, SolverConfig};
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
    /// Fetch's base instead of the benchmark's base pose (the PR2's) or the pose chosen when
    /// Fetch's arm misses a place from it: x and y in metres, heading in degrees
    /// (`--base 1.3,0,180` faces the Hanoi table from its far side).
    #[arg(long, value_name = "X,Y,HEADING", value_parser = base_pose, allow_hyphen_values = true)]
    base: Option<[f64; 3]>,
}

impl BenchmarkArgs {
    /// Refuses these flags for a scene that is not a TAMP-benchmark problem, naming the flag.
    fn refuse_unused(&self) -> Result<(), CliError> {
        let given = [
            ("--domain", self.domain.is_some()),
            ("--problem", self.problem.is_some()),
            ("--name", !self.names.is_empty()),
            ("--write-scene", self.write_scene.is_some()),
            ("--base", self.base.is_some()),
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

fn base_pose(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let numbers: Option<Vec<f64>> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    match numbers.as_deref() {
        Some(&[x, y, heading]) => Ok([x, y, heading.to_radians()]),
        _ => Err(format!(
            "expected X,Y,HEADING (metres, metres, degrees; finite), such as 1.3,0,180, found `{s}`"
        )),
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
    let options = migu_tamp::benchmark::LoadOptions {
        names: args.names.iter().cloned().collect(),
        base: args.base,
    };
    let b = migu_tamp::benchmark::load(&files, &options).map_err(migu_tamp::TampError::from)?;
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

pub fn config(seed: u64, time_limit: f64, algorithm: SolverAlgorithm) -> SolverConfig {
    SolverConfig {
        seed,
        algorithm,
        time_limit: Duration::from_secs_f64(time_limit),
        ..Default::default()
    }
}

/// A scene refused as it is planned (its start in collision, a goal not of its domain),
/// named by its file.
pub fn refused(scene: &str, e: migu_tamp::TampError) -> CliError {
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

/// A replayed plan as `migu plan --out` writes it.
pub fn planned_json(
    scene: &str,
    p: &ScenePlan,
    algorithm: SolverAlgorithm,
    seed: u64,
) -> serde_json::Value {
    serde_json::json!({
        "scene": scene, "status": "planned", "domain": p.domain,
        "algorithm": algorithm, "seed": seed,
        "steps": p.steps, "cost": p.cost, "statistics": p.statistics,
        "replay": "passed",
    })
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
    let planning = a.planner.planning();
    let mut outcome = match &benchmark {
        Some(b) => b.plan(&solver, &planning),
        None => plan_scene(&scene, &solver, &planning),
    }
    .map_err(|e| refused(&name, e))?;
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
            let mut json = planned_json(&name, p, solver.algorithm, solver.seed);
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
