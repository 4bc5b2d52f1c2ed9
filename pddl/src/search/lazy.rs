//! Lazy greedy best-first search: successors enter the open lists with their parent's
//! heuristic value and are evaluated only when expanded. Several heuristics alternate,
//! each with a queue of all successors and one of preferred successors, and preferred
//! queues are boosted whenever a heuristic improves (as in Fast Downward and LAMA).

use super::registry::StateRegistry;
use super::successors::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchStatistics, stop_at};
use crate::heuristic::{CostType, INFINITY, LandmarkGraph, RelaxedTask};
use crate::task::GroundTask;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Which heuristics and how.
#[derive(Debug, Clone, Copy)]
pub struct LazyConfig {
    ff_cost: CostType,
    landmarks: Option<CostType>,
    boost: i64,
    /// Weighted A* (`g + w h`) instead of greedy (`h`), with reopening.
    weight: Option<u64>,
    /// Prune successors whose cost reaches this bound (an incumbent plan's cost).
    bound: Option<u64>,
}

impl LazyConfig {
    /// FF with preferred operators, unit costs.
    pub fn ff() -> Self {
        LazyConfig {
            ff_cost: CostType::Unit,
            landmarks: None,
            boost: 1000,
            weight: None,
            bound: None,
        }
    }

    /// LAMA's first iteration: FF and landmark count, unit costs (coverage first).
    pub fn lama() -> Self {
        LazyConfig {
            ff_cost: CostType::Unit,
            landmarks: Some(CostType::Unit),
            boost: 1000,
            weight: None,
            bound: None,
        }
    }

    /// LAMA's improving iterations: weighted A* with cost-plus-one heuristics below `bound`.
    pub fn lama_weighted(weight: u64, bound: u64) -> Self {
        LazyConfig {
            ff_cost: CostType::PlusOne,
            landmarks: Some(CostType::PlusOne),
            boost: 1000,
            weight: Some(weight),
            bound: Some(bound),
        }
    }
}

struct OpenList {
    heap: BinaryHeap<Reverse<(u64, u64, u32, u32)>>,
    priority: i64,
    preferred_only: bool,
    heuristic: usize,
}

/// Runs the search.
pub fn search(
    task: &GroundTask,
    cfg: LazyConfig,
    limits: &Limits,
) -> (SearchOutcome, SearchStatistics) {
    let mut stats = SearchStatistics::default();
    let mut ff = RelaxedTask::new(task, cfg.ff_cost);
    let succ = SuccessorGenerator::new(task);
    let mut full = Vec::new();
    let mut parent_full = Vec::new();
    let init = task.initial_state();
    task.expand(&init, &mut full);
    let lm = cfg
        .landmarks
        .map(|c| LandmarkGraph::new(task, &RelaxedTask::new(task, c), &full));
    stats.landmarks = lm.as_ref().map_or(0, LandmarkGraph::len);
    let lm_words = lm.as_ref().map_or(0, LandmarkGraph::words);
    let n_heur = 1 + usize::from(lm.is_some());

    let mut registry = StateRegistry::new(task.base_words());
    let mut parents: Vec<(u32, u32)> = Vec::new();
    let mut g: Vec<u64> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    let op_cost = |op: u32| {
        u64::from(if task.uses_costs {
            task.operators[op as usize].cost
        } else {
            1
        })
    };
    let mut accepted: Vec<u64> = Vec::new();
    let mut lists: Vec<OpenList> = (0..n_heur)
        .flat_map(|h| {
            [false, true].map(|p| OpenList {
                heap: BinaryHeap::new(),
                priority: 0,
                preferred_only: p,
                heuristic: h,
            })
        })
        .collect();
    let mut best = vec![INFINITY; n_heur];
    let mut seq = 0u64;
    let mut applicable = Vec::new();
    let mut is_preferred = vec![false; task.operators.len()];
    let mut child = Vec::new();
    let mut acc_buf = Vec::new();

    let (root, _) = registry.insert(&init);
    parents.push((u32::MAX, u32::MAX));
    g.push(0);
    closed.push(false);
    let mut next: Option<(u32, u32)> = None; // (parent, op) to expand, None for the root
    loop {
        // Materialise the state to expand.
        let state = match next {
            None => root,
            Some((p, op)) => {
                parent_full.clear();
                task.expand(registry.get(p), &mut parent_full);
                task.apply(op as usize, registry.get(p), &parent_full, &mut child);
                let (id, new) = registry.insert(&child);
                let ng = g[p as usize] + op_cost(op);
                if new {
                    parents.push((p, op));
                    g.push(ng);
                    closed.push(false);
                } else if cfg.weight.is_some() && ng < g[id as usize] {
                    // Weighted search reopens a state reached more cheaply.
                    parents[id as usize] = (p, op);
                    g[id as usize] = ng;
                } else if closed[id as usize] {
                    match pop(&mut lists) {
                        Some(n) => {
                            next = Some(n);
                            continue;
                        }
                        None => return (SearchOutcome::Unsolvable, stats),
                    }
                }
                id
            }
        };
        closed[state as usize] = true;
        if let Some(o) = stop_at(task, limits, &stats, &registry, &parents, state, &mut full) {
            return (o, stats);
        }
        stats.expansions += 1;
        stats.evaluations += 1;
        let mut h = [INFINITY; 2];
        h[0] = ff.ff(&full, task);
        if let Some(lm) = &lm {
            if accepted.len() < (state as usize + 1) * lm_words {
                accepted.resize((state as usize + 1) * lm_words, 0);
            }
            match next {
                None => lm.initial(&full, &mut acc_buf),
                Some((p, _)) => lm.progress(
                    &accepted[p as usize * lm_words..(p as usize + 1) * lm_words],
                    &full,
                    &mut acc_buf,
                ),
            }
            accepted[state as usize * lm_words..(state as usize + 1) * lm_words]
                .copy_from_slice(&acc_buf);
            h[1] = lm.value(&acc_buf, &full);
        }
        if h[..n_heur].contains(&INFINITY) {
            stats.dead_ends += 1;
        } else {
            let mut progress = false;
            for i in 0..n_heur {
                if h[i] < best[i] {
                    best[i] = h[i];
                    progress = true;
                }
            }
            if progress {
                for l in lists.iter_mut().filter(|l| l.preferred_only) {
                    l.priority -= cfg.boost;
                }
            }
            succ.applicable(task, &full, &mut applicable);
            for &op in &ff.preferred {
                is_preferred[op as usize] = true;
            }
            let gs = g[state as usize];
            for &op in &applicable {
                let child_g = gs + op_cost(op);
                if cfg.bound.is_some_and(|b| child_g >= b) {
                    continue;
                }
                stats.generated += 1;
                seq += 1;
                let pref = is_preferred[op as usize];
                for l in lists.iter_mut() {
                    if !l.preferred_only || pref {
                        let hv = u64::from(h[l.heuristic]);
                        let key = match cfg.weight {
                            Some(w) => child_g.saturating_add(w.saturating_mul(hv)),
                            None => hv,
                        };
                        l.heap.push(Reverse((key, seq, state, op)));
                    }
                }
            }
            for &op in &ff.preferred {
                is_preferred[op as usize] = false;
            }
        }
        match pop(&mut lists) {
            Some(n) => next = Some(n),
            None => return (SearchOutcome::Unsolvable, stats),
        }
    }
}

/// Pops from the non-empty list of lowest priority.
fn pop(lists: &mut [OpenList]) -> Option<(u32, u32)> {
    let li = (0..lists.len())
        .filter(|&i| !lists[i].heap.is_empty())
        .min_by_key(|&i| lists[i].priority)?;
    let l = &mut lists[li];
    l.priority += 1;
    l.heap.pop().map(|Reverse((_, _, p, op))| (p, op))
}
