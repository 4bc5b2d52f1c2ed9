//! One group's kinematic chain from the root (or the world, with a virtual base) to its
//! tip: fast forward kinematics of the tip and the geometric Jacobian.

use crate::model::JointKind;
use crate::robot::{Group, Robot, Variable};
use nalgebra::{Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3};

#[derive(Debug, Clone)]
struct Element {
    /// Fixed transform from the previous element's moving frame to this joint's frame.
    before: Isometry3<f64>,
    axis: Vector3<f64>,
    prismatic: bool,
    /// Index into the group's variables.
    var: usize,
}

/// The chain of a group, with the joints it does not move folded into fixed transforms.
#[derive(Debug, Clone)]
pub struct Chain {
    elements: Vec<Element>,
    /// Fixed transform from the last element to the tip (tool offset included).
    after: Isometry3<f64>,
    /// Number of group variables (columns of the Jacobian).
    pub dof: usize,
}

impl Chain {
    /// The chain of `group` to its tip link, or to the tool frame when `tool` is true and
    /// the tool frame is on that link. Joints outside the group sit at `reference`.
    pub fn new(robot: &Robot, group: &Group, tool: bool, reference: &[f64]) -> Chain {
        let model = &robot.model;
        let mut elements = Vec::new();
        let mut pending = Isometry3::identity();
        for (vi, v) in group.variables.iter().enumerate() {
            let (axis, prismatic) = match v.variable {
                Variable::BaseX => (Vector3::x(), true),
                Variable::BaseY => (Vector3::y(), true),
                Variable::BaseYaw => (Vector3::z(), false),
                Variable::Joint(_) => continue,
            };
            elements.push(Element {
                before: pending,
                axis,
                prismatic,
                var: vi,
            });
            pending = Isometry3::identity();
        }
        for j in model.path_to(group.tip) {
            let joint = &model.joints[j];
            let var = group
                .variables
                .iter()
                .position(|v| v.variable == Variable::Joint(j));
            match (var, joint.kind) {
                (Some(vi), JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic) => {
                    elements.push(Element {
                        before: pending * joint.origin,
                        axis: joint.axis.into_inner(),
                        prismatic: joint.kind == JointKind::Prismatic,
                        var: vi,
                    });
                    pending = Isometry3::identity();
                }
                _ => pending *= joint.transform(reference[j]),
            }
        }
        if tool && robot.tool.0 == group.tip {
            pending *= robot.tool.1;
        }
        Chain {
            elements,
            after: pending,
            dof: group.variables.len(),
        }
    }

    #[inline]
    fn motion(e: &Element, q: f64) -> Isometry3<f64> {
        if e.prismatic {
            Isometry3::from_parts(Translation3::from(e.axis * q), UnitQuaternion::identity())
        } else {
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_scaled_axis(e.axis * q),
            )
        }
    }

    /// The tip pose for group positions `q`.
    pub fn forward(&self, q: &[f64]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for e in &self.elements {
            t = t * e.before * Self::motion(e, q[e.var]);
        }
        t * self.after
    }

    /// The tip pose and the geometric Jacobian (6 x dof: linear rows, then angular) at `q`.
    pub fn jacobian(&self, q: &[f64], jac: &mut Matrix6xX<f64>) -> Isometry3<f64> {
        if jac.ncols() != self.dof {
            *jac = Matrix6xX::zeros(self.dof);
        } else {
            jac.fill(0.0);
        }
        let mut frames: [(Vector3<f64>, Vector3<f64>); 32] =
            [(Vector3::zeros(), Vector3::zeros()); 32];
        let mut t = Isometry3::identity();
        for (k, e) in self.elements.iter().enumerate() {
            t *= e.before;
            if k < frames.len() {
                frames[k] = (t.rotation * e.axis, t.translation.vector);
            }
            t *= Self::motion(e, q[e.var]);
        }
        let tip = t * self.after;
        let p = tip.translation.vector;
        for (k, e) in self.elements.iter().enumerate().take(frames.len()) {
            let (a, o) = frames[k];
            let (lin, ang) = if e.prismatic {
                (a, Vector3::zeros())
            } else {
                (a.cross(&(p - o)), a)
            };
            let mut col = jac.column_mut(e.var);
            col[0] += lin.x;
            col[1] += lin.y;
            col[2] += lin.z;
            col[3] += ang.x;
            col[4] += ang.y;
            col[5] += ang.z;
        }
        tip
    }
}
