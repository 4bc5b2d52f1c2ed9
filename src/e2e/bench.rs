//! The paper's planning table in simulation: for every task, the planning success of four
//! grounding variants — semantic only, geometry only, MIGU without clarification, MIGU
//! with clarification (a truthful simulated person answers). A run counts only when its
//! plan passes the replay and its final state satisfies the task's true goal.

use super::contract::{SceneGoal, bind};
use super::errors::Result;
use super::run::ground_in_scene;
use super::truth::{Task, TruthfulAnswers};
use migu_grounding::GestureModel;
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{ScriptedAnswers, Settings};
use migu_tamp::manipulation::{PlanningOptions, SceneOutcome, plan_scene};
use migu_tamp::scene::Scene;
use migu_tamp::solver::SolverConfig;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Mutex;

/// The variants, in the table's order.
pub const VARIANTS: [&str; 4] = [
    "semantic_only",
    "geometry_only",
    "without_clarification",
    "with_clarification",
];

fn settings(variant: &str, base: &Settings) -> Settings {
    match variant {
        "semantic_only" => Settings {
            model: Some(GestureModel::Uniform),
            never_ask: true,
            ..*base
        },
        "geometry_only" => Settings {
            uniform_semantics: true,
            never_ask: true,
            ..*base
        },
        "without_clarification" => Settings {
            never_ask: true,
            ..*base
        },
        _ => *base,
    }
}

/// One variant on one task.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TaskRun {
    /// The task folder.
    pub task: String,
    /// What the task tests, when its truth says.
    pub kind: Option<String>,
    /// The variant.
    pub variant: String,
    /// Planned, replayed and the true goal achieved.
    pub success: bool,
    /// Every reference grounded to the scene id the person meant.
    pub grounded_right: bool,
    /// Whether a question was asked.
    pub asked: bool,
    /// The goal planned for, as literals.
    pub goal: Vec<String>,
    /// Why it failed, when it did.
    pub reason: Option<String>,
    /// Grounding and planning (s); a goal another variant planned already counts its
    /// planning time as measured then.
    pub seconds: f64,
}

/// A variant over every task.
#[derive(Debug, Clone, Default, Serialize)]
pub struct VariantSummary {
    /// Share of tasks planned with the true goal achieved.
    pub success: f64,
    /// Share of tasks whose references were all grounded right.
    pub grounded: f64,
    /// Share of tasks on which a question was asked.
    pub asked: f64,
}

/// The table.
#[derive(Debug, Clone, Serialize)]
pub struct E2eResult {
    /// Number of tasks.
    pub tasks: usize,
    /// Per variant.
    pub variants: BTreeMap<String, VariantSummary>,
    /// Per kind of task (each part of `semantic/pick`: `semantic`, `pick`), then variant.
    pub by_kind: BTreeMap<String, BTreeMap<String, VariantSummary>>,
    /// Every run.
    pub runs: Vec<TaskRun>,
}

/// The outcome of planning one goal on one scene: success and the reason if not.
/// Whether a plan achieved the true goal, why not, and the seconds planning took.
type Planned = (bool, Option<String>, f64);

/// Runs every variant on every task, `jobs` tasks at a time; plans of the same goal on the
/// same scene are made once.
pub fn evaluate(
    tasks: &[Task],
    base: &Settings,
    solver: &SolverConfig,
    planning: &PlanningOptions,
    jobs: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<E2eResult> {
    let cache: Mutex<BTreeMap<String, Planned>> = Mutex::new(BTreeMap::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| super::E2eError::Task {
            path: "--jobs".into(),
            message: format!("no thread pool: {e}"),
        })?;
    let per_task: Vec<Result<Vec<TaskRun>>> = pool.install(|| {
        tasks
            .par_iter()
            .map(|t| {
                let r = task_runs(t, base, solver, planning, &cache);
                progress();
                r
            })
            .collect()
    });
    let mut runs = Vec::new();
    for r in per_task {
        runs.extend(r?);
    }
    Ok(result_of(tasks.len(), runs))
}

/// The four-variant table of `runs` (every variant of `tasks` tasks).
pub fn result_of(tasks: usize, runs: Vec<TaskRun>) -> E2eResult {
    let all: Vec<&TaskRun> = runs.iter().collect();
    let variants = summarise(&all);
    let mut kinds: BTreeMap<String, Vec<&TaskRun>> = BTreeMap::new();
    for r in &runs {
        for part in r.kind.iter().flat_map(|k| k.split('/')) {
            kinds.entry(part.to_string()).or_default().push(r);
        }
    }
    let by_kind = kinds
        .iter()
        .map(|(k, rs)| (k.clone(), summarise(rs)))
        .collect();
    E2eResult {
        tasks,
        variants,
        by_kind,
        runs,
    }
}

/// The shares of `runs` (every variant of the same tasks) per variant.
fn summarise(runs: &[&TaskRun]) -> BTreeMap<String, VariantSummary> {
    VARIANTS
        .iter()
        .map(|v| {
            let mine: Vec<&&TaskRun> = runs.iter().filter(|r| r.variant == *v).collect();
            let n = mine.len().max(1) as f64;
            let share =
                |f: &dyn Fn(&TaskRun) -> bool| mine.iter().filter(|r| f(r)).count() as f64 / n;
            let s = VariantSummary {
                success: share(&|r| r.success),
                grounded: share(&|r| r.grounded_right),
                asked: share(&|r| r.asked),
            };
            (v.to_string(), s)
        })
        .collect()
}

fn task_runs(
    t: &Task,
    base: &Settings,
    solver: &SolverConfig,
    planning: &PlanningOptions,
    cache: &Mutex<BTreeMap<String, Planned>>,
) -> Result<Vec<TaskRun>> {
    let scene = Scene::load(&t.scene)?;
    let mut obs = Observation::load(&t.observation)?;
    bind(&mut obs, &scene, &t.observation.display().to_string())?;
    let mut out = Vec::new();
    for v in VARIANTS {
        let s = settings(v, base);
        let mut truthful = TruthfulAnswers::new(&obs, &t.truth);
        let mut none = ScriptedAnswers::default();
        let answers: &mut dyn migu_grounding::pipeline::Answerer = if v == "with_clarification" {
            &mut truthful
        } else {
            &mut none
        };
        let started = std::time::Instant::now();
        let (g, questions, goal) = ground_in_scene(&scene, &obs, &s, None, answers)?;
        let grounding_s = started.elapsed().as_secs_f64();
        let chosen: Vec<Option<String>> = g
            .references
            .iter()
            .map(|r| {
                r.named
                    .clone()
                    .or_else(|| r.chosen.and_then(|h| obs.vlm.candidates[h].id.clone()))
            })
            .collect();
        let grounded_right = chosen.len() == t.truth.references.len()
            && chosen
                .iter()
                .zip(&t.truth.references)
                .all(|(c, m)| c.as_deref().is_some_and(|c| c.eq_ignore_ascii_case(m)));
        let (success, reason, literals, planning_s) = match goal {
            Ok(goal) => {
                let (ok, why, seconds) = plan_goal(t, &scene, &goal, solver, planning, cache);
                (ok, why, goal.literals, seconds)
            }
            Err(why) => (false, Some(format!("no goal: {why}")), Vec::new(), 0.0),
        };
        out.push(TaskRun {
            task: t.dir.display().to_string(),
            kind: t.truth.kind.clone(),
            variant: v.to_string(),
            success,
            grounded_right,
            asked: !questions.is_empty(),
            goal: literals,
            reason,
            seconds: grounding_s + planning_s,
        });
    }
    Ok(out)
}

fn plan_goal(
    t: &Task,
    scene: &Scene,
    goal: &SceneGoal,
    solver: &SolverConfig,
    planning: &PlanningOptions,
    cache: &Mutex<BTreeMap<String, Planned>>,
) -> Planned {
    let key = format!(
        "{}|{}",
        t.scene.display(),
        serde_json::to_string(goal).unwrap_or_default()
    );
    if let Some(hit) = cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
        return hit;
    }
    let started = std::time::Instant::now();
    let (ok, why) = match plan_scene(&goal.apply(scene), solver, planning) {
        Ok(SceneOutcome::Plan(p)) => {
            let unmet: Vec<&String> = t
                .truth
                .goal
                .iter()
                .filter(|l| {
                    !p.final_state
                        .satisfies(scene, &t.truth.points, l)
                        .unwrap_or(false)
                })
                .collect();
            if unmet.is_empty() {
                (true, None)
            } else {
                (
                    false,
                    Some(format!(
                        "planned, but the true goal {unmet:?} does not hold"
                    )),
                )
            }
        }
        Ok(SceneOutcome::NoPlan(f)) => (false, Some(format!("no plan: {}", f.reason))),
        Ok(SceneOutcome::ReplayFailed(why)) => (false, Some(format!("{REPLAY_FAILED}: {why}"))),
        Err(e) => (false, Some(format!("refused: {e}"))),
    };
    let planned = (ok, why, started.elapsed().as_secs_f64());
    if let Ok(mut c) = cache.lock() {
        c.insert(key, planned.clone());
    }
    planned
}

/// How the reason of a run whose plan the independent replay rejected begins.
pub const REPLAY_FAILED: &str = "replay failed";

impl E2eResult {
    /// Runs whose plan failed the independent replay (each a bug to report).
    pub fn replay_failures(&self) -> usize {
        self.runs
            .iter()
            .filter(|r| {
                r.reason
                    .as_deref()
                    .is_some_and(|w| w.starts_with(REPLAY_FAILED))
            })
            .count()
    }
}

/// The table as text.
pub fn table(r: &E2eResult) -> String {
    let mut out = format!(
        "{} tasks\n{:<24} {:>9} {:>9} {:>7}\n",
        r.tasks, "variant", "success", "grounded", "asked"
    );
    for v in VARIANTS {
        let s = &r.variants[v];
        out += &format!(
            "{v:<24} {:>8.1}% {:>8.1}% {:>6.1}%\n",
            100.0 * s.success,
            100.0 * s.grounded,
            100.0 * s.asked
        );
    }
    if !r.by_kind.is_empty() {
        out += &format!("\nsuccess by kind\n{:<12}", "kind");
        for v in VARIANTS {
            out += &format!(" {v:>22}");
        }
        out += "\n";
        for (k, by) in &r.by_kind {
            out += &format!("{k:<12}");
            for v in VARIANTS {
                out += &format!(" {:>21.1}%", 100.0 * by[v].success);
            }
            out += "\n";
        }
    }
    out
}
