//! Forward kinematics in the forms the program and tests exchange: joint-name maps in,
//! `[x, y, z, qx, qy, qz, qw]` per link out.

use crate::errors::Result;
use crate::model::RobotModel;
use nalgebra::Isometry3;
use std::collections::BTreeMap;

/// `[x, y, z, qx, qy, qz, qw]` of a pose.
pub fn pose_array(p: &Isometry3<f64>) -> [f64; 7] {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

/// Joint positions from a name map; joints left out are 0 (mimics follow their source).
pub fn joint_positions(model: &RobotModel, values: &BTreeMap<String, f64>) -> Result<Vec<f64>> {
    let mut q = vec![0.0; model.joints.len()];
    for (name, v) in values {
        q[model.joint(name)?] = *v;
    }
    model.apply_mimics(&mut q);
    Ok(q)
}

/// Every link's pose in the root frame for a joint-name map.
pub fn poses_by_link(
    model: &RobotModel,
    values: &BTreeMap<String, f64>,
) -> Result<BTreeMap<String, [f64; 7]>> {
    let q = joint_positions(model, values)?;
    let mut poses = Vec::new();
    model.forward_kinematics(&q, &mut poses);
    Ok(model
        .links
        .iter()
        .zip(&poses)
        .map(|(l, p)| (l.name.clone(), pose_array(p)))
        .collect())
}

/// The fixed configurations of the FK fixture: zero, and four spread over the joint ranges.
pub fn fk_configurations() -> Vec<BTreeMap<String, f64>> {
    let names = [
        "torso_lift_joint",
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "upperarm_roll_joint",
        "elbow_flex_joint",
        "forearm_roll_joint",
        "wrist_flex_joint",
        "wrist_roll_joint",
        "head_pan_joint",
        "head_tilt_joint",
        "r_gripper_finger_joint",
        "l_gripper_finger_joint",
        "r_wheel_joint",
        "l_wheel_joint",
    ];
    let rows: [[f64; 14]; 4] = [
        [
            0.2, 0.5, -0.3, 1.0, 1.2, -0.7, 0.9, 2.0, 0.3, -0.2, 0.02, 0.02, 0.5, -0.5,
        ],
        [
            0.38, -1.5, 1.4, -2.9, -2.2, 3.0, -2.1, -3.1, -1.5, 1.4, 0.05, 0.05, 3.0, 1.0,
        ],
        [
            0.1, 1.0, -1.2, 0.1, 0.3, 0.4, -0.5, 0.6, 0.7, 0.8, 0.0, 0.01, -2.0, 2.5,
        ],
        [
            0.05,
            -0.25,
            0.75,
            -1.75,
            2.0,
            -0.01,
            1.5,
            0.123456789,
            -0.9,
            -0.7,
            0.035,
            0.015,
            0.0,
            0.0,
        ],
    ];
    let mut out = vec![BTreeMap::new()];
    for r in rows {
        out.push(
            names
                .iter()
                .zip(r)
                .map(|(n, v)| (n.to_string(), v))
                .collect(),
        );
    }
    out
}
