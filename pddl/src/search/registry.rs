//! Interned states: packed bit vectors in one arena, deduplicated by hash.

use crate::task::Bits;
use hashbrown::HashTable;
use std::hash::{BuildHasher, Hasher};

/// Every state seen, each stored once.
pub struct StateRegistry {
    words: usize,
    arena: Vec<u64>,
    table: HashTable<u32>,
    hasher: rustc_hash::FxBuildHasher,
}

impl StateRegistry {
    /// An empty registry for states of `words` 64-bit words.
    pub fn new(words: usize) -> Self {
        StateRegistry {
            words,
            arena: Vec::new(),
            table: HashTable::new(),
            hasher: rustc_hash::FxBuildHasher,
        }
    }

    fn hash(&self, s: &Bits) -> u64 {
        let mut h = self.hasher.build_hasher();
        for &w in s {
            h.write_u64(w);
        }
        h.finish()
    }

    /// The id of `s`, inserting it if new; the flag says whether it was new.
    pub fn insert(&mut self, s: &Bits) -> (u32, bool) {
        let hash = self.hash(s);
        let words = self.words;
        let arena = &self.arena;
        if let Some(&id) = self.table.find(hash, |&id| {
            &arena[id as usize * words..(id as usize + 1) * words] == s
        }) {
            return (id, false);
        }
        let id = self.len() as u32;
        self.arena.extend_from_slice(s);
        let (arena, hasher) = (&self.arena, &self.hasher);
        self.table.insert_unique(hash, id, |&other| {
            let mut h = hasher.build_hasher();
            for &w in &arena[other as usize * words..(other as usize + 1) * words] {
                h.write_u64(w);
            }
            h.finish()
        });
        (id, true)
    }

    /// The state with id `id`.
    pub fn get(&self, id: u32) -> &Bits {
        &self.arena[id as usize * self.words..(id as usize + 1) * self.words]
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.arena.len() / self.words.max(1)
    }

    /// Whether no state is stored.
    pub fn is_empty(&self) -> bool {
        self.arena.is_empty()
    }
}
