//! MotionBenchMaker problems for Fetch: obstacles as boxes, cylinders and spheres in the
//! robot's base frame, a start and goal configurations over named joints.

use crate::errors::{Result, TampError};
use crate::scene::{Obstacle, Pose, RobotSpec, Scene, Shape};
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Debug, Deserialize)]
struct FileBox {
    name: String,
    half_extents: [f64; 3],
    position: [f64; 3],
    orientation_quat_xyzw: [f64; 4],
}

#[derive(Debug, Deserialize)]
struct FileCylinder {
    name: String,
    radius: f64,
    length: f64,
    position: [f64; 3],
    orientation_quat_xyzw: [f64; 4],
}

#[derive(Debug, Deserialize)]
struct FileSphere {
    name: String,
    radius: f64,
    position: [f64; 3],
}

#[derive(Debug, Deserialize)]
struct FileProblem {
    #[serde(default)]
    index: usize,
    #[serde(rename = "box", default)]
    boxes: Vec<FileBox>,
    #[serde(rename = "cylinder", default)]
    cylinders: Vec<FileCylinder>,
    #[serde(rename = "sphere", default)]
    spheres: Vec<FileSphere>,
    start: Vec<f64>,
    goals: Vec<Vec<f64>>,
    #[serde(default)]
    valid: bool,
}

#[derive(Debug, Deserialize)]
struct File {
    robot: String,
    joints: Vec<String>,
    problems: BTreeMap<String, Vec<FileProblem>>,
}

/// One problem: the scene (start included), the goal configurations, and the file's flag.
#[derive(Debug, Clone)]
pub struct MbmProblem {
    /// Its set.
    pub set: String,
    /// Its index in the set.
    pub index: usize,
    /// Obstacles and robot, the start as the robot's configuration.
    pub scene: Scene,
    /// Start over `joints`.
    pub start: Vec<f64>,
    /// Goals over `joints`.
    pub goals: Vec<Vec<f64>>,
    /// Whether the file marks it valid.
    pub valid: bool,
}

/// A benchmark file.
#[derive(Debug, Clone)]
pub struct MbmFile {
    /// The robot.
    pub robot: String,
    /// Joint names of start and goals.
    pub joints: Vec<String>,
    /// Problems, in set order then index order.
    pub problems: Vec<MbmProblem>,
}

/// Reads a MotionBenchMaker problem file.
pub fn load(path: &std::path::Path) -> Result<MbmFile> {
    let text = std::fs::read_to_string(path).map_err(|e| TampError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse(&path.display().to_string(), &text)
}

/// Reads a MotionBenchMaker problem file's text, named `file_name` in messages.
pub fn parse(file_name: &str, text: &str) -> Result<MbmFile> {
    let file_name = file_name.to_string();
    let de = &mut serde_json::Deserializer::from_str(text);
    let f: File = serde_path_to_error::deserialize(de).map_err(|e| TampError::Scene {
        file: file_name.clone(),
        path: e.path().to_string(),
        message: e.into_inner().to_string(),
    })?;
    let quat = |q: [f64; 4]| Some(q);
    let mut problems = Vec::new();
    for (set, list) in f.problems {
        for (i, p) in list.into_iter().enumerate() {
            let bad = |m: String| TampError::Scene {
                file: file_name.clone(),
                path: format!("problems.{set}[{i}]"),
                message: m,
            };
            if p.start.len() != f.joints.len() || p.goals.iter().any(|g| g.len() != f.joints.len())
            {
                return Err(bad(format!(
                    "start and goals must have {} values, one per joint",
                    f.joints.len()
                )));
            }
            if p.goals.is_empty() {
                return Err(bad("expected at least one goal".into()));
            }
            let mut obstacles = Vec::new();
            for b in p.boxes {
                obstacles.push(Obstacle {
                    name: b.name,
                    shape: Shape::Box {
                        half_extents: b.half_extents.into(),
                    },
                    pose: Pose {
                        xyz: b.position,
                        rpy: None,
                        quaternion: quat(b.orientation_quat_xyzw),
                    },
                });
            }
            for c in p.cylinders {
                obstacles.push(Obstacle {
                    name: c.name,
                    shape: Shape::Cylinder {
                        radius: c.radius,
                        length: c.length,
                    },
                    pose: Pose {
                        xyz: c.position,
                        rpy: None,
                        quaternion: quat(c.orientation_quat_xyzw),
                    },
                });
            }
            for s in p.spheres {
                obstacles.push(Obstacle {
                    name: s.name,
                    shape: Shape::Sphere { radius: s.radius },
                    pose: Pose {
                        xyz: s.position,
                        ..Pose::default()
                    },
                });
            }
            // Obstacle names repeat across kinds in some sets: make them unique.
            let mut seen: BTreeMap<String, usize> = BTreeMap::new();
            for o in &mut obstacles {
                let n = seen.entry(o.name.clone()).or_default();
                if *n > 0 {
                    o.name = format!("{}#{n}", o.name);
                }
                *n += 1;
            }
            let configuration = f
                .joints
                .iter()
                .cloned()
                .zip(p.start.iter().copied())
                .collect();
            let scene = Scene {
                domain: Default::default(),
                floor: None,
                robot: RobotSpec {
                    name: f.robot.clone(),
                    base: Pose::default(),
                    configuration,
                },
                obstacles,
                surfaces: Vec::new(),
                objects: Vec::new(),
                held: None,
                points: Default::default(),
                cameras: Default::default(),
                goal: Vec::new(),
                stages: Vec::new(),
                feasible: true,
            };
            scene
                .validate()
                .map_err(|(path, m)| bad(format!("{path}: {m}")))?;
            problems.push(MbmProblem {
                set: set.clone(),
                index: if p.index > 0 { p.index } else { i },
                scene,
                start: p.start,
                goals: p.goals,
                valid: p.valid,
            });
        }
    }
    Ok(MbmFile {
        robot: f.robot,
        joints: f.joints,
        problems,
    })
}
