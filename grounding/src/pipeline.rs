//! From an observation to a belief, a decision and a grounded goal.

use crate::baselines::GestureModel;
use crate::boxes::to_pixels;
use crate::decision::{Decision, DecisionParams, decide, update};
use crate::errors::{GroundingError, Result};
use crate::fusion::{Belief, Candidate, Semantics, fuse};
use crate::images::{Depth, decode_rle, read_depth_png, read_depth_raw, read_mask_png};
use crate::keyframes::{FingerFrame, INDEX, KeyframeRules, fit_direction, keyframes, median_depth};
use crate::likelihood::{GestureNoise, Pointing};
use crate::observation::{DepthSource, Eye, Kind, MaskSource, Observation};
use nalgebra::{Matrix3, Point3};

/// The goal handed to the planner.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GroundedGoal {
    /// The chosen candidate's index and label.
    pub hypothesis: usize,
    /// Its label.
    pub label: String,
    /// Object or region.
    pub kind: String,
    /// Its belief.
    pub belief: f64,
    /// The grounded point `r_g` for a region (world frame).
    pub point: Option<[f64; 3]>,
    /// The goal literal, such as `(on bottle tray)`, `(near apple r_g)` or `(holding cup)`.
    pub literal: String,
}

/// Everything the pipeline found.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Grounding {
    /// Candidate labels, in order.
    pub labels: Vec<String>,
    /// The fused belief (before pruning).
    pub belief: Belief,
    /// The pruned belief the decision used.
    pub pruned: Vec<f64>,
    /// Execute or ask.
    pub decision: Decision,
    /// The goal, when executing (after an answer, if one was given).
    pub goal: Option<GroundedGoal>,
    /// The pointing used: fingertip (absent when no gesture could be read).
    pub fingertip: Option<[f64; 3]>,
    /// The observed direction.
    pub direction: Option<[f64; 3]>,
    /// Why no gesture was used, when none could be read: the belief is then the
    /// instruction's alone.
    pub gesture_unread: Option<String>,
    /// The world point of each scene point index used.
    #[serde(skip)]
    pub points: Vec<Point3<f64>>,
}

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
}

fn load_depth(o: &Observation) -> Result<Depth> {
    let (w, h) = (o.camera.width, o.camera.height);
    match &o.depth {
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

/// The pointing of the last usable keyframe: back-projected index finger, fitted direction.
pub fn pointing(o: &Observation, depth: &Depth, rules: &KeyframeRules) -> Result<Pointing> {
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
    let depth_at = |u: usize, v: usize| depth.at(u, v);
    for &k in keys.iter().rev() {
        let Some(index) = frames[k].index else {
            continue;
        };
        let depths: Option<Vec<f64>> = index
            .iter()
            .map(|[u, v]| median_depth(&depth_at, depth.width, depth.height, *u, *v, 2))
            .collect();
        let Some(depths) = depths else { continue }; // invalid depth: discard this keyframe
        let Some(pts) = finger_points(o, &index, &depths) else {
            continue;
        };
        let Some((direction, fit)) = fit_direction(&pts) else {
            continue;
        };
        let fit = with_pixel_noise(&pts, &direction, fit, o, rules.landmark_noise_px);
        let fit_covariance = o
            .fit_covariance
            .map_or(fit, |m| Matrix3::from_fn(|r, c| m[r][c]));
        let eye = match o.eye {
            Eye::Position(p) => Point3::from(p),
            Eye::OffsetFromHand(d) => pts[0] + nalgebra::Vector3::from(d),
        };
        return Ok(Pointing {
            eye,
            fingertip: pts[pts.len() - 1],
            direction,
            fit_covariance,
        });
    }
    Err(GroundingError::NoGesture(
        "every keyframe has invalid depth at the index finger".into(),
    ))
}

/// Runs the pipeline. With `answer`, the question (if one is asked) is answered and the
/// belief updated before the goal is chosen.
pub fn ground(o: &Observation, s: &Settings, answer: Option<bool>) -> Result<Grounding> {
    let depth = load_depth(o)?;
    // Without a readable gesture the instruction alone grounds the goal, and says so.
    let (p, gesture_unread) = match pointing(o, &depth, &s.rules) {
        Ok(p) => (Some(p), None),
        Err(GroundingError::NoGesture(why)) => (None, Some(why)),
        Err(e) => return Err(e),
    };
    let (w, h) = (o.camera.width, o.camera.height);
    let mut points: Vec<Point3<f64>> = Vec::new();
    let mut index_of = vec![u32::MAX; w * h];
    let mut candidates = Vec::new();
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
        candidates.push(Candidate {
            label: c.label.clone(),
            confidence: c.confidence,
            points: idx,
        });
    }
    let model = s.model.unwrap_or(GestureModel::Geometric);
    let semantics = if s.uniform_semantics {
        Semantics::Uniform
    } else {
        Semantics::Confidence
    };
    let belief = fuse(
        &points,
        &candidates,
        p.as_ref(),
        &model,
        &s.noise,
        semantics,
    );
    let attrs: Vec<_> = o
        .vlm
        .candidates
        .iter()
        .map(|c| c.attributes.clone())
        .collect();
    let (decision, pruned) = decide(&belief.hypotheses, &attrs, &o.instruction, &s.decision);
    let final_belief = match (&decision, answer) {
        (Decision::Ask { query, .. }, Some(yes)) => {
            Some(update(&pruned, &attrs, &query.attribute, &query.value, yes).0)
        }
        (Decision::Execute { .. }, _) => Some(pruned.clone()),
        (Decision::Ask { .. }, None) => None,
    };
    let goal = final_belief.map(|b| {
        let (hi, bel) = crate::decision::execute_value(&b, 1.0);
        goal_for(o, hi, bel, belief.best_point[hi].map(|i| points[i]))
    });
    Ok(Grounding {
        labels: candidates.iter().map(|c| c.label.clone()).collect(),
        belief,
        pruned,
        decision,
        goal,
        fingertip: p.as_ref().map(|p| p.fingertip.coords.into()),
        direction: p.as_ref().map(|p| p.direction.into_inner().into()),
        gesture_unread,
        points,
    })
}

/// The goal literal an instruction maps to, for the chosen candidate.
pub fn goal_for(
    o: &Observation,
    h: usize,
    belief: f64,
    point: Option<Point3<f64>>,
) -> GroundedGoal {
    let c = &o.vlm.candidates[h];
    let text = o.instruction.to_lowercase();
    let words: Vec<&str> = text
        .split(|ch: char| !ch.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    let has = |w: &str| words.contains(&w);
    let name = c.label.replace(' ', "_");
    let moved = o.moved_object.clone().map(|m| m.replace(' ', "_"));
    let literal = match (c.kind, moved) {
        (Kind::Region, Some(m)) => format!("(near {m} r_g)"),
        (Kind::Object, Some(m)) if has("on") || has("onto") || has("in") || has("into") => {
            format!("(on {m} {name})")
        }
        (Kind::Object, Some(m)) => format!("(near {m} {name})"),
        (Kind::Object, None)
            if has("pick") || has("grab") || has("take") || has("hold") || has("get") =>
        {
            format!("(holding {name})")
        }
        (Kind::Object, None) => format!("(holding {name})"),
        (Kind::Region, None) => "(at-region r_g)".to_string(),
    };
    GroundedGoal {
        hypothesis: h,
        label: c.label.clone(),
        kind: if c.kind == Kind::Region {
            "region".into()
        } else {
            "object".into()
        },
        belief,
        point: if c.kind == Kind::Region {
            point.map(|p| p.coords.into())
        } else {
            None
        },
        literal,
    }
}
