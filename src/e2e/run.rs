//! One instruction to one plan: the observation grounded, questions put to a person (or
//! answered from a script), the grounded goal made a goal of the scene's domain, planned,
//! and replayed.

use super::contract::{SceneGoal, scene_goal};
use super::errors::{E2eError, Result};
use super::llm::{LlmConfig, score, split};
use migu_grounding::decision::Query;
use migu_grounding::instruction::parse;
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::{Answerer, Grounding, Settings, ground_with};
use migu_grounding::summary::GroundingSummary;
use migu_tamp::manipulation::{PlanningOptions, SceneOutcome, ScenePlan, plan_scene};
use migu_tamp::scene::Scene;
use migu_tamp::solver::SolverConfig;
use serde::Serialize;
use std::time::Instant;

/// Settings of a run: the grounding's, the solver's and the streams'.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The grounding pipeline.
    pub grounding: Settings,
    /// The TAMP solver (seed, time limit, algorithm).
    pub solver: SolverConfig,
    /// The manipulation streams.
    pub planning: PlanningOptions,
    /// A language model for the instruction's split and the candidates' scores (the
    /// deterministic rules and the observation's confidences without one).
    pub llm: Option<LlmConfig>,
}

/// A question put to the person and the answer given (`None`: none was available).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exchange {
    /// The reference asked about.
    pub reference: usize,
    /// The question.
    pub question: String,
    /// The answer.
    pub answer: Option<bool>,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// A plan that passed the replay.
    Planned,
    /// A question that no answer was available for.
    Question,
    /// The grounded references make no goal of the scene's domain.
    Refused,
    /// The solver found no plan.
    NoPlan,
    /// A plan failed the independent replay (a bug to report).
    ReplayFailed,
}

/// Seconds spent, by stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timing {
    /// Observation to goal (depth, keyframes, fusion, decision).
    pub grounding_s: f64,
    /// Goal to replayed plan.
    pub planning_s: f64,
}

/// Everything a run found.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// How it ended.
    pub status: RunStatus,
    /// Why it ended without a plan.
    pub reason: Option<String>,
    /// Who split the instruction and scored the candidates: `rules` (and the observation's
    /// confidences) or `llm:MODEL`.
    pub language: String,
    /// The belief per reference and candidate, the decisions and the grounded goal.
    pub grounding: GroundingSummary,
    /// Questions asked and answers given, in order.
    pub questions: Vec<Exchange>,
    /// The goal planned for.
    pub goal: Option<SceneGoal>,
    /// The plan, replayed.
    pub plan: Option<ScenePlan>,
    /// Time by stage.
    pub timing: Timing,
    /// The grounding in full (the summary above is what is written).
    #[serde(skip)]
    pub detail: Grounding,
}

struct Recording<'a> {
    inner: &'a mut dyn Answerer,
    log: Vec<Exchange>,
}

impl Answerer for Recording<'_> {
    fn answer(&mut self, reference: usize, q: &Query) -> Option<bool> {
        let a = self.inner.answer(reference, q);
        self.log.push(Exchange {
            reference,
            question: q.question.clone(),
            answer: a,
        });
        a
    }
}

/// Why grounding in a scene made no scene goal.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NoSceneGoal {
    /// A question is waiting for its answer.
    #[error("a question is waiting for its answer")]
    Pending,
    /// The grounded references make no goal of the scene's domain: why.
    #[error("{0}")]
    Refused(String),
}

/// What grounding in a scene gives: the grounding, the questions asked, and the scene goal
/// or why there is none.
pub type SceneGrounding = (
    Grounding,
    Vec<Exchange>,
    std::result::Result<SceneGoal, NoSceneGoal>,
);

/// The grounding of `obs` (already bound to `scene`, see [`super::contract::bind`]) and, if
/// it makes a goal, the scene goal. With `llm`, the model splits the instruction and scores
/// the candidates.
pub fn ground_in_scene(
    scene: &Scene,
    obs: &Observation,
    settings: &Settings,
    llm: Option<&LlmConfig>,
    answers: &mut dyn Answerer,
) -> Result<SceneGrounding> {
    let mut rec = Recording {
        inner: answers,
        log: Vec::new(),
    };
    let g = match llm {
        None => ground_with(obs, settings, parse(&obs.instruction), &mut rec)?,
        Some(cfg) => {
            let instruction = split(cfg, &obs.instruction)?;
            let mut scored = obs.clone();
            score(cfg, &instruction, &mut scored)?;
            ground_with(&scored, settings, instruction, &mut rec)?
        }
    };
    let goal = match (&g.goal, &g.refused, &g.pending) {
        (Some(goal), _, _) => match scene_goal(scene, goal) {
            Ok(sg) => Ok(sg),
            Err(E2eError::Refused(why)) => Err(NoSceneGoal::Refused(why)),
            Err(e) => return Err(e),
        },
        (None, Some(why), _) => Err(NoSceneGoal::Refused(why.clone())),
        (None, None, _) => Err(NoSceneGoal::Pending),
    };
    Ok((g, rec.log, goal))
}

/// Runs an instruction end to end on a scene.
pub fn run(
    scene: &Scene,
    obs: &Observation,
    options: &RunOptions,
    answers: &mut dyn Answerer,
) -> Result<RunReport> {
    let t = Instant::now();
    let (g, questions, goal) = ground_in_scene(
        scene,
        obs,
        &options.grounding,
        options.llm.as_ref(),
        answers,
    )?;
    let grounding_s = t.elapsed().as_secs_f64();
    let mut report = RunReport {
        status: RunStatus::Question,
        reason: None,
        language: options
            .llm
            .as_ref()
            .map_or("rules".into(), |c| format!("llm:{}", c.model)),
        grounding: GroundingSummary::new(obs, &g, false),
        questions,
        goal: None,
        plan: None,
        timing: Timing {
            grounding_s,
            planning_s: 0.0,
        },
        detail: g.clone(),
    };
    if let Some(q) = &g.pending {
        report.reason = Some(q.question.clone());
        return Ok(report);
    }
    let goal = match goal {
        Ok(goal) => goal,
        Err(why) => {
            report.status = RunStatus::Refused;
            report.reason = Some(why.to_string());
            return Ok(report);
        }
    };
    let t = Instant::now();
    let outcome = plan_scene(&goal.apply(scene), &options.solver, &options.planning);
    report.timing.planning_s = t.elapsed().as_secs_f64();
    report.goal = Some(goal);
    match outcome {
        Ok(SceneOutcome::Plan(p)) => {
            report.status = RunStatus::Planned;
            report.plan = Some(p);
        }
        Ok(SceneOutcome::NoPlan(f)) => {
            report.status = RunStatus::NoPlan;
            report.reason = Some(f.reason);
        }
        Ok(SceneOutcome::ReplayFailed(why)) => {
            report.status = RunStatus::ReplayFailed;
            report.reason = Some(why.to_string());
        }
        // The goal came from grounding: a goal the domain cannot express is refused.
        Err(e) => {
            report.status = RunStatus::Refused;
            report.reason = Some(e.to_string());
        }
    }
    Ok(report)
}
