//! What the reference tools accept although the PDDL grammar does not: a predicate or function
//! declared twice alike, a function used without a `:functions` declaration, a variable of a
//! derived rule's body left unbound. Each is repaired
//! with a warning (file, line and column) instead of refused, as PDDLStream and Fast Downward
//! run such files.

use crate::ast::{Condition, Domain, Effect, Signature, Typed};
use crate::source::Source;

/// Drops the second of two identical declarations, with a warning; different declarations
/// of one name are left for the checker to refuse.
fn dedupe(source: &Source, list: &mut Vec<Signature>, what: &str, warnings: &mut Vec<String>) {
    let alike = |a: &Signature, b: &Signature| {
        a.params.len() == b.params.len()
            && a.params.iter().zip(&b.params).all(|(x, y)| {
                x.types
                    .iter()
                    .map(|t| &t.text)
                    .eq(y.types.iter().map(|t| &t.text))
            })
    };
    let mut kept: Vec<Signature> = Vec::with_capacity(list.len());
    for s in list.drain(..) {
        match kept.iter().find(|k| k.name.text == s.name.text) {
            Some(first) if alike(first, &s) => {
                let (line, column) = source.line_column(first.name.span.start);
                warnings.push(format!(
                    "{}: {what} `{}` declared again as first declared at {line}:{column}; the repeat is ignored",
                    source.location(s.name.span),
                    s.name
                ));
            }
            _ => kept.push(s),
        }
    }
    *list = kept;
}

fn functions_in_condition<'a>(c: &'a Condition, out: &mut Vec<&'a crate::ast::Atom>) {
    match c {
        Condition::And(cs) | Condition::Or(cs) => {
            cs.iter().for_each(|c| functions_in_condition(c, out))
        }
        Condition::Not(c) | Condition::Exists(_, c) | Condition::Forall(_, c) => {
            functions_in_condition(c, out)
        }
        Condition::Imply(a, b) => {
            functions_in_condition(a, out);
            functions_in_condition(b, out);
        }
        Condition::Compare(_, a, b, _) => {
            a.functions(out);
            b.functions(out);
        }
        Condition::Atom(_) | Condition::Equals(..) => {}
    }
}

fn functions_in_effect<'a>(e: &'a Effect, out: &mut Vec<&'a crate::ast::Atom>) {
    match e {
        Effect::And(es) => es.iter().for_each(|e| functions_in_effect(e, out)),
        Effect::Forall(_, e) => functions_in_effect(e, out),
        Effect::When(c, e) => {
            functions_in_condition(c, out);
            functions_in_effect(e, out);
        }
        Effect::Numeric(_, f, v, _) => {
            out.push(f);
            v.functions(out);
        }
        Effect::Add(_) | Effect::Delete(_) => {}
    }
}

/// Repairs a domain as the reference tools read it; returns the warnings.
pub(super) fn repair_domain(d: &mut Domain) -> Vec<String> {
    let mut warnings = Vec::new();
    let source = d.source.clone();
    dedupe(&source, &mut d.predicates, "predicate", &mut warnings);
    dedupe(&source, &mut d.functions, "function", &mut warnings);
    // A function used but never declared is declared from its first use (untyped
    // arguments), as PDDLStream's domains use `(Cost ...)` without `:functions`.
    let mut used = Vec::new();
    for a in &d.actions {
        functions_in_condition(&a.precondition, &mut used);
        functions_in_effect(&a.effect, &mut used);
    }
    for r in &d.derived {
        functions_in_condition(&r.body, &mut used);
    }
    let mut added: Vec<Signature> = Vec::new();
    for f in used {
        let name = &f.predicate.text;
        if name == "total-cost"
            || d.functions
                .iter()
                .chain(&added)
                .any(|s| &s.name.text == name)
        {
            continue;
        }
        warnings.push(format!(
            "{}: function `{}` is used without a `:functions` declaration; declared with {} untyped argument(s)",
            source.location(f.predicate.span),
            f.predicate,
            f.args.len()
        ));
        added.push(Signature {
            name: f.predicate.clone(),
            params: (0..f.args.len())
                .map(|k| Typed::untyped(format!("?a{k}")))
                .collect(),
        });
    }
    d.functions.extend(added);
    warnings.extend(declare_used_types(d));
    warnings.extend(bind_free_variables(d));
    warnings
}

/// In a domain without a `:types` section, a type used in a declaration becomes a type of
/// its own under `object`, from its first use, as the planners that run the published TAMP
/// benchmark's files do. With a `:types` section an unknown type stays a mistake.
fn declare_used_types(d: &mut Domain) -> Vec<String> {
    let mut warnings = Vec::new();
    if !d.types.is_empty() {
        return warnings;
    }
    let declared = |d: &Domain, t: &str| t == "object" || d.types.iter().any(|x| x.name.text == t);
    let mut used: Vec<crate::ast::Name> = Vec::new();
    {
        let typed = d
            .types
            .iter()
            .chain(&d.constants)
            .chain(d.predicates.iter().flat_map(|p| &p.params))
            .chain(d.functions.iter().flat_map(|p| &p.params))
            .chain(d.actions.iter().flat_map(|a| &a.params))
            .chain(d.derived.iter().flat_map(|r| &r.head.params));
        for t in typed {
            for ty in &t.types {
                if !declared(d, &ty.text) && !used.iter().any(|u| u.text == ty.text) {
                    used.push(ty.clone());
                }
            }
        }
    }
    for ty in used {
        warnings.push(format!(
            "{}: type `{ty}` is used without a `:types` declaration; declared as a type of `object`",
            d.source.location(ty.span)
        ));
        d.types.push(Typed {
            name: ty,
            types: vec![crate::ast::Name::new("object")],
        });
    }
    warnings
}

/// Quantifies existentially the variables a derived rule's body uses but neither its head
/// nor a quantifier binds (PDDLStream's `ffrob` domain has one), with a warning.
pub(super) fn bind_free_variables(d: &mut Domain) -> Vec<String> {
    let mut warnings = Vec::new();
    let source = d.source.clone();
    for r in &mut d.derived {
        let bound: Vec<String> = r.head.params.iter().map(|p| p.name.text.clone()).collect();
        let free = r.body.free_variables(&bound);
        if free.is_empty() {
            continue;
        }
        let names: Vec<String> = free.iter().map(|v| format!("`{v}`")).collect();
        warnings.push(format!(
            "{}: {} not bound in the rule for `{}`; read as existentially quantified",
            source.location(free[0].span),
            names.join(", "),
            r.head.name
        ));
        let vars = free
            .into_iter()
            .map(|name| Typed {
                name,
                types: vec![crate::ast::Name::new("object")],
            })
            .collect();
        r.body = Condition::Exists(vars, Box::new(r.body.clone()));
    }
    warnings
}

/// The parentheses of a text outside `;` comments, with their offsets.
fn parentheses(text: &str) -> impl Iterator<Item = (usize, char)> + '_ {
    let mut comment = false;
    text.char_indices().filter(move |&(_, c)| {
        match c {
            '\n' => comment = false,
            _ if comment => {}
            ';' => comment = true,
            '(' | ')' => return true,
            _ => {}
        }
        false
    })
}

/// The `(` left open at the end of a text, outermost first (comments skipped): what a file
/// cut short of its closing parentheses is missing, as published files sometimes are.
pub(super) fn unclosed(text: &str) -> Vec<usize> {
    let mut open = Vec::new();
    for (i, c) in parentheses(text) {
        if c == '(' {
            open.push(i);
        } else {
            open.pop();
        }
    }
    open
}

/// Where the first `(` outside a comment is.
fn first_paren(text: &str) -> Option<usize> {
    parentheses(text).find(|&(_, c)| c == '(').map(|(i, _)| i)
}

/// The text closed at its end when it is well formed but for closing parentheses, with the
/// warning to show; `None` when something else is wrong (the reader then reports it).
pub(super) fn close_at_end(source: &Source) -> Option<(std::sync::Arc<Source>, String)> {
    let open = unclosed(&source.text);
    // Only the `(define` itself left open: anything deeper is a real mistake, and closing it
    // at the end would nest what follows.
    let first = match open.as_slice() {
        [only] if first_paren(&source.text) == Some(*only) => *only,
        _ => return None,
    };
    let mut text = source.text.clone();
    if !text.ends_with('\n') {
        text.push('\n');
    }
    text.push_str(&")".repeat(open.len()));
    text.push('\n');
    let repaired = Source::new(source.name.clone(), text);
    crate::sexpr::parse_sexprs(&repaired).ok()?;
    let (line, column) = source.line_column(first);
    let n = open.len();
    Some((
        repaired,
        format!(
            "{}:{line}:{column}: the file ends with {n} `(` not closed (the outermost opened here); {} added at the end",
            source.name,
            if n == 1 {
                "one `)` is".to_string()
            } else {
                format!("{n} `)` are")
            }
        ),
    ))
}
