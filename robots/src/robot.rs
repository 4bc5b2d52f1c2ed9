//! A robot: its kinematic model, its configuration, and the groups resolved to indices.

use crate::config::{AllowedCollisions, RobotConfig};
use crate::errors::{Result, RobotError};
use crate::model::{JointKind, Limits, RobotModel};
use crate::urdf::{UrdfOptions, load_urdf, parse_urdf};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use std::collections::{BTreeMap, HashSet};
use std::path::Path;

/// One variable of a group: a URDF joint or a virtual planar base joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variable {
    /// A joint of the URDF, by index.
    Joint(usize),
    /// The base's x position in the world.
    BaseX,
    /// The base's y position in the world.
    BaseY,
    /// The base's heading in the world.
    BaseYaw,
}

/// A group variable with its name and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupVariable {
    /// The joint name.
    pub name: String,
    /// What it moves.
    pub variable: Variable,
    /// Its limits (continuous joints ±π).
    pub limits: Limits,
    /// Whether it wraps around (continuous joints and the base heading).
    pub wraps: bool,
}

/// A planning group resolved against the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Its name.
    pub name: String,
    /// Its variables in order.
    pub variables: Vec<GroupVariable>,
    /// The tip link.
    pub tip: usize,
}

impl Group {
    /// A configuration drawn uniformly within every variable's limits, in variable order.
    pub fn sample(&self, rng: &mut impl rand::Rng) -> Vec<f64> {
        let mut q = vec![0.0; self.variables.len()];
        self.sample_into(rng, &mut q);
        q
    }

    /// As [`sample`](Self::sample), into a buffer the caller reuses (hot sampling loops).
    pub fn sample_into(&self, rng: &mut impl rand::Rng, q: &mut [f64]) {
        for (x, v) in q.iter_mut().zip(&self.variables) {
            *x = rng.random_range(v.limits.lower..=v.limits.upper);
        }
    }

    /// Whether the group moves the base in the world.
    pub fn has_base(&self) -> bool {
        self.variables
            .iter()
            .any(|v| !matches!(v.variable, Variable::Joint(_)))
    }
}

/// A robot model with its configuration.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The kinematic tree.
    pub model: RobotModel,
    /// The configuration as read.
    pub config: Option<RobotConfig>,
    /// Groups by name.
    pub groups: BTreeMap<String, Group>,
    /// The tool frame: link and offset.
    pub tool: (usize, Isometry3<f64>),
    /// Link pairs never checked against each other (smaller index first).
    pub allowed: HashSet<(usize, usize)>,
    /// Joint positions used for joints a group does not move (fixed joints applied).
    pub reference: Vec<f64>,
}

const FETCH_URDF: &str = include_str!("../fetch/fetch.urdf");
const FETCH_CONFIG: &str = include_str!("../fetch/config.json");
const FETCH_ALLOWED: &str = include_str!("../fetch/allowed_collisions.json");
const FETCH_IRM: &[u8] = include_bytes!("../fetch/irm.bin");

/// The inverse-reachability map shipped for a robot.
pub fn shipped_irm(name: &str) -> Result<crate::irm::InverseReachability> {
    match name {
        "fetch" => crate::irm::InverseReachability::from_bytes("robots/fetch/irm.bin", FETCH_IRM),
        _ => Err(RobotError::unknown("robot", name, SHIPPED.iter().copied())),
    }
}

/// Names of the robots that ship with migu.
pub const SHIPPED: &[&str] = &["fetch"];

impl Robot {
    /// A robot shipped with migu, by name.
    pub fn named(name: &str) -> Result<Robot> {
        match name {
            "fetch" => {
                let model = parse_urdf(
                    "robots/fetch/fetch.urdf",
                    FETCH_URDF,
                    &UrdfOptions::default(),
                )?;
                let config = RobotConfig::from_json("robots/fetch/config.json", FETCH_CONFIG)?;
                let allowed: AllowedCollisions =
                    serde_json::from_str(FETCH_ALLOWED).map_err(|e| RobotError::Config {
                        file: "robots/fetch/allowed_collisions.json".into(),
                        message: e.to_string(),
                    })?;
                Robot::assemble(
                    model,
                    Some(config),
                    Some(allowed),
                    "robots/fetch/config.json",
                )
            }
            _ => Err(RobotError::unknown("robot", name, SHIPPED.iter().copied())),
        }
    }

    /// The Fetch robot.
    pub fn fetch() -> Result<Robot> {
        Robot::named("fetch")
    }

    /// A robot from a URDF file, with a configuration file if given (groups need one).
    pub fn from_files(urdf: &Path, config: Option<&Path>, options: &UrdfOptions) -> Result<Robot> {
        let model = load_urdf(urdf, options)?;
        match config {
            Some(cpath) => Robot::with_config_file(model, cpath),
            None => Robot::assemble(model, None, None, ""),
        }
    }

    /// A model with the configuration file at `cpath` (and the allowed collisions it names,
    /// beside it).
    pub fn with_config_file(model: RobotModel, cpath: &Path) -> Result<Robot> {
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|e| RobotError::Io {
                path: p.display().to_string(),
                message: e.to_string(),
            })
        };
        let cfg = RobotConfig::from_json(&cpath.display().to_string(), &read(cpath)?)?;
        let allowed = match &cfg.allowed_collisions {
            Some(rel) => {
                let p = cpath.parent().unwrap_or(Path::new(".")).join(rel);
                if p.is_file() {
                    Some(
                        serde_json::from_str(&read(&p)?).map_err(|e| RobotError::Config {
                            file: p.display().to_string(),
                            message: e.to_string(),
                        })?,
                    )
                } else {
                    None
                }
            }
            None => None,
        };
        Robot::assemble(model, Some(cfg), allowed, &cpath.display().to_string())
    }

    /// Resolves a configuration against a model.
    pub fn assemble(
        model: RobotModel,
        config: Option<RobotConfig>,
        allowed: Option<AllowedCollisions>,
        file: &str,
    ) -> Result<Robot> {
        let cfg_err = |message: String| RobotError::Config {
            file: file.to_string(),
            message,
        };
        let mut reference = model.zero_configuration();
        let mut groups = BTreeMap::new();
        let mut tool = (model.root, Isometry3::identity());
        let mut allowed_pairs = HashSet::new();
        if let Some(cfg) = &config {
            for (name, value) in &cfg.fixed_joints {
                let j = model
                    .joint(name)
                    .map_err(|e| cfg_err(format!("fixed_joints: {e}")))?;
                reference[j] = *value;
            }
            for (gname, g) in &cfg.groups {
                let mut variables = Vec::new();
                for jname in &g.joints {
                    variables.push(
                        resolve_variable(&model, cfg, jname)
                            .map_err(|e| cfg_err(format!("groups.{gname}.joints: {e}")))?,
                    );
                }
                let tip = model
                    .link(&g.tip)
                    .map_err(|e| cfg_err(format!("groups.{gname}.tip: {e}")))?;
                groups.insert(
                    gname.clone(),
                    Group {
                        name: gname.clone(),
                        variables,
                        tip,
                    },
                );
            }
            let link = model
                .link(&cfg.tool_frame.link)
                .map_err(|e| cfg_err(format!("tool_frame.link: {e}")))?;
            let [x, y, z] = cfg.tool_frame.xyz;
            let [r, p, yw] = cfg.tool_frame.rpy;
            tool = (
                link,
                Isometry3::from_parts(
                    Translation3::new(x, y, z),
                    UnitQuaternion::from_euler_angles(r, p, yw),
                ),
            );
            if let Some(a) = &allowed {
                for pair in &a.pairs {
                    let ia = model
                        .link(&pair.a)
                        .map_err(|e| cfg_err(format!("allowed_collisions: {e}")))?;
                    let ib = model
                        .link(&pair.b)
                        .map_err(|e| cfg_err(format!("allowed_collisions: {e}")))?;
                    allowed_pairs.insert((ia.min(ib), ia.max(ib)));
                }
            }
        }
        model.apply_mimics(&mut reference);
        Ok(Robot {
            model,
            config,
            groups,
            tool,
            allowed: allowed_pairs,
            reference,
        })
    }

    /// A group by name.
    pub fn group(&self, name: &str) -> Result<&Group> {
        self.groups.get(name).ok_or_else(|| {
            RobotError::unknown("group", name, self.groups.keys().map(String::as_str))
        })
    }

    /// Whether links `a` and `b` may touch.
    pub fn is_allowed(&self, a: usize, b: usize) -> bool {
        self.allowed.contains(&(a.min(b), a.max(b)))
    }
}

fn resolve_variable(model: &RobotModel, cfg: &RobotConfig, name: &str) -> Result<GroupVariable> {
    if let Some(vb) = &cfg.virtual_base {
        let pi = std::f64::consts::PI;
        let lim = |lo: f64, hi: f64, v: f64| Limits {
            lower: lo,
            upper: hi,
            velocity: v,
            effort: 0.0,
        };
        let found = if name == vb.x {
            Some((
                Variable::BaseX,
                lim(vb.x_limits[0], vb.x_limits[1], vb.velocity[0]),
                false,
            ))
        } else if name == vb.y {
            Some((
                Variable::BaseY,
                lim(vb.y_limits[0], vb.y_limits[1], vb.velocity[1]),
                false,
            ))
        } else if name == vb.yaw {
            Some((Variable::BaseYaw, lim(-pi, pi, vb.velocity[2]), true))
        } else {
            None
        };
        if let Some((variable, limits, wraps)) = found {
            return Ok(GroupVariable {
                name: name.to_string(),
                variable,
                limits,
                wraps,
            });
        }
    }
    let j = model.joint(name)?;
    let joint = &model.joints[j];
    if !joint.is_variable() {
        return Err(RobotError::Config {
            file: String::new(),
            message: format!("joint `{name}` is fixed or a mimic and cannot be in a group"),
        });
    }
    Ok(GroupVariable {
        name: name.to_string(),
        variable: Variable::Joint(j),
        limits: joint.limits,
        wraps: joint.kind == JointKind::Continuous,
    })
}
