//! The Fetch mobile domain: the base a planning variable (x, y, heading), base poses for a
//! grasp from the inverse-reachability map, base motions among the room's furniture with the
//! arm in its carry configuration, and whole-body reach with the base fixed
//! (`domains/mobile/domain.pddl` and `stream.pddl`), over the shared streams of
//! [`crate::manipulation`].

use crate::manipulation::DomainSpec;

/// The mobile domain.
pub const DOMAIN: DomainSpec = DomainSpec {
    name: "mobile",
    domain: include_str!("../../domains/mobile/domain.pddl"),
    streams: include_str!("../../domains/mobile/stream.pddl"),
    arm_group: "arm_with_torso",
    mobile: true,
};

mod shelf_pick;

pub use shelf_pick::{ShelfPickOptions, shelf_pick};

/// The arm's carry configuration (torso, then the seven arm joints by name): the gripper
/// above the base, every link inside the footprint, clear of objects up to 20 cm held in
/// any grasp; found by sampling the arm group. Mobile scenes start in it.
pub const CARRY: [(&str, f64); 8] = [
    ("torso_lift_joint", 0.05),
    ("shoulder_pan_joint", 0.78),
    ("shoulder_lift_joint", 1.49),
    ("upperarm_roll_joint", 2.76),
    ("elbow_flex_joint", -2.12),
    ("forearm_roll_joint", 3.03),
    ("wrist_flex_joint", 1.06),
    ("wrist_roll_joint", -2.59),
];
