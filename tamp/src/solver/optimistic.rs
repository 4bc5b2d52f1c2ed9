//! Optimistic instantiation: every stream whose domain holds gets placeholder outputs, up to a
//! depth, so the planner can plan with values not sampled yet.

use super::facts::{Fact, FactBase, Level, Obj, join_while};
use super::session::Session;
use rustc_hash::{FxHashMap, FxHashSet};
use std::time::Instant;

/// An optimistic instance of this iteration.
pub struct OptInstance {
    pub stream: usize,
    pub inputs: Vec<Obj>,
    pub outputs: Vec<Obj>,
}

/// The optimistic facts of one iteration.
pub struct Optimistic {
    pub facts: FactBase,
    pub instances: Vec<OptInstance>,
    /// The instances certifying each optimistic fact, in instantiation order (more than one
    /// only where a placeholder is shared).
    pub producers: FxHashMap<Fact, Vec<usize>>,
    /// Whether `max_optimistic` cut the instantiation short.
    pub truncated: bool,
    /// Whether an instance within the depth was left out for its complexity alone: a deeper
    /// search may still find a plan.
    pub deferred: bool,
}

impl<V: Clone + 'static> Session<'_, V> {
    /// Optimistic instances of every stream whose domain holds, up to `depth`.
    ///
    /// A placeholder stands for one instance's output, except for a *recursive* stream (one
    /// whose certified facts feed its own domain, as stacking a pose on a pose): its instances
    /// on optimistic inputs share one placeholder per pattern of real inputs, as PDDLStream's
    /// shared optimistic objects do. Otherwise every chain is a new object and the count grows
    /// as the number of objects to the power of the depth (a four-block tower never fits the
    /// budget). The skeleton picks, for a shared placeholder, the instance the plan's facts
    /// name. A *leaf* stream (whose outputs no other generator reads, as a motion) adds no
    /// depth: it cannot start a chain.
    pub fn optimistic(&mut self, depth: u32) -> Optimistic {
        let t0 = Instant::now();
        self.objects.clear_optimistic();
        let mut opt = Optimistic {
            facts: FactBase::default(),
            instances: Vec::new(),
            producers: FxHashMap::default(),
            truncated: false,
            deferred: false,
        };
        // Input tuples already considered, per stream (looked up by slice, without copying).
        let mut seen: Vec<FxHashSet<Vec<Obj>>> = vec![FxHashSet::default(); self.streams.len()];
        let mut buf: Vec<Obj> = Vec::new();
        let mut shared: FxHashMap<(usize, Vec<Option<Obj>>), Vec<Obj>> = FxHashMap::default();
        loop {
            let mut changed = false;
            for (s, seen_s) in seen.iter_mut().enumerate() {
                if self.replaced.contains(&s) {
                    continue; // a motion in halves: made when a plan uses it
                }
                // New bindings only, and no more than the budget has room for: with
                // thousands of configurations, the pairs alone would take seconds to list.
                let room = self
                    .config
                    .max_optimistic
                    .saturating_sub(opt.instances.len());
                if room == 0 {
                    opt.truncated = true;
                    break;
                }
                let mut fresh: Vec<Vec<Obj>> = Vec::new();
                join_while(
                    &self.streams[s].domain,
                    &[&self.real, &opt.facts],
                    self.streams[s].inputs,
                    &mut |b| {
                        buf.clear();
                        buf.extend(b.iter().map_while(|o| *o));
                        if buf.len() == b.len() && !seen_s.contains(buf.as_slice()) {
                            fresh.push(buf.clone());
                        }
                        fresh.len() < room
                    },
                );
                for inputs in fresh {
                    if !seen_s.insert(inputs.clone()) {
                        continue;
                    }
                    let all_real = inputs.iter().all(|&o| !self.objects.is_optimistic(o));
                    let existing = all_real.then(|| self.existing(s, &inputs)).flatten();
                    let calls = existing.map_or(0, |i| self.instances[i].calls);
                    let level = self.level_of(s, &inputs, calls);
                    if level.depth > depth.min(self.config.max_depth) {
                        continue;
                    }
                    if level.complexity > depth {
                        opt.deferred = true;
                        continue;
                    }
                    if self.streams[s].fluents.is_empty()
                        && existing.is_some_and(|i| {
                            self.instances[i].exhausted || self.instances[i].disabled
                        })
                    {
                        continue;
                    }
                    if all_real && self.dead_in_any_state.contains(&(s, inputs.clone())) {
                        continue;
                    }
                    let key = (self.streams[s].recursive && !all_real).then(|| {
                        let pattern = inputs
                            .iter()
                            .map(|&o| (!self.objects.is_optimistic(o)).then_some(o))
                            .collect();
                        (s, pattern)
                    });
                    let reused = key.as_ref().and_then(|k| shared.get(k)).cloned();
                    let outputs = self.push_optimistic(&mut opt, s, inputs, reused, level);
                    if let Some(key) = key {
                        shared.entry(key).or_insert(outputs);
                    }
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        super::trace(|| {
            let mut counts = vec![0usize; self.streams.len()];
            for i in &opt.instances {
                counts[i.stream] += 1;
            }
            let parts: Vec<String> = self
                .streams
                .iter()
                .zip(&counts)
                .map(|(s, c)| format!("{}={c}", s.name))
                .collect();
            format!(
                "optimistic depth {depth} in {:.1} ms: {}",
                t0.elapsed().as_secs_f64() * 1e3,
                parts.join(" ")
            )
        });
        opt
    }

    /// The level of an optimistic output of stream `s` on `inputs`: one deeper than its
    /// deepest input, except for a leaf stream, which starts no chain; as complex as the next
    /// call of its instance on real inputs would make it.
    pub fn instance_level(&self, s: usize, inputs: &[Obj]) -> Level {
        let calls = inputs
            .iter()
            .all(|&o| !self.objects.is_optimistic(o))
            .then(|| self.existing(s, inputs))
            .flatten()
            .map_or(0, |i| self.instances[i].calls);
        self.level_of(s, inputs, calls)
    }

    /// The level of an output of stream `s` on `inputs` after `calls` calls of its instance.
    fn level_of(&self, s: usize, inputs: &[Obj], calls: u32) -> Level {
        Level::of_output(
            inputs.iter().map(|&o| self.objects.level(o)),
            calls,
            !self.streams[s].leaf,
        )
    }

    /// Adds an optimistic instance of stream `s` on `inputs` to `opt`: its outputs (`outputs`,
    /// or new placeholders at `level`) and the facts it certifies that are not known yet.
    pub fn push_optimistic(
        &mut self,
        opt: &mut Optimistic,
        s: usize,
        inputs: Vec<Obj>,
        outputs: Option<Vec<Obj>>,
        level: Level,
    ) -> Vec<Obj> {
        let k = opt.instances.len();
        let outputs = outputs.unwrap_or_else(|| {
            (0..self.streams[s].outputs.len())
                .map(|j| self.objects.add_optimistic(k, j, level))
                .collect()
        });
        let mut binding = inputs.clone();
        binding.extend(&outputs);
        for c in &self.streams[s].certified {
            let f = c.ground(&binding);
            let known =
                self.real.contains(f.0, &f.1) || self.tests.get(&f).copied().unwrap_or(false);
            if !known {
                opt.facts.insert(f.clone());
                opt.producers.entry(f).or_default().push(k);
            }
        }
        opt.instances.push(OptInstance {
            stream: s,
            inputs,
            outputs: outputs.clone(),
        });
        outputs
    }
}
