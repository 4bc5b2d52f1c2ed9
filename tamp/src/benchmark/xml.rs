//! The benchmark's scene XML: objects with a mesh, a pose as a 3×4 matrix (row-major, the
//! translation in the last column), whether they move, grasp templates (`gc`: a template
//! matrix and an axis of free rotation), stable support regions (`sssp`: a box in the
//! object's frame, flat or a point) and stable object poses (`sop`), and attachments (what
//! rests on them at the start); the robot's base pose and whether the base may move.

use super::BenchmarkError;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A grasp template: the gripper frame in the object's frame and an axis of free rotation.
#[derive(Debug, Clone)]
pub struct GraspClass {
    /// `side`, `top` or another word.
    pub kind: String,
    /// The gripper frame in the object's frame.
    pub template: Isometry3<f64>,
    /// The axis about which the template turns freely.
    pub axis: Option<Vector3<f64>>,
}

/// An axis-aligned box in an object's frame (`min == max` on an axis pins it there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Lower corner.
    pub min: [f64; 3],
    /// Upper corner.
    pub max: [f64; 3],
}

/// A stable object pose: a rotation template, the axis about which it turns freely.
#[derive(Debug, Clone)]
pub struct StablePose {
    /// The rotation of the object when it rests.
    pub rotation: Rotation3<f64>,
    /// The free axis.
    pub axis: Vector3<f64>,
    /// The offset along the axis.
    pub distance: f64,
}

/// One `<obj>`.
#[derive(Debug, Clone)]
pub struct XmlObject {
    /// Its name.
    pub name: String,
    /// The mesh file name.
    pub geom: String,
    /// Its pose in the world.
    pub pose: Isometry3<f64>,
    /// Whether the robot may move it.
    pub moveable: bool,
    /// Its grasp templates.
    pub grasps: Vec<GraspClass>,
    /// Where objects may rest on it.
    pub sssp: Option<Region>,
    /// How it may rest.
    pub sop: Vec<StablePose>,
    /// What rests on it at the start.
    pub attachments: Vec<String>,
    /// The line of its `<obj>`.
    pub line: u32,
}

/// One `<robot>`.
#[derive(Debug, Clone)]
pub struct XmlRobot {
    /// Its name.
    pub name: String,
    /// Its base pose.
    pub basepose: Isometry3<f64>,
    /// Whether the base may move.
    pub movebase: bool,
}

/// A benchmark scene file.
#[derive(Debug, Clone)]
pub struct XmlProblem {
    /// The objects.
    pub objects: Vec<XmlObject>,
    /// The robots.
    pub robots: Vec<XmlRobot>,
}

struct Reader<'a> {
    file: &'a str,
    doc: &'a roxmltree::Document<'a>,
}

impl<'a> Reader<'a> {
    fn err(&self, node: roxmltree::Node<'_, '_>, message: impl Into<String>) -> BenchmarkError {
        let pos = self.doc.text_pos_at(node.range().start);
        BenchmarkError::Xml {
            file: self.file.to_string(),
            line: pos.row,
            column: pos.col,
            message: message.into(),
        }
    }

    fn child<'n>(
        &self,
        node: roxmltree::Node<'n, 'n>,
        tag: &str,
    ) -> Option<roxmltree::Node<'n, 'n>> {
        node.children().find(|c| c.has_tag_name(tag))
    }

    fn required<'n>(
        &self,
        node: roxmltree::Node<'n, 'n>,
        tag: &str,
        of: &str,
    ) -> Result<roxmltree::Node<'n, 'n>, BenchmarkError> {
        self.child(node, tag)
            .ok_or_else(|| self.err(node, format!("expected a <{tag}> in {of}")))
    }

    fn text(&self, node: roxmltree::Node<'_, '_>) -> String {
        node.text().unwrap_or("").trim().to_string()
    }

    fn numbers(&self, node: roxmltree::Node<'_, '_>, n: usize) -> Result<Vec<f64>, BenchmarkError> {
        let text = self.text(node);
        let values: Vec<f64> = text
            .split_whitespace()
            .map(|w| {
                w.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        self.err(
                            node,
                            format!(
                                "expected a finite number in <{}>, found `{w}`",
                                node.tag_name().name()
                            ),
                        )
                    })
            })
            .collect::<Result<_, _>>()?;
        if values.len() != n {
            return Err(self.err(
                node,
                format!(
                    "expected {n} numbers in <{}>, found {}",
                    node.tag_name().name(),
                    values.len()
                ),
            ));
        }
        Ok(values)
    }

    fn number(&self, node: roxmltree::Node<'_, '_>, tag: &str) -> Result<f64, BenchmarkError> {
        let n = self.required(node, tag, &format!("<{}>", node.tag_name().name()))?;
        Ok(self.numbers(n, 1)?[0])
    }

    fn rotation(
        &self,
        node: roxmltree::Node<'_, '_>,
        m: Matrix3<f64>,
    ) -> Result<Rotation3<f64>, BenchmarkError> {
        let off = (m.transpose() * m - Matrix3::identity()).abs().max();
        if off > 1e-3 || m.determinant() < 0.0 {
            return Err(self.err(
                node,
                format!(
                    "expected a rotation in <{}> (orthonormal rows, determinant 1); the rows are off by {off:.2e}, the determinant is {:.3}",
                    node.tag_name().name(),
                    m.determinant()
                ),
            ));
        }
        // Three decimals in the files: taken to the nearest rotation.
        Ok(Rotation3::from_matrix(&m))
    }

    /// A 3×4 row-major matrix as a pose.
    fn pose(&self, node: roxmltree::Node<'_, '_>) -> Result<Isometry3<f64>, BenchmarkError> {
        let v = self.numbers(node, 12)?;
        let m = Matrix3::new(v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]);
        let r = self.rotation(node, m)?;
        Ok(Isometry3::from_parts(
            Translation3::new(v[3], v[7], v[11]),
            UnitQuaternion::from_rotation_matrix(&r),
        ))
    }

    fn axis(&self, node: roxmltree::Node<'_, '_>) -> Result<Vector3<f64>, BenchmarkError> {
        let v = self.numbers(node, 3)?;
        let a = Vector3::new(v[0], v[1], v[2]);
        if a.norm() < 1e-9 {
            return Err(self.err(node, "expected a non-zero axis"));
        }
        Ok(a.normalize())
    }

    fn boolean(&self, node: roxmltree::Node<'_, '_>) -> Result<bool, BenchmarkError> {
        match self.text(node).to_lowercase().as_str() {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            other => Err(self.err(
                node,
                format!(
                    "expected `true` or `false` in <{}>, found `{other}`",
                    node.tag_name().name()
                ),
            )),
        }
    }

    fn object(&self, node: roxmltree::Node<'_, '_>) -> Result<XmlObject, BenchmarkError> {
        let name = self.text(self.required(node, "name", "<obj>")?);
        if name.is_empty() {
            return Err(self.err(node, "expected a non-empty <name>"));
        }
        let of = format!("<obj> `{name}`");
        let geom = self.text(self.required(node, "geom", &of)?);
        let pose = self.pose(self.required(node, "pose", &of)?)?;
        let moveable = match self.child(node, "moveable") {
            Some(m) => self.boolean(m)?,
            None => false,
        };
        let mut grasps = Vec::new();
        if let Some(g) = self.child(node, "grasps") {
            for gc in g.children().filter(|c| c.has_tag_name("gc")) {
                let template = self.pose(self.required(gc, "template", "<gc>")?)?;
                let axis = self.child(gc, "axis").map(|a| self.axis(a)).transpose()?;
                grasps.push(GraspClass {
                    kind: gc.attribute("type").unwrap_or("").to_lowercase(),
                    template,
                    axis,
                });
            }
        }
        let sssp = match self.child(node, "sssp") {
            Some(s) => {
                let b = |t: &str| self.number(s, t);
                let region = Region {
                    min: [b("xmin")?, b("ymin")?, b("zmin")?],
                    max: [b("xmax")?, b("ymax")?, b("zmax")?],
                };
                if (0..3).any(|k| region.min[k] > region.max[k]) {
                    return Err(self.err(s, "expected each <..min> at most its <..max>"));
                }
                Some(region)
            }
            None => None,
        };
        let mut sop = Vec::new();
        for s in node.children().filter(|c| c.has_tag_name("sop")) {
            let t = self.required(s, "template", "<sop>")?;
            let v = self.numbers(t, 9)?;
            let rotation = self.rotation(t, Matrix3::from_row_slice(&v))?;
            let axis = self.axis(self.required(s, "axis", "<sop>")?)?;
            let distance = match self.child(s, "distance") {
                Some(d) => self.numbers(d, 1)?[0],
                None => 0.0,
            };
            sop.push(StablePose {
                rotation,
                axis,
                distance,
            });
        }
        let attachments = self
            .child(node, "attachments")
            .map(|a| {
                a.children()
                    .filter(|c| c.has_tag_name("name"))
                    .map(|c| self.text(c))
                    .collect()
            })
            .unwrap_or_default();
        Ok(XmlObject {
            name,
            geom,
            pose,
            moveable,
            grasps,
            sssp,
            sop,
            attachments,
            line: self.doc.text_pos_at(node.range().start).row,
        })
    }

    fn robot(&self, node: roxmltree::Node<'_, '_>) -> Result<XmlRobot, BenchmarkError> {
        let name = self
            .child(node, "name")
            .map(|n| self.text(n))
            .unwrap_or_default();
        let basepose = match self.child(node, "basepose") {
            Some(b) => self.pose(b)?,
            None => Isometry3::identity(),
        };
        let movebase = match self.child(node, "movebase") {
            Some(m) => self.boolean(m)?,
            None => true,
        };
        Ok(XmlRobot {
            name,
            basepose,
            movebase,
        })
    }
}

/// Reads a benchmark scene from its text; errors give the file, line and column.
pub fn parse(file: &str, text: &str) -> Result<XmlProblem, BenchmarkError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        BenchmarkError::Xml {
            file: file.to_string(),
            line: pos.row,
            column: pos.col,
            message: e.to_string(),
        }
    })?;
    let r = Reader { file, doc: &doc };
    let root = doc.root_element();
    if !root.has_tag_name("problem") {
        return Err(r.err(
            root,
            format!(
                "expected a <problem> element, found <{}>",
                root.tag_name().name()
            ),
        ));
    }
    let objects_node = r.required(root, "objects", "<problem>")?;
    let mut objects = Vec::new();
    for o in objects_node.children().filter(|c| c.has_tag_name("obj")) {
        let obj = r.object(o)?;
        if objects.iter().any(|x: &XmlObject| x.name == obj.name) {
            return Err(r.err(o, format!("a second <obj> named `{}`", obj.name)));
        }
        objects.push(obj);
    }
    if objects.is_empty() {
        return Err(r.err(objects_node, "expected at least one <obj>"));
    }
    let robots = match r.child(root, "robots") {
        Some(rs) => rs
            .children()
            .filter(|c| c.has_tag_name("robot"))
            .map(|c| r.robot(c))
            .collect::<Result<_, _>>()?,
        None => Vec::new(),
    };
    Ok(XmlProblem { objects, robots })
}
