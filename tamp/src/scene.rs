//! The scene file: the robot and its start, static obstacles, support surfaces, movable
//! objects with attributes, what is held, and the goal.

use crate::errors::{Result, TampError};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A pose: a position and either roll-pitch-yaw or a quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Position (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
    /// Quaternion `[x, y, z, w]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<[f64; 4]>,
}

impl Pose {
    /// The pose as an isometry (checked by [`Scene::validate`]).
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z] = self.xyz;
        let rot = match (self.rpy, self.quaternion) {
            (_, Some([qx, qy, qz, qw])) => {
                UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz))
            }
            (Some([r, p, yw]), None) => UnitQuaternion::from_euler_angles(r, p, yw),
            (None, None) => UnitQuaternion::identity(),
        };
        Isometry3::from_parts(Translation3::new(x, y, z), rot)
    }

    /// A pose from an isometry.
    pub fn from_isometry(p: &Isometry3<f64>) -> Self {
        let q = p.rotation.coords;
        Pose {
            xyz: p.translation.vector.into(),
            rpy: None,
            quaternion: Some([q.x, q.y, q.z, q.w]),
        }
    }

    fn check(&self, path: &str) -> std::result::Result<(), (String, String)> {
        coordinates(&self.xyz, &format!("{path}.xyz"))?;
        if self.rpy.is_some() && self.quaternion.is_some() {
            return Err((
                path.to_string(),
                "give either `rpy` or `quaternion`, not both".into(),
            ));
        }
        let finite = self
            .xyz
            .iter()
            .chain(self.rpy.iter().flatten())
            .chain(self.quaternion.iter().flatten())
            .all(|v| v.is_finite());
        if !finite {
            return Err((path.to_string(), "every number must be finite".into()));
        }
        if let Some(q) = self.quaternion {
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (n - 1.0).abs() > 1e-3 {
                return Err((
                    format!("{path}.quaternion"),
                    format!("expected a unit quaternion [x, y, z, w], its norm is {n}"),
                ));
            }
        }
        Ok(())
    }
}

/// Scene shapes are the robot model's shapes: `{"type": "box", "half_extents": [...]}` and so on.
pub use migu_robots::Shape;

/// Checks a shape's numbers: positive sizes, valid mesh indices.
/// The largest coordinate a scene may hold (m): beyond it a number is a mistake, and the
/// collision checker's single precision would lose the millimetre.
pub const MAX_COORDINATE: f64 = 1.0e4;
/// The largest size of a shape (m).
pub const MAX_LENGTH: f64 = 1.0e3;
/// The smallest size of a shape (m): a tenth of a millimetre, far below any collision
/// tolerance; a smaller number is a mistake.
pub const MIN_LENGTH: f64 = 1.0e-4;

/// Refuses coordinates that are not finite or beyond [`MAX_COORDINATE`], naming the field.
fn coordinates(v: &[f64], path: &str) -> std::result::Result<(), (String, String)> {
    match v
        .iter()
        .find(|x| !(x.is_finite() && x.abs() <= MAX_COORDINATE))
    {
        Some(x) => Err((
            path.to_string(),
            format!("expected a finite coordinate within ±{MAX_COORDINATE} m, found {x}"),
        )),
        None => Ok(()),
    }
}

fn check_shape(shape: &Shape, path: &str) -> std::result::Result<(), (String, String)> {
    let pos = |name: &str, v: f64| {
        if v.is_finite() && (MIN_LENGTH..=MAX_LENGTH).contains(&v) {
            Ok(())
        } else {
            Err((
                format!("{path}.{name}"),
                format!("expected a length from {MIN_LENGTH} to {MAX_LENGTH} m, found {v}"),
            ))
        }
    };
    match shape {
        Shape::Box { half_extents } => half_extents
            .iter()
            .try_for_each(|&h| pos("half_extents", h)),
        Shape::Cylinder { radius, length } => {
            pos("radius", *radius)?;
            pos("length", *length)
        }
        Shape::Capsule { radius, length } => {
            pos("radius", *radius)?;
            if *length == 0.0 {
                Ok(())
            } else {
                pos("length", *length)
            }
        }
        Shape::Sphere { radius } => pos("radius", *radius),
        Shape::Mesh {
            vertices,
            triangles,
            ..
        } => {
            for (k, v) in vertices.iter().enumerate() {
                coordinates(v.coords.as_slice(), &format!("{path}.vertices[{k}]"))?;
            }
            if triangles.is_empty() {
                return Err((
                    format!("{path}.triangles"),
                    "expected at least one triangle".into(),
                ));
            }
            match triangles
                .iter()
                .flatten()
                .find(|&&i| i as usize >= vertices.len())
            {
                Some(i) => Err((
                    format!("{path}.triangles"),
                    format!("vertex index {i} is past the {} vertices", vertices.len()),
                )),
                None => Ok(()),
            }
        }
    }
}

/// The robot in the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// A robot shipped with migu (`fetch`).
    pub name: String,
    /// Pose of the robot's root in the world.
    #[serde(default)]
    pub base: Pose,
    /// Start positions by joint name (joints left out keep the robot's reference).
    #[serde(default)]
    pub configuration: BTreeMap<String, f64>,
}

/// A named shape at a pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Unique name.
    pub name: String,
    /// Shape.
    pub shape: Shape,
    /// Pose in the world.
    pub pose: Pose,
}

/// A region on top of an obstacle where objects may be placed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Unique name.
    pub name: String,
    /// The obstacle it lies on.
    pub on: String,
    /// Lower corner of the region (x, y) in the obstacle's frame.
    pub min: [f64; 2],
    /// Upper corner of the region (x, y) in the obstacle's frame.
    pub max: [f64; 2],
    /// Height of the placement plane in the obstacle's frame (by default its top).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// What of a placed object must lie in the region: its whole footprint (the default),
    /// or its origin (the TAMP benchmark's stable-placement regions, which may be a point).
    #[serde(default, skip_serializing_if = "Holds::is_footprint")]
    pub holds: Holds,
}

/// What of a placed object a support region must hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Holds {
    /// The object's footprint at any yaw: the region is where the object may stand.
    #[default]
    Footprint,
    /// The object's origin: the region is where its frame may be (a point region pins it).
    Origin,
}

impl Holds {
    fn is_footprint(&self) -> bool {
        *self == Holds::Footprint
    }
}

/// A grasp as a template: the tool frame in the object's frame, and an axis (in the object's
/// frame, through its origin) about which the template may turn freely.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspTemplate {
    /// The tool frame (x the approach, y the closing direction) in the object's frame.
    pub tool: Pose,
    /// The axis of free rotation, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// A label: `top`, `side` or another word.
    #[serde(default)]
    pub kind: String,
}

/// An object the robot may move.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Movable {
    /// Unique name.
    pub name: String,
    /// Shape.
    pub shape: Shape,
    /// Pose in the world.
    pub pose: Pose,
    /// Free-form attributes (colour, category, ...) for grounding.
    #[serde(default)]
    pub attributes: BTreeMap<String, serde_json::Value>,
    /// Its grasps as templates; by default grasps come from the shape.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grasps: Vec<GraspTemplate>,
    /// Where an object stacked on this one has its origin, in this one's frame (by default
    /// centred on its top).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stack_at: Option<[f64; 3]>,
    /// The surfaces and objects it may be placed on (by default every surface, and the
    /// boxes marked `stackable`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rests_on: Option<Vec<String>>,
}

impl Movable {
    /// How far its origin stands above its lowest point as it stands (m; its pose's turn
    /// included).
    pub fn origin_height(&self) -> f64 {
        let iso = self.pose.isometry();
        let w = crate::geometry::WorldShape::new(&self.name, &self.shape, &iso);
        iso.translation.z - f64::from(w.aabb.mins.z)
    }

    /// An object with no grasp templates, stacking point or placement rule of its own.
    pub fn new(name: impl Into<String>, shape: Shape, pose: Pose) -> Movable {
        Movable {
            name: name.into(),
            shape,
            pose,
            attributes: BTreeMap::new(),
            grasps: Vec::new(),
            stack_at: None,
            rests_on: None,
        }
    }

    /// Where an object stacked on this one at `pose` has its origin, in the world.
    pub fn stack_point(&self, pose: &Isometry3<f64>) -> nalgebra::Point3<f64> {
        let local = self
            .stack_at
            .map(nalgebra::Point3::from)
            .unwrap_or_else(|| nalgebra::Point3::new(0.0, 0.0, top_of(&self.shape)));
        pose * local
    }
}

/// The object in the gripper at the start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Held {
    /// The movable object's name.
    pub object: String,
    /// Pose of the object in the tool frame.
    pub grasp: Pose,
}

/// A continuous goal point with the radius within which an object counts as near it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalPoint {
    /// World position.
    pub xyz: [f64; 3],
    /// Radius (m) of `near`, measured in the horizontal plane.
    pub radius: f64,
    /// The support surface the point lies on, when it names one: an object near the point
    /// must also rest on that surface (a region of a table, not the one beside it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub on: Option<String>,
}

/// The domain a scene is planned in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DomainName {
    /// The base fixed where the scene puts it; torso and arm planned.
    #[default]
    Tabletop,
    /// The base planned too: base poses, base motions, whole-body reach.
    Mobile,
}

/// A rectangle of the floor, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Floor {
    /// Lower corner (x, y).
    pub min: [f64; 2],
    /// Upper corner (x, y).
    pub max: [f64; 2],
}

/// A scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The domain: `tabletop` (the default) or `mobile`.
    #[serde(default)]
    pub domain: DomainName,
    /// Where the mobile base may go (by default the box around the obstacles and the robot).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<Floor>,
    /// The robot.
    pub robot: RobotSpec,
    /// Static obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Support surfaces.
    #[serde(default)]
    pub surfaces: Vec<Surface>,
    /// Movable objects.
    #[serde(default)]
    pub objects: Vec<Movable>,
    /// What is held at the start.
    #[serde(default)]
    pub held: Option<Held>,
    /// Named goal points, such as the grounded region `r_g` of `(near apple r_g)`.
    #[serde(default)]
    pub points: BTreeMap<String, GoalPoint>,
    /// Named cameras (the optical frame: z forward, x right, y down) that observations
    /// may name instead of giving their own pose.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub cameras: BTreeMap<String, Pose>,
    /// Goal literals, such as `(on apple tray)`.
    #[serde(default)]
    pub goal: Vec<String>,
    /// Subgoals to pass through on the way to `goal`, in order, each a list of literals as
    /// `goal` is: the planner solves from one to the next, each from where the last left
    /// things, and plans for `goal` directly when a stage fails. A TAMP-benchmark problem
    /// gets them from a classical plan of its own PDDL.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<Vec<String>>,
    /// Whether a plan is expected to exist (for planner suites).
    #[serde(default = "yes")]
    pub feasible: bool,
}

fn yes() -> bool {
    true
}

impl Scene {
    /// Reads and checks a scene from JSON text; errors name the field.
    pub fn from_json(file: &str, text: &str) -> Result<Scene> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            TampError::Scene {
                file: file.to_string(),
                path: if path == "." {
                    "(top level)".into()
                } else {
                    path
                },
                message: format!("{inner}"),
            }
        })?;
        scene
            .validate()
            .map_err(|(path, message)| TampError::Scene {
                file: file.to_string(),
                path,
                message,
            })?;
        Ok(scene)
    }

    /// Reads a scene file.
    pub fn load(path: &std::path::Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| TampError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Scene::from_json(&path.display().to_string(), &text)
    }

    /// Checks what serde cannot: positive sizes, unit quaternions, unique names, references.
    pub fn validate(&self) -> std::result::Result<(), (String, String)> {
        self.robot.base.check("robot.base")?;
        let mut names: BTreeMap<String, String> = BTreeMap::new();
        let mut unique = |name: &str, path: String| {
            if name.is_empty() {
                return Err((format!("{path}.name"), "expected a non-empty name".into()));
            }
            match names.insert(name.to_string(), path.clone()) {
                Some(first) => Err((
                    format!("{path}.name"),
                    format!("`{name}` is already the name of {first}"),
                )),
                None => Ok(()),
            }
        };
        for (i, o) in self.obstacles.iter().enumerate() {
            let p = format!("obstacles[{i}]");
            unique(&o.name, p.clone())?;
            check_shape(&o.shape, &format!("{p}.shape"))?;
            o.pose.check(&format!("{p}.pose"))?;
        }
        for (i, o) in self.objects.iter().enumerate() {
            let p = format!("objects[{i}]");
            unique(&o.name, p.clone())?;
            check_shape(&o.shape, &format!("{p}.shape"))?;
            o.pose.check(&format!("{p}.pose"))?;
            for (k, g) in o.grasps.iter().enumerate() {
                g.tool.check(&format!("{p}.grasps[{k}].tool"))?;
                if let Some(a) = g.axis {
                    let n = a.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !(n.is_finite() && n > 1e-9) {
                        return Err((
                            format!("{p}.grasps[{k}].axis"),
                            "expected a non-zero finite axis".into(),
                        ));
                    }
                }
            }
            if let Some(at) = o.stack_at {
                coordinates(&at, &format!("{p}.stack_at"))?;
            }
        }
        for (i, s) in self.surfaces.iter().enumerate() {
            let p = format!("surfaces[{i}]");
            unique(&s.name, p.clone())?;
            if !self.obstacles.iter().any(|o| o.name == s.on) {
                return Err((
                    format!("{p}.on"),
                    format!("no obstacle is named `{}`", s.on),
                ));
            }
            coordinates(&s.min, &format!("{p}.min"))?;
            coordinates(&s.max, &format!("{p}.max"))?;
            if let Some(z) = s.z {
                coordinates(&[z], &format!("{p}.z"))?;
            }
            let ordered = match s.holds {
                Holds::Footprint => s.min[0] < s.max[0] && s.min[1] < s.max[1],
                Holds::Origin => s.min[0] <= s.max[0] && s.min[1] <= s.max[1],
            };
            if !ordered {
                return Err((
                    format!("{p}.max"),
                    match s.holds {
                        Holds::Footprint => "expected max above min in x and y".into(),
                        Holds::Origin => "expected max at or above min in x and y".into(),
                    },
                ));
            }
        }
        for (i, o) in self.objects.iter().enumerate() {
            for (k, r) in o.rests_on.iter().flatten().enumerate() {
                let known = self.surfaces.iter().any(|s| &s.name == r)
                    || self
                        .objects
                        .iter()
                        .any(|x| &x.name == r && x.name != o.name);
                if !known {
                    return Err((
                        format!("objects[{i}].rests_on[{k}]"),
                        format!("no surface or other object is named `{r}`"),
                    ));
                }
            }
        }
        if let Some(h) = &self.held {
            if !self.objects.iter().any(|o| o.name == h.object) {
                return Err((
                    "held.object".into(),
                    format!("no movable object is named `{}`", h.object),
                ));
            }
            h.grasp.check("held.grasp")?;
        }
        if let Some(f) = &self.floor {
            coordinates(&f.min, "floor.min")?;
            coordinates(&f.max, "floor.max")?;
        }
        if let Some(f) = &self.floor
            && !(f.min[0] < f.max[0] && f.min[1] < f.max[1])
        {
            return Err((
                "floor.max".into(),
                "expected max above min in x and y".into(),
            ));
        }
        for (name, p) in &self.points {
            coordinates(&p.xyz, &format!("points.{name}.xyz"))?;
            if !(p.radius.is_finite() && p.radius > 0.0 && p.radius <= MAX_LENGTH) {
                return Err((
                    format!("points.{name}.radius"),
                    format!("expected a positive radius of at most {MAX_LENGTH} m"),
                ));
            }
            if let Some(s) = &p.on
                && !self.surfaces.iter().any(|x| x.name.eq_ignore_ascii_case(s))
            {
                return Err((
                    format!("points.{name}.on"),
                    format!("no surface is named `{s}`"),
                ));
            }
        }
        for (name, p) in &self.cameras {
            p.check(&format!("cameras.{name}"))?;
        }
        for (name, v) in &self.robot.configuration {
            if !(v.is_finite() && v.abs() <= MAX_LENGTH) {
                return Err((
                    format!("robot.configuration.{name}"),
                    format!("expected a finite joint position within ±{MAX_LENGTH}"),
                ));
            }
        }
        Ok(())
    }

    /// The floor the base may drive on: the scene's `floor`, else the box around every
    /// obstacle and the robot's start.
    pub fn floor(&self) -> ([f64; 2], [f64; 2]) {
        if let Some(f) = self.floor {
            return (f.min, f.max);
        }
        let b = self.robot.base.xyz;
        let (mut lo, mut hi) = ([b[0] - 0.5, b[1] - 0.5], [b[0] + 0.5, b[1] + 0.5]);
        for o in &self.obstacles {
            let r = bounding_radius(&o.shape);
            let [x, y, _] = o.pose.xyz;
            lo = [lo[0].min(x - r), lo[1].min(y - r)];
            hi = [hi[0].max(x + r), hi[1].max(y + r)];
        }
        (lo, hi)
    }

    /// Top of a surface's obstacle in the world: (world pose of the obstacle, height of its top).
    pub fn surface(&self, name: &str) -> Option<(&Surface, &Obstacle)> {
        let s = self.surfaces.iter().find(|s| s.name == name)?;
        Some((s, self.obstacles.iter().find(|o| o.name == s.on)?))
    }

    /// Where a point surface (a peg, a target: a region of one point) holds an object, in
    /// the world; `None` for a region or an unknown name.
    pub fn point_of(&self, name: &str) -> Option<nalgebra::Point3<f64>> {
        let s = self
            .surfaces
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(name))?;
        let (surface, obstacle) = self.surface(&s.name)?;
        let point = (0..2).all(|k| (surface.max[k] - surface.min[k]).abs() < 1e-9);
        point.then(|| {
            obstacle.pose.isometry()
                * nalgebra::Point3::new(surface.min[0], surface.min[1], surface.plane(obstacle))
        })
    }

    /// Where `object` stands on the point surface `point` (its foot on the point, turned as
    /// it stands at the start); `None` for a region or an unknown name.
    pub fn pose_on_point(&self, object: &str, point: &str) -> Option<Isometry3<f64>> {
        let p = self.point_of(point)?;
        let o = self
            .objects
            .iter()
            .find(|o| o.name.eq_ignore_ascii_case(object))?;
        Some(Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z + o.origin_height()),
            o.pose.isometry().rotation,
        ))
    }

    /// Whether `object` may be placed on `support` (a surface or another object).
    pub fn may_rest_on(&self, object: &Movable, support: &str) -> bool {
        match &object.rests_on {
            Some(list) => list.iter().any(|r| r.eq_ignore_ascii_case(support)),
            None => {
                self.surfaces
                    .iter()
                    .any(|s| s.name.eq_ignore_ascii_case(support))
                    || self.objects.iter().any(|o2| {
                        o2.name.eq_ignore_ascii_case(support)
                            && o2.name != object.name
                            && o2.attributes.get("stackable").and_then(|v| v.as_bool())
                                == Some(true)
                            && matches!(o2.shape, Shape::Box { .. })
                    })
            }
        }
    }
}

impl Surface {
    /// The height of the placement plane in the obstacle's frame.
    pub fn plane(&self, obstacle: &Obstacle) -> f64 {
        self.z.unwrap_or_else(|| top_of(&obstacle.shape))
    }

    /// The region an object's origin may take, given the radius of its footprint.
    pub fn origin_region(&self, footprint: f64) -> ([f64; 2], [f64; 2]) {
        match self.holds {
            Holds::Footprint => (
                [self.min[0] + footprint, self.min[1] + footprint],
                [self.max[0] - footprint, self.max[1] - footprint],
            ),
            Holds::Origin => (self.min, self.max),
        }
    }
}

/// The radius of a sphere around a shape's origin that holds it.
pub fn bounding_radius(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { half_extents } => half_extents.norm(),
        Shape::Cylinder { radius, length } => radius.hypot(length / 2.0),
        Shape::Capsule { radius, length } => length / 2.0 + radius,
        Shape::Sphere { radius } => *radius,
        Shape::Mesh { vertices, .. } => {
            vertices.iter().map(|v| v.coords.norm()).fold(0.0, f64::max)
        }
    }
}

/// Whether turning a shape about its vertical axis leaves it as it was: a solid of
/// revolution (a cylinder, sphere or capsule, or a mesh whose vertices, turned, stay on its
/// surface within a millimetre and 2% of their radius, as a faceted disc's do). It stands
/// stacked at any turn, and its turns and grasps that add up to one hand pose are one
/// approach.
pub fn turns_alike(shape: &Shape) -> bool {
    match shape {
        Shape::Box { .. } => false,
        Shape::Cylinder { .. } | Shape::Sphere { .. } | Shape::Capsule { .. } => true,
        Shape::Mesh {
            vertices,
            triangles,
            ..
        } => {
            use parry3d::query::PointQuery;
            let faces: Vec<parry3d::shape::Triangle> = triangles
                .iter()
                .filter_map(|t| {
                    let [a, b, c] = t.map(|i| vertices.get(i as usize).map(|v| v.cast::<f32>()));
                    Some(parry3d::shape::Triangle::new(a?, b?, c?))
                })
                .collect();
            let distance = |p: &nalgebra::Point3<f32>| {
                faces
                    .iter()
                    .map(|f| (f.project_local_point(p, false).point - p).norm())
                    .fold(f32::INFINITY, f32::min)
            };
            // Turns no faceting repeats (a box's quarter turn would).
            !faces.is_empty()
                && [0.37_f64, 1.3, 2.9].iter().all(|&angle| {
                    let turn = UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), angle);
                    vertices.iter().all(|v| {
                        let tolerance = 1e-3 + 0.02 * v.coords.xy().norm();
                        f64::from(distance(&(turn * v).cast::<f32>())) <= tolerance
                    })
                })
        }
    }
}

/// The highest point of a shape above its origin (the top of a centred primitive).
pub fn top_of(shape: &Shape) -> f64 {
    match shape {
        Shape::Mesh { vertices, .. } => vertices.iter().map(|v| v.z).fold(f64::MIN, f64::max),
        s => half_height(s),
    }
}

/// How far a shape reaches below its origin: where its origin is above the plane it stands
/// on (half the height of a centred primitive, zero for a mesh whose origin is its bottom).
pub fn base_of(shape: &Shape) -> f64 {
    match shape {
        Shape::Mesh { vertices, .. } => -vertices.iter().map(|v| v.z).fold(f64::MAX, f64::min),
        s => half_height(s),
    }
}

/// The z half-height of a shape (for placing things on top of it).
pub fn half_height(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { half_extents } => half_extents.z,
        Shape::Cylinder { length, .. } => length / 2.0,
        Shape::Sphere { radius } => *radius,
        Shape::Capsule { radius, length } => length / 2.0 + radius,
        Shape::Mesh { vertices, .. } => vertices.iter().map(|v| v.z.abs()).fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};

    /// A prism over a regular `n`-gon of radius `r`, `h` tall, closed at both ends.
    fn prism(n: usize, r: f64, h: f64) -> Shape {
        let mut vertices = Vec::new();
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push(Point3::new(r * a.cos(), r * a.sin(), 0.0));
            vertices.push(Point3::new(r * a.cos(), r * a.sin(), h));
        }
        let (bottom, top) = (2 * n as u32, 2 * n as u32 + 1);
        vertices.push(Point3::new(0.0, 0.0, 0.0));
        vertices.push(Point3::new(0.0, 0.0, h));
        let mut triangles = Vec::new();
        for k in 0..n as u32 {
            let j = (k + 1) % n as u32;
            let (a, b, c, d) = (2 * k, 2 * k + 1, 2 * j, 2 * j + 1);
            triangles.extend([[a, c, d], [a, d, b], [bottom, c, a], [top, b, d]]);
        }
        Shape::Mesh {
            path: String::new(),
            vertices,
            triangles,
        }
    }

    #[test]
    fn a_faceted_disc_turns_alike_and_a_box_or_a_square_prism_does_not() {
        assert!(turns_alike(&prism(24, 0.05, 0.065)), "a 24-gon disc");
        assert!(turns_alike(&prism(16, 0.03, 0.125)), "a 16-gon handle");
        assert!(!turns_alike(&prism(4, 0.05, 0.05)), "a square prism");
        assert!(!turns_alike(&prism(6, 0.05, 0.05)), "a hexagonal prism");
        assert!(turns_alike(&Shape::Cylinder {
            radius: 0.04,
            length: 0.1
        }));
        assert!(!turns_alike(&Shape::Box {
            half_extents: Vector3::new(0.03, 0.03, 0.03)
        }));
    }
}
