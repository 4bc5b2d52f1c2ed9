//! Forward kinematics for the checker's hot loop: only the joints whose child the group
//! moves, in f32 (parry's precision), straight into world poses. Links the group cannot
//! move keep the world poses computed once, in f64, from the scene's configuration.

use migu_robots::model::{JointKind, RobotModel};
use migu_robots::robot::{Group, Variable};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use parry3d::math::{Isometry, Real};

/// Where a joint's position comes from.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Fixed at the scene's configuration.
    Constant(Real),
    /// A group variable, by index.
    Variable(usize),
    /// A multiple of a group variable plus an offset (URDF mimic joints).
    Mimic {
        variable: usize,
        multiplier: Real,
        offset: Real,
    },
}

#[derive(Debug, Clone, Copy)]
enum Motion {
    Fixed,
    Rotation(Unit<Vector3<Real>>),
    Translation(Vector3<Real>),
}

/// One joint to evaluate: the child's world pose from the parent's.
#[derive(Debug, Clone)]
struct Step {
    parent: usize,
    child: usize,
    origin: Isometry<Real>,
    motion: Motion,
    source: Source,
}

/// World poses of a robot's links as functions of one group's positions.
#[derive(Debug, Clone)]
pub(crate) struct GroupKinematics {
    steps: Vec<Step>,
    /// Indices of the base variables (x, y, yaw) in the group, when it moves the base.
    base: Option<[Option<usize>; 3]>,
    root_pose: Isometry3<f64>,
    root_link: usize,
    /// World poses of every link; entries the group cannot move never change.
    pub poses: Vec<Isometry<Real>>,
}

impl GroupKinematics {
    /// Kinematics of `group` for a robot at `root_pose` with the other joints at `template`
    /// (one value per joint, mimics applied). `moved[l]` says whether the group moves link `l`.
    pub fn new(
        model: &RobotModel,
        group: &Group,
        template: &[f64],
        root_pose: Isometry3<f64>,
        moved: &[bool],
    ) -> GroupKinematics {
        let variable_of = |joint: usize| {
            group
                .variables
                .iter()
                .position(|v| v.variable == Variable::Joint(joint))
        };
        let steps = model
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| moved[j.child])
            .map(|(i, j)| {
                let source = match (variable_of(i), j.mimic) {
                    (Some(k), _) => Source::Variable(k),
                    (None, Some(m)) => match variable_of(m.joint) {
                        Some(k) => Source::Mimic {
                            variable: k,
                            multiplier: m.multiplier as Real,
                            offset: m.offset as Real,
                        },
                        None => Source::Constant(template[i] as Real),
                    },
                    (None, None) => Source::Constant(template[i] as Real),
                };
                let axis = j.axis.cast::<Real>();
                let motion = match j.kind {
                    JointKind::Fixed => Motion::Fixed,
                    JointKind::Revolute | JointKind::Continuous => Motion::Rotation(axis),
                    JointKind::Prismatic => Motion::Translation(axis.into_inner()),
                };
                Step {
                    parent: j.parent,
                    child: j.child,
                    origin: j.origin.cast::<Real>(),
                    motion,
                    source,
                }
            })
            .collect();
        let base = group.has_base().then(|| {
            let find = |want: Variable| group.variables.iter().position(|v| v.variable == want);
            [
                find(Variable::BaseX),
                find(Variable::BaseY),
                find(Variable::BaseYaw),
            ]
        });
        let mut relative = Vec::new();
        model.forward_kinematics(template, &mut relative);
        let poses = relative
            .iter()
            .map(|p| (root_pose * p).cast::<Real>())
            .collect();
        let root_link = model
            .links
            .iter()
            .position(|l| l.parent_joint.is_none())
            .unwrap_or(0);
        GroupKinematics {
            steps,
            base,
            root_pose,
            root_link,
            poses,
        }
    }

    /// Updates the world poses of the moving links for group positions `q`.
    pub fn place(&mut self, q: &[f64]) {
        if let Some([x, y, yaw]) = self.base {
            let r = &self.root_pose;
            let value = |k: Option<usize>, default: f64| k.map_or(default, |k| q[k]);
            let pose = super::planar(
                value(x, r.translation.x),
                value(y, r.translation.y),
                value(yaw, r.rotation.euler_angles().2),
                r.translation.z,
            );
            self.poses[self.root_link] = pose.cast::<Real>();
        }
        for s in &self.steps {
            let value = match s.source {
                Source::Constant(v) => v,
                Source::Variable(k) => q[k] as Real,
                Source::Mimic {
                    variable,
                    multiplier,
                    offset,
                } => multiplier * q[variable] as Real + offset,
            };
            let local = match s.motion {
                Motion::Fixed => s.origin,
                Motion::Rotation(axis) => s.origin * UnitQuaternion::from_axis_angle(&axis, value),
                Motion::Translation(axis) => s.origin * Translation3::from(axis * value),
            };
            self.poses[s.child] = self.poses[s.parent] * local;
        }
    }
}
