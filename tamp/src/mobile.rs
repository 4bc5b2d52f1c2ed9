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
