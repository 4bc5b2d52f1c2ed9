//! The typed syntax tree of PDDL domains and problems, with source spans.
//!
//! Names are lower-cased (PDDL is case-insensitive). Items built in code use
//! `Span::default()` and a `<memory>` source.

use crate::source::{Source, Span};
use std::sync::Arc;

/// A name or variable with where it was written.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Name {
    /// Lower-cased text; variables keep their leading `?`.
    pub text: String,
    /// Where it stands in its source.
    pub span: Span,
}

impl Name {
    /// A name built in code.
    pub fn new(text: impl Into<String>) -> Self {
        Name {
            text: text.into().to_lowercase(),
            span: Span::default(),
        }
    }
}

impl std::fmt::Display for Name {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// A name with its declared type: one type, or several for `(either a b)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Typed {
    /// The declared name (object, constant, variable or type).
    pub name: Name,
    /// The declared type(s); `object` when none was written.
    pub types: Vec<Name>,
}

impl Typed {
    /// A name of type `object`.
    pub fn untyped(name: impl Into<String>) -> Self {
        Typed {
            name: Name::new(name),
            types: vec![Name::new("object")],
        }
    }

    /// A name of the given type.
    pub fn of(name: impl Into<String>, ty: impl Into<String>) -> Self {
        Typed {
            name: Name::new(name),
            types: vec![Name::new(ty)],
        }
    }
}

/// A predicate or function signature.
#[derive(Debug, Clone, PartialEq)]
pub struct Signature {
    /// Its name.
    pub name: Name,
    /// Its typed parameters.
    pub params: Vec<Typed>,
}

/// An argument: a variable (`?x`) or an object/constant name.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Term {
    /// `?x`
    Var(Name),
    /// An object or constant.
    Const(Name),
}

impl Term {
    /// The written name.
    pub fn name(&self) -> &Name {
        match self {
            Term::Var(n) | Term::Const(n) => n,
        }
    }
}

/// `(pred arg ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    /// The predicate name.
    pub predicate: Name,
    /// The arguments.
    pub args: Vec<Term>,
    /// The whole atom.
    pub span: Span,
}

impl Atom {
    /// The predicate's and the arguments' names: the atom as a ground fact.
    pub fn fact(&self) -> (String, Vec<String>) {
        (
            self.predicate.text.clone(),
            self.args.iter().map(|t| t.name().text.clone()).collect(),
        )
    }
}

/// Comparison operators of numeric conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `=`
    Eq,
    /// `>=`
    Ge,
    /// `>`
    Gt,
}

/// A numeric expression.
#[derive(Debug, Clone, PartialEq)]
pub enum NumExpr {
    /// A literal number.
    Number(f64),
    /// A function term `(f arg ...)` (or `total-cost`).
    Fluent(Atom),
    /// `(op a b)` with op one of `+ - * /`.
    Binary(char, Box<NumExpr>, Box<NumExpr>),
    /// `(- a)`
    Neg(Box<NumExpr>),
}

/// A goal description (precondition, goal, derived-predicate body).
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// `(and)`: true.
    And(Vec<Condition>),
    /// `(or ...)`
    Or(Vec<Condition>),
    /// `(not c)`
    Not(Box<Condition>),
    /// `(imply a b)`
    Imply(Box<Condition>, Box<Condition>),
    /// `(exists (vars) c)`
    Exists(Vec<Typed>, Box<Condition>),
    /// `(forall (vars) c)`
    Forall(Vec<Typed>, Box<Condition>),
    /// A predicate atom.
    Atom(Atom),
    /// `(= a b)` between objects.
    Equals(Term, Term, Span),
    /// A numeric comparison (parsed; the planner refuses it).
    Compare(Comparison, NumExpr, NumExpr, Span),
}

impl NumExpr {
    /// The function terms of the expression, in order.
    pub fn functions<'a>(&'a self, out: &mut Vec<&'a Atom>) {
        match self {
            NumExpr::Number(_) => {}
            NumExpr::Fluent(f) => out.push(f),
            NumExpr::Binary(_, a, b) => {
                a.functions(out);
                b.functions(out);
            }
            NumExpr::Neg(a) => a.functions(out),
        }
    }
}

impl Condition {
    /// The empty conjunction.
    pub fn truth() -> Self {
        Condition::And(Vec::new())
    }

    /// Calls `f` on every predicate atom of the condition, under negations, implications and
    /// quantifiers too.
    pub fn for_each_atom<'a>(&'a self, f: &mut dyn FnMut(&'a Atom)) {
        match self {
            Condition::And(cs) | Condition::Or(cs) => cs.iter().for_each(|c| c.for_each_atom(f)),
            Condition::Not(c) | Condition::Exists(_, c) | Condition::Forall(_, c) => {
                c.for_each_atom(f)
            }
            Condition::Imply(a, b) => {
                a.for_each_atom(f);
                b.for_each_atom(f);
            }
            Condition::Atom(a) => f(a),
            Condition::Equals(..) | Condition::Compare(..) => {}
        }
    }

    /// The variables of the condition bound neither by `bound` nor by a quantifier inside
    /// it (function terms' arguments included), in order of first use.
    pub fn free_variables(&self, bound: &[String]) -> Vec<Name> {
        fn walk(c: &Condition, bound: &mut Vec<String>, out: &mut Vec<Name>) {
            let terms = |ts: &[Term], bound: &Vec<String>, out: &mut Vec<Name>| {
                for t in ts {
                    if let Term::Var(v) = t
                        && !bound.contains(&v.text)
                        && !out.iter().any(|o| o.text == v.text)
                    {
                        out.push(v.clone());
                    }
                }
            };
            match c {
                Condition::And(cs) | Condition::Or(cs) => {
                    cs.iter().for_each(|c| walk(c, bound, out))
                }
                Condition::Not(c) => walk(c, bound, out),
                Condition::Imply(a, b) => {
                    walk(a, bound, out);
                    walk(b, bound, out);
                }
                Condition::Exists(vars, c) | Condition::Forall(vars, c) => {
                    let n = bound.len();
                    bound.extend(vars.iter().map(|v| v.name.text.clone()));
                    walk(c, bound, out);
                    bound.truncate(n);
                }
                Condition::Atom(a) => terms(&a.args, bound, out),
                Condition::Equals(a, b, _) => terms(&[a.clone(), b.clone()], bound, out),
                Condition::Compare(_, a, b, _) => {
                    let mut fs = Vec::new();
                    a.functions(&mut fs);
                    b.functions(&mut fs);
                    for f in fs {
                        terms(&f.args, bound, out);
                    }
                }
            }
        }
        let mut out = Vec::new();
        walk(self, &mut bound.to_vec(), &mut out);
        out
    }
}

/// Assignment operators of numeric effects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Assign {
    /// `increase`
    Increase,
    /// `decrease`
    Decrease,
    /// `assign`
    Assign,
    /// `scale-up`
    ScaleUp,
    /// `scale-down`
    ScaleDown,
}

/// An effect.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// `(and ...)`
    And(Vec<Effect>),
    /// `(forall (vars) e)`
    Forall(Vec<Typed>, Box<Effect>),
    /// `(when c e)`
    When(Condition, Box<Effect>),
    /// An atom made true.
    Add(Atom),
    /// `(not atom)`: an atom made false.
    Delete(Atom),
    /// `(increase (total-cost) 3)` and the other numeric updates.
    Numeric(Assign, Atom, NumExpr, Span),
}

impl Effect {
    /// Calls `f` on every atom the effect adds (`true`) or deletes (`false`), under
    /// conjunctions, quantifiers and conditions too.
    pub fn for_each_literal<'a>(&'a self, f: &mut dyn FnMut(bool, &'a Atom)) {
        match self {
            Effect::And(es) => es.iter().for_each(|e| e.for_each_literal(f)),
            Effect::Forall(_, e) | Effect::When(_, e) => e.for_each_literal(f),
            Effect::Add(a) => f(true, a),
            Effect::Delete(a) => f(false, a),
            Effect::Numeric(..) => {}
        }
    }
}

/// An action schema.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// Its name.
    pub name: Name,
    /// Its typed parameters.
    pub params: Vec<Typed>,
    /// Its precondition (`(and)` when absent).
    pub precondition: Condition,
    /// Its effect.
    pub effect: Effect,
}

/// `(:derived (p ?x) body)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Derived {
    /// The derived predicate and its typed parameters.
    pub head: Signature,
    /// The rule body.
    pub body: Condition,
}

/// A domain file.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// `(domain NAME)`
    pub name: Name,
    /// Requirement flags, with their leading `:`.
    pub requirements: Vec<Name>,
    /// Declared types: each with its parent type(s).
    pub types: Vec<Typed>,
    /// Domain constants.
    pub constants: Vec<Typed>,
    /// Predicate signatures.
    pub predicates: Vec<Signature>,
    /// Function signatures.
    pub functions: Vec<Signature>,
    /// Action schemas.
    pub actions: Vec<Action>,
    /// Derived-predicate rules.
    pub derived: Vec<Derived>,
    /// Where the domain was read from.
    pub source: Arc<Source>,
    /// What was repaired while reading (a declaration repeated alike, a function used
    /// undeclared), each with its file, line and column: for the caller to show.
    pub warnings: Vec<String>,
}

/// One `:init` entry.
#[derive(Debug, Clone, PartialEq)]
pub enum InitItem {
    /// A true ground atom.
    Fact(Atom),
    /// `(= (f args) value)`
    Value(Atom, f64),
}

/// The problem's metric.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// `minimize` (true) or `maximize`.
    pub minimize: bool,
    /// The expression.
    pub expr: NumExpr,
}

/// A problem file.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// `(problem NAME)`
    pub name: Name,
    /// `(:domain NAME)`
    pub domain: Name,
    /// Requirement flags.
    pub requirements: Vec<Name>,
    /// Problem objects.
    pub objects: Vec<Typed>,
    /// The initial state.
    pub init: Vec<InitItem>,
    /// The goal.
    pub goal: Condition,
    /// The metric, if any.
    pub metric: Option<Metric>,
    /// Where the problem was read from.
    pub source: Arc<Source>,
    /// What was repaired while reading (parentheses left open at the end), each with its
    /// file, line and column: for the caller to show.
    pub warnings: Vec<String>,
}

impl Domain {
    /// Whether the domain asks for action costs (`:action-costs`) or increases `total-cost`.
    pub fn uses_total_cost(&self) -> bool {
        fn touches(e: &Effect) -> bool {
            match e {
                Effect::And(es) => es.iter().any(touches),
                Effect::Forall(_, e) | Effect::When(_, e) => touches(e),
                Effect::Numeric(_, f, _, _) => f.predicate.text == "total-cost",
                _ => false,
            }
        }
        self.actions.iter().any(|a| touches(&a.effect))
    }
}
