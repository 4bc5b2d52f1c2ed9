//! RRT-Connect (Kuffner and LaValle): two trees, one from the start and one from the goals,
//! each extending toward random samples and then greedily connecting to the other.

use crate::collision::Checker;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};

/// Settings of a query.
#[derive(Debug, Clone, Copy)]
pub struct RrtOptions {
    /// Largest step of one extension (joint-space Euclidean norm).
    pub range: f64,
    /// Largest joint step between collision checks along an edge.
    pub resolution: f64,
    /// Largest joint step of the independent re-check (finer).
    pub recheck_resolution: f64,
    /// Samples before giving up.
    pub max_samples: usize,
    /// Wall-clock limit.
    pub time_limit: Option<Duration>,
    /// Seed of the sampler and the shortcutter.
    pub seed: u64,
    /// Shortcut attempts.
    pub shortcut_attempts: usize,
    /// Acceleration limit as a multiple of each joint's velocity limit (per second).
    pub acceleration_scale: f64,
}

impl Default for RrtOptions {
    fn default() -> Self {
        RrtOptions {
            range: 1.0,
            resolution: 0.01,
            recheck_resolution: 0.01,
            max_samples: 100_000,
            time_limit: Some(Duration::from_secs(5)),
            seed: 0,
            shortcut_attempts: 100,
            acceleration_scale: 2.0,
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
}

impl Tree {
    fn new(dof: usize) -> Tree {
        Tree {
            dof,
            nodes: Vec::new(),
            parents: Vec::new(),
        }
    }

    fn add(&mut self, q: &[f64], parent: u32) -> u32 {
        self.nodes.extend_from_slice(q);
        self.parents.push(parent);
        (self.parents.len() - 1) as u32
    }

    fn get(&self, i: u32) -> &[f64] {
        &self.nodes[i as usize * self.dof..(i as usize + 1) * self.dof]
    }

    fn nearest(&self, q: &[f64]) -> u32 {
        let mut best = (f64::INFINITY, 0u32);
        for (i, node) in self.nodes.chunks_exact(self.dof).enumerate() {
            let d: f64 = node.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
            if d < best.0 {
                best = (d, i as u32);
            }
        }
        best.1
    }

    fn path_to_root(&self, mut i: u32) -> Vec<Vec<f64>> {
        let mut out = vec![self.get(i).to_vec()];
        while self.parents[i as usize] != u32::MAX {
            i = self.parents[i as usize];
            out.push(self.get(i).to_vec());
        }
        out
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
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let mut a = Tree::new(dof);
    let mut b = Tree::new(dof);
    a.add(start, u32::MAX);
    for g in &valid_goals {
        b.add(g, u32::MAX);
    }
    let mut a_is_start = true;
    let (mut sample, mut q_new, mut q_step) = (
        vec![0.0; dof],
        Vec::with_capacity(dof),
        Vec::with_capacity(dof),
    );
    for n in 0..o.max_samples {
        if n % 64 == 0 && o.time_limit.is_some_and(|t| t0.elapsed() > t) {
            return Err(PlanFailure::Exhausted { samples: n });
        }
        for (s, (lo, hi)) in sample.iter_mut().zip(&limits) {
            *s = rng.random_range(*lo..=*hi);
        }
        let near = a.nearest(&sample);
        steer(a.get(near), &sample, o.range, &mut q_new);
        if !checker.segment_valid(a.get(near), &q_new, o.resolution) {
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
            continue;
        }
        let new_a = a.add(&q_new, near);
        // Connect: step the other tree toward the new node until it arrives or is blocked.
        let mut cur = b.nearest(&q_new);
        loop {
            let reached = steer(b.get(cur), &q_new, o.range, &mut q_step);
            if !checker.segment_valid(b.get(cur), &q_step, o.resolution) {
                break;
            }
            cur = b.add(&q_step, cur);
            if reached {
                let mut from_a = a.path_to_root(new_a);
                from_a.reverse();
                let to_b = b.path_to_root(cur);
                from_a.extend(to_b.into_iter().skip(1));
                if !a_is_start {
                    from_a.reverse();
                }
                return Ok((from_a, a.parents.len() + b.parents.len(), false));
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    Err(PlanFailure::Exhausted {
        samples: o.max_samples,
    })
}
