//! The geometric replay of a plan, independent of the streams: the scene is
//! stepped through the plan, every path re-checked with the exact [`Rechecker`] among the
//! objects where they stand at that step (the held object attached), grasps checked by
//! forward kinematics, placements checked for support and overlap, and the goal evaluated
//! on the final poses. Arm paths run at the base where the plan has put it; base paths are
//! checked with the arm in its carry configuration and the held object along.
//!
//! The instant of contact is not a collision: an approach is checked up to
//! [`super::SHORT_OF_CONTACT`] of the way to the grasp configuration with the target left out,
//! and the object is attached from there.

use super::base::same_base;
use super::{DomainSpec, Value};
use crate::geometry::WorldShape;
use crate::motion::off_path;
use crate::recheck::Rechecker;
use crate::scene::{Held, Pose, Scene};
use crate::solver::TampSolution;
use migu_robots::{Chain, Robot};
use nalgebra::Isometry3;
use std::collections::BTreeMap;

/// Checks of paths: the largest joint step between checked configurations (rad).
pub const REPLAY_RESOLUTION: f64 = 0.005;

struct State<'a> {
    robot: &'a Robot,
    scene: &'a Scene,
    poses: BTreeMap<String, Isometry3<f64>>,
    held: Option<(String, Isometry3<f64>)>,
    /// The arm group's positions.
    q: Vec<f64>,
    /// The base pose (mobile domain only).
    base: Option<[f64; 3]>,
}

impl State<'_> {
    fn scene(&self, without: Option<&str>, held: bool) -> Scene {
        let mut s = self.scene.clone();
        s.objects.retain(|o| {
            let n = o.name.to_lowercase();
            Some(n.as_str()) != without
                && (self.poses.contains_key(&n)
                    || (held && self.held.as_ref().is_some_and(|(h, _)| *h == n)))
        });
        for o in &mut s.objects {
            if let Some(p) = self.poses.get(&o.name.to_lowercase()) {
                o.pose = Pose::from_isometry(p);
            }
        }
        s.held = if held {
            self.held.as_ref().map(|(o, g)| Held {
                object: s
                    .objects
                    .iter()
                    .find(|x| x.name.to_lowercase() == *o)
                    .map_or(o.clone(), |x| x.name.clone()),
                grasp: Pose::from_isometry(g),
            })
        } else {
            None
        };
        if let Some([x, y, yaw]) = self.base {
            let z = s.robot.base.isometry().translation.z;
            s.robot.base = Pose::from_isometry(&crate::collision::planar(x, y, yaw, z));
        }
        s
    }

    /// The exact checker of the scene as it stands (less `without`, the held object
    /// attached when `held`).
    fn rechecker(
        &self,
        group: &str,
        without: Option<&str>,
        held: bool,
    ) -> Result<Rechecker, String> {
        Rechecker::new(self.robot, &self.scene(without, held), group).map_err(|e| e.to_string())
    }

    fn check(
        &self,
        group: &str,
        path: &[Vec<f64>],
        without: Option<&str>,
        held: bool,
    ) -> Result<(), String> {
        self.check_all(group, &[path], without, held)
    }

    /// [`check`](Self::check) of several paths in the same scene.
    fn check_all(
        &self,
        group: &str,
        paths: &[&[Vec<f64>]],
        without: Option<&str>,
        held: bool,
    ) -> Result<(), String> {
        let mut re = self.rechecker(group, without, held)?;
        match paths
            .iter()
            .find_map(|p| re.check_path(p, REPLAY_RESOLUTION))
        {
            None => Ok(()),
            Some(why) => Err(why),
        }
    }
}

fn same_q(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

fn close(a: &Isometry3<f64>, b: &Isometry3<f64>, tol: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() < tol
        && a.rotation.angle_to(&b.rotation) < 10.0 * tol
}

/// A trajectory argument as the replay reads it.
struct TrajArg<'a> {
    group: &'a str,
    base: Option<[f64; 3]>,
    path: &'a [Vec<f64>],
    approach: bool,
    approach_segments: usize,
    attached: Option<&'a (String, Pose)>,
    timed: Option<&'a crate::motion::Trajectory>,
}

/// Where the objects are after a plan: each resting object's world pose, and what is held.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FinalState {
    /// World pose of every object not in the gripper, by lower-case name.
    pub poses: BTreeMap<String, Pose>,
    /// The object in the gripper.
    pub held: Option<String>,
}

impl FinalState {
    /// Where the objects are before any plan: the scene's start.
    pub fn of_start(scene: &Scene) -> FinalState {
        FinalState {
            poses: scene
                .objects
                .iter()
                .filter(|o| scene.held.as_ref().is_none_or(|h| h.object != o.name))
                .map(|o| (o.name.to_lowercase(), o.pose.clone()))
                .collect(),
            held: scene.held.as_ref().map(|h| h.object.to_lowercase()),
        }
    }

    /// Whether a goal literal holds in this state: `(holding o)`, `(on o s)` with `s` a
    /// surface of `scene` or an object, `(near o r)` with `r` one of `points` (distance in
    /// the horizontal plane), and `and`, `or` and `not` of those. Errors name a literal of
    /// another form.
    pub fn satisfies(
        &self,
        scene: &Scene,
        points: &BTreeMap<String, crate::scene::GoalPoint>,
        literal: &str,
    ) -> Result<bool, crate::errors::UnsupportedLiteral> {
        let text = literal.trim();
        let inner = text
            .strip_prefix('(')
            .and_then(|t| t.strip_suffix(')'))
            .map(str::trim);
        if let Some(body) = inner {
            let head: String = body
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '(')
                .collect::<String>()
                .to_lowercase();
            if matches!(head.as_str(), "and" | "or" | "not") {
                let parts = sub_expressions(&body[head.len()..])
                    .ok_or_else(|| crate::errors::UnsupportedLiteral(literal.to_string()))?;
                let mut values = Vec::with_capacity(parts.len());
                for p in parts {
                    values.push(self.satisfies(scene, points, p)?);
                }
                return match (head.as_str(), values.as_slice()) {
                    ("and", v) => Ok(v.iter().all(|&b| b)),
                    ("or", v) => Ok(v.iter().any(|&b| b)),
                    ("not", [v]) => Ok(!v),
                    _ => Err(crate::errors::UnsupportedLiteral(literal.to_string())),
                };
            }
        }
        self.satisfies_atom(scene, points, literal)
    }

    fn satisfies_atom(
        &self,
        scene: &Scene,
        points: &BTreeMap<String, crate::scene::GoalPoint>,
        literal: &str,
    ) -> Result<bool, crate::errors::UnsupportedLiteral> {
        let words: Vec<String> = literal
            .trim_matches(|c| c == '(' || c == ')')
            .split_whitespace()
            .map(|w| w.to_lowercase())
            .collect();
        let movable = |o: &str| scene.objects.iter().find(|m| m.name.to_lowercase() == o);
        let shape = |o: &str| movable(o).map(|m| &m.shape);
        let pose = |o: &str| self.poses.get(o).map(Pose::isometry);
        Ok(match words.as_slice() {
            [p, o] if p == "holding" => self.held.as_deref() == Some(o.as_str()),
            [p, o, s] if p == "on" => match (pose(o), shape(o)) {
                (Some(at), Some(sh)) => {
                    super::support_of(scene, sh, &shift_down(&at))
                        .is_some_and(|x| x.to_lowercase() == *s)
                        || pose(s)
                            .zip(movable(s))
                            .is_some_and(|(below, bm)| super::rests_on(sh, &at, bm, &below))
                }
                _ => false,
            },
            [p, o, r] if p == "near" => {
                let point = points.iter().find(|(n, _)| n.to_lowercase() == *r);
                pose(o).zip(point).is_some_and(|(at, (_, pt))| {
                    let within = (at.translation.x - pt.xyz[0]).hypot(at.translation.y - pt.xyz[1])
                        <= pt.radius + 1e-9;
                    let on = pt.on.as_ref().is_none_or(|s| {
                        shape(o)
                            .and_then(|sh| super::support_of(scene, sh, &shift_down(&at)))
                            .is_some_and(|x| x.eq_ignore_ascii_case(s))
                    });
                    within && on
                })
            }
            _ => return Err(crate::errors::UnsupportedLiteral(literal.to_string())),
        })
    }
}

/// A scene's start as a plan is stepped from it: every joint as the scene configures it,
/// each resting object's world pose and the held one with its grasp (by lower-case name).
pub(super) struct StartState {
    pub joints: Vec<f64>,
    pub poses: BTreeMap<String, Isometry3<f64>>,
    pub held: Option<(String, Isometry3<f64>)>,
}

impl StartState {
    /// The start of `scene` for `robot`; errors name a configured joint the robot lacks.
    pub fn of(robot: &Robot, scene: &Scene) -> Result<StartState, String> {
        let mut joints = robot.reference.clone();
        for (name, v) in &scene.robot.configuration {
            joints[robot.model.joint(name).map_err(|e| e.to_string())?] = *v;
        }
        Ok(StartState {
            joints,
            poses: FinalState::of_start(scene)
                .poses
                .iter()
                .map(|(n, p)| (n.clone(), p.isometry()))
                .collect(),
            held: scene
                .held
                .as_ref()
                .map(|h| (h.object.to_lowercase(), h.grasp.isometry())),
        })
    }
}

/// Replays `plan` of domain `spec` in `scene` (the arm group starting at `start`): the
/// state after it, or the first problem found.
pub fn replay(
    robot: &Robot,
    scene: &Scene,
    spec: DomainSpec,
    start: &[f64],
    plan: &TampSolution<Value>,
) -> Result<FinalState, crate::ReplayError> {
    replay_steps(robot, scene, spec, start, plan, None).map_err(crate::ReplayError)
}

/// The exact checkers of the scenes each arm trajectory of a plan runs in, by trajectory
/// name: a motion's one; a reach's two (in, and back out with the hand changed).
pub(super) type Corridors = BTreeMap<String, Vec<Rechecker>>;

/// Replays `plan` as [`replay`] does and returns where its arm trajectories run.
pub(super) fn corridors(
    robot: &Robot,
    scene: &Scene,
    spec: DomainSpec,
    start: &[f64],
    plan: &TampSolution<Value>,
) -> Result<Corridors, String> {
    let mut out = Corridors::new();
    replay_steps(robot, scene, spec, start, plan, Some(&mut out))?;
    Ok(out)
}

fn replay_steps(
    robot: &Robot,
    scene: &Scene,
    spec: DomainSpec,
    start: &[f64],
    plan: &TampSolution<Value>,
    mut corridors: Option<&mut Corridors>,
) -> Result<FinalState, String> {
    // Builds a checker only when corridors are asked for.
    let mut record = |name: &str, re: &dyn Fn() -> Result<Rechecker, String>| {
        if let Some(c) = corridors.as_deref_mut() {
            c.entry(name.to_string()).or_default().push(re()?);
        }
        Ok::<(), String>(())
    };
    // The base within the scene's floor, its heading continuous (as the streams plan it).
    let bounded;
    let robot = if spec.mobile {
        bounded = super::world::bounded(robot, scene);
        &bounded
    } else {
        robot
    };
    let start_state = StartState::of(robot, scene)?;
    let template = start_state.joints;
    let arm = spec.arm_group;
    let group = robot.group(arm).map_err(|e| e.to_string())?;
    let chain = Chain::new(robot, group, true, &template);
    let root = scene.robot.base.isometry();
    let tool_at = |base: Option<[f64; 3]>, q: &[f64]| {
        let b = match base {
            Some([x, y, yaw]) => crate::collision::planar(x, y, yaw, root.translation.z),
            None => root,
        };
        b * chain.forward(q)
    };
    let shapes: BTreeMap<String, _> = scene
        .objects
        .iter()
        .map(|o| (o.name.to_lowercase(), o.shape.clone()))
        .collect();
    let movables: BTreeMap<String, &crate::scene::Movable> = scene
        .objects
        .iter()
        .map(|o| (o.name.to_lowercase(), o))
        .collect();
    let mut st = State {
        robot,
        scene,
        poses: start_state.poses,
        held: start_state.held,
        q: start.to_vec(),
        base: spec
            .mobile
            .then(|| super::world::planar_of(&scene.robot.base)),
    };
    let value = |name: &str| plan.value(name);
    let iso = |name: &str| -> Result<Isometry3<f64>, String> {
        if let Some(v) = value(name).and_then(|v| v.isometry()) {
            return Ok(v);
        }
        if let Some(o) = name.strip_prefix("p0-")
            && let Some(m) = scene.objects.iter().find(|m| m.name.to_lowercase() == o)
        {
            return Ok(m.pose.isometry());
        }
        if let Some(o) = name.strip_prefix("g0-")
            && let Some(h) = scene.held.as_ref().filter(|h| h.object.to_lowercase() == o)
        {
            return Ok(h.grasp.isometry());
        }
        Err(format!("`{name}` is not a pose or grasp"))
    };
    let traj = |name: &str| match value(name) {
        Some(Value::Traj {
            group,
            base,
            path,
            approach,
            approach_segments,
            attached,
            timed,
            ..
        }) if !path.is_empty() => Ok(TrajArg {
            timed: timed.as_ref(),
            group,
            base: *base,
            path,
            approach: *approach,
            approach_segments: *approach_segments,
            attached: attached.as_ref(),
        }),
        _ => Err(format!("`{name}` is not a trajectory")),
    };
    for (k, step) in plan.steps.iter().enumerate() {
        let at = |m: String| {
            format!(
                "step {} ({} {}): {m}",
                k + 1,
                step.action,
                step.args.join(" ")
            )
        };
        let a = &step.args;
        let t = traj(a.last().ok_or_else(|| at("no arguments".into()))?).map_err(at)?;
        let (first, last) = (&t.path[0], t.path.last().expect("non-empty path"));
        // Every configuration argument names where the trajectory starts or ends.
        for arg in a {
            match value(arg) {
                Some(Value::Conf { q }) if !same_q(q, first) && !same_q(q, last) => {
                    return Err(at(format!("`{arg}` is not an end of the trajectory")));
                }
                Some(Value::BaseConf { xyyaw }) => {
                    let on_path = t.base.is_some_and(|b| same_base(&b, xyyaw))
                        || same_base(first, xyyaw)
                        || same_base(last, xyyaw);
                    if !on_path {
                        return Err(at(format!("`{arg}` is not where the trajectory runs")));
                    }
                }
                _ => {}
            }
        }
        if let Some(b) = t.base
            && st.base.is_none_or(|s| !same_base(&s, &b))
        {
            return Err(at("the base is not where the arm's trajectory runs".into()));
        }
        if !t.approach {
            // A motion of the arm or of the base, the hand as the trajectory says.
            let holding = t.attached.is_some();
            let hand_right = match (t.attached, &st.held) {
                (Some((o, g)), Some((h, hg))) => o == h && close(&g.isometry(), hg, 1e-6),
                (None, None) => true,
                _ => false,
            };
            if !hand_right {
                return Err(at("the hand is not as the action assumes".into()));
            }
            if let Some(timed) = t.timed {
                check_timing(robot, t.group, timed, first, last).map_err(at)?;
            }
            if t.group == arm {
                if !same_q(&st.q, first) {
                    return Err(at("the path does not start where the arm is".into()));
                }
                st.check(arm, t.path, None, holding)
                    .map_err(|w| at(format!("collision: {w}")))?;
                record(&a[a.len() - 1], &|| st.rechecker(arm, None, holding)).map_err(at)?;
                let exits = exits_of(t.timed, t.path);
                let exits: Vec<&[Vec<f64>]> = exits.iter().map(Vec::as_slice).collect();
                st.check_all(arm, &exits, None, holding)
                    .map_err(|w| at(format!("the timed trajectory collides: {w}")))?;
                st.q = last.clone();
            } else {
                let here = st
                    .base
                    .ok_or_else(|| at("the base cannot move here".into()))?;
                if !same_base(&here, first) || !same_q(&st.q, start) {
                    return Err(at(
                        "the base path does not start where the base is, the arm in its carry configuration".into(),
                    ));
                }
                let mut moving = st.scene(None, holding);
                moving.robot.base = scene.robot.base.clone();
                let mut re =
                    Rechecker::new(robot, &moving, t.group).map_err(|e| at(e.to_string()))?;
                if let Some(w) = re.check_path(t.path, REPLAY_RESOLUTION) {
                    return Err(at(format!("collision: {w}")));
                }
                let exits = exits_of(t.timed, t.path);
                if let Some(w) = exits
                    .iter()
                    .find_map(|e| re.check_path(e, REPLAY_RESOLUTION))
                {
                    return Err(at(format!("the timed trajectory collides: {w}")));
                }
                st.base = Some([last[0], last[1], last[2]]);
            }
            continue;
        }
        if !matches!(step.action.as_str(), "pick" | "place") {
            return Err(at(format!("unknown action `{}`", step.action)));
        }
        let o = a[0].clone();
        let (p, g) = (iso(&a[1]).map_err(at)?, iso(&a[2]).map_err(at)?);
        if !same_q(&st.q, first) {
            return Err(at("the arm is not where the trajectory starts".into()));
        }
        if !close(&tool_at(st.base, last), &(p * g.inverse()), 2e-3) {
            return Err(at("the gripper does not reach the grasp".into()));
        }
        let (motion, approach) =
            super::split_approach(t.path, t.approach_segments).ok_or_else(|| {
                at(format!(
                    "an approach of {} segments on a path of {} waypoints",
                    t.approach_segments,
                    t.path.len()
                ))
            })?;
        // The reach as executed: its waypoints and where its timing cuts their corners.
        if let Some(timed) = t.timed {
            check_timing(robot, t.group, timed, first, &motion[motion.len() - 1]).map_err(at)?;
        }
        let exits = exits_of(t.timed, motion);
        let reach: Vec<&[Vec<f64>]> = std::iter::once(motion)
            .chain(exits.iter().map(Vec::as_slice))
            .collect();
        let near = super::short_of_contact(approach);
        let retreat: Vec<Vec<f64>> = near.iter().rev().cloned().collect();
        if step.action == "pick" {
            if st.held.is_some() || st.poses.get(&o).is_none_or(|x| !close(x, &p, 1e-6)) {
                return Err(at(format!(
                    "`{o}` is not there to pick, or the hand is full"
                )));
            }
            st.check_all(arm, &reach, None, false)
                .map_err(|w| at(format!("the reach collides: {w}")))?;
            st.check(arm, &near, Some(&o), false)
                .map_err(|w| at(format!("approach collides: {w}")))?;
            record(&a[a.len() - 1], &|| st.rechecker(arm, None, false)).map_err(at)?;
            st.poses.remove(&o);
            st.held = Some((o, g));
            record(&a[a.len() - 1], &|| st.rechecker(arm, None, true)).map_err(at)?;
            st.check(arm, &retreat, None, true)
                .map_err(|w| at(format!("retreat collides: {w}")))?;
            st.check_all(arm, &reach, None, true)
                .map_err(|w| at(format!("the way back collides: {w}")))?;
        } else {
            if st
                .held
                .as_ref()
                .is_none_or(|(h, hg)| *h != o || !close(hg, &g, 1e-6))
            {
                return Err(at(format!("`{o}` is not held with that grasp")));
            }
            st.check_all(arm, &reach, None, true)
                .map_err(|w| at(format!("the reach collides: {w}")))?;
            st.check(arm, &near, None, true)
                .map_err(|w| at(format!("approach collides: {w}")))?;
            record(&a[a.len() - 1], &|| st.rechecker(arm, None, true)).map_err(at)?;
            let shape = shapes
                .get(&o)
                .ok_or_else(|| at(format!("unknown object `{o}`")))?;
            let placed = WorldShape::new(&o, shape, &p);
            for (other, pose) in &st.poses {
                let w2 = WorldShape::new(other, &shapes[other], pose);
                let into = crate::recheck::depth(
                    &placed.shape_pose,
                    placed.shape.as_ref(),
                    &w2.shape_pose,
                    w2.shape.as_ref(),
                ) >= super::TOUCH_TOLERANCE;
                if into && !super::rests_on(shape, &p, movables[other], pose) {
                    return Err(at(format!("`{o}` is placed into `{other}`")));
                }
            }
            let supported = super::support_of(scene, shape, &shift_down(&p)).is_some()
                || st
                    .poses
                    .iter()
                    .any(|(other, pose)| super::rests_on(shape, &p, movables[other], pose));
            if !supported {
                return Err(at(format!("`{o}` is placed on nothing")));
            }
            st.held = None;
            st.poses.insert(o.clone(), p);
            record(&a[a.len() - 1], &|| st.rechecker(arm, None, false)).map_err(at)?;
            st.check(arm, &retreat, Some(&o), false)
                .map_err(|w| at(format!("retreat collides: {w}")))?;
            st.check_all(arm, &reach, None, false)
                .map_err(|w| at(format!("the way back collides: {w}")))?;
        }
        st.q = first.clone();
    }
    let last = FinalState {
        poses: st
            .poses
            .iter()
            .map(|(n, p)| (n.clone(), Pose::from_isometry(p)))
            .collect(),
        held: st.held.as_ref().map(|(h, _)| h.clone()),
    };
    for literal in &scene.goal {
        if !last
            .satisfies(scene, &scene.points, literal)
            .map_err(|e| e.to_string())?
        {
            return Err(format!("the goal {literal} does not hold after the plan"));
        }
    }
    Ok(last)
}

/// Where a timed trajectory leaves its path's polyline ([`off_path`]); none untimed.
fn exits_of(timed: Option<&crate::motion::Trajectory>, path: &[Vec<f64>]) -> Vec<Vec<Vec<f64>>> {
    timed.map_or_else(Vec::new, |t| off_path(t, path, REPLAY_RESOLUTION))
}

/// A motion's timing: it runs from the path's start to its end, within the group's velocity
/// and acceleration limits (the planner's acceleration scale) at every instant.
fn check_timing(
    robot: &Robot,
    group: &str,
    timed: &crate::motion::Trajectory,
    first: &[f64],
    last: &[f64],
) -> Result<(), String> {
    let g = robot.group(group).map_err(|e| e.to_string())?;
    let ends = timed.points.first().zip(timed.points.last());
    let runs = ends.is_some_and(|(a, b)| same_q(&a.positions, first) && same_q(&b.positions, last));
    if !runs {
        return Err("the timed trajectory does not run from the path's start to its end".into());
    }
    let scale = crate::motion::RrtOptions::default().acceleration_scale;
    crate::motion::within_limits(timed, &crate::motion::limits(g, scale))
        .map_err(|m| format!("the timed trajectory exceeds a limit: {m}"))
}

/// The pose lowered by the placement clearance (to test it against its support).
/// The parenthesised expressions of a text, in order (`None` when the parentheses do not
/// balance or something else stands between them).
fn sub_expressions(text: &str) -> Option<Vec<&str>> {
    let mut out = Vec::new();
    let (mut depth, mut start) = (0usize, None);
    for (i, c) in text.char_indices() {
        match c {
            '(' => {
                if depth == 0 {
                    start = Some(i);
                }
                depth += 1;
            }
            ')' => {
                depth = depth.checked_sub(1)?;
                if depth == 0 {
                    out.push(&text[start?..=i]);
                }
            }
            c if depth == 0 && !c.is_whitespace() => return None,
            _ => {}
        }
    }
    (depth == 0).then_some(out)
}

fn shift_down(p: &Isometry3<f64>) -> Isometry3<f64> {
    let mut q = *p;
    q.translation.z -= super::placement::CLEARANCE;
    q
}
