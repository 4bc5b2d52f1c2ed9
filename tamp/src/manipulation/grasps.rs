//! Heuristic grasps of primitive shapes and their pre-grasps.

use migu_robots::model::Shape;
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Widest object the open gripper takes (m).
pub(crate) const MAX_WIDTH: f64 = 0.095;
/// How far the fingers reach past the tool point along the approach (m): half the length of
/// Fetch's finger pads (the 0.058 m finger boxes of the URDF are centred on the tool point).
const FINGER_REACH: f64 = 0.029;
/// Half the height of the palm across the approach (m): the URDF's gripper box is 0.10 m
/// tall. From the side, the palm sits over the surface the object stands on.
const PALM_HALF_HEIGHT: f64 = 0.05;
/// How far the fingers stay above the surface an object stands on (m).
const SURFACE_CLEARANCE: f64 = 0.005;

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
            // 3 cm into the top, or, for a flat box, high enough that the fingertips stay
            // clear of the surface below (a book or a phone lying down, 2 cm and up).
            let top = Vector3::new(
                0.0,
                0.0,
                (h.z - 0.03).max(FINGER_REACH + SURFACE_CLEARANCE - h.z),
            );
            for (axis, width) in [(Vector3::x(), 2.0 * h.x), (Vector3::y(), 2.0 * h.y)] {
                if width <= MAX_WIDTH {
                    push(down, axis, top, "top");
                    push(down, -axis, top, "top");
                }
            }
            // From the side, the palm must clear the surface too: a side grasp of a box too
            // flat for that is left out.
            let side_z = side_height(h.z);
            for (approach, across, width) in [
                (Vector3::x(), Vector3::y(), 2.0 * h.y),
                (Vector3::y(), Vector3::x(), 2.0 * h.x),
            ] {
                if width <= MAX_WIDTH && side_z.is_some() {
                    for s in [1.0, -1.0] {
                        let z = side_z.unwrap_or(0.0);
                        push(approach * s, across * s, Vector3::new(0.0, 0.0, z), "side");
                    }
                }
            }
        }
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
            if 2.0 * radius <= MAX_WIDTH {
                let half = length / 2.0
                    + if matches!(shape, Shape::Capsule { .. }) {
                        *radius
                    } else {
                        0.0
                    };
                let top = Vector3::new(
                    0.0,
                    0.0,
                    (half - 0.03).max(FINGER_REACH + SURFACE_CLEARANCE - half),
                );
                let side = side_height(half);
                for k in 0..8 {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0);
                    push(down, d, top, "top");
                    if let Some(z) = side {
                        push(d, Vector3::z().cross(&d), Vector3::new(0.0, 0.0, z), "side");
                    }
                }
            }
        }
        Shape::Sphere { radius } => {
            if 2.0 * radius <= MAX_WIDTH {
                let side = side_height(*radius);
                for k in 0..8 {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    let d = Vector3::new(a.cos(), a.sin(), 0.0);
                    push(down, d, Vector3::zeros(), "top");
                    if let Some(z) = side {
                        push(d, Vector3::z().cross(&d), Vector3::new(0.0, 0.0, z), "side");
                    }
                }
            }
        }
        Shape::Mesh { .. } => {}
    }
    out
}

/// Turns of a grasp template about its free axis (a full turn in equal steps).
pub const TEMPLATE_TURNS: usize = 16;

/// The grasps of an object: its templates, each turned about its free axis in
/// [`TEMPLATE_TURNS`] steps, or, without templates, those of its shape ([`grasps`]). Each
/// is the object's pose in the tool frame.
pub fn object_grasps(o: &crate::scene::Movable) -> Vec<(Isometry3<f64>, &'static str)> {
    if o.grasps.is_empty() {
        return grasps(&o.shape);
    }
    let mut out = Vec::new();
    for t in &o.grasps {
        let kind = match t.kind.as_str() {
            "top" => "top",
            "side" => "side",
            _ => "template",
        };
        let tool = t.tool.isometry();
        match t.axis {
            Some(a) => {
                let axis = nalgebra::Unit::new_normalize(Vector3::from(a));
                for k in 0..TEMPLATE_TURNS {
                    let angle = k as f64 * std::f64::consts::TAU / TEMPLATE_TURNS as f64;
                    let turn = UnitQuaternion::from_axis_angle(&axis, angle);
                    out.push((
                        (Isometry3::from_parts(Translation3::identity(), turn) * tool).inverse(),
                        kind,
                    ));
                }
            }
            None => out.push((tool.inverse(), kind)),
        }
    }
    out
}

/// The height above its centre at which a side grasp holds an object `half` tall (half its
/// height), so that the palm clears the surface it stands on; `None` when the object is too
/// low for the tool point to stay a centimetre below its top.
fn side_height(half: f64) -> Option<f64> {
    let z = (PALM_HALF_HEIGHT + SURFACE_CLEARANCE - half).max(0.0);
    (z <= half - 0.01).then_some(z)
}

/// How far the lifted pre-grasp is straight above the grasp (m): enough to lift an object
/// off a peg in its hole or a neighbour's handle (6 cm in the TAMP benchmark's Hanoi).
const LIFT: f64 = 0.09;

/// How far the short pre-grasp backs off along the approach (m): the fingers' reach past the
/// tool point and a centimetre, so the open fingers start clear of the object's top.
const SHORT: f64 = FINGER_REACH + 0.01;

/// How the hand comes to a grasp, and leaves it: a straight line from a pre-grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum WayIn {
    /// Backed off along the approach and raised: the default.
    Back,
    /// Straight up from the grasp, the tool turned the same way: off a peg, or out from
    /// around a neighbour's handle, where backing off is blocked.
    Lift,
    /// A short back-off along the approach: where the others meet something close over or
    /// behind the object (a ceiling, the board above on a shelf). Tried only when they fail.
    Short,
}

impl WayIn {
    /// The pre-grasp tool pose for a grasp tool pose.
    pub fn pre_grasp(self, tool: &Isometry3<f64>) -> Isometry3<f64> {
        let shift = match self {
            WayIn::Back => tool.rotation * Vector3::new(-APPROACH, 0.0, 0.0) + Vector3::z() * RISE,
            WayIn::Lift => Vector3::z() * LIFT,
            WayIn::Short => tool.rotation * Vector3::new(-SHORT, 0.0, 0.0),
        };
        Translation3::from(shift) * tool
    }

    /// The ways in to a grasp tool pose tried first: backing off, and lifting straight up
    /// (from above, backing off is already lifting: one way). [`WayIn::Short`] is the
    /// fallback when none of them has a solution.
    pub fn first(tool: &Isometry3<f64>) -> impl Iterator<Item = WayIn> + use<> {
        let from_above = (tool.rotation * Vector3::x()).z < -0.85;
        [WayIn::Back, WayIn::Lift]
            .into_iter()
            .filter(move |&w| !(w == WayIn::Lift && from_above))
    }

    /// Every way in to a grasp tool pose, the fallback last.
    pub fn all(tool: &Isometry3<f64>) -> impl Iterator<Item = WayIn> + use<> {
        Self::first(tool).chain([WayIn::Short])
    }
}

/// The pre-grasp tool pose for a grasp tool pose: backed off along the approach, raised
/// ([`WayIn::Back`]).
pub fn pre_grasp(tool: &Isometry3<f64>) -> Isometry3<f64> {
    WayIn::Back.pre_grasp(tool)
}
