//! Instantiation of reachable action and rule instances into the ground task.

use super::lifted::{LAction, LAtom, LNum, LRule, LTerm, Nnf, SchemaBuilder, Symbols};
use super::reach::FactDb;
use crate::ast::{Domain, Problem};
use crate::errors::{PddlError, Result};
use crate::task::{Axiom, CondEffect, GroundTask, Literal, Operator};
use rustc_hash::FxHashMap;

const UNBOUND: u32 = u32::MAX;

/// A ground condition with constants folded.
#[derive(Debug, Clone, PartialEq)]
enum Gf {
    True,
    False,
    Lit(Literal),
    And(Vec<Gf>),
    Or(Vec<Gf>),
}

fn gconj(parts: impl IntoIterator<Item = Gf>) -> Gf {
    let mut out = Vec::new();
    for p in parts {
        match p {
            Gf::True => {}
            Gf::False => return Gf::False,
            Gf::And(inner) => out.extend(inner),
            p => out.push(p),
        }
    }
    match out.len() {
        0 => Gf::True,
        1 => out.pop().unwrap_or(Gf::True),
        _ => Gf::And(out),
    }
}

fn gdisj(parts: Vec<Gf>) -> Gf {
    let mut out = Vec::new();
    for p in parts {
        match p {
            Gf::False => {}
            Gf::True => return Gf::True,
            Gf::Or(inner) => out.extend(inner),
            p => out.push(p),
        }
    }
    match out.len() {
        0 => Gf::False,
        1 => out.pop().unwrap_or(Gf::False),
        _ => Gf::Or(out),
    }
}

/// Everything instantiation reads.
pub struct Context<'a> {
    pub syms: &'a Symbols,
    pub db: &'a FactDb,
    pub fluent: &'a [bool],
    pub derived: &'a [bool],
    pub values: &'a FxHashMap<(u32, Vec<u32>), f64>,
    pub domain: &'a Domain,
    pub problem: &'a Problem,
}

/// The task under construction.
struct Out {
    facts: Vec<String>,
    db_to_task: Vec<u32>,
    num_base: usize,
    axioms: Vec<Axiom>,
}

impl Out {
    fn fresh_derived(&mut self, name: String) -> u32 {
        self.facts.push(name);
        (self.facts.len() - 1) as u32
    }

    /// A literal standing for `g`, with axioms defining it (Tseitin's encoding).
    fn literal_for(&mut self, g: &Gf) -> Literal {
        match g {
            Gf::Lit(l) => *l,
            Gf::True => {
                let f = self.fresh_derived("(new-axiom@true)".into());
                self.axioms.push(Axiom {
                    body: Vec::new(),
                    head: f,
                });
                Literal::pos(f)
            }
            Gf::False => Literal::pos(self.fresh_derived("(new-axiom@false)".into())),
            Gf::And(parts) => {
                let body = parts.iter().map(|p| self.literal_for(p)).collect();
                let f = self.fresh_derived(format!("(new-axiom@{})", self.facts.len()));
                self.axioms.push(Axiom { body, head: f });
                Literal::pos(f)
            }
            Gf::Or(parts) => {
                let f = self.fresh_derived(format!("(new-axiom@{})", self.facts.len()));
                for p in parts {
                    let body = match p {
                        Gf::And(conj) => conj.iter().map(|c| self.literal_for(c)).collect(),
                        other => vec![self.literal_for(other)],
                    };
                    self.axioms.push(Axiom { body, head: f });
                }
                Literal::pos(f)
            }
        }
    }

    /// The literals of a condition; `None` when it can never hold.
    fn literals(&mut self, g: Gf) -> Option<Vec<Literal>> {
        let mut lits = match g {
            Gf::False => return None,
            Gf::True => Vec::new(),
            Gf::And(parts) => parts.iter().map(|p| self.literal_for(p)).collect(),
            other => vec![self.literal_for(&other)],
        };
        lits.sort_unstable();
        lits.dedup();
        if lits.windows(2).any(|w| w[0].fact() == w[1].fact()) {
            return None; // p and (not p)
        }
        Some(lits)
    }
}

impl Context<'_> {
    fn arg(&self, t: &LTerm, b: &[u32]) -> u32 {
        match t {
            LTerm::Obj(o) => *o,
            LTerm::Var(v) => b[*v as usize],
        }
    }

    fn atom_literal(&self, out: &Out, positive: bool, a: &LAtom, b: &[u32]) -> Gf {
        let args: Vec<u32> = a.args.iter().map(|t| self.arg(t, b)).collect();
        let p = a.pred as usize;
        match self.db.get(a.pred, &args) {
            None => {
                if positive {
                    Gf::False
                } else {
                    Gf::True
                }
            }
            Some(_) if !self.fluent[p] && !self.derived[p] => {
                if positive {
                    Gf::True
                } else {
                    Gf::False
                }
            }
            Some(id) => Gf::Lit(Literal::new(out.db_to_task[id as usize], positive)),
        }
    }

    fn ground(&self, out: &Out, c: &Nnf, b: &mut Vec<u32>, var_types: &[Vec<u32>]) -> Gf {
        match c {
            Nnf::True => Gf::True,
            Nnf::False => Gf::False,
            Nnf::Lit(pos, a) => self.atom_literal(out, *pos, a, b),
            Nnf::Eq(pos, x, y) => {
                if (self.arg(x, b) == self.arg(y, b)) == *pos {
                    Gf::True
                } else {
                    Gf::False
                }
            }
            Nnf::And(parts) => {
                let mut acc = Vec::with_capacity(parts.len());
                for p in parts {
                    match self.ground(out, p, b, var_types) {
                        Gf::False => return Gf::False,
                        g => acc.push(g),
                    }
                }
                gconj(acc)
            }
            Nnf::Or(parts) => {
                let mut acc = Vec::with_capacity(parts.len());
                for p in parts {
                    match self.ground(out, p, b, var_types) {
                        Gf::True => return Gf::True,
                        g => acc.push(g),
                    }
                }
                gdisj(acc)
            }
            Nnf::Exists(vars, body) | Nnf::Forall(vars, body) => {
                let universal = matches!(c, Nnf::Forall(..));
                let mut acc = Vec::new();
                let mut decided = false;
                let mut visit = |b: &mut Vec<u32>| {
                    if decided {
                        return;
                    }
                    match (self.ground(out, body, b, var_types), universal) {
                        (Gf::False, true) => {
                            decided = true;
                        }
                        (Gf::True, false) => {
                            decided = true;
                        }
                        (Gf::True, true) | (Gf::False, false) => {}
                        (g, _) => acc.push(g),
                    }
                };
                match generator(body, universal, vars) {
                    // Only bindings under which the generator atom is reachable can matter:
                    // elsewhere the body is false (exists) or true (forall) outright.
                    Some(atom) => self.for_each_matching(atom, vars, var_types, b, &mut visit),
                    None => self.for_each_binding(vars, var_types, b, &mut visit),
                }
                match (decided, universal) {
                    (true, true) => Gf::False,
                    (true, false) => Gf::True,
                    (false, true) => gconj(acc),
                    (false, false) => gdisj(acc),
                }
            }
        }
    }

    /// Bindings of `vars` that make `atom` a reached fact (other variables of `vars`
    /// enumerated over their types).
    fn for_each_matching(
        &self,
        atom: &LAtom,
        vars: &[u32],
        var_types: &[Vec<u32>],
        b: &mut Vec<u32>,
        f: &mut dyn FnMut(&mut Vec<u32>),
    ) {
        let domains: Vec<Vec<u32>> = vars
            .iter()
            .map(|&v| self.syms.domain_of(&var_types[v as usize]))
            .collect();
        let rest: Vec<u32> = vars
            .iter()
            .copied()
            .filter(|v| !atom.args.contains(&LTerm::Var(*v)))
            .collect();
        for tuple in self.db.tuples_of(atom.pred) {
            let mut ok = true;
            let mut set: Vec<u32> = Vec::new();
            for (t, &o) in atom.args.iter().zip(tuple) {
                let want = match *t {
                    LTerm::Obj(x) => Some(x),
                    LTerm::Var(v) => match vars.iter().position(|&q| q == v) {
                        Some(k) if b[v as usize] == UNBOUND => {
                            if domains[k].binary_search(&o).is_err() {
                                ok = false;
                                break;
                            }
                            b[v as usize] = o;
                            set.push(v);
                            None
                        }
                        _ => Some(b[v as usize]),
                    },
                };
                if want.is_some_and(|w| w != o) {
                    ok = false;
                    break;
                }
            }
            if ok {
                self.for_each_binding(&rest, var_types, b, f);
            }
            for v in set {
                b[v as usize] = UNBOUND;
            }
        }
    }

    fn for_each_binding(
        &self,
        vars: &[u32],
        var_types: &[Vec<u32>],
        b: &mut Vec<u32>,
        f: &mut dyn FnMut(&mut Vec<u32>),
    ) {
        let Some((&v, rest)) = vars.split_first() else {
            f(b);
            return;
        };
        for o in self.syms.domain_of(&var_types[v as usize]) {
            b[v as usize] = o;
            self.for_each_binding(rest, var_types, b, f);
        }
        b[v as usize] = UNBOUND;
    }

    fn eval(&self, e: &LNum, b: &[u32]) -> Result<f64> {
        Ok(match e {
            LNum::Number(v) => *v,
            LNum::Fluent(f, args, span) => {
                let args: Vec<u32> = args.iter().map(|t| self.arg(t, b)).collect();
                *self.values.get(&(*f, args.clone())).ok_or_else(|| {
                    let names: Vec<&str> = args
                        .iter()
                        .map(|&o| self.syms.objects[o as usize].as_str())
                        .collect();
                    self.domain.source.error(
                        *span,
                        format!(
                            "the value of this function for ({}) is not given in `:init`",
                            names.join(" ")
                        ),
                    )
                })?
            }
            LNum::Binary(op, x, y) => {
                let (x, y) = (self.eval(x, b)?, self.eval(y, b)?);
                match op {
                    '+' => x + y,
                    '-' => x - y,
                    '*' => x * y,
                    _ => x / y,
                }
            }
            LNum::Neg(x) => -self.eval(x, b)?,
        })
    }

    /// Builds the ground task from the reachable instances.
    pub fn build(
        &self,
        actions: &[LAction],
        rules: &[LRule],
        action_instances: &[(usize, Vec<u32>)],
        rule_instances: &[(usize, Vec<u32>)],
        init_ids: &[u32],
    ) -> Result<GroundTask> {
        let mut out = Out {
            facts: Vec::new(),
            db_to_task: vec![UNBOUND; self.db.facts.len()],
            num_base: 0,
            axioms: Vec::new(),
        };
        for pass_derived in [false, true] {
            for id in 0..self.db.facts.len() as u32 {
                let (p, args) = self.db.args(id);
                let keep = if pass_derived {
                    self.derived[p as usize]
                } else {
                    self.fluent[p as usize]
                };
                if keep {
                    out.db_to_task[id as usize] = out.facts.len() as u32;
                    out.facts.push(self.fact_name(p, args));
                }
            }
            if !pass_derived {
                out.num_base = out.facts.len();
            }
        }
        let uses_costs =
            self.problem.metric.is_some() && actions.iter().any(|a| !a.costs.is_empty());

        let mut operators = Vec::with_capacity(action_instances.len());
        for (vi, local) in action_instances {
            let a = &actions[*vi];
            let mut b = vec![UNBOUND; a.var_types.len()];
            let mut slots: Vec<u32> = (0..a.params as u32).collect();
            slots.extend(&a.pre.exists);
            for (s, v) in slots.iter().zip(local) {
                b[*s as usize] = *v;
            }
            let mut parts: Vec<Gf> = Vec::new();
            for l in a.pre.literals.iter().chain(&a.pre.rest) {
                let g = self.ground(&out, l, &mut b, &a.var_types);
                let impossible = g == Gf::False;
                parts.push(g);
                if impossible {
                    break;
                }
            }
            let Some(pre) = out.literals(gconj(parts)) else {
                continue;
            };
            let mut effects = Vec::new();
            for e in &a.effects {
                let mut found: Vec<(Gf, u32)> = Vec::new();
                self.for_each_binding(&e.vars, &a.var_types, &mut b, &mut |b| {
                    let args: Vec<u32> = e.atom.args.iter().map(|t| self.arg(t, b)).collect();
                    let Some(id) = self.db.get(e.atom.pred, &args) else {
                        return;
                    };
                    let cond = self.ground(&out, &e.cond, b, &a.var_types);
                    if cond != Gf::False {
                        found.push((cond, out.db_to_task[id as usize]));
                    }
                });
                for (cond, fact) in found {
                    if let Some(condition) = out.literals(cond) {
                        effects.push(CondEffect {
                            condition,
                            fact,
                            add: e.add,
                        });
                    }
                }
            }
            let mut cost = 0.0;
            for c in &a.costs {
                cost += self.eval(c, &b)?;
            }
            let cost = if uses_costs {
                self.cost_value(cost, a)?
            } else {
                1
            };
            let action = &self.domain.actions[a.action];
            operators.push(Operator {
                name: action.name.text.clone(),
                args: b[..a.params]
                    .iter()
                    .map(|&o| self.syms.objects[o as usize].clone())
                    .collect(),
                pre,
                effects,
                cost,
            });
        }

        for (ri, local) in rule_instances {
            let r = &rules[*ri];
            let mut b = vec![UNBOUND; r.var_types.len()];
            let mut slots: Vec<u32> = (0..r.head.args.len() as u32).collect();
            slots.extend(&r.body.exists);
            for (s, v) in slots.iter().zip(local) {
                b[*s as usize] = *v;
            }
            let parts: Vec<Gf> = r
                .body
                .literals
                .iter()
                .chain(&r.body.rest)
                .map(|l| self.ground(&out, l, &mut b, &r.var_types))
                .collect();
            let args: Vec<u32> = r.head.args.iter().map(|t| self.arg(t, &b)).collect();
            let Some(id) = self.db.get(r.head.pred, &args) else {
                continue;
            };
            if let Some(body) = out.literals(gconj(parts)) {
                out.axioms.push(Axiom {
                    body,
                    head: out.db_to_task[id as usize],
                });
            }
        }

        let goal = self.goal(&mut out)?;
        let init = init_ids
            .iter()
            .map(|&i| out.db_to_task[i as usize])
            .filter(|&f| f != UNBOUND && (f as usize) < out.num_base)
            .collect();
        let (axioms, layer_starts) = stratify(&out, self.domain)?;
        Ok(GroundTask {
            facts: out.facts,
            num_base: out.num_base,
            init,
            goal,
            operators,
            axioms,
            layer_starts,
            uses_costs,
            axiom_index: Default::default(),
        })
    }

    fn cost_value(&self, cost: f64, a: &LAction) -> Result<u32> {
        if cost < 0.0 || cost.fract() != 0.0 || cost > f64::from(u32::MAX / 4) {
            let name = &self.domain.actions[a.action].name;
            return Err(self
                .domain
                .source
                .error(name.span, format!("action `{name}` has cost {cost}: only non-negative integer costs are supported"))
                .unsupported());
        }
        Ok(cost as u32)
    }

    fn goal(&self, out: &mut Out) -> Result<Vec<crate::task::Literal>> {
        let mut builder = SchemaBuilder::new(self.syms, &self.problem.source, &[])?;
        let nnf = builder.nnf(&self.problem.goal, true)?;
        let mut b = vec![UNBOUND; builder.var_types.len()];
        let g = self.ground(out, &nnf, &mut b, &builder.var_types);
        Ok(match out.literals(g) {
            Some(l) => l,
            // A goal that cannot hold: a fact nothing derives.
            None => vec![Literal::pos(
                out.fresh_derived("(new-axiom@unreachable-goal)".into()),
            )],
        })
    }

    fn fact_name(&self, pred: u32, args: &[u32]) -> String {
        let mut s = format!("({}", self.syms.predicates[pred as usize]);
        for &a in args {
            s.push(' ');
            s.push_str(&self.syms.objects[a as usize]);
        }
        s.push(')');
        s
    }
}

/// Orders axioms into layers: a negated derived fact is fully derived before it is read.
fn stratify(out: &Out, domain: &Domain) -> Result<(Vec<Axiom>, Vec<usize>)> {
    let nb = out.num_base as u32;
    let n = out.facts.len() - out.num_base;
    let mut layer = vec![0usize; n];
    loop {
        let mut changed = false;
        for ax in &out.axioms {
            for l in &ax.body {
                if l.fact() >= nb {
                    let need = layer[(l.fact() - nb) as usize] + usize::from(!l.is_positive());
                    let h = (ax.head - nb) as usize;
                    if layer[h] < need {
                        if need > n {
                            return Err(PddlError::Unsupported {
                                file: domain.source.name.clone(),
                                line: 1,
                                column: 1,
                                message: format!(
                                    "derived predicates are not stratified: {} depends on its own negation",
                                    out.facts[ax.head as usize]
                                ),
                            });
                        }
                        layer[h] = need;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut axioms = out.axioms.clone();
    axioms.sort_by_key(|a| layer[(a.head - nb) as usize]);
    let top = axioms.last().map_or(0, |a| layer[(a.head - nb) as usize]);
    let mut starts = vec![0];
    for l in 0..=top {
        let end = axioms.partition_point(|a| layer[(a.head - nb) as usize] <= l);
        starts.push(end);
    }
    if axioms.is_empty() {
        starts = vec![0, 0];
    }
    Ok((axioms, starts))
}

/// A literal of a quantifier's body that must hold (exists: a positive conjunct) or whose
/// negation must fail (forall: a negative disjunct) for a binding to matter, naming the
/// most quantified variables.
fn generator<'n>(body: &'n Nnf, universal: bool, vars: &[u32]) -> Option<&'n LAtom> {
    let parts: &[Nnf] = match (body, universal) {
        (Nnf::And(ps), false) | (Nnf::Or(ps), true) => ps,
        (lit @ Nnf::Lit(..), _) => std::slice::from_ref(lit),
        _ => return None,
    };
    parts
        .iter()
        .filter_map(|p| match p {
            Nnf::Lit(pos, a) if *pos != universal => Some(a),
            _ => None,
        })
        .max_by_key(|a| {
            vars.iter()
                .filter(|v| a.args.contains(&LTerm::Var(**v)))
                .count()
        })
        .filter(|a| vars.iter().any(|v| a.args.contains(&LTerm::Var(*v))))
}
