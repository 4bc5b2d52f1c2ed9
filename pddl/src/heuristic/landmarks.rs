//! Landmarks by relaxed backchaining (after Richter, Helmert and Westphal), with
//! greedy-necessary orderings, and LAMA's landmark-count heuristic, in which accepted
//! landmarks are tracked along search paths.
//!
//! A landmark is a set of facts of which one must hold at some point of every plan:
//! one fact (a fact landmark) or up to four facts of one predicate (a disjunctive one).

use super::relaxed::RelaxedTask;
use crate::task::{Bits, GroundTask, bit};
use rustc_hash::FxHashMap;

/// Most landmarks generated; past this the graph stays as it is (still sound).
const MAX_LANDMARKS: usize = 4096;
/// Largest disjunctive landmark kept (Fast Downward uses the same bound).
const MAX_DISJUNCTION: usize = 4;

/// A landmark graph over facts.
pub struct LandmarkGraph {
    /// The facts of each landmark (sorted; one for a fact landmark).
    pub landmarks: Vec<Vec<u32>>,
    /// Landmarks ordered greedy-necessarily before each landmark.
    pub parents: Vec<Vec<u32>>,
    /// Landmarks each landmark is ordered before.
    pub children: Vec<Vec<u32>>,
    /// Whether the landmark is a goal fact.
    pub is_goal: Vec<bool>,
    /// The cheapest achiever's cost under the relaxation's cost type.
    pub cost: Vec<u32>,
}

fn intersect(a: &mut Vec<u32>, b: &[u32]) {
    a.retain(|x| b.binary_search(x).is_ok());
}

/// The predicate a fact belongs to, from its name `(pred args...)`.
fn predicate(name: &str) -> &str {
    let inner = name.strip_prefix('(').unwrap_or(name);
    inner.split([' ', ')']).next().unwrap_or(inner)
}

struct Builder<'a> {
    relaxed: &'a RelaxedTask,
    init: &'a Bits,
    graph: LandmarkGraph,
    index: FxHashMap<Vec<u32>, u32>,
    work: Vec<u32>,
}

impl Builder<'_> {
    fn add(&mut self, facts: Vec<u32>) -> u32 {
        if let Some(&i) = self.index.get(&facts) {
            return i;
        }
        let g = &mut self.graph;
        let i = g.landmarks.len() as u32;
        let cost = facts
            .iter()
            .flat_map(|&f| self.relaxed.achievers(f).map(|(_, c)| c))
            .min()
            .unwrap_or(0);
        if !facts.iter().any(|&f| bit(self.init, f)) {
            self.work.push(i);
        }
        g.landmarks.push(facts.clone());
        g.parents.push(Vec::new());
        g.children.push(Vec::new());
        g.is_goal.push(false);
        g.cost.push(cost);
        self.index.insert(facts, i);
        i
    }

    fn order(&mut self, before: u32, after: u32) {
        let g = &mut self.graph;
        if before != after && !g.parents[after as usize].contains(&before) {
            g.parents[after as usize].push(before);
            g.children[before as usize].push(after);
        }
    }
}

impl LandmarkGraph {
    /// Finds landmarks of reaching the goal from the full state `init`.
    ///
    /// Goal facts are landmarks. For a landmark not true initially, its first achievers are
    /// the achievers applicable in the relaxation before any of its facts can hold; a fact
    /// every first achiever needs is a landmark, and so is a set of facts of one predicate
    /// that meets every first achiever's preconditions. Both are ordered before it.
    pub fn new(task: &GroundTask, relaxed: &RelaxedTask, init: &Bits) -> Self {
        let graph = LandmarkGraph {
            landmarks: Vec::new(),
            parents: Vec::new(),
            children: Vec::new(),
            is_goal: Vec::new(),
            cost: Vec::new(),
        };
        let mut b = Builder {
            relaxed,
            init,
            graph,
            index: FxHashMap::default(),
            work: Vec::new(),
        };
        // Landmarks are task facts; the relaxation's complements ("f is false") only make
        // its reachability, and so the first achievers, exact on negative conditions.
        for &f in relaxed.goal().iter().filter(|&&f| relaxed.is_task_fact(f)) {
            let i = b.add(vec![f]);
            b.graph.is_goal[i as usize] = true;
        }
        let mut banned = vec![false; relaxed.num_facts()];
        while let Some(li) = b.work.pop() {
            if b.graph.landmarks.len() >= MAX_LANDMARKS {
                break;
            }
            let facts = b.graph.landmarks[li as usize].clone();
            for &f in &facts {
                banned[f as usize] = true;
            }
            let reach = relaxed.reachable_without(init, &banned);
            for &f in &facts {
                banned[f as usize] = false;
            }
            let first: Vec<&[u32]> = facts
                .iter()
                .flat_map(|&f| relaxed.achievers(f).map(|(pre, _)| pre))
                .filter(|pre| pre.iter().all(|&p| reach[p as usize]))
                .collect();
            if first.is_empty() {
                continue;
            }
            let mut shared = first[0].to_vec();
            for pre in &first[1..] {
                intersect(&mut shared, pre);
            }
            shared.retain(|&f| !facts.contains(&f) && relaxed.is_task_fact(f));
            for &p in &shared {
                let pi = b.add(vec![p]);
                b.order(pi, li);
            }
            // Disjunctive landmarks: per predicate, one precondition from every first achiever.
            let mut classes: FxHashMap<&str, Vec<u32>> = FxHashMap::default();
            for pre in &first {
                for &p in pre.iter().filter(|&&p| {
                    relaxed.is_task_fact(p) && !shared.contains(&p) && !facts.contains(&p)
                }) {
                    let set = classes
                        .entry(predicate(&task.facts[p as usize]))
                        .or_default();
                    if !set.contains(&p) {
                        set.push(p);
                    }
                }
            }
            let mut disjunctions: Vec<Vec<u32>> = classes
                .into_values()
                .map(|mut set| {
                    set.sort_unstable();
                    set
                })
                .filter(|set| {
                    (2..=MAX_DISJUNCTION).contains(&set.len())
                        && !set.iter().any(|&f| bit(init, f))
                        && first
                            .iter()
                            .all(|pre| pre.iter().any(|p| set.binary_search(p).is_ok()))
                })
                .collect();
            disjunctions.sort();
            for set in disjunctions {
                // A set containing a fact landmark says nothing new.
                if set.iter().any(|f| b.index.contains_key(&vec![*f])) {
                    continue;
                }
                let di = b.add(set);
                b.order(di, li);
            }
        }
        b.graph
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.landmarks.len()
    }

    /// Whether there are no landmarks.
    pub fn is_empty(&self) -> bool {
        self.landmarks.is_empty()
    }

    /// Words of an accepted-landmark set.
    pub fn words(&self) -> usize {
        self.landmarks.len().div_ceil(64).max(1)
    }

    fn holds(&self, i: usize, full: &Bits) -> bool {
        self.landmarks[i].iter().any(|&f| bit(full, f))
    }

    /// Landmarks accepted in the initial state: those true in it.
    pub fn initial(&self, full: &Bits, out: &mut Vec<u64>) {
        out.clear();
        out.resize(self.words(), 0);
        for i in 0..self.landmarks.len() {
            if self.holds(i, full) {
                out[i / 64] |= 1 << (i % 64);
            }
        }
    }

    /// The accepted set of a successor: the parent's, plus landmarks true now whose
    /// parents were all accepted before.
    pub fn progress(&self, parent: &[u64], full: &Bits, out: &mut Vec<u64>) {
        out.clear();
        out.extend_from_slice(parent);
        for i in 0..self.landmarks.len() {
            if !bit(parent, i as u32)
                && self.holds(i, full)
                && self.parents[i].iter().all(|&p| bit(parent, p))
            {
                out[i / 64] |= 1 << (i % 64);
            }
        }
    }

    /// Landmark-count value: cost of landmarks not accepted, plus accepted ones that
    /// are false now and still needed (goals, or ordered before an unaccepted landmark).
    pub fn value(&self, accepted: &[u64], full: &Bits) -> u32 {
        let mut h = 0u32;
        for i in 0..self.landmarks.len() {
            let needed = !bit(accepted, i as u32)
                || (!self.holds(i, full)
                    && (self.is_goal[i] || self.children[i].iter().any(|&c| !bit(accepted, c))));
            if needed {
                h = h.saturating_add(self.cost[i]);
            }
        }
        h
    }
}
