//! Segment checks: the points of a straight segment's grid, eight at a time through the
//! lane pass, the first batch raked over the whole segment; and which part of the grid a
//! check visits, so a coarse pass and a fine one can split one grid.

use super::{Checker, lanes};

/// Which points of a segment's grid (`i / n` for `i` in `1..=n`) a check visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GridPoints {
    /// Every point.
    All,
    /// Every `m`-th point and the end: a grid `m` times coarser, nested in the fine one.
    EveryNth(usize),
    /// The points `EveryNth(m)` leaves out.
    OthersThanEveryNth(usize),
}

impl GridPoints {
    /// How many points of a grid of `n` steps are visited.
    fn count(self, n: usize) -> usize {
        match self {
            GridPoints::All => n,
            GridPoints::EveryNth(m) => n / m.max(1) + usize::from(n % m.max(1) != 0),
            GridPoints::OthersThanEveryNth(m) => n - GridPoints::EveryNth(m).count(n),
        }
    }

    /// The grid index of the `p`-th visited point (from 0), in order along the segment.
    fn index(self, p: usize, n: usize) -> usize {
        match self {
            GridPoints::All => p + 1,
            GridPoints::EveryNth(m) => ((p + 1) * m.max(1)).min(n),
            // The points between multiples of `m`, `m - 1` of them per stretch (none is
            // left when `m` is 1).
            GridPoints::OthersThanEveryNth(m) => {
                let m = m.max(2);
                p / (m - 1) * m + p % (m - 1) + 1
            }
        }
    }
}

impl Checker {
    /// Whether the straight segment from `a` to `b` is valid, checked at `resolution` (the
    /// largest joint step between checks), eight evenly spread points first so collisions
    /// show early. `a` is assumed valid; `b` is checked. Configurations go through the sphere
    /// pass eight at a time; those it cannot prove free, through the
    /// scalar pass and the exact queries.
    pub fn segment_valid(&mut self, a: &[f64], b: &[f64], resolution: f64) -> bool {
        self.segment_points_valid(a, b, resolution, GridPoints::All)
    }

    /// Whether `points` of the segment's grid at `resolution` are valid (the grid of
    /// [`Checker::segment_valid`]). Checking every `m`-th point first and the others later
    /// checks the same grid in two passes: see [`GridPoints`].
    pub fn segment_points_valid(
        &mut self,
        a: &[f64],
        b: &[f64],
        resolution: f64,
        points: GridPoints,
    ) -> bool {
        if self.static_contact.is_some() || !self.within_limits(b) {
            return false;
        }
        // A plain comparison, not `f64::max`: its NaN handling is a serial chain of fix-ups,
        // and the coordinates are finite (within limits).
        let span = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, |m, d| if d > m { d } else { m });
        let n = (span / resolution).ceil().max(1.0) as usize;
        // The first batch rakes the whole segment, the end included, at eight evenly
        // spaced points: most extensions fail, and a collision anywhere along the
        // segment then costs one batch. The rest go in order, so each later batch spans a
        // short stretch and its bodies' boxes miss most obstacles.
        let k = points.count(n);
        let (rake, spread) = rake(k);
        let rake = &rake[..spread];
        let order = rake
            .iter()
            .copied()
            .chain((0..k).filter(|p| !rake.contains(p)))
            .map(|p| points.index(p, n));
        self.grid_valid(a, b, n, order)
    }

    /// Whether the points `i / n` of the segment, for `i` from `order`, are valid, checked
    /// a batch at a time in that order.
    fn grid_valid(
        &mut self,
        a: &[f64],
        b: &[f64],
        n: usize,
        mut order: impl Iterator<Item = usize>,
    ) -> bool {
        let mut vars = std::mem::take(&mut self.segment_lanes);
        let mut q = std::mem::take(&mut self.segment);
        let mut valid = true;
        // Points are made a batch at a time, straight into lanes: most segments fail in
        // the first batch.
        loop {
            // Grid indices, and in f32 for the lanes (exact below 2^24 points, and within
            // the padding beyond).
            let (mut grid, mut index) = ([0usize; lanes::LANES], [0.0f32; lanes::LANES]);
            let mut used = 0;
            for i in order.by_ref().take(lanes::LANES) {
                (grid[used], index[used]) = (i, i as f32);
                used += 1;
            }
            if used == 0 {
                break;
            }
            // Unused lanes repeat the last point.
            for l in used..lanes::LANES {
                index[l] = index[used - 1];
            }
            // The lanes interpolate in f32, one multiply-add per variable, with fractions
            // from one vector division: within about 1e-6 rad of the f64 points the scalar
            // pass checks, which moves a body far less than the lane pass's padding.
            let t32 = wide::f32x8::new(index) / wide::f32x8::splat(n as f32);
            vars.clear();
            vars.extend(a.iter().zip(b).map(|(x, y)| {
                t32.mul_add(
                    wide::f32x8::splat((y - x) as f32),
                    wide::f32x8::splat(*x as f32),
                )
            }));
            let (maybe, proved) = self.lanes_to_check(&vars);
            let in_use = (1 << used) - 1;
            if proved & in_use != 0 {
                self.stats.inner_contacts += 1;
                valid = false;
                break;
            }
            let maybe = maybe & in_use;
            // Lanes proved free count here; the others count in `moving_collide`.
            self.stats.configurations += (used - maybe.count_ones() as usize) as u64;
            // With no proof the pass ran to the end: a lane need only be checked against
            // its suspects.
            let complete = proved == 0;
            let suspects = std::mem::take(&mut self.lanes.suspects);
            let mut bits = maybe;
            while bits != 0 {
                let l = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                q.clear();
                let t = grid[l] as f64 / n as f64;
                q.extend(a.iter().zip(b).map(|(x, y)| lerp(*x, *y, t)));
                if self.moving_collide(&q, complete.then_some((&suspects[..], l))) {
                    valid = false;
                    break;
                }
            }
            self.lanes.suspects = suspects;
            if !valid {
                break;
            }
        }
        (self.segment, self.segment_lanes) = (q, vars);
        valid
    }
}

/// The first batch of a segment with `k` points to visit, and how many it holds: the
/// points `ceil(k j / 8) - 1` for `j` from 8 down to 1 (the segment's end first, then evenly
/// spread), or all of them, last first, when there are no more than eight.
fn rake(k: usize) -> ([usize; lanes::LANES], usize) {
    let spread = k.min(lanes::LANES);
    let rake = std::array::from_fn(|j| {
        if k >= lanes::LANES {
            (k * (lanes::LANES - j)).div_ceil(lanes::LANES) - 1
        } else {
            k.saturating_sub(j + 1)
        }
    });
    (rake, spread)
}

/// The grid point a fraction `t` of the way from `x` to `y`, as the scalar pass checks it.
#[inline(always)]
fn lerp(x: f64, y: f64, t: f64) -> f64 {
    x + (y - x) * t
}

#[cfg(test)]
mod tests {
    use super::GridPoints;

    /// The rake is eight distinct points spread evenly from the end, the end first, or
    /// every point when there are no more than eight.
    #[test]
    fn the_rake_spreads_eight_distinct_points_from_the_end() {
        for k in 0..300 {
            let (rake, spread) = super::rake(k);
            let rake = &rake[..spread];
            assert_eq!(spread, k.min(8), "k {k}");
            if k > 0 {
                assert_eq!(rake[0], k - 1, "k {k}: the end first");
            }
            assert!(rake.windows(2).all(|w| w[0] > w[1]), "k {k}: {rake:?}");
            // Gaps between raked points (and below the lowest) differ by at most one.
            if k >= 8 {
                let mut gaps: Vec<usize> = rake.windows(2).map(|w| w[0] - w[1]).collect();
                gaps.push(rake[7] + 1);
                let (lo, hi) = (gaps.iter().min().unwrap(), gaps.iter().max().unwrap());
                assert!(hi - lo <= 1, "k {k}: gaps {gaps:?}");
            }
        }
    }

    /// Counted and indexed, each part of a grid is exactly the set it names, in order
    /// along the segment; a stride's two parts split the grid.
    #[test]
    fn grid_points_enumerate_the_sets_they_name() {
        for n in 1..200 {
            for m in 1..12 {
                let list = |g: GridPoints| -> Vec<usize> {
                    (0..g.count(n)).map(|p| g.index(p, n)).collect()
                };
                let on_stride = |i: &usize| i % m == 0 || *i == n;
                let every: Vec<usize> = (1..=n).filter(on_stride).collect();
                let others: Vec<usize> = (1..=n).filter(|i| !on_stride(i)).collect();
                assert_eq!(list(GridPoints::EveryNth(m)), every, "n {n}, m {m}");
                assert_eq!(
                    list(GridPoints::OthersThanEveryNth(m)),
                    others,
                    "n {n}, m {m}"
                );
                assert_eq!(list(GridPoints::All), (1..=n).collect::<Vec<_>>());
            }
        }
    }
}
