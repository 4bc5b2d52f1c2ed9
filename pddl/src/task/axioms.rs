//! Evaluating the axioms of a state by propagation: an axiom is looked at only when a fact
//! it watches becomes true, not once per pass over every axiom. A task with thousands of
//! axioms whose bodies name a few facts each (a collision test per trajectory and pose, in
//! a task-and-motion planning domain) has most of them idle in any one state.

use super::{Axiom, Bits, bit, holds, set_bit};
use std::cell::RefCell;

/// Which axioms each fact wakes, and each axiom's layer.
#[derive(Debug, Clone, Default)]
pub struct AxiomIndex {
    /// The axioms a fact wakes when true, as ranges of `watchers` (CSR by fact).
    starts: Vec<u32>,
    watchers: Vec<u32>,
    /// Each axiom's layer.
    layer: Vec<u32>,
    /// Per layer, the axioms with no positive body literal: looked at once per state.
    unwatched: Vec<Vec<u32>>,
}

thread_local! {
    /// Per-layer work lists, kept between states.
    static QUEUES: RefCell<Vec<Vec<u32>>> = const { RefCell::new(Vec::new()) };
}

impl AxiomIndex {
    /// The index of axioms ordered by layer (`layer_starts` as in the task), over `facts`
    /// facts. An axiom watches every positive body literal derived in its own layer (it
    /// can fire only once the last of them holds), else one positive body literal (of a
    /// lower layer or a state variable, final by the time its layer is evaluated): one
    /// that `varies` (a derived fact or one an operator changes) if it has one, since a
    /// fact true in every state would wake the axiom in every state.
    pub fn new(
        axioms: &[Axiom],
        layer_starts: &[usize],
        facts: usize,
        varies: impl Fn(u32) -> bool,
    ) -> AxiomIndex {
        let layers = layer_starts.len().saturating_sub(1);
        let mut layer = vec![0u32; axioms.len()];
        let mut head_layer = vec![u32::MAX; facts];
        for (l, w) in layer_starts.windows(2).enumerate() {
            for a in w[0]..w[1] {
                layer[a] = l as u32;
                head_layer[axioms[a].head as usize] = l as u32;
            }
        }
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let mut unwatched = vec![Vec::new(); layers];
        for (a, ax) in axioms.iter().enumerate() {
            let l = layer[a];
            let positive = ax.body.iter().filter(|x| x.is_positive());
            let in_layer: Vec<u32> = positive
                .clone()
                .map(|x| x.fact())
                .filter(|&f| head_layer[f as usize] == l)
                .collect();
            if !in_layer.is_empty() {
                pairs.extend(in_layer.into_iter().map(|f| (f, a as u32)));
            } else if let Some(x) = positive
                .clone()
                .find(|x| varies(x.fact()))
                .or_else(|| positive.clone().next())
            {
                pairs.push((x.fact(), a as u32));
            } else if (l as usize) < layers {
                unwatched[l as usize].push(a as u32);
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut starts = vec![0u32; facts + 1];
        for &(f, _) in &pairs {
            starts[f as usize + 1] += 1;
        }
        for f in 0..facts {
            starts[f + 1] += starts[f];
        }
        AxiomIndex {
            starts,
            watchers: pairs.into_iter().map(|(_, a)| a).collect(),
            layer,
            unwatched,
        }
    }

    fn woken(&self, f: u32) -> &[u32] {
        let f = f as usize;
        match (self.starts.get(f), self.starts.get(f + 1)) {
            (Some(&a), Some(&b)) => &self.watchers[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Derives, in `full` (base facts set, derived facts clear), every fact the axioms
    /// derive: layer by layer, each layer's work list seeded by the true facts of the base
    /// state and the facts derived below it.
    pub fn derive(&self, axioms: &[Axiom], base_words: usize, full: &mut Bits) {
        let layers = self.unwatched.len();
        if layers == 0 {
            return;
        }
        QUEUES.with(|q| {
            let mut queues = q.borrow_mut();
            queues.resize_with(layers, Vec::new);
            queues.iter_mut().for_each(Vec::clear);
            let wake = |queues: &mut [Vec<u32>], f: u32| {
                for &a in self.woken(f) {
                    queues[self.layer[a as usize] as usize].push(a);
                }
            };
            for (w, &word) in full.iter().take(base_words).enumerate() {
                let mut bits = word;
                while bits != 0 {
                    let f = (w * 64) as u32 + bits.trailing_zeros();
                    wake(&mut queues, f);
                    bits &= bits - 1;
                }
            }
            for l in 0..layers {
                queues[l].extend_from_slice(&self.unwatched[l]);
                while let Some(a) = queues[l].pop() {
                    let ax = &axioms[a as usize];
                    if bit(full, ax.head) || !ax.body.iter().all(|&x| holds(full, x)) {
                        continue;
                    }
                    set_bit(full, ax.head, true);
                    wake(&mut queues, ax.head);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::Literal;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    /// Every pass over every axiom of a layer until none fires: the definition.
    fn naive(axioms: &[Axiom], layer_starts: &[usize], full: &mut Bits) {
        for layer in layer_starts.windows(2) {
            loop {
                let mut changed = false;
                for ax in &axioms[layer[0]..layer[1]] {
                    if !bit(full, ax.head) && ax.body.iter().all(|&l| holds(full, l)) {
                        set_bit(full, ax.head, true);
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
        }
    }

    /// Stratified axioms over `base` state variables and derived facts in `layers` layers:
    /// positive literals on anything up to the head's layer, negative ones below it.
    fn stratified() -> impl Strategy<Value = (usize, Vec<Axiom>, Vec<usize>, Vec<bool>)> {
        (1usize..70, 1usize..90, 1usize..5).prop_flat_map(|(base, derived, layers)| {
            let layer_of = proptest::collection::vec(0..layers, derived);
            let rules = proptest::collection::vec(
                (
                    0..derived,
                    proptest::collection::vec((0..base + derived, any::<bool>()), 0..4),
                ),
                0..200,
            );
            let state = proptest::collection::vec(any::<bool>(), base);
            (Just(base), layer_of, rules, state, Just(layers)).prop_map(
                |(base, layer_of, rules, state, layers)| {
                    let level = |f: usize| {
                        if f < base {
                            None
                        } else {
                            Some(layer_of[f - base])
                        }
                    };
                    let mut by_layer: Vec<Vec<Axiom>> = vec![Vec::new(); layers];
                    for (head, body) in rules {
                        let l = layer_of[head];
                        let body = body
                            .into_iter()
                            .filter_map(|(f, positive)| match level(f) {
                                None => Some(Literal::new(f as u32, positive)),
                                Some(k) if k < l || (k == l && positive) => {
                                    Some(Literal::new(f as u32, positive))
                                }
                                Some(_) => None,
                            })
                            .collect();
                        by_layer[l].push(Axiom {
                            body,
                            head: (base + head) as u32,
                        });
                    }
                    let mut starts = vec![0];
                    let mut axioms = Vec::new();
                    for l in by_layer {
                        axioms.extend(l);
                        starts.push(axioms.len());
                    }
                    (base, axioms, starts, state)
                },
            )
        })
    }

    proptest! {
        #![proptest_config(Config {
            rng_seed: RngSeed::Fixed(20_261_223),
            cases: 400,
            ..Config::default()
        })]
        #[test]
        fn propagation_derives_what_the_fixpoint_derives(
            (base, axioms, starts, state) in stratified()
        ) {
            let facts = base + 90;
            let words = facts.div_ceil(64);
            let mut a = vec![0u64; words];
            for (f, &on) in state.iter().enumerate() {
                set_bit(&mut a, f as u32, on);
            }
            let mut b = a.clone();
            naive(&axioms, &starts, &mut a);
            let varies = |f: u32| f % 3 != 0;
            AxiomIndex::new(&axioms, &starts, facts, varies).derive(&axioms, base.div_ceil(64), &mut b);
            prop_assert_eq!(a, b);
        }
    }
}
