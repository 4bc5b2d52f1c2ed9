//! Uniform samples of a box of joint limits, eight at a time: eight independent xoshiro128+
//! generators, one per SIMD lane. A scalar generator and a conversion per coordinate
//! cost more than the nearest-neighbour scan of a small tree.

use rand::RngCore;
use rand::SeedableRng;
use rand_xoshiro::SplitMix64;
use wide::{f32x8, i32x8, u32x8};

/// xoshiro128+ (Blackman and Vigna) in each of eight lanes, seeded from one `u64`.
#[derive(Debug, Clone)]
pub(crate) struct LaneRng {
    s: [u32x8; 4],
}

impl LaneRng {
    /// Generators whose 32 state words come from SplitMix64 on `seed` (never all zero).
    pub fn new(seed: u64) -> LaneRng {
        let mut mix = SplitMix64::seed_from_u64(seed);
        let mut word = || std::array::from_fn::<u32, 8, _>(|_| mix.next_u32() | 1);
        LaneRng {
            s: [
                u32x8::new(word()),
                u32x8::new(word()),
                u32x8::new(word()),
                u32x8::new(word()),
            ],
        }
    }

    /// One draw per lane, uniform in [0, 1) on a grid of 2^-24 (the upper 24 bits, which
    /// are xoshiro128+'s strong ones).
    #[inline]
    pub fn unit(&mut self) -> f32x8 {
        let [s0, s1, s2, s3] = &mut self.s;
        let out = *s0 + *s3;
        let t = *s1 << 9;
        *s2 ^= *s0;
        *s3 ^= *s1;
        *s1 ^= *s2;
        *s0 ^= *s3;
        *s2 ^= t;
        *s3 = (*s3 << 11) | (*s3 >> 21);
        let top: i32x8 = bytemuck::cast(out >> 8);
        top.round_float() * f32x8::splat(1.0 / 16_777_216.0)
    }
}

/// Eight samples at a time of the box of a group's joint limits.
#[derive(Debug, Clone)]
pub(crate) struct BoxSampler {
    rng: LaneRng,
    /// Per coordinate, the lower limit and the width in every lane.
    lo: Vec<f32x8>,
    span: Vec<f32x8>,
    limits: Vec<(f64, f64)>,
}

impl BoxSampler {
    /// A sampler of the box `limits` (lower, upper per coordinate), seeded with `seed`.
    pub fn new(limits: &[(f64, f64)], seed: u64) -> BoxSampler {
        BoxSampler {
            rng: LaneRng::new(seed),
            lo: limits.iter().map(|l| f32x8::splat(l.0 as f32)).collect(),
            span: limits
                .iter()
                .map(|l| f32x8::splat((l.1 - l.0) as f32))
                .collect(),
            limits: limits.to_vec(),
        }
    }

    /// Eight new samples: `coords[d]` is coordinate `d` of each.
    pub fn draw(&mut self, coords: &mut [f32x8]) {
        for ((c, lo), span) in coords.iter_mut().zip(&self.lo).zip(&self.span) {
            *c = self.rng.unit().mul_add(*span, *lo);
        }
    }

    /// Sample `l` of `coords` in f64, within the limits (f32 rounding can put a
    /// coordinate a hair outside).
    pub fn lane(&self, coords: &[f32x8], l: usize, out: &mut [f64]) {
        for ((o, c), (lo, hi)) in out.iter_mut().zip(coords).zip(&self.limits) {
            *o = f64::from(c.as_array_ref()[l]).clamp(*lo, *hi);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{BoxSampler, LaneRng};

    /// Draws lie in [0, 1), fill it evenly in every lane, differ between lanes, and repeat
    /// for a seed.
    #[test]
    fn draws_are_uniform_per_lane_and_repeat_for_a_seed() {
        let mut rng = LaneRng::new(7);
        let mut bins = [[0u32; 10]; 8];
        let draws: Vec<[f32; 8]> = (0..20_000).map(|_| rng.unit().to_array()).collect();
        for d in &draws {
            for (l, x) in d.iter().enumerate() {
                assert!((0.0..1.0).contains(x), "{x}");
                bins[l][(x * 10.0) as usize] += 1;
            }
            assert!(d.iter().any(|x| *x != d[0]), "lanes differ");
        }
        for lane in bins {
            for count in lane {
                assert!((1800..2200).contains(&count), "{lane:?}");
            }
        }
        let mut again = LaneRng::new(7);
        assert!(draws.iter().all(|d| *d == again.unit().to_array()));
        let mut other = LaneRng::new(8);
        assert_ne!(draws[0], other.unit().to_array());
    }

    /// Samples of a box stay inside it, the limits included, in f64.
    #[test]
    fn box_samples_stay_within_the_limits() {
        let limits = [
            (-1.2217304763960306, 1.5184364492350666),
            (0.0, 0.386),
            (-3.0, 3.0),
        ];
        let mut sampler = BoxSampler::new(&limits, 3);
        let mut coords = vec![wide::f32x8::ZERO; 3];
        let mut q = [0.0; 3];
        for _ in 0..5_000 {
            sampler.draw(&mut coords);
            for l in 0..8 {
                sampler.lane(&coords, l, &mut q);
                for (x, (lo, hi)) in q.iter().zip(&limits) {
                    assert!(lo <= x && x <= hi, "{x} outside [{lo}, {hi}]");
                }
            }
        }
    }
}
