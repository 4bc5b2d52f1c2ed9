//! Reading the pointing: the index finger of each keyframe back-projected through the depth
//! image (landmarks whose depth is off the finger dropped), its direction fitted, and one
//! pointing per hold, the mean over its keyframes.

use crate::errors::{GroundingError, Result};
use crate::images::{Depth, read_depth_png, read_depth_raw};
use crate::keyframes::{
    FingerFrame, INDEX, KeyframeRules, NO_KEYFRAME, fit_direction, holds, keyframes, median_depth,
    why_no_keyframe,
};
use crate::likelihood::Pointing;
use crate::observation::{AVERAGE_EYE_TO_FINGERTIP_M, DepthSource, Eye, Observation};
use nalgebra::{Matrix3, Point3};

pub mod plausible;

/// The pointings read from an observation's landmark stream.
#[derive(Debug, Clone, Default)]
pub struct Reading {
    /// One pointing per hold, in order.
    pub holds: Vec<Pointing>,
    /// What the self-check found implausible, per keyframe, and what was done about it.
    pub flags: Vec<String>,
}

/// The observation's depth image.
pub fn load_depth(o: &Observation) -> Result<Depth> {
    read_depth(o, &o.depth)
}

/// A depth image of the observation (its own or a frame's).
pub fn read_depth(o: &Observation, source: &DepthSource) -> Result<Depth> {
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
        Eye::Unseen => pts[pts.len() - 1] - direction.into_inner() * AVERAGE_EYE_TO_FINGERTIP_M,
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
    flags: &mut Vec<String>,
) -> Result<Option<Pointing>> {
    let mut own: std::collections::BTreeMap<&std::path::Path, Depth> = Default::default();
    let mut found: Vec<Pointing> = Vec::new();
    let camera = Point3::from(o.camera.pose().translation.vector);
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
        let Some(p) = keyframe_pointing(o, d, &index, rules) else {
            continue;
        };
        let found_wrong = plausible::check(&p, wrist_point(o, d, k, &index), &camera);
        let at = format!("t = {:.3} s", frames[k].time);
        if found_wrong.iter().any(plausible::Implausible::tip) {
            for f in &found_wrong {
                flags.push(format!("{at}: {f}; the keyframe is dropped"));
            }
            continue;
        }
        match (found_wrong.first(), plausible::along_sight(&p)) {
            (Some(f), Some(fallback)) => {
                flags.push(format!(
                    "{at}: {f}; the eye's line through the fingertip is used"
                ));
                found.push(fallback);
            }
            _ => found.push(p),
        }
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

/// The wrist of keyframe `k` in the world, when its landmark is seen on the hand: within a
/// few finger lengths of the knuckle in the image, with depth there.
fn wrist_point(o: &Observation, d: &Depth, k: usize, index: &[[f64; 2]; 4]) -> Option<Point3<f64>> {
    let (w, h) = (o.camera.width as f64, o.camera.height as f64);
    let hand = o.hands[k].best_hand()?;
    let (u, v) = (hand.landmarks[0][0] * w, hand.landmarks[0][1] * h);
    let px = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let finger = px(index[0], index[3]);
    if px([u, v], index[0]) > 4.0 * finger {
        return None;
    }
    let z = median_depth(&|x, y| d.at(x, y), d.width, d.height, u, v, 2)?;
    Some(o.camera.back_project(u, v, z))
}

/// The pointing of every hold of the landmark stream, in order (a hold is a run of
/// keyframes; see [`holds`]), and what the self-check flagged. Holds whose keyframes all lack
/// depth at the finger, or are all implausible, are left out. `NoGesture` says why none could
/// be read.
pub fn pointings(o: &Observation, depth: &Depth, rules: &KeyframeRules) -> Result<Reading> {
    let (w, h) = (o.camera.width as f64, o.camera.height as f64);
    let frames: Vec<FingerFrame> = o
        .hands
        .iter()
        .map(|f| {
            let hand = f.best_hand();
            FingerFrame {
                time: f.timestamp,
                index: hand
                    .map(|hd| INDEX.map(|k| [hd.landmarks[k][0] * w, hd.landmarks[k][1] * h])),
            }
        })
        .collect();
    let rules = &rules.for_stream(&frames);
    let keys = keyframes(&frames, rules);
    if keys.is_empty() {
        return Err(GroundingError::NoGesture(why_no_keyframe(&frames, rules)));
    }
    let mut out = Reading::default();
    for hold in holds(&frames, &keys) {
        out.holds.extend(hold_pointing(
            o,
            depth,
            &frames,
            &hold,
            rules,
            &mut out.flags,
        )?);
    }
    if out.holds.is_empty() {
        return Err(GroundingError::NoGesture(match out.flags.first() {
            Some(f) => format!("{IMPLAUSIBLE}: {f}"),
            None => NO_DEPTH.into(),
        }));
    }
    Ok(out)
}

/// Why a gesture is unread when every keyframe's fingertip failed the self-check.
const IMPLAUSIBLE: &str = "every keyframe's fingertip is implausible";

/// Why a gesture is unread when its keyframes have no depth at the finger.
const NO_DEPTH: &str = "every keyframe has invalid depth at the index finger";

/// The kind of reason a gesture went unread, for counting: `no keyframe`, `no depth at the
/// finger`, or `other` (fewer holds than pointed references, say).
pub fn unread_kind(why: &str) -> &'static str {
    if why.starts_with(NO_KEYFRAME) {
        "no keyframe"
    } else if why == NO_DEPTH {
        "no depth at the finger"
    } else if why.starts_with(IMPLAUSIBLE) {
        "implausible fingertip"
    } else {
        "other"
    }
}

/// The pointing of the last hold with a usable keyframe.
pub fn pointing(o: &Observation, depth: &Depth, rules: &KeyframeRules) -> Result<Pointing> {
    let mut all = pointings(o, depth, rules)?.holds;
    all.pop()
        .ok_or_else(|| GroundingError::NoGesture("no usable hold".into()))
}
