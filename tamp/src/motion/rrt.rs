//! RRT-Connect (Kuffner and LaValle): two trees, one from the start and one from the goals,
//! each extending toward random samples and then greedily connecting to the other.

use super::sampler::BoxSampler;
use super::tree::Tree;
use crate::collision::{Checker, GridPoints};
use std::time::{Duration, Instant};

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
    /// How far the timed trajectory may cut a corner of the path (joint-space distance;
    /// 0: it stops at every waypoint). Blends that collide are made smaller.
    pub blend_deviation: f64,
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
            blend_deviation: super::DEFAULT_DEVIATION,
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

fn steer(from: &[f64], to: &[f64], range: f64, out: &mut Vec<f64>) -> bool {
    let d = from
        .iter()
        .zip(to)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    // Written in place: `out` keeps its length between calls.
    out.resize(to.len(), 0.0);
    if d <= range {
        out.copy_from_slice(to);
        true
    } else {
        let t = range / d;
        for (o, (a, b)) in out.iter_mut().zip(from.iter().zip(to)) {
            *o = a + (b - a) * t;
        }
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
    let mut sampler = BoxSampler::new(&limits, o.seed);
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
        // |a - b| < a, in integers: the other tree is less than twice this one's size.
        if !o.balance || b.len() < 2 * a.len() {
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        let (near, distance_squared) = a.sample_nearest(&mut sampler);
        let radius = a.radii[near as usize];
        // In 8 dimensions a tree whose nodes all have small domains can reject nearly every
        // sample; after a run of rejections one sample is extended as plain RRT would.
        if o.dynamic_domain.is_some()
            && f64::from(distance_squared) > radius * radius
            && rejected < MAX_REJECTIONS
        {
            rejected += 1;
            continue;
        }
        rejected = 0;
        a.last_sample(&sampler, &mut sample);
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
        let mut cur = b.nearest(&q_new);
        loop {
            let reached = steer(b.get(cur), &q_new, o.range, &mut q_step);
            if !checker.segment_points_valid(b.get(cur), &q_step, o.resolution, search) {
                break;
            }
            cur = b.add(&q_step, cur);
            if reached {
                let (in_a, in_b) = (a.path_to_root(new_a), b.path_to_root(cur));
                if o.search_stride > 1 {
                    if let Some(bad) =
                        a.first_bad_edge(checker, &in_a, o.resolution, o.search_stride)
                    {
                        a.cut_below(bad);
                        break;
                    }
                    if let Some(bad) =
                        b.first_bad_edge(checker, &in_b, o.resolution, o.search_stride)
                    {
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
