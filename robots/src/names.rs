//! Name lookup tables.

use std::collections::HashMap;

/// Maps names to their index in a list.
#[derive(Debug, Clone, Default)]
pub struct NameIndex(HashMap<String, usize>);

impl NameIndex {
    /// Indexes names by position.
    pub fn new<'a>(names: impl Iterator<Item = &'a str>) -> Self {
        NameIndex(names.enumerate().map(|(i, n)| (n.to_string(), i)).collect())
    }

    /// The index of `name`.
    pub fn get(&self, name: &str) -> Option<usize> {
        self.0.get(name).copied()
    }
}
