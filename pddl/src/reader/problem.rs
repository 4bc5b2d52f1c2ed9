//! `(define (problem ...))`.

use super::Reader;
use crate::ast::{Condition, InitItem, Metric, Name, Problem};
use crate::errors::Result;
use crate::sexpr::Sexpr;

impl Reader {
    pub(super) fn problem(&self, name: Name, sections: &[Sexpr]) -> Result<Problem> {
        let mut domain: Option<Name> = None;
        let mut goal: Option<Condition> = None;
        let mut p = Problem {
            name,
            domain: Name::new(""),
            requirements: Vec::new(),
            objects: Vec::new(),
            init: Vec::new(),
            goal: Condition::truth(),
            metric: None,
            source: self.source.clone(),
            warnings: Vec::new(),
        };
        for s in sections {
            let (key, body) = self.section(s)?;
            match key {
                ":domain" => match body {
                    [n] => domain = Some(self.name(n, "the domain name")?),
                    _ => return Err(self.err(s.span(), "expected `(:domain NAME)`")),
                },
                ":requirements" => p.requirements.extend(self.requirements(body)?),
                ":objects" => p.objects.extend(self.typed_list(body, false)?),
                ":init" => {
                    for item in body {
                        p.init.push(self.init_item(item)?);
                    }
                }
                ":goal" => match body {
                    [g] => goal = Some(self.condition(g)?),
                    _ => return Err(self.err(s.span(), "expected one condition in `(:goal ...)`")),
                },
                ":metric" => match body {
                    [dir, expr] => {
                        let minimize = match dir.as_atom() {
                            Some("minimize") => true,
                            Some("maximize") => false,
                            _ => return Err(self.expected("`minimize` or `maximize`", dir)),
                        };
                        p.metric = Some(Metric {
                            minimize,
                            expr: self.num_expr(expr)?,
                        });
                    }
                    _ => return Err(self.err(s.span(), "expected `(:metric minimize EXPRESSION)`")),
                },
                _ => {
                    return Err(self.err(
                        s.span(),
                        format!(
                            "unknown problem section `{key}`: expected `:domain`, `:requirements`, `:objects`, \
                             `:init`, `:goal` or `:metric`"
                        ),
                    ));
                }
            }
        }
        p.domain = domain.ok_or_else(|| {
            self.err(
                crate::source::Span::new(0, 0),
                "expected a `(:domain NAME)` section",
            )
        })?;
        p.goal = goal.ok_or_else(|| {
            self.err(
                crate::source::Span::new(0, 0),
                "expected a `(:goal ...)` section",
            )
        })?;
        Ok(p)
    }

    fn init_item(&self, s: &Sexpr) -> Result<InitItem> {
        let items = self.list(s, "an initial fact such as `(on a b)` or `(= (f a) 3)`")?;
        if items.first().and_then(Sexpr::as_atom) == Some("=") {
            let [_, fluent, value] = items else {
                return Err(self.err(s.span(), "expected `(= (FUNCTION args) NUMBER)`"));
            };
            let v = value
                .as_atom()
                .and_then(|t| t.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| self.expected("a number", value))?;
            return Ok(InitItem::Value(self.function_term(fluent)?, v));
        }
        if items.first().and_then(Sexpr::as_atom) == Some("not") {
            // Closed-world assumption: `(not p)` in :init states what is already false.
            return Err(self.err(
                s.span(),
                "expected a positive fact: the initial state lists only true facts",
            ));
        }
        let atom = self.atom(s)?;
        if let Some(v) = atom
            .args
            .iter()
            .find(|a| matches!(a, crate::ast::Term::Var(_)))
        {
            return Err(self.err(
                v.name().span,
                format!("expected an object name, found variable `{}`", v.name()),
            ));
        }
        Ok(InitItem::Fact(atom))
    }
}
