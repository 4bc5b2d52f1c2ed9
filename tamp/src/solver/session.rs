//! What both algorithms share: the compiled task, the store of real values and facts, stream
//! instances and their evaluation, optimistic instantiation, planning calls, plan checks.

use super::facts::{Fact, FactBase, Level, Obj, Objects, Pattern, Slot, join};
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

mod evaluate;
mod halves;
mod planning;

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
    /// Whether a fact it certifies feeds its own domain (stacking a pose on a pose).
    pub recursive: bool,
    /// Whether no generator reads what it certifies (a motion): it adds no depth.
    pub leaf: bool,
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
    /// Exhausted at a budget, not by a proof ([`crate::stream::Batch::spent`]).
    pub spent: bool,
    /// Disabled for optimistic use until the next reset.
    pub disabled: bool,
    pub failures: u32,
    /// Calls made so far: each makes the outputs of the next one more complex.
    pub calls: u32,
    pub produced: Vec<Vec<Obj>>,
    /// Tuples of a call that returned several, not yet handed to a skeleton's binding: the
    /// next re-ask takes one of these before it calls again (a second way in of one IK call).
    pub unbound: std::collections::VecDeque<Vec<Obj>>,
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
    /// Each stream output's lineage: its stream, output slot and the lineage of its inputs
    /// (an object of the problem stands for itself). Values of one lineage are alike.
    lineage: FxHashMap<Obj, u64>,
    /// The values of each lineage, in the order they were made.
    alike: FxHashMap<u64, Vec<Obj>>,
    /// Tests that failed on a skeleton's values for good, tried on every value alike.
    generalized: Vec<Fact>,
    pub init_state: FactBase,
    pub streams: Vec<StreamInfo>,
    oracles: FxHashMap<u32, Oracle>,
    pub instances: Vec<Instance<V>>,
    by_key: FxHashMap<(usize, Vec<Obj>, Vec<Fact>), usize>,
    /// Stream and inputs exhausted with nothing produced whatever the fluents
    /// ([`crate::stream::Batch::done_in_any_state`]).
    pub dead_in_any_state: rustc_hash::FxHashSet<(usize, Vec<Obj>)>,
    planning_domain: Domain,
    /// The planning domain with its motions in halves, for optimistic searches.
    split: Option<halves::SplitDomain>,
    /// Streams (indices) whose optimistic instances the halves replace.
    pub replaced: FxHashSet<usize>,
    declared: FxHashSet<u32>,
    pub stats: SolverStatistics,
    counter: usize,
    /// Static facts over objects of the initial state only.
    start_facts: FactBase,
    /// The first input a stream implementation could not use: the run ends with it.
    pub stream_error: Option<crate::stream::StreamError>,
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
            let id = objects.add_real(o.name.text.clone(), obj, Default::default());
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
                recursive: false,
                leaf: false,
            });
        }
        for i in 0..streams.len() {
            let feeds = |other: &StreamInfo| {
                streams[i]
                    .certified
                    .iter()
                    .any(|c| other.domain.iter().any(|d| d.pred == c.pred))
            };
            let recursive = feeds(&streams[i]);
            let leaf = !streams.iter().any(feeds);
            (streams[i].recursive, streams[i].leaf) = (recursive, leaf);
        }
        kinds.resize(preds.len(), PredKind::Static);
        let planning = planning_domain(domain, &oracle_names);
        let leaf = |name: &str| streams.iter().any(|s| s.leaf && s.name == name);
        let split = halves::split(&planning, file, &leaf);
        let replaced = split.as_ref().map_or_else(FxHashSet::default, |sd| {
            let names = halves::replaced_streams(domain, &problem.goal, file, &sd.halves);
            (0..streams.len())
                .filter(|&i| names.contains(&streams[i].name))
                .collect()
        });

        let mut session = Session {
            task,
            registry,
            config: *config,
            start: Instant::now(),
            planning_domain: planning,
            split,
            replaced,
            preds,
            kinds,
            objects,
            types,
            real: FactBase::default(),
            tests: FxHashMap::default(),
            lineage: FxHashMap::default(),
            alike: FxHashMap::default(),
            generalized: Vec::new(),
            init_state: FactBase::default(),
            streams,
            oracles,
            instances: Vec::new(),
            by_key: FxHashMap::default(),
            dead_in_any_state: Default::default(),
            declared,
            stats: SolverStatistics::default(),
            counter: 0,
            start_facts: FactBase::default(),
            stream_error: None,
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

    /// Names the values it makes after the first `n` (`p#n+1`, ...): a later stage's values
    /// do not take the names of an earlier stage's.
    pub fn continue_names_after(&mut self, n: usize) {
        self.counter = self.counter.max(n);
    }

    /// How many value names it has used.
    pub fn names_made(&self) -> usize {
        self.counter
    }

    pub fn out_of_time(&self) -> bool {
        self.stream_error.is_some() || self.start.elapsed() >= self.config.time_limit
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
