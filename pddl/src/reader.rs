//! Reads domains, problems and stream files from the token tree into the typed AST.
//!
//! The lexer (`sexpr`, pest) only knows lists and tokens; this module knows what each
//! position of a PDDL file expects, so its errors say what was expected and what was found.

mod domain;
mod formula;
mod lenient;
mod problem;
mod stream;

use crate::ast::{Domain, Name, Problem, Typed};
use crate::errors::{PddlError, Result};
use crate::sexpr::{Sexpr, parse_sexprs};
use crate::source::{Source, Span};
use crate::stream::StreamFile;
use std::sync::Arc;

/// Any of the three kinds of file this crate reads.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // read once per file; boxing would only add indirection
pub enum PddlFile {
    /// `(define (domain ...))`
    Domain(Domain),
    /// `(define (problem ...))`
    Problem(Problem),
    /// `(define (stream ...))` in PDDLStream's syntax.
    Stream(StreamFile),
}

/// Reads a domain from text.
pub fn parse_domain(name: &str, text: &str) -> Result<Domain> {
    match parse_file(Source::new(name, text))? {
        PddlFile::Domain(d) => Ok(d),
        other => Err(wrong_kind(name, "domain", &other)),
    }
}

/// Reads a problem from text.
pub fn parse_problem(name: &str, text: &str) -> Result<Problem> {
    match parse_file(Source::new(name, text))? {
        PddlFile::Problem(p) => Ok(p),
        other => Err(wrong_kind(name, "problem", &other)),
    }
}

/// Reads a PDDLStream stream-declaration file from text.
pub fn parse_stream_file(name: &str, text: &str) -> Result<StreamFile> {
    match parse_file(Source::new(name, text))? {
        PddlFile::Stream(s) => Ok(s),
        other => Err(wrong_kind(name, "stream", &other)),
    }
}

/// Reads a file from disk, whichever kind it is.
pub fn read_file(path: &std::path::Path) -> Result<PddlFile> {
    let text = std::fs::read(path).map_err(|e| PddlError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let text = String::from_utf8(text).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..offset]).into_owned();
        Source::new(path.display().to_string(), prefix).error(
            Span::new(offset, offset),
            "the file is not valid UTF-8 text",
        )
    })?;
    parse_file(Source::new(path.display().to_string(), text))
}

fn wrong_kind(name: &str, wanted: &str, got: &PddlFile) -> PddlError {
    let got = match got {
        PddlFile::Domain(_) => "domain",
        PddlFile::Problem(_) => "problem",
        PddlFile::Stream(_) => "stream",
    };
    PddlError::Syntax {
        file: name.to_string(),
        line: 1,
        column: 1,
        message: format!("expected a {wanted} file, found a {got} definition"),
    }
}

/// Reads one `(define ...)` form from a source.
pub fn parse_file(source: Arc<Source>) -> Result<PddlFile> {
    let (source, forms, repair) = match parse_sexprs(&source) {
        Ok(forms) => (source, forms, None),
        Err(e) => match lenient::close_at_end(&source) {
            Some((repaired, warning)) => {
                let forms = parse_sexprs(&repaired)?;
                (repaired, forms, Some(warning))
            }
            None => return Err(e),
        },
    };
    let mut file = read_form(source, &forms)?;
    if let Some(w) = repair {
        file.warnings_mut().insert(0, w);
    }
    Ok(file)
}

impl PddlFile {
    /// What was repaired while reading, each with its file, line and column.
    pub fn warnings(&self) -> &[String] {
        match self {
            PddlFile::Domain(d) => &d.warnings,
            PddlFile::Problem(p) => &p.warnings,
            PddlFile::Stream(s) => &s.warnings,
        }
    }

    fn warnings_mut(&mut self) -> &mut Vec<String> {
        match self {
            PddlFile::Domain(d) => &mut d.warnings,
            PddlFile::Problem(p) => &mut p.warnings,
            PddlFile::Stream(s) => &mut s.warnings,
        }
    }
}

/// The one `(define ...)` form of a file as a domain, problem or stream file.
fn read_form(source: Arc<Source>, forms: &[Sexpr]) -> Result<PddlFile> {
    let r = Reader {
        source: source.clone(),
    };
    let form = match forms {
        [one] => one,
        [] => {
            return Err(source.error(
                Span::new(0, 0),
                "expected `(define ...)`, found an empty file",
            ));
        }
        [_, second, ..] => {
            return Err(r.err(
                second.span(),
                "expected the end of the file after the `(define ...)` form",
            ));
        }
    };
    let items = r.list(form, "`(define ...)`")?;
    match items.first().and_then(Sexpr::as_atom) {
        Some("define") => {}
        _ => {
            return Err(r.err(
                form.span(),
                format!("expected `(define ...)`, found {}", form.describe()),
            ));
        }
    }
    let header = items.get(1).ok_or_else(|| {
        r.err(
            form.span(),
            "expected `(domain NAME)`, `(problem NAME)` or `(stream NAME)` after `define`",
        )
    })?;
    let header_items = r.list(
        header,
        "`(domain NAME)`, `(problem NAME)` or `(stream NAME)`",
    )?;
    let kind = header_items.first().and_then(Sexpr::as_atom).unwrap_or("");
    let name = match header_items {
        [_, n] => r.name(n, "a name")?,
        _ => {
            return Err(r.err(
                header.span(),
                "expected `(domain NAME)`, `(problem NAME)` or `(stream NAME)`",
            ));
        }
    };
    let sections = &items[2..];
    match kind {
        "domain" => Ok(PddlFile::Domain(r.domain(name, sections)?)),
        "problem" => Ok(PddlFile::Problem(r.problem(name, sections)?)),
        "stream" => Ok(PddlFile::Stream(r.stream_file(name, sections)?)),
        _ => Err(r.err(
            header.span(),
            format!(
                "expected `domain`, `problem` or `stream`, found {}",
                header.describe()
            ),
        )),
    }
}

/// Reading context: the source, for locating errors.
pub(crate) struct Reader {
    source: Arc<Source>,
}

impl Reader {
    fn err(&self, span: Span, message: impl Into<String>) -> PddlError {
        self.source.error(span, message)
    }

    fn expected(&self, what: &str, found: &Sexpr) -> PddlError {
        self.err(
            found.span(),
            format!("expected {what}, found {}", found.describe()),
        )
    }

    fn list<'a>(&self, s: &'a Sexpr, what: &str) -> Result<&'a [Sexpr]> {
        s.as_list().ok_or_else(|| self.expected(what, s))
    }

    /// A section `(:keyword ...)`: its keyword and the rest.
    fn section<'a>(&self, s: &'a Sexpr) -> Result<(&'a str, &'a [Sexpr])> {
        let items = self.list(s, "a section such as `(:predicates ...)`")?;
        match items.first().and_then(Sexpr::as_atom) {
            Some(k) if k.starts_with(':') => Ok((k, &items[1..])),
            _ => Err(self.expected(
                "a section keyword such as `:predicates`",
                items.first().unwrap_or(s),
            )),
        }
    }

    /// A plain name: not a variable, keyword, number or list.
    fn name(&self, s: &Sexpr, what: &str) -> Result<Name> {
        match s {
            Sexpr::Atom(t, span) if is_name(t) => Ok(Name {
                text: t.clone(),
                span: *span,
            }),
            _ => Err(self.expected(what, s)),
        }
    }

    fn variable(&self, s: &Sexpr) -> Result<Name> {
        match s {
            Sexpr::Atom(t, span) if t.starts_with('?') && t.len() > 1 => Ok(Name {
                text: t.clone(),
                span: *span,
            }),
            _ => Err(self.expected("a variable such as `?x`", s)),
        }
    }

    /// `a b - t c - (either u v) d`: names (or variables) with their types.
    fn typed_list(&self, items: &[Sexpr], variables: bool) -> Result<Vec<Typed>> {
        let mut out: Vec<Typed> = Vec::new();
        let mut pending = 0usize;
        let mut i = 0;
        while i < items.len() {
            let item = &items[i];
            if item.as_atom() == Some("-") {
                let ty = items
                    .get(i + 1)
                    .ok_or_else(|| self.err(item.span(), "expected a type after `-`"))?;
                let types = self.type_spec(ty)?;
                if pending == 0 {
                    return Err(self.err(item.span(), "expected a name before `-`"));
                }
                let n = out.len();
                for t in &mut out[n - pending..] {
                    t.types = types.clone();
                }
                pending = 0;
                i += 2;
                continue;
            }
            let name = if variables {
                self.variable(item)?
            } else {
                self.name(item, "a name")?
            };
            out.push(Typed {
                name,
                types: vec![Name {
                    text: "object".into(),
                    span: item.span(),
                }],
            });
            pending += 1;
            i += 1;
        }
        Ok(out)
    }

    fn type_spec(&self, s: &Sexpr) -> Result<Vec<Name>> {
        match s {
            Sexpr::List(items, _) if items.first().and_then(Sexpr::as_atom) == Some("either") => {
                if items.len() < 2 {
                    return Err(self.err(s.span(), "expected at least one type in `(either ...)`"));
                }
                items[1..]
                    .iter()
                    .map(|t| self.name(t, "a type name"))
                    .collect()
            }
            _ => Ok(vec![self.name(s, "a type name or `(either ...)`")?]),
        }
    }

    /// Reads `:keyword value` pairs (action and stream bodies).
    fn keyword_args<'a>(
        &self,
        items: &'a [Sexpr],
        allowed: &[&str],
    ) -> Result<Vec<(&'a str, &'a Sexpr)>> {
        let mut out: Vec<(&str, &Sexpr)> = Vec::new();
        let mut i = 0;
        while i < items.len() {
            let key = match items[i].as_atom() {
                Some(k) if allowed.contains(&k) => k,
                _ => {
                    let list = allowed
                        .iter()
                        .map(|a| format!("`{a}`"))
                        .collect::<Vec<_>>()
                        .join(", ");
                    return Err(self.expected(&format!("one of {list}"), &items[i]));
                }
            };
            if out.iter().any(|(k, _)| *k == key) {
                return Err(self.err(items[i].span(), format!("`{key}` is given twice")));
            }
            let value = items.get(i + 1).ok_or_else(|| {
                self.err(items[i].span(), format!("expected a value after `{key}`"))
            })?;
            out.push((key, value));
            i += 2;
        }
        Ok(out)
    }
}

/// Whether a token can be a PDDL name (object, predicate, type...).
fn is_name(t: &str) -> bool {
    !t.is_empty() && !t.starts_with('?') && !t.starts_with(':') && t != "-"
}
