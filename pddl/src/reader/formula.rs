//! Conditions, effects, atoms and numeric expressions.

use super::Reader;
use crate::ast::{Assign, Atom, Comparison, Condition, Effect, Name, NumExpr, Term};
use crate::errors::Result;
use crate::sexpr::Sexpr;

impl Reader {
    /// `(pred arg ...)` where arguments are variables or names.
    pub(super) fn atom(&self, s: &Sexpr) -> Result<Atom> {
        let items = self.list(s, "an atom such as `(on ?x ?y)`")?;
        let head = items
            .first()
            .ok_or_else(|| self.err(s.span(), "expected an atom, found `()`"))?;
        let predicate = self.name(head, "a predicate name")?;
        let args = items[1..]
            .iter()
            .map(|a| self.term(a))
            .collect::<Result<_>>()?;
        Ok(Atom {
            predicate,
            args,
            span: s.span(),
        })
    }

    pub(super) fn term(&self, s: &Sexpr) -> Result<Term> {
        match s {
            Sexpr::Atom(t, span) if t.starts_with('?') && t.len() > 1 => Ok(Term::Var(Name {
                text: t.clone(),
                span: *span,
            })),
            _ => Ok(Term::Const(self.name(s, "a variable or an object name")?)),
        }
    }

    /// A goal description.
    pub(super) fn condition(&self, s: &Sexpr) -> Result<Condition> {
        let items = self.list(s, "a condition such as `(and ...)` or an atom")?;
        let Some(head) = items.first() else {
            return Ok(Condition::truth());
        };
        let args = &items[1..];
        match head.as_atom() {
            Some("and") => Ok(Condition::And(
                args.iter()
                    .map(|c| self.condition(c))
                    .collect::<Result<_>>()?,
            )),
            Some("or") => Ok(Condition::Or(
                args.iter()
                    .map(|c| self.condition(c))
                    .collect::<Result<_>>()?,
            )),
            Some("not") => match args {
                [c] => Ok(Condition::Not(Box::new(self.condition(c)?))),
                _ => Err(self.err(s.span(), "expected exactly one condition in `(not ...)`")),
            },
            Some("imply") => match args {
                [a, b] => Ok(Condition::Imply(
                    Box::new(self.condition(a)?),
                    Box::new(self.condition(b)?),
                )),
                _ => Err(self.err(s.span(), "expected two conditions in `(imply A B)`")),
            },
            Some(q @ ("exists" | "forall")) => match args {
                [vars, body] => {
                    let vars = self
                        .typed_list(self.list(vars, "a variable list such as `(?x - t)`")?, true)?;
                    let body = Box::new(self.condition(body)?);
                    Ok(if q == "exists" {
                        Condition::Exists(vars, body)
                    } else {
                        Condition::Forall(vars, body)
                    })
                }
                _ => Err(self.err(s.span(), format!("expected `({q} (VARIABLES) CONDITION)`"))),
            },
            Some(op @ ("=" | "<" | "<=" | ">" | ">=")) => {
                let [a, b] = args else {
                    return Err(self.err(s.span(), format!("expected two arguments to `{op}`")));
                };
                let is_term = |x: &Sexpr| x.as_atom().is_some_and(|t| t.parse::<f64>().is_err());
                if op == "=" && is_term(a) && is_term(b) {
                    return Ok(Condition::Equals(self.term(a)?, self.term(b)?, s.span()));
                }
                let cmp = match op {
                    "<" => Comparison::Lt,
                    "<=" => Comparison::Le,
                    "=" => Comparison::Eq,
                    ">=" => Comparison::Ge,
                    _ => Comparison::Gt,
                };
                Ok(Condition::Compare(
                    cmp,
                    self.num_expr(a)?,
                    self.num_expr(b)?,
                    s.span(),
                ))
            }
            _ => Ok(Condition::Atom(self.atom(s)?)),
        }
    }

    /// An effect.
    pub(super) fn effect(&self, s: &Sexpr) -> Result<Effect> {
        let items = self.list(s, "an effect such as `(and ...)` or an atom")?;
        let Some(head) = items.first() else {
            return Ok(Effect::And(Vec::new()));
        };
        let args = &items[1..];
        match head.as_atom() {
            Some("and") => Ok(Effect::And(
                args.iter().map(|e| self.effect(e)).collect::<Result<_>>()?,
            )),
            Some("not") => match args {
                [a] => Ok(Effect::Delete(self.atom(a)?)),
                _ => Err(self.err(s.span(), "expected exactly one atom in `(not ...)`")),
            },
            Some("forall") => match args {
                [vars, body] => {
                    let vars = self
                        .typed_list(self.list(vars, "a variable list such as `(?x - t)`")?, true)?;
                    Ok(Effect::Forall(vars, Box::new(self.effect(body)?)))
                }
                _ => Err(self.err(s.span(), "expected `(forall (VARIABLES) EFFECT)`")),
            },
            Some("when") => match args {
                [c, e] => Ok(Effect::When(self.condition(c)?, Box::new(self.effect(e)?))),
                _ => Err(self.err(s.span(), "expected `(when CONDITION EFFECT)`")),
            },
            Some(op @ ("increase" | "decrease" | "assign" | "scale-up" | "scale-down")) => {
                let [fluent, value] = args else {
                    return Err(self.err(
                        s.span(),
                        format!("expected `({op} FUNCTION-TERM EXPRESSION)`"),
                    ));
                };
                let assign = match op {
                    "increase" => Assign::Increase,
                    "decrease" => Assign::Decrease,
                    "assign" => Assign::Assign,
                    "scale-up" => Assign::ScaleUp,
                    _ => Assign::ScaleDown,
                };
                Ok(Effect::Numeric(
                    assign,
                    self.function_term(fluent)?,
                    self.num_expr(value)?,
                    s.span(),
                ))
            }
            _ => Ok(Effect::Add(self.atom(s)?)),
        }
    }

    /// `(f args)` or a bare `f` for a nullary function.
    pub(super) fn function_term(&self, s: &Sexpr) -> Result<Atom> {
        match s {
            Sexpr::Atom(..) => Ok(Atom {
                predicate: self.name(s, "a function name")?,
                args: Vec::new(),
                span: s.span(),
            }),
            Sexpr::List(..) => self.atom(s),
        }
    }

    /// A numeric expression.
    pub(super) fn num_expr(&self, s: &Sexpr) -> Result<NumExpr> {
        if let Some(t) = s.as_atom() {
            if let Ok(v) = t.parse::<f64>() {
                if v.is_finite() {
                    return Ok(NumExpr::Number(v));
                }
            }
            return Ok(NumExpr::Fluent(self.function_term(s)?));
        }
        let items = self.list(s, "a numeric expression")?;
        let op = items.first().and_then(Sexpr::as_atom);
        match (op, items.get(1..).unwrap_or(&[])) {
            (Some("-"), [a]) => Ok(NumExpr::Neg(Box::new(self.num_expr(a)?))),
            (Some(o @ ("+" | "-" | "*" | "/")), [a, b]) => Ok(NumExpr::Binary(
                o.chars().next().unwrap_or('+'),
                Box::new(self.num_expr(a)?),
                Box::new(self.num_expr(b)?),
            )),
            (Some(o @ ("+" | "-" | "*" | "/")), _) => {
                Err(self.err(s.span(), format!("expected two operands to `{o}`")))
            }
            _ => Ok(NumExpr::Fluent(self.atom(s)?)),
        }
    }
}
