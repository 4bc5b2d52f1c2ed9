//! RRT-Connect (Kuffner and LaValle): two trees, one from the start and one from the goals,
//! each extending toward random samples and then greedily connecting to the other.

use crate::collision::lanes::lane_min;
use crate::collision::{Checker, GridPoints};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::{Duration, Instant};
use wide::{CmpEq, CmpLt, f32x8};

/// Tree nodes per block of the nearest-neighbour scan.
const NODES_PER_BLOCK: usize = 8;

/// Consecutive samples dynamic domains may reject before one is extended anyway.
const MAX_REJECTIONS: usize = 64;

/// Settings of a query.
#[derive(Debug, Clone, Copy)]
pub struct RrtOptions {
    /// Largest step of one extension (joint-space Euclidean norm).
    pub range: f64,
    /// Largest joint step between collision checks along an edge of the returned path.
    pub resolution: f64,
    /// While the trees grow, an edge is checked only at every `search_stride`-th point of
    /// its grid at `resolution` (and its end). A path the trees find then has the other
    /// points of its edges checked before it is returned; an edge that fails there is cut
    /// from its tree with everything below it, and the search goes on. Lazy checking: most
    /// edges are tried and refused, and a refusal rarely needs the fine grid. 1 checks
    /// every point at once.
    pub search_stride: usize,
    /// Largest joint step of the independent re-check (finer).
    pub recheck_resolution: f64,
    /// Tree nodes before giving up.
    pub max_samples: usize,
    /// Iterations (samples drawn, including those dynamic domains reject) before giving up.
    pub max_iterations: usize,
    /// Wall-clock limit.
    pub time_limit: Option<Duration>,
    /// Seed of the sampler and the shortcutter.
    pub seed: u64,
    /// Shortcut attempts.
    pub shortcut_attempts: usize,
    /// Acceleration limit as a multiple of each joint's velocity limit (per second).
    pub acceleration_scale: f64,
    /// Dynamic-domain sampling (Yershova et al. 2005): a node that failed to extend only
    /// accepts samples within a radius of it, so samples that would hit the same obstacle
    /// are dropped before any collision check. `None` samples the whole space.
    pub dynamic_domain: Option<DynamicDomain>,
    /// Grow the smaller tree while the trees differ in size by more than their own size.
    pub balance: bool,
}

/// Radius adaptation of dynamic-domain RRT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicDomain {
    /// Radius given to a node the first time an extension from it fails.
    pub radius: f64,
    /// Relative growth after a success and shrink after a failure.
    pub alpha: f64,
    /// Smallest radius.
    pub min_radius: f64,
}

impl Default for DynamicDomain {
    fn default() -> Self {
        DynamicDomain {
            radius: 4.0,
            alpha: 1e-4,
            min_radius: 1.0,
        }
    }
}

impl Default for RrtOptions {
    fn default() -> Self {
        RrtOptions {
            range: 1.0,
            resolution: 0.01,
            search_stride: 3,
            recheck_resolution: 0.01,
            max_samples: 100_000,
            max_iterations: 100_000_000,
            time_limit: Some(Duration::from_secs(5)),
            seed: 0,
            shortcut_attempts: 100,
            acceleration_scale: 2.0,
            dynamic_domain: Some(DynamicDomain::default()),
            balance: true,
        }
    }
}

/// Why no motion was returned.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanFailure {
    /// The start is in collision or out of limits.
    InvalidStart(String),
    /// Every goal is in collision or out of limits.
    InvalidGoal(String),
    /// The sample or time budget ran out.
    Exhausted {
        /// Samples drawn.
        samples: usize,
    },
    /// The independent re-check found a collision the planner missed (a bug to report).
    Recheck(String),
    /// The query itself is malformed.
    Query(String),
}

impl std::fmt::Display for PlanFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanFailure::InvalidStart(w) => write!(f, "the start configuration is invalid: {w}"),
            PlanFailure::InvalidGoal(w) => write!(f, "no goal configuration is valid: {w}"),
            PlanFailure::Exhausted { samples } => {
                write!(f, "no path found after {samples} samples")
            }
            PlanFailure::Recheck(w) => write!(f, "the path failed the independent re-check: {w}"),
            PlanFailure::Query(w) => write!(f, "{w}"),
        }
    }
}

struct Tree {
    dof: usize,
    nodes: Vec<f64>,
    parents: Vec<u32>,
    /// Dynamic-domain radius per node (infinite until an extension from it fails).
    radii: Vec<f64>,
    /// Nodes cut from the tree (an edge on their way to the root failed the fine check).
    cut: Vec<bool>,
    /// The nodes again in f32, eight to a block and coordinate-major within it
    /// (`blocks[b * dof + d]` holds coordinate `d` of nodes `8b..8b + 8`), so the
    /// nearest-neighbour scan measures eight nodes per instruction. Unused lanes are
    /// infinitely far.
    blocks: Vec<f32x8>,
    /// The query point in f32, reused between scans.
    query: Vec<f32>,
}

impl Tree {
    fn new(dof: usize) -> Tree {
        Tree {
            dof,
            nodes: Vec::new(),
            parents: Vec::new(),
            radii: Vec::new(),
            cut: Vec::new(),
            blocks: Vec::new(),
            query: Vec::new(),
        }
    }

    fn add(&mut self, q: &[f64], parent: u32) -> u32 {
        let i = self.parents.len();
        if i % NODES_PER_BLOCK == 0 {
            self.blocks
                .extend(std::iter::repeat_n(f32x8::splat(f32::INFINITY), self.dof));
        }
        let (block, lane) = (i / NODES_PER_BLOCK, i % NODES_PER_BLOCK);
        for (d, x) in q.iter().enumerate() {
            self.blocks[block * self.dof + d].as_array_mut()[lane] = *x as f32;
        }
        self.nodes.extend_from_slice(q);
        self.parents.push(parent);
        self.radii.push(f64::INFINITY);
        self.cut.push(false);
        i as u32
    }

    fn get(&self, i: u32) -> &[f64] {
        &self.nodes[i as usize * self.dof..(i as usize + 1) * self.dof]
    }

    fn len(&self) -> usize {
        self.parents.len()
    }

    /// The nearest node by the f32 distance (the first of equals), and that distance.
    fn nearest(&mut self, q: &[f64]) -> (u32, f64) {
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
            index += f32x8::splat(NODES_PER_BLOCK as f32);
        }
        self.query = query;
        // The smallest distance, then the first node among the lanes that hold it.
        let min = lane_min(best);
        let tied = best.cmp_eq(f32x8::splat(min));
        let first = lane_min(tied.blend(best_i, f32x8::splat(f32::INFINITY)));
        (first as u32, f64::from(min.sqrt()))
    }

    /// Node `i`, its parent, and so on to a root.
    fn path_to_root(&self, mut i: u32) -> Vec<u32> {
        let mut out = vec![i];
        while self.parents[i as usize] != u32::MAX {
            i = self.parents[i as usize];
            out.push(i);
        }
        out
    }

    /// Cuts node `i` and every node below it: the scan never returns them again.
    fn cut_below(&mut self, i: u32) {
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
                let (block, lane) = (k / NODES_PER_BLOCK, k % NODES_PER_BLOCK);
                for d in 0..self.dof {
                    self.blocks[block * self.dof + d].as_array_mut()[lane] = f32::INFINITY;
                }
            }
        }
    }

    /// The first node on `path` (node, parent, ..., root) whose edge from its parent,
    /// valid at the search stride, fails at the points between.
    fn first_bad_edge(&self, checker: &mut Checker, path: &[u32], o: &RrtOptions) -> Option<u32> {
        path.windows(2)
            .find(|e| {
                let (parent, child) = (self.get(e[1]), self.get(e[0]));
                let rest = GridPoints::OthersThanEveryNth(o.search_stride);
                !checker.segment_points_valid(parent, child, o.resolution, rest)
            })
            .map(|e| e[0])
    }
}

fn steer(from: &[f64], to: &[f64], range: f64, out: &mut Vec<f64>) -> bool {
    let d = from
        .iter()
        .zip(to)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    out.clear();
    if d <= range {
        out.extend_from_slice(to);
        true
    } else {
        let t = range / d;
        out.extend(from.iter().zip(to).map(|(a, b)| a + (b - a) * t));
        false
    }
}

/// Plans a path from `start` to one of `goals`. Returns the waypoints, the tree size and
/// whether the direct segment was free.
pub fn rrt_connect(
    checker: &mut Checker,
    start: &[f64],
    goals: &[Vec<f64>],
    o: &RrtOptions,
) -> Result<(Vec<Vec<f64>>, usize, bool), PlanFailure> {
    let t0 = Instant::now();
    if let Some(c) = checker.contact(start).or_else(|| {
        (!checker.within_limits(start)).then(|| crate::Contact {
            body: "limits".into(),
            other: "joint limits".into(),
        })
    }) {
        return Err(PlanFailure::InvalidStart(format!(
            "{} touches {}",
            c.body, c.other
        )));
    }
    let valid_goals: Vec<&Vec<f64>> = goals.iter().filter(|g| checker.is_valid(g)).collect();
    if valid_goals.is_empty() {
        let why = goals
            .first()
            .and_then(|g| checker.contact(g))
            .map_or("out of limits".to_string(), |c| {
                format!("{} touches {}", c.body, c.other)
            });
        return Err(PlanFailure::InvalidGoal(why));
    }
    for g in &valid_goals {
        if checker.segment_valid(start, g, o.resolution) {
            return Ok((vec![start.to_vec(), g.to_vec()], 2, true));
        }
    }
    let dof = start.len();
    let limits: Vec<(f64, f64)> = checker
        .group()
        .variables
        .iter()
        .map(|v| (v.limits.lower, v.limits.upper))
        .collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(o.seed);
    let mut a = Tree::new(dof);
    let mut b = Tree::new(dof);
    a.add(start, u32::MAX);
    for g in &valid_goals {
        b.add(g, u32::MAX);
    }
    // The first iteration swaps, so the start tree grows first.
    std::mem::swap(&mut a, &mut b);
    let mut a_is_start = false;
    let (mut sample, mut q_new, mut q_step) = (
        vec![0.0; dof],
        Vec::with_capacity(dof),
        Vec::with_capacity(dof),
    );
    let mut rejected = 0;
    let search = GridPoints::EveryNth(o.search_stride);
    for n in 0..o.max_iterations {
        if n % 64 == 0 && o.time_limit.is_some_and(|t| t0.elapsed() > t)
            || a.len() + b.len() >= o.max_samples
        {
            return Err(PlanFailure::Exhausted { samples: n });
        }
        // Alternate trees, unless balancing keeps growing the much smaller one.
        let (sa, sb) = (a.len() as f64, b.len() as f64);
        if !o.balance || (sa - sb).abs() / sa < 1.0 {
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        for (s, (lo, hi)) in sample.iter_mut().zip(&limits) {
            *s = lo + (hi - lo) * rng.random::<f64>();
        }
        let (near, distance) = a.nearest(&sample);
        let radius = a.radii[near as usize];
        // In 8 dimensions a tree whose nodes all have small domains can reject nearly every
        // sample; after a run of rejections one sample is extended as plain RRT would.
        if o.dynamic_domain.is_some() && distance > radius && rejected < MAX_REJECTIONS {
            rejected += 1;
            continue;
        }
        rejected = 0;
        steer(a.get(near), &sample, o.range, &mut q_new);
        if !checker.segment_points_valid(a.get(near), &q_new, o.resolution, search) {
            if let Some(dd) = &o.dynamic_domain {
                a.radii[near as usize] = if radius.is_finite() {
                    (radius * (1.0 - dd.alpha)).max(dd.min_radius)
                } else {
                    dd.radius
                };
            }
            continue;
        }
        if let Some(dd) = &o.dynamic_domain
            && radius.is_finite()
        {
            a.radii[near as usize] = radius * (1.0 + dd.alpha);
        }
        let new_a = a.add(&q_new, near);
        // Connect: step the other tree toward the new node until it arrives or is blocked.
        let (mut cur, _) = b.nearest(&q_new);
        loop {
            let reached = steer(b.get(cur), &q_new, o.range, &mut q_step);
            if !checker.segment_points_valid(b.get(cur), &q_step, o.resolution, search) {
                break;
            }
            cur = b.add(&q_step, cur);
            if reached {
                let (in_a, in_b) = (a.path_to_root(new_a), b.path_to_root(cur));
                if o.search_stride > 1 {
                    if let Some(bad) = a.first_bad_edge(checker, &in_a, o) {
                        a.cut_below(bad);
                        break;
                    }
                    if let Some(bad) = b.first_bad_edge(checker, &in_b, o) {
                        b.cut_below(bad);
                        break;
                    }
                }
                let mut path: Vec<Vec<f64>> =
                    in_a.iter().rev().map(|&i| a.get(i).to_vec()).collect();
                path.extend(in_b.iter().skip(1).map(|&i| b.get(i).to_vec()));
                if !a_is_start {
                    path.reverse();
                }
                return Ok((path, a.len() + b.len(), false));
            }
        }
    }
    Err(PlanFailure::Exhausted {
        samples: o.max_iterations,
    })
}
