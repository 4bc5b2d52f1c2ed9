//! Heuristic grasps of primitive shapes and their pre-grasps.

use migu_robots::model::Shape;
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Widest object the open gripper takes (m).
const MAX_WIDTH: f64 = 0.095;
/// How far the pre-grasp backs off along the approach (m), and how much it rises.
const APPROACH: f64 = 0.08;
const RISE: f64 = 0.03;

/// The tool frame in the object frame for an approach direction `x` (tool x, into the
/// object), a closing direction `y` (tool y) and the grasp point.
fn tool_in_object(x: Vector3<f64>, y: Vector3<f64>, at: Vector3<f64>) -> Isometry3<f64> {
    let z = x.cross(&y);
    let r = Rotation3::from_basis_unchecked(&[x, y, z]);
    Isometry3::from_parts(
        Translation3::from(at),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// Every grasp of a shape: top grasps from above and side grasps from around, each as the
/// object's pose in the tool frame, when the width across the fingers fits.
pub fn grasps(shape: &Shape) -> Vec<(Isometry3<f64>, &'static str)> {
    let mut out = Vec::new();
    let down = -Vector3::z();
    let mut push = |x: Vector3<f64>, y: Vector3<f64>, at: Vector3<f64>, kind| {
        out.push((tool_in_object(x, y, at).inverse(), kind));
    };
    match shape {
        Shape::Box { half_extents: h } => {
            let top = Vector3::new(0.0, 0.0, (h.z - 0.03).max(0.0));
            for (axis, width) in [(Vector3::x(), 2.0 * h.x), (Vector3::y(), 2.0 * h.y)] {
                if width <= MAX_WIDTH {
                    push(down, axis, top, "top");
                    push(down, -axis, top, "top");
                }
            }
            for (approach, across, width) in [
                (Vector3::x(), Vector3::y(), 2.0 * h.y),
                (Vector3::y(), Vector3::x(), 2.0 * h.x),
            ] {
                if width <= MAX_WIDTH {
                    for s in [1.0, -1.0] {
                        push(approach * s, across * s, Vector3::zeros(), "side");
                    }
                }
            }
        }
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            if 2.0 * radius <= MAX_WIDTH {
                let top = Vector3::new(0.0, 0.0, (length / 2.0 - 0.03).max(0.0));
                for k in 0..8 {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0);
                    push(down, d, top, "top");
                    push(d, Vector3::z().cross(&d), Vector3::zeros(), "side");
                }
            }
        }
        Shape::Sphere { radius } => {
            if 2.0 * radius <= MAX_WIDTH {
                for k in 0..8 {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0);
                    push(down, d, Vector3::zeros(), "top");
                    push(d, Vector3::z().cross(&d), Vector3::zeros(), "side");
                }
            }
        }
        Shape::Mesh { .. } => {}
    }
    out
}

/// The pre-grasp tool pose for a grasp tool pose: backed off along the approach, raised.
pub fn pre_grasp(tool: &Isometry3<f64>) -> Isometry3<f64> {
    let back = tool.rotation * Vector3::new(-APPROACH, 0.0, 0.0) + Vector3::new(0.0, 0.0, RISE);
    Translation3::from(back) * tool
}
