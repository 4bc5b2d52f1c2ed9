//! A path through waypoints with circular blends at its corners (Kunz and Stilman, "Time-
//! optimal trajectory generation for path following with bounded acceleration and velocity",
//! RSS 2012, the path MoveIt's TOTG times): straight segments between the waypoints, each
//! corner cut by the arc tangent to both segments whose distance from the corner is at most
//! `deviation`. The path is parameterised by arc length `s` and is C¹: its tangent is
//! continuous, its curvature jumps where an arc meets a segment.

use nalgebra::DVector;

/// One piece of a blended path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Piece {
    /// From `start` along the unit `direction` for `length`.
    Line {
        /// Where the piece starts.
        start: Vec<f64>,
        /// Unit direction.
        direction: Vec<f64>,
        /// Arc length.
        length: f64,
    },
    /// `centre + radius (x cos θ + y sin θ)` for θ in `[0, angle]`.
    Arc {
        /// The circle's centre.
        centre: Vec<f64>,
        /// Unit vector from the centre to the arc's start.
        x: Vec<f64>,
        /// Unit tangent at the arc's start.
        y: Vec<f64>,
        /// Radius.
        radius: f64,
        /// The angle the arc turns through.
        angle: f64,
    },
}

impl Piece {
    /// Arc length of the piece.
    pub fn length(&self) -> f64 {
        match self {
            Piece::Line { length, .. } => *length,
            Piece::Arc { radius, angle, .. } => radius * angle,
        }
    }

    /// Position, tangent `dq/ds` and curvature `d²q/ds²` at `s` along the piece.
    pub fn eval(&self, s: f64) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        match self {
            Piece::Line {
                start, direction, ..
            } => {
                let d = DVector::from_column_slice(direction);
                (
                    DVector::from_column_slice(start) + &d * s,
                    d,
                    DVector::zeros(start.len()),
                )
            }
            Piece::Arc {
                centre,
                x,
                y,
                radius,
                ..
            } => {
                let (x, y) = (DVector::from_column_slice(x), DVector::from_column_slice(y));
                let th = s / radius;
                let (sn, cs) = th.sin_cos();
                let radial = &x * cs + &y * sn;
                (
                    DVector::from_column_slice(centre) + &radial * *radius,
                    &y * cs - &x * sn,
                    -radial / *radius,
                )
            }
        }
    }
}

/// A blended path: pieces in order, with where each starts along the path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BlendedPath {
    /// The pieces.
    pub pieces: Vec<Piece>,
    /// Arc length at the start of each piece.
    pub starts: Vec<f64>,
}

/// Waypoints closer than this (joint-space distance) are one: a piece shorter than a
/// micro-radian only adds an interval whose timing is rounding.
const SAME: f64 = 1e-6;

/// Corners next to a segment shorter than this (joint-space distance) are not blended: the
/// arc would be too small to save time and its timing would be rounding.
const SHORTEST: f64 = 1e-4;

/// Corners sharper than this (rad between the segments' directions, π a reversal) are not
/// blended: a reversal cannot be cut by an arc, the path stops there.
const SHARPEST: f64 = std::f64::consts::PI - 1e-6;

impl BlendedPath {
    /// The path through `waypoints`, each corner blended by an arc at most `deviation` from
    /// it and using at most half of either adjacent segment (`deviation` 0: no blends). A
    /// corner left unblended (a reversal, or no deviation allowed) is a point where the
    /// tangent turns: [`stops`](Self::stops) lists them, and a timing must come to rest there.
    pub fn new(waypoints: &[Vec<f64>], deviation: f64) -> BlendedPath {
        Self::with_deviations(waypoints, &vec![deviation; waypoints.len()])
    }

    /// [`new`](Self::new) with a deviation per waypoint (the ends' are not used).
    pub fn with_deviations(waypoints: &[Vec<f64>], deviations: &[f64]) -> BlendedPath {
        let mut pts: Vec<(DVector<f64>, f64)> = Vec::new();
        for (w, &dev) in waypoints.iter().zip(deviations) {
            let v = DVector::from_column_slice(w);
            if pts.last().is_none_or(|(p, _)| (p - &v).norm() > SAME) {
                pts.push((v, dev));
            } else if pts.len() > 1 {
                // The later of two: the path ends where its last waypoint is.
                let n = pts.len();
                pts[n - 1].0 = v;
            }
        }
        let mut pieces = Vec::new();
        if pts.len() < 2 {
            return BlendedPath {
                pieces,
                starts: Vec::new(),
            };
        }
        // Where the current segment starts (after the previous blend).
        let mut from = pts[0].0.clone();
        for i in 1..pts.len() - 1 {
            let (prev, (corner, dev), next) = (&pts[i - 1].0, &pts[i], &pts[i + 1].0);
            let (d1, d2) = (corner - prev, next - corner);
            let (l1, l2) = (d1.norm(), d2.norm());
            let (y1, y2) = (&d1 / l1, &d2 / l2);
            let angle = y1.dot(&y2).clamp(-1.0, 1.0).acos();
            let half = angle / 2.0;
            // The distance from the corner where the arc leaves each segment.
            let reach = if *dev > 0.0 && angle > 1e-9 && angle < SHARPEST && l1.min(l2) > SHORTEST {
                (l1 / 2.0)
                    .min(l2 / 2.0)
                    .min(dev * half.sin() / (1.0 - half.cos()))
            } else {
                0.0
            };
            let radius = if reach > 0.0 { reach / half.tan() } else { 0.0 };
            if radius <= 1e-12 || !radius.is_finite() {
                // Collinear (nothing to cut) or unblended: the segment runs to the corner.
                push_line(&mut pieces, &from, corner);
                from = corner.clone();
                continue;
            }
            let enter = corner - &y1 * reach;
            push_line(&mut pieces, &from, &enter);
            let towards = &y2 - &y1;
            let centre = corner + towards.normalize() * (radius / half.cos());
            let x = (&enter - &centre) / radius;
            pieces.push(Piece::Arc {
                centre: centre.as_slice().to_vec(),
                x: x.as_slice().to_vec(),
                y: y1.as_slice().to_vec(),
                radius,
                angle,
            });
            from = corner + &y2 * reach;
        }
        push_line(&mut pieces, &from, &pts[pts.len() - 1].0);
        let mut starts = Vec::with_capacity(pieces.len());
        let mut s = 0.0;
        for p in &pieces {
            starts.push(s);
            s += p.length();
        }
        BlendedPath { pieces, starts }
    }

    /// Total arc length.
    pub fn length(&self) -> f64 {
        self.pieces
            .last()
            .map_or(0.0, |p| self.starts[self.starts.len() - 1] + p.length())
    }

    /// The piece `s` lies on (the later one at a boundary unless `left`), and `s` within it.
    fn locate(&self, s: f64, left: bool) -> (usize, f64) {
        let k = if left {
            self.starts.partition_point(|&a| a < s)
        } else {
            self.starts.partition_point(|&a| a <= s)
        };
        let k = k.saturating_sub(1).min(self.pieces.len() - 1);
        (k, (s - self.starts[k]).clamp(0.0, self.pieces[k].length()))
    }

    /// Position, tangent and curvature at `s` (on the piece after `s` at a boundary, or
    /// before it when `left`).
    pub fn eval(&self, s: f64, left: bool) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        let (k, local) = self.locate(s, left);
        self.pieces[k].eval(local)
    }

    /// The tangent and curvature at `s` into `d` and `c` ([`eval`](Self::eval) without
    /// the position, and without allocating: the timing reads them at every grid point).
    pub fn derivatives(&self, s: f64, left: bool, d: &mut [f64], c: &mut [f64]) {
        let (k, local) = self.locate(s, left);
        match &self.pieces[k] {
            Piece::Line { direction, .. } => {
                d.copy_from_slice(direction);
                c.fill(0.0);
            }
            Piece::Arc { x, y, radius, .. } => {
                let (sn, cs) = (local / radius).sin_cos();
                for j in 0..d.len() {
                    d[j] = y[j] * cs - x[j] * sn;
                    c[j] = -(x[j] * cs + y[j] * sn) / radius;
                }
            }
        }
    }

    /// Where the tangent turns without a blend (the path must come to rest there).
    pub fn stops(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for (k, w) in self.pieces.windows(2).enumerate() {
            let (_, t1, _) = w[0].eval(w[0].length());
            let (_, t2, _) = w[1].eval(0.0);
            if (t1 - t2).norm() > 1e-6 {
                out.push(self.starts[k + 1]);
            }
        }
        out
    }

    /// The arc length where each piece starts and the path's end: where curvature jumps.
    pub fn boundaries(&self) -> Vec<f64> {
        let mut out = self.starts.clone();
        out.push(self.length());
        out
    }
}

fn push_line(pieces: &mut Vec<Piece>, from: &DVector<f64>, to: &DVector<f64>) {
    let d = to - from;
    let length = d.norm();
    if length > SAME {
        pieces.push(Piece::Line {
            start: from.as_slice().to_vec(),
            direction: (d / length).as_slice().to_vec(),
            length,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist_to_polyline(p: &DVector<f64>, w: &[Vec<f64>]) -> f64 {
        w.windows(2)
            .map(|s| {
                let (a, b) = (
                    DVector::from_column_slice(&s[0]),
                    DVector::from_column_slice(&s[1]),
                );
                let d = &b - &a;
                let t = ((p - &a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                (p - (&a + d * t)).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The blended path is continuous with a continuous tangent, ends at the waypoints' ends,
    /// and stays within the deviation of the polyline.
    #[test]
    fn blends_are_tangent_and_within_the_deviation() {
        let w = vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![1.0, 1.0, 0.5],
            vec![0.2, 1.1, 0.5],
            vec![0.2, 1.1, 0.5],
            vec![0.0, 0.0, 0.0],
        ];
        let dev = 0.05;
        let p = BlendedPath::new(&w, dev);
        assert!(p.pieces.iter().any(|x| matches!(x, Piece::Arc { .. })));
        assert!(p.stops().is_empty());
        let (start, _, _) = p.eval(0.0, false);
        let (end, _, _) = p.eval(p.length(), true);
        assert!((start - DVector::from_column_slice(&w[0])).norm() < 1e-12);
        assert!((end - DVector::from_column_slice(&w[5])).norm() < 1e-12);
        for b in p.boundaries() {
            let (ql, tl, _) = p.eval(b, true);
            let (qr, tr, _) = p.eval(b, false);
            assert!((ql - qr).norm() < 1e-9 && (tl - tr).norm() < 1e-9);
        }
        let n = 2000;
        for k in 0..=n {
            let (q, t, _) = p.eval(p.length() * k as f64 / n as f64, false);
            assert!((t.norm() - 1.0).abs() < 1e-9);
            assert!(dist_to_polyline(&q, &w) <= dev + 1e-9);
        }
    }

    /// A reversal is not blended: the path stops there.
    #[test]
    fn a_reversal_is_a_stop() {
        let w = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.5, 0.0]];
        let p = BlendedPath::new(&w, 0.1);
        assert_eq!(p.stops(), vec![1.0]);
        assert!((p.length() - 1.5).abs() < 1e-12);
    }
}
