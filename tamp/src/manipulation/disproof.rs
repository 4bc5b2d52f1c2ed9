//! Reasons a scene has no plan that need no search: an object the goal moves that no grasp
//! fits, one beyond the arm's reach from a fixed base (a bound from the robot model), a
//! surface whose free area after the fixed obstacles holds no placement of the object. Each
//! reason names the object and why, where a search would only run out of time.

use super::grasps::object_grasps;
use super::placement::{FixedAround, Placements};
use super::{DomainSpec, replay::FinalState};
use crate::scene::{Movable, Scene};
use migu_robots::model::JointKind;
use migu_robots::robot::{Group, Variable};
use migu_robots::{Robot, RobotModel};
use nalgebra::{Isometry3, Point3};
use std::collections::BTreeMap;

/// How far an arm reaches, from its robot model alone.
#[derive(Debug, Clone, Copy)]
pub struct ArmReach {
    /// The most the last moving joint's origin (the wrist) can be from the first rotating
    /// joint's (the shoulder), m: the joint-origin lengths between them in the URDF.
    pub length: f64,
    /// The wrist in the tool frame: a joint's origin is fixed in its child link, and the tool
    /// rides rigidly on the last one, so a tool pose fixes where the wrist must be.
    pub wrist_in_tool: Point3<f64>,
    /// The shoulder (robot frame) with every prismatic variable of the group at its lower and
    /// at its upper limit.
    pub shoulder: [Point3<f64>; 2],
}

impl ArmReach {
    /// How far beyond reach a tool pose lies (m; zero or less when it may be reached), the
    /// robot's base at `base`: the wrist it needs against the shoulder's travel.
    pub fn excess(&self, base: &Isometry3<f64>, tool: &Isometry3<f64>) -> f64 {
        let wrist = tool * self.wrist_in_tool;
        let [lo, hi] = self.shoulder;
        to_segment(&wrist, &(base * lo), &(base * hi)) - self.length
    }

    /// How far beyond reach of the tool a point is whatever the tool's orientation (m;
    /// ≤ 0: it may be reached): the wrist reaches `length` from the shoulder, the tool
    /// point rides a fixed distance beyond it.
    pub fn beyond(&self, base: &Isometry3<f64>, point: &Point3<f64>) -> f64 {
        let [lo, hi] = self.shoulder;
        to_segment(point, &(base * lo), &(base * hi))
            - self.length
            - self.wrist_in_tool.coords.norm()
    }
}

/// The reach of `group`'s arm: from its first rotating joint to its last moving one.
pub fn arm_reach(robot: &Robot, group: &Group) -> Option<ArmReach> {
    let model: &RobotModel = &robot.model;
    let first = group.variables.iter().find_map(|v| match v.variable {
        Variable::Joint(j)
            if matches!(
                model.joints[j].kind,
                JointKind::Revolute | JointKind::Continuous
            ) =>
        {
            Some(j)
        }
        _ => None,
    })?;
    // Down from the tip through fixed joints to the last moving joint's child link.
    let mut tool_in_link = robot.tool.1;
    let mut link = group.tip;
    let last = loop {
        let j = model.links[link].parent_joint?;
        if model.joints[j].kind != JointKind::Fixed {
            break j;
        }
        tool_in_link = model.joints[j].origin * tool_in_link;
        link = model.joints[j].parent;
    };
    let wrist_in_tool = tool_in_link.inverse() * Point3::origin();
    // From the wrist up to the shoulder: every joint origin on the way.
    let mut length = 0.0;
    let mut j = last;
    while j != first {
        length += model.joints[j].origin.translation.vector.norm();
        j = model.links[model.joints[j].parent].parent_joint?;
    }
    let at = |upper: bool| {
        let mut q = robot.reference.clone();
        for v in &group.variables {
            if let Variable::Joint(j) = v.variable
                && model.joints[j].kind == JointKind::Prismatic
            {
                q[j] = if upper {
                    v.limits.upper
                } else {
                    v.limits.lower
                };
            }
        }
        model.apply_mimics(&mut q);
        let mut poses = Vec::new();
        model.forward_kinematics(&q, &mut poses);
        let parent = poses[model.joints[first].parent] * model.joints[first].origin;
        Point3::from(parent.translation.vector)
    };
    Some(ArmReach {
        length,
        wrist_in_tool,
        shoulder: [at(false), at(true)],
    })
}

/// How far beyond reach the nearest grasp of `shape` at `pose` is (m; ≤ 0: some grasp may
/// be reached), and `None` for a shape without grasps.
pub(super) fn grasp_excess(
    reach: &ArmReach,
    base: &Isometry3<f64>,
    object: &Movable,
    pose: &Isometry3<f64>,
) -> Option<f64> {
    object_grasps(object)
        .iter()
        .map(|(g, _)| reach.excess(base, &(pose * g.inverse())))
        .reduce(f64::min)
}

/// The distance from `p` to the segment `a`–`b`.
fn to_segment(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// A goal literal's words, lower-case: `(on cup left)` is `on`, `cup`, `left`.
fn words(literal: &str) -> Vec<String> {
    literal
        .trim_matches(|c| c == '(' || c == ')')
        .split_whitespace()
        .map(str::to_lowercase)
        .collect()
}

/// Why the scene can have no plan, if a cheap argument shows it.
pub fn disproof(robot: &Robot, scene: &Scene, spec: DomainSpec) -> Option<String> {
    let start = FinalState::of_start(scene);
    let objects: BTreeMap<String, &Movable> = scene
        .objects
        .iter()
        .map(|o| (o.name.to_lowercase(), o))
        .collect();
    let reach = robot
        .group(spec.arm_group)
        .ok()
        .and_then(|g| arm_reach(robot, g));
    let base = scene.robot.base.isometry();
    for literal in &scene.goal {
        // Only what the plan must move: a literal true at the start asks nothing.
        if start.satisfies(scene, &scene.points, literal) == Ok(true) {
            continue;
        }
        let words = words(literal);
        let Some(o) = words.get(1).cloned() else {
            continue;
        };
        let Some(&object) = objects.get(&o) else {
            continue;
        };
        let pose = &object.pose;
        if object_grasps(object).is_empty() {
            return Some(format!(
                "`{o}` cannot be grasped: no side of it is narrower than the gripper opens ({:.1} cm)",
                100.0 * super::grasps::MAX_WIDTH
            ));
        }
        let held = start.held.as_deref() == Some(o.as_str());
        let fixed_base = reach.filter(|_| !spec.mobile);
        if let (false, Some(r)) = (held, &fixed_base)
            && let Some(d) = grasp_excess(r, &base, object, &pose.isometry())
            && d > 0.0
        {
            return Some(format!(
                "`{o}` is out of reach: every grasp of it puts the wrist {d:.2} m beyond the {:.2} m the arm reaches from its shoulder (from the robot model), and the base does not move",
                r.length
            ));
        }
        if let Some(why) = no_room(scene, &words, &o, object, fixed_base.map(|r| (r, base))) {
            return Some(why);
        }
    }
    None
}

/// `(on o s)` with `s` a surface that the fixed obstacles cover wherever `o` could stand, or,
/// with a fixed base (its reach and pose), that lies wholly beyond reach.
fn no_room(
    scene: &Scene,
    words: &[String],
    o: &str,
    object: &Movable,
    fixed_base: Option<(ArmReach, Isometry3<f64>)>,
) -> Option<String> {
    let shape = &object.shape;
    let [p, _, s] = words else {
        return None;
    };
    if p != "on" {
        return None;
    }
    let surface = scene
        .surfaces
        .iter()
        .find(|x| x.name.to_lowercase() == *s)?;
    let (surf, support) = scene.surface(&surface.name)?;
    let Some(placements) = Placements::new(shape, surf, support, &Point3::origin(), 0) else {
        return Some(format!(
            "`{o}` does not fit on `{}` at any turn: the region is smaller than its footprint",
            surface.name
        ));
    };
    if let Some((r, base)) = &fixed_base {
        let nearest = placements
            .grid()
            .filter_map(|p| grasp_excess(r, base, object, &p.isometry()))
            .fold(f64::INFINITY, f64::min);
        if nearest > 0.0 && nearest.is_finite() {
            return Some(format!(
                "`{}` is out of reach for `{o}`: a grasp on its nearest spot puts the wrist {nearest:.2} m beyond the {:.2} m the arm reaches from its shoulder (from the robot model), and the base does not move",
                surface.name, r.length
            ));
        }
    }
    let fixed = FixedAround::new(scene, &support.name);
    let free = placements.grid().any(|pose| fixed.admits(o, shape, &pose));
    (!free).then(|| {
        format!(
            "`{o}` has no room on `{}`: fixed obstacles cover every spot where it could stand",
            surface.name
        )
    })
}

/// Whether some grasp of `o` (named `name` in `world`) at `pose` has an approach by some way
/// in clear of the fixed world, with `restarts` IK restarts each.
pub(super) fn graspable_at(
    world: &super::world::World,
    name: &str,
    o: &Movable,
    pose: &Isometry3<f64>,
    restarts: u64,
    base: Option<[f64; 3]>,
) -> bool {
    object_grasps(o).into_iter().any(|(in_tool, _)| {
        let grasp = crate::scene::Pose::from_isometry(&in_tool);
        let tool = pose * in_tool.inverse();
        super::grasps::WayIn::all(&tool).any(|way| {
            (0..restarts).any(|seed| {
                world
                    .approach(base, name, &tool, &grasp, seed, way)
                    .is_some()
            })
        })
    })
}

/// The movable objects that no grasp reaches where they stand with the base where the scene
/// puts it: no approach to any of their grasps, by any way in, has an arm solution clear of
/// the fixed world (with the restarts a call of the IK stream makes). A kinematic check, where [`ArmReach`] is a bound:
/// an object low beside the robot may lie within the bound and still have no solution.
pub fn ungraspable_from_base(robot: &Robot, scene: &Scene, spec: DomainSpec) -> Vec<String> {
    let Ok(world) = super::world::World::new(robot, scene, spec) else {
        return Vec::new();
    };
    scene
        .objects
        .iter()
        .filter(|o| {
            let name = o.name.to_lowercase();
            !graspable_at(
                &world,
                &name,
                o,
                &o.pose.isometry(),
                super::streams::IK_RESTARTS,
                None,
            )
        })
        .map(|o| o.name.clone())
        .collect()
}
