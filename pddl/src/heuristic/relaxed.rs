//! The delete-relaxed task as unary operators, with h_add, h_max and FF on it.

use super::INFINITY;
use crate::task::{Bits, GroundTask, bit};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// How action costs enter a heuristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CostType {
    /// Every action costs 1.
    Unit,
    /// The model's costs.
    Normal,
    /// The model's costs plus one (LAMA's choice: zero-cost actions still count).
    PlusOne,
}

impl CostType {
    /// The cost an operator of model cost `c` has under this cost type.
    pub fn apply(self, c: u32) -> u32 {
        match self {
            CostType::Unit => 1,
            CostType::Normal => c,
            CostType::PlusOne => c.saturating_add(1),
        }
    }
}

const AXIOM: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct UnaryOp {
    pre_start: u32,
    pre_end: u32,
    effect: u32,
    cost: u32,
    /// Index of the ground operator, or `AXIOM`.
    op: u32,
}

/// The relaxed task with scratch space for evaluations.
pub struct RelaxedTask {
    num_facts: usize,
    ops: Vec<UnaryOp>,
    pre: Vec<u32>,
    /// Unary operators by precondition fact (CSR).
    by_pre_start: Vec<u32>,
    by_pre: Vec<u32>,
    /// Unary operators by effect fact (CSR).
    by_eff_start: Vec<u32>,
    by_eff: Vec<u32>,
    goal: Vec<u32>,
    is_goal: Vec<bool>,
    fact_stamp: Vec<u32>,
    cost: Vec<u32>,
    supporter: Vec<u32>,
    unsatisfied: Vec<u32>,
    value: Vec<u32>,
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    marked: Vec<u32>,
    stamp: u32,
    /// Preferred operators found by the last `ff` call.
    pub preferred: Vec<u32>,
}

fn csr(n: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for (k, _) in pairs.clone() {
        start[k as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[n] as usize];
    for (k, v) in pairs {
        items[fill[k as usize] as usize] = v;
        fill[k as usize] += 1;
    }
    (start, items)
}

/// The facts the delete relaxation needs: those a goal, an operator precondition or an
/// effect condition asks to hold, and the positive body facts of axioms deriving them. A
/// derived fact asked for only in negative form (a collision with something, in a
/// task-and-motion domain) drops out with every axiom that derives it; the relaxation
/// ignores negative conditions anyway.
fn relevant_facts(task: &GroundTask) -> Vec<bool> {
    let n = task.facts.len();
    let mut relevant = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let positive = |l: &&crate::task::Literal| l.is_positive();
    let asked = task.goal.iter().chain(task.operators.iter().flat_map(|o| {
        o.pre
            .iter()
            .chain(o.effects.iter().flat_map(|e| &e.condition))
    }));
    for l in asked.filter(positive) {
        if !relevant[l.fact() as usize] {
            relevant[l.fact() as usize] = true;
            stack.push(l.fact());
        }
    }
    let (start, by_head) = csr(
        n,
        task.axioms
            .iter()
            .enumerate()
            .map(|(i, a)| (a.head, i as u32)),
    );
    while let Some(f) = stack.pop() {
        for &a in &by_head[start[f as usize] as usize..start[f as usize + 1] as usize] {
            for l in task.axioms[a as usize].body.iter().filter(positive) {
                if !relevant[l.fact() as usize] {
                    relevant[l.fact() as usize] = true;
                    stack.push(l.fact());
                }
            }
        }
    }
    relevant
}

impl RelaxedTask {
    /// Builds the relaxation of `task` with costs of the given type, over the facts it
    /// needs ([`relevant_facts`]).
    pub fn new(task: &GroundTask, cost_type: CostType) -> Self {
        let mut ops = Vec::new();
        let mut pre = Vec::new();
        let mut add = |pres: &mut dyn Iterator<Item = u32>,
                       effect: u32,
                       cost: u32,
                       op: u32,
                       ops: &mut Vec<UnaryOp>| {
            let start = pre.len();
            pre.extend(pres);
            pre[start..].sort_unstable();
            let mut k = start;
            for i in start..pre.len() {
                if i == start || pre[i] != pre[k - 1] {
                    pre[k] = pre[i];
                    k += 1;
                }
            }
            pre.truncate(k);
            ops.push(UnaryOp {
                pre_start: start as u32,
                pre_end: k as u32,
                effect,
                cost,
                op,
            });
        };
        let relevant = relevant_facts(task);
        for (i, op) in task.operators.iter().enumerate() {
            let cost = cost_type.apply(op.cost);
            for e in op
                .effects
                .iter()
                .filter(|e| e.add && relevant[e.fact as usize])
            {
                let mut p = op
                    .pre
                    .iter()
                    .chain(&e.condition)
                    .filter(|l| l.is_positive())
                    .map(|l| l.fact());
                add(&mut p, e.fact, cost, i as u32, &mut ops);
            }
        }
        for ax in task.axioms.iter().filter(|a| relevant[a.head as usize]) {
            let mut p = ax.body.iter().filter(|l| l.is_positive()).map(|l| l.fact());
            add(&mut p, ax.head, 0, AXIOM, &mut ops);
        }
        let n = task.facts.len();
        let (by_pre_start, by_pre) = csr(
            n,
            ops.iter().enumerate().flat_map(|(i, o)| {
                pre[o.pre_start as usize..o.pre_end as usize]
                    .iter()
                    .map(move |&f| (f, i as u32))
            }),
        );
        let (by_eff_start, by_eff) =
            csr(n, ops.iter().enumerate().map(|(i, o)| (o.effect, i as u32)));
        let mut goal: Vec<u32> = task
            .goal
            .iter()
            .filter(|l| l.is_positive())
            .map(|l| l.fact())
            .collect();
        goal.sort_unstable();
        goal.dedup();
        let m = ops.len();
        let mut is_goal = vec![false; n];
        for &g in &goal {
            is_goal[g as usize] = true;
        }
        RelaxedTask {
            is_goal,
            fact_stamp: vec![0; n],
            num_facts: n,
            ops,
            pre,
            by_pre_start,
            by_pre,
            by_eff_start,
            by_eff,
            goal,
            cost: vec![INFINITY; n],
            supporter: vec![AXIOM; n],
            unsatisfied: vec![0; m],
            value: vec![0; m],
            heap: BinaryHeap::new(),
            marked: vec![0; task.operators.len().max(1)],
            stamp: 0,
            preferred: Vec::new(),
        }
    }

    /// The positive goal facts.
    pub fn goal(&self) -> &[u32] {
        &self.goal
    }

    /// Number of facts.
    pub fn num_facts(&self) -> usize {
        self.num_facts
    }

    /// Cost-propagating exploration from `full` until every goal fact is reached.
    /// `max` selects h_max (true) or h_add. Returns the combined goal value.
    fn explore(&mut self, full: &Bits, max: bool) -> u32 {
        self.cost.fill(INFINITY);
        self.heap.clear();
        for (i, op) in self.ops.iter().enumerate() {
            self.unsatisfied[i] = op.pre_end - op.pre_start;
            self.value[i] = 0;
        }
        for f in 0..self.num_facts as u32 {
            if bit(full, f) {
                self.cost[f as usize] = 0;
                self.heap.push(Reverse((0, f)));
            }
        }
        for i in 0..self.ops.len() {
            if self.unsatisfied[i] == 0 {
                let op = &self.ops[i];
                if op.cost < self.cost[op.effect as usize] {
                    self.cost[op.effect as usize] = op.cost;
                    self.supporter[op.effect as usize] = i as u32;
                    self.heap.push(Reverse((op.cost, op.effect)));
                }
            }
        }
        let mut goals_left = self.goal.len();
        while let Some(Reverse((c, f))) = self.heap.pop() {
            if c > self.cost[f as usize] {
                continue;
            }
            if self.is_goal[f as usize] {
                goals_left -= 1;
                if goals_left == 0 {
                    break;
                }
            }
            let (s, e) = (
                self.by_pre_start[f as usize] as usize,
                self.by_pre_start[f as usize + 1] as usize,
            );
            for k in s..e {
                let oi = self.by_pre[k] as usize;
                self.unsatisfied[oi] -= 1;
                self.value[oi] = if max {
                    self.value[oi].max(c)
                } else {
                    self.value[oi].saturating_add(c)
                };
                if self.unsatisfied[oi] == 0 {
                    let op = &self.ops[oi];
                    let nc = self.value[oi].saturating_add(op.cost);
                    if nc < self.cost[op.effect as usize] {
                        self.cost[op.effect as usize] = nc;
                        self.supporter[op.effect as usize] = oi as u32;
                        self.heap.push(Reverse((nc, op.effect)));
                    }
                }
            }
        }
        let mut total = 0u32;
        for &g in &self.goal {
            let c = self.cost[g as usize];
            if c == INFINITY {
                return INFINITY;
            }
            total = if max {
                total.max(c)
            } else {
                total.saturating_add(c)
            };
        }
        total
    }

    /// h_max of a full state (`INFINITY` for a relaxed dead end).
    pub fn h_max(&mut self, full: &Bits) -> u32 {
        self.explore(full, true)
    }

    /// h_add of a full state.
    pub fn h_add(&mut self, full: &Bits) -> u32 {
        self.explore(full, false)
    }

    /// The FF heuristic: the cost of a relaxed plan extracted from h_add's best supporters.
    /// Fills `preferred` with the relaxed plan's operators applicable in the state.
    pub fn ff(&mut self, full: &Bits, task: &GroundTask) -> u32 {
        self.preferred.clear();
        if self.explore(full, false) == INFINITY {
            return INFINITY;
        }
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.marked.fill(0);
            self.fact_stamp.fill(0);
            self.stamp = 1;
        }
        let mut stack: Vec<u32> = self.goal.clone();
        let mut total = 0u32;
        while let Some(f) = stack.pop() {
            if self.fact_stamp[f as usize] == self.stamp || self.cost[f as usize] == 0 {
                continue;
            }
            self.fact_stamp[f as usize] = self.stamp;
            let oi = self.supporter[f as usize] as usize;
            let op = &self.ops[oi];
            if op.op != AXIOM && self.marked[op.op as usize] != self.stamp {
                self.marked[op.op as usize] = self.stamp;
                total = total.saturating_add(op.cost);
                let pres = &self.pre[op.pre_start as usize..op.pre_end as usize];
                if pres.iter().all(|&p| self.cost[p as usize] == 0)
                    && task.applicable(op.op as usize, full)
                {
                    self.preferred.push(op.op);
                }
            }
            stack.extend_from_slice(&self.pre[op.pre_start as usize..op.pre_end as usize]);
        }
        total
    }

    /// Facts reachable from `full` in the relaxation while the `banned` facts never
    /// become true (used to find first achievers of a landmark).
    pub fn reachable_without(&self, full: &Bits, banned: &[bool]) -> Vec<bool> {
        let mut reached = vec![false; self.num_facts];
        let mut unsatisfied: Vec<u32> = self.ops.iter().map(|o| o.pre_end - o.pre_start).collect();
        let mut queue = Vec::new();
        for f in 0..self.num_facts as u32 {
            if bit(full, f) && !banned[f as usize] {
                reached[f as usize] = true;
                queue.push(f);
            }
        }
        for (i, op) in self.ops.iter().enumerate() {
            if unsatisfied[i] == 0 && !banned[op.effect as usize] && !reached[op.effect as usize] {
                reached[op.effect as usize] = true;
                queue.push(op.effect);
            }
        }
        while let Some(f) = queue.pop() {
            for k in self.by_pre_start[f as usize]..self.by_pre_start[f as usize + 1] {
                let oi = self.by_pre[k as usize] as usize;
                unsatisfied[oi] -= 1;
                let e = self.ops[oi].effect;
                if unsatisfied[oi] == 0 && !banned[e as usize] && !reached[e as usize] {
                    reached[e as usize] = true;
                    queue.push(e);
                }
            }
        }
        reached
    }

    /// Unary operators achieving fact `f`: (preconditions, cost).
    pub fn achievers(&self, f: u32) -> impl Iterator<Item = (&[u32], u32)> + '_ {
        let (s, e) = (
            self.by_eff_start[f as usize] as usize,
            self.by_eff_start[f as usize + 1] as usize,
        );
        self.by_eff[s..e].iter().map(move |&oi| {
            let op = &self.ops[oi as usize];
            (
                &self.pre[op.pre_start as usize..op.pre_end as usize],
                op.cost,
            )
        })
    }
}
