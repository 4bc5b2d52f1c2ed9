//! Rigid transforms of eight configurations at once (one per SIMD lane), for checking
//! the configurations of a segment together.

use parry3d::math::{Isometry, Real};
use wide::f32x8;

/// Configurations checked together.
pub(crate) const LANES: usize = 8;

/// A point per lane.
pub(crate) type LanePoint = [f32x8; 3];

/// A rigid transform per lane, as rotation-matrix columns and a translation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneFrame {
    /// `r[c][row]`: column `c` of the rotation.
    r: [[f32x8; 3]; 3],
    t: [f32x8; 3],
}

/// A constant rigid transform in the same layout.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    r: [[Real; 3]; 3],
    t: [Real; 3],
    /// Whether `r` is the identity (most URDF joint origins), so composing is a translation.
    pure_translation: bool,
}

impl Frame {
    /// The transform of an isometry.
    pub fn new(iso: &Isometry<Real>) -> Frame {
        let m = iso.rotation.to_rotation_matrix().into_inner();
        let col = |c: usize| [m[(0, c)], m[(1, c)], m[(2, c)]];
        let r = [col(0), col(1), col(2)];
        Frame {
            pure_translation: r == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            r,
            t: iso.translation.vector.into(),
        }
    }
}

impl LaneFrame {
    /// The same transform in every lane.
    pub fn splat(f: &Frame) -> LaneFrame {
        let v = |c: &[Real; 3]| [f32x8::splat(c[0]), f32x8::splat(c[1]), f32x8::splat(c[2])];
        LaneFrame {
            r: [v(&f.r[0]), v(&f.r[1]), v(&f.r[2])],
            t: v(&f.t),
        }
    }

    /// The rotation applied to a vector given per lane.
    #[inline(always)]
    fn rotate(&self, v: &[f32x8; 3]) -> [f32x8; 3] {
        let a = &self.r;
        let row = |k: usize| a[2][k].mul_add(v[2], a[1][k].mul_add(v[1], a[0][k] * v[0]));
        [row(0), row(1), row(2)]
    }

    /// The rotation applied to a constant vector.
    #[inline(always)]
    fn rotate_const(&self, v: &[Real; 3]) -> [f32x8; 3] {
        let a = &self.r;
        let (x, y, z) = (f32x8::splat(v[0]), f32x8::splat(v[1]), f32x8::splat(v[2]));
        let row = |k: usize| a[2][k].mul_add(z, a[1][k].mul_add(y, a[0][k] * x));
        [row(0), row(1), row(2)]
    }

    /// `self` followed by a rotation about the unit `axis` by angles with cosines `c` and
    /// sines `s` (Rodrigues' formula, per lane).
    #[inline]
    pub fn then_rotation(&self, axis: &[Real; 3], c: f32x8, s: f32x8) -> LaneFrame {
        let one_minus = f32x8::ONE - c;
        let (kx, ky, kz) = (
            f32x8::splat(axis[0]),
            f32x8::splat(axis[1]),
            f32x8::splat(axis[2]),
        );
        // Column j of R is c e_j + s (k x e_j) + (1 - c) k_j k.
        let (ux, uy, uz) = (one_minus * kx, one_minus * ky, one_minus * kz);
        let col0 = [c + ux * kx, s * kz + ux * ky, -s * ky + ux * kz];
        let col1 = [-s * kz + uy * kx, c + uy * ky, s * kx + uy * kz];
        let col2 = [s * ky + uz * kx, -s * kx + uz * ky, c + uz * kz];
        LaneFrame {
            r: [self.rotate(&col0), self.rotate(&col1), self.rotate(&col2)],
            t: self.t,
        }
    }

    /// A planar pose per lane: heading `yaw` (cosines, sines) at (x, y, z).
    pub fn planar(x: f32x8, y: f32x8, z: Real, c: f32x8, s: f32x8) -> LaneFrame {
        let (zero, one) = (f32x8::ZERO, f32x8::ONE);
        LaneFrame {
            r: [[c, s, zero], [-s, c, zero], [zero, zero, one]],
            t: [x, y, f32x8::splat(z)],
        }
    }

    /// `self * f`.
    #[inline(always)]
    pub fn compose(&self, f: &Frame) -> LaneFrame {
        LaneFrame {
            r: if f.pure_translation {
                self.r
            } else {
                [
                    self.rotate_const(&f.r[0]),
                    self.rotate_const(&f.r[1]),
                    self.rotate_const(&f.r[2]),
                ]
            },
            t: self.point_const(&f.t),
        }
    }

    /// `self * f` followed by a rotation about coordinate axis `K` with cosines `c` and
    /// sines `s`: a revolute joint on a coordinate axis in one pass. The axis is a
    /// constant, so the columns it mixes are fixed.
    #[inline(always)]
    pub fn compose_rotated<const K: usize>(&self, f: &Frame, c: f32x8, s: f32x8) -> LaneFrame {
        let mut out = self.compose(f);
        let (i, j) = ((K + 1) % 3, (K + 2) % 3);
        let (u, v) = (out.r[i], out.r[j]);
        out.r[i] = [0, 1, 2].map(|n| v[n].mul_add(s, u[n] * c));
        out.r[j] = [0, 1, 2].map(|n| u[n].mul_neg_add(s, v[n] * c));
        out
    }

    /// `self` followed by a translation `axis * d` (per lane).
    #[inline(always)]
    pub fn translated(mut self, axis: &[Real; 3], d: f32x8) -> LaneFrame {
        let v = self.rotate_const(axis);
        for (t, v) in self.t.iter_mut().zip(v) {
            *t = v.mul_add(d, *t);
        }
        self
    }

    /// A constant point mapped by the transform.
    #[inline]
    pub fn point_const(&self, p: &[Real; 3]) -> LanePoint {
        let (a, t) = (&self.r, &self.t);
        let (x, y, z) = (f32x8::splat(p[0]), f32x8::splat(p[1]), f32x8::splat(p[2]));
        let row = |k: usize| a[2][k].mul_add(z, a[1][k].mul_add(y, a[0][k].mul_add(x, t[k])));
        [row(0), row(1), row(2)]
    }

    /// The rigid transform `x -> m x + offset` (rows `m`) applied after `self`: the frame
    /// as seen from another one, given that frame's inverse.
    #[inline(always)]
    pub fn premultiplied(&self, m: &[[f32x8; 3]; 3], offset: &[f32x8; 3]) -> LaneFrame {
        let apply = |v: &[f32x8; 3], start: [f32x8; 3]| {
            [0, 1, 2].map(|k| {
                m[k][2].mul_add(v[2], m[k][1].mul_add(v[1], m[k][0].mul_add(v[0], start[k])))
            })
        };
        let zero = [f32x8::ZERO; 3];
        LaneFrame {
            r: [
                apply(&self.r[0], zero),
                apply(&self.r[1], zero),
                apply(&self.r[2], zero),
            ],
            t: apply(&self.t, *offset),
        }
    }

    /// A world point expressed in this frame (the inverse transform).
    #[inline]
    pub fn inverse_point(&self, p: &LanePoint) -> LanePoint {
        let d = [p[0] - self.t[0], p[1] - self.t[1], p[2] - self.t[2]];
        let dot = |c: &[f32x8; 3]| c[2].mul_add(d[2], c[1].mul_add(d[1], c[0] * d[0]));
        [dot(&self.r[0]), dot(&self.r[1]), dot(&self.r[2])]
    }
}

/// Sines and cosines per lane of angles within [-π, π] (a few units in the last place
/// beyond are fine), within 4e-7: polynomials for the half angle, which lies within
/// [-π/2, π/2] and so needs no range reduction, then the double-angle formulas. About 15
/// operations against about 35 for `f32x8::sin_cos`, which reduces any argument.
#[inline(always)]
pub(crate) fn sin_cos_within_pi(x: f32x8) -> (f32x8, f32x8) {
    // Near-minimax fits on [0, π/2] in powers of h²: sin(h) / h and cos(h), degree 4.
    const SIN: [f32; 5] = [
        1.0,
        -0.166_666_57,
        0.008_333_025,
        -0.000_198_074_27,
        2.601_916e-6,
    ];
    const COS: [f32; 5] = [
        0.999_999_94,
        -0.499_999_05,
        0.041_663_587,
        -0.001_385_371_2,
        2.315_407e-5,
    ];
    let h = x * f32x8::splat(0.5);
    let h2 = h * h;
    let poly = |c: &[f32; 5]| {
        c[..4]
            .iter()
            .rev()
            .fold(f32x8::splat(c[4]), |p, k| p.mul_add(h2, f32x8::splat(*k)))
    };
    let (s, c) = (h * poly(&SIN), poly(&COS));
    ((s + s) * c, c.mul_sub(c, s * s))
}

/// The smallest lane of `v` (lanes hold no NaN).
#[inline(always)]
pub(crate) fn lane_min(v: f32x8) -> f32 {
    fold(v.to_array(), |x, y| if x < y { x } else { y })
}

/// The largest lane of `v` (lanes hold no NaN).
#[inline(always)]
pub(crate) fn lane_max(v: f32x8) -> f32 {
    fold(v.to_array(), |x, y| if x > y { x } else { y })
}

/// A tree of plain comparisons over the lanes: three levels deep, so the compiler makes
/// a few vector min or max instructions of it (no NaN handling: the lanes are numbers).
#[inline(always)]
fn fold(v: [f32; 8], pick: impl Fn(f32, f32) -> f32) -> f32 {
    let a = [
        pick(v[0], v[4]),
        pick(v[1], v[5]),
        pick(v[2], v[6]),
        pick(v[3], v[7]),
    ];
    let b = [pick(a[0], a[2]), pick(a[1], a[3])];
    pick(b[0], b[1])
}

/// Squared distance between two points, per lane.
#[inline]
pub(crate) fn distance_squared(a: &LanePoint, b: &LanePoint) -> f32x8 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

#[cfg(test)]
impl LaneFrame {
    /// Lane `l` as an isometry.
    pub fn lane(&self, l: usize) -> Isometry<Real> {
        let m = nalgebra::Matrix3::from_fn(|row, c| self.r[c][row].as_array_ref()[l]);
        let rotation = nalgebra::UnitQuaternion::from_rotation_matrix(
            &nalgebra::Rotation3::from_matrix_unchecked(m),
        );
        let t = nalgebra::Translation3::new(
            self.t[0].as_array_ref()[l],
            self.t[1].as_array_ref()[l],
            self.t[2].as_array_ref()[l],
        );
        Isometry::from_parts(t, rotation)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The half-angle sines and cosines stay within 4e-7 of the f64 ones over [-π, π].
    #[test]
    fn sin_cos_within_pi_is_accurate_over_the_whole_range() {
        let n = 200_000;
        let mut worst = 0.0f64;
        for block in 0..=n / LANES {
            let x = f32x8::new(std::array::from_fn(|l| {
                let i = (block * LANES + l).min(n) as f64;
                (-std::f64::consts::PI + 2.0 * std::f64::consts::PI * i / n as f64) as f32
            }));
            let (s, c) = sin_cos_within_pi(x);
            for l in 0..LANES {
                let a = f64::from(x.as_array_ref()[l]);
                worst = worst
                    .max((f64::from(s.as_array_ref()[l]) - a.sin()).abs())
                    .max((f64::from(c.as_array_ref()[l]) - a.cos()).abs());
            }
        }
        assert!(worst < 4e-7, "worst error {worst}");
    }
}
