//! Plans in the IPC format: one `(action arg ...)` a line, `;` comments.

use crate::errors::Result;
use crate::sexpr::{Sexpr, parse_sexprs};
use crate::source::Source;
use serde::Serialize;

/// One step of a plan.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct PlanStep {
    /// The action name (lower case).
    pub action: String,
    /// The arguments (lower case).
    pub args: Vec<String>,
    /// The 1-based line the step was read from (0 when built in code).
    pub line: usize,
}

impl PlanStep {
    /// `(action arg ...)`
    pub fn display(&self) -> String {
        let mut s = format!("({}", self.action);
        for a in &self.args {
            s.push(' ');
            s.push_str(a);
        }
        s.push(')');
        s
    }
}

/// Reads a plan. Each step is a list of names; anything else is an error at its position.
pub fn parse_plan(name: &str, text: &str) -> Result<Vec<PlanStep>> {
    let source = Source::new(name, text);
    let mut steps = Vec::new();
    for form in parse_sexprs(&source)? {
        let Sexpr::List(items, span) = &form else {
            return Err(source.error(
                form.span(),
                format!(
                    "expected a plan step `(action arg ...)`, found {}",
                    form.describe()
                ),
            ));
        };
        let mut words = Vec::with_capacity(items.len());
        for it in items {
            match it.as_atom() {
                Some(t) if !t.starts_with('?') && !t.starts_with(':') => words.push(t.to_string()),
                _ => {
                    return Err(source.error(
                        it.span(),
                        format!("expected an action or object name, found {}", it.describe()),
                    ));
                }
            }
        }
        if words.is_empty() {
            return Err(source.error(
                *span,
                "expected an action name in the plan step, found `()`",
            ));
        }
        let action = words.remove(0);
        steps.push(PlanStep {
            action,
            args: words,
            line: source.line_column(span.start).0,
        });
    }
    Ok(steps)
}

/// Writes a plan in the IPC format with its cost as a closing comment.
pub fn format_plan(steps: &[PlanStep], cost: u64, unit_cost: bool) -> String {
    let mut s = String::new();
    for st in steps {
        s.push_str(&st.display());
        s.push('\n');
    }
    s.push_str(&format!(
        "; cost = {cost} ({})\n",
        if unit_cost {
            "unit cost"
        } else {
            "general cost"
        }
    ));
    s
}
