//! Consistency checks: every name used is declared, with the right arity and a known type.

use crate::ast::{
    Atom, Condition, Domain, Effect, InitItem, Name, NumExpr, Problem, Signature, Term, Typed,
};
use crate::errors::{PddlError, Result};
use crate::source::Source;
use crate::stream::StreamFile;
use rustc_hash::{FxHashMap, FxHashSet};

/// Names a domain declares, for checking its own bodies and its problems.
struct Declarations<'a> {
    source: &'a Source,
    types: FxHashSet<&'a str>,
    predicates: FxHashMap<&'a str, usize>,
    functions: FxHashMap<&'a str, usize>,
    objects: FxHashSet<&'a str>,
}

impl<'a> Declarations<'a> {
    fn err(&self, name: &Name, message: String) -> PddlError {
        self.source.error(name.span, message)
    }

    fn check_types(&self, typed: &[Typed]) -> Result<()> {
        for t in typed {
            for ty in &t.types {
                if !self.types.contains(ty.text.as_str()) {
                    return Err(self.err(ty, format!("unknown type `{ty}`")));
                }
            }
        }
        Ok(())
    }

    fn check_atom(&self, atom: &Atom, scope: &[&str]) -> Result<()> {
        let arity = self
            .predicates
            .get(atom.predicate.text.as_str())
            .ok_or_else(|| {
                self.err(
                    &atom.predicate,
                    format!("undeclared predicate `{}`", atom.predicate),
                )
            })?;
        self.check_arity(atom, *arity, "predicate")?;
        self.check_terms(&atom.args, scope)
    }

    fn check_arity(&self, atom: &Atom, arity: usize, what: &str) -> Result<()> {
        if atom.args.len() != arity {
            return Err(self.err(
                &atom.predicate,
                format!(
                    "wrong arity: {what} `{}` takes {arity} argument(s), given {}",
                    atom.predicate,
                    atom.args.len()
                ),
            ));
        }
        Ok(())
    }

    fn check_terms(&self, terms: &[Term], scope: &[&str]) -> Result<()> {
        for t in terms {
            match t {
                Term::Var(v) if !scope.contains(&v.text.as_str()) => {
                    return Err(self.err(v, format!("variable `{v}` is not bound here")));
                }
                Term::Const(c) if !self.objects.contains(c.text.as_str()) => {
                    return Err(self.err(c, format!("undefined object `{c}`")));
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn check_function(&self, f: &Atom, scope: &[&str]) -> Result<()> {
        if f.predicate.text == "total-cost" && f.args.is_empty() {
            return Ok(());
        }
        let arity = self
            .functions
            .get(f.predicate.text.as_str())
            .ok_or_else(|| {
                self.err(
                    &f.predicate,
                    format!("undeclared function `{}`", f.predicate),
                )
            })?;
        self.check_arity(f, *arity, "function")?;
        self.check_terms(&f.args, scope)
    }

    fn check_num(&self, e: &NumExpr, scope: &[&str]) -> Result<()> {
        match e {
            NumExpr::Number(_) => Ok(()),
            NumExpr::Fluent(f) => self.check_function(f, scope),
            NumExpr::Binary(_, a, b) => {
                self.check_num(a, scope)?;
                self.check_num(b, scope)
            }
            NumExpr::Neg(a) => self.check_num(a, scope),
        }
    }

    fn with_vars<'s>(&self, scope: &[&'s str], vars: &'s [Typed]) -> Result<Vec<&'s str>> {
        self.check_types(vars)?;
        check_unique(self.source, vars.iter().map(|v| &v.name), "variable")?;
        let mut s = scope.to_vec();
        s.extend(vars.iter().map(|v| v.name.text.as_str()));
        Ok(s)
    }

    fn check_condition(&self, c: &Condition, scope: &[&str]) -> Result<()> {
        match c {
            Condition::And(cs) | Condition::Or(cs) => {
                cs.iter().try_for_each(|c| self.check_condition(c, scope))
            }
            Condition::Not(c) => self.check_condition(c, scope),
            Condition::Imply(a, b) => {
                self.check_condition(a, scope)?;
                self.check_condition(b, scope)
            }
            Condition::Exists(vars, body) | Condition::Forall(vars, body) => {
                let inner = self.with_vars(scope, vars)?;
                self.check_condition(body, &inner)
            }
            Condition::Atom(a) => self.check_atom(a, scope),
            Condition::Equals(a, b, _) => self.check_terms(&[a.clone(), b.clone()], scope),
            Condition::Compare(_, a, b, _) => {
                self.check_num(a, scope)?;
                self.check_num(b, scope)
            }
        }
    }

    fn check_effect(&self, e: &Effect, scope: &[&str]) -> Result<()> {
        match e {
            Effect::And(es) => es.iter().try_for_each(|e| self.check_effect(e, scope)),
            Effect::Forall(vars, body) => {
                let inner = self.with_vars(scope, vars)?;
                self.check_effect(body, &inner)
            }
            Effect::When(c, body) => {
                self.check_condition(c, scope)?;
                self.check_effect(body, scope)
            }
            Effect::Add(a) | Effect::Delete(a) => self.check_atom(a, scope),
            Effect::Numeric(_, f, value, _) => {
                self.check_function(f, scope)?;
                self.check_num(value, scope)
            }
        }
    }
}

fn check_unique<'a>(
    source: &Source,
    names: impl Iterator<Item = &'a Name>,
    what: &str,
) -> Result<()> {
    let mut seen: FxHashMap<&str, &Name> = FxHashMap::default();
    for n in names {
        if let Some(first) = seen.insert(n.text.as_str(), n) {
            let (line, column) = source.line_column(first.span.start);
            return Err(source.error(
                n.span,
                format!("duplicate {what} `{n}` (first declared at {line}:{column})"),
            ));
        }
    }
    Ok(())
}

fn declarations<'a>(domain: &'a Domain) -> Result<Declarations<'a>> {
    let src = &*domain.source;
    // A type may be declared more than once, its parents merged (IPC's storage does this).
    check_unique(src, domain.constants.iter().map(|t| &t.name), "constant")?;
    check_unique(src, domain.predicates.iter().map(|t| &t.name), "predicate")?;
    check_unique(src, domain.functions.iter().map(|t| &t.name), "function")?;
    check_unique(src, domain.actions.iter().map(|t| &t.name), "action")?;
    let mut types: FxHashSet<&str> = domain.types.iter().map(|t| t.name.text.as_str()).collect();
    types.insert("object");
    let mut predicates: FxHashMap<&str, usize> = domain
        .predicates
        .iter()
        .map(|p| (p.name.text.as_str(), p.params.len()))
        .collect();
    // Derived predicates should be declared, but PDDLStream domains sometimes only define them.
    for d in &domain.derived {
        predicates
            .entry(d.head.name.text.as_str())
            .or_insert(d.head.params.len());
    }
    let functions = domain
        .functions
        .iter()
        .map(|f| (f.name.text.as_str(), f.params.len()))
        .collect();
    let objects = domain
        .constants
        .iter()
        .map(|c| c.name.text.as_str())
        .collect();
    let decl = Declarations {
        source: src,
        types,
        predicates,
        functions,
        objects,
    };
    decl.check_types(&domain.types)?;
    decl.check_types(&domain.constants)?;
    // Parameter names of predicate declarations are placeholders: IPC files repeat them.
    for sig in domain.predicates.iter().chain(&domain.functions) {
        decl.check_types(&sig.params)?;
    }
    Ok(decl)
}

fn check_signature(decl: &Declarations<'_>, sig: &Signature) -> Result<()> {
    decl.check_types(&sig.params)?;
    check_unique(decl.source, sig.params.iter().map(|v| &v.name), "parameter")
}

/// Checks a domain: declarations unique, types known, every atom declared with its arity,
/// every variable bound, every constant defined.
pub fn check_domain(domain: &Domain) -> Result<()> {
    let decl = declarations(domain)?;
    for a in &domain.actions {
        let scope = decl.with_vars(&[], &a.params)?;
        decl.check_condition(&a.precondition, &scope)?;
        decl.check_effect(&a.effect, &scope)?;
    }
    for d in &domain.derived {
        check_signature(&decl, &d.head)?;
        // Every rule of a derived predicate has the arity it is declared (or first defined) with.
        if let Some(&arity) = decl.predicates.get(d.head.name.text.as_str())
            && arity != d.head.params.len()
        {
            return Err(decl.err(
                &d.head.name,
                format!(
                    "wrong arity: derived predicate `{}` takes {arity} argument(s), this rule has {}",
                    d.head.name,
                    d.head.params.len()
                ),
            ));
        }
        let scope: Vec<&str> = d.head.params.iter().map(|p| p.name.text.as_str()).collect();
        decl.check_condition(&d.body, &scope)?;
    }
    Ok(())
}

/// Checks a problem against its domain.
pub fn check_problem(domain: &Domain, problem: &Problem) -> Result<()> {
    let mut decl = declarations(domain)?;
    decl.source = &problem.source;
    decl.check_types(&problem.objects)?;
    // An object may repeat a domain constant of the same type (IPC files do), not another object.
    check_unique(
        &problem.source,
        problem.objects.iter().map(|o| &o.name),
        "object",
    )?;
    for o in &problem.objects {
        decl.objects.insert(o.name.text.as_str());
    }
    for item in &problem.init {
        match item {
            InitItem::Fact(a) => decl.check_atom(a, &[])?,
            InitItem::Value(f, _) => decl.check_function(f, &[])?,
        }
    }
    decl.check_condition(&problem.goal, &[])?;
    if let Some(m) = &problem.metric {
        decl.check_num(&m.expr, &[])?;
    }
    Ok(())
}

/// Checks a stream file against the domain whose facts it certifies. As in PDDLStream, a
/// stream may name a predicate the domain does not declare (a static fact the problem
/// supplies); such a predicate is declared by its first use, and every use must agree on
/// its arity with the domain and with each other.
pub fn check_streams(domain: &Domain, streams: &StreamFile) -> Result<()> {
    let mut decl = declarations(domain)?;
    decl.source = &streams.source;
    check_unique(
        &streams.source,
        streams.streams.iter().map(|s| &s.name),
        "stream",
    )?;
    let mut atoms: Vec<(&Atom, Vec<&str>)> = Vec::new();
    for s in &streams.streams {
        let scope: Vec<&str> = s
            .inputs
            .iter()
            .chain(&s.outputs)
            .map(|v| v.text.as_str())
            .collect();
        atoms.extend(
            s.domain
                .iter()
                .chain(&s.certified)
                .map(|a| (a, scope.clone())),
        );
    }
    for r in &streams.rules {
        let scope: Vec<&str> = r.inputs.iter().map(|v| v.text.as_str()).collect();
        atoms.extend(
            r.domain
                .iter()
                .chain(&r.certified)
                .map(|a| (a, scope.clone())),
        );
    }
    for (a, _) in &atoms {
        decl.predicates
            .entry(a.predicate.text.as_str())
            .or_insert(a.args.len());
    }
    for (a, scope) in &atoms {
        decl.check_atom(a, scope)?;
    }
    for f in streams.functions.iter().chain(&streams.predicates) {
        let scope: Vec<&str> = f.head.args.iter().map(|t| t.name().text.as_str()).collect();
        f.domain.for_each_atom(&mut |a| {
            decl.predicates
                .entry(a.predicate.text.as_str())
                .or_insert(a.args.len());
        });
        decl.check_condition(&f.domain, &scope)?;
    }
    Ok(())
}

/// Drops the `:init` facts that name an object the problem and domain never declare, each
/// with a warning (file, line and column) in `problem.warnings`, as published files
/// sometimes hold a typo there; the checker would refuse the problem otherwise. Returns the
/// new warnings.
pub fn repair_problem(domain: &Domain, problem: &mut Problem) -> Vec<String> {
    let known: FxHashSet<String> = domain
        .constants
        .iter()
        .chain(&problem.objects)
        .map(|t| t.name.text.clone())
        .collect();
    let mut warnings = Vec::new();
    let source = problem.source.clone();
    problem.init.retain(|item| {
        let atom = match item {
            InitItem::Fact(a) | InitItem::Value(a, _) => a,
        };
        let unknown = atom.args.iter().find_map(|t| match t {
            Term::Const(c) if !known.contains(&c.text) => Some(c),
            _ => None,
        });
        match unknown {
            Some(c) => {
                let text = source
                    .text
                    .get(atom.span.start..atom.span.end)
                    .unwrap_or(atom.predicate.text.as_str());
                warnings.push(format!(
                    "{}: `{c}` is not an object of the problem; the fact `{text}` is dropped",
                    source.location(c.span)
                ));
                false
            }
            None => true,
        }
    });
    problem.warnings.extend(warnings.iter().cloned());
    warnings
}
