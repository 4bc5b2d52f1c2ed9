//! A robot's configuration beside its URDF: planning groups, tool frame, gripper, virtual
//! base joints, joints held fixed, and the allowed-collision pairs.

use crate::errors::{Result, RobotError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// An ordered set of joints moved together, and the link whose pose they control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupConfig {
    /// Joint names in order; virtual base joints are allowed.
    pub joints: Vec<String>,
    /// The tip link.
    pub tip: String,
}

/// A frame fixed to a link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameConfig {
    /// The link it is fixed to.
    pub link: String,
    /// Offset in the link frame.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Rotation (roll, pitch, yaw) in the link frame.
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// The gripper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperConfig {
    /// Finger joints.
    pub joints: Vec<String>,
    /// Finger joint position when open.
    pub open: f64,
    /// Finger joint position when closed.
    pub closed: f64,
    /// The link whose frame grasps are expressed in.
    pub grasp_frame: String,
}

/// Planar base joints that do not exist in the URDF: x, y and yaw of the root in the world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VirtualBaseConfig {
    /// Name of the x joint.
    pub x: String,
    /// Name of the y joint.
    pub y: String,
    /// Name of the yaw joint.
    pub yaw: String,
    /// Limits of x (m).
    pub x_limits: [f64; 2],
    /// Limits of y (m).
    pub y_limits: [f64; 2],
    /// Velocity limits of x, y, yaw.
    pub velocity: [f64; 3],
}

/// Everything beside the URDF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// The URDF file, relative to the configuration.
    pub urdf: String,
    /// Planning groups by name.
    pub groups: BTreeMap<String, GroupConfig>,
    /// The tool frame.
    pub tool_frame: FrameConfig,
    /// The gripper, if the robot has one.
    #[serde(default)]
    pub gripper: Option<GripperConfig>,
    /// Virtual planar base joints, for whole-body groups.
    #[serde(default)]
    pub virtual_base: Option<VirtualBaseConfig>,
    /// Joints held at a position unless a group moves them (e.g. the head).
    #[serde(default)]
    pub fixed_joints: BTreeMap<String, f64>,
    /// The allowed-collision file, relative to the configuration.
    #[serde(default)]
    pub allowed_collisions: Option<String>,
}

impl RobotConfig {
    /// Reads a configuration from JSON text.
    pub fn from_json(file: &str, text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| RobotError::Config {
            file: file.to_string(),
            message: format!("line {} column {}: {e}", e.line(), e.column()),
        })
    }
}

/// Why a pair of links may touch without it counting as a collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AllowedReason {
    /// The links are joined by a joint.
    Adjacent,
    /// They collide in every sampled configuration.
    Always,
    /// They collide in no sampled configuration.
    Never,
}

/// One allowed pair.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedPair {
    /// First link (the smaller name).
    pub a: String,
    /// Second link.
    pub b: String,
    /// Why.
    pub reason: AllowedReason,
}

/// The allowed-collision file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllowedCollisions {
    /// Configurations sampled to make it.
    pub samples: usize,
    /// The sampler's seed.
    pub seed: u64,
    /// The pairs.
    pub pairs: Vec<AllowedPair>,
}
