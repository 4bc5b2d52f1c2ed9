//! The independent re-check of paths: every interpolated configuration at a fine uniform
//! resolution, every robot body against every world shape and every checked self pair,
//! with exact parry queries only. It shares no code path with the planner's checker
//! beyond the scene's shapes.

use crate::errors::Result;
use crate::geometry::WorldShape;
use crate::scene::Scene;
use migu_robots::acm::{LinkShapes, link_shapes, links_collide, shapes_touch};
use migu_robots::robot::{Robot, Variable};
use nalgebra::Isometry3;
use parry3d::bounding_volume::BoundingVolume;

/// Exact, uniform re-checking of paths for one group.
pub struct Rechecker {
    robot: Robot,
    group: migu_robots::Group,
    base: Isometry3<f64>,
    template: Vec<f64>,
    shapes: Vec<LinkShapes>,
    world: Vec<WorldShape>,
    held: Option<(usize, Isometry3<f64>, WorldShape)>,
    /// Link pairs with geometry that may not touch.
    pairs: Vec<(usize, usize)>,
    /// Per link, a sphere around all its shapes (link frame): pairs and obstacles beyond
    /// it skip the exact queries.
    bounds: Vec<(nalgebra::Point3<f64>, f64)>,
    self_check: bool,
}

impl Rechecker {
    /// A re-checker for `group` in `scene`.
    pub fn new(robot: &Robot, scene: &Scene, group: &str) -> Result<Rechecker> {
        let g = robot.group(group)?.clone();
        let mut template = robot.reference.clone();
        for (name, v) in &scene.robot.configuration {
            template[robot.model.joint(name)?] = *v;
        }
        let shapes: Vec<LinkShapes> = (0..robot.model.links.len())
            .map(|l| link_shapes(&robot.model, l))
            .collect();
        let held_name = scene.held.as_ref().map(|h| h.object.clone());
        let world = scene
            .obstacles
            .iter()
            .map(|o| WorldShape::new(&o.name, &o.shape, &o.pose.isometry()))
            .chain(
                scene
                    .objects
                    .iter()
                    .filter(|o| Some(&o.name) != held_name.as_ref())
                    .map(|o| WorldShape::new(&o.name, &o.shape, &o.pose.isometry())),
            )
            .collect();
        let held = scene.held.as_ref().and_then(|h| {
            let o = scene.objects.iter().find(|o| o.name == h.object)?;
            Some((
                robot.tool.0,
                robot.tool.1 * h.grasp.isometry(),
                WorldShape::new(&o.name, &o.shape, &Isometry3::identity()),
            ))
        });
        let with_geometry = |l: usize| !robot.model.links[l].collisions.is_empty();
        let n = robot.model.links.len();
        let pairs = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .filter(|&(a, b)| with_geometry(a) && with_geometry(b) && !robot.is_allowed(a, b))
            .collect();
        let bounds = shapes
            .iter()
            .map(|link: &LinkShapes| {
                let boxes = link.iter().map(|(o, s)| s.compute_aabb(o));
                match boxes.reduce(|a, b| a.merged(&b)) {
                    Some(b) => (b.center().cast::<f64>(), f64::from(b.half_extents().norm())),
                    None => (nalgebra::Point3::origin(), 0.0),
                }
            })
            .collect();
        Ok(Rechecker {
            pairs,
            bounds,
            robot: robot.clone(),
            group: g,
            base: scene.robot.base.isometry(),
            template,
            shapes,
            world,
            held,
            self_check: true,
        })
    }

    /// The same re-checker against the world only: robot self pairs are skipped. For a path
    /// already re-checked in full, tested again against one more object.
    pub fn world_only(mut self) -> Rechecker {
        self.self_check = false;
        self
    }

    /// The first problem along the path (`None` when it is free), checking every
    /// configuration at most `resolution` apart in every joint, endpoints included.
    pub fn check_path(&mut self, path: &[Vec<f64>], resolution: f64) -> Option<String> {
        for (s, w) in path.windows(2).enumerate() {
            let span = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let n = (span / resolution).ceil().max(1.0) as usize;
            for i in 0..=n {
                let t = i as f64 / n as f64;
                let q: Vec<f64> = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|(a, b)| a + (b - a) * t)
                    .collect();
                if let Some(why) = self.check(&q) {
                    return Some(format!("segment {s} at t = {t:.3}: {why}"));
                }
            }
        }
        if path.len() == 1 {
            return self.check(&path[0]);
        }
        None
    }

    /// Every link's world pose at `q`, or why `q` is out of its limits.
    fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, String> {
        let model = &self.robot.model;
        let mut full = self.template.clone();
        let (mut x, mut y, mut yaw) = (
            self.base.translation.x,
            self.base.translation.y,
            self.base.rotation.euler_angles().2,
        );
        let mut planar = false;
        for (v, &value) in self.group.variables.iter().zip(q) {
            if value < v.limits.lower - 1e-9 || value > v.limits.upper + 1e-9 {
                return Err(format!(
                    "{} = {value} is outside [{}, {}]",
                    v.name, v.limits.lower, v.limits.upper
                ));
            }
            match v.variable {
                Variable::Joint(j) => full[j] = value,
                Variable::BaseX => (x, planar) = (value, true),
                Variable::BaseY => (y, planar) = (value, true),
                Variable::BaseYaw => (yaw, planar) = (value, true),
            }
        }
        model.apply_mimics(&mut full);
        let root = if planar {
            crate::collision::planar(x, y, yaw, self.base.translation.z)
        } else {
            self.base
        };
        let mut poses = Vec::new();
        model.forward_kinematics(&full, &mut poses);
        Ok(poses.iter().map(|p| root * p).collect())
    }

    /// The deepest contact of the robot at `q` with the world or itself: the two bodies and
    /// how deep they overlap (m); for saying why a start is refused.
    pub fn deepest_contact(&self, q: &[f64]) -> Option<(String, String, f64)> {
        let model = &self.robot.model;
        let poses = self.link_poses(q).ok()?;
        let mut deepest: Option<(String, String, f64)> = None;
        let mut keep = |a: &str, b: &str, d: f64| {
            if d > deepest.as_ref().map_or(0.0, |x| x.2) {
                deepest = Some((a.to_string(), b.to_string(), d));
            }
        };
        for (l, shapes) in self.shapes.iter().enumerate() {
            let p = poses[l].cast::<f32>();
            for w in &self.world {
                for (o, s) in shapes.iter() {
                    keep(
                        &model.links[l].name,
                        &w.name,
                        depth(&(p * o), &**s, &w.shape_pose, &*w.shape),
                    );
                }
            }
        }
        if self.self_check {
            for &(a, b) in &self.pairs {
                let (pa, pb) = (poses[a].cast::<f32>(), poses[b].cast::<f32>());
                for (oa, sa) in self.shapes[a].iter() {
                    for (ob, sb) in self.shapes[b].iter() {
                        keep(
                            &model.links[a].name,
                            &model.links[b].name,
                            depth(&(pa * oa), &**sa, &(pb * ob), &**sb),
                        );
                    }
                }
            }
        }
        deepest
    }

    /// The first problem of one configuration.
    pub fn check(&mut self, q: &[f64]) -> Option<String> {
        let model = &self.robot.model;
        let poses = match self.link_poses(q) {
            Ok(p) => p,
            Err(why) => return Some(why),
        };
        let centres: Vec<nalgebra::Point3<f64>> = poses
            .iter()
            .zip(&self.bounds)
            .map(|(p, (c, _))| p * c)
            .collect();
        for (l, shapes) in self.shapes.iter().enumerate() {
            let (c, r) = (centres[l].cast::<f32>(), self.bounds[l].1 as f32);
            for w in &self.world {
                let gap = (w.aabb.mins - c).sup(&nalgebra::Vector3::zeros())
                    + (c - w.aabb.maxs).sup(&nalgebra::Vector3::zeros());
                if gap.norm() > r {
                    continue;
                }
                if touches(shapes, &poses[l], w) {
                    return Some(format!("{} touches {}", model.links[l].name, w.name));
                }
            }
        }
        let pairs = if self.self_check {
            &self.pairs[..]
        } else {
            &[]
        };
        for &(a, b) in pairs {
            if (centres[a] - centres[b]).norm() > self.bounds[a].1 + self.bounds[b].1 {
                continue;
            }
            if links_collide(&self.shapes[a], &poses[a], &self.shapes[b], &poses[b]) {
                return Some(format!(
                    "{} touches {}",
                    model.links[a].name, model.links[b].name
                ));
            }
        }
        if let Some((link, offset, held)) = &self.held {
            let pose = poses[*link] * offset;
            let placed = (pose.cast::<f32>(), held.shape.clone());
            for w in &self.world {
                let at = placed.0 * held.shape_pose;
                if placed.1.compute_aabb(&at).intersects(&w.aabb)
                    && shapes_touch(&at, &*placed.1, &w.shape_pose, &*w.shape)
                {
                    return Some(format!("the held {} touches {}", held.name, w.name));
                }
            }
        }
        None
    }
}

/// How deep two placed shapes overlap (m; 0 when apart or touching). One wholly inside a
/// triangle mesh counts as deep as the smaller's bounding radius; a pair parry cannot
/// measure counts as deep when its intersection test says they meet; where a triangle
/// mesh's surface crosses the other, as deep as a point of either's surface lies inside the other.
pub(crate) fn depth(
    pa: &parry3d::math::Isometry<f32>,
    a: &dyn parry3d::shape::Shape,
    pb: &parry3d::math::Isometry<f32>,
    b: &dyn parry3d::shape::Shape,
) -> f64 {
    let swallowed = || {
        migu_robots::solid::inside_either(pa, a, pb, b).then(|| {
            f64::from(
                a.compute_local_bounding_sphere()
                    .radius()
                    .min(b.compute_local_bounding_sphere().radius()),
            )
        })
    };
    let surface = match parry3d::query::contact(pa, a, pb, b, 0.0) {
        Ok(Some(c)) if c.dist < 0.0 => f64::from(-c.dist),
        Ok(_) => swallowed().unwrap_or(0.0),
        Err(_) => match parry3d::query::intersection_test(pa, a, pb, b) {
            Ok(false) => 0.0,
            _ => swallowed().unwrap_or(1.0),
        },
    };
    if surface <= 0.0 {
        return 0.0;
    }
    surface.max(migu_robots::solid::surface_depth(pa, a, pb, b))
}

fn touches(shapes: &LinkShapes, pose: &Isometry3<f64>, w: &WorldShape) -> bool {
    let p = pose.cast::<f32>();
    shapes.iter().any(|(o, s)| {
        let q = p * o;
        s.compute_aabb(&q).intersects(&w.aabb) && shapes_touch(&q, &**s, &w.shape_pose, &*w.shape)
    })
}
