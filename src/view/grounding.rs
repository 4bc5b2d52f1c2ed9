//! The grounding of an end-to-end run as the viewer draws it, read from the run's report
//! (`migu run --out`): each reference's pointing ray and candidates, the questions asked and
//! the goal.

use serde::{Deserialize, Serialize};

/// One candidate of a reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateView {
    /// Its index in the observation.
    pub index: usize,
    /// Its label.
    pub label: String,
    /// Its scene id.
    #[serde(default)]
    pub id: Option<String>,
    /// Its fused belief.
    pub belief: f64,
    /// Its best point in the world.
    #[serde(default)]
    pub best_point: Option<[f64; 3]>,
}

/// One reference of the instruction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceView {
    /// The words that make it.
    pub phrase: String,
    /// The candidates with their beliefs.
    pub candidates: Vec<CandidateView>,
    /// The chosen candidate's index.
    pub chosen: Option<usize>,
    /// The fingertip of the pointing used.
    pub fingertip: Option<[f64; 3]>,
    /// The pointing direction.
    pub direction: Option<[f64; 3]>,
}

/// A question and its answer (`None`: none was given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuestionView {
    /// The question.
    pub question: String,
    /// The answer.
    #[serde(default)]
    pub answer: Option<bool>,
}

/// A run's grounding.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroundingView {
    /// The instruction.
    pub instruction: String,
    /// Its references, the object's first.
    pub references: Vec<ReferenceView>,
    /// The questions asked, in order.
    pub questions: Vec<QuestionView>,
    /// The goal literals planned for.
    pub goal: Vec<String>,
}

#[derive(Deserialize)]
struct PhraseIn {
    phrase: String,
}

#[derive(Deserialize)]
struct ReferenceIn {
    reference: PhraseIn,
    #[serde(default)]
    candidates: Vec<CandidateView>,
    #[serde(default)]
    chosen: Option<usize>,
    #[serde(default)]
    fingertip: Option<[f64; 3]>,
    #[serde(default)]
    direction: Option<[f64; 3]>,
}

#[derive(Deserialize)]
struct SummaryIn {
    instruction: String,
    references: Vec<ReferenceIn>,
}

#[derive(Deserialize)]
struct GoalIn {
    literals: Vec<String>,
}

/// The parts of a run report the viewer reads.
#[derive(Deserialize)]
pub(super) struct RunIn {
    grounding: SummaryIn,
    #[serde(default)]
    questions: Vec<QuestionView>,
    #[serde(default)]
    goal: Option<GoalIn>,
}

impl From<RunIn> for GroundingView {
    fn from(r: RunIn) -> Self {
        GroundingView {
            instruction: r.grounding.instruction,
            references: r
                .grounding
                .references
                .into_iter()
                .map(|x| ReferenceView {
                    phrase: x.reference.phrase,
                    candidates: x.candidates,
                    chosen: x.chosen,
                    fingertip: x.fingertip,
                    direction: x.direction,
                })
                .collect(),
            questions: r.questions,
            goal: r.goal.map(|g| g.literals).unwrap_or_default(),
        }
    }
}

impl GroundingView {
    /// Every number finite and within ±10 km, the direction a unit-ish vector: `Err` names
    /// the field.
    pub fn check(&self) -> Result<(), (String, String)> {
        let ok = |v: &[f64]| {
            v.iter()
                .all(|x| x.is_finite() && x.abs() <= migu_tamp::scene::MAX_COORDINATE)
        };
        for (i, r) in self.references.iter().enumerate() {
            let at = |f: &str| format!("grounding.references[{i}].{f}");
            if r.fingertip.is_some_and(|p| !ok(&p)) {
                return Err((at("fingertip"), "expected finite coordinates".into()));
            }
            if let Some(d) = r.direction {
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                if !ok(&d) || !(0.5..=2.0).contains(&n) {
                    return Err((at("direction"), "expected a unit vector".into()));
                }
            }
            for (k, c) in r.candidates.iter().enumerate() {
                if !c.belief.is_finite() || !(0.0..=1.0 + 1e-9).contains(&c.belief) {
                    return Err((
                        at(&format!("candidates[{k}].belief")),
                        "expected a probability".into(),
                    ));
                }
                if c.best_point.is_some_and(|p| !ok(&p)) {
                    return Err((
                        at(&format!("candidates[{k}].best_point")),
                        "expected finite coordinates".into(),
                    ));
                }
            }
        }
        Ok(())
    }
}
