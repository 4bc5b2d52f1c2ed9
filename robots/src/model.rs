//! The kinematic tree: links with collision geometry, joints with origins, axes, limits.

use crate::errors::{Result, RobotError};
use crate::names::NameIndex;
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about the axis within limits.
    Revolute,
    /// Unlimited rotation about the axis (bounded to ±π for planning).
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion.
    Fixed,
}

/// Position, velocity and effort limits of a joint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Limits {
    /// Lowest position (rad or m).
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest speed.
    pub velocity: f64,
    /// Largest effort.
    pub effort: f64,
}

/// A joint that copies another: `q = multiplier * q_source + offset`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Mimic {
    /// Index of the joint copied.
    pub joint: usize,
    /// Gain.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
}

/// A joint of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Motion axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (continuous joints: ±π).
    pub limits: Limits,
    /// Mimic relation, if any.
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// The transform from the parent link frame to the child link frame at position `q`.
    #[inline]
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Fixed => self.origin,
            JointKind::Revolute | JointKind::Continuous => {
                self.origin * UnitQuaternion::from_axis_angle(&self.axis, q)
            }
            JointKind::Prismatic => self.origin * Translation3::from(self.axis.into_inner() * q),
        }
    }

    /// Whether the joint has a position of its own (moves and is not a mimic).
    pub fn is_variable(&self) -> bool {
        self.kind != JointKind::Fixed && self.mimic.is_none()
    }
}

/// A collision primitive or mesh: the one shape type of migu (robot links, scene obstacles,
/// movable objects). In JSON: `{"type": "box", "half_extents": [x, y, z]}`, `{"type":
/// "cylinder", "radius": r, "length": l}`, ... Cylinders and capsules are along local z.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    /// A box with these half extents.
    Box {
        /// Half extents along x, y, z.
        #[serde(deserialize_with = "vector3")]
        half_extents: Vector3<f64>,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full length.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along local z: a cylinder of `length` with hemispherical caps.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part.
        length: f64,
    },
    /// A triangle mesh (scaled vertices in the geometry frame).
    Mesh {
        /// The file it was read from (empty for meshes given inline).
        #[serde(default, skip_serializing_if = "String::is_empty")]
        path: String,
        /// Vertices.
        vertices: Vec<Point3<f64>>,
        /// Triangles as vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// Reads `[x, y, z]` (serde's message for a wrong length names the expected length).
fn vector3<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vector3<f64>, D::Error> {
    let a: [f64; 3] = serde::Deserialize::deserialize(d)?;
    Ok(Vector3::from(a))
}

/// A shape placed in its link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// A link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// Its collision geometry.
    pub collisions: Vec<Collision>,
    /// The joint whose child it is (`None` for the root).
    pub parent_joint: Option<usize>,
}

/// A robot's kinematic tree, joints in topological order (parents before children).
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// The robot's name.
    pub name: String,
    /// Links; index 0 is not necessarily the root.
    pub links: Vec<Link>,
    /// Joints, ordered so that a joint's parent link is placed before it.
    pub joints: Vec<Joint>,
    /// The root link.
    pub root: usize,
    /// Geometry that could not be loaded (missing meshes), as messages.
    pub warnings: Vec<String>,
    link_index: NameIndex,
    joint_index: NameIndex,
}

impl RobotModel {
    /// Assembles a model; `joints` must already be in topological order.
    pub fn new(
        name: String,
        links: Vec<Link>,
        joints: Vec<Joint>,
        root: usize,
        warnings: Vec<String>,
    ) -> Self {
        let link_index = NameIndex::new(links.iter().map(|l| l.name.as_str()));
        let joint_index = NameIndex::new(joints.iter().map(|j| j.name.as_str()));
        RobotModel {
            name,
            links,
            joints,
            root,
            warnings,
            link_index,
            joint_index,
        }
    }

    /// Index of a link by name.
    pub fn link(&self, name: &str) -> Result<usize> {
        self.link_index.get(name).ok_or_else(|| {
            RobotError::unknown("link", name, self.links.iter().map(|l| l.name.as_str()))
        })
    }

    /// Index of a joint by name.
    pub fn joint(&self, name: &str) -> Result<usize> {
        self.joint_index.get(name).ok_or_else(|| {
            RobotError::unknown("joint", name, self.joints.iter().map(|j| j.name.as_str()))
        })
    }

    /// Joint positions with every joint at zero (clamped into its limits).
    pub fn zero_configuration(&self) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| 0.0f64.clamp(j.limits.lower, j.limits.upper))
            .collect()
    }

    /// Fills in mimic joints from the joints they copy.
    pub fn apply_mimics(&self, q: &mut [f64]) {
        for (i, j) in self.joints.iter().enumerate() {
            if let Some(m) = j.mimic {
                q[i] = m.multiplier * q[m.joint] + m.offset;
            }
        }
    }

    /// Poses of every link in the root frame, for joint positions `q` (one per joint).
    pub fn forward_kinematics(&self, q: &[f64], out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        out.resize(self.links.len(), Isometry3::identity());
        for (i, j) in self.joints.iter().enumerate() {
            out[j.child] = out[j.parent] * j.transform(q[i]);
        }
    }

    /// The chain of joints from the root down to `link`, root first.
    pub fn path_to(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = link;
        while let Some(j) = self.links[l].parent_joint {
            path.push(j);
            l = self.joints[j].parent;
        }
        path.reverse();
        path
    }
}
