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
