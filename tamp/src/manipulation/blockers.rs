//! Objects in the way, found before the search: a stage that moves an object whose every
//! approach, where it stands or where it must go, passes through other objects needs those
//! moved first (the TAMP benchmark's non-monotonic problem stands a red stick in front of
//! each green one and a blue one in front of each green target). A search finds such detours
//! only by refuting one approach after another; the stages can say so at once: park the
//! objects in the way on a surface, make the move, and put them back where the stage after
//! wants them.
//!
//! An approach is the robot's straight way in to a grasp (from a base pose of the
//! inverse-reachability map when the base moves), made clear of the fixed world; the objects
//! in its way are those it touches where they stand. The fewest over the approaches tried are
//! the blockers (none when one approach is clear of all).

use super::DomainSpec;
use super::base::base_poses_for_grasp;
use super::grasps::{WayIn, object_grasps};
use super::world::World;
use crate::scene::{Pose, Scene};
use migu_robots::Robot;
use nalgebra::{Isometry3, Point3};
use std::collections::{BTreeMap, BTreeSet};

/// Grasps tried per object: every `GRASP_STRIDE`-th of its grasps (a template's 16 turns
/// give four approaches a quarter turn apart).
const GRASP_STRIDE: usize = 4;

/// Base poses tried per grasp when the base moves (the best ranked).
const BASES_PER_GRASP: usize = 3;

/// Path resolution of the test against an object (rad), as the streams' trajectory test.
const RESOLUTION: f64 = 0.02;

/// An approach: the base pose it is made from (`None`: the scene's), and the arm's path.
type Approach = (Option<[f64; 3]>, Vec<Vec<f64>>);

/// The objects in the way of every approach to a grasp of `object` at `pose`, the others
/// where `poses` puts them (an object left out is not in the way): `None` when no approach
/// clears the fixed world, an empty set when one clears everything.
pub fn blockers(
    robot: &Robot,
    scene: &Scene,
    object: &str,
    pose: &Isometry3<f64>,
    poses: &BTreeMap<String, Isometry3<f64>>,
    seed: u64,
) -> Option<BTreeSet<String>> {
    let spec = DomainSpec::of(scene);
    let o = scene
        .objects
        .iter()
        .find(|m| m.name.eq_ignore_ascii_case(object))?;
    let world = World::new(robot, scene, spec).ok()?;
    let name = o.name.to_lowercase();
    let irm = spec
        .mobile
        .then(|| migu_robots::shipped_irm(&scene.robot.name).ok())
        .flatten();
    let mut best: Option<BTreeSet<String>> = None;
    for (in_tool, _) in object_grasps(o).into_iter().step_by(GRASP_STRIDE) {
        let grasp = Pose::from_isometry(&in_tool);
        let tool = pose * in_tool.inverse();
        let approaches: Vec<Approach> = if spec.mobile {
            let (ranked, _) = base_poses_for_grasp(
                &world,
                irm.as_ref(),
                super::BaseSampler::Irm,
                &name,
                pose,
                &grasp,
                seed,
            );
            ranked
                .into_iter()
                .take(BASES_PER_GRASP)
                .map(|c| (Some(c.base), c.approach))
                .collect()
        } else {
            WayIn::all(&tool)
                .filter_map(|way| world.approach(None, &name, &tool, &grasp, seed, way))
                .map(|path| (None, path))
                .collect()
        };
        for (base, path) in approaches {
            let hit: BTreeSet<String> = poses
                .iter()
                .filter(|(other, _)| !other.eq_ignore_ascii_case(&name))
                .filter(|(other, at)| !clear_of(&world, base, &path, (&name, &grasp), other, at))
                .map(|(other, _)| other.clone())
                .collect();
            if hit.is_empty() {
                return Some(hit);
            }
            if best.as_ref().is_none_or(|b| hit.len() < b.len()) {
                best = Some(hit);
            }
        }
    }
    best
}

/// Whether the approach `path` clears `other` at `at` (the hand empty all the way in, then
/// holding `o` out again until just short of where it was).
fn clear_of(
    world: &World,
    base: Option<[f64; 3]>,
    path: &[Vec<f64>],
    (o, grasp): (&str, &Pose),
    other: &str,
    at: &Isometry3<f64>,
) -> bool {
    let mut poses = BTreeMap::new();
    poses.insert(other.to_string(), Pose::from_isometry(at));
    world.approach_clear_among(base, &poses, (o, grasp), path, RESOLUTION)
}

/// An `(on x y)` atom's two names.
fn on_atom(atom: &str) -> Option<(String, String)> {
    let words: Vec<&str> = atom
        .trim()
        .strip_prefix('(')?
        .strip_suffix(')')?
        .split_whitespace()
        .collect();
    match words.as_slice() {
        ["on", x, y] => Some((x.to_lowercase(), y.to_lowercase())),
        _ => None,
    }
}

/// The scene's stages with detours for objects in the way: where the move from one stage's
/// state to the next (the last to the goal) takes an object from a pose known at that point
/// (where it started, or a point surface it was put on) or to a point surface, and the
/// objects standing at known poses block every approach there, each blocker is first parked
/// on the region surface nearest it, the move made with them parked, and the next stage then
/// puts them back. Returns the stages and one sentence per detour.
pub fn stages_clear_of_blockers(
    robot: &Robot,
    scene: &Scene,
    seed: u64,
) -> (Vec<Vec<String>>, Vec<String>) {
    let mut notes = Vec::new();
    let mut known: BTreeMap<String, Isometry3<f64>> = scene
        .objects
        .iter()
        .map(|o| (o.name.to_lowercase(), o.pose.isometry()))
        .collect();
    // Where each object rests before the first stage, in the stages' words.
    let mut support: BTreeMap<String, String> = scene
        .objects
        .iter()
        .filter_map(|o| {
            let s = super::support_of(scene, &o.shape, &o.pose.isometry())?;
            Some((o.name.to_lowercase(), s.to_lowercase()))
        })
        .collect();
    let goal: Vec<String> = scene.goal.clone();
    let mut out: Vec<Vec<String>> = Vec::new();
    let states: Vec<&Vec<String>> = scene.stages.iter().chain(std::iter::once(&goal)).collect();
    let last = states.len() - 1;
    for (k, state) in states.iter().enumerate() {
        let atoms: Vec<(String, String)> = state.iter().filter_map(|a| on_atom(a)).collect();
        let moved: Vec<&(String, String)> = atoms
            .iter()
            .filter(|(x, y)| support.get(x) != Some(y))
            .collect();
        let mut in_way = BTreeSet::new();
        let mut lands: BTreeMap<String, Option<Isometry3<f64>>> = BTreeMap::new();
        for (x, y) in &moved {
            // Not in the way: what it stands on, before or after, and what stands on it.
            let others: BTreeMap<String, Isometry3<f64>> = known
                .iter()
                .filter(|(n, _)| {
                    *n != x && support.get(x) != Some(*n) && *n != y && support.get(*n) != Some(x)
                })
                .map(|(n, p)| (n.clone(), *p))
                .collect();
            if let Some(from) = known.get(x)
                && let Some(b) = blockers(robot, scene, x, from, &others, seed)
            {
                in_way.extend(b);
            }
            let to = scene.pose_on_point(x, y);
            if let Some(to) = &to
                && let Some(b) = blockers(robot, scene, x, to, &others, seed)
            {
                in_way.extend(b);
            }
            lands.insert(x.clone(), to);
        }
        for (x, _) in &moved {
            in_way.remove(x);
        }
        // Park each blocker, then make the move with them parked.
        let parked: Vec<(String, String)> = in_way
            .iter()
            .filter_map(|b| Some((b.clone(), park_for(scene, b, known.get(b)?)?)))
            .collect();
        if !parked.is_empty() {
            let before: Vec<String> = out.last().cloned().unwrap_or_else(|| {
                support
                    .iter()
                    .map(|(x, y)| format!("(on {x} {y})"))
                    .collect()
            });
            let mut stage = before;
            for (b, park) in &parked {
                set_atom(&mut stage, b, park);
                out.push(stage.clone());
            }
            let mut with = (*state).clone();
            for (b, park) in &parked {
                set_atom(&mut with, b, park);
            }
            out.push(with);
            notes.push(format!(
                "{} in the way of {}: parked on {} first{}",
                names(parked.iter().map(|(b, _)| b.as_str())),
                names(moved.iter().map(|(x, _)| x.as_str())),
                names(parked.iter().map(|(_, p)| p.as_str())),
                if parked
                    .iter()
                    .any(|(b, _)| atoms.iter().any(|(x, _)| x == b))
                {
                    ", then put back"
                } else {
                    ""
                }
            ));
            for (b, park) in &parked {
                known.remove(b);
                support.insert(b.clone(), park.clone());
            }
        }
        if k < last {
            out.push((*state).clone());
        }
        for (x, y) in &moved {
            support.insert(x.clone(), y.clone());
            match lands.get(x).copied().flatten() {
                Some(p) => known.insert(x.clone(), p),
                None => known.remove(x),
            };
        }
        // A parked blocker put back on a point stands there again.
        for (x, y) in &atoms {
            if support.get(x) != Some(y) {
                support.insert(x.clone(), y.clone());
                match scene.pose_on_point(x, y) {
                    Some(p) => known.insert(x.clone(), p),
                    None => known.remove(x),
                };
            }
        }
    }
    (out, notes)
}

/// `` `a`, `b` `` for names.
fn names<'a>(it: impl Iterator<Item = &'a str>) -> String {
    it.map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// Replaces `x`'s `(on x _)` atom in `stage` by `(on x y)`.
fn set_atom(stage: &mut Vec<String>, x: &str, y: &str) {
    stage.retain(|a| on_atom(a).is_none_or(|(ax, _)| ax != x));
    stage.push(format!("(on {x} {y})"));
    stage.sort();
}

/// The region surface (not a point) `b` may rest on whose region's centre is nearest `at`.
fn park_for(scene: &Scene, b: &str, at: &Isometry3<f64>) -> Option<String> {
    let o = scene
        .objects
        .iter()
        .find(|o| o.name.eq_ignore_ascii_case(b))?;
    scene
        .surfaces
        .iter()
        .filter(|s| scene.may_rest_on(o, &s.name))
        .filter_map(|s| {
            let (surface, obstacle) = scene.surface(&s.name)?;
            let area = (surface.max[0] - surface.min[0]) * (surface.max[1] - surface.min[1]);
            (area > 1e-6).then(|| {
                let c = obstacle.pose.isometry()
                    * Point3::new(
                        (surface.min[0] + surface.max[0]) / 2.0,
                        (surface.min[1] + surface.max[1]) / 2.0,
                        surface.plane(obstacle),
                    );
                (
                    (c - Point3::from(at.translation.vector)).norm(),
                    s.name.to_lowercase(),
                )
            })
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stick on a table with another 6 cm in front of it (2 cm between them) and sticks
    /// 6 cm to either side, each grasped only from the side: the goal puts the middle one on
    /// a spot at the table's far edge.
    fn hemmed_in() -> Scene {
        let stick = |name: &str, x: f64, y: f64| {
            serde_json::json!({
                "name": name,
                "shape": {"type": "box", "half_extents": [0.02, 0.02, 0.1]},
                "pose": {"xyz": [x, y, 0.84]},
                "grasps": [{"tool": {"xyz": [0.0, 0.0, 0.12]}, "axis": [0.0, 0.0, 1.0], "kind": "side"}]
            })
        };
        serde_json::from_value(serde_json::json!({
            "robot": {"name": "fetch", "base": {"xyz": [0.0, 0.0, 0.0]},
                      "configuration": {"torso_lift_joint": 0.2, "shoulder_pan_joint": 1.32,
                          "shoulder_lift_joint": 1.4, "upperarm_roll_joint": -0.2,
                          "elbow_flex_joint": 1.72, "forearm_roll_joint": 0.0,
                          "wrist_flex_joint": 1.66, "wrist_roll_joint": 0.0}},
            "obstacles": [{"name": "table", "shape": {"type": "box", "half_extents": [0.4, 0.6, 0.37]},
                           "pose": {"xyz": [0.95, 0.0, 0.37]}}],
            "surfaces": [
                {"name": "top", "on": "table", "min": [-0.38, -0.55], "max": [0.38, 0.55]},
                {"name": "spot", "on": "table", "min": [-0.25, 0.35], "max": [-0.25, 0.35]}
            ],
            "objects": [stick("middle", 0.76, 0.0), stick("front", 0.70, 0.0),
                        stick("left", 0.76, 0.06), stick("right", 0.76, -0.06)],
            "goal": ["(on middle spot)"]
        }))
        .unwrap()
    }

    #[test]
    fn a_stick_hemmed_in_on_three_sides_is_freed_first() {
        let robot = Robot::named("fetch").unwrap();
        let scene = hemmed_in();
        let poses: BTreeMap<String, Isometry3<f64>> = scene
            .objects
            .iter()
            .map(|o| (o.name.clone(), o.pose.isometry()))
            .collect();
        let middle = poses["middle"];
        let others: BTreeMap<_, _> = poses
            .iter()
            .filter(|(n, _)| *n != "middle")
            .map(|(n, p)| (n.clone(), *p))
            .collect();
        let b = blockers(&robot, &scene, "middle", &middle, &others, 0).unwrap();
        assert_eq!(b.len(), 1, "one neighbour moved frees one side: {b:?}");
        // With nothing around it, nothing is in the way.
        let alone = blockers(&robot, &scene, "middle", &middle, &BTreeMap::new(), 0).unwrap();
        assert!(alone.is_empty());
        // The stages park the blocker on the table top, then make the move.
        let (stages, notes) = stages_clear_of_blockers(&robot, &scene, 0);
        let parked = b.iter().next().unwrap();
        assert_eq!(stages.len(), 2, "{stages:?}");
        assert!(
            stages[0].contains(&format!("(on {parked} top)")),
            "{stages:?}"
        );
        assert!(
            stages[1].contains(&"(on middle spot)".to_string()),
            "{stages:?}"
        );
        assert!(
            notes[0].contains(&format!("`{parked}` in the way of `middle`")),
            "{notes:?}"
        );
    }
}
