//! Collision checking of a robot group in a scene: robot against obstacles and movable
//! objects, against itself (allowed pairs skipped), and a held object moving with the
//! gripper. One configuration goes through the scalar pass (`scalar`): bounding sphere,
//! sphere model, inscribed spheres, and an exact parry query only where those cannot tell.
//! A segment's configurations go eight at a time through the lane pass (`batch`, on the
//! lane kinematics of `kinematics` and `lanes`), which proves lanes free or in contact and
//! leaves the rest to the scalar pass.

use crate::errors::{Result, TampError};
use crate::geometry::{CLEARANCE, WorldShape, link_distance};
use crate::scene::Scene;
use migu_robots::acm::{LinkShapes, link_shapes};
use migu_robots::model::{Collision, Shape};
use migu_robots::robot::{Group, Robot, Variable};
use migu_robots::spheres::{Sphere, cover, inscribed, sphere_model};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::math::{Isometry, Real};

mod batch;
mod kinematics;
pub(crate) mod lanes;
mod scalar;
use kinematics::GroupKinematics;

/// Links with more spheres than this go straight to exact tests (big static primitives).
const MAX_SPHERES: usize = 24;

/// A rigid body of the robot: a link, or the held object.
#[derive(Clone)]
pub struct Body {
    /// Name (link or object).
    pub name: String,
    /// Link index whose pose it follows.
    pub link: usize,
    /// Pose of the body in that link's frame.
    pub offset: Isometry<Real>,
    /// Whether `offset` is the identity (links), so placing it costs nothing.
    at_link: bool,
    /// The link whose frame the spheres, bound and primitives are given in: the body
    /// link's anchor (the nearest link at or above it that a group variable moves), so
    /// that links rigidly attached to a moving one need no pose of their own per batch.
    sphere_link: usize,
    spheres: Vec<(Point3<f32>, f32)>,
    /// Spheres inside the body's solid: one that touches something proves a contact.
    inner: Vec<(Point3<f32>, f32)>,
    bound: (Point3<f32>, f32),
    /// The exact shapes, in the body frame.
    shapes: LinkShapes,
    /// For bodies with many spheres: their primitives, tested analytically against
    /// another body's spheres.
    prims: Vec<WorldShape>,
    /// Whether the group moves it.
    pub moving: bool,
}

impl Body {
    /// A body at `offset` from `link`, whose link has pose `to_anchor` in the frame of
    /// its anchor `anchor`; `spheres` and `inner` are given in the body frame.
    #[allow(clippy::too_many_arguments)]
    fn new(
        name: String,
        link: usize,
        offset: Isometry3<f64>,
        (anchor, to_anchor): (usize, Isometry3<f64>),
        spheres: Vec<(Point3<f64>, f64)>,
        inner: Vec<Sphere>,
        shapes: LinkShapes,
        moving: bool,
    ) -> Body {
        let to_anchor = to_anchor * offset;
        // The spheres bound the body grown by the clearance the exact queries keep.
        let spheres: Vec<(Point3<f32>, f32)> = spheres
            .into_iter()
            .map(|(c, r)| ((to_anchor * c).cast::<f32>(), r as f32 + CLEARANCE))
            .collect();
        let inner = inner
            .into_iter()
            .map(|s| ((to_anchor * s.center).cast::<f32>(), s.radius as f32))
            .collect();
        let n = spheres.len().max(1) as f32;
        let center = Point3::from(
            spheres
                .iter()
                .fold(Vector3::zeros(), |a, (c, _)| a + c.coords)
                / n,
        );
        let radius = spheres
            .iter()
            .map(|(c, r)| (c - center).norm() + r)
            .fold(0.0f32, f32::max);
        Body {
            name,
            link,
            at_link: offset == Isometry3::identity(),
            offset: offset.cast::<Real>(),
            sphere_link: anchor,
            spheres,
            inner,
            bound: (center, radius),
            shapes,
            prims: Vec::new(),
            moving,
        }
    }
}

/// Counters of the work done, for profiling.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct CheckStats {
    /// Configurations checked.
    pub configurations: u64,
    /// Sphere-against-shape tests.
    pub sphere_tests: u64,
    /// Exact parry queries.
    pub exact_tests: u64,
    /// Contacts proved by inscribed spheres, with no exact query.
    pub inner_contacts: u64,
}

/// A contact by index: a moving body and a world shape, or a checked pair of bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Hit {
    World(usize, usize),
    Pair(usize, usize),
}

/// What a configuration collides with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Contact {
    /// The robot body.
    pub body: String,
    /// The obstacle, object or other robot body.
    pub other: String,
}

/// Collision checking of one group of a robot in a scene.
pub struct Checker {
    group: Group,
    template: Vec<f64>,
    root_pose: Isometry3<f64>,
    kinematics: GroupKinematics,
    bodies: Vec<Body>,
    /// Bodies the group moves, and the checked self pairs with at least one of them.
    moving_bodies: Vec<usize>,
    moving_pairs: Vec<(usize, usize)>,
    lanes: batch::LaneState,
    /// A configuration of the segment being checked, for the scalar pass.
    segment: Vec<f64>,
    /// The segment's configurations in lanes, one vector per variable.
    segment_lanes: Vec<wide::f32x8>,
    world: Vec<WorldShape>,
    self_pairs: Vec<(usize, usize)>,
    static_contact: Option<Contact>,
    body_poses: Vec<Isometry<Real>>,
    /// World centres of each body's bounding sphere, for the current configuration.
    bound_centres: Vec<Point3<f32>>,
    /// World sphere centres per body, filled on first use for the current configuration.
    world_spheres: Vec<Vec<Point3<f32>>>,
    sphere_stamp: Vec<u64>,
    stamp: u64,
    /// Work counters.
    pub stats: CheckStats,
}

/// Which points of a segment's grid (`i / n` for `i` in `1..=n`) a check visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GridPoints {
    /// Every point.
    All,
    /// Every `m`-th point and the end: a grid `m` times coarser, nested in the fine one.
    EveryNth(usize),
    /// The points `EveryNth(m)` leaves out.
    OthersThanEveryNth(usize),
}

impl GridPoints {
    /// How many points of a grid of `n` steps are visited.
    fn count(self, n: usize) -> usize {
        match self {
            GridPoints::All => n,
            GridPoints::EveryNth(m) => n / m.max(1) + usize::from(n % m.max(1) != 0),
            GridPoints::OthersThanEveryNth(m) => n - GridPoints::EveryNth(m).count(n),
        }
    }

    /// The grid index of the `p`-th visited point (from 0), in order along the segment.
    fn index(self, p: usize, n: usize) -> usize {
        match self {
            GridPoints::All => p + 1,
            GridPoints::EveryNth(m) => ((p + 1) * m.max(1)).min(n),
            // The points between multiples of `m`, `m - 1` of them per stretch (none is
            // left when `m` is 1).
            GridPoints::OthersThanEveryNth(m) => {
                let m = m.max(2);
                p / (m - 1) * m + p % (m - 1) + 1
            }
        }
    }
}

/// The planar pose of a robot root: (x, y, yaw) at a height.
pub fn planar(x: f64, y: f64, yaw: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

impl Checker {
    /// A checker for `group` of the scene's robot, the scene's obstacles and movable objects
    /// as the world, the held object attached to the tool frame.
    pub fn new(robot: &Robot, scene: &Scene, group: &str) -> Result<Checker> {
        let group = robot.group(group)?.clone();
        let model = robot.model.clone();
        let mut template = robot.reference.clone();
        for (name, v) in &scene.robot.configuration {
            let j = model
                .joint(name)
                .map_err(|e| TampError::Query(format!("robot.configuration: {e}")))?;
            template[j] = *v;
        }
        model.apply_mimics(&mut template);
        // Links the group moves: all with a base variable, otherwise those below a group joint.
        let mut moved = vec![group.has_base(); model.links.len()];
        for j in &model.joints {
            if moved[j.parent]
                || group.variables.iter().any(|v| {
                    v.variable == Variable::Joint(model.joint(&j.name).unwrap_or(usize::MAX))
                })
            {
                moved[j.child] = true;
            }
        }
        let held = scene.held.as_ref().and_then(|h| {
            scene
                .objects
                .iter()
                .find(|o| o.name == h.object)
                .map(|o| (h, o))
        });
        let root_pose = scene.robot.base.isometry();
        let mut wanted: Vec<bool> = model
            .links
            .iter()
            .map(|l| !l.collisions.is_empty())
            .collect();
        if held.is_some() {
            wanted[robot.tool.0] = true;
        }
        let kinematics =
            GroupKinematics::new(&model, &group, &template, root_pose, &moved, &wanted);
        let spheres = sphere_model(&model);
        let mut bodies = Vec::new();
        for (l, link) in model.links.iter().enumerate() {
            if link.collisions.is_empty() {
                continue;
            }
            let sp: Vec<_> = spheres[l].iter().map(|s| (s.center, s.radius)).collect();
            let many = sp.len() > MAX_SPHERES;
            let anchor = kinematics.anchor(l);
            let mut body = Body::new(
                link.name.clone(),
                l,
                Isometry3::identity(),
                anchor,
                sp,
                link.collisions.iter().flat_map(inscribed).collect(),
                link_shapes(&model, l),
                moved[l],
            );
            if many {
                body.prims = link
                    .collisions
                    .iter()
                    .map(|c| WorldShape::new(&link.name, &c.shape, &(anchor.1 * c.origin)))
                    .collect();
                if link
                    .collisions
                    .iter()
                    .any(|c| matches!(c.shape, Shape::Mesh { .. }))
                {
                    body.prims.clear(); // a mesh: stay with exact tests
                }
            }
            bodies.push(body);
        }
        let mut held_index = None;
        if let Some((h, o)) = held {
            let (tool_link, tool_offset) = robot.tool;
            let offset = tool_offset * h.grasp.isometry();
            let collision = Collision {
                origin: Isometry3::identity(),
                shape: o.shape.clone(),
            };
            let sp = cover(&collision)
                .into_iter()
                .map(|s| (s.center, s.radius))
                .collect();
            let shapes = held_shapes(&o.shape);
            held_index = Some(bodies.len());
            bodies.push(Body::new(
                o.name.clone(),
                tool_link,
                offset,
                kinematics.anchor(tool_link),
                sp,
                inscribed(&collision),
                shapes,
                moved[tool_link],
            ));
        }
        let mut self_pairs = Vec::new();
        for a in 0..bodies.len() {
            for b in a + 1..bodies.len() {
                let (la, lb) = (bodies[a].link, bodies[b].link);
                let allowed = if Some(b) == held_index || Some(a) == held_index {
                    // The held object may touch the gripper: the tool link, its parent and children.
                    let other = if Some(b) == held_index { la } else { lb };
                    let tool = bodies[held_index.unwrap_or(0)].link;
                    other == tool
                        || model.joints.iter().any(|j| {
                            (j.parent == tool && j.child == other)
                                || (j.child == tool && j.parent == other)
                        })
                } else {
                    robot.is_allowed(la, lb)
                };
                if !allowed {
                    self_pairs.push((a, b));
                }
            }
        }
        let mut world = Vec::new();
        for o in &scene.obstacles {
            world.push(WorldShape::new(&o.name, &o.shape, &o.pose.isometry()));
        }
        for o in &scene.objects {
            if held.is_none_or(|(h, _)| h.object != o.name) {
                world.push(WorldShape::new(&o.name, &o.shape, &o.pose.isometry()));
            }
        }
        let n = bodies.len();
        // Distal bodies first: they are the likeliest to touch something.
        let moving_bodies = (0..bodies.len())
            .rev()
            .filter(|&k| bodies[k].moving)
            .collect();
        let moving_pairs = self_pairs
            .iter()
            .copied()
            .filter(|&(a, b)| bodies[a].moving || bodies[b].moving)
            .collect();
        let mut c = Checker {
            group,
            template,
            root_pose,
            kinematics,
            moving_bodies,
            moving_pairs,
            lanes: batch::LaneState::default(),
            segment: Vec::new(),
            segment_lanes: Vec::new(),
            bodies,
            world,
            self_pairs,
            static_contact: None,
            body_poses: vec![Isometry::identity(); n],
            bound_centres: vec![Point3::origin(); n],
            world_spheres: vec![Vec::new(); n],
            sphere_stamp: vec![0; n],
            stamp: 1,
            stats: CheckStats::default(),
        };
        // Static bodies cannot change: check them once.
        let q0 = c.group_positions(&c.template.clone());
        c.place(&q0);
        c.static_contact = c.find_contact(true);
        c.init_lanes();
        Ok(c)
    }

    /// The group this checker moves.
    pub fn group(&self) -> &Group {
        &self.group
    }

    /// The world shapes.
    pub fn world(&self) -> &[WorldShape] {
        &self.world
    }

    /// The group's positions in a full joint vector (base variables from the root pose).
    pub fn group_positions(&self, full: &[f64]) -> Vec<f64> {
        self.group
            .variables
            .iter()
            .map(|v| match v.variable {
                Variable::Joint(j) => full[j],
                Variable::BaseX => self.root_pose.translation.x,
                Variable::BaseY => self.root_pose.translation.y,
                Variable::BaseYaw => self.root_pose.rotation.euler_angles().2,
            })
            .collect()
    }

    /// The start configuration of the group in the scene.
    pub fn start(&self) -> Vec<f64> {
        self.group_positions(&self.template)
    }

    /// Computes every body's world pose for group positions `q`.
    fn place(&mut self, q: &[f64]) {
        self.kinematics.place(q);
        // Static bodies cannot move: after the first placement only moving ones are updated.
        let first = self.stamp == 1;
        for (k, b) in self.bodies.iter().enumerate() {
            if b.moving || first {
                let poses = &self.kinematics.poses;
                let link = &poses[b.link];
                self.body_poses[k] = if b.at_link { *link } else { link * b.offset };
                self.bound_centres[k] = poses[b.sphere_link] * b.bound.0;
            }
        }
        self.stamp += 1;
    }

    /// What the configuration collides with, if anything (including limit violations).
    pub fn contact(&mut self, q: &[f64]) -> Option<Contact> {
        if let Some(c) = &self.static_contact {
            return Some(c.clone());
        }
        self.stats.configurations += 1;
        self.place(q);
        self.moving_hit().map(|h| self.describe(h))
    }

    /// Whether the configuration is within limits and free of collisions.
    pub fn is_valid(&mut self, q: &[f64]) -> bool {
        self.static_contact.is_none() && self.within_limits(q) && !self.moving_collide(q)
    }

    /// Whether a moving body touches something at `q` (no description is built).
    fn moving_collide(&mut self, q: &[f64]) -> bool {
        self.stats.configurations += 1;
        self.place(q);
        self.moving_hit().is_some()
    }

    /// Whether every variable is within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.group.variables.len()
            && self
                .group
                .variables
                .iter()
                .zip(q)
                .all(|(v, x)| *x >= v.limits.lower - 1e-9 && *x <= v.limits.upper + 1e-9)
    }

    /// Whether the straight segment from `a` to `b` is valid, checked at `resolution` (the
    /// largest joint step between checks), eight evenly spread points first so collisions
    /// show early. `a` is assumed valid; `b` is checked. Configurations go through the sphere pass
    /// [`LANES`](lanes::LANES) at a time; those it cannot prove free, through [`Checker::contact`].
    pub fn segment_valid(&mut self, a: &[f64], b: &[f64], resolution: f64) -> bool {
        self.segment_points_valid(a, b, resolution, GridPoints::All)
    }

    /// Whether `points` of the segment's grid at `resolution` are valid (the grid of
    /// [`Checker::segment_valid`]). Checking every `m`-th point first and the others later
    /// checks the same grid in two passes: see [`GridPoints`].
    pub fn segment_points_valid(
        &mut self,
        a: &[f64],
        b: &[f64],
        resolution: f64,
        points: GridPoints,
    ) -> bool {
        if self.static_contact.is_some() || !self.within_limits(b) {
            return false;
        }
        let span = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let n = (span / resolution).ceil().max(1.0) as usize;
        // The first batch rakes the whole segment, the end included, at eight evenly
        // spaced points: most extensions fail, and a collision anywhere along the
        // segment then costs one batch. The rest go in order, so each later batch spans a
        // short stretch and its bodies' boxes miss most obstacles.
        let k = points.count(n);
        let mut rake = [0usize; lanes::LANES];
        let mut spread = 0;
        for j in (1..=lanes::LANES).rev() {
            let at = (k * j).div_ceil(lanes::LANES);
            if at > 0 && (spread == 0 || rake[spread - 1] != at - 1) {
                rake[spread] = at - 1;
                spread += 1;
            }
        }
        let rake = &rake[..spread];
        let order = rake
            .iter()
            .copied()
            .chain((0..k).filter(|p| !rake.contains(p)))
            .map(|p| points.index(p, n));
        self.grid_valid(a, b, n, order)
    }

    /// Whether the points `i / n` of the segment, for `i` from `order`, are valid, checked
    /// a batch at a time in that order.
    fn grid_valid(
        &mut self,
        a: &[f64],
        b: &[f64],
        n: usize,
        mut order: impl Iterator<Item = usize>,
    ) -> bool {
        let mut vars = std::mem::take(&mut self.segment_lanes);
        let mut q = std::mem::take(&mut self.segment);
        let mut valid = true;
        // Points are made a batch at a time, straight into lanes: most segments fail in
        // the first batch.
        loop {
            let mut t = [0.0; lanes::LANES];
            let mut used = 0;
            for i in order.by_ref().take(lanes::LANES) {
                t[used] = i as f64 / n as f64;
                used += 1;
            }
            if used == 0 {
                break;
            }
            // Unused lanes repeat the last point.
            for l in used..lanes::LANES {
                t[l] = t[used - 1];
            }
            // Each lane value is the f64 point rounded, as the scalar pass rounds it.
            vars.clear();
            vars.extend(a.iter().zip(b).map(|(x, y)| {
                let d = y - x;
                wide::f32x8::new(t.map(|t| (x + d * t) as f32))
            }));
            let (maybe, proved) = self.lanes_to_check(&vars);
            let in_use = (1 << used) - 1;
            if proved & in_use != 0 {
                self.stats.inner_contacts += 1;
                valid = false;
                break;
            }
            let maybe = maybe & in_use;
            // Lanes proved free count here; the others count in `moving_collide`.
            self.stats.configurations += (used - maybe.count_ones() as usize) as u64;
            let mut bits = maybe;
            while bits != 0 {
                let l = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                q.clear();
                q.extend(a.iter().zip(b).map(|(x, y)| x + (y - x) * t[l]));
                if self.moving_collide(&q) {
                    valid = false;
                    break;
                }
            }
            if !valid {
                break;
            }
        }
        (self.segment, self.segment_lanes) = (q, vars);
        valid
    }

    /// The smallest distance from the robot (and the held object) to the world (exact).
    pub fn min_distance(&mut self, q: &[f64]) -> f64 {
        self.place(q);
        let mut d = f32::INFINITY;
        for (b, pose) in self.bodies.iter().zip(&self.body_poses) {
            for w in &self.world {
                d = d.min(link_distance(&b.shapes, pose, w));
            }
        }
        f64::from(d)
    }

    /// World poses of every body at `q` (for replays and output).
    pub fn body_poses(&mut self, q: &[f64]) -> Vec<(String, Isometry3<f64>)> {
        self.place(q);
        self.bodies
            .iter()
            .zip(&self.body_poses)
            .map(|(b, p)| (b.name.clone(), p.cast::<f64>()))
            .collect()
    }
}

fn held_shapes(s: &Shape) -> LinkShapes {
    let w = WorldShape::new("held", s, &Isometry3::identity());
    vec![(w.shape_pose, w.shape)]
}

#[cfg(test)]
mod tests {
    use super::GridPoints;

    /// Counted and indexed, each part of a grid is exactly the set it names, in order
    /// along the segment; a stride's two parts split the grid.
    #[test]
    fn grid_points_enumerate_the_sets_they_name() {
        for n in 1..200 {
            for m in 1..12 {
                let list = |g: GridPoints| -> Vec<usize> {
                    (0..g.count(n)).map(|p| g.index(p, n)).collect()
                };
                let on_stride = |i: &usize| i % m == 0 || *i == n;
                let every: Vec<usize> = (1..=n).filter(on_stride).collect();
                let others: Vec<usize> = (1..=n).filter(|i| !on_stride(i)).collect();
                assert_eq!(list(GridPoints::EveryNth(m)), every, "n {n}, m {m}");
                assert_eq!(
                    list(GridPoints::OthersThanEveryNth(m)),
                    others,
                    "n {n}, m {m}"
                );
                assert_eq!(list(GridPoints::All), (1..=n).collect::<Vec<_>>());
            }
        }
    }
}
