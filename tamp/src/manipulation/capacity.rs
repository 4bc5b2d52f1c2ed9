//! How tall a stack each surface may hold with the base fixed: the arm must still reach the
//! top of it, clear of what stands over it. A symbolic model may leave this out (the TAMP
//! benchmark's blocksworld has a ceiling 0.535 m over its table), so a classical plan of it
//! may build a tower no arm can finish; the benchmark's staging plan keeps within these.

use super::DomainSpec;
use super::disproof::graspable_at;
use super::world::World;
use crate::scene::{Movable, Scene};
use migu_robots::Robot;
use nalgebra::{Isometry3, Point3, Translation3};
use std::collections::BTreeMap;

/// IK restarts per grasp and way in when trying a level.
const RESTARTS: u64 = 2;

/// For each surface of the scene on which fewer than all of its movables can be stacked,
/// how many can: a stack of copies of the tallest movable at the region's centre and at its
/// point nearest the base, level by level, until no grasp of the top one has an approach by
/// any way in clear of the fixed world. An optimistic bound (other objects are left out),
/// for the staging plan only.
pub fn stack_capacities(robot: &Robot, scene: &Scene, spec: DomainSpec) -> BTreeMap<String, usize> {
    let mut out = BTreeMap::new();
    let Some(tallest) = scene
        .objects
        .iter()
        .map(|o| (height(o), o))
        .max_by(|a, b| a.0.total_cmp(&b.0))
    else {
        return out;
    };
    let (h, o) = tallest;
    let mut bare = scene.clone();
    bare.objects = vec![o.clone()];
    let Ok(world) = World::new(robot, &bare, spec) else {
        return out;
    };
    let base = scene.robot.base.isometry();
    let name = o.name.to_lowercase();
    let bottom = -o.origin_height();
    for s in &scene.surfaces {
        let Some((surface, obstacle)) = scene.surface(&s.name) else {
            continue;
        };
        let top = obstacle.pose.isometry();
        let local = top.inverse() * Point3::from(base.translation.vector);
        let plane = surface.plane(obstacle);
        let points = [
            Point3::new(
                (surface.min[0] + surface.max[0]) / 2.0,
                (surface.min[1] + surface.max[1]) / 2.0,
                plane,
            ),
            Point3::new(
                local.x.clamp(surface.min[0], surface.max[0]),
                local.y.clamp(surface.min[1], surface.max[1]),
                plane,
            ),
        ];
        let reached = |level: usize| {
            points.iter().any(|p| {
                let at = top * p;
                let pose = Isometry3::from_parts(
                    Translation3::new(at.x, at.y, at.z - bottom + level as f64 * h),
                    o.pose.isometry().rotation,
                );
                graspable_at(&world, &name, o, &pose, RESTARTS, None)
            })
        };
        if let Some(level) = (0..scene.objects.len()).find(|&l| !reached(l)) {
            out.insert(s.name.to_lowercase(), level);
        }
    }
    out
}

/// The object's height (m) as it stands.
fn height(o: &Movable) -> f64 {
    let w = crate::geometry::WorldShape::new(&o.name, &o.shape, &o.pose.isometry());
    f64::from(w.aabb.maxs.z - w.aabb.mins.z)
}
