//! Plan validation by re-simulating the lifted model, independently of grounding and search.
//!
//! States are sets of ground atoms; conditions are evaluated directly on the AST with
//! quantifiers ranging over typed objects, and derived predicates are computed by a
//! stratified fixpoint over their lifted rules.

use crate::ast::{
    Action, Atom, Condition, Domain, Effect, InitItem, NumExpr, Problem, Term, Typed,
};
use crate::check::{check_domain, check_problem};
use crate::errors::Result;
use crate::plan::PlanStep;
use rustc_hash::{FxHashMap, FxHashSet};
use serde::Serialize;

/// Why a plan is not valid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Invalid {
    /// The 1-based step that fails, or `None` when every step applies but the goal fails.
    pub step: Option<usize>,
    /// The plan line of that step.
    pub line: Option<usize>,
    /// What is wrong: the unsatisfied literal, or an unknown action or object.
    pub reason: String,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.step, self.line) {
            (Some(s), Some(l)) if l > 0 => write!(f, "step {s} (line {l}): {}", self.reason),
            (Some(s), _) => write!(f, "step {s}: {}", self.reason),
            _ => write!(f, "{}", self.reason),
        }
    }
}

/// A plan that passed validation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Valid {
    /// Number of steps.
    pub steps: usize,
    /// The plan's cost: `total-cost` under the metric, otherwise the number of steps.
    pub cost: f64,
}

/// A ground fact: its predicate and arguments.
pub type Fact = (String, Vec<String>);

/// A state's facts, with the facts of each predicate listed for the joins of quantifiers and
/// derived rules (a scan of the whole state per binding is quadratic on large tasks).
#[derive(Clone, Default)]
struct State {
    facts: FxHashSet<Fact>,
    by_pred: FxHashMap<String, Vec<Vec<String>>>,
}

impl State {
    fn insert(&mut self, f: Fact) {
        if !self.facts.contains(&f) {
            self.by_pred
                .entry(f.0.clone())
                .or_default()
                .push(f.1.clone());
            self.facts.insert(f);
        }
    }

    fn remove(&mut self, f: &Fact) {
        if self.facts.remove(f)
            && let Some(list) = self.by_pred.get_mut(&f.0)
            && let Some(i) = list.iter().position(|a| *a == f.1)
        {
            list.remove(i);
        }
    }

    fn contains(&self, f: &Fact) -> bool {
        self.facts.contains(f)
    }

    /// The argument lists of the facts of `pred`, in insertion order.
    fn of(&self, pred: &str) -> &[Vec<String>] {
        self.by_pred.get(pred).map_or(&[], Vec::as_slice)
    }
}

struct Model<'a> {
    domain: &'a Domain,
    /// Objects of each type, subtypes included.
    objects_of: FxHashMap<String, Vec<String>>,
    types_of: FxHashMap<String, FxHashSet<String>>,
    values: FxHashMap<Fact, f64>,
    strata: Vec<Vec<usize>>,
}

/// Validates a plan for a problem. `Err` is a malformed domain or problem; `Ok(Err)` an invalid plan.
pub fn validate(
    domain: &Domain,
    problem: &Problem,
    plan: &[PlanStep],
) -> Result<std::result::Result<Valid, Invalid>> {
    simulate(domain, problem, plan, |_| {})
}

/// The states a valid plan passes through: the initial state, then the state after each
/// step (base facts, sorted; derived facts left out). `Ok(Err)` when the plan is invalid.
pub fn states(
    domain: &Domain,
    problem: &Problem,
    plan: &[PlanStep],
) -> Result<std::result::Result<Vec<Vec<Fact>>, Invalid>> {
    let mut out = Vec::new();
    let valid = simulate(domain, problem, plan, |state| {
        let mut facts: Vec<Fact> = state.facts.iter().cloned().collect();
        facts.sort();
        out.push(facts);
    })?;
    Ok(valid.map(|_| out))
}

/// Runs a plan from the problem's start, showing `visit` every state it passes through.
fn simulate(
    domain: &Domain,
    problem: &Problem,
    plan: &[PlanStep],
    mut visit: impl FnMut(&State),
) -> Result<std::result::Result<Valid, Invalid>> {
    check_domain(domain)?;
    check_problem(domain, problem)?;
    let model = Model::new(domain, problem);
    let mut state = State::default();
    for item in &problem.init {
        if let InitItem::Fact(a) = item {
            state.insert(ground_atom(a, &FxHashMap::default()));
        }
    }
    let mut total_cost = 0.0;
    visit(&state);
    for (i, step) in plan.iter().enumerate() {
        let fail = |reason: String| {
            Ok(Err(Invalid {
                step: Some(i + 1),
                line: Some(step.line),
                reason,
            }))
        };
        let Some(action) = domain.actions.iter().find(|a| a.name.text == step.action) else {
            return fail(format!(
                "unknown action `{}` in {}",
                step.action,
                step.display()
            ));
        };
        if action.params.len() != step.args.len() {
            return fail(format!(
                "action `{}` takes {} argument(s), the plan gives {}",
                step.action,
                action.params.len(),
                step.args.len()
            ));
        }
        let mut env: FxHashMap<String, String> = FxHashMap::default();
        for (p, a) in action.params.iter().zip(&step.args) {
            if !model.has_type(a, p) {
                let ty: Vec<&str> = p.types.iter().map(|t| t.text.as_str()).collect();
                return fail(format!(
                    "argument `{a}` of {} is not an object of type {}",
                    step.display(),
                    ty.join(" or ")
                ));
            }
            env.insert(p.name.text.clone(), a.clone());
        }
        let full = model.with_derived(&state);
        if let Some(why) = model.explain(&action.precondition, &env, &full) {
            return fail(format!(
                "precondition of {} is not satisfied: {why}",
                step.display()
            ));
        }
        let (adds, dels, cost) = model.effects(action, &env, &full);
        total_cost += cost;
        for d in dels {
            state.remove(&d);
        }
        for a in adds {
            state.insert(a);
        }
        visit(&state);
    }
    let full = model.with_derived(&state);
    if let Some(why) = model.explain(&problem.goal, &FxHashMap::default(), &full) {
        return Ok(Err(Invalid {
            step: None,
            line: None,
            reason: format!("the goal is not satisfied after the plan: {why}"),
        }));
    }
    let cost = if problem.metric.is_some() && domain.uses_total_cost() {
        total_cost
    } else {
        plan.len() as f64
    };
    Ok(Ok(Valid {
        steps: plan.len(),
        cost,
    }))
}

fn ground_atom(a: &Atom, env: &FxHashMap<String, String>) -> Fact {
    (
        a.predicate.text.clone(),
        a.args.iter().map(|t| resolve(t, env)).collect(),
    )
}

fn resolve(t: &Term, env: &FxHashMap<String, String>) -> String {
    match t {
        Term::Var(v) => env.get(&v.text).cloned().unwrap_or_else(|| v.text.clone()),
        Term::Const(c) => c.text.clone(),
    }
}

fn show(f: &Fact) -> String {
    if f.1.is_empty() {
        format!("({})", f.0)
    } else {
        format!("({} {})", f.0, f.1.join(" "))
    }
}

impl<'a> Model<'a> {
    fn new(domain: &'a Domain, problem: &Problem) -> Self {
        let mut parents: FxHashMap<&str, Vec<&str>> = FxHashMap::default();
        for t in &domain.types {
            parents
                .entry(&t.name.text)
                .or_default()
                .extend(t.types.iter().map(|p| p.text.as_str()));
        }
        let mut objects_of: FxHashMap<String, Vec<String>> = FxHashMap::default();
        let mut types_of: FxHashMap<String, FxHashSet<String>> = FxHashMap::default();
        for o in domain.constants.iter().chain(&problem.objects) {
            let mut stack: Vec<&str> = o.types.iter().map(|t| t.text.as_str()).collect();
            stack.push("object");
            let set = types_of.entry(o.name.text.clone()).or_default();
            while let Some(t) = stack.pop() {
                if set.insert(t.to_string()) {
                    objects_of
                        .entry(t.to_string())
                        .or_default()
                        .push(o.name.text.clone());
                    stack.extend(parents.get(t).into_iter().flatten());
                }
            }
        }
        for list in objects_of.values_mut() {
            list.sort();
            list.dedup();
        }
        let mut values = FxHashMap::default();
        for item in &problem.init {
            if let InitItem::Value(f, v) = item {
                values.insert(ground_atom(f, &FxHashMap::default()), *v);
            }
        }
        let derived: FxHashSet<String> = domain
            .derived
            .iter()
            .map(|d| d.head.name.text.clone())
            .collect();
        let strata = stratify(domain, &derived);
        Model {
            domain,
            objects_of,
            types_of,
            values,
            strata,
        }
    }

    fn has_type(&self, obj: &str, param: &Typed) -> bool {
        self.types_of
            .get(obj)
            .is_some_and(|ts| param.types.iter().any(|t| ts.contains(&t.text)))
    }

    fn range(&self, v: &Typed) -> Vec<String> {
        let mut out: Vec<String> = v
            .types
            .iter()
            .flat_map(|t| self.objects_of.get(&t.text).cloned().unwrap_or_default())
            .collect();
        out.sort();
        out.dedup();
        out
    }

    /// The state with every derived fact added.
    fn with_derived(&self, state: &State) -> State {
        let mut full = state.clone();
        for stratum in &self.strata {
            loop {
                let mut new = Vec::new();
                for &ri in stratum {
                    let rule = &self.domain.derived[ri];
                    let mut env = FxHashMap::default();
                    self.candidates(&rule.head.params, &rule.body, &mut env, &full, &mut |env| {
                        let head = (
                            rule.head.name.text.clone(),
                            rule.head
                                .params
                                .iter()
                                .map(|p| env[&p.name.text].clone())
                                .collect(),
                        );
                        if !full.contains(&head) && self.holds(&rule.body, env, &full) {
                            new.push(head);
                        }
                    });
                }
                if new.is_empty() {
                    break;
                }
                for f in new {
                    full.insert(f);
                }
            }
        }
        full
    }

    fn bindings(
        &self,
        vars: &[Typed],
        env: &mut FxHashMap<String, String>,
        f: &mut dyn FnMut(&FxHashMap<String, String>),
    ) {
        let Some((v, rest)) = vars.split_first() else {
            f(env);
            return;
        };
        let saved = env.get(&v.name.text).cloned();
        for o in self.range(v) {
            env.insert(v.name.text.clone(), o);
            self.bindings(rest, env, f);
        }
        match saved {
            Some(s) => env.insert(v.name.text.clone(), s),
            None => env.remove(&v.name.text),
        };
    }

    /// Bindings of `vars` under which `body` may hold: those matching a state fact of an
    /// atom the body requires (all bindings when it requires none).
    fn candidates(
        &self,
        vars: &[Typed],
        body: &Condition,
        env: &mut FxHashMap<String, String>,
        s: &State,
        f: &mut dyn FnMut(&FxHashMap<String, String>),
    ) {
        let mut req = Vec::new();
        required(body, &[], &mut req);
        let names: Vec<&str> = vars.iter().map(|v| v.name.text.as_str()).collect();
        let covered = |(a, shadow): &(&Atom, Vec<&str>)| {
            a.args
                .iter()
                .filter(|t| {
                    matches!(t, Term::Var(v) if names.contains(&v.text.as_str())
                        && !shadow.contains(&v.text.as_str()))
                })
                .count()
        };
        // The atom binding the most variables, the one with the fewest facts among equals.
        let Some((atom, shadow)) = req.into_iter().filter(|a| covered(a) > 0).min_by_key(|a| {
            (
                std::cmp::Reverse(covered(a)),
                s.of(&a.0.predicate.text).len(),
            )
        }) else {
            self.bindings(vars, env, f);
            return;
        };
        let mut seen: FxHashSet<Vec<String>> = FxHashSet::default();
        for args in s.of(&atom.predicate.text) {
            if args.len() != atom.args.len() {
                continue;
            }
            let mut local: FxHashMap<&str, &str> = FxHashMap::default();
            let ok = atom.args.iter().zip(args).all(|(t, o)| match t {
                Term::Const(c) => c.text == *o,
                // A variable of a quantifier inside: any object.
                Term::Var(v) if shadow.contains(&v.text.as_str()) => true,
                Term::Var(v) if names.contains(&v.text.as_str()) => {
                    match local.get(v.text.as_str()) {
                        Some(b) => *b == o,
                        None => {
                            local.insert(&v.text, o);
                            true
                        }
                    }
                }
                Term::Var(v) => env.get(&v.text).is_none_or(|b| b == o),
            });
            if !ok {
                continue;
            }
            let typed = vars.iter().all(|v| {
                local
                    .get(v.name.text.as_str())
                    .is_none_or(|o| self.has_type(o, v))
            });
            let key: Vec<String> = names
                .iter()
                .map(|n| local.get(n).map_or(String::new(), |o| o.to_string()))
                .collect();
            if !typed || !seen.insert(key) {
                continue;
            }
            let saved: Vec<(String, Option<String>)> = vars
                .iter()
                .map(|v| (v.name.text.clone(), env.get(&v.name.text).cloned()))
                .collect();
            for (v, o) in &local {
                env.insert(v.to_string(), o.to_string());
            }
            let rest: Vec<Typed> = vars
                .iter()
                .filter(|v| !local.contains_key(v.name.text.as_str()))
                .cloned()
                .collect();
            self.bindings(&rest, env, f);
            for (v, old) in saved {
                match old {
                    Some(o) => env.insert(v, o),
                    None => env.remove(&v),
                };
            }
        }
    }

    fn holds(&self, c: &Condition, env: &FxHashMap<String, String>, s: &State) -> bool {
        match c {
            Condition::And(cs) => cs.iter().all(|c| self.holds(c, env, s)),
            Condition::Or(cs) => cs.iter().any(|c| self.holds(c, env, s)),
            Condition::Not(inner) => !self.holds(inner, env, s),
            Condition::Imply(a, b) => !self.holds(a, env, s) || self.holds(b, env, s),
            Condition::Atom(a) => s.contains(&ground_atom(a, env)),
            Condition::Equals(a, b, _) => resolve(a, env) == resolve(b, env),
            Condition::Compare(..) => false,
            Condition::Forall(vars, body) => {
                let mut all = true;
                let mut e = env.clone();
                self.bindings(vars, &mut e, &mut |env| {
                    all = all && self.holds(body, env, s)
                });
                all
            }
            Condition::Exists(vars, body) => {
                let mut found = false;
                let mut e = env.clone();
                self.candidates(vars, body, &mut e, s, &mut |env| {
                    found = found || self.holds(body, env, s)
                });
                found
            }
        }
    }

    /// `None` when `c` holds; otherwise the part of it that fails, instantiated.
    fn explain(&self, c: &Condition, env: &FxHashMap<String, String>, s: &State) -> Option<String> {
        match c {
            Condition::And(cs) => cs.iter().find_map(|c| self.explain(c, env, s)),
            Condition::Or(cs) => {
                if cs.iter().any(|c| self.holds(c, env, s)) {
                    None
                } else {
                    Some(format!(
                        "no alternative of (or ...) holds: {}",
                        cs.iter()
                            .filter_map(|c| self.explain(c, env, s))
                            .collect::<Vec<_>>()
                            .join("; ")
                    ))
                }
            }
            Condition::Not(inner) => {
                if self.holds(inner, env, s) {
                    Some(format!("(not {})", self.render(inner, env)))
                } else {
                    None
                }
            }
            Condition::Imply(a, b) => {
                if self.holds(a, env, s) {
                    self.explain(b, env, s)
                } else {
                    None
                }
            }
            Condition::Atom(a) => {
                let f = ground_atom(a, env);
                if s.contains(&f) { None } else { Some(show(&f)) }
            }
            Condition::Equals(a, b, _) => {
                let (x, y) = (resolve(a, env), resolve(b, env));
                if x == y {
                    None
                } else {
                    Some(format!("(= {x} {y})"))
                }
            }
            Condition::Compare(..) => {
                Some("numeric conditions are not supported by the validator".into())
            }
            Condition::Forall(vars, body) => {
                let mut why = None;
                let mut e = env.clone();
                self.bindings(vars, &mut e, &mut |env| {
                    if why.is_none() {
                        why = self.explain(body, env, s);
                    }
                });
                why
            }
            Condition::Exists(..) => {
                if self.holds(c, env, s) {
                    None
                } else {
                    Some(format!("no binding satisfies {}", self.render(c, env)))
                }
            }
        }
    }

    fn render(&self, c: &Condition, env: &FxHashMap<String, String>) -> String {
        match c {
            Condition::Atom(a) => show(&ground_atom(a, env)),
            Condition::Not(i) => format!("(not {})", self.render(i, env)),
            Condition::And(cs) | Condition::Or(cs) => {
                let op = if matches!(c, Condition::And(_)) {
                    "and"
                } else {
                    "or"
                };
                format!(
                    "({op} {})",
                    cs.iter()
                        .map(|c| self.render(c, env))
                        .collect::<Vec<_>>()
                        .join(" ")
                )
            }
            Condition::Equals(a, b, _) => format!("(= {} {})", resolve(a, env), resolve(b, env)),
            Condition::Imply(a, b) => {
                format!("(imply {} {})", self.render(a, env), self.render(b, env))
            }
            Condition::Exists(vs, b) | Condition::Forall(vs, b) => {
                let q = if matches!(c, Condition::Exists(..)) {
                    "exists"
                } else {
                    "forall"
                };
                let vars: Vec<&str> = vs.iter().map(|v| v.name.text.as_str()).collect();
                format!("({q} ({}) {})", vars.join(" "), self.render(b, env))
            }
            Condition::Compare(..) => "(numeric comparison)".into(),
        }
    }

    fn effects(
        &self,
        a: &Action,
        env: &FxHashMap<String, String>,
        s: &State,
    ) -> (Vec<Fact>, Vec<Fact>, f64) {
        let mut adds = Vec::new();
        let mut dels = Vec::new();
        let mut cost = 0.0;
        self.collect(&a.effect, env, s, &mut adds, &mut dels, &mut cost);
        (adds, dels, cost)
    }

    fn collect(
        &self,
        e: &Effect,
        env: &FxHashMap<String, String>,
        s: &State,
        adds: &mut Vec<Fact>,
        dels: &mut Vec<Fact>,
        cost: &mut f64,
    ) {
        match e {
            Effect::And(es) => es
                .iter()
                .for_each(|e| self.collect(e, env, s, adds, dels, cost)),
            Effect::Forall(vars, body) => {
                let mut e2 = env.clone();
                self.bindings(vars, &mut e2, &mut |env| {
                    self.collect(body, env, s, adds, dels, cost)
                });
            }
            Effect::When(c, body) => {
                if self.holds(c, env, s) {
                    self.collect(body, env, s, adds, dels, cost);
                }
            }
            Effect::Add(a) => adds.push(ground_atom(a, env)),
            Effect::Delete(a) => dels.push(ground_atom(a, env)),
            Effect::Numeric(_, f, value, _) => {
                if f.predicate.text == "total-cost" {
                    *cost += self.number(value, env);
                }
            }
        }
    }

    fn number(&self, e: &NumExpr, env: &FxHashMap<String, String>) -> f64 {
        match e {
            NumExpr::Number(v) => *v,
            NumExpr::Fluent(f) => self
                .values
                .get(&ground_atom(f, env))
                .copied()
                .unwrap_or(f64::NAN),
            NumExpr::Binary(op, a, b) => {
                let (x, y) = (self.number(a, env), self.number(b, env));
                match op {
                    '+' => x + y,
                    '-' => x - y,
                    '*' => x * y,
                    _ => x / y,
                }
            }
            NumExpr::Neg(a) => -self.number(a, env),
        }
    }
}

/// Atoms that must be in the state for `c` to hold, each with the variables a quantifier
/// between `c` and it binds: those are its own there, whatever the same name means outside
/// (`(exists (?n) ...)` under a rule whose head has `?n`).
fn required<'c>(c: &'c Condition, shadow: &[&'c str], out: &mut Vec<(&'c Atom, Vec<&'c str>)>) {
    match c {
        Condition::And(cs) => cs.iter().for_each(|c| required(c, shadow, out)),
        Condition::Atom(a) => out.push((a, shadow.to_vec())),
        Condition::Exists(vs, b) => {
            let mut inner = shadow.to_vec();
            inner.extend(vs.iter().map(|v| v.name.text.as_str()));
            required(b, &inner, out)
        }
        _ => {}
    }
}

/// Groups derived rules into strata: a rule reading a derived predicate negatively comes
/// in a later stratum than the rules of that predicate.
fn stratify(domain: &Domain, derived: &FxHashSet<String>) -> Vec<Vec<usize>> {
    fn uses(c: &Condition, positive: bool, out: &mut Vec<(String, bool)>) {
        match c {
            Condition::And(cs) | Condition::Or(cs) => {
                cs.iter().for_each(|c| uses(c, positive, out))
            }
            Condition::Not(c) => uses(c, !positive, out),
            Condition::Imply(a, b) => {
                uses(a, !positive, out);
                uses(b, positive, out);
            }
            Condition::Exists(_, b) | Condition::Forall(_, b) => {
                // A universal reads its body negatively too (forall = not exists not).
                uses(b, positive, out);
                if matches!(c, Condition::Forall(..)) {
                    uses(b, !positive, out);
                }
            }
            Condition::Atom(a) => out.push((a.predicate.text.clone(), positive)),
            _ => {}
        }
    }
    let mut level: FxHashMap<String, usize> = derived.iter().map(|d| (d.clone(), 0)).collect();
    let n = derived.len();
    for _ in 0..=n {
        let mut changed = false;
        for d in &domain.derived {
            let mut u = Vec::new();
            uses(&d.body, true, &mut u);
            for (p, pos) in u {
                if let Some(&lp) = level.get(&p) {
                    let need = lp + usize::from(!pos);
                    let h = level
                        .get_mut(&d.head.name.text)
                        .expect("derived head has a level");
                    if *h < need && need <= n {
                        *h = need;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    let top = level.values().copied().max().unwrap_or(0);
    (0..=top)
        .map(|l| {
            (0..domain.derived.len())
                .filter(|&i| level[&domain.derived[i].head.name.text] == l)
                .collect()
        })
        .collect()
}
