//! Plans one looks at: one self-contained HTML page that replays a plan, a run or a motion
//! in 3D (three.js, inline), and report pages of suites and benchmarks with inline SVG plots.
//!
//! The page draws what migu computed: the pose of every body at every time sample comes from
//! the robot model's forward kinematics along the plan's timeline
//! ([`migu_tamp::manipulation::timeline`]) and is written into the page as JSON; the page
//! only interpolates between samples.

mod bodies;
mod errors;
mod grounding;
mod html;
pub mod report;
pub mod svg;

pub use bodies::{Bodies, Body, Part, Role};
pub use errors::{Result, ViewError};
pub use grounding::{CandidateView, GroundingView, QuestionView, ReferenceView};
pub use html::{THREE_BUNDLE, THREE_BUNDLE_SHA256, escape, report_page, script_json};

use migu_robots::Robot;
use migu_tamp::manipulation::{
    Timeline, WrittenPlan, check_written, timeline_written, trajectory_timeline,
};
use migu_tamp::motion::Trajectory;
use migu_tamp::scene::{GoalPoint, Scene};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Samples per second of a page's poses (the page interpolates between them).
pub const VIEW_RATE: f64 = 30.0;

/// The format tag of a page's data.
pub const VIEW_FORMAT: &str = "migu-view/1";

/// What a page shows.
#[derive(Debug, Clone)]
pub enum Document {
    /// A plan, as `migu plan --out` writes it.
    Plan(WrittenPlan),
    /// An end-to-end run, as `migu run --out` writes it: its grounding, the goal's points,
    /// and its plan when it made one.
    Run {
        /// The plan.
        plan: Option<WrittenPlan>,
        /// The grounding.
        grounding: GroundingView,
        /// The goal literals and the points they name.
        goal: Option<(Vec<String>, BTreeMap<String, GoalPoint>)>,
    },
    /// One motion, as `migu motion plan --out` writes it.
    Motion {
        /// The group.
        group: String,
        /// Its timed trajectory.
        trajectory: Trajectory,
    },
}

/// A document read from a file, with the scene it names (`"scene"`), when it names one.
#[derive(Debug, Clone)]
pub struct ViewSource {
    /// What it is.
    pub document: Document,
    /// The scene's path as the document gives it (`<demo>` for the built-in demo).
    pub scene: Option<String>,
}

#[derive(Deserialize)]
struct MotionIn {
    group: String,
    trajectory: Trajectory,
}

#[derive(Deserialize)]
struct RunGoalIn {
    literals: Vec<String>,
    #[serde(default)]
    points: BTreeMap<String, GoalPoint>,
}

#[derive(Deserialize)]
struct RunPlanIn {
    #[serde(default)]
    goal: Option<RunGoalIn>,
    #[serde(default)]
    plan: Option<serde_json::Value>,
}

/// Deserialises `value` (part `prefix` of `file`), naming the field on error.
fn typed<T: serde::de::DeserializeOwned>(
    file: &str,
    prefix: &str,
    value: &serde_json::Value,
) -> Result<T> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let inner = e.path().to_string();
        let path = match (prefix, inner.as_str()) {
            ("", ".") => "(top level)".to_string(),
            (p, ".") => p.to_string(),
            ("", i) => i.to_string(),
            (p, i) => format!("{p}.{i}"),
        };
        ViewError::document(file, path, e.into_inner().to_string())
    })
}

fn written(file: &str, value: &serde_json::Value) -> Result<WrittenPlan> {
    Ok(WrittenPlan::from_json(file, &value.to_string())?)
}

/// Reads a document to view from JSON text named `file`: a plan (it has `steps`), a run
/// report (`grounding`) or a motion (`trajectory`). Errors name the field.
pub fn read_document(file: &str, text: &str) -> Result<ViewSource> {
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        ViewError::document(
            file,
            format!("line {}, column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    let Some(map) = value.as_object() else {
        return Err(ViewError::document(
            file,
            "(top level)",
            "expected an object: a plan, a run report or a motion",
        ));
    };
    let scene = map.get("scene").and_then(|s| s.as_str()).map(String::from);
    let document = if map.contains_key("grounding") {
        let grounding: GroundingView = typed::<grounding::RunIn>(file, "", &value)?.into();
        grounding
            .check()
            .map_err(|(path, m)| ViewError::document(file, path, m))?;
        let rest: RunPlanIn = typed(file, "", &value)?;
        let plan = match rest.plan.filter(|p| !p.is_null()) {
            Some(p) => Some(written(file, &p).map_err(|e| within(e, "plan"))?),
            None => None,
        };
        Document::Run {
            plan,
            grounding,
            goal: rest.goal.map(|g| (g.literals, g.points)),
        }
    } else if map.contains_key("steps") {
        Document::Plan(written(file, &value)?)
    } else if map.contains_key("trajectory") {
        let m: MotionIn = typed(file, "", &value)?;
        Document::Motion {
            group: m.group,
            trajectory: m.trajectory,
        }
    } else {
        return Err(ViewError::document(
            file,
            "(top level)",
            "expected a plan (`steps`, from `migu plan --out`), a run report (`grounding`, \
             from `migu run --out`) or a motion (`trajectory`, from `migu motion plan --out`)",
        ));
    };
    Ok(ViewSource { document, scene })
}

/// An error in the plan of a run report, its path under `plan`.
fn within(e: ViewError, prefix: &str) -> ViewError {
    match e {
        ViewError::Tamp(migu_tamp::TampError::Scene {
            file,
            path,
            message,
        }) => ViewError::document(file, format!("{prefix}.{path}"), message),
        other => other,
    }
}

/// One action of a page: when it runs and its arguments' values in a few words.
#[derive(Debug, Clone, Serialize)]
pub struct ActionView {
    /// The action.
    pub action: String,
    /// Its arguments.
    pub args: Vec<String>,
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// Each argument with a value, in a few words.
    pub values: BTreeMap<String, String>,
}

/// Everything a viewer page holds.
#[derive(Debug, Clone, Serialize)]
pub struct ViewData {
    /// [`VIEW_FORMAT`].
    pub format: &'static str,
    /// The page's title.
    pub title: String,
    /// Lines under the title: the scene, the domain, the replay's verdict.
    pub notes: Vec<String>,
    /// The bodies.
    pub bodies: Vec<Body>,
    /// The bodies whose poses the samples give, in that order.
    pub moving: Vec<usize>,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// Per sample, seven numbers per moving body: `[x, y, z, qx, qy, qz, qw]`.
    pub poses: Vec<Vec<f64>>,
    /// The actions over time.
    pub actions: Vec<ActionView>,
    /// The grounding of a run.
    pub grounding: Option<GroundingView>,
    /// Whether the plan passed the independent replay against the scene (`None`: nothing
    /// to replay, a single motion).
    pub replay_passed: Option<bool>,
}

/// The view of `source` in `scene` (the scene the document was made in), titled `title`.
/// Plans are re-checked by the independent replay; one it rejects is still shown, with the
/// reason among the notes and `replay_passed: false`.
pub fn build(source: &ViewSource, scene: &Scene, file: &str, title: &str) -> Result<ViewData> {
    let robot = Robot::named(&scene.robot.name)?;
    let mut notes = vec![format!(
        "scene: {}",
        source.scene.as_deref().unwrap_or("(given)")
    )];
    let mut scene = scene.clone();
    let mut grounding_view = None;
    let plan = match &source.document {
        Document::Plan(p) => Some(p),
        Document::Run {
            plan,
            grounding,
            goal,
        } => {
            if let Some((literals, points)) = goal {
                scene.goal = literals.clone();
                scene.points = points.clone();
            }
            grounding_view = Some(grounding.clone());
            notes.push(format!("instruction: “{}”", grounding.instruction));
            if plan.is_none() {
                notes.push("no plan: the run ended before planning or found none".into());
            }
            plan.as_ref()
        }
        Document::Motion { .. } => None,
    };
    let (timeline, replay_passed, values) = match (plan, &source.document) {
        (Some(p), _) => {
            let verdict = check_written(&scene, p, file)?;
            notes.push(format!(
                "{} domain, {} steps; goal {}",
                p.domain
                    .as_deref()
                    .unwrap_or(migu_tamp::manipulation::DomainSpec::of(&scene).name),
                p.steps.len(),
                scene.goal.join(" ")
            ));
            notes.push(match &verdict {
                Ok(_) => "replay: passed".to_string(),
                Err(e) => format!("replay: REJECTED: {e}"),
            });
            let values = p
                .steps
                .iter()
                .map(|s| {
                    s.values
                        .iter()
                        .map(|(k, v)| (k.clone(), v.summary()))
                        .collect::<BTreeMap<_, _>>()
                })
                .collect();
            (
                timeline_written(&scene, p, file, VIEW_RATE)?,
                Some(verdict.is_ok()),
                values,
            )
        }
        (None, Document::Motion { group, trajectory }) => {
            let g = robot
                .group(group)
                .map_err(|e| ViewError::document(file, "group", e.to_string()))?;
            trajectory.check(g.variables.len()).map_err(|m| {
                ViewError::document(file, format!("trajectory.{m}"), "cannot be sampled")
            })?;
            notes.push(format!(
                "motion of `{group}`: {} samples, {:.2} s",
                trajectory.points.len(),
                trajectory.duration()
            ));
            let t = trajectory_timeline(&robot, &scene, group, trajectory, VIEW_RATE)
                .map_err(|m| ViewError::document(file, "trajectory", m))?;
            (t, None, vec![BTreeMap::new()])
        }
        (None, _) => (still(&scene, file)?, None, Vec::new()),
    };
    let bodies = Bodies::new(&scene, &robot);
    let mut fk = Vec::new();
    let poses: Vec<Vec<f64>> = timeline
        .samples
        .iter()
        .map(|s| bodies.poses(&robot, s, &mut fk))
        .collect();
    let (moving, poses, list) = only_moving(bodies.moving(), poses, bodies.list);
    Ok(ViewData {
        format: VIEW_FORMAT,
        title: title.to_string(),
        notes,
        moving,
        bodies: list,
        times: timeline.samples.iter().map(|s| s.time).collect(),
        poses,
        actions: timeline
            .actions
            .iter()
            .zip(
                values
                    .into_iter()
                    .chain(std::iter::repeat_with(BTreeMap::new)),
            )
            .map(|(a, values)| ActionView {
                action: a.action.clone(),
                args: a.args.clone(),
                start: a.start,
                end: a.end,
                values,
            })
            .collect(),
        grounding: grounding_view,
        replay_passed,
    })
}

/// Leaves out of the samples the bodies that never move (a fixed base's links, objects no
/// action touches), their pose written once in the body: pages a third smaller.
fn only_moving(
    moving: Vec<usize>,
    poses: Vec<Vec<f64>>,
    mut list: Vec<Body>,
) -> (Vec<usize>, Vec<Vec<f64>>, Vec<Body>) {
    let Some(first) = poses.first().cloned() else {
        return (Vec::new(), poses, list);
    };
    let keep: Vec<usize> = (0..moving.len())
        .filter(|&i| {
            poses
                .iter()
                .any(|row| row[7 * i..7 * i + 7] != first[7 * i..7 * i + 7])
        })
        .collect();
    for (i, &b) in moving.iter().enumerate() {
        list[b].pose.copy_from_slice(&first[7 * i..7 * i + 7]);
    }
    let poses = poses
        .iter()
        .map(|row| {
            keep.iter()
                .flat_map(|&i| row[7 * i..7 * i + 7].iter().copied())
                .collect()
        })
        .collect();
    (keep.iter().map(|&i| moving[i]).collect(), poses, list)
}

/// The scene at its start, nothing moving: a run that made no plan.
fn still(scene: &Scene, file: &str) -> Result<Timeline> {
    let plan = WrittenPlan {
        domain: None,
        steps: Vec::new(),
    };
    Ok(timeline_written(scene, &plan, file, VIEW_RATE)?)
}

/// The viewer page of `data`: one HTML file with three.js, the viewer and the data inline.
pub fn page(data: &ViewData) -> Result<String> {
    Ok(html::viewer_page(&data.title, &script_json(data)?))
}
