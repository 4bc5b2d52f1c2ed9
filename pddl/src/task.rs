//! The ground task: facts as indices, operators with conditional effects, axioms for
//! derived predicates, and the state operations search needs.

mod axioms;

pub use axioms::AxiomIndex;
use serde::Serialize;
use std::sync::OnceLock;

/// A fact (`fact << 1`) or its negation (`fact << 1 | 1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Literal(u32);

impl Literal {
    /// The fact holds.
    pub fn pos(fact: u32) -> Self {
        Literal(fact << 1)
    }
    /// The fact does not hold.
    pub fn neg(fact: u32) -> Self {
        Literal(fact << 1 | 1)
    }
    /// A literal of the given sign.
    pub fn new(fact: u32, positive: bool) -> Self {
        if positive {
            Self::pos(fact)
        } else {
            Self::neg(fact)
        }
    }
    /// The fact this literal is about.
    pub fn fact(self) -> u32 {
        self.0 >> 1
    }
    /// Whether it asks the fact to hold.
    pub fn is_positive(self) -> bool {
        self.0 & 1 == 0
    }
    /// The opposite literal.
    pub fn negated(self) -> Self {
        Literal(self.0 ^ 1)
    }
}

/// An effect that sets (`add`) or clears a fact when its condition holds in the state before.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CondEffect {
    /// Literals that must hold (empty: unconditional).
    pub condition: Vec<Literal>,
    /// The base fact changed.
    pub fact: u32,
    /// Set (true) or clear (false).
    pub add: bool,
}

/// A ground action.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Operator {
    /// The action name.
    pub name: String,
    /// Its arguments (objects), as a plan prints them.
    pub args: Vec<String>,
    /// Precondition literals.
    pub pre: Vec<Literal>,
    /// Effects.
    pub effects: Vec<CondEffect>,
    /// Action cost (1 when the problem has no cost metric).
    pub cost: u32,
}

impl Operator {
    /// `(name arg ...)` as an IPC plan line.
    pub fn display(&self) -> String {
        let mut s = format!("({}", self.name);
        for a in &self.args {
            s.push(' ');
            s.push_str(a);
        }
        s.push(')');
        s
    }
}

/// A ground derivation rule: `head` holds when every body literal holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axiom {
    /// Body literals; negative ones only on facts of lower layers.
    pub body: Vec<Literal>,
    /// The derived fact.
    pub head: u32,
}

/// A fully ground planning task.
#[derive(Debug, Clone, Default, Serialize)]
pub struct GroundTask {
    /// Names of all facts: base facts `0..num_base`, then derived facts.
    pub facts: Vec<String>,
    /// How many facts are state variables (the rest are derived).
    pub num_base: usize,
    /// Base facts true initially.
    pub init: Vec<u32>,
    /// Goal literals.
    pub goal: Vec<Literal>,
    /// Ground actions.
    pub operators: Vec<Operator>,
    /// Axioms, ordered by layer.
    pub axioms: Vec<Axiom>,
    /// `axioms[layer_starts[i]..layer_starts[i+1]]` is layer `i`.
    pub layer_starts: Vec<usize>,
    /// Whether action costs come from the model (`total-cost`) rather than unit costs.
    pub uses_costs: bool,
    /// The axioms' watch lists, built on the first state expanded (the axioms must not
    /// change after that).
    #[serde(skip)]
    pub axiom_index: OnceLock<AxiomIndex>,
}

/// A packed set of facts.
pub type Bits = [u64];

/// Whether bit `f` is set.
#[inline]
pub fn bit(s: &Bits, f: u32) -> bool {
    s[(f >> 6) as usize] >> (f & 63) & 1 == 1
}

/// Sets bit `f` to `v`.
#[inline]
pub fn set_bit(s: &mut Bits, f: u32, v: bool) {
    let w = &mut s[(f >> 6) as usize];
    if v {
        *w |= 1 << (f & 63)
    } else {
        *w &= !(1 << (f & 63))
    }
}

/// Whether a literal holds in a full (base + derived) state.
#[inline]
pub fn holds(s: &Bits, l: Literal) -> bool {
    bit(s, l.fact()) == l.is_positive()
}

impl GroundTask {
    /// Words of a base state.
    pub fn base_words(&self) -> usize {
        self.num_base.div_ceil(64).max(1)
    }

    /// Words of a full state (base and derived facts).
    pub fn full_words(&self) -> usize {
        self.facts.len().div_ceil(64).max(1)
    }

    /// The initial base state.
    pub fn initial_state(&self) -> Vec<u64> {
        let mut s = vec![0; self.base_words()];
        for &f in &self.init {
            set_bit(&mut s, f, true);
        }
        s
    }

    /// Fills `full` with `base` and every derived fact the axioms derive from it.
    pub fn expand(&self, base: &Bits, full: &mut Vec<u64>) {
        full.clear();
        full.extend_from_slice(base);
        full.resize(self.full_words(), 0);
        // Bits of derived facts sharing the last base word must start false.
        let nb = self.num_base;
        if nb % 64 != 0 {
            full[nb / 64] &= (1u64 << (nb % 64)) - 1;
        }
        if self.axioms.is_empty() {
            return;
        }
        let index = self.axiom_index.get_or_init(|| {
            let mut varies = vec![false; self.facts.len()];
            varies[self.num_base..].fill(true);
            for e in self.operators.iter().flat_map(|o| &o.effects) {
                varies[e.fact as usize] = true;
            }
            AxiomIndex::new(&self.axioms, &self.layer_starts, self.facts.len(), |f| {
                varies[f as usize]
            })
        });
        index.derive(&self.axioms, nb.div_ceil(64), full);
    }

    /// Whether operator `op` is applicable in a full state.
    #[inline]
    pub fn applicable(&self, op: usize, full: &Bits) -> bool {
        self.operators[op].pre.iter().all(|&l| holds(full, l))
    }

    /// Applies `op` (assumed applicable) to `base`, whose full expansion is `full`,
    /// writing the successor base state into `out`. Deletes apply before adds.
    pub fn apply(&self, op: usize, base: &Bits, full: &Bits, out: &mut Vec<u64>) {
        out.clear();
        out.extend_from_slice(base);
        let effects = &self.operators[op].effects;
        for pass_add in [false, true] {
            for e in effects {
                if e.add == pass_add && e.condition.iter().all(|&l| holds(full, l)) {
                    set_bit(out, e.fact, e.add);
                }
            }
        }
    }

    /// Whether the goal holds in a full state.
    pub fn is_goal(&self, full: &Bits) -> bool {
        self.goal.iter().all(|&l| holds(full, l))
    }
}
