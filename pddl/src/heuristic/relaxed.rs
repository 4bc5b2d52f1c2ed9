//! The delete-relaxed task as unary operators, with h_add, h_max and FF on it.

use super::INFINITY;
use crate::task::{Bits, GroundTask, Literal, bit};
use rustc_hash::FxHashMap;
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
    /// The base facts whose negation a condition asks for: fact `task_facts + k` of the
    /// relaxation is "`negated[k]` is false", added by the operators that delete it.
    negated: Vec<u32>,
    task_facts: usize,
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

/// Pairs `(key, value)` grouped by key in compressed sparse rows: `(starts, values)`.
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

/// The base facts some operator deletes and some condition (a precondition, an effect
/// condition, an axiom body or the goal) asks to be false, each with its index among
/// them (`complement[f]`). As in Fast Downward's translation of negative conditions, the
/// relaxation gets a fact "f is false" for each, so that an action needing a machine not
/// busy waits in the relaxed plan for the action that frees it.
fn negated_facts(task: &GroundTask) -> (Vec<u32>, Vec<Option<u32>>) {
    let mut deleted = vec![false; task.num_base];
    for e in task.operators.iter().flat_map(|o| &o.effects) {
        if !e.add && (e.fact as usize) < task.num_base {
            deleted[e.fact as usize] = true;
        }
    }
    let conditions = task
        .goal
        .iter()
        .chain(task.operators.iter().flat_map(|o| {
            o.pre
                .iter()
                .chain(o.effects.iter().flat_map(|e| &e.condition))
        }))
        .chain(task.axioms.iter().flat_map(|a| &a.body));
    let mut complement = vec![None; task.facts.len()];
    let mut negated = Vec::new();
    for l in conditions.filter(|l| !l.is_positive()) {
        let f = l.fact() as usize;
        if f < task.num_base && deleted[f] && complement[f].is_none() {
            complement[f] = Some(negated.len() as u32);
            negated.push(f as u32);
        }
    }
    (negated, complement)
}

/// Most preconditions of a unary operator whose subsets are looked up for a dominating
/// operator (Fast Downward's bound too: 2^5 lookups at most).
const MAX_PRECONDITIONS_TO_TEST: usize = 5;

/// The unary operators no other one dominates: same effect, preconditions a subset, cost
/// at most as high (of equal ones, the first). Removing them changes no h_add or h_max
/// value and no landmark, and in domains whose actions have many effects and
/// preconditions (a car driving people and a tent, each effect needing only the car and
/// the one it moves) it leaves a small part of the relaxation to explore.
fn undominated(ops: Vec<UnaryOp>, pre: &[u32]) -> Vec<UnaryOp> {
    let pres = |o: &UnaryOp| &pre[o.pre_start as usize..o.pre_end as usize];
    let mut cheapest: FxHashMap<(u32, &[u32]), (u32, usize)> = FxHashMap::default();
    for (i, o) in ops.iter().enumerate() {
        let e = cheapest.entry((o.effect, pres(o))).or_insert((o.cost, i));
        if o.cost < e.0 {
            *e = (o.cost, i);
        }
    }
    let mut subset = Vec::with_capacity(MAX_PRECONDITIONS_TO_TEST);
    let kept: Vec<bool> = ops
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let p = pres(o);
            if cheapest[&(o.effect, p)].1 != i {
                return false;
            }
            if p.len() > MAX_PRECONDITIONS_TO_TEST {
                return true;
            }
            // Every proper subset of the preconditions, as a bit mask over them.
            !(0..(1u32 << p.len()) - 1).any(|mask| {
                subset.clear();
                subset.extend((0..p.len()).filter(|k| mask >> k & 1 == 1).map(|k| p[k]));
                cheapest
                    .get(&(o.effect, subset.as_slice()))
                    .is_some_and(|&(c, _)| c <= o.cost)
            })
        })
        .collect();
    ops.into_iter()
        .zip(kept)
        .filter_map(|(o, k)| k.then_some(o))
        .collect()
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
        let n_task = task.facts.len();
        let (negated, complement) = negated_facts(task);
        // A condition as relaxation facts: a positive literal is its fact, a negative one on
        // a base fact its complement, a negative one on a derived fact is dropped.
        let relaxed_fact = |l: &Literal| {
            if l.is_positive() {
                Some(l.fact())
            } else {
                complement[l.fact() as usize].map(|k| (n_task + k as usize) as u32)
            }
        };
        for (i, op) in task.operators.iter().enumerate() {
            let cost = cost_type.apply(op.cost);
            for e in &op.effects {
                let effect = if e.add {
                    if !relevant[e.fact as usize] {
                        continue;
                    }
                    e.fact
                } else {
                    let Some(k) = complement[e.fact as usize] else {
                        continue;
                    };
                    // Adds apply after deletes: an unconditional add of the fact undoes it.
                    let undone = op
                        .effects
                        .iter()
                        .any(|a| a.add && a.fact == e.fact && a.condition.is_empty());
                    if undone {
                        continue;
                    }
                    (n_task + k as usize) as u32
                };
                let mut p = op.pre.iter().chain(&e.condition).filter_map(relaxed_fact);
                add(&mut p, effect, cost, i as u32, &mut ops);
            }
        }
        for ax in task.axioms.iter().filter(|a| relevant[a.head as usize]) {
            let mut p = ax.body.iter().filter_map(relaxed_fact);
            add(&mut p, ax.head, 0, AXIOM, &mut ops);
        }
        let ops = undominated(ops, &pre);
        let n = n_task + negated.len();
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
        let mut goal: Vec<u32> = task.goal.iter().filter_map(relaxed_fact).collect();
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
            negated,
            task_facts: n_task,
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

    /// Whether relaxation fact `f` holds in a full state of the task: a task fact, or the
    /// complement of one.
    #[inline]
    fn holds_in(&self, full: &Bits, f: u32) -> bool {
        match (f as usize).checked_sub(self.task_facts) {
            None => bit(full, f),
            Some(k) => !bit(full, self.negated[k]),
        }
    }

    /// Whether relaxation fact `f` is one of the task's facts (not a complement).
    pub fn is_task_fact(&self, f: u32) -> bool {
        (f as usize) < self.task_facts
    }

    /// The goal as relaxation facts.
    pub fn goal(&self) -> &[u32] {
        &self.goal
    }

    /// Number of relaxation facts: the task's, then the complements.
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
            if self.holds_in(full, f) {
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
            if self.holds_in(full, f) && !banned[f as usize] {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{CondEffect, Operator};
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    /// h_add (`max == false`) or h_max by Bellman–Ford over every operator of the task:
    /// the definition, with no unary operator pruned.
    fn fixpoint(task: &GroundTask, state: &[bool], max: bool) -> u32 {
        let mut cost: Vec<u32> = state
            .iter()
            .map(|&s| if s { 0 } else { INFINITY })
            .collect();
        loop {
            let mut changed = false;
            for op in &task.operators {
                let pres = op.pre.iter().map(|l| cost[l.fact() as usize]);
                let value = if max {
                    pres.max().unwrap_or(0)
                } else {
                    pres.fold(0u32, u32::saturating_add)
                };
                if value == INFINITY {
                    continue;
                }
                for e in &op.effects {
                    let c = value.saturating_add(op.cost);
                    if c < cost[e.fact as usize] {
                        cost[e.fact as usize] = c;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let goals = task.goal.iter().map(|l| cost[l.fact() as usize]);
        if max {
            goals.max().unwrap_or(0)
        } else {
            goals.fold(0, |a, c| {
                if c == INFINITY {
                    INFINITY
                } else {
                    a.saturating_add(c)
                }
            })
        }
    }

    /// Operators as (preconditions, effects as (fact, add), cost).
    type Ops = Vec<(Vec<Literal>, Vec<(u32, bool)>, u32)>;

    /// A task over `n` base facts with unconditional effects.
    fn task_of(n: usize, ops: Ops, goal: Vec<Literal>) -> GroundTask {
        let operators = ops
            .into_iter()
            .enumerate()
            .map(|(i, (pre, effects, cost))| Operator {
                name: format!("o{i}"),
                args: Vec::new(),
                pre,
                effects: effects
                    .into_iter()
                    .map(|(fact, add)| CondEffect {
                        condition: Vec::new(),
                        fact,
                        add,
                    })
                    .collect(),
                cost,
            })
            .collect();
        GroundTask {
            facts: (0..n).map(|f| format!("(f{f})")).collect(),
            num_base: n,
            goal,
            operators,
            layer_starts: vec![0],
            uses_costs: true,
            ..GroundTask::default()
        }
    }

    /// Random STRIPS tasks with costs, many operators sharing effects so that some dominate
    /// others, and a state.
    fn tasks() -> impl Strategy<Value = (GroundTask, Vec<bool>)> {
        (2usize..24).prop_flat_map(|n| {
            let facts = || proptest::collection::vec(0..n as u32, 0..4);
            let ops = proptest::collection::vec(
                (
                    facts(),
                    proptest::collection::vec(0..n as u32, 1..3),
                    1u32..4,
                ),
                0..60,
            );
            let goal = proptest::collection::vec(0..n as u32, 1..4);
            let state = proptest::collection::vec(any::<bool>(), n);
            (Just(n), ops, goal, state).prop_map(|(n, ops, goal, state)| {
                // As the relaxation reads them: each fact once.
                let set = |mut v: Vec<u32>| {
                    v.sort_unstable();
                    v.dedup();
                    v
                };
                let ops = ops
                    .into_iter()
                    .map(|(pre, adds, cost)| {
                        let pre = set(pre).into_iter().map(Literal::pos).collect();
                        (pre, adds.into_iter().map(|f| (f, true)).collect(), cost)
                    })
                    .collect();
                let goal = set(goal).into_iter().map(Literal::pos).collect();
                (task_of(n, ops, goal), state)
            })
        })
    }

    /// The cheapest plan's cost from `state` by Dijkstra over every state of a small task
    /// (`INFINITY` when there is none).
    fn optimal(task: &GroundTask, state: &[bool]) -> u32 {
        let n = task.num_base;
        let encode = |s: &[bool]| {
            s.iter()
                .enumerate()
                .fold(0usize, |a, (i, &b)| a | usize::from(b) << i)
        };
        let mut dist = vec![INFINITY; 1 << n];
        let mut heap = BinaryHeap::new();
        dist[encode(state)] = 0;
        heap.push(Reverse((0u32, encode(state))));
        while let Some(Reverse((d, s))) = heap.pop() {
            if d > dist[s] {
                continue;
            }
            let mut full = vec![0u64; 1];
            full[0] = s as u64;
            if task.is_goal(&full) {
                return d;
            }
            for (i, op) in task.operators.iter().enumerate() {
                if task.applicable(i, &full) {
                    let mut next = Vec::new();
                    task.apply(i, &full, &full, &mut next);
                    let t = next[0] as usize;
                    if d + op.cost < dist[t] {
                        dist[t] = d + op.cost;
                        heap.push(Reverse((d + op.cost, t)));
                    }
                }
            }
        }
        INFINITY
    }

    /// Small tasks with negative preconditions and goals, adds and deletes, and a state.
    fn negative_tasks() -> impl Strategy<Value = (GroundTask, Vec<bool>)> {
        (1usize..8).prop_flat_map(|n| {
            let literals = || proptest::collection::vec((0..n as u32, any::<bool>()), 0..3);
            let ops = proptest::collection::vec((literals(), literals(), 1u32..3), 0..14);
            let goal = proptest::collection::vec((0..n as u32, any::<bool>()), 1..3);
            let state = proptest::collection::vec(any::<bool>(), n);
            (Just(n), ops, goal, state).prop_map(|(n, ops, goal, state)| {
                let lit = |(f, positive): (u32, bool)| Literal::new(f, positive);
                let ops = ops
                    .into_iter()
                    .map(|(pre, effects, cost)| (pre.into_iter().map(lit).collect(), effects, cost))
                    .collect();
                (task_of(n, ops, goal.into_iter().map(lit).collect()), state)
            })
        })
    }

    proptest! {
        #![proptest_config(Config {
            rng_seed: RngSeed::Fixed(20_261_223),
            cases: 500,
            ..Config::default()
        })]

        /// With negative conditions read through complement facts, h_max is still a lower
        /// bound on the cheapest plan, and a relaxed dead end is a real one.
        #[test]
        fn complements_keep_h_max_admissible_and_dead_ends_real((task, state) in negative_tasks()) {
            let mut full = vec![0u64; 1];
            for (f, &s) in state.iter().enumerate() {
                crate::task::set_bit(&mut full, f as u32, s);
            }
            let mut relaxed = RelaxedTask::new(&task, CostType::Normal);
            let best = optimal(&task, &state);
            let h = relaxed.h_max(&full);
            prop_assert!(h <= best, "h_max {} above the optimal cost {}", h, best);
            prop_assert_eq!(relaxed.h_add(&full) == INFINITY, h == INFINITY);
        }

        /// Pruning dominated unary operators changes no h_add or h_max value.
        #[test]
        fn the_pruned_relaxation_gives_the_values_of_the_whole_one((task, state) in tasks()) {
            let mut full = vec![0u64; task.full_words()];
            for (f, &s) in state.iter().enumerate() {
                crate::task::set_bit(&mut full, f as u32, s);
            }
            let mut relaxed = RelaxedTask::new(&task, CostType::Normal);
            prop_assert_eq!(relaxed.h_add(&full), fixpoint(&task, &state, false));
            prop_assert_eq!(relaxed.h_max(&full), fixpoint(&task, &state, true));
        }
    }
}
