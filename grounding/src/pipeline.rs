//! From an observation to a belief, a decision and a grounded goal.

use crate::baselines::GestureModel;
use crate::boxes::to_pixels;
use crate::decision::{Decision, DecisionParams, Query, decide, execute_value, update};
use crate::errors::{GroundingError, Result};
use crate::fusion::{Belief, Candidate, Semantics, fuse, gesture_log_score};
use crate::goal::{GroundedGoal, goal};
use crate::images::{Depth, decode_rle, read_depth_png, read_depth_raw, read_mask_png};
use crate::instruction::{Instruction, Reference, Role, parse};
use crate::keyframes::{
    FingerFrame, INDEX, KeyframeRules, fit_direction, holds, keyframes, median_depth,
};
use crate::likelihood::{GestureNoise, Pointing};
use crate::observation::{DepthSource, Eye, Kind, MaskSource, Observation};
use nalgebra::{Matrix3, Point3};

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
}

fn load_depth(o: &Observation) -> Result<Depth> {
    read_depth(o, &o.depth)
}

fn read_depth(o: &Observation, source: &DepthSource) -> Result<Depth> {
    let (w, h) = (o.camera.width, o.camera.height);
    match source {
        DepthSource::PngMm(p) => read_depth_png(&o.resolve(p), w, h),
        DepthSource::RawF32M(p) => read_depth_raw(&o.resolve(p), w, h),
    }
}

/// Farthest a landmark's depth may lie from the median depth of the four index landmarks:
/// an index finger is under 12 cm long, so a depth beyond this belongs to what the 5x5
/// window sees past the finger's edge (the median there can be the background).
const FINGER_DEPTH_SPAN_M: f64 = 0.12;

/// The back-projected index landmarks, base to tip, without those whose depth cannot be on
/// the finger. A tip seen past the finger's edge is put where its pixel's viewing ray
/// passes closest to the line through the others. `None` when fewer than two remain.
fn finger_points(
    o: &Observation,
    index: &[[f64; 2]; 4],
    depths: &[f64],
) -> Option<Vec<Point3<f64>>> {
    let mut sorted = depths.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = 0.5 * (sorted[1] + sorted[2]);
    let on_finger = |z: f64| (z - median).abs() <= FINGER_DEPTH_SPAN_M;
    let mut pts: Vec<Point3<f64>> = index
        .iter()
        .zip(depths)
        .filter(|(_, z)| on_finger(**z))
        .map(|([u, v], z)| o.camera.back_project(*u, *v, *z))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    if !on_finger(depths[3]) {
        let (centre, axis) = fit_line(&pts)?;
        let [u, v] = index[3];
        let origin = o.camera.back_project(u, v, 0.0);
        let ray = (o.camera.back_project(u, v, 1.0) - origin).normalize();
        // Closest points of the lines centre + s axis and origin + t ray.
        let w = centre - origin;
        let (b, d, e) = (axis.dot(&ray), axis.dot(&w), ray.dot(&w));
        let denom = 1.0 - b * b;
        if denom < 1e-9 {
            return None; // the finger lies along the tip's viewing ray
        }
        let s = (b * e - d) / denom;
        pts.push(centre + axis * s);
    }
    Some(pts)
}

/// The direction covariance at least what landmark pixel noise alone gives: with four
/// points the residuals say little, and often far less than the detector's noise
/// (`sigma_px`) explains. A lateral error of `sigma_px * z / f` per landmark tilts a fitted
/// line by a variance of that squared over the spread of the points along it.
fn with_pixel_noise(
    pts: &[Point3<f64>],
    direction: &nalgebra::Unit<nalgebra::Vector3<f64>>,
    fit: Matrix3<f64>,
    o: &Observation,
    sigma_px: f64,
) -> Matrix3<f64> {
    let n = pts.len() as f64;
    let focal = 0.5 * (o.camera.fx + o.camera.fy);
    let to_camera = o.camera.pose().inverse();
    let lateral = pts
        .iter()
        .map(|p| {
            let z = (to_camera * p).z;
            (sigma_px * z / focal).powi(2)
        })
        .sum::<f64>()
        / n;
    let along: Vec<f64> = pts.iter().map(|p| p.coords.dot(direction)).collect();
    let mean = along.iter().sum::<f64>() / n;
    let spread = along.iter().map(|t| (t - mean).powi(2)).sum::<f64>();
    if spread <= 0.0 {
        return fit;
    }
    let floor = lateral / spread;
    let var = (fit.trace() / 2.0).max(floor);
    (Matrix3::identity() - direction.into_inner() * direction.transpose()) * var
}

/// The centroid and principal axis (toward the last point) of points on a line.
fn fit_line(points: &[Point3<f64>]) -> Option<(Point3<f64>, nalgebra::Vector3<f64>)> {
    let (axis, _) = fit_direction(points)?;
    let n = points.len() as f64;
    let centre = points
        .iter()
        .fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords)
        / n;
    Some((Point3::from(centre), axis.into_inner()))
}

/// The pointing of one hold: the last of its keyframes whose index finger has valid depth.
/// The pointing of one keyframe: the back-projected index finger, its fitted direction and
/// the eye. `None` when its depth at the finger is invalid.
fn keyframe_pointing(
    o: &Observation,
    depth: &Depth,
    index: &[[f64; 2]; 4],
    rules: &KeyframeRules,
) -> Option<Pointing> {
    let depth_at = |u: usize, v: usize| depth.at(u, v);
    let depths: Option<Vec<f64>> = index
        .iter()
        .map(|[u, v]| median_depth(&depth_at, depth.width, depth.height, *u, *v, 2))
        .collect();
    let pts = finger_points(o, index, &depths?)?;
    let (direction, fit) = fit_direction(&pts)?;
    let fit = with_pixel_noise(&pts, &direction, fit, o, rules.landmark_noise_px);
    let fit_covariance = o
        .fit_covariance
        .map_or(fit, |m| Matrix3::from_fn(|r, c| m[r][c]));
    let eye = match o.eye {
        Eye::Position(p) => Point3::from(p),
        Eye::OffsetFromHand(d) => pts[0] + nalgebra::Vector3::from(d),
    };
    Some(Pointing {
        eye,
        fingertip: pts[pts.len() - 1],
        direction,
        fit_covariance,
    })
}

/// The pointing of one hold: the mean over its keyframes with valid depth at the finger
/// (a hold is steady, so frame-to-frame differences are detector noise, which the mean
/// reduces). The stated fit covariance stays one frame's: frames of a stream need not be
/// independent, and a stream that repeats one detection must not look sharper for it.
fn hold_pointing(
    o: &Observation,
    depth: &Depth,
    frames: &[FingerFrame],
    hold: &[usize],
    rules: &KeyframeRules,
) -> Result<Option<Pointing>> {
    let mut own: std::collections::BTreeMap<&std::path::Path, Depth> = Default::default();
    let mut found: Vec<Pointing> = Vec::new();
    for &k in hold {
        let Some(index) = frames[k].index else {
            continue;
        };
        let d = match &o.hands[k].depth {
            Some(src) => {
                let path = match src {
                    DepthSource::PngMm(p) | DepthSource::RawF32M(p) => p.as_path(),
                };
                if !own.contains_key(path) {
                    own.insert(path, read_depth(o, src)?);
                }
                &own[path]
            }
            None => depth,
        };
        found.extend(keyframe_pointing(o, d, &index, rules));
    }
    let Some(last) = found.last().copied() else {
        return Ok(None);
    };
    let n = found.len() as f64;
    let mean = |f: &dyn Fn(&Pointing) -> nalgebra::Vector3<f64>| {
        found
            .iter()
            .fold(nalgebra::Vector3::zeros(), |a, p| a + f(p))
            / n
    };
    let direction = nalgebra::Unit::try_new(mean(&|p| p.direction.into_inner()), 1e-9)
        .unwrap_or(last.direction);
    Ok(Some(Pointing {
        eye: Point3::from(mean(&|p| p.eye.coords)),
        fingertip: Point3::from(mean(&|p| p.fingertip.coords)),
        direction,
        fit_covariance: last.fit_covariance,
    }))
}

/// The pointing of every hold of the landmark stream, in order (a hold is a run of
/// keyframes; see [`holds`]). Holds whose keyframes all lack depth at the finger are left
/// out. `NoGesture` says why none could be read.
pub fn pointings(o: &Observation, depth: &Depth, rules: &KeyframeRules) -> Result<Vec<Pointing>> {
    let (w, h) = (o.camera.width as f64, o.camera.height as f64);
    let frames: Vec<FingerFrame> = o
        .hands
        .iter()
        .map(|f| {
            let hand = f.hands.iter().max_by(|a, b| a.score.total_cmp(&b.score));
            FingerFrame {
                time: f.timestamp,
                index: hand
                    .map(|hd| INDEX.map(|k| [hd.landmarks[k][0] * w, hd.landmarks[k][1] * h])),
            }
        })
        .collect();
    let keys = keyframes(&frames, rules);
    if keys.is_empty() {
        return Err(GroundingError::NoGesture(format!(
            "none of {} frames shows a steady, straight index finger",
            frames.len()
        )));
    }
    let mut out = Vec::new();
    for hold in holds(&frames, &keys) {
        out.extend(hold_pointing(o, depth, &frames, &hold, rules)?);
    }
    if out.is_empty() {
        return Err(GroundingError::NoGesture(
            "every keyframe has invalid depth at the index finger".into(),
        ));
    }
    Ok(out)
}

/// The pointing of the last hold with a usable keyframe.
pub fn pointing(o: &Observation, depth: &Depth, rules: &KeyframeRules) -> Result<Pointing> {
    let mut all = pointings(o, depth, rules)?;
    all.pop()
        .ok_or_else(|| GroundingError::NoGesture("no usable hold".into()))
}

/// The scene points under every candidate's mask (or box), back-projected once: the points
/// and, per candidate, the indices of its points.
/// Back-projected scene points, and per candidate the indices of those under its mask.
type CandidatePoints = (Vec<Point3<f64>>, Vec<Vec<usize>>);

fn candidate_points(o: &Observation, depth: &Depth) -> Result<CandidatePoints> {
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
        let mask: Option<Vec<bool>> = match &c.mask {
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
    /// The world point of each scene point index used.
    #[serde(skip)]
    pub points: Vec<Point3<f64>>,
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
}

impl Answerer for ScriptedAnswers {
    fn answer(&mut self, _: usize, _: &Query) -> Option<bool> {
        self.answers.pop_front()
    }
}

/// Which candidates a reference may be, and the semantic confidence of each.
fn reference_candidates(
    o: &Observation,
    k: usize,
    r: &Reference,
    excluded: Option<usize>,
    points: &[Vec<usize>],
    pointed: bool,
) -> Vec<Candidate> {
    let words: Vec<&str> = r.noun.split_whitespace().collect();
    let names = |c: &crate::observation::CandidateSpec| {
        let label = c.label.to_lowercase();
        words
            .iter()
            .any(|w| label.split_whitespace().any(|l| l == *w))
    };
    let role_allows = |i: usize, c: &crate::observation::CandidateSpec| {
        (r.role == Role::Destination || c.kind == Kind::Object) && Some(i) != excluded
    };
    // Without a gesture, a noun narrows the candidates to those it names (when any).
    let by_noun = !pointed
        && o.vlm
            .candidates
            .iter()
            .enumerate()
            .any(|(i, c)| role_allows(i, c) && names(c));
    o.vlm
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let allowed = role_allows(i, c) && (!by_noun || names(c));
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
    let (held, unread) = match pointings(o, &depth, &s.rules) {
        Ok(p) => (p, None),
        Err(GroundingError::NoGesture(why)) => (Vec::new(), Some(why)),
        Err(e) => return Err(e),
    };
    let (points, per_candidate) = candidate_points(o, &depth)?;
    let n = instruction.references.len();
    // The reference a name resolves need not be grounded; the rest share the holds: the
    // i-th pointed reference takes the i-th hold, the last pointed one the last hold. With
    // no deictic word at all, the gesture informs the last reference.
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
    let hold_of = |k: usize| -> Option<&Pointing> {
        let j = pointed.iter().position(|&p| p == k)?;
        if j + 1 == pointed.len() && held.len() >= pointed.len() {
            held.last()
        } else {
            held.get(j)
        }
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
    let mut references = Vec::new();
    let mut pending = None;
    let mut object_choice = None;
    for (k, r) in instruction.references.iter().enumerate() {
        let p = hold_of(k);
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
        let cands = reference_candidates(o, k, r, object_choice, &per_candidate, p.is_some());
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
    let (goal, refused) = match pending {
        Some(_) => (None, None),
        None => match goal(o, &instruction, &references) {
            Ok(g) => (Some(g), None),
            Err(why) => (None, Some(why)),
        },
    };
    Ok(Grounding {
        labels: o.vlm.candidates.iter().map(|c| c.label.clone()).collect(),
        instruction,
        references,
        goal,
        refused,
        pending,
        points,
    })
}
