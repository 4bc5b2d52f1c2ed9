//! Objects and ground facts of the solver: interned predicates, an object table whose tail
//! holds the optimistic objects of the current iteration, and fact sets indexed by predicate.

use crate::stream::Object;
use rustc_hash::{FxHashMap, FxHashSet};

/// An object id: an index into [`Objects`].
pub type Obj = u32;

/// A ground fact: predicate id and arguments.
pub type Fact = (u32, Vec<Obj>);

/// Interned predicate names.
#[derive(Debug, Clone, Default)]
pub struct Predicates {
    names: Vec<String>,
    ids: FxHashMap<String, u32>,
}

impl Predicates {
    /// The id of `name`, interning it.
    pub fn intern(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.ids.get(name) {
            return i;
        }
        let i = self.names.len() as u32;
        self.names.push(name.to_string());
        self.ids.insert(name.to_string(), i);
        i
    }

    /// The id of `name`, if interned.
    pub fn get(&self, name: &str) -> Option<u32> {
        self.ids.get(name).copied()
    }

    /// The name of predicate `p`.
    pub fn name(&self, p: u32) -> &str {
        &self.names[p as usize]
    }

    /// Number of predicates.
    pub fn len(&self) -> usize {
        self.names.len()
    }
}

/// Where an object came from.
#[derive(Debug, Clone)]
pub enum Origin<V> {
    /// A problem object or a produced value.
    Real(Object<V>),
    /// Output `index` of optimistic instance `instance` of this iteration.
    Optimistic {
        /// The optimistic instance.
        instance: usize,
        /// Which output.
        index: usize,
    },
}

/// How far an object is from the problem's: the chain of streams that made it, and its
/// complexity, PDDLStream's count of the evaluations it took (the chain, with every earlier call
/// of each instance on it counted, so the tenth sample of a generator is ten deep).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Level {
    /// Streams in the longest chain from problem objects.
    pub depth: u32,
    /// Evaluations: the chain plus the calls each instance on it had made before.
    pub complexity: u32,
}

impl Level {
    /// The level of an output of an instance on inputs of `inputs` levels, `calls` calls made
    /// before; `step` is whether the stream lengthens a chain (a leaf, as a motion, does not).
    pub fn of_output(inputs: impl IntoIterator<Item = Level>, calls: u32, step: bool) -> Level {
        let deepest = inputs.into_iter().fold(Level::default(), |a, b| Level {
            depth: a.depth.max(b.depth),
            complexity: a.complexity.max(b.complexity),
        });
        Level {
            depth: deepest.depth + u32::from(step),
            complexity: deepest.complexity + u32::from(step) + calls,
        }
    }
}

/// The object table.
#[derive(Debug, Clone)]
pub struct Objects<V> {
    names: Vec<String>,
    origins: Vec<Origin<V>>,
    levels: Vec<Level>,
    ids: FxHashMap<String, Obj>,
    real: usize,
}

impl<V> Default for Objects<V> {
    fn default() -> Self {
        Objects {
            names: Vec::new(),
            origins: Vec::new(),
            levels: Vec::new(),
            ids: FxHashMap::default(),
            real: 0,
        }
    }
}

impl<V> Objects<V> {
    /// Adds a real object; must not be called while optimistic objects exist.
    pub fn add_real(&mut self, name: String, object: Object<V>, level: Level) -> Obj {
        debug_assert_eq!(self.real, self.names.len());
        let id = self.push(name, Origin::Real(object), level);
        self.real += 1;
        id
    }

    /// Adds an optimistic object.
    pub fn add_optimistic(&mut self, instance: usize, index: usize, level: Level) -> Obj {
        let name = format!("#o{}", self.names.len() - self.real);
        self.push(name, Origin::Optimistic { instance, index }, level)
    }

    fn push(&mut self, name: String, origin: Origin<V>, level: Level) -> Obj {
        let id = self.names.len() as Obj;
        self.ids.insert(name.clone(), id);
        self.names.push(name);
        self.origins.push(origin);
        self.levels.push(level);
        id
    }

    /// Removes every optimistic object.
    pub fn clear_optimistic(&mut self) {
        for n in self.names.drain(self.real..) {
            self.ids.remove(&n);
        }
        self.origins.truncate(self.real);
        self.levels.truncate(self.real);
    }

    /// The id of a name.
    pub fn id(&self, name: &str) -> Option<Obj> {
        self.ids.get(name).copied()
    }

    /// The name of an object.
    pub fn name(&self, o: Obj) -> &str {
        &self.names[o as usize]
    }

    /// Where an object came from.
    pub fn origin(&self, o: Obj) -> &Origin<V> {
        &self.origins[o as usize]
    }

    /// The real object (symbol or value) of a real id.
    pub fn real(&self, o: Obj) -> Option<&Object<V>> {
        match &self.origins[o as usize] {
            Origin::Real(x) => Some(x),
            Origin::Optimistic { .. } => None,
        }
    }

    /// Whether `o` is optimistic.
    pub fn is_optimistic(&self, o: Obj) -> bool {
        (o as usize) >= self.real
    }

    /// The stream level of an object: zero for problem objects.
    pub fn level(&self, o: Obj) -> Level {
        self.levels[o as usize]
    }

    /// Number of objects, optimistic included.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no objects.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Number of real objects.
    pub fn real_len(&self) -> usize {
        self.real
    }
}

/// A set of ground facts with an index by predicate.
#[derive(Debug, Clone, Default)]
pub struct FactBase {
    set: FxHashSet<Fact>,
    by_pred: FxHashMap<u32, Vec<Vec<Obj>>>,
}

impl FactBase {
    /// Inserts a fact; true when it is new.
    pub fn insert(&mut self, fact: Fact) -> bool {
        if self.set.contains(&fact) {
            return false;
        }
        self.by_pred.entry(fact.0).or_default().push(fact.1.clone());
        self.set.insert(fact);
        true
    }

    /// Whether the fact is in the set.
    pub fn contains(&self, pred: u32, args: &[Obj]) -> bool {
        // Hashing a borrowed tuple needs an owned key; facts are short.
        self.set.contains(&(pred, args.to_vec()))
    }

    /// The argument tuples of a predicate, in insertion order.
    pub fn of(&self, pred: u32) -> &[Vec<Obj>] {
        self.by_pred.get(&pred).map_or(&[], |v| v.as_slice())
    }

    /// Every fact, in insertion order per predicate (predicates in id order).
    pub fn iter_sorted(&self) -> Vec<(u32, &[Obj])> {
        let mut preds: Vec<u32> = self.by_pred.keys().copied().collect();
        preds.sort_unstable();
        preds
            .into_iter()
            .flat_map(|p| self.of(p).iter().map(move |a| (p, a.as_slice())))
            .collect()
    }
}

/// An argument of a pattern atom: a variable slot or a fixed object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Variable number `i`.
    Var(usize),
    /// A fixed object (a constant of the stream file).
    Const(Obj),
}

/// An atom over variable slots, as in a stream's domain or certified facts.
#[derive(Debug, Clone)]
pub struct Pattern {
    /// Predicate id.
    pub pred: u32,
    /// Arguments.
    pub args: Vec<Slot>,
}

impl Pattern {
    /// The ground fact for a full binding.
    pub fn ground(&self, binding: &[Obj]) -> Fact {
        (
            self.pred,
            self.args
                .iter()
                .map(|s| match *s {
                    Slot::Var(i) => binding[i],
                    Slot::Const(o) => o,
                })
                .collect(),
        )
    }
}

/// Every binding of `vars` variables under which all `atoms` hold in one of `bases`,
/// in a deterministic order. Variables no atom mentions are left as `None`.
pub fn join(atoms: &[Pattern], bases: &[&FactBase], vars: usize) -> Vec<Vec<Option<Obj>>> {
    let mut out = Vec::new();
    join_while(atoms, bases, vars, &mut |b| {
        out.push(b.to_vec());
        true
    });
    out
}

/// Visits the bindings [`join`] lists, in the same order, until `visit` returns false.
pub fn join_while(
    atoms: &[Pattern],
    bases: &[&FactBase],
    vars: usize,
    visit: &mut impl FnMut(&[Option<Obj>]) -> bool,
) {
    let mut binding = vec![None; vars];
    extend(atoms, bases, &mut binding, visit);
}

fn extend(
    atoms: &[Pattern],
    bases: &[&FactBase],
    binding: &mut Vec<Option<Obj>>,
    visit: &mut impl FnMut(&[Option<Obj>]) -> bool,
) -> bool {
    let Some((first, rest)) = atoms.split_first() else {
        return visit(binding);
    };
    for base in bases {
        for args in base.of(first.pred) {
            if args.len() != first.args.len() {
                continue;
            }
            let mut newly = Vec::new();
            let mut ok = true;
            for (slot, &a) in first.args.iter().zip(args) {
                match *slot {
                    Slot::Const(c) => ok &= c == a,
                    Slot::Var(v) => match binding[v] {
                        Some(b) => ok &= b == a,
                        None => {
                            binding[v] = Some(a);
                            newly.push(v);
                        }
                    },
                }
                if !ok {
                    break;
                }
            }
            let go_on = !ok || extend(rest, bases, binding, visit);
            for v in newly {
                binding[v] = None;
            }
            if !go_on {
                return false;
            }
        }
    }
    true
}
