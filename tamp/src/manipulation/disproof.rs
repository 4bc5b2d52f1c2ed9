//! Reasons a scene has no plan that need no search: an object the goal moves that no grasp
//! fits, one beyond the arm's reach from a fixed base (a bound from the robot model), a
//! surface whose free area after the fixed obstacles holds no placement of the object. Each
//! reason names the object and why, where a search would only run out of time.

use super::grasps::grasps;
use super::placement::{Placements, footprint};
use super::streams::shapes_clear;
use super::{DomainSpec, replay::FinalState};
use crate::geometry::WorldShape;
use crate::scene::{Pose, Scene};
use migu_robots::model::{JointKind, Shape};
use migu_robots::robot::{Group, Variable};
use migu_robots::{Robot, RobotModel};
use nalgebra::Point3;
use std::collections::BTreeMap;

/// How far the fingers reach past the tool point (m), as in the grasps.
const FINGER_REACH: f64 = 0.029;

/// The most the group reaches from its first rotating joint (m): the lengths of the links
/// from there to the tool, as the URDF gives them; and that joint's position (robot frame)
/// with every prismatic variable at its lower and at its upper limit.
pub fn arm_reach(robot: &Robot, group: &Group) -> Option<(f64, [Point3<f64>; 2])> {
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
    // From the tip up to the first rotating joint: every joint origin on the way.
    let mut length = robot.tool.1.translation.vector.norm() + FINGER_REACH;
    let mut link = group.tip;
    loop {
        let j = model.links[link].parent_joint?;
        length += model.joints[j].origin.translation.vector.norm();
        if j == first {
            break;
        }
        link = model.joints[j].parent;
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
    // The first rotating joint's own offset does not add reach: its origin is the centre.
    length -= model.joints[first].origin.translation.vector.norm();
    Some((length, [at(false), at(true)]))
}

/// The distance from `p` to the segment `a`–`b`.
pub(crate) fn to_segment(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// The objects a goal literal moves, when it does not hold already.
fn moved_by(scene: &Scene, start: &FinalState, literal: &str) -> Option<String> {
    let words: Vec<String> = literal
        .trim_matches(|c| c == '(' || c == ')')
        .split_whitespace()
        .map(str::to_lowercase)
        .collect();
    let object = words.get(1)?.clone();
    match start.satisfies(scene, &scene.points, literal) {
        Ok(true) => None,
        _ => Some(object),
    }
}

/// Why the scene can have no plan, if a cheap argument shows it.
pub fn disproof(robot: &Robot, scene: &Scene, spec: DomainSpec) -> Option<String> {
    let start = FinalState::of_start(scene);
    let objects: BTreeMap<String, (&Shape, &Pose)> = scene
        .objects
        .iter()
        .map(|o| (o.name.to_lowercase(), (&o.shape, &o.pose)))
        .collect();
    let reach = robot
        .group(spec.arm_group)
        .ok()
        .and_then(|g| arm_reach(robot, g));
    let base = scene.robot.base.isometry();
    for literal in &scene.goal {
        let Some(o) = moved_by(scene, &start, literal) else {
            continue;
        };
        let Some(&(shape, pose)) = objects.get(&o) else {
            continue;
        };
        if grasps(shape).is_empty() {
            return Some(format!(
                "`{o}` cannot be grasped: no side of it is narrower than the gripper opens ({:.1} cm)",
                100.0 * super::grasps::MAX_WIDTH
            ));
        }
        let held = start.held.as_deref() == Some(o.as_str());
        if let (false, false, Some((r, [lo, hi]))) = (spec.mobile, held, &reach) {
            let (lo, hi) = (base * lo, base * hi);
            let p = Point3::from(pose.xyz);
            let d = to_segment(&p, &lo, &hi) - footprint(shape).max(shape_half_height(shape));
            if d > *r {
                return Some(format!(
                    "`{o}` is out of reach: it stands {:.2} m from the arm's shoulder, which reaches {:.2} m (from the robot model) and the base does not move",
                    d, r
                ));
            }
        }
        let shoulder = reach
            .filter(|_| !spec.mobile)
            .map(|(r, [lo, hi])| (r, base * lo, base * hi));
        if let Some(why) = no_room(scene, literal, &o, shape, shoulder) {
            return Some(why);
        }
    }
    None
}

fn shape_half_height(shape: &Shape) -> f64 {
    crate::scene::half_height(shape)
}

/// `(on o s)` with `s` a surface that the fixed obstacles cover wherever `o` could stand, or,
/// with a fixed base (`shoulder`: the reach and the shoulder's segment), that lies wholly
/// beyond reach.
fn no_room(
    scene: &Scene,
    literal: &str,
    o: &str,
    shape: &Shape,
    shoulder: Option<(f64, Point3<f64>, Point3<f64>)>,
) -> Option<String> {
    let words: Vec<String> = literal
        .trim_matches(|c| c == '(' || c == ')')
        .split_whitespace()
        .map(str::to_lowercase)
        .collect();
    let [p, _, s] = words.as_slice() else {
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
    let fixed: Vec<WorldShape> = scene
        .obstacles
        .iter()
        .filter(|x| x.name != support.name)
        .map(|x| WorldShape::new(&x.name, &x.shape, &x.pose.isometry()))
        .collect();
    let grid = placements.grid(0.01, 8);
    if let Some((r, lo, hi)) = shoulder {
        let nearest = grid
            .iter()
            .map(|p| to_segment(&Point3::from(p.xyz), &lo, &hi))
            .fold(f64::INFINITY, f64::min)
            - footprint(shape).max(shape_half_height(shape));
        if nearest > r {
            return Some(format!(
                "`{}` is out of reach for `{o}`: its nearest spot is {nearest:.2} m from the arm's shoulder, which reaches {r:.2} m (from the robot model) and the base does not move",
                surface.name
            ));
        }
    }
    let free = grid.iter().any(|pose| {
        let placed = WorldShape::new(o, shape, &pose.isometry());
        fixed.iter().all(|f| shapes_clear(&placed, f))
    });
    (!free).then(|| {
        format!(
            "`{o}` has no room on `{}`: fixed obstacles cover every spot where it could stand",
            surface.name
        )
    })
}
