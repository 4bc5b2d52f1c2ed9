//! PDDLStream stream declarations: `(define (stream NAME) ...)`.

use crate::ast::{Atom, Condition, Name};
use crate::source::{Source, Span};
use std::sync::Arc;

/// A conditional generator `(:stream NAME :inputs ... :domain ... :outputs ... :certified ...)`.
///
/// A stream without outputs is a test.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamDecl {
    /// Its name, which binds it to an implementation.
    pub name: Name,
    /// Input variables.
    pub inputs: Vec<Name>,
    /// Facts that must hold of the inputs (a conjunction of atoms).
    pub domain: Vec<Atom>,
    /// Output variables; empty for a test.
    pub outputs: Vec<Name>,
    /// Facts that hold of inputs and outputs once produced.
    pub certified: Vec<Atom>,
    /// Fluent predicates whose current state the stream reads (`:fluents`).
    pub fluents: Vec<Name>,
    /// The whole declaration.
    pub span: Span,
}

impl StreamDecl {
    /// Whether the stream is a test (no outputs).
    pub fn is_test(&self) -> bool {
        self.outputs.is_empty()
    }
}

/// `(:function (F ?x ...) DOMAIN)` or `(:predicate (P ?x ...) DOMAIN)`: an external
/// evaluation of a numeric function or of a boolean predicate.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalDecl {
    /// The function or predicate term, with variables as arguments.
    pub head: Atom,
    /// The domain facts of its arguments.
    pub domain: Condition,
    /// The whole declaration.
    pub span: Span,
}

/// `(:rule :inputs ... :domain ... :certified ...)`: facts that follow from others.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleDecl {
    /// Input variables.
    pub inputs: Vec<Name>,
    /// The premises.
    pub domain: Vec<Atom>,
    /// The conclusions.
    pub certified: Vec<Atom>,
    /// The whole declaration.
    pub span: Span,
}

/// A stream-declaration file.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamFile {
    /// `(stream NAME)`
    pub name: Name,
    /// The streams and tests.
    pub streams: Vec<StreamDecl>,
    /// External numeric functions.
    pub functions: Vec<ExternalDecl>,
    /// External boolean predicates.
    pub predicates: Vec<ExternalDecl>,
    /// Rules.
    pub rules: Vec<RuleDecl>,
    /// Where it was read from.
    pub source: Arc<Source>,
    /// What was repaired while reading (a `:function` with no domain), located.
    pub warnings: Vec<String>,
}

impl StreamFile {
    /// Looks up a stream by name.
    pub fn stream(&self, name: &str) -> Option<&StreamDecl> {
        self.streams.iter().find(|s| s.name.text == name)
    }
}
