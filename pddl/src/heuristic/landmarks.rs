//! Fact landmarks by relaxed backchaining, with greedy-necessary orderings, and the
//! landmark-count heuristic of LAMA (accepted landmarks tracked along search paths).

use super::relaxed::RelaxedTask;
use crate::task::{Bits, bit};
use rustc_hash::FxHashMap;

/// Most landmarks generated; past this the graph stays as it is (still sound).
const MAX_LANDMARKS: usize = 4096;

/// A landmark graph over facts.
pub struct LandmarkGraph {
    /// The fact of each landmark.
    pub facts: Vec<u32>,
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

impl LandmarkGraph {
    /// Finds landmarks of reaching the goal from the state `init` (a full state).
    ///
    /// A goal fact is a landmark; for a landmark `l` not true initially, the facts every
    /// first achiever of `l` needs (achievers applicable in the relaxation before `l`
    /// can hold) are landmarks ordered before `l`.
    pub fn new(relaxed: &RelaxedTask, init: &Bits) -> Self {
        let mut g = LandmarkGraph {
            facts: Vec::new(),
            parents: Vec::new(),
            children: Vec::new(),
            is_goal: Vec::new(),
            cost: Vec::new(),
        };
        let mut index: FxHashMap<u32, u32> = FxHashMap::default();
        let mut work = Vec::new();
        let add = |g: &mut LandmarkGraph,
                   index: &mut FxHashMap<u32, u32>,
                   work: &mut Vec<u32>,
                   f: u32|
         -> u32 {
            if let Some(&i) = index.get(&f) {
                return i;
            }
            let i = g.facts.len() as u32;
            g.facts.push(f);
            g.parents.push(Vec::new());
            g.children.push(Vec::new());
            g.is_goal.push(false);
            let cost = relaxed.achievers(f).map(|(_, c)| c).min().unwrap_or(0);
            g.cost.push(cost);
            index.insert(f, i);
            if !bit(init, f) {
                work.push(i);
            }
            i
        };
        for &f in relaxed.goal() {
            let i = add(&mut g, &mut index, &mut work, f);
            g.is_goal[i as usize] = true;
        }
        while let Some(li) = work.pop() {
            if g.facts.len() >= MAX_LANDMARKS {
                break;
            }
            let f = g.facts[li as usize];
            let reach = relaxed.reachable_without(init, f);
            let mut shared: Option<Vec<u32>> = None;
            for (pre, _) in relaxed.achievers(f) {
                if pre.iter().all(|&p| reach[p as usize]) {
                    match &mut shared {
                        None => shared = Some(pre.to_vec()),
                        Some(s) => intersect(s, pre),
                    }
                }
            }
            for p in shared.unwrap_or_default() {
                if p == f {
                    continue;
                }
                let pi = add(&mut g, &mut index, &mut work, p);
                if !g.parents[li as usize].contains(&pi) {
                    g.parents[li as usize].push(pi);
                    g.children[pi as usize].push(li);
                }
            }
        }
        g
    }

    /// Number of landmarks.
    pub fn len(&self) -> usize {
        self.facts.len()
    }

    /// Whether there are no landmarks.
    pub fn is_empty(&self) -> bool {
        self.facts.is_empty()
    }

    /// Words of an accepted-landmark set.
    pub fn words(&self) -> usize {
        self.facts.len().div_ceil(64).max(1)
    }

    /// Landmarks accepted in the initial state: those true in it.
    pub fn initial(&self, full: &Bits, out: &mut Vec<u64>) {
        out.clear();
        out.resize(self.words(), 0);
        for (i, &f) in self.facts.iter().enumerate() {
            if bit(full, f) {
                out[i / 64] |= 1 << (i % 64);
            }
        }
    }

    /// The accepted set of a successor: the parent's, plus landmarks true now whose
    /// parents were all accepted before.
    pub fn progress(&self, parent: &[u64], full: &Bits, out: &mut Vec<u64>) {
        out.clear();
        out.extend_from_slice(parent);
        for (i, &f) in self.facts.iter().enumerate() {
            if !bit(parent, i as u32)
                && bit(full, f)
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
        for (i, &f) in self.facts.iter().enumerate() {
            let needed = if !bit(accepted, i as u32) {
                true
            } else {
                !bit(full, f)
                    && (self.is_goal[i] || self.children[i].iter().any(|&c| !bit(accepted, c)))
            };
            if needed {
                h = h.saturating_add(self.cost[i]);
            }
        }
        h
    }
}
