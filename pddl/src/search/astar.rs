//! A* with h_max (admissible and consistent): optimal plans under the task's costs.

use super::registry::StateRegistry;
use super::successors::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchStatistics, stop_at};
use crate::heuristic::{CostType, INFINITY, RelaxedTask};
use crate::task::GroundTask;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Runs A*.
pub fn search(task: &GroundTask, limits: &Limits) -> (SearchOutcome, SearchStatistics) {
    let cost_type = if task.uses_costs {
        CostType::Normal
    } else {
        CostType::Unit
    };
    let mut hmax = RelaxedTask::new(task, cost_type);
    let succ = SuccessorGenerator::new(task);
    let mut stats = SearchStatistics::default();
    let mut registry = StateRegistry::new(task.base_words());
    let mut parents: Vec<(u32, u32)> = Vec::new();
    let mut g: Vec<u64> = Vec::new();
    let mut h: Vec<u32> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    let mut open: BinaryHeap<Reverse<(u64, u32, u32)>> = BinaryHeap::new();
    let mut full = Vec::new();
    let mut child_full = Vec::new();
    let mut child = Vec::new();
    let mut applicable = Vec::new();

    let init = task.initial_state();
    let (root, _) = registry.insert(&init);
    task.expand(&init, &mut full);
    stats.evaluations += 1;
    let h0 = hmax.h_max(&full);
    parents.push((u32::MAX, u32::MAX));
    g.push(0);
    h.push(h0);
    closed.push(false);
    if h0 == INFINITY {
        return (SearchOutcome::Unsolvable, stats);
    }
    open.push(Reverse((u64::from(h0), h0, root)));
    while let Some(Reverse((f, _, s))) = open.pop() {
        let si = s as usize;
        if closed[si] || f != g[si] + u64::from(h[si]) {
            continue;
        }
        closed[si] = true;
        if let Some(o) = stop_at(task, limits, &stats, &registry, &parents, s, &mut full) {
            return (o, stats);
        }
        stats.expansions += 1;
        succ.applicable(task, &full, &mut applicable);
        for &op in &applicable {
            stats.generated += 1;
            task.apply(op as usize, registry.get(s), &full, &mut child);
            let cost = u64::from(cost_type.apply(task.operators[op as usize].cost));
            let ng = g[si] + cost;
            let (c, new) = registry.insert(&child);
            let ci = c as usize;
            if new {
                task.expand(&child, &mut child_full);
                stats.evaluations += 1;
                let hv = hmax.h_max(&child_full);
                parents.push((s, op));
                g.push(ng);
                h.push(hv);
                closed.push(false);
                if hv == INFINITY {
                    stats.dead_ends += 1;
                    closed[ci] = true;
                    continue;
                }
            } else if ng < g[ci] && h[ci] != INFINITY {
                // A cheaper path: reopen (h_max is consistent, so this is rare).
                g[ci] = ng;
                parents[ci] = (s, op);
                closed[ci] = false;
            } else {
                continue;
            }
            open.push(Reverse((g[ci] + u64::from(h[ci]), h[ci], c)));
        }
    }
    (SearchOutcome::Unsolvable, stats)
}
