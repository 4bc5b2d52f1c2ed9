//! Plans as `migu plan --out` writes them, read back and re-checked against their scene by the
//! independent replay: for a plan edited by hand, made by another tool, or kept from an
//! earlier version.

use super::replay::FinalState;
use super::timeline::Timeline;
use super::value::Value;
use super::{DomainSpec, replay};
use crate::errors::{ReplayError, Result, TampError};
use crate::scene::Scene;
use crate::solver::{SolverStatistics, TampSolution, TampStep};
use migu_robots::Robot;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A written plan: its domain and its steps with their arguments' values.
#[derive(Debug, Clone, Deserialize)]
pub struct WrittenPlan {
    /// The domain it was planned in (`tabletop` or `mobile`), when written.
    #[serde(default)]
    pub domain: Option<String>,
    /// The steps in order.
    pub steps: Vec<WrittenStep>,
}

/// One step of a written plan.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrittenStep {
    /// The action.
    pub action: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// The value of each argument that has one.
    #[serde(default)]
    pub values: BTreeMap<String, Value>,
}

impl WrittenPlan {
    /// Reads a written plan from JSON text named `file`; errors name the field.
    pub fn from_json(file: &str, text: &str) -> Result<WrittenPlan> {
        let de = &mut serde_json::Deserializer::from_str(text);
        serde_path_to_error::deserialize(de).map_err(|e| TampError::Scene {
            file: file.to_string(),
            path: match e.path().to_string() {
                p if p == "." => "(top level)".into(),
                p => p,
            },
            message: e.into_inner().to_string(),
        })
    }

    /// The plan as the replay takes it, its values checked against the robot's groups: each
    /// configuration and waypoint has one finite number per joint of its group.
    fn solution(&self, file: &str, robot: &Robot, spec: DomainSpec) -> Result<TampSolution<Value>> {
        let bad = |path: String, message: String| TampError::Scene {
            file: file.to_string(),
            path,
            message,
        };
        let arm = robot.group(spec.arm_group)?.variables.len();
        let dims = |group: &str| match group {
            g if g == spec.arm_group => Some(arm),
            super::world::BASE_GROUP if spec.mobile => Some(3),
            _ => None,
        };
        let finite = |v: &[f64], n: usize, path: &str| {
            if v.len() != n {
                return Err(bad(
                    path.to_string(),
                    format!("expected {n} numbers, found {}", v.len()),
                ));
            }
            match v
                .iter()
                .find(|x| !(x.is_finite() && x.abs() <= crate::scene::MAX_COORDINATE))
            {
                Some(x) => Err(bad(
                    path.to_string(),
                    format!("expected finite numbers, found {x}"),
                )),
                None => Ok(()),
            }
        };
        let mut values: BTreeMap<String, Value> = BTreeMap::new();
        for (i, s) in self.steps.iter().enumerate() {
            for (name, v) in &s.values {
                let path = format!("steps[{i}].values.{name}");
                if !s.args.contains(name) {
                    return Err(bad(
                        path,
                        format!("`{name}` is not an argument of the step"),
                    ));
                }
                match v {
                    Value::Conf { q } => finite(q, arm, &format!("{path}.q"))?,
                    Value::BaseConf { xyyaw } => finite(xyyaw, 3, &format!("{path}.xyyaw"))?,
                    Value::Pose { pose } | Value::Grasp { grasp: pose, .. } => {
                        finite(&pose.xyz, 3, &format!("{path}.pose.xyz"))?;
                        let q = pose.isometry().rotation.coords;
                        if !q.iter().all(|x| x.is_finite()) {
                            return Err(bad(path, "expected a finite rotation".into()));
                        }
                    }
                    Value::Traj {
                        group,
                        path: wps,
                        base,
                        timed,
                        approach,
                        approach_segments,
                        ..
                    } => {
                        if *approach && super::split_approach(wps, *approach_segments).is_none() {
                            return Err(bad(
                                format!("{path}.approach_segments"),
                                format!(
                                    "expected at least 1 and fewer than the path's {} waypoints, found {approach_segments}",
                                    wps.len()
                                ),
                            ));
                        }
                        let n = dims(group).ok_or_else(|| {
                            bad(
                                format!("{path}.group"),
                                format!("`{group}` is not a group this domain moves"),
                            )
                        })?;
                        for (k, w) in wps.iter().enumerate() {
                            finite(w, n, &format!("{path}.path[{k}]"))?;
                        }
                        if let Some(t) = timed {
                            t.check(n).map_err(|m| bad(format!("{path}.timed"), m))?;
                        }
                        if let Some(b) = base {
                            finite(b, 3, &format!("{path}.base"))?;
                        }
                    }
                    Value::Point { xyz, radius, .. } => {
                        finite(xyz, 3, &format!("{path}.xyz"))?;
                        finite(&[*radius], 1, &format!("{path}.radius"))?;
                    }
                }
                match values.get(name) {
                    Some(first) if first != v => {
                        return Err(bad(
                            path,
                            format!("differs from `{name}` in an earlier step"),
                        ));
                    }
                    _ => {
                        values.insert(name.clone(), v.clone());
                    }
                }
            }
        }
        Ok(TampSolution {
            steps: self
                .steps
                .iter()
                .map(|s| TampStep {
                    action: s.action.clone(),
                    args: s.args.clone(),
                })
                .collect(),
            values,
            cost: self.steps.len() as f64,
            statistics: SolverStatistics::default(),
        })
    }
}

/// A written plan as the replay takes it, with the robot and the arm group's start, after
/// checking it is of the scene's domain.
fn prepared(
    scene: &Scene,
    plan: &WrittenPlan,
    file: &str,
) -> Result<(Robot, DomainSpec, Vec<f64>, TampSolution<Value>)> {
    let spec = DomainSpec::of(scene);
    if let Some(d) = &plan.domain
        && d != spec.name
    {
        return Err(TampError::Scene {
            file: file.to_string(),
            path: "domain".into(),
            message: format!(
                "the plan is of the `{d}` domain, the scene of `{}`",
                spec.name
            ),
        });
    }
    let robot = Robot::named(&scene.robot.name)?;
    let start = crate::Checker::new(&robot, scene, spec.arm_group)?.start();
    let solution = plan.solution(file, &robot, spec)?;
    Ok((robot, spec, start, solution))
}

/// Re-checks a written plan against `scene` by the independent replay (every path among the
/// objects where they stand, at the replay's resolution, and the scene's goal at the end).
/// `Err` is a plan that cannot be read as one of this scene's domain; `Ok(Err)` one the
/// replay rejects.
pub fn check_written(
    scene: &Scene,
    plan: &WrittenPlan,
    file: &str,
) -> Result<std::result::Result<FinalState, ReplayError>> {
    let (robot, spec, start, solution) = prepared(scene, plan, file)?;
    Ok(replay(&robot, scene, spec, &start, &solution))
}

/// The timeline of a written plan in `scene`, sampled `rate` times a second (see
/// [`timeline`](super::timeline::timeline)); it does not re-check the plan.
pub fn timeline_written(
    scene: &Scene,
    plan: &WrittenPlan,
    file: &str,
    rate: f64,
) -> Result<Timeline> {
    let (robot, spec, start, solution) = prepared(scene, plan, file)?;
    super::timeline::timeline(&robot, scene, spec, &start, &solution, rate).map_err(|m| {
        TampError::Scene {
            file: file.to_string(),
            path: "steps".into(),
            message: m,
        }
    })
}
