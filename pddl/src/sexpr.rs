//! The token tree of a PDDL file: nested lists of atoms, each with its byte span.

use crate::errors::Result;
use crate::source::{Source, Span};
use pest::Parser;
use std::sync::Arc;

mod lexer {
    #![allow(missing_docs)]
    use pest_derive::Parser;

    /// The pest lexer of `pddl.pest`.
    #[derive(Parser)]
    #[grammar = "pddl.pest"]
    pub struct PddlLexer;
}
use lexer::{PddlLexer, Rule};

/// One node of the token tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Sexpr {
    /// A bare token: a name, `?variable`, `:keyword`, number or operator. Lower-cased.
    Atom(String, Span),
    /// A parenthesised list.
    List(Vec<Sexpr>, Span),
}

impl Sexpr {
    /// The byte span of this node in its source.
    pub fn span(&self) -> Span {
        match self {
            Sexpr::Atom(_, s) | Sexpr::List(_, s) => *s,
        }
    }

    /// The token text, if this is an atom.
    pub fn as_atom(&self) -> Option<&str> {
        match self {
            Sexpr::Atom(t, _) => Some(t),
            Sexpr::List(..) => None,
        }
    }

    /// The items, if this is a list.
    pub fn as_list(&self) -> Option<&[Sexpr]> {
        match self {
            Sexpr::List(items, _) => Some(items),
            Sexpr::Atom(..) => None,
        }
    }

    /// A short rendering for error messages.
    pub fn describe(&self) -> String {
        match self {
            Sexpr::Atom(t, _) => format!("`{t}`"),
            Sexpr::List(items, _) => match items.first().and_then(Sexpr::as_atom) {
                Some(head) => format!("a list starting with `{head}`"),
                None if items.is_empty() => "an empty list `()`".to_string(),
                None => "a list".to_string(),
            },
        }
    }
}

/// Splits a source into its top-level token trees. PDDL is case-insensitive: tokens are lower-cased.
pub fn parse_sexprs(source: &Arc<Source>) -> Result<Vec<Sexpr>> {
    let pairs = PddlLexer::parse(Rule::file, &source.text).map_err(|e| {
        let offset = match e.location {
            pest::error::InputLocation::Pos(p) => p,
            pest::error::InputLocation::Span((s, _)) => s,
        };
        let message = match &e.variant {
            pest::error::ErrorVariant::ParsingError { positives, .. }
                if positives.contains(&Rule::list) || positives.contains(&Rule::token) =>
            {
                if offset >= source.text.len() {
                    "unexpected end of file: a `(` is not closed by `)`".to_string()
                } else {
                    "unexpected `)`: it closes no open `(`".to_string()
                }
            }
            pest::error::ErrorVariant::ParsingError { .. } => "unexpected end of file".to_string(),
            pest::error::ErrorVariant::CustomError { message } => message.clone(),
        };
        source.error(Span::new(offset, offset), message)
    })?;
    let mut out = Vec::new();
    for pair in pairs {
        if pair.as_rule() == Rule::file {
            for inner in pair.into_inner() {
                if inner.as_rule() != Rule::EOI {
                    out.push(build(inner));
                }
            }
        }
    }
    Ok(out)
}

fn build(pair: pest::iterators::Pair<'_, Rule>) -> Sexpr {
    let span = Span::new(pair.as_span().start(), pair.as_span().end());
    match pair.as_rule() {
        Rule::list => Sexpr::List(pair.into_inner().map(build).collect(), span),
        _ => Sexpr::Atom(pair.as_str().to_lowercase(), span),
    }
}
