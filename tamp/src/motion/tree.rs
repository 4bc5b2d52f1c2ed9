//! A tree of the planner: its nodes, their parents and dynamic-domain radii, and the
//! nearest-neighbour queries on them: linear scans, eight nodes or eight samples per
//! instruction (the trees of one query are small).
//!
//! Random samples are drawn eight at a time per tree and scanned together, one sample per
//! lane: eight nearest neighbours for the price of one scan, and no reduction across
//! lanes. Their nearest nodes stay current as the tree grows, so each sample is answered
//! exactly as a scan at the time it is used would answer it.

use super::sampler::BoxSampler;
use crate::collision::lanes::{LANES, lane_min};
use crate::collision::{Checker, GridPoints};
use wide::{CmpEq, CmpLt, f32x8};

/// Samples drawn ahead for one tree, with the nearest node of each.
#[derive(Debug, Clone)]
struct Pending {
    /// Coordinate `d` of the eight samples.
    coords: Vec<f32x8>,
    /// Squared distance from each sample to its nearest node.
    best: f32x8,
    /// That node's index (exact in f32 below 2^24 nodes).
    best_i: f32x8,
    /// The next sample to hand out; `LANES` when none is left.
    next: usize,
}

/// Nodes, parents and dynamic-domain radii of one tree.
pub(super) struct Tree {
    dof: usize,
    nodes: Vec<f64>,
    parents: Vec<u32>,
    /// Dynamic-domain radius per node (infinite until an extension from it fails).
    pub radii: Vec<f64>,
    /// Nodes cut from the tree (an edge on their way to the root failed the fine check).
    cut: Vec<bool>,
    /// The nodes again in f32, eight to a block and coordinate-major within it
    /// (`blocks[b * dof + d]` holds coordinate `d` of nodes `8b..8b + 8`), so a single
    /// query measures eight nodes per instruction. Unused lanes are infinitely far.
    blocks: Vec<f32x8>,
    /// The nodes in f32, node-major, for the scan of eight samples at once. Cut nodes
    /// are infinitely far.
    rows: Vec<f32>,
    /// The query point in f32, reused between scans.
    query: Vec<f32>,
    pending: Pending,
}

impl Tree {
    /// An empty tree in `dof` dimensions.
    pub fn new(dof: usize) -> Tree {
        Tree {
            dof,
            nodes: Vec::new(),
            parents: Vec::new(),
            radii: Vec::new(),
            cut: Vec::new(),
            blocks: Vec::new(),
            rows: Vec::new(),
            query: Vec::new(),
            pending: Pending {
                coords: vec![f32x8::ZERO; dof],
                best: f32x8::ZERO,
                best_i: f32x8::ZERO,
                next: LANES,
            },
        }
    }

    /// Adds `q` below `parent` (`u32::MAX` for a root) and returns its index.
    pub fn add(&mut self, q: &[f64], parent: u32) -> u32 {
        let i = self.parents.len();
        if i % LANES == 0 {
            self.blocks
                .extend(std::iter::repeat_n(f32x8::splat(f32::INFINITY), self.dof));
        }
        let (block, lane) = (i / LANES, i % LANES);
        for (d, x) in q.iter().enumerate() {
            self.blocks[block * self.dof + d].as_array_mut()[lane] = *x as f32;
        }
        self.rows.extend(q.iter().map(|x| *x as f32));
        self.nodes.extend_from_slice(q);
        self.parents.push(parent);
        self.radii.push(f64::INFINITY);
        self.cut.push(false);
        if self.pending.next < LANES {
            let p = &mut self.pending;
            let row = &self.rows[i * self.dof..];
            (p.best, p.best_i) = closer(&p.coords, row, i, p.best, p.best_i);
        }
        i as u32
    }

    /// Node `i`.
    pub fn get(&self, i: u32) -> &[f64] {
        &self.nodes[i as usize * self.dof..(i as usize + 1) * self.dof]
    }

    /// Nodes, those cut included.
    pub fn len(&self) -> usize {
        self.parents.len()
    }

    /// The nearest node to `q` by the f32 distance (the first of equals).
    pub fn nearest(&mut self, q: &[f64]) -> u32 {
        let mut query = std::mem::take(&mut self.query);
        query.clear();
        query.extend(q.iter().map(|x| *x as f32));
        // Per lane the best so far (a lane sees nodes in index order); one reduction at
        // the end instead of a branch per block. Indices ride as f32, exact below 2^24
        // nodes (the default budget is 100,000).
        let mut best = f32x8::splat(f32::INFINITY);
        let mut best_i = f32x8::ZERO;
        let mut index = f32x8::from([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        for block in self.blocks.chunks_exact(self.dof) {
            let mut d = f32x8::ZERO;
            for (c, x) in block.iter().zip(&query) {
                let e = *c - f32x8::splat(*x);
                d = e.mul_add(e, d);
            }
            let closer = d.cmp_lt(best);
            best = closer.blend(d, best);
            best_i = closer.blend(index, best_i);
            index += f32x8::splat(LANES as f32);
        }
        self.query = query;
        // The smallest distance, then the first node among the lanes that hold it.
        let min = lane_min(best);
        let tied = best.cmp_eq(f32x8::splat(min));
        let first = lane_min(tied.blend(best_i, f32x8::splat(f32::INFINITY)));
        first as u32
    }

    /// The next sample from `sampler`, its nearest node (the first of equals) and the
    /// squared f32 distance to it; [`Tree::last_sample`] gives its coordinates.
    #[inline]
    pub fn sample_nearest(&mut self, sampler: &mut BoxSampler) -> (u32, f32) {
        if self.pending.next == LANES {
            self.draw_pending(sampler);
        }
        let p = &mut self.pending;
        let l = p.next;
        p.next += 1;
        (p.best_i.as_array_ref()[l] as u32, p.best.as_array_ref()[l])
    }

    /// Eight new samples and their nearest nodes, by one scan of the tree.
    #[inline(never)]
    fn draw_pending(&mut self, sampler: &mut BoxSampler) {
        let p = &mut self.pending;
        sampler.draw(&mut p.coords);
        let (mut best, mut best_i) = (f32x8::splat(f32::INFINITY), f32x8::ZERO);
        for (i, row) in self.rows.chunks_exact(self.dof).enumerate() {
            (best, best_i) = closer(&p.coords, row, i, best, best_i);
        }
        (p.best, p.best_i, p.next) = (best, best_i, 0);
    }

    /// The coordinates of the sample [`Tree::sample_nearest`] returned last, written to
    /// `out` (most samples are refused before they are needed in f64).
    pub fn last_sample(&self, sampler: &BoxSampler, out: &mut [f64]) {
        sampler.lane(&self.pending.coords, self.pending.next - 1, out);
    }

    /// Node `i`, its parent, and so on to a root.
    pub fn path_to_root(&self, mut i: u32) -> Vec<u32> {
        let mut out = vec![i];
        while self.parents[i as usize] != u32::MAX {
            i = self.parents[i as usize];
            out.push(i);
        }
        out
    }

    /// Cuts node `i` and every node below it: no scan returns them again. Samples drawn
    /// ahead are dropped, since their nearest node may be among them.
    pub fn cut_below(&mut self, i: u32) {
        self.cut[i as usize] = true;
        // Parents come before their children, so one pass in index order finds them all.
        for k in i as usize + 1..self.len() {
            let p = self.parents[k];
            if p != u32::MAX && self.cut[p as usize] {
                self.cut[k] = true;
            }
        }
        for k in i as usize..self.len() {
            if self.cut[k] {
                let (block, lane) = (k / LANES, k % LANES);
                for d in 0..self.dof {
                    self.blocks[block * self.dof + d].as_array_mut()[lane] = f32::INFINITY;
                    self.rows[k * self.dof + d] = f32::INFINITY;
                }
            }
        }
        self.pending.next = LANES;
    }

    /// The first node on `path` (node, parent, ..., root) whose edge from its parent,
    /// valid at `stride` of the grid at `resolution`, fails at the points between.
    pub fn first_bad_edge(
        &self,
        checker: &mut Checker,
        path: &[u32],
        resolution: f64,
        stride: usize,
    ) -> Option<u32> {
        path.windows(2)
            .find(|e| {
                let (parent, child) = (self.get(e[1]), self.get(e[0]));
                let rest = GridPoints::OthersThanEveryNth(stride);
                !checker.segment_points_valid(parent, child, resolution, rest)
            })
            .map(|e| e[0])
    }
}

/// The nearest-so-far of eight samples (`coords`, a lane each) after node `i` at `row`:
/// strictly closer replaces, so the first of equals stays.
#[inline(always)]
fn closer(coords: &[f32x8], row: &[f32], i: usize, best: f32x8, best_i: f32x8) -> (f32x8, f32x8) {
    let mut d = f32x8::ZERO;
    for (c, x) in coords.iter().zip(row) {
        let e = *c - f32x8::splat(*x);
        d = e.mul_add(e, d);
    }
    let nearer = d.cmp_lt(best);
    (
        nearer.blend(d, best),
        nearer.blend(f32x8::splat(i as f32), best_i),
    )
}
