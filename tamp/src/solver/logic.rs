//! The lifted model of the domain, evaluated with supports: whether a condition holds in a
//! state, and which optimistic facts and untested test atoms it relies on. This is how the
//! stream plan is read off an optimistic action plan, and how a bound plan is re-checked on
//! real facts alone.

use super::facts::{Fact, FactBase, Obj, Objects, Predicates};
use migu_pddl::ast::{Action, Atom, Condition, Domain, Effect, Term, Typed};
use rustc_hash::FxHashMap;
use std::cell::RefCell;

/// What kind of predicate an id is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PredKind {
    /// Changed by actions.
    Fluent,
    /// Defined by a `:derived` rule (index into the domain's rules).
    Derived(usize),
    /// Certified by a test and evaluated on demand.
    Oracle,
    /// Given in the initial state or certified by streams.
    Static,
}

/// A fact an optimistic plan relies on that is not yet real.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Need {
    /// An optimistic fact certified by an optimistic stream instance.
    Fact(Fact),
    /// A test atom that has not been evaluated.
    Test(Fact),
}

/// The facts a condition is evaluated against.
pub struct Facts<'a> {
    /// Real static facts.
    pub real: &'a FactBase,
    /// Optimistic static facts of this iteration, if planning optimistically.
    pub optimistic: Option<&'a FactBase>,
    /// Evaluated test atoms.
    pub tests: &'a FxHashMap<Fact, bool>,
}

/// The domain's conditions and effects over the solver's objects.
pub struct Logic<'a, V> {
    domain: &'a Domain,
    preds: &'a Predicates,
    kinds: &'a [PredKind],
    objects: &'a Objects<V>,
    facts: Facts<'a>,
    of_type: FxHashMap<String, Vec<Obj>>,
    memo: RefCell<Memo>,
}

type Env = FxHashMap<String, Obj>;
/// Derived atoms already proven (or refuted) in the current state.
type Memo = FxHashMap<(Fact, bool), Option<Vec<Need>>>;

impl<'a, V> Logic<'a, V> {
    /// A model over the given objects and facts; `types` maps each typed object to its type.
    pub fn new(
        domain: &'a Domain,
        preds: &'a Predicates,
        kinds: &'a [PredKind],
        objects: &'a Objects<V>,
        types: &FxHashMap<Obj, String>,
        facts: Facts<'a>,
    ) -> Self {
        let mut of_type: FxHashMap<String, Vec<Obj>> = FxHashMap::default();
        for o in 0..objects.len() as Obj {
            let mut t = types.get(&o).cloned().unwrap_or_else(|| "object".into());
            of_type.entry("object".into()).or_default().push(o);
            // Walk up the type hierarchy.
            let mut guard = 0;
            while t != "object" && guard < 64 {
                of_type.entry(t.clone()).or_default().push(o);
                let parent = domain
                    .types
                    .iter()
                    .find(|d| d.name.text == t)
                    .and_then(|d| d.types.first())
                    .map_or("object".to_string(), |p| p.text.clone());
                t = parent;
                guard += 1;
            }
        }
        Logic {
            domain,
            preds,
            kinds,
            objects,
            facts,
            of_type,
            memo: RefCell::new(FxHashMap::default()),
        }
    }

    /// Forgets cached derived atoms (call when the state changes).
    pub fn new_state(&self) {
        self.memo.borrow_mut().clear();
    }

    fn range(&self, v: &Typed) -> Vec<Obj> {
        let mut out: Vec<Obj> = v
            .types
            .iter()
            .flat_map(|t| self.of_type.get(&t.text).cloned().unwrap_or_default())
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    fn resolve(&self, t: &Term, env: &Env) -> Option<Obj> {
        match t {
            Term::Var(n) => env.get(&n.text).copied(),
            Term::Const(n) => self.objects.id(&n.text),
        }
    }

    fn ground(&self, a: &Atom, env: &Env) -> Option<Fact> {
        let p = self.preds.get(&a.predicate.text)?;
        let args = a
            .args
            .iter()
            .map(|t| self.resolve(t, env))
            .collect::<Option<Vec<_>>>()?;
        Some((p, args))
    }

    /// Whether `c` has truth value `want` in `state`, and if so what it relies on.
    /// `optimistic` treats untested test atoms as true (recording them as needs).
    pub fn prove(
        &self,
        c: &Condition,
        want: bool,
        env: &Env,
        state: &FactBase,
        optimistic: bool,
    ) -> Option<Vec<Need>> {
        match c {
            Condition::And(cs) | Condition::Or(cs) => {
                let conj = matches!(c, Condition::And(_));
                if conj == want {
                    // Every part must have the wanted value.
                    let mut needs = Vec::new();
                    for part in cs {
                        needs.extend(self.prove(part, want, env, state, optimistic)?);
                    }
                    Some(needs)
                } else {
                    self.best(
                        cs.iter()
                            .map(|part| self.prove(part, want, env, state, optimistic)),
                    )
                }
            }
            Condition::Not(inner) => self.prove(inner, !want, env, state, optimistic),
            Condition::Imply(a, b) => {
                let as_or = Condition::Or(vec![Condition::Not(a.clone()), (**b).clone()]);
                self.prove(&as_or, want, env, state, optimistic)
            }
            Condition::Exists(vars, body) | Condition::Forall(vars, body) => {
                let exists = matches!(c, Condition::Exists(..));
                // Bindings under which the body could be true (exists) or false (forall);
                // every other binding decides the quantifier's parts without support.
                let body_want = exists;
                let candidates = self.candidates(vars, body, body_want, env, state);
                let mut env2 = env.clone();
                if exists == want {
                    // One witness needed.
                    let mut first = None;
                    for b in candidates {
                        for (v, o) in vars.iter().zip(&b) {
                            env2.insert(v.name.text.clone(), *o);
                        }
                        if let Some(n) = self.prove(body, want, &env2, state, optimistic) {
                            if n.is_empty() {
                                return Some(n);
                            }
                            first.get_or_insert(n);
                        }
                    }
                    first
                } else {
                    let mut needs = Vec::new();
                    for b in candidates {
                        for (v, o) in vars.iter().zip(&b) {
                            env2.insert(v.name.text.clone(), *o);
                        }
                        needs.extend(self.prove(body, want, &env2, state, optimistic)?);
                    }
                    Some(needs)
                }
            }
            Condition::Atom(a) => {
                let fact = self.ground(a, env);
                self.atom(fact, want, state, optimistic)
            }
            Condition::Equals(x, y, _) => {
                let same = self.resolve(x, env) == self.resolve(y, env);
                (same == want).then(Vec::new)
            }
            Condition::Compare(..) => None,
        }
    }

    /// The alternative with the fewest needs (the first among equals).
    fn best(&self, options: impl Iterator<Item = Option<Vec<Need>>>) -> Option<Vec<Need>> {
        let mut best: Option<Vec<Need>> = None;
        for n in options.flatten() {
            if n.is_empty() {
                return Some(n);
            }
            if best.as_ref().is_none_or(|b| n.len() < b.len()) {
                best = Some(n);
            }
        }
        best
    }

    fn atom(
        &self,
        fact: Option<Fact>,
        want: bool,
        state: &FactBase,
        optimistic: bool,
    ) -> Option<Vec<Need>> {
        let Some(fact) = fact else {
            // An atom over an unknown predicate or object is false.
            return (!want).then(Vec::new);
        };
        match self.kinds[fact.0 as usize] {
            PredKind::Fluent => (state.contains(fact.0, &fact.1) == want).then(Vec::new),
            PredKind::Static => {
                if self.facts.real.contains(fact.0, &fact.1) {
                    want.then(Vec::new)
                } else if self
                    .facts
                    .optimistic
                    .is_some_and(|o| o.contains(fact.0, &fact.1))
                {
                    want.then(|| vec![Need::Fact(fact)])
                } else {
                    (!want).then(Vec::new)
                }
            }
            PredKind::Oracle => match self.facts.tests.get(&fact) {
                Some(&v) => (v == want).then(Vec::new),
                None if optimistic && want => Some(vec![Need::Test(fact)]),
                None => (!want && !optimistic).then(Vec::new),
            },
            PredKind::Derived(r) => {
                let key = (fact.clone(), want);
                if let Some(v) = self.memo.borrow().get(&key) {
                    return v.clone();
                }
                // Guard against recursion: assume false while evaluating.
                self.memo
                    .borrow_mut()
                    .insert(key.clone(), (!want).then(Vec::new));
                let rule = &self.domain.derived[r];
                let env: Env = rule
                    .head
                    .params
                    .iter()
                    .zip(&fact.1)
                    .map(|(p, &o)| (p.name.text.clone(), o))
                    .collect();
                let v = self.prove(&rule.body, want, &env, state, optimistic);
                self.memo.borrow_mut().insert(key, v.clone());
                v
            }
        }
    }

    /// Bindings of `vars` that could give `body` the value `want`, from the atoms it requires.
    fn candidates(
        &self,
        vars: &[Typed],
        body: &Condition,
        want: bool,
        env: &Env,
        state: &FactBase,
    ) -> Vec<Vec<Obj>> {
        let mut req = Vec::new();
        required(body, want, &mut req);
        req.retain(|a| {
            self.preds.get(&a.predicate.text).is_some_and(|p| {
                matches!(self.kinds[p as usize], PredKind::Fluent | PredKind::Static)
            })
        });
        let index: FxHashMap<&str, usize> = vars
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.text.as_str(), i))
            .collect();
        let mut binding = vec![None; vars.len()];
        let mut partial = Vec::new();
        self.join_atoms(&req, &index, env, state, &mut binding, &mut partial);
        let mut out = Vec::new();
        let ranges: Vec<Vec<Obj>> = vars.iter().map(|v| self.range(v)).collect();
        for p in partial {
            let mut acc: Vec<Vec<Obj>> = vec![Vec::new()];
            for (i, slot) in p.iter().enumerate() {
                let choices: Vec<Obj> = match slot {
                    Some(o) if ranges[i].binary_search(o).is_ok() => vec![*o],
                    Some(_) => Vec::new(),
                    None => ranges[i].clone(),
                };
                acc = acc
                    .into_iter()
                    .flat_map(|prefix| {
                        choices.iter().map(move |&c| {
                            let mut v = prefix.clone();
                            v.push(c);
                            v
                        })
                    })
                    .collect();
            }
            out.extend(acc);
        }
        out.sort();
        out.dedup();
        out
    }

    fn join_atoms(
        &self,
        atoms: &[&Atom],
        index: &FxHashMap<&str, usize>,
        env: &Env,
        state: &FactBase,
        binding: &mut Vec<Option<Obj>>,
        out: &mut Vec<Vec<Option<Obj>>>,
    ) {
        let Some((first, rest)) = atoms.split_first() else {
            out.push(binding.clone());
            return;
        };
        let Some(p) = self.preds.get(&first.predicate.text) else {
            return;
        };
        let mut bases: Vec<&FactBase> = Vec::new();
        if self.kinds[p as usize] == PredKind::Fluent {
            bases.push(state);
        } else {
            bases.push(self.facts.real);
            bases.extend(self.facts.optimistic);
        }
        for base in bases {
            for args in base.of(p) {
                if args.len() != first.args.len() {
                    continue;
                }
                let mut newly = Vec::new();
                let mut ok = true;
                for (t, &a) in first.args.iter().zip(args) {
                    let fixed = match t {
                        Term::Var(n) => match index.get(n.text.as_str()) {
                            Some(&i) => match binding[i] {
                                Some(b) => Some(b),
                                None => {
                                    binding[i] = Some(a);
                                    newly.push(i);
                                    None
                                }
                            },
                            // Bound outside, or an inner quantifier's variable (any value).
                            None => env.get(&n.text).copied(),
                        },
                        Term::Const(n) => Some(self.objects.id(&n.text).unwrap_or(Obj::MAX)),
                    };
                    if fixed.is_some_and(|f| f != a) {
                        ok = false;
                        break;
                    }
                }
                if ok {
                    self.join_atoms(rest, index, env, state, binding, out);
                }
                for i in newly {
                    binding[i] = None;
                }
            }
        }
    }

    /// The parameters of `action` bound to `args`.
    pub fn bind(&self, action: &Action, args: &[Obj]) -> Env {
        action
            .params
            .iter()
            .zip(args)
            .map(|(p, &o)| (p.name.text.clone(), o))
            .collect()
    }

    /// Applies an action's effects; returns the successor and the needs of conditional effects.
    pub fn apply(
        &self,
        action: &Action,
        env: &Env,
        state: &FactBase,
        optimistic: bool,
    ) -> (FactBase, Vec<Need>) {
        let mut adds = Vec::new();
        let mut dels = Vec::new();
        let mut needs = Vec::new();
        self.collect(
            &action.effect,
            env,
            state,
            optimistic,
            &mut adds,
            &mut dels,
            &mut needs,
        );
        let mut next = FactBase::default();
        for (p, a) in state.iter_sorted() {
            let f = (p, a.to_vec());
            if !dels.contains(&f) {
                next.insert(f);
            }
        }
        for f in adds {
            next.insert(f);
        }
        (next, needs)
    }

    #[allow(clippy::too_many_arguments)]
    fn collect(
        &self,
        e: &Effect,
        env: &Env,
        state: &FactBase,
        optimistic: bool,
        adds: &mut Vec<Fact>,
        dels: &mut Vec<Fact>,
        needs: &mut Vec<Need>,
    ) {
        match e {
            Effect::And(es) => {
                for e in es {
                    self.collect(e, env, state, optimistic, adds, dels, needs);
                }
            }
            Effect::Forall(vars, body) => {
                let ranges: Vec<Vec<Obj>> = vars.iter().map(|v| self.range(v)).collect();
                let mut env2 = env.clone();
                let mut idx = vec![0usize; vars.len()];
                if ranges.iter().any(|r| r.is_empty()) {
                    return;
                }
                loop {
                    for (k, v) in vars.iter().enumerate() {
                        env2.insert(v.name.text.clone(), ranges[k][idx[k]]);
                    }
                    self.collect(body, &env2, state, optimistic, adds, dels, needs);
                    let mut k = 0;
                    while k < idx.len() {
                        idx[k] += 1;
                        if idx[k] < ranges[k].len() {
                            break;
                        }
                        idx[k] = 0;
                        k += 1;
                    }
                    if k == idx.len() {
                        break;
                    }
                }
            }
            Effect::When(c, body) => {
                if let Some(n) = self.prove(c, true, env, state, optimistic) {
                    needs.extend(n);
                    self.collect(body, env, state, optimistic, adds, dels, needs);
                }
            }
            Effect::Add(a) => adds.extend(self.ground(a, env)),
            Effect::Delete(a) => dels.extend(self.ground(a, env)),
            Effect::Numeric(..) => {}
        }
    }
}

/// Atoms that must be true for `c` to have value `want`.
fn required<'c>(c: &'c Condition, want: bool, out: &mut Vec<&'c Atom>) {
    match (c, want) {
        (Condition::Atom(a), true) => out.push(a),
        (Condition::And(cs), true) | (Condition::Or(cs), false) => {
            cs.iter().for_each(|c| required(c, want, out))
        }
        (Condition::Not(c), w) => required(c, !w, out),
        (Condition::Imply(a, b), false) => {
            required(a, true, out);
            required(b, false, out);
        }
        (Condition::Exists(_, b), true) | (Condition::Forall(_, b), false) => {
            required(b, want, out)
        }
        _ => {}
    }
}
