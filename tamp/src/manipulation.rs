//! Pick-and-place for Fetch over one set of typed streams: grasps, placements on surfaces, on
//! other objects and near goal points, inverse kinematics with a straight approach, base poses
//! from the inverse-reachability map, arm and base motions, collision tests, and an independent
//! replay of plans. The tabletop domain ([`crate::tabletop`], the base fixed) and the mobile
//! domain ([`crate::mobile`], the base a planning variable) are two [`DomainSpec`]s over it.

mod base;
mod blockers;
mod capacity;
mod clashes;
mod disproof;
mod grasps;
pub(crate) mod placement;
mod plan;
mod replay;
mod retime;
mod stance;
mod streams;
mod task;
mod timeline;
mod value;
mod world;
mod written;

pub use base::{BasePoseCandidate, BasePoses, BaseSampler, RankingStats};
pub use blockers::{blockers, stages_clear_of_blockers};
pub use capacity::stack_capacities;
pub use clashes::{PointClash, point_clashes};
pub use disproof::{ArmReach, arm_reach, disproof, ungraspable_from_base};
pub use grasps::{TEMPLATE_TURNS, grasps, object_grasps, pre_grasp};
pub use placement::footprint;
pub use plan::{PlanStepOut, PlanningOptions, SceneOutcome, ScenePlan, plan_scene};
pub use replay::{FinalState, REPLAY_RESOLUTION, replay};
pub use stance::{Stance, choose_stance};
pub use streams::registry;
pub use task::task;
pub use timeline::{
    APPROACH_SLOWDOWN, TimedAction, Timeline, TimelineSample, timeline, trajectory_timeline,
};
pub use value::Value;
pub use written::{WrittenPlan, WrittenStep, check_written, timeline_written};

use crate::scene::{Scene, base_of};
use migu_robots::model::Shape;
use nalgebra::Isometry3;

/// How deep two objects may interpenetrate and still count as touching, not colliding (m):
/// the streams' pose tests and the replay use the same.
pub const TOUCH_TOLERANCE: f64 = 1e-3;

/// A domain of this module: its PDDL files and how the robot moves in it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DomainSpec {
    /// The scene file's name for it (`"domain"` field).
    pub name: &'static str,
    /// The PDDL domain's text.
    pub domain: &'static str,
    /// The stream declarations' text.
    pub streams: &'static str,
    /// The group that manipulates (torso and arm).
    pub arm_group: &'static str,
    /// Whether the base is a planning variable (base poses and base motions).
    pub mobile: bool,
}

impl DomainSpec {
    /// The domain a scene names.
    pub fn of(scene: &Scene) -> DomainSpec {
        match scene.domain {
            crate::scene::DomainName::Tabletop => crate::tabletop::DOMAIN,
            crate::scene::DomainName::Mobile => crate::mobile::DOMAIN,
        }
    }
}

/// Where an object rests: on a surface (its name) or on another object.
pub fn support_of(scene: &Scene, shape: &Shape, pose: &Isometry3<f64>) -> Option<String> {
    let z = pose.translation.z - base_of(shape);
    for s in &scene.surfaces {
        let Some((surf, obstacle)) = scene.surface(&s.name) else {
            continue;
        };
        let top = obstacle.pose.isometry();
        let local = top.inverse() * nalgebra::Point3::from(pose.translation.vector);
        let top_z = (top * nalgebra::Point3::new(local.x, local.y, surf.plane(obstacle))).z;
        let (lo, hi) = surf.origin_region(0.0);
        let inside = (lo[0] - 1e-6..=hi[0] + 1e-6).contains(&(local.x))
            && (lo[1] - 1e-6..=hi[1] + 1e-6).contains(&(local.y));
        if inside && (z - top_z).abs() < 2e-3 {
            return Some(s.name.clone());
        }
    }
    None
}

/// Whether an object at `p` rests on `below` standing at `below_pose`: its origin within
/// 2 cm of where `below` stacks objects, at most 2 mm above it.
pub fn rests_on(
    shape: &Shape,
    p: &Isometry3<f64>,
    below: &crate::scene::Movable,
    below_pose: &Isometry3<f64>,
) -> bool {
    let at = below.stack_point(below_pose);
    let gap = p.translation.z - base_of(shape) - at.z;
    let dxy = (p.translation.vector - at.coords).xy().norm();
    (-1e-4..=2e-3).contains(&gap) && dxy < 0.02
}

/// How far toward the grasp an approach is collision-checked with the carried object: the
/// instant of contact with the support is not a collision.
pub const SHORT_OF_CONTACT: f64 = 0.85;

/// How far the timing of an approach may cut the corners between its waypoints (rad):
/// they lie on one straight line of the tool, and a tenth of a millimetre's blend at the
/// tool keeps the hand moving instead of stopping a centimetre at a time.
pub const APPROACH_DEVIATION: f64 = 1e-4;

/// Waypoints of a path.
pub type Waypoints = [Vec<f64>];

/// An approach path's two parts: the reach up to the pre-grasp (its last waypoint) and the
/// approach from there to the grasp, the last `segments` segments; `None` when the path
/// does not have that many.
pub fn split_approach(path: &[Vec<f64>], segments: usize) -> Option<(&Waypoints, &Waypoints)> {
    let n = path.len();
    (segments >= 1 && segments < n).then(|| (&path[..n - segments], &path[n - 1 - segments..]))
}

/// The approach from the pre-grasp up to [`SHORT_OF_CONTACT`] of its way to the grasp (its
/// waypoints are equal steps of the tool), the last point interpolated within its segment.
pub fn short_of_contact(approach: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let segments = approach.len().saturating_sub(1);
    let at = SHORT_OF_CONTACT * segments as f64;
    let whole = (at.floor() as usize).min(segments);
    let mut out: Vec<Vec<f64>> = approach[..=whole].to_vec();
    let frac = at - whole as f64;
    if frac > 1e-9 && whole < segments {
        let (a, b) = (&approach[whole], &approach[whole + 1]);
        out.push(a.iter().zip(b).map(|(x, y)| x + frac * (y - x)).collect());
    }
    out
}
