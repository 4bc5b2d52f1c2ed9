//! Collision checking of a robot group in a scene: robot against obstacles and movable
//! objects, against itself (allowed pairs skipped), and a held object moving with the
//! gripper. Static bodies made of primitives join the world as shapes that only the moving
//! bodies paired with them are tested against. One configuration goes through the scalar
//! pass (`scalar`): bounding sphere, sphere model, inscribed spheres, and an exact parry
//! query only where those cannot tell.
//! A segment's configurations (`segment`) go eight at a time through the lane pass
//! (`batch`, on the lane kinematics of `kinematics` and `lanes`), which proves lanes free or
//! in contact and leaves the rest to the scalar pass.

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
mod segment;
use kinematics::GroupKinematics;
pub use segment::GridPoints;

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
    /// The scene's shapes, then those of the static bodies placed in the world.
    world: Vec<WorldShape>,
    /// How many of `world` are the scene's.
    scene_shapes: usize,
    /// Per world shape, the static body it belongs to (`None`: the scene's).
    world_owner: Vec<Option<usize>>,
    self_pairs: Vec<(usize, usize)>,
    static_contact: Option<Contact>,
    body_poses: Vec<Isometry<Real>>,
    /// World centres of each body's bounding sphere, for the current configuration.
    bound_centres: Vec<Point3<f32>>,
    /// Per body, the `stamp` its pose and bound centre are from (`u64::MAX`: a static
    /// body, placed once).
    body_stamp: Vec<u64>,
    /// World sphere centres per body, filled on first use for the current configuration.
    world_spheres: Vec<Vec<Point3<f32>>>,
    sphere_stamp: Vec<u64>,
    stamp: u64,
    /// Work counters.
    pub stats: CheckStats,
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
        // Per body, its shapes as specified (in its link's frame), for placing a static
        // body in the world.
        let mut specs: Vec<Vec<(Shape, Isometry3<f64>)>> = Vec::new();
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
            specs.push(
                link.collisions
                    .iter()
                    .map(|c| (c.shape.clone(), c.origin))
                    .collect(),
            );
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
            specs.push(vec![(o.shape.clone(), offset)]);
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
        let scene_shapes = world.len();
        // A static body of primitives joins the world, as one shape per primitive: the
        // moving bodies then meet it through the world's cull (eight shapes per test) and
        // the inscribed spheres, not as a pair tested in every batch. Meshes stay bodies,
        // so their exact query is the one the pairs use.
        let mut relative = Vec::new();
        model.forward_kinematics(&template, &mut relative);
        let mut world_owner = vec![None; scene_shapes];
        let in_world: Vec<bool> = bodies
            .iter()
            .zip(&specs)
            .map(|(b, spec)| {
                !b.moving
                    && !spec.is_empty()
                    && spec.iter().all(|(s, _)| !matches!(s, Shape::Mesh { .. }))
            })
            .collect();
        for (k, b) in bodies.iter().enumerate() {
            if in_world[k] {
                let pose = root_pose * relative[b.link];
                for (shape, origin) in &specs[k] {
                    world.push(WorldShape::new(&b.name, shape, &(pose * origin)));
                    world_owner.push(Some(k));
                }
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
            .filter(|&(a, b)| {
                (bodies[a].moving || bodies[b].moving) && !in_world[a] && !in_world[b]
            })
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
            scene_shapes,
            world_owner,
            self_pairs,
            static_contact: None,
            body_poses: vec![Isometry::identity(); n],
            bound_centres: vec![Point3::origin(); n],
            body_stamp: vec![0; n],
            world_spheres: vec![Vec::new(); n],
            sphere_stamp: vec![0; n],
            stamp: 1,
            stats: CheckStats::default(),
        };
        // The lane state first: the scalar pass culls the world with its packed boxes.
        c.init_lanes();
        // Static bodies cannot change: check them once.
        let q0 = c.group_positions(&c.template.clone());
        c.place(&q0);
        c.static_contact = c.find_contact(true);
        Ok(c)
    }

    /// The group this checker moves.
    pub fn group(&self) -> &Group {
        &self.group
    }

    /// The scene's shapes (obstacles and objects not held).
    pub fn world(&self) -> &[WorldShape] {
        &self.world[..self.scene_shapes]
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

    /// Computes the links' world poses for group positions `q`; a body's own pose and
    /// bound follow on first use ([`Checker::place_body`]): a check against a lane's
    /// suspects needs only a few bodies.
    fn place(&mut self, q: &[f64]) {
        self.kinematics.place(q);
        self.stamp += 1;
        // Static bodies cannot move: they are placed once, with the first configuration
        // (the stamp starts at 1).
        if self.stamp == 2 {
            for k in 0..self.bodies.len() {
                self.place_body(k);
                if !self.bodies[k].moving {
                    self.body_stamp[k] = u64::MAX;
                }
            }
        }
    }

    /// Body `k`'s world pose and bound centre at the configuration placed last.
    #[inline]
    fn place_body(&mut self, k: usize) {
        if self.body_stamp[k] == self.stamp || self.body_stamp[k] == u64::MAX {
            return;
        }
        self.body_stamp[k] = self.stamp;
        let (b, poses) = (&self.bodies[k], &self.kinematics.poses);
        let link = &poses[b.link];
        self.body_poses[k] = if b.at_link { *link } else { link * b.offset };
        self.bound_centres[k] = poses[b.sphere_link] * b.bound.0;
    }

    /// Every body placed at the configuration placed last.
    fn place_bodies(&mut self) {
        for k in 0..self.bodies.len() {
            self.place_body(k);
        }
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
        self.static_contact.is_none() && self.within_limits(q) && !self.moving_collide(q, None)
    }

    /// Whether a moving body touches something at `q` (no description is built): any of
    /// lane `lane`'s `suspects`, when a batch that ran to the end recorded them (it proved
    /// the rest free), else anything.
    fn moving_collide(&mut self, q: &[f64], suspects: Option<(&[(u32, Hit)], usize)>) -> bool {
        self.stats.configurations += 1;
        self.place(q);
        match suspects {
            Some((suspects, lane)) => self.suspects_hit(suspects, lane),
            None => self.moving_hit().is_some(),
        }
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

    /// The smallest distance from the robot (and the held object) to the world (exact).
    pub fn min_distance(&mut self, q: &[f64]) -> f64 {
        self.place(q);
        self.place_bodies();
        let mut d = f32::INFINITY;
        for (b, pose) in self.bodies.iter().zip(&self.body_poses) {
            for w in &self.world[..self.scene_shapes] {
                d = d.min(link_distance(&b.shapes, pose, w));
            }
        }
        f64::from(d)
    }

    /// World poses of every body at `q` (for replays and output).
    pub fn body_poses(&mut self, q: &[f64]) -> Vec<(String, Isometry3<f64>)> {
        self.place(q);
        self.place_bodies();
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
