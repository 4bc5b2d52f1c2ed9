//! Normalisation and grounding: from a lifted domain and problem to a [`GroundTask`].
//!
//! Types become the ranges of variables; quantifiers are expanded over objects;
//! disjunctions are split into action variants (or kept as derived atoms when that
//! would explode); relaxed reachability decides which atoms and actions exist; static
//! facts are evaluated away; derived predicates become layered axioms.

mod instantiate;
mod lifted;
mod reach;

use crate::ast::{Domain, InitItem, Problem, Term};
use crate::check::{check_domain, check_problem};
use crate::errors::{PddlError, Result};
use crate::task::GroundTask;
use lifted::{LAtom, LTerm, Symbols, clauses, normalize};
use reach::{FactDb, Rule, fixpoint};
use rustc_hash::{FxHashMap, FxHashSet};

/// Limits that keep grounding from exhausting memory on a huge task.
#[derive(Debug, Clone, Copy)]
pub struct GroundLimits {
    /// Most reachable atoms before grounding gives up.
    pub max_facts: usize,
    /// Most ground action instances before grounding gives up.
    pub max_operators: usize,
}

impl Default for GroundLimits {
    fn default() -> Self {
        GroundLimits {
            max_facts: 5_000_000,
            max_operators: 5_000_000,
        }
    }
}

/// What a relaxed rule stands for.
#[derive(Debug, Clone)]
enum RuleKind {
    /// Action variant `v` is reachable with this binding of its parameters and existentials.
    Action(usize),
    /// An add effect: the head atom over local variables.
    Effect(LAtom),
    /// Derived rule `r`: its head is reachable.
    Derived(usize),
}

/// Grounds a checked domain and problem.
pub fn ground(domain: &Domain, problem: &Problem) -> Result<GroundTask> {
    ground_with(domain, problem, GroundLimits::default())
}

/// Grounds with explicit size limits.
pub fn ground_with(domain: &Domain, problem: &Problem, limits: GroundLimits) -> Result<GroundTask> {
    check_domain(domain)?;
    check_problem(domain, problem)?;
    let syms = Symbols::new(domain, problem)?;
    let (actions, derived) = normalize(domain, &syms)?;

    let mut fluent = vec![false; syms.predicates.len()];
    for a in &actions {
        for e in &a.effects {
            fluent[e.atom.pred as usize] = true;
        }
    }
    let mut is_derived = vec![false; syms.predicates.len()];
    for r in &derived {
        is_derived[r.head.pred as usize] = true;
    }
    if let Some(p) = (0..fluent.len()).find(|&p| fluent[p] && is_derived[p]) {
        let d = domain
            .derived
            .iter()
            .find(|d| d.head.name.text == syms.predicates[p]);
        let span = d.map(|d| d.head.name.span).unwrap_or_default();
        return Err(domain.source.error(
            span,
            format!(
                "derived predicate `{}` is changed by an action effect",
                syms.predicates[p]
            ),
        ));
    }

    let mut db = FactDb::new(syms.arities.clone());
    let mut init_ids = Vec::new();
    let mut values: FxHashMap<(u32, Vec<u32>), f64> = FxHashMap::default();
    for item in &problem.init {
        match item {
            InitItem::Fact(a) => {
                let pred = syms.predicate_ids[&a.predicate.text];
                if is_derived[pred as usize] {
                    return Err(problem.source.error(
                        a.span,
                        format!(
                            "derived predicate `{}` cannot be set in `:init`",
                            a.predicate
                        ),
                    ));
                }
                let args = ground_args(&syms, &a.args);
                init_ids.push(db.insert(pred, &args).0);
            }
            InitItem::Value(f, v) => {
                let func = syms.function_ids[&f.predicate.text];
                values.insert((func, ground_args(&syms, &f.args)), *v);
            }
        }
    }

    // The relaxed program.
    let mut rules: Vec<Rule> = Vec::new();
    let mut kinds: Vec<RuleKind> = Vec::new();
    for (vi, a) in actions.iter().enumerate() {
        let mut slots: Vec<u32> = (0..a.params as u32).collect();
        slots.extend(&a.pre.exists);
        let base = relaxed_body(&slots, &a.pre.literals);
        rules.push(make_rule(&syms, &a.var_types, &slots, &base));
        kinds.push(RuleKind::Action(vi));
        for e in a.effects.iter().filter(|e| e.add) {
            for c in clauses(&e.cond) {
                let mut s = slots.clone();
                s.extend(&e.vars);
                s.extend(&c.exists);
                let mut lits = a.pre.literals.clone();
                lits.extend(c.literals.iter().cloned());
                let body = relaxed_body(&s, &lits);
                rules.push(make_rule(&syms, &a.var_types, &s, &body));
                kinds.push(RuleKind::Effect(localize(&s, &e.atom)));
            }
        }
    }
    for (ri, r) in derived.iter().enumerate() {
        let mut slots: Vec<u32> = (0..r.head.args.len() as u32).collect();
        slots.extend(&r.body.exists);
        let body = relaxed_body(&slots, &r.body.literals);
        rules.push(make_rule(&syms, &r.var_types, &slots, &body));
        kinds.push(RuleKind::Derived(ri));
    }

    let mut action_instances: Vec<(usize, Vec<u32>)> = Vec::new();
    let mut derived_instances: Vec<(usize, Vec<u32>)> = Vec::new();
    let mut seen: FxHashSet<(usize, Vec<u32>)> = FxHashSet::default();
    let mut overflow = false;
    let mut head_args = Vec::new();
    fixpoint(&rules, &mut db, &mut |ri, b, db| {
        if overflow {
            return;
        }
        match &kinds[ri] {
            RuleKind::Action(v) => {
                if seen.insert((ri, b.to_vec())) {
                    action_instances.push((*v, b.to_vec()));
                    overflow |= action_instances.len() > limits.max_operators;
                }
            }
            RuleKind::Effect(head) => {
                head_args.clear();
                head_args.extend(head.args.iter().map(|t| match t {
                    LTerm::Obj(o) => *o,
                    LTerm::Var(v) => b[*v as usize],
                }));
                db.insert(head.pred, &head_args);
                overflow |= db.facts.len() > limits.max_facts;
            }
            RuleKind::Derived(r) => {
                if seen.insert((ri, b.to_vec())) {
                    let head = &derived[*r].head;
                    let args: Vec<u32> = head
                        .args
                        .iter()
                        .map(|t| match t {
                            LTerm::Obj(o) => *o,
                            LTerm::Var(v) => b[*v as usize],
                        })
                        .collect();
                    db.insert(head.pred, &args);
                    derived_instances.push((*r, b.to_vec()));
                    overflow |= db.facts.len() > limits.max_facts;
                }
            }
        }
    });
    if overflow {
        return Err(PddlError::TooLarge(format!(
            "more than {} reachable atoms or {} action instances",
            limits.max_facts, limits.max_operators
        )));
    }

    let ctx = instantiate::Context {
        syms: &syms,
        db: &db,
        fluent: &fluent,
        derived: &is_derived,
        values: &values,
        domain,
        problem,
    };
    ctx.build(
        &actions,
        &derived,
        &action_instances,
        &derived_instances,
        &init_ids,
    )
}

fn ground_args(syms: &Symbols, args: &[Term]) -> Vec<u32> {
    args.iter()
        .map(|t| syms.object_ids[&t.name().text])
        .collect()
}

/// Positive atoms and equalities of a clause's literals, over the given slots.
fn relaxed_body(
    slots: &[u32],
    literals: &[lifted::Nnf],
) -> (Vec<LAtom>, Vec<(bool, LTerm, LTerm)>) {
    let covered = |t: &LTerm| match t {
        LTerm::Var(v) => slots.contains(v),
        LTerm::Obj(_) => true,
    };
    let mut atoms = Vec::new();
    let mut eqs = Vec::new();
    for l in literals {
        match l {
            lifted::Nnf::Lit(true, a) if a.args.iter().all(covered) => {
                atoms.push(localize(slots, a))
            }
            lifted::Nnf::Eq(pos, x, y) if covered(x) && covered(y) => {
                eqs.push((*pos, local_term(slots, x), local_term(slots, y)));
            }
            _ => {}
        }
    }
    (atoms, eqs)
}

fn local_term(slots: &[u32], t: &LTerm) -> LTerm {
    match t {
        LTerm::Var(v) => LTerm::Var(slots.iter().position(|s| s == v).unwrap_or(0) as u32),
        o => *o,
    }
}

fn localize(slots: &[u32], a: &LAtom) -> LAtom {
    LAtom {
        pred: a.pred,
        args: a.args.iter().map(|t| local_term(slots, t)).collect(),
    }
}

fn make_rule(
    syms: &Symbols,
    var_types: &[Vec<u32>],
    slots: &[u32],
    body: &(Vec<LAtom>, Vec<(bool, LTerm, LTerm)>),
) -> Rule {
    Rule {
        domains: slots
            .iter()
            .map(|&s| syms.domain_of(&var_types[s as usize]))
            .collect(),
        atoms: body.0.clone(),
        eqs: body.1.clone(),
    }
}
