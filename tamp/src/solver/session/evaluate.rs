//! Evaluating streams: instances bound to real values, calls of their generators (the
//! outputs become real objects and facts), and tests evaluated on demand.

use super::*;

impl<V: Clone + 'static> Session<'_, V> {
    /// Evaluates the oracle tests between a new value and the objects of the initial state
    /// (a new trajectory against the objects where they start, a new pose against the others'
    /// start poses): cheap, and it keeps the planner from proposing, one search at a time,
    /// every sample that a start object rules out.
    /// `certified` holds the facts just certified for the new values: the only real facts
    /// that mention them yet.
    pub(super) fn test_against_start(&mut self, new: &[Obj], certified: &[Fact]) {
        let mut preds: Vec<u32> = self.oracles.keys().copied().collect();
        preds.sort_unstable();
        for &x in new {
            let mut mine = FactBase::default();
            for f in certified.iter().filter(|f| f.1.contains(&x)) {
                mine.insert(f.clone());
            }
            for &pred in &preds {
                let oracle = &self.oracles[&pred];
                let n = oracle.perm.len();
                let mut facts = Vec::new();
                for k in 0..n {
                    let fixed: Vec<Pattern> = oracle
                        .domain
                        .iter()
                        .map(|p| Pattern {
                            pred: p.pred,
                            args: p
                                .args
                                .iter()
                                .map(|s| match *s {
                                    Slot::Var(v) if v == k => Slot::Const(x),
                                    other => other,
                                })
                                .collect(),
                        })
                        .collect();
                    if !fixed.iter().any(|p| p.args.contains(&Slot::Const(x))) {
                        continue;
                    }
                    for b in join(&fixed, &[&self.start_facts, &mine], n) {
                        let inputs: Vec<Obj> = (0..n)
                            .map(|i| if i == k { Some(x) } else { b[i] })
                            .collect::<Option<_>>()
                            .unwrap_or_default();
                        if inputs.len() != n {
                            continue;
                        }
                        let args = oracle
                            .atom
                            .iter()
                            .map(|s| match *s {
                                Slot::Var(i) => inputs[i],
                                Slot::Const(c) => c,
                            })
                            .collect();
                        facts.push((pred, args));
                    }
                }
                for f in facts {
                    self.test(&f);
                }
            }
        }
    }

    pub(super) fn instance_seed(&self, stream: usize, inputs: &[Obj], fluents: &[Fact]) -> u64 {
        let mut text = self.streams[stream].name.clone();
        for &i in inputs {
            text.push(' ');
            text.push_str(self.objects.name(i));
        }
        for (p, a) in fluents {
            text.push_str(&format!(" {}", self.preds.name(*p)));
            for &o in a {
                text.push(' ');
                text.push_str(self.objects.name(o));
            }
        }
        // FNV-1a, then a splitmix step with the solver seed.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
        let mut z = h ^ self.config.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// The instance of `stream` on real `inputs` (and fluent facts), created if new.
    pub fn instance(&mut self, stream: usize, inputs: Vec<Obj>, fluents: Vec<Fact>) -> usize {
        let key = (stream, inputs, fluents);
        if let Some(&i) = self.by_key.get(&key) {
            return i;
        }
        let i = self.instances.len();
        self.instances.push(Instance {
            stream,
            inputs: key.1.clone(),
            fluents: key.2.clone(),
            generator: None,
            exhausted: false,
            spent: false,
            disabled: false,
            failures: 0,
            calls: 0,
            produced: Vec::new(),
            unbound: Default::default(),
        });
        self.by_key.insert(key, i);
        i
    }

    /// The instance on real inputs without fluents, if it exists.
    pub fn existing(&self, stream: usize, inputs: &[Obj]) -> Option<usize> {
        self.by_key
            .get(&(stream, inputs.to_vec(), Vec::new()))
            .copied()
    }

    pub(super) fn to_object(&self, o: Obj) -> Object<V> {
        self.objects
            .real(o)
            .cloned()
            .unwrap_or_else(|| Object::Symbol(self.objects.name(o).to_string()))
    }

    /// A fresh output of instance `i` for a skeleton's binding: one a call returned and no
    /// binding took yet, else the first of a new call's.
    pub fn next_fresh(&mut self, i: usize) -> Option<Vec<Obj>> {
        if let Some(t) = self.instances[i].unbound.pop_front() {
            return Some(t);
        }
        let mut new = self.call(i).into_iter();
        let first = new.next();
        self.instances[i].unbound.extend(new);
        first
    }

    /// Calls an instance once; returns the new output tuples (already real, facts added).
    pub fn call(&mut self, i: usize) -> Vec<Vec<Obj>> {
        if self.instances[i].exhausted {
            return Vec::new();
        }
        let t0 = Instant::now();
        let stream = self.instances[i].stream;
        let info = &self.streams[stream];
        let name = info.name.clone();
        let inputs: Vec<Object<V>> = self.instances[i]
            .inputs
            .iter()
            .map(|&o| self.to_object(o))
            .collect();
        if self.instances[i].generator.is_none() {
            let fluents: Vec<FluentFact<V>> = self.instances[i]
                .fluents
                .iter()
                .map(|(p, args)| FluentFact {
                    predicate: self.preds.name(*p).to_string(),
                    args: args
                        .iter()
                        .map(|&o| (self.objects.name(o).to_string(), self.to_object(o)))
                        .collect(),
                })
                .collect();
            let seed = self.instance_seed(
                stream,
                &self.instances[i].inputs,
                &self.instances[i].fluents,
            );
            let made: Result<Box<dyn Generator<V>>, _> = match self.registry.get(&name) {
                Some(Implementation::Stream { make, .. }) => make(&Call {
                    stream: &name,
                    inputs: &inputs,
                    fluents: &fluents,
                    seed,
                }),
                Some(Implementation::Test { test, .. }) => test(&name, &inputs).map(|pass| {
                    Box::new(crate::stream::FnGenerator(move || {
                        if pass {
                            crate::stream::Batch::last(Vec::new())
                        } else {
                            crate::stream::Batch::done()
                        }
                    })) as Box<dyn Generator<V>>
                }),
                _ => Ok(Box::new(crate::stream::FnGenerator(
                    crate::stream::Batch::done,
                ))),
            };
            let generator = made.unwrap_or_else(|e| {
                self.stream_error.get_or_insert(e);
                Box::new(crate::stream::FnGenerator(crate::stream::Batch::done))
            });
            self.instances[i].generator = Some(generator);
        }
        let batch = self.instances[i]
            .generator
            .as_mut()
            .map_or_else(crate::stream::Batch::done, |g| g.next_batch());
        let outputs_len = self.streams[stream].outputs.len();
        let mut new = Vec::new();
        let mut made_facts: Vec<Fact> = Vec::new();
        let level = Level::of_output(
            self.instances[i]
                .inputs
                .iter()
                .map(|&o| self.objects.level(o)),
            self.instances[i].calls,
            true,
        );
        self.instances[i].calls += 1;
        for tuple in batch.outputs {
            if tuple.len() != outputs_len {
                continue;
            }
            let mut ids = Vec::with_capacity(outputs_len);
            for (k, v) in tuple.into_iter().enumerate() {
                let base = self.streams[stream].outputs[k]
                    .trim_start_matches('?')
                    .to_string();
                let name = loop {
                    self.counter += 1;
                    let n = format!("{base}#{}", self.counter);
                    if self.objects.id(&n).is_none() {
                        break n;
                    }
                };
                ids.push(self.objects.add_real(name, Object::Value(v), level));
                self.stats.values += 1;
            }
            let mut binding = self.instances[i].inputs.clone();
            binding.extend(&ids);
            let certified: Vec<Fact> = self.streams[stream]
                .certified
                .iter()
                .map(|c| c.ground(&binding))
                .collect();
            for f in &certified {
                self.add_real_fact(f.clone());
            }
            made_facts.extend(certified);
            new.push(ids);
        }
        let inst = &mut self.instances[i];
        inst.exhausted = batch.exhausted;
        inst.spent = batch.exhausted && batch.spent;
        if batch.exhausted && batch.in_any_state && inst.produced.is_empty() && new.is_empty() {
            let key = (inst.stream, inst.inputs.clone());
            self.dead_in_any_state.insert(key);
        }
        if new.is_empty() && outputs_len > 0 || (outputs_len == 0 && new.is_empty()) {
            inst.failures += 1;
        }
        inst.produced.extend(new.iter().cloned());
        let e = self.stats.evaluations.entry(name).or_default();
        e.0 += 1;
        e.1 += usize::from(!new.is_empty());
        self.stats.sampling_seconds += t0.elapsed().as_secs_f64();
        let made: Vec<Obj> = new.iter().flatten().copied().collect();
        self.test_against_start(&made, &made_facts);
        self.register_alike(i, &new);
        new
    }

    /// The lineage of an output: a hash of its stream, its slot and its inputs' lineages.
    fn lineage_of(&self, stream: usize, slot: usize, inputs: &[Obj]) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ (stream as u64) << 32 ^ slot as u64;
        for &o in inputs {
            let x = self.lineage.get(&o).copied().unwrap_or(u64::from(o));
            h = (h ^ x).wrapping_mul(0x0100_0000_01b3).rotate_left(17);
        }
        h
    }

    /// Records new output tuples of instance `i` by lineage, and tries on them the tests
    /// that failed for good on values alike ([`Session::generalize`]).
    fn register_alike(&mut self, i: usize, new: &[Vec<Obj>]) {
        let stream = self.instances[i].stream;
        let inputs = &self.instances[i].inputs;
        let lineages: Vec<u64> = (0..self.streams[stream].outputs.len())
            .map(|slot| self.lineage_of(stream, slot, inputs))
            .collect();
        let mut made = Vec::new();
        for tuple in new {
            for (&o, &l) in tuple.iter().zip(&lineages) {
                self.lineage.insert(o, l);
                self.alike.entry(l).or_default().push(o);
                made.push((o, l));
            }
        }
        let mut facts = Vec::new();
        for (o, l) in made {
            for (pred, args) in &self.generalized {
                for (k, a) in args.iter().enumerate() {
                    if *a != o && self.lineage.get(a) == Some(&l) {
                        let mut swapped = args.clone();
                        swapped[k] = o;
                        facts.push((*pred, swapped));
                    }
                }
            }
        }
        for f in facts {
            self.test(&f);
        }
    }

    /// A test that failed for good on a skeleton's values: tried at once on the values
    /// alike each of them (one argument swapped at a time), and on those made later. The
    /// values of one lineage are alike (approaches to the poses one sampler gives on one
    /// surface, with grasps of one object): without this, a search would propose each in
    /// turn against the value that ruled out the others, since a test not yet evaluated
    /// is assumed to pass.
    pub fn generalize(&mut self, fact: &Fact) {
        let (pred, args) = fact;
        let mut facts = Vec::new();
        for (k, a) in args.iter().enumerate() {
            let Some(l) = self.lineage.get(a) else {
                continue;
            };
            for &o in self.alike.get(l).into_iter().flatten() {
                if o != *a {
                    let mut swapped = args.clone();
                    swapped[k] = o;
                    facts.push((*pred, swapped));
                }
            }
        }
        self.generalized.push(fact.clone());
        for f in facts {
            self.test(&f);
        }
    }

    pub(super) fn add_real_fact(&mut self, f: Fact) {
        match self.kinds.get(f.0 as usize) {
            Some(PredKind::Oracle) => {
                self.tests.insert(f, true);
            }
            _ => {
                self.real.insert(f);
            }
        }
    }

    /// Evaluates an oracle atom on real objects (cached).
    pub fn test(&mut self, fact: &Fact) -> bool {
        if let Some(&v) = self.tests.get(fact) {
            return v;
        }
        let t0 = Instant::now();
        let oracle = &self.oracles[&fact.0];
        let inputs: Vec<Obj> = oracle.perm.iter().map(|&k| fact.1[k]).collect();
        let domain_ok = oracle.domain.iter().all(|p| {
            let (q, a) = p.ground(&inputs);
            self.real.contains(q, &a) || self.tests.get(&(q, a)).copied().unwrap_or(false)
        });
        let name = oracle.name.clone();
        let value = domain_ok
            && match self.registry.get(&name) {
                Some(Implementation::Test { test, .. }) => {
                    let objs: Vec<Object<V>> = inputs.iter().map(|&o| self.to_object(o)).collect();
                    test(&name, &objs).unwrap_or_else(|e| {
                        self.stream_error.get_or_insert(e);
                        false
                    })
                }
                _ => false,
            };
        self.tests.insert(fact.clone(), value);
        let e = self.stats.evaluations.entry(name).or_default();
        e.0 += 1;
        e.1 += usize::from(value);
        self.stats.sampling_seconds += t0.elapsed().as_secs_f64();
        value
    }
}
