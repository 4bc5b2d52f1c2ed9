//! Reading URDF (urdf-rs) into a [`RobotModel`], with `package://` paths resolved against a
//! directory the caller gives, meshes read from STL or OBJ, and the tree checked.

use crate::errors::{Result, RobotError};
use crate::model::{Collision, Joint, JointKind, Limits, Link, Mimic, RobotModel, Shape};
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};

/// What to do with a mesh file that cannot be found or read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissingMesh {
    /// Refuse the URDF.
    Error,
    /// Drop that geometry and record a warning; kinematics still load.
    Warn,
}

/// Where a URDF's files are looked up.
#[derive(Debug, Clone)]
pub struct UrdfOptions {
    /// Directory that `package://NAME/...` paths resolve against (`DIR/NAME/...`, then `DIR/...`).
    pub package_dir: Option<PathBuf>,
    /// Directory relative mesh paths resolve against (the URDF's own folder).
    pub base_dir: Option<PathBuf>,
    /// Policy for meshes that cannot be loaded.
    pub missing_mesh: MissingMesh,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions {
            package_dir: None,
            base_dir: None,
            missing_mesh: MissingMesh::Error,
        }
    }
}

/// Reads a URDF file.
pub fn load_urdf(path: &Path, options: &UrdfOptions) -> Result<RobotModel> {
    let text = std::fs::read_to_string(path).map_err(|e| RobotError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let mut opts = options.clone();
    if opts.base_dir.is_none() {
        opts.base_dir = path.parent().map(Path::to_path_buf);
    }
    parse_urdf(&path.display().to_string(), &text, &opts)
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

/// Reads URDF text; `file` names it in messages.
pub fn parse_urdf(file: &str, text: &str, options: &UrdfOptions) -> Result<RobotModel> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::Urdf {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    let tree_err = |message: String| RobotError::Tree {
        file: file.to_string(),
        message,
    };
    check_numbers(&robot).map_err(tree_err)?;
    let mut link_ids: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_ids.insert(l.name.as_str(), i).is_some() {
            return Err(tree_err(format!("link `{}` is defined twice", l.name)));
        }
    }
    let mut warnings = Vec::new();
    let mut links = Vec::with_capacity(robot.links.len());
    for l in &robot.links {
        let mut collisions = Vec::new();
        for c in &l.collision {
            match shape(file, &l.name, &c.geometry, options) {
                Ok(shape) => collisions.push(Collision {
                    origin: pose(&c.origin),
                    shape,
                }),
                Err(e)
                    if options.missing_mesh == MissingMesh::Warn
                        && matches!(e, RobotError::Mesh { .. }) =>
                {
                    warnings.push(e.to_string())
                }
                Err(e) => return Err(e),
            }
        }
        links.push(Link {
            name: l.name.clone(),
            collisions,
            parent_joint: None,
        });
    }

    // Joints in urdf-rs order first; reordered topologically below.
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut joint_names: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), i).is_some() {
            return Err(tree_err(format!("joint `{}` is defined twice", j.name)));
        }
        let find = |name: &str, role: &str| {
            link_ids.get(name).copied().ok_or_else(|| {
                tree_err(format!(
                    "joint `{}`: {role} link `{name}` is not defined",
                    j.name
                ))
            })
        };
        let parent = find(&j.parent.link, "parent")?;
        let child = find(&j.child.link, "child")?;
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(tree_err(format!(
                    "joint `{}`: joint type `{other:?}` is not supported (expected revolute, continuous, prismatic or fixed)",
                    j.name
                )));
            }
        };
        let axis_v = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        let axis = match Unit::try_new(axis_v, 1e-12) {
            Some(a) => a,
            None if kind == JointKind::Fixed => Vector3::x_axis(),
            None => return Err(tree_err(format!("joint `{}`: the axis is zero", j.name))),
        };
        let limits = match kind {
            JointKind::Continuous => Limits {
                lower: -std::f64::consts::PI,
                upper: std::f64::consts::PI,
                velocity: j.limit.velocity,
                effort: j.limit.effort,
            },
            JointKind::Fixed => Limits {
                lower: 0.0,
                upper: 0.0,
                velocity: 0.0,
                effort: 0.0,
            },
            _ => {
                if j.limit.lower > j.limit.upper {
                    return Err(tree_err(format!(
                        "joint `{}`: lower limit {} is above upper limit {}",
                        j.name, j.limit.lower, j.limit.upper
                    )));
                }
                Limits {
                    lower: j.limit.lower,
                    upper: j.limit.upper,
                    velocity: j.limit.velocity,
                    effort: j.limit.effort,
                }
            }
        };
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin: pose(&j.origin),
            axis,
            limits,
            mimic: None,
        });
    }
    for (i, j) in robot.joints.iter().enumerate() {
        if let Some(m) = &j.mimic {
            let src = *joint_names.get(m.joint.as_str()).ok_or_else(|| {
                tree_err(format!(
                    "joint `{}` mimics `{}`, which is not defined",
                    j.name, m.joint
                ))
            })?;
            joints[i].mimic = Some(Mimic {
                joint: src,
                multiplier: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            });
        }
    }

    // The tree: every link has at most one parent joint, exactly one root, no cycle.
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    for (i, j) in joints.iter().enumerate() {
        if let Some(other) = parent_of[j.child] {
            return Err(tree_err(format!(
                "link `{}` is the child of two joints, `{}` and `{}`",
                links[j.child].name, joints[other].name, j.name
            )));
        }
        parent_of[j.child] = Some(i);
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| parent_of[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(tree_err(
                "the joints form a cycle: no link is without a parent".into(),
            ));
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&l| links[l].name.as_str()).collect();
            return Err(tree_err(format!(
                "the tree has {} roots ({}); a URDF has exactly one",
                many.len(),
                names.join(", ")
            )));
        }
    };
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (i, j) in joints.iter().enumerate() {
        children[j.parent].push(i);
    }
    let mut order = Vec::with_capacity(joints.len());
    let mut queue = VecDeque::from([root]);
    while let Some(l) = queue.pop_front() {
        for &j in &children[l] {
            order.push(j);
            queue.push_back(joints[j].child);
        }
    }
    if order.len() != joints.len() {
        let stuck = (0..joints.len()).find(|j| !order.contains(j)).unwrap_or(0);
        return Err(tree_err(format!(
            "the joints form a cycle through joint `{}`",
            joints[stuck].name
        )));
    }
    let mut new_index = vec![0; joints.len()];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    let mut sorted: Vec<Joint> = order.iter().map(|&o| joints[o].clone()).collect();
    for j in &mut sorted {
        if let Some(m) = &mut j.mimic {
            m.joint = new_index[m.joint];
        }
    }
    for (i, j) in sorted.iter().enumerate() {
        links[j.child].parent_joint = Some(i);
    }
    Ok(RobotModel::new(
        robot.name.clone(),
        links,
        sorted,
        root,
        warnings,
    ))
}

/// The largest coordinate or size a robot description may hold (m).
const MAX_MAGNITUDE: f64 = 1.0e4;

/// Refuses numbers that are NaN, infinite or absurd where the model uses them (origins,
/// axes, limits, mimics, collision geometry), naming the element.
fn check_numbers(robot: &urdf_rs::Robot) -> std::result::Result<(), String> {
    let finite = |v: &[f64], what: &dyn Fn() -> String| match v
        .iter()
        .find(|x| !(x.is_finite() && x.abs() <= MAX_MAGNITUDE))
    {
        Some(x) => Err(format!(
            "{}: expected finite numbers within ±{MAX_MAGNITUDE}, found {x}",
            what()
        )),
        None => Ok(()),
    };
    let origin = |o: &urdf_rs::Pose, what: &dyn Fn() -> String| {
        finite(&o.xyz.0, &|| format!("{}: origin xyz", what()))?;
        finite(&o.rpy.0, &|| format!("{}: origin rpy", what()))
    };
    for j in &robot.joints {
        let what = || format!("joint `{}`", j.name);
        origin(&j.origin, &what)?;
        finite(&j.axis.xyz.0, &|| format!("{}: axis", what()))?;
        let l = &j.limit;
        finite(&[l.lower, l.upper, l.velocity, l.effort], &|| {
            format!("{}: limit", what())
        })?;
        if let Some(m) = &j.mimic {
            finite(
                &[m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0)],
                &|| format!("{}: mimic", what()),
            )?;
        }
    }
    for l in &robot.links {
        for (k, c) in l.collision.iter().enumerate() {
            let what = || format!("link `{}`: collision {k}", l.name);
            origin(&c.origin, &what)?;
            let sizes: Vec<f64> = match &c.geometry {
                urdf_rs::Geometry::Box { size } => size.0.to_vec(),
                urdf_rs::Geometry::Cylinder { radius, length }
                | urdf_rs::Geometry::Capsule { radius, length } => vec![*radius, *length],
                urdf_rs::Geometry::Sphere { radius } => vec![*radius],
                urdf_rs::Geometry::Mesh { scale, .. } => {
                    scale.as_ref().map_or(Vec::new(), |s| s.0.to_vec())
                }
            };
            finite(&sizes, &|| format!("{}: geometry", what()))?;
            if let Some(x) = sizes.iter().find(|&&x| x < 0.0) {
                return Err(format!("{}: geometry: a negative size {x}", what()));
            }
        }
    }
    Ok(())
}

fn shape(file: &str, link: &str, g: &urdf_rs::Geometry, options: &UrdfOptions) -> Result<Shape> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Shape::Box {
            half_extents: Vector3::new(size[0], size[1], size[2]) / 2.0,
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or(Vector3::new(1.0, 1.0, 1.0), |s| {
                Vector3::new(s[0], s[1], s[2])
            });
            let err = |message: String| RobotError::Mesh {
                file: file.to_string(),
                link: link.to_string(),
                mesh: filename.clone(),
                message,
            };
            let path =
                resolve(filename, options).ok_or_else(|| err("the file is not there".into()))?;
            let (vertices, triangles) =
                read_mesh(&path).map_err(|m| err(format!("{}: {m}", path.display())))?;
            Shape::Mesh {
                path: path.display().to_string(),
                vertices: vertices
                    .into_iter()
                    .map(|v| Point3::from(v.coords.component_mul(&scale)))
                    .collect(),
                triangles,
            }
        }
    })
}

/// Where a mesh path points, if the file exists.
fn resolve(filename: &str, options: &UrdfOptions) -> Option<PathBuf> {
    let candidates: Vec<PathBuf> = if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let dir = options.package_dir.as_ref()?;
        vec![dir.join(package).join(inner), dir.join(inner)]
    } else if let Some(abs) = filename.strip_prefix("file://") {
        vec![PathBuf::from(abs)]
    } else {
        let p = PathBuf::from(filename);
        match (&options.base_dir, p.is_relative()) {
            (Some(b), true) => vec![b.join(p)],
            _ => vec![p],
        }
    };
    candidates.into_iter().find(|p| p.is_file())
}

type MeshData = (Vec<Point3<f64>>, Vec<[u32; 3]>);

fn read_mesh(path: &Path) -> std::result::Result<MeshData, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "stl" => {
            let mut f = std::fs::File::open(path).map_err(|e| e.to_string())?;
            let mesh =
                stl_io::read_stl(&mut f).map_err(|e| format!("not a readable STL file: {e}"))?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
                .collect();
            let triangles = mesh
                .faces
                .iter()
                .map(|f| f.vertices.map(|i| i as u32))
                .collect();
            Ok((vertices, triangles))
        }
        "obj" => {
            let (models, _) = tobj::load_obj(
                path,
                &tobj::LoadOptions {
                    triangulate: true,
                    single_index: true,
                    ..Default::default()
                },
            )
            .map_err(|e| format!("not a readable OBJ file: {e}"))?;
            let mut vertices = Vec::new();
            let mut triangles = Vec::new();
            for m in models {
                let base = vertices.len() as u32;
                vertices.extend(
                    m.mesh
                        .positions
                        .chunks_exact(3)
                        .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))),
                );
                triangles.extend(
                    m.mesh
                        .indices
                        .chunks_exact(3)
                        .map(|t| [base + t[0], base + t[1], base + t[2]]),
                );
            }
            Ok((vertices, triangles))
        }
        other => Err(format!(
            "unsupported mesh format `{other}` (expected .stl or .obj)"
        )),
    }
}
