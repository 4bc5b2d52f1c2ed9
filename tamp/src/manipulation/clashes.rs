//! Objects that cannot both stand on two fixed points: a peg or a target holds an object at
//! one place, so two objects on two such points overlap at every turn or at none, whatever
//! the plan. A classical plan that never puts both there at once is a plan the geometry can
//! follow; where the task's own model has none, no geometric plan exists (the published
//! Hanoi towers of five and six discs: neighbouring pegs stand closer than two large discs'
//! radii add up to).

use super::TOUCH_TOLERANCE;
use super::placement::{POINT_TURNS, footprint, nearest_turn};
use crate::geometry::WorldShape;
use crate::scene::Scene;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::BoundingVolume;

/// Two objects that overlap when each stands on its point, at every turn either may take.
#[derive(Debug, Clone, PartialEq)]
pub struct PointClash {
    /// One object.
    pub object: String,
    /// The point it stands on.
    pub point: String,
    /// The other object.
    pub other: String,
    /// The point the other stands on.
    pub other_point: String,
    /// How deep they overlap at least, at the turns where they overlap least (m).
    pub depth: f64,
}

impl std::fmt::Display for PointClash {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "`{}` on `{}` and `{}` on `{}` overlap by at least {:.1} mm",
            self.object,
            self.point,
            self.other,
            self.other_point,
            1e3 * self.depth
        )
    }
}

/// Every pair of objects and distinct points they may stand on (by
/// [`Scene::may_rest_on`]) where the two overlap beyond touching at each pair of turns the
/// planner stands them at on a point: sixteenths of a turn about the vertical, from the turn
/// each stands at at the start when its grasps are templates, else from the support's (a
/// faceted disc's facets may face each other, so a solid of revolution is tried at each). Each pair once, in scene order.
pub fn point_clashes(scene: &Scene) -> Vec<PointClash> {
    let points: Vec<&str> = scene
        .surfaces
        .iter()
        .filter(|s| scene.point_of(&s.name).is_some())
        .map(|s| s.name.as_str())
        .collect();
    // Each object on each point it may stand on, at each of its turns.
    struct Standing<'a> {
        object: usize,
        point: &'a str,
        reach: f64,
        at: Isometry3<f64>,
        turns: Vec<WorldShape>,
    }
    let mut standing: Vec<Standing> = Vec::new();
    for (k, o) in scene.objects.iter().enumerate() {
        for &p in points.iter().filter(|p| scene.may_rest_on(o, p)) {
            let (Some(mut at), Some((_, support))) =
                (scene.pose_on_point(&o.name, p), scene.surface(p))
            else {
                continue;
            };
            // Template grasps are fixed in the object: its turns are kept from its own;
            // other objects turn from the support's.
            if o.grasps.is_empty() {
                at.rotation = support.pose.isometry().rotation;
            }
            let turns = (0..POINT_TURNS)
                .map(|t| {
                    let turn = UnitQuaternion::from_axis_angle(
                        &Vector3::z_axis(),
                        nearest_turn(t, POINT_TURNS),
                    );
                    let pose = Isometry3::from_parts(at.translation, turn * at.rotation);
                    WorldShape::new(&o.name, &o.shape, &pose)
                })
                .collect();
            standing.push(Standing {
                object: k,
                point: p,
                reach: footprint(&o.shape),
                at,
                turns,
            });
        }
    }
    let mut out = Vec::new();
    for (i, a) in standing.iter().enumerate() {
        for b in &standing[i + 1..] {
            let apart = (a.at.translation.vector - b.at.translation.vector)
                .xy()
                .norm();
            if a.object == b.object || a.point == b.point || apart > a.reach + b.reach {
                continue;
            }
            let least = a
                .turns
                .iter()
                .flat_map(|sa| {
                    b.turns.iter().map(move |sb| {
                        if !sa.aabb.intersects(&sb.aabb) {
                            return 0.0;
                        }
                        crate::recheck::depth(
                            &sa.shape_pose,
                            &*sa.shape,
                            &sb.shape_pose,
                            &*sb.shape,
                        )
                    })
                })
                .fold(f64::INFINITY, f64::min);
            if least >= TOUCH_TOLERANCE {
                out.push(PointClash {
                    object: scene.objects[a.object].name.clone(),
                    point: a.point.to_string(),
                    other: scene.objects[b.object].name.clone(),
                    other_point: b.point.to_string(),
                    depth: least,
                });
            }
        }
    }
    out
}
