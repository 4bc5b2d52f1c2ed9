//! The grounded goal: the chosen candidates of an instruction's references, the relation
//! between them, and for a region the continuous point `r_g` with the belief's spread.

use crate::instruction::{Instruction, Relation};
use crate::observation::{Kind, Observation};
use crate::pipeline::ReferenceGrounding;

/// One side of a goal: a chosen candidate, or the object the observation names.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GoalRef {
    /// The scene id the candidate refers to (or the named object), when known.
    pub id: Option<String>,
    /// The label.
    pub label: String,
    /// Object or region.
    pub kind: Kind,
    /// The candidate's index, when grounded.
    pub candidate: Option<usize>,
    /// Its belief, when grounded.
    pub belief: Option<f64>,
}

impl GoalRef {
    /// The name used in the goal literal: the id, else the label.
    pub fn name(&self) -> &str {
        self.id.as_deref().unwrap_or(&self.label)
    }
}

/// The goal handed to the planner.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroundedGoal {
    /// Holding, on or near.
    pub relation: Relation,
    /// The object acted on.
    pub object: GoalRef,
    /// Where it goes (absent for holding).
    pub destination: Option<GoalRef>,
    /// The grounded point `r_g` (world frame): the best point of the destination.
    pub point: Option<[f64; 3]>,
    /// The belief's spread about `r_g` (m), from which a planner takes the radius of `near`.
    pub spread: Option<f64>,
    /// The goal literal, such as `(on bottle tray)`, `(near apple r_g)` or `(holding cup)`.
    pub literal: String,
}

/// Why grounded references make no goal.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GoalError {
    /// No candidate fits the reference's role.
    #[error("no candidate can be `{0}` (its role allows none with scene points)")]
    NoCandidate(String),
    /// The object to move was grounded as a region.
    #[error("`{0}` is a region, not an object to move")]
    RegionMoved(String),
}

fn chosen(o: &Observation, r: &ReferenceGrounding) -> Result<GoalRef, GoalError> {
    if let Some(name) = &r.named {
        return Ok(GoalRef {
            id: Some(name.clone()),
            label: name.clone(),
            kind: Kind::Object,
            candidate: None,
            belief: None,
        });
    }
    match (r.chosen, r.chosen_belief) {
        (Some(h), Some(b)) if b > 0.0 => {
            let c = &o.vlm.candidates[h];
            Ok(GoalRef {
                id: c.id.clone(),
                label: c.label.clone(),
                kind: c.kind,
                candidate: Some(h),
                belief: Some(b),
            })
        }
        _ => Err(GoalError::NoCandidate(r.reference.phrase.clone())),
    }
}

/// The goal of grounded references: `(holding o)` for one; for two, `(near o r_g)` when
/// the destination is a region, else the stated relation (`on` when none is stated).
/// Errors say why no goal can be made.
pub fn goal(
    o: &Observation,
    instruction: &Instruction,
    references: &[ReferenceGrounding],
) -> Result<GroundedGoal, GoalError> {
    let object = chosen(o, &references[0])?;
    if object.kind == Kind::Region {
        return Err(GoalError::RegionMoved(object.label));
    }
    let Some(dest_ref) = references.get(1) else {
        return Ok(GroundedGoal {
            relation: Relation::Holding,
            literal: format!("(holding {})", object.name()),
            object,
            destination: None,
            point: None,
            spread: None,
        });
    };
    let destination = chosen(o, dest_ref)?;
    let relation = match (destination.kind, instruction.relation_stated) {
        (Kind::Region, _) => Relation::Near,
        (Kind::Object, true) => instruction.relation,
        (Kind::Object, false) => Relation::On,
    };
    let literal = match relation {
        Relation::Near => format!("(near {} r_g)", object.name()),
        _ => format!("(on {} {})", object.name(), destination.name()),
    };
    Ok(GroundedGoal {
        relation,
        object,
        destination: Some(destination),
        point: dest_ref.point,
        spread: dest_ref.spread,
        literal,
    })
}
