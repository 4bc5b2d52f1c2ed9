//! Pointing keyframes from MediaPipe-style hand landmark streams (the method's System
//! Integration rules), back-projection of the index finger, and the fitted direction.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Unit, Vector3};

/// Index-finger landmarks (MediaPipe Hands numbering): MCP, PIP, DIP, tip.
pub const INDEX: [usize; 4] = [5, 6, 7, 8];

/// The rules, with the method's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeyframeRules {
    /// Shortest projected segment between consecutive index landmarks (px).
    pub min_segment_px: f64,
    /// Least cosine between adjacent segments.
    pub min_cosine: f64,
    /// Fastest fingertip speed (px/s) for a finger [`REFERENCE_FINGER_PX`] long in the
    /// image; a longer finger (a hand nearer the camera) is allowed proportionally more, and
    /// every finger what landmark noise alone makes of the speed.
    pub max_speed_px: f64,
    /// Consecutive slow observations needed.
    pub stable_frames: usize,
    /// A gap longer than this resets continuity (s).
    pub max_gap_s: f64,
    /// Pixel noise of detected landmarks, which bounds how well the direction is known; the
    /// least assumed (a stream that shows more is read with what it shows).
    pub landmark_noise_px: f64,
    /// The landmark noise the stream itself shows (px), zero until measured (see
    /// [`KeyframeRules::for_stream`]): the straightness and speed rules allow for it.
    #[serde(default)]
    pub stream_noise_px: f64,
}

/// The index finger's length in the image (px) the speed rule's `max_speed_px` is for: a
/// 9 cm finger about 2 m from a 640x480 camera.
pub const REFERENCE_FINGER_PX: f64 = 25.0;

impl KeyframeRules {
    /// The rules with the landmark noise the stream shows, when more than assumed: the
    /// median absolute second difference of the index landmarks between consecutive frames
    /// (white noise of σ px gives second differences of σ√6; a smooth motion at 30 Hz adds
    /// little), over frames no further apart than `max_gap_s`.
    pub fn for_stream(&self, frames: &[FingerFrame]) -> KeyframeRules {
        let mut d2: Vec<f64> = Vec::new();
        for w in frames.windows(3) {
            let (Some(a), Some(b), Some(c)) = (w[0].index, w[1].index, w[2].index) else {
                continue;
            };
            let (dt1, dt2) = (w[1].time - w[0].time, w[2].time - w[1].time);
            if dt1 <= 0.0
                || dt2 <= 0.0
                || dt1.max(dt2) > self.max_gap_s
                || (dt1 - dt2).abs() > 0.25 * dt1
            {
                continue;
            }
            for k in 0..4 {
                for axis in 0..2 {
                    d2.push((a[k][axis] - 2.0 * b[k][axis] + c[k][axis]).abs());
                }
            }
        }
        if d2.len() < 40 {
            return *self;
        }
        d2.sort_by(f64::total_cmp);
        let median = d2[d2.len() / 2];
        // For a normal law, median |x| = 0.6745 sd.
        let sigma = median / (0.6745 * 6f64.sqrt());
        KeyframeRules {
            landmark_noise_px: self.landmark_noise_px.max(sigma),
            stream_noise_px: sigma,
            ..*self
        }
    }

    /// The fastest fingertip speed (px/s) allowed to a finger `finger_px` long between frames
    /// `dt` apart: the rule's, scaled up for a finger longer than the reference, or the 95%
    /// bound of the speed the stream's landmark noise alone makes (`2.45 √2 σ / dt`), if more.
    pub fn speed_limit(&self, finger_px: f64, dt: f64) -> f64 {
        let scale = (finger_px / REFERENCE_FINGER_PX).max(1.0);
        let jitter = 2.45 * 2f64.sqrt() * self.stream_noise_px / dt.max(1e-6);
        (self.max_speed_px * scale).max(jitter)
    }
}

impl Default for KeyframeRules {
    fn default() -> Self {
        KeyframeRules {
            min_segment_px: 2.0,
            min_cosine: 0.75,
            max_speed_px: 80.0,
            stable_frames: 3,
            max_gap_s: 0.5,
            landmark_noise_px: 1.0,
            stream_noise_px: 0.0,
        }
    }
}

/// One frame: its time and, if a hand was detected, the index landmarks in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerFrame {
    /// Seconds.
    pub time: f64,
    /// Landmarks 5-8 in pixels, or `None` for no (valid) detection.
    pub index: Option<[[f64; 2]; 4]>,
}

/// Whether the index finger is extended straight: segments long enough, directions aligned.
///
/// The bend between adjacent segments may exceed the rule's (`acos(min_cosine)`) by what
/// landmark noise alone makes of it: a segment of `l` px between landmarks with noise `σ` px
/// has a direction uncertain by `√2 σ / l` rad, so the bend is allowed two standard deviations
/// of the difference more (never beyond a right angle). A short distal segment under a few
/// pixels of detector noise is then not read as a bent finger; the direction's covariance
/// still says how little it tells.
pub fn finger_straight(index: &[[f64; 2]; 4], rules: &KeyframeRules) -> bool {
    let seg: Vec<[f64; 2]> = index
        .windows(2)
        .map(|w| [w[1][0] - w[0][0], w[1][1] - w[0][1]])
        .collect();
    let len = |s: &[f64; 2]| s[0].hypot(s[1]);
    if seg.iter().any(|s| len(s) < rules.min_segment_px) {
        return false;
    }
    let rule = rules.min_cosine.clamp(-1.0, 1.0).acos();
    let var = |l: f64| 2.0 * (rules.stream_noise_px / l).powi(2);
    seg.windows(2).all(|w| {
        let (a, b) = (len(&w[0]), len(&w[1]));
        let cos = (w[0][0] * w[1][0] + w[0][1] * w[1][1]) / (a * b);
        let allowed = (rule + 2.0 * (var(a) + var(b)).sqrt()).min(std::f64::consts::FRAC_PI_2);
        cos.clamp(-1.0, 1.0).acos() <= allowed.max(rule)
    })
}

/// What the keyframe rules see in one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Seen {
    /// No (valid) hand.
    NoHand,
    /// The finger is not straight (or too short in the image).
    Bent,
    /// Straight, the first of a run: no speed yet.
    First,
    /// Straight, the fingertip faster than the rule allows.
    Fast,
    /// Straight and slow.
    Slow,
}

/// The rules' verdict on every frame. Continuity resets on an invalid frame or a gap longer
/// than `max_gap_s`. Straightness is judged on the finger averaged over the frame and the
/// ones just before it (up to `stable_frames` in all, within `max_gap_s` of each other): a
/// steady finger stays where it is, and the mean takes the detector's jitter down by the
/// square root of the count.
fn seen(frames: &[FingerFrame], rules: &KeyframeRules) -> Vec<Seen> {
    let mut prev: Option<(f64, [f64; 2])> = None;
    let mut recent: std::collections::VecDeque<(f64, [[f64; 2]; 4])> = Default::default();
    frames
        .iter()
        .map(|f| {
            let Some(index) = f.index else {
                prev = None;
                recent.clear();
                return Seen::NoHand;
            };
            if recent
                .back()
                .is_some_and(|(t, _)| f.time - t > rules.max_gap_s)
            {
                recent.clear();
            }
            recent.push_back((f.time, index));
            while recent.len() > rules.stable_frames.max(1) {
                recent.pop_front();
            }
            let n = recent.len() as f64;
            let mut mean = [[0.0; 2]; 4];
            for (_, ix) in &recent {
                for (m, l) in mean.iter_mut().zip(ix) {
                    m[0] += l[0] / n;
                    m[1] += l[1] / n;
                }
            }
            let averaged = KeyframeRules {
                stream_noise_px: rules.stream_noise_px / n.sqrt(),
                ..*rules
            };
            if !finger_straight(&mean, &averaged) {
                prev = None;
                return Seen::Bent;
            }
            let tip = index[3];
            let finger = (tip[0] - index[0][0]).hypot(tip[1] - index[0][1]);
            let v = match prev {
                Some((t, p)) if f.time - t <= rules.max_gap_s && f.time > t => {
                    let speed = (tip[0] - p[0]).hypot(tip[1] - p[1]) / (f.time - t);
                    if speed <= rules.speed_limit(finger, f.time - t) {
                        Seen::Slow
                    } else {
                        Seen::Fast
                    }
                }
                _ => Seen::First,
            };
            prev = Some((f.time, tip));
            v
        })
        .collect()
}

/// Indices of keyframes: frames whose finger is straight and whose fingertip has moved at
/// most `max_speed_px` per second over `stable_frames` consecutive valid observations.
/// Continuity resets on an invalid frame or a gap longer than `max_gap_s`.
pub fn keyframes(frames: &[FingerFrame], rules: &KeyframeRules) -> Vec<usize> {
    let mut out = Vec::new();
    let mut run = 0usize; // consecutive slow, straight observations
    for (i, v) in seen(frames, rules).into_iter().enumerate() {
        run = match v {
            Seen::NoHand | Seen::Bent => 0,
            Seen::First | Seen::Fast => 1,
            Seen::Slow => run + 1,
        };
        // `run` counts observations; the speed is defined from the second one on.
        if run > rules.stable_frames {
            out.push(i);
        }
    }
    out
}

/// How the reason that no keyframe formed begins (see [`why_no_keyframe`]).
pub const NO_KEYFRAME: &str = "none of";

/// Why no frame of the stream is a keyframe: how many frames each rule turned away (no
/// hand; finger not straight; fingertip too fast; in a slow run too short to count).
pub fn why_no_keyframe(frames: &[FingerFrame], rules: &KeyframeRules) -> String {
    let v = seen(frames, rules);
    let count = |k: &[Seen]| v.iter().filter(|s| k.contains(s)).count();
    format!(
        "{NO_KEYFRAME} {} frames shows a steady, straight index finger: {} without a hand, {} with \
         the finger bent or foreshortened (a segment under {} px or a cosine under {}, with \
         {:.1} px of landmark noise), {} with the fingertip faster than {} px/s (for a {} px \
         finger) and than the noise makes, {} in slow runs shorter than {} frames",
        frames.len(),
        count(&[Seen::NoHand]),
        count(&[Seen::Bent]),
        rules.min_segment_px,
        rules.min_cosine,
        rules.stream_noise_px,
        count(&[Seen::Fast]),
        rules.max_speed_px,
        REFERENCE_FINGER_PX,
        count(&[Seen::First, Seen::Slow]),
        rules.stable_frames + 1
    )
}

/// Keyframes further apart than this (s) belong to different holds.
pub const HOLD_GAP_S: f64 = 0.25;
/// A keyframe whose fingertip lies further than this (px) from the mean of the hold so far
/// starts a new hold: moving from one target to a nearby one can be slow enough for every
/// frame between to pass the speed rule, but the fingertip travels.
pub const HOLD_SHIFT_PX: f64 = 5.0;

/// The keyframes grouped into holds: a person who points at two things holds still twice.
/// A hold ends at a gap longer than [`HOLD_GAP_S`] or when the fingertip has moved more than
/// [`HOLD_SHIFT_PX`] from where the hold has been. Holds of a single keyframe (passing
/// through) are dropped when longer ones exist.
pub fn holds(frames: &[FingerFrame], keys: &[usize]) -> Vec<Vec<usize>> {
    let tip = |k: usize| frames[k].index.map(|ix| ix[3]);
    let mut out: Vec<Vec<usize>> = Vec::new();
    for &k in keys {
        let Some(t) = tip(k) else { continue };
        let joins = out.last().is_some_and(|run| {
            let last = run[run.len() - 1];
            let tips: Vec<[f64; 2]> = run.iter().filter_map(|&j| tip(j)).collect();
            let n = tips.len().max(1) as f64;
            let mean = tips
                .iter()
                .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
            frames[k].time - frames[last].time <= HOLD_GAP_S
                && (t[0] - mean[0]).hypot(t[1] - mean[1]) <= HOLD_SHIFT_PX
        });
        match out.last_mut() {
            Some(run) if joins => run.push(k),
            _ => out.push(vec![k]),
        }
    }
    if out.iter().any(|h| h.len() > 1) {
        out.retain(|h| h.len() > 1);
    }
    out
}

/// The median of the valid (finite, positive) depths in the `(2k+1)²` window around `(u, v)`.
pub fn median_depth(
    depth: &dyn Fn(usize, usize) -> f64,
    width: usize,
    height: usize,
    u: f64,
    v: f64,
    k: usize,
) -> Option<f64> {
    let (cu, cv) = (u.floor() as i64, v.floor() as i64);
    let mut vals: Vec<f64> = Vec::new();
    for dv in -(k as i64)..=k as i64 {
        for du in -(k as i64)..=k as i64 {
            let (x, y) = (cu + du, cv + dv);
            if x >= 0 && y >= 0 && (x as usize) < width && (y as usize) < height {
                let d = depth(x as usize, y as usize);
                if d.is_finite() && d > 0.0 {
                    vals.push(d);
                }
            }
        }
    }
    if vals.is_empty() {
        return None;
    }
    vals.sort_by(f64::total_cmp);
    let n = vals.len();
    Some(if n % 2 == 1 {
        vals[n / 2]
    } else {
        0.5 * (vals[n / 2 - 1] + vals[n / 2])
    })
}

/// The direction of a line fitted to points ordered base to tip (principal axis, oriented
/// toward the last point), and the covariance of that direction estimate from the fit's
/// residuals: the spread across the axis over the squared extent along it.
pub fn fit_direction(points: &[Point3<f64>]) -> Option<(Unit<Vector3<f64>>, Matrix3<f64>)> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let scatter = points.iter().fold(Matrix3::zeros(), |a, p| {
        let d = p.coords - c;
        a + d * d.transpose()
    });
    let eig = SymmetricEigen::new(scatter);
    let k = eig.eigenvalues.imax();
    let mut axis = eig.eigenvectors.column(k).into_owned();
    if axis.dot(&(points[points.len() - 1] - points[0])) < 0.0 {
        axis = -axis;
    }
    let along = eig.eigenvalues[k].max(1e-12);
    let across = (eig.eigenvalues.sum() - eig.eigenvalues[k]).max(0.0);
    // Residual variance per transverse direction over the extent: the slope's variance.
    let dof = (points.len() as f64 - 2.0).max(1.0);
    let var = across / (2.0 * dof) / along;
    let proj = Matrix3::identity() - axis * axis.transpose();
    Some((Unit::new_normalize(axis), proj * var))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(time: f64, tip: [f64; 2]) -> FingerFrame {
        let index = [0.0, 1.0, 2.0, 3.0].map(|k| [tip[0] - 12.0 + 4.0 * k, tip[1]]);
        FingerFrame {
            time,
            index: Some(index),
        }
    }

    #[test]
    fn a_steady_run_is_one_hold_and_a_move_or_a_gap_starts_another() {
        let mut frames: Vec<FingerFrame> = (0..8)
            .map(|i| frame(i as f64 / 30.0, [100.0, 50.0 + 0.3 * (i % 2) as f64]))
            .collect();
        // The fingertip travels 20 px slowly enough for every frame to be a keyframe.
        frames
            .extend((8..16).map(|i| frame(i as f64 / 30.0, [100.0 + 2.5 * (i - 7) as f64, 50.0])));
        frames.extend((16..24).map(|i| frame(i as f64 / 30.0, [120.0, 50.0])));
        // A gap, then the same place again.
        frames.extend((24..30).map(|i| frame(1.5 + i as f64 / 30.0, [120.0, 50.0])));
        let keys: Vec<usize> = (0..frames.len()).collect();
        let h = holds(&frames, &keys);
        assert_eq!(h.first().map(|r| r[0]), Some(0));
        assert!(h.len() >= 3, "{h:?}");
        assert!(
            h.iter().all(|r| r.len() > 1),
            "single passing frames dropped: {h:?}"
        );
        assert_eq!(
            h.last().map(|r| r[0]),
            Some(24),
            "the gap starts a hold: {h:?}"
        );
    }
}
