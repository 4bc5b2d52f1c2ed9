//! The continuous values of the manipulation domains, and typed reads of stream inputs.

use crate::motion::Trajectory;
use crate::scene::Pose;
use crate::stream::{Object, StreamError, read_input, read_symbol};
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

fn one_segment() -> usize {
    1
}

/// A value of the manipulation domains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Value {
    /// An object's pose in the world.
    Pose {
        /// The pose.
        pose: Pose,
    },
    /// An object's pose in the tool frame, and how it is approached.
    Grasp {
        /// Object in the tool frame.
        grasp: Pose,
        /// `top` or `side`.
        kind: String,
    },
    /// Positions of the manipulation group (torso and arm).
    Conf {
        /// Joint positions of the domain's arm group.
        q: Vec<f64>,
    },
    /// A planar base pose in the world.
    BaseConf {
        /// `[x, y, yaw]` (m, m, rad).
        xyyaw: [f64; 3],
    },
    /// A path of a group, with the object carried along it.
    Traj {
        /// The group the waypoints are positions of (the arm group or `base`).
        group: String,
        /// The base pose an arm path runs at (`None`: the scene's base, or a base path).
        #[serde(skip_serializing_if = "Option::is_none")]
        base: Option<[f64; 3]>,
        /// Waypoints.
        path: Vec<Vec<f64>>,
        /// Whether the path ends with a straight approach from the pre-grasp to the grasp.
        approach: bool,
        /// How many of the last segments the approach is (the tool on a straight line,
        /// solved a centimetre at a time; 1 in files written before it was kept).
        #[serde(default = "one_segment")]
        approach_segments: usize,
        /// The object held along the path and its grasp.
        attached: Option<(String, Pose)>,
        /// The object the path reaches for (ignored by collision tests: it is being grasped).
        target: Option<String>,
        /// The timed trajectory (motions only; approaches are executed slowly).
        #[serde(skip_serializing_if = "Option::is_none")]
        timed: Option<Trajectory>,
        /// The movables (and poses) a motion was planned and re-checked among: clear of them
        /// by construction, so their collision tests need not run again.
        #[serde(skip)]
        among: BTreeMap<String, Pose>,
    },
    /// A goal point and its radius.
    Point {
        /// Position.
        xyz: [f64; 3],
        /// Radius.
        radius: f64,
        /// The surface placements near it stay on, when the point names one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        on: Option<String>,
    },
}

impl Value {
    /// The isometry of a pose or grasp value.
    pub fn isometry(&self) -> Option<Isometry3<f64>> {
        match self {
            Value::Pose { pose } | Value::Grasp { grasp: pose, .. } => Some(pose.isometry()),
            _ => None,
        }
    }

    /// The value in a few words, for a plan printed one action a line.
    pub fn summary(&self) -> String {
        let xyz = |p: &[f64; 3]| format!("[{:.3}, {:.3}, {:.3}]", p[0], p[1], p[2]);
        match self {
            Value::Pose { pose } => format!("at {}", xyz(&pose.xyz)),
            Value::Grasp { kind, .. } => format!("{kind} grasp"),
            Value::Conf { q } => format!("{} joints", q.len()),
            Value::BaseConf { xyyaw: [x, y, yaw] } => {
                format!("base [{x:.3}, {y:.3}] yaw {yaw:.3}")
            }
            Value::Traj {
                group, path, timed, ..
            } => match timed {
                Some(t) => format!(
                    "{group} path, {} waypoints, {:.2} s",
                    path.len(),
                    t.duration()
                ),
                None => format!("{group} approach, {} waypoints", path.len()),
            },
            Value::Point { xyz: p, radius, .. } => {
                format!("point {} radius {radius:.3}", xyz(p))
            }
        }
    }
}

/// Typed reads of a stream's (or test's) inputs: a value of another kind is an error.
pub(crate) struct Inputs<'a> {
    pub stream: &'a str,
    pub inputs: &'a [Object<Value>],
}

impl<'a> Inputs<'a> {
    pub fn symbol(&self, k: usize) -> Result<String, StreamError> {
        read_symbol(self.stream, self.inputs, k).map(str::to_string)
    }

    pub fn pose(&self, k: usize) -> Result<Isometry3<f64>, StreamError> {
        read_input(self.stream, self.inputs, k, "a pose", |v| match v {
            Value::Pose { pose } => Some(pose.isometry()),
            _ => None,
        })
    }

    pub fn grasp(&self, k: usize) -> Result<Pose, StreamError> {
        read_input(self.stream, self.inputs, k, "a grasp", |v| match v {
            Value::Grasp { grasp, .. } => Some(grasp.clone()),
            _ => None,
        })
    }

    pub fn conf(&self, k: usize) -> Result<Vec<f64>, StreamError> {
        read_input(
            self.stream,
            self.inputs,
            k,
            "an arm configuration",
            |v| match v {
                Value::Conf { q } => Some(q.clone()),
                _ => None,
            },
        )
    }

    pub fn base(&self, k: usize) -> Result<[f64; 3], StreamError> {
        read_input(
            self.stream,
            self.inputs,
            k,
            "a base configuration",
            |v| match v {
                Value::BaseConf { xyyaw } => Some(*xyyaw),
                _ => None,
            },
        )
    }

    pub fn point(&self, k: usize) -> Result<([f64; 3], f64, Option<String>), StreamError> {
        read_input(self.stream, self.inputs, k, "a goal point", |v| match v {
            Value::Point { xyz, radius, on } => Some((*xyz, *radius, on.clone())),
            _ => None,
        })
    }

    pub fn traj(&self, k: usize) -> Result<&'a Value, StreamError> {
        read_input(self.stream, self.inputs, k, "a trajectory", |v| match v {
            Value::Traj { .. } => Some(()),
            _ => None,
        })?;
        Ok(self.inputs[k].value().expect("checked above"))
    }

    /// An error for an input that names nothing the world has.
    pub fn unknown(&self, message: String) -> StreamError {
        StreamError::Unknown {
            stream: self.stream.to_string(),
            message,
        }
    }
}
