//! A grounding as a person reads it: per reference, each candidate's belief and the best
//! point; the spatial belief over every masked pixel only when asked for.

use crate::decision::{Decision, Query};
use crate::goal::GroundedGoal;
use crate::instruction::Reference;
use crate::observation::{Kind, Observation};
use crate::pipeline::Grounding;
use serde::Serialize;

/// One candidate's belief for one reference.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateBelief {
    /// Index in the observation's candidate list.
    pub index: usize,
    /// Label.
    pub label: String,
    /// The scene id, when the observation gives one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// Object or region.
    pub kind: Kind,
    /// Fused belief b(h).
    pub belief: f64,
    /// Its best point (world frame), absent for an empty mask.
    pub best_point: Option<[f64; 3]>,
}

/// One reference, summarised.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceSummary {
    /// The reference.
    pub reference: Reference,
    /// The object the observation names for it, when it does.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub named: Option<String>,
    /// Every candidate its role allows, with its belief.
    pub candidates: Vec<CandidateBelief>,
    /// Execute or ask (absent for a named reference).
    pub decision: Option<Decision>,
    /// The answer to the question, if asked and answered.
    pub answer: Option<bool>,
    /// The chosen candidate's index.
    pub chosen: Option<usize>,
    /// The grounded point of the chosen candidate.
    pub point: Option<[f64; 3]>,
    /// The belief's spread about it (m).
    pub spread: Option<f64>,
    /// The pointing used: fingertip and direction.
    pub fingertip: Option<[f64; 3]>,
    /// The pointing direction.
    pub direction: Option<[f64; 3]>,
    /// Why no gesture informed the reference.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gesture_unread: Option<String>,
    /// The spatial belief: (world point, probability) per masked pixel, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spatial: Option<Vec<([f64; 3], f64)>>,
}

/// A grounding, summarised.
#[derive(Debug, Clone, Serialize)]
pub struct GroundingSummary {
    /// The instruction.
    pub instruction: String,
    /// Each reference.
    pub references: Vec<ReferenceSummary>,
    /// The goal, when every reference is decided.
    pub goal: Option<GroundedGoal>,
    /// Why no goal could be made.
    pub refused: Option<String>,
    /// The question waiting for an answer.
    pub pending: Option<Query>,
    /// What the pointing's self-check flagged, and what was done about it.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gesture_flags: Vec<String>,
}

impl GroundingSummary {
    /// The summary of `g` (grounded from `o`); `spatial` adds the spatial belief.
    pub fn new(o: &Observation, g: &Grounding, spatial: bool) -> Self {
        let references = g
            .references
            .iter()
            .map(|r| ReferenceSummary {
                reference: r.reference.clone(),
                named: r.named.clone(),
                candidates: o
                    .vlm
                    .candidates
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| r.named.is_none() && r.belief.best_point[*i].is_some())
                    .map(|(i, c)| CandidateBelief {
                        index: i,
                        label: c.label.clone(),
                        id: c.id.clone(),
                        kind: c.kind,
                        belief: r.belief.hypotheses[i],
                        best_point: r.belief.best_point[i].map(|k| g.points[k].coords.into()),
                    })
                    .collect(),
                decision: r.named.is_none().then(|| r.decision.clone()),
                answer: r.answer,
                chosen: r.chosen,
                point: r.point,
                spread: r.spread,
                fingertip: r.fingertip,
                direction: r.direction,
                gesture_unread: r.gesture_unread.clone(),
                spatial: spatial.then(|| {
                    r.belief
                        .points
                        .iter()
                        .map(|&(k, p)| (g.points[k].coords.into(), p))
                        .collect()
                }),
            })
            .collect();
        GroundingSummary {
            instruction: o.instruction.clone(),
            references,
            goal: g.goal.clone(),
            refused: g.refused.clone(),
            pending: g.pending.clone(),
            gesture_flags: g.gesture_flags.clone(),
        }
    }
}
