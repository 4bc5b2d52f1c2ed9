//! From an observation to a belief, a decision and a grounded goal.

use crate::baselines::GestureModel;
use crate::bias::PointingBias;
use crate::boxes::to_pixels;
use crate::decision::{
    Decision, DecisionParams, Query, decide, execute_value, states, update, words_of,
};
use crate::errors::{GroundingError, Result};
use crate::fusion::{Belief, Candidate, Semantics, fuse, gesture_log_score};
use crate::goal::{GroundedGoal, goal};
use crate::images::{Depth, decode_rle, read_mask_png};
use crate::instruction::{Instruction, Reference, Relation, Role, parse};
use crate::keyframes::KeyframeRules;
use crate::likelihood::{GestureNoise, Pointing};
use crate::observation::{Kind, MaskSource, Observation};
use crate::pointing::load_depth;
pub use crate::pointing::{pointing, pointings};
use nalgebra::Point3;
use std::collections::{BTreeMap, BTreeSet};

/// Settings of the pipeline.
#[derive(Debug, Clone, Copy, Default)]
pub struct Settings {
    /// Gesture model (the method by default).
    pub model: Option<GestureModel>,
    /// Noise of the geometric model.
    pub noise: GestureNoise,
    /// Semantic prior on or off.
    pub uniform_semantics: bool,
    /// Keyframe rules.
    pub rules: KeyframeRules,
    /// Decision parameters.
    pub decision: DecisionParams,
    /// Execute the most likely candidate without ever asking (the ablation without
    /// clarification).
    pub never_ask: bool,
    /// Each candidate's points are all those inside its box, its mask unused: the semantic
    /// prior of an open-vocabulary detector, uniform within each box (the paper's
    /// VLM+detector ablation).
    pub boxes_only: bool,
    /// The person's pointing bias, taken out of every pointing (see [`crate::bias`]); off
    /// by default, as in the method.
    pub bias: Option<PointingBias>,
}

/// The scene points under every candidate's mask (or box, when it has none or the settings
/// say so), back-projected once: the points
/// and, per candidate, the indices of its points.
type CandidatePoints = (Vec<Point3<f64>>, Vec<Vec<usize>>);

fn candidate_points(o: &Observation, depth: &Depth, boxes_only: bool) -> Result<CandidatePoints> {
    let (w, h) = (o.camera.width, o.camera.height);
    let mut points: Vec<Point3<f64>> = Vec::new();
    let mut index_of = vec![u32::MAX; w * h];
    let mut per_candidate = Vec::new();
    let pose = o.camera.pose();
    for (ci, c) in o.vlm.candidates.iter().enumerate() {
        let field = |m: String| GroundingError::Input {
            file: "observation".into(),
            path: format!("vlm.candidates[{ci}]"),
            message: m,
        };
        let bx =
            to_pixels(c.bbox, o.vlm.convention, w, h).map_err(|m| field(format!("box: {m}")))?;
        let mask: Option<Vec<bool>> = match c.mask.as_ref().filter(|_| !boxes_only) {
            Some(MaskSource::Png(path)) => Some(read_mask_png(&o.resolve(path), w, h)?),
            Some(MaskSource::Rle { size, counts }) => {
                Some(decode_rle(*size, counts, w, h).map_err(|m| field(format!("mask: {m}")))?)
            }
            None => None,
        };
        let mut idx = Vec::new();
        for v in (bx.y0.floor() as usize)..(bx.y1.ceil() as usize).min(h) {
            for u in (bx.x0.floor() as usize)..(bx.x1.ceil() as usize).min(w) {
                let inside = match &mask {
                    Some(m) => m[v * w + u],
                    None => bx.contains(u, v),
                };
                let z = depth.at(u, v);
                if !inside || !z.is_finite() {
                    continue;
                }
                let k = &mut index_of[v * w + u];
                if *k == u32::MAX {
                    *k = points.len() as u32;
                    points.push(o.camera.back_project_from(
                        &pose,
                        u as f64 + 0.5,
                        v as f64 + 0.5,
                        z,
                    ));
                }
                idx.push(*k as usize);
            }
        }
        per_candidate.push(idx);
    }
    Ok((points, per_candidate))
}

/// One reference of the instruction, grounded.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ReferenceGrounding {
    /// The reference.
    pub reference: Reference,
    /// The object the observation names for it (`moved_object`): then nothing is grounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub named: Option<String>,
    /// The fused belief over every candidate (zero for those its role excludes).
    pub belief: Belief,
    /// The pruned belief the decision used.
    pub pruned: Vec<f64>,
    /// Execute or ask.
    pub decision: Decision,
    /// The answer given to the question, when one was asked and answered.
    pub answer: Option<bool>,
    /// The chosen candidate, once decided (after the answer, if a question was asked).
    pub chosen: Option<usize>,
    /// Its belief when chosen.
    pub chosen_belief: Option<f64>,
    /// Its best point: the grounded point `r_g` of a region.
    pub point: Option<[f64; 3]>,
    /// The belief's spread about that point within the candidate's mask (m): the RMS
    /// distance of its points from it, weighted by the pointing likelihood.
    pub spread: Option<f64>,
    /// The fingertip of the pointing used (absent without one).
    pub fingertip: Option<[f64; 3]>,
    /// The observed direction.
    pub direction: Option<[f64; 3]>,
    /// Why no gesture informed this reference, when none did.
    pub gesture_unread: Option<String>,
    /// The pointing as observed, before any bias correction (what a bias learns from).
    #[serde(skip)]
    pub observed: Option<Pointing>,
}

/// Everything the pipeline found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Grounding {
    /// Candidate labels, in order.
    pub labels: Vec<String>,
    /// The instruction's references.
    pub instruction: Instruction,
    /// Each reference grounded, in order; a reference waiting for an answer is the last.
    pub references: Vec<ReferenceGrounding>,
    /// The goal, once every reference is decided and a goal can be made of them.
    pub goal: Option<GroundedGoal>,
    /// Why no goal could be made of the decided references.
    pub refused: Option<String>,
    /// The question waiting for an answer (no goal until it is answered).
    pub pending: Option<Query>,
    /// What the self-check of the pointing found implausible and did about it (see
    /// [`crate::pointing::plausible`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gesture_flags: Vec<String>,
    /// The world point of each scene point index used.
    #[serde(skip)]
    pub points: Vec<Point3<f64>>,
    /// Per candidate, where a person pointing at it aims: an object's centroid (none for a
    /// region, whose aimed spot is what grounding finds).
    #[serde(skip)]
    pub aim_points: Vec<Option<Point3<f64>>>,
}

impl Grounding {
    /// The reference a gesture targets: the last one grounded over candidates (the
    /// destination of "put the apple near here", the object of "pick up that cup").
    pub fn target(&self) -> &ReferenceGrounding {
        self.references
            .iter()
            .rev()
            .find(|r| r.named.is_none())
            .unwrap_or(&self.references[self.references.len() - 1])
    }

    /// What confirming `candidate` as the referent of reference `reference` teaches about
    /// the person's pointing: the pointing as observed and the point they aimed at; `None`
    /// without a gesture or for a region.
    pub fn confirmed(&self, reference: usize, candidate: usize) -> Option<(Pointing, Point3<f64>)> {
        let p = self.references.get(reference)?.observed?;
        Some((p, (*self.aim_points.get(candidate)?)?))
    }
}

/// Answers to questions, one call per question asked: `None` when no answer is available
/// (the grounding then stops and reports the question).
pub trait Answerer {
    /// The answer to `query`, asked about reference `reference`.
    fn answer(&mut self, reference: usize, query: &Query) -> Option<bool>;
}

impl<F: FnMut(usize, &Query) -> Option<bool>> Answerer for F {
    fn answer(&mut self, reference: usize, query: &Query) -> Option<bool> {
        self(reference, query)
    }
}

/// Answers taken in order from a list; `None` once it is used up.
#[derive(Debug, Clone, Default)]
pub struct ScriptedAnswers {
    answers: std::collections::VecDeque<bool>,
}

impl ScriptedAnswers {
    /// Answers in the order questions will be asked.
    pub fn new(answers: impl IntoIterator<Item = bool>) -> Self {
        ScriptedAnswers {
            answers: answers.into_iter().collect(),
        }
    }

    /// The answers no question has taken yet.
    pub fn left(&self) -> usize {
        self.answers.len()
    }
}

impl Answerer for ScriptedAnswers {
    fn answer(&mut self, _: usize, _: &Query) -> Option<bool> {
        self.answers.pop_front()
    }
}

/// Whether the reference's noun is a word of the candidate's label.
fn names(r: &Reference, c: &crate::observation::CandidateSpec) -> bool {
    let label = c.label.to_lowercase();
    r.noun
        .split_whitespace()
        .any(|w| label.split_whitespace().any(|l| l == w))
}

/// Why what a reference names cannot play its role: every candidate its noun names is fixed
/// (see [`crate::observation::CandidateSpec::fixed`]) for the object, or cannot carry
/// things for the destination of "on" (`near` is false).
fn cannot_serve(o: &Observation, r: &Reference, near: bool) -> Option<String> {
    let named: Vec<_> = o.vlm.candidates.iter().filter(|c| names(r, c)).collect();
    if named.is_empty() {
        return None;
    }
    match r.role {
        Role::Object => named.iter().all(|c| c.fixed).then(|| {
            format!(
                "the robot cannot move the {}: it is a fixture of the scene or too wide to grasp",
                r.noun
            )
        }),
        Role::Destination => (!near && named.iter().all(|c| !c.carries)).then(|| {
            format!(
                "the {} cannot carry objects: nothing can be put on it (only surfaces, trays \
                 and stackable boxes can)",
                r.noun
            )
        }),
    }
}

/// The attribute values the reference's phrase states, by attribute: those of any
/// candidate whose every word is a word of the phrase.
fn stated_attributes(o: &Observation, r: &Reference) -> BTreeMap<String, BTreeSet<String>> {
    let words = words_of(&r.phrase);
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, v) in o.vlm.candidates.iter().flat_map(|c| &c.attributes) {
        if states(&words, v) {
            out.entry(a.clone()).or_default().insert(v.clone());
        }
    }
    out
}

/// What narrows a reference's candidates besides its words.
#[derive(Clone, Copy)]
struct Narrowing {
    /// A candidate another reference took (the object, for the destination).
    excluded: Option<usize>,
    /// A gesture points for the reference.
    pointed: bool,
    /// The semantic prior is on (words narrow only then, when a gesture points).
    semantics: bool,
    /// The relation is a stated "near", which any candidate can be the destination of.
    near: bool,
}

/// Which candidates a reference may be, and the semantic confidence of each.
fn reference_candidates(
    o: &Observation,
    k: usize,
    r: &Reference,
    points: &[Vec<usize>],
    n: &Narrowing,
) -> Vec<Candidate> {
    let Narrowing {
        excluded,
        pointed,
        semantics,
        near,
    } = *n;
    let role_allows = |i: usize, c: &crate::observation::CandidateSpec| {
        Some(i) != excluded
            && match r.role {
                Role::Object => c.kind == Kind::Object && !c.fixed,
                // "On" (said, or left to the destination's kind) needs one that carries.
                Role::Destination => c.carries || near,
            }
    };
    // A noun narrows the candidates to those it names (when any): without a gesture it is
    // all there is to go by; with one, what the phrase says of its referent holds of it,
    // as with its attributes below.
    let by_noun = (!pointed || semantics)
        && o.vlm
            .candidates
            .iter()
            .enumerate()
            .any(|(i, c)| role_allows(i, c) && names(r, c));
    // What the phrase says of its referent ("the yellow apple") holds of it, as a "yes" to
    // that question would: candidates of another value are out, unless none is left.
    let stated = if semantics {
        stated_attributes(o, r)
    } else {
        BTreeMap::new()
    };
    let agrees = |c: &crate::observation::CandidateSpec| {
        stated
            .iter()
            .all(|(a, vs)| c.attributes.get(a).is_some_and(|v| vs.contains(v)))
    };
    let by_attributes = !stated.is_empty()
        && o.vlm
            .candidates
            .iter()
            .enumerate()
            .any(|(i, c)| role_allows(i, c) && (!by_noun || names(r, c)) && agrees(c));
    o.vlm
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let allowed =
                role_allows(i, c) && (!by_noun || names(r, c)) && (!by_attributes || agrees(c));
            Candidate {
                label: c.label.clone(),
                confidence: c
                    .confidences
                    .as_ref()
                    .and_then(|cs| cs.get(k))
                    .copied()
                    .unwrap_or(c.confidence),
                points: if allowed {
                    points[i].clone()
                } else {
                    Vec::new()
                },
            }
        })
        .collect()
}

/// The RMS distance of candidate points from `at`, weighted by the gesture likelihood.
fn spread(
    points: &[Point3<f64>],
    idx: &[usize],
    at: &Point3<f64>,
    model: &GestureModel,
    pointing: Option<&Pointing>,
    noise: &GestureNoise,
) -> Option<f64> {
    let logs: Vec<f64> = idx
        .iter()
        .map(|&i| gesture_log_score(model, pointing, noise, &points[i]))
        .collect();
    let m = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return None;
    }
    let (mut sw, mut sd) = (0.0, 0.0);
    for (&i, l) in idx.iter().zip(&logs) {
        let w = (l - m).exp();
        sw += w;
        sd += w * (points[i] - at).norm_squared();
    }
    Some((sd / sw).sqrt())
}

/// Runs the pipeline: the instruction's references (by the deterministic rules of
/// [`parse`]), each grounded over the candidates its role allows with its own pointing hold
/// (in order), a decision per reference, questions put to `answers`, and the goal once
/// every reference is decided.
pub fn ground(o: &Observation, s: &Settings, answers: &mut dyn Answerer) -> Result<Grounding> {
    ground_with(o, s, parse(&o.instruction), answers)
}

/// As [`ground`], with the instruction already split into references (by a language model,
/// say).
pub fn ground_with(
    o: &Observation,
    s: &Settings,
    instruction: Instruction,
    answers: &mut dyn Answerer,
) -> Result<Grounding> {
    let depth = load_depth(o)?;
    let (held, gesture_flags, unread) = match pointings(o, &depth, &s.rules) {
        Ok(r) => (r.holds, r.flags, None),
        Err(GroundingError::NoGesture(why)) => (Vec::new(), Vec::new(), Some(why)),
        Err(e) => return Err(e),
    };
    let observed = held;
    let held: Vec<Pointing> = match &s.bias {
        Some(b) => {
            let up = o.camera.up();
            observed.iter().map(|p| b.correct(p, &up)).collect()
        }
        None => observed.clone(),
    };
    let (points, per_candidate) = candidate_points(o, &depth, s.boxes_only)?;
    let aim_points = o
        .vlm
        .candidates
        .iter()
        .zip(&per_candidate)
        .map(|(c, idx)| {
            (c.kind == Kind::Object && !idx.is_empty()).then(|| {
                let sum = idx
                    .iter()
                    .fold(nalgebra::Vector3::zeros(), |a, &i| a + points[i].coords);
                Point3::from(sum / idx.len() as f64)
            })
        })
        .collect();
    let n = instruction.references.len();
    // The reference a name resolves need not be grounded; the rest share the holds: the
    // i-th pointed reference takes the i-th hold, the last pointed one the last hold. With
    // fewer holds than pointed references the rest share the last hold (two targets along
    // one line of sight make one hold). With no deictic word at all, the gesture informs the
    // last reference.
    let named: Vec<Option<String>> = instruction
        .references
        .iter()
        .map(|r| {
            (r.role == Role::Object && n > 1)
                .then(|| o.moved_object.clone())
                .flatten()
        })
        .collect();
    let mut pointed: Vec<usize> = (0..n)
        .filter(|&k| named[k].is_none() && instruction.references[k].pointed)
        .collect();
    if pointed.is_empty() {
        pointed.extend((0..n).rev().find(|&k| named[k].is_none()));
    }
    let hold_index = |k: usize| -> Option<usize> {
        let j = pointed.iter().position(|&p| p == k)?;
        let last = held.len().checked_sub(1)?;
        Some(if j + 1 == pointed.len() {
            last
        } else {
            j.min(last)
        })
    };
    let model = s.model.unwrap_or(GestureModel::Geometric);
    let semantics = if s.uniform_semantics {
        Semantics::Uniform
    } else {
        Semantics::Confidence
    };
    let attrs: Vec<_> = o
        .vlm
        .candidates
        .iter()
        .map(|c| c.attributes.clone())
        .collect();
    // A stated "near": any candidate can be the destination; "on" needs one that carries.
    let near = instruction.relation_stated && instruction.relation == Relation::Near;
    let mut references = Vec::new();
    let mut pending = None;
    let mut object_choice = None;
    let mut unserved = None;
    for (k, r) in instruction.references.iter().enumerate() {
        if named[k].is_none()
            && let Some(why) = cannot_serve(o, r, near)
        {
            unserved = Some(why);
            break;
        }
        let p = hold_index(k).map(|j| &held[j]);
        let gesture_unread = match (p, pointed.contains(&k)) {
            (Some(_), _) => None,
            (None, true) => Some(unread.clone().unwrap_or_else(|| {
                format!(
                    "{} holds for {} pointed references",
                    held.len(),
                    pointed.len()
                )
            })),
            (None, false) => Some("the reference is not pointed at".into()),
        };
        let cands = reference_candidates(
            o,
            k,
            r,
            &per_candidate,
            &Narrowing {
                excluded: object_choice,
                pointed: p.is_some(),
                semantics: !s.uniform_semantics,
                near,
            },
        );
        let belief = fuse(&points, &cands, p, &model, &s.noise, semantics);
        let (mut decision, pruned) =
            decide(&belief.hypotheses, &attrs, &o.instruction, &s.decision);
        if s.never_ask {
            let (h, v) = execute_value(&pruned, 1.0);
            decision = Decision::Execute {
                hypothesis: h,
                value: v,
            };
        }
        let mut out = ReferenceGrounding {
            reference: r.clone(),
            named: named[k].clone(),
            belief,
            pruned: pruned.clone(),
            decision: decision.clone(),
            answer: None,
            chosen: None,
            chosen_belief: None,
            point: None,
            spread: None,
            fingertip: p.map(|p| p.fingertip.coords.into()),
            direction: p.map(|p| p.direction.into_inner().into()),
            gesture_unread,
            observed: hold_index(k).map(|j| observed[j]),
        };
        if named[k].is_some() {
            references.push(out);
            continue;
        }
        let decided = match &decision {
            Decision::Execute { .. } => Some(pruned),
            Decision::Ask { query, .. } => match answers.answer(k, query) {
                Some(yes) => {
                    out.answer = Some(yes);
                    Some(update(&pruned, &attrs, &query.attribute, &query.value, yes).0)
                }
                None => {
                    pending = Some(query.clone());
                    None
                }
            },
        };
        let Some(b) = decided else {
            references.push(out);
            break;
        };
        let (h, bel) = execute_value(&b, 1.0);
        out.chosen = Some(h);
        out.chosen_belief = Some(bel);
        if let Some(i) = out.belief.best_point[h] {
            out.point = Some(points[i].coords.into());
            out.spread = spread(&points, &cands[h].points, &points[i], &model, p, &s.noise);
        }
        if r.role == Role::Object {
            object_choice = Some(h);
        }
        references.push(out);
    }
    let (goal, refused) = match (pending.as_ref(), unserved) {
        (_, Some(why)) => (None, Some(why)),
        (Some(_), None) => (None, None),
        (None, None) => match goal(o, &instruction, &references) {
            Ok(g) => (Some(g), None),
            Err(why) => (None, Some(why.to_string())),
        },
    };
    Ok(Grounding {
        labels: o.vlm.candidates.iter().map(|c| c.label.clone()).collect(),
        instruction,
        references,
        goal,
        refused,
        pending,
        gesture_flags,
        points,
        aim_points,
    })
}
