//! `(define (stream ...))` in PDDLStream's syntax.

use super::Reader;
use crate::ast::{Atom, Condition, Name, Term};
use crate::errors::Result;
use crate::sexpr::Sexpr;
use crate::stream::{ExternalDecl, RuleDecl, StreamDecl, StreamFile};

const STREAM_KEYS: &[&str] = &[":inputs", ":domain", ":outputs", ":certified", ":fluents"];

impl Reader {
    pub(super) fn stream_file(&self, name: Name, sections: &[Sexpr]) -> Result<StreamFile> {
        let mut f = StreamFile {
            name,
            streams: Vec::new(),
            functions: Vec::new(),
            predicates: Vec::new(),
            rules: Vec::new(),
            source: self.source.clone(),
            warnings: Vec::new(),
        };
        for s in sections {
            let (key, body) = self.section(s)?;
            match key {
                ":stream" => f.streams.push(self.stream_decl(s, body)?),
                ":function" | ":predicate" => {
                    let (head, domain) = match body {
                        [head, domain] => (head, Some(domain)),
                        // PDDLStream takes a function of no arguments without a domain.
                        [head] => (head, None),
                        _ => {
                            return Err(self.err(
                                s.span(),
                                format!("expected `({key} (NAME ?x ...) DOMAIN)`"),
                            ));
                        }
                    };
                    let head = self.atom(head)?;
                    let domain = match domain {
                        Some(d) => self.condition(d)?,
                        None => {
                            if !head.args.is_empty() {
                                return Err(self.err(
                                    s.span(),
                                    format!(
                                        "`{}` has arguments: expected a domain for them, `({key} (NAME ?x ...) DOMAIN)`",
                                        head.predicate
                                    ),
                                ));
                            }
                            f.warnings.push(format!(
                                "{}: `{key} ({})` has no domain; taken as always applicable",
                                self.source.location(s.span()),
                                head.predicate
                            ));
                            Condition::truth()
                        }
                    };
                    let decl = ExternalDecl {
                        head,
                        domain,
                        span: s.span(),
                    };
                    if key == ":function" {
                        f.functions.push(decl)
                    } else {
                        f.predicates.push(decl)
                    }
                }
                ":rule" => {
                    let mut rule = RuleDecl {
                        inputs: Vec::new(),
                        domain: Vec::new(),
                        certified: Vec::new(),
                        span: s.span(),
                    };
                    for (k, v) in self.keyword_args(body, &[":inputs", ":domain", ":certified"])? {
                        match k {
                            ":inputs" => rule.inputs = self.variables(v)?,
                            ":domain" => rule.domain = self.conjunction(v)?,
                            _ => rule.certified = self.conjunction(v)?,
                        }
                    }
                    f.rules.push(rule);
                }
                _ => {
                    return Err(self.err(
                        s.span(),
                        format!("unknown stream section `{key}`: expected `:stream`, `:function`, `:predicate` or `:rule`"),
                    ));
                }
            }
        }
        Ok(f)
    }

    fn stream_decl(&self, whole: &Sexpr, body: &[Sexpr]) -> Result<StreamDecl> {
        let name_s = body
            .first()
            .ok_or_else(|| self.err(whole.span(), "expected a stream name after `:stream`"))?;
        let mut d = StreamDecl {
            name: self.name(name_s, "a stream name")?,
            inputs: Vec::new(),
            domain: Vec::new(),
            outputs: Vec::new(),
            certified: Vec::new(),
            fluents: Vec::new(),
            span: whole.span(),
        };
        for (key, value) in self.keyword_args(&body[1..], STREAM_KEYS)? {
            match key {
                ":inputs" => d.inputs = self.variables(value)?,
                ":domain" => d.domain = self.conjunction(value)?,
                ":outputs" => d.outputs = self.variables(value)?,
                ":certified" => d.certified = self.conjunction(value)?,
                _ => {
                    let items = self.list(value, "a list of fluent predicate names")?;
                    d.fluents = items
                        .iter()
                        .map(|n| self.name(n, "a predicate name"))
                        .collect::<Result<_>>()?;
                }
            }
        }
        // Every variable of the domain and certified facts must be an input or an output.
        for atom in d.domain.iter().chain(&d.certified) {
            for t in &atom.args {
                if let Term::Var(v) = t {
                    if !d.inputs.iter().chain(&d.outputs).any(|x| x.text == v.text) {
                        return Err(self.err(
                            v.span,
                            format!(
                                "variable `{v}` is neither an input nor an output of stream `{}`",
                                d.name
                            ),
                        ));
                    }
                }
            }
        }
        if let Some(v) = d
            .outputs
            .iter()
            .find(|o| d.inputs.iter().any(|i| i.text == o.text))
        {
            return Err(self.err(
                v.span,
                format!("variable `{v}` is both an input and an output"),
            ));
        }
        Ok(d)
    }

    fn variables(&self, s: &Sexpr) -> Result<Vec<Name>> {
        let items = self.list(s, "a variable list such as `(?x ?y)`")?;
        let vars: Vec<Name> = items
            .iter()
            .map(|v| self.variable(v))
            .collect::<Result<_>>()?;
        for (i, v) in vars.iter().enumerate() {
            if vars[..i].iter().any(|w| w.text == v.text) {
                return Err(self.err(v.span, format!("variable `{v}` is listed twice")));
            }
        }
        Ok(vars)
    }

    /// An atom or `(and atom ...)`: PDDLStream domains and certified facts are conjunctions of atoms.
    fn conjunction(&self, s: &Sexpr) -> Result<Vec<Atom>> {
        fn collect(c: Condition, out: &mut Vec<Atom>) -> std::result::Result<(), ()> {
            match c {
                Condition::Atom(a) => out.push(a),
                Condition::And(cs) => {
                    for c in cs {
                        collect(c, out)?;
                    }
                }
                _ => return Err(()),
            }
            Ok(())
        }
        let mut out = Vec::new();
        collect(self.condition(s)?, &mut out)
            .map_err(|()| self.expected("an atom or a conjunction `(and ...)` of atoms", s))?;
        Ok(out)
    }
}
