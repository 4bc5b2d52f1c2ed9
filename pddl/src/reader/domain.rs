//! `(define (domain ...))`.

use super::Reader;
use crate::ast::{Action, Condition, Derived, Domain, Effect, Name, Signature};
use crate::errors::Result;
use crate::sexpr::Sexpr;

impl Reader {
    pub(super) fn domain(&self, name: Name, sections: &[Sexpr]) -> Result<Domain> {
        let mut d = Domain {
            name,
            requirements: Vec::new(),
            types: Vec::new(),
            constants: Vec::new(),
            predicates: Vec::new(),
            functions: Vec::new(),
            actions: Vec::new(),
            derived: Vec::new(),
            source: self.source.clone(),
            warnings: Vec::new(),
        };
        for s in sections {
            let (key, body) = self.section(s)?;
            match key {
                ":requirements" => d.requirements.extend(self.requirements(body)?),
                ":types" => d.types.extend(self.typed_list(body, false)?),
                ":constants" => d.constants.extend(self.typed_list(body, false)?),
                ":predicates" => {
                    for p in body {
                        d.predicates.push(
                            self.signature(p, "a predicate declaration such as `(on ?x ?y)`")?,
                        );
                    }
                }
                ":functions" => d.functions.extend(self.functions(body)?),
                ":action" => d.actions.push(self.action(s, body)?),
                ":derived" => match body {
                    [head, cond] => d.derived.push(Derived {
                        head: self.signature(head, "a derived predicate such as `(p ?x)`")?,
                        body: self.condition(cond)?,
                    }),
                    _ => {
                        return Err(self.err(
                            s.span(),
                            "expected `(:derived (PREDICATE ?x ...) CONDITION)`",
                        ));
                    }
                },
                _ => {
                    return Err(self.err(
                        s.span(),
                        format!(
                            "unknown domain section `{key}`: expected `:requirements`, `:types`, `:constants`, \
                             `:predicates`, `:functions`, `:action` or `:derived`"
                        ),
                    ));
                }
            }
        }
        d.warnings = super::lenient::repair_domain(&mut d);
        Ok(d)
    }

    pub(super) fn requirements(&self, body: &[Sexpr]) -> Result<Vec<Name>> {
        body.iter()
            .map(|r| match r {
                Sexpr::Atom(t, span) if t.starts_with(':') => Ok(Name {
                    text: t.clone(),
                    span: *span,
                }),
                _ => Err(self.expected("a requirement such as `:strips`", r)),
            })
            .collect()
    }

    pub(super) fn signature(&self, s: &Sexpr, what: &str) -> Result<Signature> {
        let items = self.list(s, what)?;
        let head = items.first().ok_or_else(|| self.expected(what, s))?;
        Ok(Signature {
            name: self.name(head, what)?,
            params: self.typed_list(&items[1..], true)?,
        })
    }

    /// `(:functions (f ?x) (g) - number ...)`: the `- number` type suffixes are allowed.
    fn functions(&self, body: &[Sexpr]) -> Result<Vec<Signature>> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < body.len() {
            if body[i].as_atom() == Some("-") {
                match body.get(i + 1).and_then(Sexpr::as_atom) {
                    Some("number" | "object") => {}
                    _ => {
                        return Err(self.err(
                            body[i].span(),
                            "expected `number` after `-` in `:functions`",
                        ));
                    }
                }
                i += 2;
                continue;
            }
            out.push(self.signature(&body[i], "a function declaration such as `(total-cost)`")?);
            i += 1;
        }
        Ok(out)
    }

    fn action(&self, whole: &Sexpr, body: &[Sexpr]) -> Result<Action> {
        let name_s = body
            .first()
            .ok_or_else(|| self.err(whole.span(), "expected an action name after `:action`"))?;
        let name = self.name(name_s, "an action name")?;
        let mut a = Action {
            name,
            params: Vec::new(),
            precondition: Condition::truth(),
            effect: Effect::And(Vec::new()),
        };
        for (key, value) in self.keyword_args(
            &body[1..],
            &[":parameters", ":vars", ":precondition", ":effect"],
        )? {
            match key {
                ":parameters" | ":vars" => {
                    let vars = self.typed_list(
                        self.list(value, "a parameter list such as `(?x - t)`")?,
                        true,
                    )?;
                    a.params.extend(vars);
                }
                ":precondition" => a.precondition = self.condition(value)?,
                _ => a.effect = self.effect(value)?,
            }
        }
        Ok(a)
    }
}
