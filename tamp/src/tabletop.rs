//! The Fetch tabletop domain: a scene file becomes a TAMP task (`domains/tabletop/domain.pddl`
//! and `stream.pddl`, objects and goal from the scene), with Rust streams for grasps,
//! placements, inverse kinematics and motions, and an independent replay of plans.

mod placement;
mod replay;
mod streams;

pub use replay::replay;
pub use streams::registry;

use crate::motion::Trajectory;
use crate::scene::{Pose, Scene, half_height};
use crate::solver::TampProblem;
use migu_robots::model::Shape;
use nalgebra::Isometry3;
use serde::Serialize;
use std::collections::BTreeMap;

/// The domain file.
pub const DOMAIN: &str = include_str!("../../domains/tabletop/domain.pddl");
/// The stream file.
pub const STREAMS: &str = include_str!("../../domains/tabletop/stream.pddl");
/// The group that manipulates.
pub const GROUP: &str = "arm_with_torso";

/// A value of the tabletop world.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TableValue {
    /// An object's pose in the world.
    Pose {
        /// The pose.
        pose: Pose,
    },
    /// An object's pose in the tool frame, and how it is approached.
    Grasp {
        /// Object in the tool frame.
        grasp: Pose,
        /// `top` or `side`.
        kind: String,
    },
    /// Positions of the manipulation group.
    Conf {
        /// Joint positions of [`GROUP`].
        q: Vec<f64>,
    },
    /// A path of the group, with the object carried along it.
    Traj {
        /// Waypoints.
        path: Vec<Vec<f64>>,
        /// The object held along the path and its grasp.
        attached: Option<(String, Pose)>,
        /// The object the path reaches for (ignored by collision tests: it is being grasped).
        target: Option<String>,
        /// The timed trajectory (motions only; approaches are executed slowly).
        #[serde(skip_serializing_if = "Option::is_none")]
        timed: Option<Trajectory>,
        /// The movables (and poses) a motion was planned and re-checked among: clear of them
        /// by construction, so their collision tests need not run again.
        #[serde(skip)]
        among: BTreeMap<String, Pose>,
    },
    /// A goal point and its radius.
    Point {
        /// Position.
        xyz: [f64; 3],
        /// Radius.
        radius: f64,
    },
}

impl TableValue {
    /// The isometry of a pose or grasp value.
    pub fn isometry(&self) -> Option<Isometry3<f64>> {
        match self {
            TableValue::Pose { pose } | TableValue::Grasp { grasp: pose, .. } => {
                Some(pose.isometry())
            }
            _ => None,
        }
    }
}

/// Where an object rests: on a surface (its name) or on another object.
pub fn support_of(scene: &Scene, shape: &Shape, pose: &Isometry3<f64>) -> Option<String> {
    let hh = half_height(shape);
    let z = pose.translation.z - hh;
    for s in &scene.surfaces {
        let Some((surf, obstacle)) = scene.surface(&s.name) else {
            continue;
        };
        let top = obstacle.pose.isometry();
        let local = top.inverse() * nalgebra::Point3::from(pose.translation.vector);
        let top_z = top.translation.z + half_height(&obstacle.shape);
        let inside = (surf.min[0]..=surf.max[0]).contains(&(local.x))
            && (surf.min[1]..=surf.max[1]).contains(&(local.y));
        if inside && (z - top_z).abs() < 2e-3 {
            return Some(s.name.clone());
        }
    }
    None
}

/// Whether an object at `p` rests on another at `below` (centred within 2 cm, its bottom at
/// most 2 mm above the other's top).
pub fn rests_on(
    shape: &Shape,
    p: &Isometry3<f64>,
    below_shape: &Shape,
    below: &Isometry3<f64>,
) -> bool {
    let gap = p.translation.z - half_height(shape) - below.translation.z - half_height(below_shape);
    let dxy = (p.translation.vector - below.translation.vector)
        .xy()
        .norm();
    (-1e-4..=2e-3).contains(&gap) && dxy < 0.02
}

/// How far toward the grasp an approach is collision-checked with the carried object: the
/// instant of contact with the support is not a collision.
pub const SHORT_OF_CONTACT: f64 = 0.85;

/// The configuration [`SHORT_OF_CONTACT`] of the way from the pre-grasp to the grasp.
pub fn short_of_contact(pre: &[f64], grasp: &[f64]) -> Vec<f64> {
    pre.iter()
        .zip(grasp)
        .map(|(a, b)| a + SHORT_OF_CONTACT * (b - a))
        .collect()
}

/// The task of a scene: the tabletop domain and streams, the scene's objects, surfaces,
/// points and start, and its goal literals. Errors name the scene and what is wrong.
pub fn task(scene: &Scene, start: &[f64]) -> Result<TampProblem<TableValue>, String> {
    let domain =
        migu_pddl::parse_domain("tabletop/domain.pddl", DOMAIN).map_err(|e| e.to_string())?;
    let streams =
        migu_pddl::parse_stream_file("tabletop/stream.pddl", STREAMS).map_err(|e| e.to_string())?;
    let mut values = BTreeMap::new();
    let mut objects = vec!["q0".to_string()];
    let mut init = vec![
        "(Conf q0)".to_string(),
        "(AtConf q0)".into(),
        "(HandEmpty)".into(),
        "(CanMove)".into(),
    ];
    values.insert("q0".to_string(), TableValue::Conf { q: start.to_vec() });
    let lower = |s: &str| s.to_lowercase();
    for s in &scene.surfaces {
        objects.push(lower(&s.name));
        init.push(format!("(Surface {})", lower(&s.name)));
    }
    for (name, p) in &scene.points {
        objects.push(lower(name));
        init.push(format!("(Point {})", lower(name)));
        values.insert(
            lower(name),
            TableValue::Point {
                xyz: p.xyz,
                radius: p.radius,
            },
        );
    }
    let held = scene.held.as_ref().map(|h| lower(&h.object));
    for o in &scene.objects {
        let n = lower(&o.name);
        objects.push(n.clone());
        init.push(format!("(Graspable {n})"));
        for s in &scene.surfaces {
            init.push(format!("(Stackable {n} {})", lower(&s.name)));
        }
        for o2 in &scene.objects {
            let carries = o2.attributes.get("stackable").and_then(|v| v.as_bool()) == Some(true);
            if o2.name != o.name && carries && matches!(o2.shape, Shape::Box { .. }) {
                init.push(format!("(Support {n} {})", lower(&o2.name)));
            }
        }
        if held.as_deref() == Some(n.as_str()) {
            let h = scene.held.as_ref().expect("held");
            let g = format!("g0-{n}");
            objects.push(g.clone());
            init.push(format!("(Grasp {n} {g})"));
            init.push(format!("(AtGrasp {n} {g})"));
            init.retain(|f| f != "(HandEmpty)");
            values.insert(
                g,
                TableValue::Grasp {
                    grasp: h.grasp.clone(),
                    kind: "given".into(),
                },
            );
            continue;
        }
        let p = format!("p0-{n}");
        objects.push(p.clone());
        init.push(format!("(Pose {n} {p})"));
        init.push(format!("(AtPose {n} {p})"));
        let iso = o.pose.isometry();
        if let Some(s) = support_of(scene, &o.shape, &iso) {
            init.push(format!("(Supported {n} {p} {})", lower(&s)));
        }
        values.insert(
            p,
            TableValue::Pose {
                pose: o.pose.clone(),
            },
        );
    }
    // Objects resting on objects at the start.
    for o in &scene.objects {
        for o2 in &scene.objects {
            if o.name == o2.name {
                continue;
            }
            if rests_on(&o.shape, &o.pose.isometry(), &o2.shape, &o2.pose.isometry()) {
                init.push(format!(
                    "(SupportedBy {} p0-{} {} p0-{})",
                    lower(&o.name),
                    lower(&o.name),
                    lower(&o2.name),
                    lower(&o2.name)
                ));
            }
        }
    }
    let goal = if scene.goal.is_empty() {
        return Err("the scene has no goal".into());
    } else {
        scene.goal.join(" ")
    };
    let text = format!(
        "(define (problem scene) (:domain fetch-tabletop)\n(:objects {})\n(:init {})\n(:goal (and {goal})))\n",
        objects.join(" "),
        init.join(" ")
    );
    let problem = migu_pddl::parse_problem("scene goal", &text).map_err(|e| e.to_string())?;
    migu_pddl::check::check_problem(&domain, &problem)
        .map_err(|e| format!("the scene's goal is not a goal of the tabletop domain: {e}"))?;
    Ok(TampProblem {
        domain,
        streams,
        problem,
        values,
    })
}

/// What [`plan_scene`] returns when a plan was found and replayed.
#[derive(Debug, Clone, Serialize)]
pub struct ScenePlan {
    /// The plan with every argument's value.
    pub steps: Vec<PlanStepOut>,
    /// The plan's cost (its length: the domain has unit costs).
    pub cost: f64,
    /// Solver statistics.
    pub statistics: crate::solver::SolverStatistics,
}

/// One step of a written plan.
#[derive(Debug, Clone, Serialize)]
pub struct PlanStepOut {
    /// The action.
    pub action: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// The continuous value of each argument that has one.
    pub values: BTreeMap<String, TableValue>,
}

/// How a scene's planning ended.
#[derive(Debug, Clone)]
pub enum SceneOutcome {
    /// A plan that passed the symbolic and geometric replay.
    Plan(ScenePlan),
    /// No plan, with the reason.
    NoPlan(crate::solver::TampFailure),
    /// A plan was found but the independent replay rejected it (a bug to report).
    ReplayFailed(String),
}

/// Plans a tabletop scene: the task, the streams, the solver, then the geometric replay.
/// `Err` is a scene that cannot be planned as given.
pub fn plan_scene(
    scene: &Scene,
    config: &crate::solver::SolverConfig,
) -> Result<SceneOutcome, String> {
    let robot = migu_robots::Robot::named(&scene.robot.name).map_err(|e| e.to_string())?;
    let start = crate::Checker::new(&robot, scene, GROUP)
        .map_err(|e| e.to_string())?
        .start();
    let task = task(scene, &start)?;
    let reg = registry(&robot, scene).map_err(|e| e.to_string())?;
    let solved = crate::solver::solve(&task, &reg, config).map_err(|e| e.to_string())?;
    let plan = match solved {
        Ok(p) => p,
        Err(f) => return Ok(SceneOutcome::NoPlan(f)),
    };
    if let Err(why) = replay(&robot, scene, &start, &plan) {
        return Ok(SceneOutcome::ReplayFailed(why));
    }
    let value = |n: &str| {
        plan.value(n)
            .cloned()
            .or_else(|| task.values.get(n).cloned())
    };
    Ok(SceneOutcome::Plan(ScenePlan {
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
    }))
}
