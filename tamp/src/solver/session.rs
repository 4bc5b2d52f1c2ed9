//! What both algorithms share: the compiled task, the store of real values and facts, stream
//! instances and their evaluation, optimistic instantiation, planning calls, plan checks.

use super::facts::{Fact, FactBase, Obj, Objects, Pattern, Slot, join, join_while};
use super::logic::{Facts, Logic, Need, PredKind};
use super::{
    SolverConfig, SolverError, SolverStatistics, TampFailure, TampProblem, TampSolution, TampStep,
};
use crate::stream::{Call, FluentFact, Generator, Implementation, Object, Registry};
use migu_pddl::ast::{
    Atom, Condition, Domain, Effect, InitItem, Name, Problem, Signature, Term, Typed,
};
use migu_pddl::plan::PlanStep;
use migu_pddl::{Algorithm, SearchConfig};
use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::BTreeMap;
use std::time::Instant;

/// A stream of the file that is instantiated explicitly (generators and non-oracle tests).
pub struct StreamInfo {
    pub name: String,
    pub inputs: usize,
    pub outputs: Vec<String>,
    /// Domain atoms the instantiation joins on (oracle atoms left out).
    pub domain: Vec<Pattern>,
    /// Certified atoms over inputs then outputs.
    pub certified: Vec<Pattern>,
    /// Fluent predicates the stream reads.
    pub fluents: Vec<u32>,
}

/// A test evaluated on demand.
struct Oracle {
    name: String,
    /// Input `i` is argument `perm[i]` of the certified atom.
    perm: Vec<usize>,
    /// The certified atom's arguments over the inputs.
    atom: Vec<Slot>,
    /// Domain atoms over inputs, checked before the test is called.
    domain: Vec<Pattern>,
}

/// A stream bound to real inputs.
pub struct Instance<V> {
    pub stream: usize,
    pub inputs: Vec<Obj>,
    pub fluents: Vec<Fact>,
    generator: Option<Box<dyn Generator<V>>>,
    pub exhausted: bool,
    /// Disabled for optimistic use until the next reset.
    pub disabled: bool,
    pub failures: u32,
    pub produced: Vec<Vec<Obj>>,
}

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
}

/// A plan over object ids: (action index, arguments).
pub type IdPlan = Vec<(usize, Vec<Obj>)>;

/// A need with the step whose precondition (or the goal, at `plan.len()`) uses it and the
/// fluent state there.
pub struct PlacedNeed {
    pub need: Need,
    pub state: FactBase,
}

pub struct Session<'a, V> {
    pub task: &'a TampProblem<V>,
    registry: &'a Registry<V>,
    pub config: SolverConfig,
    pub start: Instant,
    pub preds: super::facts::Predicates,
    pub kinds: Vec<PredKind>,
    pub objects: Objects<V>,
    types: FxHashMap<Obj, String>,
    pub real: FactBase,
    pub tests: FxHashMap<Fact, bool>,
    pub init_state: FactBase,
    pub streams: Vec<StreamInfo>,
    oracles: FxHashMap<u32, Oracle>,
    pub instances: Vec<Instance<V>>,
    by_key: FxHashMap<(usize, Vec<Obj>, Vec<Fact>), usize>,
    planning_domain: Domain,
    declared: FxHashSet<u32>,
    pub stats: SolverStatistics,
    counter: usize,
    /// Static facts over objects of the initial state only.
    start_facts: FactBase,
}

fn failed_name(p: &str) -> String {
    format!("{p}__failed")
}

impl<'a, V: Clone + 'static> Session<'a, V> {
    pub fn new(
        task: &'a TampProblem<V>,
        registry: &'a Registry<V>,
        config: &SolverConfig,
    ) -> Result<Self, SolverError> {
        let (domain, problem, file) = (&task.domain, &task.problem, &task.streams);
        migu_pddl::check::check_domain(domain)?;
        migu_pddl::check::check_problem(domain, problem)?;
        migu_pddl::check::check_streams(domain, file)?;
        registry.check(file).map_err(SolverError::Bind)?;

        let mut preds = super::facts::Predicates::default();
        let mut declared = FxHashSet::default();
        for p in &domain.predicates {
            declared.insert(preds.intern(&p.name.text));
        }
        let mut atoms_of_streams: Vec<&Atom> = Vec::new();
        for s in &file.streams {
            atoms_of_streams.extend(s.domain.iter().chain(&s.certified));
        }
        for a in &atoms_of_streams {
            preds.intern(&a.predicate.text);
        }
        for p in &file.predicates {
            preds.intern(&p.head.predicate.text);
        }
        let mut fluent = FxHashSet::default();
        for a in &domain.actions {
            effect_atoms(&a.effect, &mut |at| {
                fluent.insert(at.predicate.text.clone());
            });
        }
        // Oracle tests: one certified atom naming every input, the only way to get that atom.
        let mut certified_by: FxHashMap<String, usize> = FxHashMap::default();
        for s in &file.streams {
            for c in &s.certified {
                *certified_by.entry(c.predicate.text.clone()).or_default() += 1;
            }
        }
        let init_preds: FxHashSet<String> = problem
            .init
            .iter()
            .filter_map(|i| match i {
                InitItem::Fact(a) => Some(a.predicate.text.clone()),
                _ => None,
            })
            .collect();
        let derived: FxHashMap<String, usize> = domain
            .derived
            .iter()
            .enumerate()
            .map(|(i, d)| (d.head.name.text.clone(), i))
            .collect();
        let mut oracle_atoms: Vec<(String, Vec<Name>, Vec<Atom>, &Atom)> = Vec::new();
        for s in &file.streams {
            if s.is_test() && s.certified.len() == 1 && s.fluents.is_empty() {
                let c = &s.certified[0];
                let p = &c.predicate.text;
                let covers = s.inputs.iter().all(|i| {
                    c.args
                        .iter()
                        .any(|t| matches!(t, Term::Var(v) if v.text == i.text))
                });
                if covers
                    && certified_by[p] == 1
                    && !fluent.contains(p)
                    && !derived.contains_key(p)
                    && !init_preds.contains(p)
                {
                    oracle_atoms.push((s.name.text.clone(), s.inputs.clone(), s.domain.clone(), c));
                }
            }
        }
        for p in &file.predicates {
            let inputs = p
                .head
                .args
                .iter()
                .filter_map(|t| match t {
                    Term::Var(v) => Some(v.clone()),
                    _ => None,
                })
                .collect();
            let mut dom = Vec::new();
            conjunction_atoms(&p.domain, &mut dom);
            oracle_atoms.push((p.head.predicate.text.clone(), inputs, dom, &p.head));
        }

        let mut objects = Objects::default();
        let mut types = FxHashMap::default();
        for o in domain.constants.iter().chain(&problem.objects) {
            if objects.id(&o.name.text).is_some() {
                continue;
            }
            let obj = match task.values.get(&o.name.text) {
                Some(v) => Object::Value(v.clone()),
                None => Object::Symbol(o.name.text.clone()),
            };
            let id = objects.add_real(o.name.text.clone(), obj, 0);
            if let Some(t) = o.types.first() {
                types.insert(id, t.text.clone());
            }
        }
        if let Some(name) = task.values.keys().find(|n| objects.id(n).is_none()) {
            return Err(SolverError::Unsupported(format!(
                "a value is given for `{name}`, which is not an object of the problem"
            )));
        }

        let mut oracles = FxHashMap::default();
        let mut oracle_names = FxHashSet::default();
        for (name, inputs, dom, atom) in &oracle_atoms {
            let pred = preds.intern(&atom.predicate.text);
            let perm = inputs
                .iter()
                .map(|i| {
                    atom.args
                        .iter()
                        .position(|t| matches!(t, Term::Var(v) if v.text == i.text))
                        .unwrap_or(0)
                })
                .collect();
            let domain = patterns(dom, inputs, &mut preds, &objects);
            let slots = patterns(std::slice::from_ref(*atom), inputs, &mut preds, &objects)
                .remove(0)
                .args;
            oracle_names.insert(atom.predicate.text.clone());
            oracles.insert(
                pred,
                Oracle {
                    name: name.clone(),
                    perm,
                    atom: slots,
                    domain,
                },
            );
        }
        let mut kinds = vec![PredKind::Static; preds.len()];
        for (name, &r) in &derived {
            kinds[preds.intern(name) as usize] = PredKind::Derived(r);
        }
        for name in &fluent {
            let p = preds.intern(name);
            kinds.resize(preds.len(), PredKind::Static);
            kinds[p as usize] = PredKind::Fluent;
        }
        kinds.resize(preds.len(), PredKind::Static);
        for &p in oracles.keys() {
            kinds[p as usize] = PredKind::Oracle;
        }

        let mut streams = Vec::new();
        for s in &file.streams {
            let oracle = s.is_test() && oracles.values().any(|o| o.name == s.name.text);
            if oracle {
                continue;
            }
            let vars: Vec<Name> = s.inputs.iter().chain(&s.outputs).cloned().collect();
            let dom: Vec<Atom> = s
                .domain
                .iter()
                .filter(|a| !oracle_names.contains(&a.predicate.text))
                .cloned()
                .collect();
            streams.push(StreamInfo {
                name: s.name.text.clone(),
                inputs: s.inputs.len(),
                outputs: s.outputs.iter().map(|o| o.text.clone()).collect(),
                domain: patterns(&dom, &vars, &mut preds, &objects),
                certified: patterns(&s.certified, &vars, &mut preds, &objects),
                fluents: s.fluents.iter().map(|f| preds.intern(&f.text)).collect(),
            });
        }
        kinds.resize(preds.len(), PredKind::Static);

        let mut session = Session {
            task,
            registry,
            config: *config,
            start: Instant::now(),
            planning_domain: planning_domain(domain, &oracle_names),
            preds,
            kinds,
            objects,
            types,
            real: FactBase::default(),
            tests: FxHashMap::default(),
            init_state: FactBase::default(),
            streams,
            oracles,
            instances: Vec::new(),
            by_key: FxHashMap::default(),
            declared,
            stats: SolverStatistics::default(),
            counter: 0,
            start_facts: FactBase::default(),
        };
        for item in &problem.init {
            let InitItem::Fact(a) = item else { continue };
            let p = session.preds.intern(&a.predicate.text);
            session.kinds.resize(session.preds.len(), PredKind::Static);
            let args: Vec<Obj> = a
                .args
                .iter()
                .filter_map(|t| session.objects.id(&t.name().text))
                .collect();
            match session.kinds[p as usize] {
                PredKind::Fluent => {
                    session.init_state.insert((p, args));
                }
                PredKind::Static => {
                    session.real.insert((p, args));
                }
                PredKind::Oracle => {
                    session.tests.insert((p, args), true);
                }
                PredKind::Derived(_) => {
                    return Err(SolverError::Unsupported(format!(
                        "the initial state sets the derived predicate `{}`",
                        a.predicate.text
                    )));
                }
            }
        }
        let start: FxHashSet<Obj> = session
            .init_state
            .iter_sorted()
            .into_iter()
            .flat_map(|(_, a)| a.to_vec())
            .collect();
        for (p, a) in session.real.iter_sorted() {
            if a.iter().all(|o| start.contains(o)) {
                session.start_facts.insert((p, a.to_vec()));
            }
        }
        Ok(session)
    }

    /// Evaluates the oracle tests between a new value and the objects of the initial state
    /// (a new trajectory against the objects where they start, a new pose against the others'
    /// start poses): cheap, and it keeps the planner from proposing, one search at a time,
    /// every sample that a start object rules out.
    /// `certified` holds the facts just certified for the new values: the only real facts
    /// that mention them yet.
    fn test_against_start(&mut self, new: &[Obj], certified: &[Fact]) {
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

    pub fn out_of_time(&self) -> bool {
        self.start.elapsed() >= self.config.time_limit
    }

    fn instance_seed(&self, stream: usize, inputs: &[Obj], fluents: &[Fact]) -> u64 {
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
            disabled: false,
            failures: 0,
            produced: Vec::new(),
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

    fn to_object(&self, o: Obj) -> Object<V> {
        self.objects
            .real(o)
            .cloned()
            .unwrap_or_else(|| Object::Symbol(self.objects.name(o).to_string()))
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
            let generator: Box<dyn Generator<V>> = match self.registry.get(&name) {
                Some(Implementation::Stream { make, .. }) => make(&Call {
                    inputs: &inputs,
                    fluents: &fluents,
                    seed,
                }),
                Some(Implementation::Test { test, .. }) => {
                    let pass = test(&inputs);
                    Box::new(crate::stream::FnGenerator(move || {
                        if pass {
                            crate::stream::Batch::last(Vec::new())
                        } else {
                            crate::stream::Batch::done()
                        }
                    }))
                }
                _ => Box::new(crate::stream::FnGenerator(crate::stream::Batch::done)),
            };
            self.instances[i].generator = Some(generator);
        }
        let batch = self.instances[i]
            .generator
            .as_mut()
            .map_or_else(crate::stream::Batch::done, |g| g.next_batch());
        let outputs_len = self.streams[stream].outputs.len();
        let mut new = Vec::new();
        let mut made_facts: Vec<Fact> = Vec::new();
        let level = 1 + self.instances[i]
            .inputs
            .iter()
            .map(|&o| self.objects.level(o))
            .max()
            .unwrap_or(0);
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
        new
    }

    fn add_real_fact(&mut self, f: Fact) {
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
                    test(&objs)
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
        };
        let mut seen: FxHashSet<(usize, Vec<Obj>)> = FxHashSet::default();
        let mut shared: FxHashMap<(usize, Vec<Option<Obj>>), Vec<Obj>> = FxHashMap::default();
        let recursive: Vec<bool> = self
            .streams
            .iter()
            .map(|st| {
                st.certified
                    .iter()
                    .any(|c| st.domain.iter().any(|d| d.pred == c.pred))
            })
            .collect();
        let leaf: Vec<bool> = self
            .streams
            .iter()
            .map(|st| {
                !st.certified.iter().any(|c| {
                    self.streams
                        .iter()
                        .any(|other| other.domain.iter().any(|d| d.pred == c.pred))
                })
            })
            .collect();
        loop {
            let mut changed = false;
            for s in 0..self.streams.len() {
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
                        if let Some(inputs) = b.iter().copied().collect::<Option<Vec<Obj>>>()
                            && !seen.contains(&(s, inputs.clone()))
                        {
                            fresh.push(inputs);
                        }
                        fresh.len() < room
                    },
                );
                for inputs in fresh {
                    if !seen.insert((s, inputs.clone())) {
                        continue;
                    }
                    let level = u32::from(!leaf[s])
                        + inputs
                            .iter()
                            .map(|&o| self.objects.level(o))
                            .max()
                            .unwrap_or(0);
                    if level > depth {
                        continue;
                    }
                    let all_real = inputs.iter().all(|&o| !self.objects.is_optimistic(o));
                    if all_real
                        && self.streams[s].fluents.is_empty()
                        && self.existing(s, &inputs).is_some_and(|i| {
                            self.instances[i].exhausted || self.instances[i].disabled
                        })
                    {
                        continue;
                    }
                    let k = opt.instances.len();
                    let key = (recursive[s] && !all_real).then(|| {
                        let pattern = inputs
                            .iter()
                            .map(|&o| (!self.objects.is_optimistic(o)).then_some(o))
                            .collect();
                        (s, pattern)
                    });
                    let reused = key.as_ref().and_then(|k| shared.get(k)).cloned();
                    let outputs = match reused {
                        Some(outputs) => outputs,
                        None => {
                            let outputs: Vec<Obj> = (0..self.streams[s].outputs.len())
                                .map(|j| self.objects.add_optimistic(k, j, level))
                                .collect();
                            if let Some(key) = key {
                                shared.insert(key, outputs.clone());
                            }
                            outputs
                        }
                    };

                    let mut binding = inputs.clone();
                    binding.extend(&outputs);
                    for c in &self.streams[s].certified {
                        let f = c.ground(&binding);
                        let known = self.real.contains(f.0, &f.1)
                            || self.tests.get(&f).copied().unwrap_or(false);
                        if !known {
                            opt.facts.insert(f.clone());
                            opt.producers.entry(f).or_default().push(k);
                        }
                    }
                    opt.instances.push(OptInstance {
                        stream: s,
                        inputs,
                        outputs,
                    });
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

    /// Searches the planning task over real facts and, if given, optimistic ones, within
    /// `max_expansions` if given.
    pub fn search(
        &mut self,
        opt: Option<&FactBase>,
        max_expansions: Option<u64>,
    ) -> Option<IdPlan> {
        let t0 = Instant::now();
        self.stats.searches += 1;
        let problem = self.planning_problem(opt);
        let remaining = self.config.time_limit.saturating_sub(self.start.elapsed());
        let cfg = SearchConfig {
            algorithm: Algorithm::Lama,
            time_limit: Some(remaining),
            max_expansions,
        };
        let result = migu_pddl::solve(&self.planning_domain, &problem, &cfg);
        if let Ok(r) = &result {
            super::trace(|| {
                format!(
                    "search: {} objects, {} init, {:?} in {:.1} ms: {}",
                    problem.objects.len(),
                    problem.init.len(),
                    (
                        r.statistics.facts,
                        r.statistics.operators,
                        r.statistics.axioms
                    ),
                    t0.elapsed().as_secs_f64() * 1e3,
                    r.plan
                        .as_ref()
                        .map_or("none".into(), |p| p.len().to_string())
                )
            });
        }
        self.stats.search_seconds += t0.elapsed().as_secs_f64();
        let steps = match result {
            Ok(sol) => sol.plan?,
            Err(e) => {
                // The task is built from checked parts; an error here is a solver bug.
                debug_assert!(false, "planning task rejected: {e}");
                return None;
            }
        };
        let mut plan = Vec::new();
        for s in steps {
            let a = self
                .task
                .domain
                .actions
                .iter()
                .position(|x| x.name.text == s.action)?;
            let args = s
                .args
                .iter()
                .map(|n| self.objects.id(n))
                .collect::<Option<Vec<_>>>()?;
            plan.push((a, args));
        }
        Some(plan)
    }

    fn planning_problem(&self, opt: Option<&FactBase>) -> Problem {
        let p = &self.task.problem;
        let mut objects = p.objects.clone();
        let known: FxHashSet<&str> = p
            .objects
            .iter()
            .chain(&self.task.domain.constants)
            .map(|o| o.name.text.as_str())
            .collect();
        for o in 0..self.objects.len() as Obj {
            let n = self.objects.name(o);
            if !known.contains(n) {
                objects.push(Typed::untyped(n));
            }
        }
        let mut init = Vec::new();
        let mut push = |pred: &str, args: &[Obj]| {
            init.push(InitItem::Fact(Atom {
                predicate: Name::new(pred),
                args: args
                    .iter()
                    .map(|&o| Term::Const(Name::new(self.objects.name(o))))
                    .collect(),
                span: Default::default(),
            }))
        };
        for base in [Some(&self.init_state), Some(&self.real), opt]
            .into_iter()
            .flatten()
        {
            for (pr, a) in base.iter_sorted() {
                if self.declared.contains(&pr) {
                    push(self.preds.name(pr), a);
                }
            }
        }
        let mut failed: Vec<&Fact> = self
            .tests
            .iter()
            .filter(|(_, v)| !**v)
            .map(|(f, _)| f)
            .collect();
        failed.retain(|(p, _)| self.declared.contains(p));
        failed.sort();
        for (pr, a) in failed {
            push(&failed_name(self.preds.name(*pr)), a);
        }
        Problem {
            name: p.name.clone(),
            domain: p.domain.clone(),
            requirements: p.requirements.clone(),
            objects,
            init,
            goal: rewrite_condition(&p.goal, &self.oracle_names()),
            metric: None,
            source: p.source.clone(),
        }
    }

    fn oracle_names(&self) -> FxHashSet<String> {
        self.oracles
            .keys()
            .map(|&p| self.preds.name(p).to_string())
            .collect()
    }

    fn logic<'s>(&'s self, opt: Option<&'s FactBase>) -> Logic<'s, V> {
        Logic::new(
            &self.task.domain,
            &self.preds,
            &self.kinds,
            &self.objects,
            &self.types,
            Facts {
                real: &self.real,
                optimistic: opt,
                tests: &self.tests,
            },
        )
    }

    /// Replays a plan on the lifted model. Optimistically: the needs of every step and of the
    /// goal, `None` if some step does not apply. Otherwise: `Some(vec![])` iff the plan is valid
    /// on real facts alone.
    pub fn replay(&self, plan: &IdPlan, opt: Option<&FactBase>) -> Option<Vec<PlacedNeed>> {
        let optimistic = opt.is_some();
        let logic = self.logic(opt);
        let mut state = self.init_state.clone();
        let mut out = Vec::new();
        for (a, args) in plan {
            let action = &self.task.domain.actions[*a];
            let env = logic.bind(action, args);
            logic.new_state();
            let needs = logic.prove(&action.precondition, true, &env, &state, optimistic)?;
            let (next, more) = logic.apply(action, &env, &state, optimistic);
            for need in needs.into_iter().chain(more) {
                out.push(PlacedNeed {
                    need,
                    state: state.clone(),
                });
            }
            state = next;
        }
        logic.new_state();
        let needs = logic.prove(
            &self.task.problem.goal,
            true,
            &FxHashMap::default(),
            &state,
            optimistic,
        )?;
        out.extend(needs.into_iter().map(|need| PlacedNeed {
            need,
            state: state.clone(),
        }));
        Some(out)
    }

    /// The fluent facts of `state` a stream reads.
    pub fn fluents_for(&self, stream: usize, state: &FactBase) -> Vec<Fact> {
        let mut out: Vec<Fact> = Vec::new();
        for &p in &self.streams[stream].fluents {
            out.extend(state.of(p).iter().map(|a| (p, a.clone())));
        }
        out.sort();
        out
    }

    /// Re-enables every disabled instance.
    pub fn reset(&mut self) {
        for i in &mut self.instances {
            i.disabled = false;
        }
    }

    /// Checks a plan over real objects on real facts, then with the PDDL validator on the
    /// original domain (costs from the function implementations), and packages it.
    pub fn finish(&mut self, plan: &IdPlan) -> Result<TampSolution<V>, String> {
        match self.replay(plan, None) {
            Some(n) if n.is_empty() => {}
            _ => return Err("the bound plan does not hold on real facts".into()),
        }
        let steps: Vec<PlanStep> = plan
            .iter()
            .map(|(a, args)| PlanStep {
                action: self.task.domain.actions[*a].name.text.clone(),
                args: args
                    .iter()
                    .map(|&o| self.objects.name(o).to_string())
                    .collect(),
                line: 0,
            })
            .collect();
        let problem = self.real_problem(plan);
        let cost = match migu_pddl::validate::validate(&self.task.domain, &problem, &steps) {
            Ok(Ok(v)) => v.cost,
            Ok(Err(why)) => return Err(format!("the PDDL validator rejects the plan: {why}")),
            Err(e) => return Err(format!("the PDDL validator could not run: {e}")),
        };
        let mut values = BTreeMap::new();
        for (_, args) in plan {
            for &o in args {
                if let Some(Object::Value(v)) = self.objects.real(o) {
                    values.insert(self.objects.name(o).to_string(), v.clone());
                }
            }
        }
        Ok(TampSolution {
            steps: steps
                .into_iter()
                .map(|s| TampStep {
                    action: s.action,
                    args: s.args,
                })
                .collect(),
            values,
            cost,
            statistics: self.stats.clone(),
        })
    }

    /// The problem over real facts and evaluated tests, with function values for the plan.
    fn real_problem(&self, plan: &IdPlan) -> Problem {
        let mut problem = self.planning_problem(None);
        problem.goal = self.task.problem.goal.clone();
        problem.metric = self.task.problem.metric.clone();
        // Only the problem's objects and the plan's arguments matter to the plan's checks;
        // the other values would only slow the validator's quantifiers down.
        let mut keep: FxHashSet<String> = self
            .task
            .problem
            .objects
            .iter()
            .chain(&self.task.domain.constants)
            .map(|o| o.name.text.clone())
            .collect();
        for (_, args) in plan {
            keep.extend(args.iter().map(|&o| self.objects.name(o).to_string()));
        }
        problem.objects.retain(|o| keep.contains(&o.name.text));
        problem.init.retain(|i| match i {
            InitItem::Fact(a) => {
                !a.predicate.text.ends_with("__failed")
                    && a.args.iter().all(|t| keep.contains(&t.name().text))
            }
            _ => true,
        });
        let mut tests: Vec<&Fact> = self
            .tests
            .iter()
            .filter(|(_, v)| **v)
            .map(|(f, _)| f)
            .collect();
        tests.sort();
        for (p, args) in tests {
            let relevant = args.iter().all(|&o| keep.contains(self.objects.name(o)));
            if self.declared.contains(p) && relevant {
                problem.init.push(InitItem::Fact(self.atom(*p, args)));
            }
        }
        for item in &self.task.problem.init {
            if let InitItem::Value(..) = item {
                problem.init.push(item.clone());
            }
        }
        // Function values of the plan's cost terms.
        let mut seen = FxHashSet::default();
        for (a, args) in plan {
            let action = &self.task.domain.actions[*a];
            let env: FxHashMap<String, Obj> = action
                .params
                .iter()
                .zip(args)
                .map(|(p, &o)| (p.name.text.clone(), o))
                .collect();
            effect_functions(&action.effect, &mut |f| {
                if f.args.is_empty() && f.predicate.text == "total-cost" {
                    return;
                }
                let Some(Implementation::Function { eval, .. }) =
                    self.registry.get(&f.predicate.text)
                else {
                    return;
                };
                let Some(ids) = f
                    .args
                    .iter()
                    .map(|t| match t {
                        Term::Var(v) => env.get(&v.text).copied(),
                        Term::Const(c) => self.objects.id(&c.text),
                    })
                    .collect::<Option<Vec<Obj>>>()
                else {
                    return;
                };
                if seen.insert((f.predicate.text.clone(), ids.clone())) {
                    let objs: Vec<Object<V>> = ids.iter().map(|&o| self.to_object(o)).collect();
                    let atom = Atom {
                        predicate: f.predicate.clone(),
                        args: ids
                            .iter()
                            .map(|&o| Term::Const(Name::new(self.objects.name(o))))
                            .collect(),
                        span: Default::default(),
                    };
                    problem.init.push(InitItem::Value(atom, eval(&objs)));
                }
            });
        }
        problem
    }

    fn atom(&self, p: u32, args: &[Obj]) -> Atom {
        Atom {
            predicate: Name::new(self.preds.name(p)),
            args: args
                .iter()
                .map(|&o| Term::Const(Name::new(self.objects.name(o))))
                .collect(),
            span: Default::default(),
        }
    }

    /// A failure with the stream that failed most, when one did.
    pub fn failure(&self, what: &str) -> TampFailure {
        let mut worst: BTreeMap<&str, u32> = BTreeMap::new();
        for i in &self.instances {
            *worst.entry(&self.streams[i.stream].name).or_default() += i.failures;
        }
        let mut tests: BTreeMap<&str, u32> = BTreeMap::new();
        for (f, v) in &self.tests {
            if !v {
                *tests.entry(&self.oracles[&f.0].name).or_default() += 1;
            }
        }
        let top = worst
            .into_iter()
            .chain(tests)
            .filter(|(_, n)| *n > 0)
            .max_by_key(|(name, n)| (*n, std::cmp::Reverse(*name)));
        let reason = match top {
            Some((name, n)) => format!("{what}; stream `{name}` failed most ({n} times)"),
            None => what.to_string(),
        };
        TampFailure {
            reason,
            statistics: self.stats.clone(),
        }
    }
}

/// Domain atoms as patterns over `vars`; constants become fixed objects.
fn patterns(
    atoms: &[Atom],
    vars: &[Name],
    preds: &mut super::facts::Predicates,
    objects: &Objects<impl Clone>,
) -> Vec<Pattern> {
    atoms
        .iter()
        .map(|a| Pattern {
            pred: preds.intern(&a.predicate.text),
            args: a
                .args
                .iter()
                .map(|t| match t {
                    Term::Var(v) => {
                        Slot::Var(vars.iter().position(|x| x.text == v.text).unwrap_or(0))
                    }
                    Term::Const(c) => Slot::Const(objects.id(&c.text).unwrap_or(Obj::MAX)),
                })
                .collect(),
        })
        .collect()
}

fn conjunction_atoms(c: &Condition, out: &mut Vec<Atom>) {
    match c {
        Condition::And(cs) => cs.iter().for_each(|c| conjunction_atoms(c, out)),
        Condition::Atom(a) => out.push(a.clone()),
        _ => {}
    }
}

fn effect_atoms(e: &Effect, f: &mut impl FnMut(&Atom)) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| effect_atoms(e, f)),
        Effect::Forall(_, e) | Effect::When(_, e) => effect_atoms(e, f),
        Effect::Add(a) | Effect::Delete(a) => f(a),
        Effect::Numeric(..) => {}
    }
}

fn effect_functions(e: &Effect, f: &mut impl FnMut(&Atom)) {
    fn num(n: &migu_pddl::ast::NumExpr, f: &mut impl FnMut(&Atom)) {
        use migu_pddl::ast::NumExpr;
        match n {
            NumExpr::Fluent(a) => f(a),
            NumExpr::Binary(_, a, b) => {
                num(a, f);
                num(b, f);
            }
            NumExpr::Neg(a) => num(a, f),
            NumExpr::Number(_) => {}
        }
    }
    match e {
        Effect::And(es) => es.iter().for_each(|e| effect_functions(e, f)),
        Effect::Forall(_, e) | Effect::When(_, e) => effect_functions(e, f),
        Effect::Numeric(_, _, value, _) => num(value, f),
        _ => {}
    }
}

/// The domain the symbolic planner sees: oracle atoms read as "not known to have failed",
/// numeric effects dropped (plans are found unit-cost; the validator computes the cost).
fn planning_domain(domain: &Domain, oracles: &FxHashSet<String>) -> Domain {
    let mut d = domain.clone();
    for a in &mut d.actions {
        a.precondition = rewrite_condition(&a.precondition, oracles);
        a.effect = rewrite_effect(&a.effect, oracles);
    }
    for r in &mut d.derived {
        r.body = rewrite_condition(&r.body, oracles);
    }
    for p in &domain.predicates {
        if oracles.contains(&p.name.text) {
            d.predicates.push(Signature {
                name: Name::new(failed_name(&p.name.text)),
                params: p.params.clone(),
            });
        }
    }
    d.functions.clear();
    d
}

fn rewrite_effect(e: &Effect, oracles: &FxHashSet<String>) -> Effect {
    match e {
        Effect::And(es) => Effect::And(
            es.iter()
                .map(|e| rewrite_effect(e, oracles))
                .filter(|e| !matches!(e, Effect::Numeric(..)))
                .collect(),
        ),
        Effect::Forall(v, e) => Effect::Forall(v.clone(), Box::new(rewrite_effect(e, oracles))),
        Effect::When(c, e) => Effect::When(
            rewrite_condition(c, oracles),
            Box::new(rewrite_effect(e, oracles)),
        ),
        Effect::Numeric(..) => Effect::And(Vec::new()),
        other => other.clone(),
    }
}

fn rewrite_condition(c: &Condition, oracles: &FxHashSet<String>) -> Condition {
    let r = |c: &Condition| rewrite_condition(c, oracles);
    match c {
        Condition::And(cs) => Condition::And(cs.iter().map(r).collect()),
        Condition::Or(cs) => Condition::Or(cs.iter().map(r).collect()),
        Condition::Not(c) => Condition::Not(Box::new(r(c))),
        Condition::Imply(a, b) => Condition::Imply(Box::new(r(a)), Box::new(r(b))),
        Condition::Exists(v, b) => Condition::Exists(v.clone(), Box::new(r(b))),
        Condition::Forall(v, b) => Condition::Forall(v.clone(), Box::new(r(b))),
        Condition::Atom(a) if oracles.contains(&a.predicate.text) => {
            let mut failed = a.clone();
            failed.predicate = Name::new(failed_name(&a.predicate.text));
            Condition::Not(Box::new(Condition::Atom(failed)))
        }
        other => other.clone(),
    }
}
