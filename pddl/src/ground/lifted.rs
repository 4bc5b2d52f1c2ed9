//! The lifted normal form the grounder works on: interned symbols, numbered variables,
//! conditions in negation normal form, top-level disjunctions split into clauses, and
//! effects flattened to `forall vars: when cond: literal`.

use crate::ast::{self, Condition, Domain, Effect, Problem, Term, Typed};
use crate::errors::Result;
use crate::source::{Source, Span};
use rustc_hash::FxHashMap;

/// A term after interning: a variable slot of its schema or an object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LTerm {
    /// Index into the schema's variable table.
    Var(u32),
    /// Object id.
    Obj(u32),
}

/// An atom after interning.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct LAtom {
    /// Predicate id.
    pub pred: u32,
    /// Arguments.
    pub args: Vec<LTerm>,
}

/// A condition in negation normal form.
#[derive(Debug, Clone, PartialEq)]
pub enum Nnf {
    /// Always true.
    True,
    /// Always false.
    False,
    /// A (possibly negated) atom.
    Lit(bool, LAtom),
    /// A (possibly negated) equality.
    Eq(bool, LTerm, LTerm),
    /// Conjunction.
    And(Vec<Nnf>),
    /// Disjunction.
    Or(Vec<Nnf>),
    /// `exists vars` (variable slots).
    Exists(Vec<u32>, Box<Nnf>),
    /// `forall vars` (variable slots).
    Forall(Vec<u32>, Box<Nnf>),
}

/// One disjunct of a condition: existential variables lifted out, literals, and
/// whatever could not be split (quantified or too large) kept whole.
#[derive(Debug, Clone, Default)]
pub struct Clause {
    /// Existential variables that become extra parameters.
    pub exists: Vec<u32>,
    /// Literal and equality leaves (`Nnf::Lit` / `Nnf::Eq`).
    pub literals: Vec<Nnf>,
    /// Sub-formulas evaluated at instantiation time.
    pub rest: Vec<Nnf>,
}

/// A flattened effect: for every binding of `vars`, when `cond` holds, set `atom` to `add`.
#[derive(Debug, Clone)]
pub struct LEffect {
    /// Universally quantified variable slots.
    pub vars: Vec<u32>,
    /// The effect condition.
    pub cond: Nnf,
    /// The atom set or cleared.
    pub atom: LAtom,
    /// Add (true) or delete (false).
    pub add: bool,
}

/// A lifted action after normalisation, one per disjunct of its precondition.
#[derive(Debug, Clone)]
pub struct LAction {
    /// Index of the action in the domain.
    pub action: usize,
    /// The number of declared parameters (the first slots).
    pub params: usize,
    /// The precondition disjunct of this variant.
    pub pre: Clause,
    /// The effects.
    pub effects: Vec<LEffect>,
    /// Expressions added to `total-cost`.
    pub costs: Vec<LNum>,
    /// Type of every variable slot.
    pub var_types: Vec<Vec<u32>>,
}

/// A lifted derived-predicate rule, one per disjunct of its body.
#[derive(Debug, Clone)]
pub struct LRule {
    /// The head atom (over the first slots).
    pub head: LAtom,
    /// The body disjunct.
    pub body: Clause,
    /// Type of every variable slot.
    pub var_types: Vec<Vec<u32>>,
}

/// A numeric expression for costs.
#[derive(Debug, Clone)]
pub enum LNum {
    /// A constant.
    Number(f64),
    /// A function term.
    Fluent(u32, Vec<LTerm>, Span),
    /// `+ - * /`.
    Binary(char, Box<LNum>, Box<LNum>),
    /// Negation.
    Neg(Box<LNum>),
}

/// Interned names of a problem and its domain.
#[derive(Debug, Default)]
pub struct Symbols {
    /// Object names by id.
    pub objects: Vec<String>,
    /// Object ids by name.
    pub object_ids: FxHashMap<String, u32>,
    /// Predicate names by id.
    pub predicates: Vec<String>,
    /// Predicate arities by id.
    pub arities: Vec<usize>,
    /// Predicate ids by name.
    pub predicate_ids: FxHashMap<String, u32>,
    /// Function ids by name.
    pub function_ids: FxHashMap<String, u32>,
    /// Objects of each type (subtypes included), sorted, by type id.
    pub type_objects: Vec<Vec<u32>>,
    /// Type ids by name.
    pub type_ids: FxHashMap<String, u32>,
}

impl Symbols {
    /// Builds the tables: types with their hierarchy, objects with their types.
    pub fn new(domain: &Domain, problem: &Problem) -> Result<Self> {
        let mut s = Symbols::default();
        let mut parents: Vec<Vec<u32>> = Vec::new();
        let type_id = |s: &mut Symbols, parents: &mut Vec<Vec<u32>>, name: &str| -> u32 {
            if let Some(&id) = s.type_ids.get(name) {
                return id;
            }
            let id = s.type_ids.len() as u32;
            s.type_ids.insert(name.to_string(), id);
            parents.push(Vec::new());
            id
        };
        type_id(&mut s, &mut parents, "object");
        for t in &domain.types {
            let id = type_id(&mut s, &mut parents, &t.name.text);
            for p in &t.types {
                let pid = type_id(&mut s, &mut parents, &p.text);
                if pid != id {
                    parents[id as usize].push(pid);
                }
            }
        }
        // Every type with its ancestors (the hierarchy is small; a walk per type is fine).
        let n_types = parents.len();
        let ancestors: Vec<Vec<u32>> = (0..n_types)
            .map(|t| {
                let mut seen = vec![false; n_types];
                let mut stack = vec![t as u32];
                let mut out = Vec::new();
                while let Some(x) = stack.pop() {
                    if !std::mem::replace(&mut seen[x as usize], true) {
                        out.push(x);
                        stack.extend(&parents[x as usize]);
                    }
                }
                if !out.contains(&0) {
                    out.push(0);
                }
                out
            })
            .collect();
        s.type_objects = vec![Vec::new(); n_types];
        for (list, src) in [
            (&domain.constants, &domain.source),
            (&problem.objects, &problem.source),
        ] {
            for o in list {
                let id = match s.object_ids.get(&o.name.text) {
                    Some(&id) => id,
                    None => {
                        let id = s.objects.len() as u32;
                        s.objects.push(o.name.text.clone());
                        s.object_ids.insert(o.name.text.clone(), id);
                        id
                    }
                };
                for ty in &o.types {
                    let tid = *s
                        .type_ids
                        .get(&ty.text)
                        .ok_or_else(|| src.error(ty.span, format!("unknown type `{ty}`")))?;
                    for &a in &ancestors[tid as usize] {
                        s.type_objects[a as usize].push(id);
                    }
                }
            }
        }
        for list in &mut s.type_objects {
            list.sort_unstable();
            list.dedup();
        }
        for p in &domain.predicates {
            s.add_predicate(&p.name.text, p.params.len());
        }
        for d in &domain.derived {
            s.add_predicate(&d.head.name.text, d.head.params.len());
        }
        for (i, f) in domain.functions.iter().enumerate() {
            s.function_ids.insert(f.name.text.clone(), i as u32);
        }
        let n = s.function_ids.len() as u32;
        s.function_ids.entry("total-cost".into()).or_insert(n);
        Ok(s)
    }

    /// Registers a predicate (idempotent) and returns its id.
    pub fn add_predicate(&mut self, name: &str, arity: usize) -> u32 {
        if let Some(&id) = self.predicate_ids.get(name) {
            return id;
        }
        let id = self.predicates.len() as u32;
        self.predicates.push(name.to_string());
        self.arities.push(arity);
        self.predicate_ids.insert(name.to_string(), id);
        id
    }

    /// The type ids of a declared type list (`either` gives several).
    fn types_of(&self, t: &Typed, src: &Source) -> Result<Vec<u32>> {
        t.types
            .iter()
            .map(|ty| {
                self.type_ids
                    .get(&ty.text)
                    .copied()
                    .ok_or_else(|| src.error(ty.span, format!("unknown type `{ty}`")))
            })
            .collect()
    }

    /// The objects a variable of the given type list ranges over.
    pub fn domain_of(&self, types: &[u32]) -> Vec<u32> {
        match types {
            [t] => self.type_objects[*t as usize].clone(),
            _ => {
                let mut all: Vec<u32> = types
                    .iter()
                    .flat_map(|t| self.type_objects[*t as usize].iter().copied())
                    .collect();
                all.sort_unstable();
                all.dedup();
                all
            }
        }
    }
}

/// Translates AST conditions and effects of one schema, allocating variable slots.
pub struct SchemaBuilder<'a> {
    syms: &'a Symbols,
    src: &'a Source,
    scope: Vec<(String, u32)>,
    /// Type of every allocated slot.
    pub var_types: Vec<Vec<u32>>,
}

impl<'a> SchemaBuilder<'a> {
    /// A builder whose first slots are `params`.
    pub fn new(syms: &'a Symbols, src: &'a Source, params: &[Typed]) -> Result<Self> {
        let mut b = SchemaBuilder {
            syms,
            src,
            scope: Vec::new(),
            var_types: Vec::new(),
        };
        b.bind(params)?;
        Ok(b)
    }

    fn bind(&mut self, vars: &[Typed]) -> Result<Vec<u32>> {
        let mut slots = Vec::new();
        for v in vars {
            let slot = self.var_types.len() as u32;
            self.var_types.push(self.syms.types_of(v, self.src)?);
            self.scope.push((v.name.text.clone(), slot));
            slots.push(slot);
        }
        Ok(slots)
    }

    fn unbind(&mut self, n: usize) {
        self.scope.truncate(self.scope.len() - n);
    }

    fn term(&self, t: &Term) -> Result<LTerm> {
        match t {
            Term::Var(v) => self
                .scope
                .iter()
                .rev()
                .find(|(n, _)| *n == v.text)
                .map(|(_, s)| LTerm::Var(*s))
                .ok_or_else(|| {
                    self.src
                        .error(v.span, format!("variable `{v}` is not bound here"))
                }),
            Term::Const(c) => self
                .syms
                .object_ids
                .get(&c.text)
                .map(|&o| LTerm::Obj(o))
                .ok_or_else(|| self.src.error(c.span, format!("undefined object `{c}`"))),
        }
    }

    /// Interns an atom.
    pub fn atom(&self, a: &ast::Atom) -> Result<LAtom> {
        let pred = *self
            .syms
            .predicate_ids
            .get(&a.predicate.text)
            .ok_or_else(|| {
                self.src.error(
                    a.predicate.span,
                    format!("undeclared predicate `{}`", a.predicate),
                )
            })?;
        let args = a
            .args
            .iter()
            .map(|t| self.term(t))
            .collect::<Result<Vec<_>>>()?;
        if args.len() != self.syms.arities[pred as usize] {
            return Err(self.src.error(
                a.predicate.span,
                format!(
                    "wrong arity: predicate `{}` takes {} argument(s), given {}",
                    a.predicate,
                    self.syms.arities[pred as usize],
                    args.len()
                ),
            ));
        }
        Ok(LAtom { pred, args })
    }

    /// Negation normal form of `c` (negated when `positive` is false).
    pub fn nnf(&mut self, c: &Condition, positive: bool) -> Result<Nnf> {
        Ok(match c {
            Condition::And(cs) | Condition::Or(cs) => {
                let parts = cs
                    .iter()
                    .map(|c| self.nnf(c, positive))
                    .collect::<Result<Vec<_>>>()?;
                if matches!(c, Condition::And(_)) == positive {
                    conj(parts)
                } else {
                    disj(parts)
                }
            }
            Condition::Not(c) => self.nnf(c, !positive)?,
            Condition::Imply(a, b) => {
                // a -> b is (not a) or b; negated, a and (not b).
                let nb = self.nnf(b, positive)?;
                if positive {
                    disj(vec![self.nnf(a, false)?, nb])
                } else {
                    conj(vec![self.nnf(a, true)?, nb])
                }
            }
            Condition::Exists(vars, body) | Condition::Forall(vars, body) => {
                let slots = self.bind(vars)?;
                let inner = self.nnf(body, positive)?;
                self.unbind(vars.len());
                if matches!(c, Condition::Exists(..)) == positive {
                    Nnf::Exists(slots, Box::new(inner))
                } else {
                    Nnf::Forall(slots, Box::new(inner))
                }
            }
            Condition::Atom(a) => Nnf::Lit(positive, self.atom(a)?),
            Condition::Equals(a, b, _) => Nnf::Eq(positive, self.term(a)?, self.term(b)?),
            Condition::Compare(_, _, _, span) => {
                return Err(self
                    .src
                    .error(
                        *span,
                        "numeric conditions are not supported by this planner",
                    )
                    .unsupported());
            }
        })
    }

    /// Flattens an effect into `out`, and collects `total-cost` increases.
    pub fn effects(
        &mut self,
        e: &Effect,
        vars: &[u32],
        cond: &Nnf,
        out: &mut Vec<LEffect>,
        costs: &mut Vec<LNum>,
    ) -> Result<()> {
        match e {
            Effect::And(es) => {
                for e in es {
                    self.effects(e, vars, cond, out, costs)?;
                }
            }
            Effect::Forall(vs, body) => {
                let slots = self.bind(vs)?;
                let mut all = vars.to_vec();
                all.extend(slots);
                self.effects(body, &all, cond, out, costs)?;
                self.unbind(vs.len());
            }
            Effect::When(c, body) => {
                let c = conj(vec![cond.clone(), self.nnf(c, true)?]);
                self.effects(body, vars, &c, out, costs)?;
            }
            Effect::Add(a) | Effect::Delete(a) => out.push(LEffect {
                vars: vars.to_vec(),
                cond: cond.clone(),
                atom: self.atom(a)?,
                add: matches!(e, Effect::Add(_)),
            }),
            Effect::Numeric(op, f, value, span) => {
                if f.predicate.text != "total-cost" {
                    // Other numeric fluents are parsed but do not influence search.
                    return Ok(());
                }
                if *op != ast::Assign::Increase {
                    return Err(self
                        .src
                        .error(*span, "only `increase` of `total-cost` is supported")
                        .unsupported());
                }
                if !vars.is_empty() || *cond != Nnf::True {
                    return Err(self
                        .src
                        .error(*span, "a cost inside `forall` or `when` is not supported")
                        .unsupported());
                }
                costs.push(self.num(value)?);
            }
        }
        Ok(())
    }

    fn num(&self, e: &ast::NumExpr) -> Result<LNum> {
        Ok(match e {
            ast::NumExpr::Number(v) => LNum::Number(*v),
            ast::NumExpr::Fluent(f) => {
                let id = *self
                    .syms
                    .function_ids
                    .get(&f.predicate.text)
                    .ok_or_else(|| {
                        self.src.error(
                            f.predicate.span,
                            format!("undeclared function `{}`", f.predicate),
                        )
                    })?;
                LNum::Fluent(
                    id,
                    f.args.iter().map(|t| self.term(t)).collect::<Result<_>>()?,
                    f.span,
                )
            }
            ast::NumExpr::Binary(op, a, b) => {
                LNum::Binary(*op, Box::new(self.num(a)?), Box::new(self.num(b)?))
            }
            ast::NumExpr::Neg(a) => LNum::Neg(Box::new(self.num(a)?)),
        })
    }
}

/// Conjunction with constant folding and flattening.
pub fn conj(parts: Vec<Nnf>) -> Nnf {
    let mut out = Vec::new();
    for p in parts {
        match p {
            Nnf::True => {}
            Nnf::False => return Nnf::False,
            Nnf::And(inner) => out.extend(inner),
            p => out.push(p),
        }
    }
    match out.len() {
        0 => Nnf::True,
        1 => out.pop().unwrap_or(Nnf::True),
        _ => Nnf::And(out),
    }
}

/// Disjunction with constant folding and flattening.
pub fn disj(parts: Vec<Nnf>) -> Nnf {
    let mut out = Vec::new();
    for p in parts {
        match p {
            Nnf::False => {}
            Nnf::True => return Nnf::True,
            Nnf::Or(inner) => out.extend(inner),
            p => out.push(p),
        }
    }
    match out.len() {
        0 => Nnf::False,
        1 => out.pop().unwrap_or(Nnf::False),
        _ => Nnf::Or(out),
    }
}

/// Most disjuncts a condition is split into before the rest is kept whole.
const MAX_CLAUSES: usize = 32;

/// Splits a condition into disjunctive clauses (lifting top-level existentials).
pub fn clauses(c: &Nnf) -> Vec<Clause> {
    match c {
        Nnf::True => vec![Clause::default()],
        Nnf::False => Vec::new(),
        Nnf::Lit(..) | Nnf::Eq(..) => vec![Clause {
            literals: vec![c.clone()],
            ..Clause::default()
        }],
        Nnf::Forall(..) => vec![Clause {
            rest: vec![c.clone()],
            ..Clause::default()
        }],
        Nnf::Exists(vars, body) => {
            let mut cs = clauses(body);
            for cl in &mut cs {
                cl.exists.splice(0..0, vars.iter().copied());
            }
            cs
        }
        Nnf::Or(parts) => {
            let mut out = Vec::new();
            for p in parts {
                out.extend(clauses(p));
                if out.len() > MAX_CLAUSES {
                    return vec![Clause {
                        rest: vec![c.clone()],
                        ..Clause::default()
                    }];
                }
            }
            out
        }
        Nnf::And(parts) => {
            let mut acc = vec![Clause::default()];
            for p in parts {
                let cs = clauses(p);
                if acc.len() * cs.len() > MAX_CLAUSES {
                    // Too many combinations: keep this part whole in every clause.
                    for a in &mut acc {
                        a.rest.push(p.clone());
                    }
                    continue;
                }
                let mut next = Vec::with_capacity(acc.len() * cs.len());
                for a in &acc {
                    for b in &cs {
                        let mut m = a.clone();
                        m.exists.extend(&b.exists);
                        m.literals.extend(b.literals.iter().cloned());
                        m.rest.extend(b.rest.iter().cloned());
                        next.push(m);
                    }
                }
                acc = next;
            }
            acc
        }
    }
}

/// Normalises every action and derived rule of a domain.
pub fn normalize(domain: &Domain, syms: &Symbols) -> Result<(Vec<LAction>, Vec<LRule>)> {
    let src = &*domain.source;
    let mut actions = Vec::new();
    for (ai, a) in domain.actions.iter().enumerate() {
        let mut b = SchemaBuilder::new(syms, src, &a.params)?;
        let pre = b.nnf(&a.precondition, true)?;
        let mut effects = Vec::new();
        let mut costs = Vec::new();
        b.effects(&a.effect, &[], &Nnf::True, &mut effects, &mut costs)?;
        for clause in clauses(&pre) {
            actions.push(LAction {
                action: ai,
                params: a.params.len(),
                pre: clause,
                effects: effects.clone(),
                costs: costs.clone(),
                var_types: b.var_types.clone(),
            });
        }
    }
    let mut rules = Vec::new();
    for d in &domain.derived {
        let mut b = SchemaBuilder::new(syms, src, &d.head.params)?;
        let body = b.nnf(&d.body, true)?;
        let pred = syms.predicate_ids[&d.head.name.text];
        let head = LAtom {
            pred,
            args: (0..d.head.params.len() as u32).map(LTerm::Var).collect(),
        };
        for clause in clauses(&body) {
            rules.push(LRule {
                head: head.clone(),
                body: clause,
                var_types: b.var_types.clone(),
            });
        }
    }
    Ok((actions, rules))
}
