//! The Fetch tabletop domain: the base fixed where the scene puts it, the torso and arm
//! planned (`domains/tabletop/domain.pddl` and `stream.pddl`), over the shared streams of
//! [`crate::manipulation`].

use crate::manipulation::DomainSpec;

/// The tabletop domain.
pub const DOMAIN: DomainSpec = DomainSpec {
    name: "tabletop",
    domain: include_str!("../../domains/tabletop/domain.pddl"),
    streams: include_str!("../../domains/tabletop/stream.pddl"),
    arm_group: "arm_with_torso",
    mobile: false,
};

/// Fetch's arm tucked beside the torso, the torso a little up: the start of the tabletop
/// scenes, clear of a table in front.
pub const FETCH_TUCKED: [(&str, f64); 8] = [
    ("torso_lift_joint", 0.2),
    ("shoulder_pan_joint", 1.32),
    ("shoulder_lift_joint", 1.4),
    ("upperarm_roll_joint", -0.2),
    ("elbow_flex_joint", 1.72),
    ("forearm_roll_joint", 0.0),
    ("wrist_flex_joint", 1.66),
    ("wrist_roll_joint", 0.0),
];
