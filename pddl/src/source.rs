//! Source files and byte spans, turned into file:line:column for error messages.

use crate::errors::PddlError;
use std::sync::Arc;

/// A half-open byte range `[start, end)` in a source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// A span from `start` to `end`.
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

/// A named text that PDDL was read from (a file, or `<memory>` for tasks built in code).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    /// The file name shown in messages.
    pub name: String,
    /// The whole text.
    pub text: String,
    line_starts: Vec<usize>,
}

impl Source {
    /// Wraps a text with its display name.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Arc<Self> {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Arc::new(Source {
            name: name.into(),
            text,
            line_starts,
        })
    }

    /// A source for items built in code, without text.
    pub fn memory() -> Arc<Self> {
        Source::new("<memory>", "")
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset) - 1;
        let start = self.line_starts[line];
        let column = self
            .text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count())
            + 1;
        (line + 1, column)
    }

    /// `file:line:column` of a span's start.
    pub fn location(&self, span: Span) -> String {
        let (line, column) = self.line_column(span.start);
        format!("{}:{line}:{column}", self.name)
    }

    /// An error located at `span`.
    pub fn error(&self, span: Span, message: impl Into<String>) -> PddlError {
        let (line, column) = self.line_column(span.start);
        PddlError::Syntax {
            file: self.name.clone(),
            line,
            column,
            message: message.into(),
        }
    }
}
