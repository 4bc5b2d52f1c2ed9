//! Planning a scene end to end: the scene's domain, its task and streams, the solver, then
//! the independent replay; the plan as it is written out.

use super::replay::FinalState;
use super::value::Value;
use super::{BaseSampler, DomainSpec, registry, replay, task};
use crate::errors::Result;
use crate::errors::TampError;
use crate::scene::Scene;
use crate::solver::{Solved, SolverConfig, SolverStatistics, TampFailure, solve};
use serde::Serialize;
use std::collections::BTreeMap;

/// Choices of the manipulation streams that are not the solver's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PlanningOptions {
    /// How the mobile domain draws base-pose candidates.
    pub base_sampler: BaseSampler,
    /// Time every trajectory through its waypoints, stopping at each, instead of blending
    /// its corners by up to [`crate::motion::DEFAULT_DEVIATION`].
    pub stop_at_waypoints: bool,
}

/// What [`plan_scene`] returns when a plan was found and replayed.
#[derive(Debug, Clone, Serialize)]
pub struct ScenePlan {
    /// The domain planned in (`tabletop` or `mobile`).
    pub domain: &'static str,
    /// The plan with every argument's value.
    pub steps: Vec<PlanStepOut>,
    /// The plan's cost (its length: the domains have unit costs).
    pub cost: f64,
    /// Solver statistics.
    pub statistics: SolverStatistics,
    /// Where the objects are after the plan, as the replay found them.
    pub final_state: FinalState,
}

/// One step of a written plan.
#[derive(Debug, Clone, Serialize)]
pub struct PlanStepOut {
    /// The action.
    pub action: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// The continuous value of each argument that has one.
    pub values: BTreeMap<String, Value>,
}

/// How a scene's planning ended.
#[derive(Debug, Clone)]
pub enum SceneOutcome {
    /// A plan that passed the symbolic and geometric replay.
    Plan(ScenePlan),
    /// No plan, with the reason.
    NoPlan(TampFailure),
    /// A plan was found but the independent replay rejected it (a bug to report).
    ReplayFailed(crate::ReplayError),
}

/// Refuses a scene whose start is in collision, naming the pair and how deep they overlap:
/// the robot against the world or itself, an object against an obstacle or another object.
fn check_start(
    robot: &migu_robots::Robot,
    scene: &Scene,
    spec: DomainSpec,
    checker: &mut crate::Checker,
    start: &[f64],
) -> Result<()> {
    use crate::geometry::WorldShape;
    let mm = |d: f64| format!("{:.1} mm", 1e3 * d);
    if let Some(c) = checker.contact(start) {
        let deepest = crate::recheck::Rechecker::new(robot, scene, spec.arm_group)
            .ok()
            .and_then(|r| r.deepest_contact(start));
        let how = match deepest {
            Some((a, b, d)) if (a == c.body && b == c.other) || (a == c.other && b == c.body) => {
                format!("overlap by {}", mm(d))
            }
            Some((a, b, d)) => format!("touch (the deepest contact: `{a}` and `{b}`, {})", mm(d)),
            None => "touch".into(),
        };
        return Err(TampError::Query(format!(
            "robot.configuration: the start is in collision: `{}` and `{}` {how}",
            c.body, c.other
        )));
    }
    let placed: Vec<(String, WorldShape)> = scene
        .objects
        .iter()
        .filter(|o| scene.held.as_ref().is_none_or(|h| h.object != o.name))
        .map(|o| {
            (
                o.name.clone(),
                WorldShape::new(&o.name, &o.shape, &o.pose.isometry()),
            )
        })
        .collect();
    let fixed: Vec<WorldShape> = scene
        .obstacles
        .iter()
        .map(|o| WorldShape::new(&o.name, &o.shape, &o.pose.isometry()))
        .collect();
    for (i, (name, a)) in placed.iter().enumerate() {
        let others = fixed.iter().chain(placed[i + 1..].iter().map(|(_, b)| b));
        for b in others {
            let d = crate::recheck::depth(&a.shape_pose, &*a.shape, &b.shape_pose, &*b.shape);
            if d > super::TOUCH_TOLERANCE {
                return Err(TampError::Query(format!(
                    "objects: `{name}` and `{}` overlap by {} at the start",
                    b.name,
                    mm(d)
                )));
            }
        }
    }
    Ok(())
}

/// Plans a scene in the domain it names: the task, the streams, the solver, then the
/// geometric replay. `Err` is a scene that cannot be planned as given (its start in
/// collision, a goal the domain cannot express, a stream given a value of the wrong kind).
pub fn plan_scene(
    scene: &Scene,
    config: &SolverConfig,
    options: &PlanningOptions,
) -> Result<SceneOutcome> {
    let spec = DomainSpec::of(scene);
    let robot = migu_robots::Robot::named(&scene.robot.name)?;
    let mut checker = crate::Checker::new(&robot, scene, spec.arm_group)?;
    let start = checker.start();
    check_start(&robot, scene, spec, &mut checker, &start)?;
    let task = task(scene, spec, &start)?;
    if let Some(reason) = super::disproof(&robot, scene, spec) {
        return Ok(SceneOutcome::NoPlan(TampFailure {
            reason,
            statistics: SolverStatistics::default(),
        }));
    }
    let reg = registry(&robot, scene, spec, options.base_sampler)?;
    let mut plan = match solve(&task, &reg, config)? {
        Solved::Plan(p) => p,
        Solved::NoPlan(f) => return Ok(SceneOutcome::NoPlan(f)),
    };
    if !options.stop_at_waypoints {
        let deviation = crate::motion::DEFAULT_DEVIATION;
        if let Err(why) =
            super::retime::blend_plan(&robot, scene, spec, &start, &mut plan, deviation)
        {
            return Ok(SceneOutcome::ReplayFailed(crate::ReplayError(why)));
        }
    }
    let final_state = match replay(&robot, scene, spec, &start, &plan) {
        Ok(last) => last,
        Err(why) => return Ok(SceneOutcome::ReplayFailed(why)),
    };
    let value = |n: &str| {
        plan.value(n)
            .cloned()
            .or_else(|| task.values.get(n).cloned())
    };
    Ok(SceneOutcome::Plan(ScenePlan {
        domain: spec.name,
        steps: plan
            .steps
            .iter()
            .map(|s| PlanStepOut {
                action: s.action.clone(),
                args: s.args.clone(),
                values: s
                    .args
                    .iter()
                    .filter_map(|a| value(a).map(|v| (a.clone(), v)))
                    .collect(),
            })
            .collect(),
        cost: plan.cost,
        statistics: plan.statistics,
        final_state,
    }))
}
