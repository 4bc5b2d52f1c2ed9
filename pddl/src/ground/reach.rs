//! Relaxed reachability: a semi-naive Datalog fixpoint over the delete relaxation.
//!
//! Every action variant, add effect and derived rule becomes a rule whose body is the
//! positive atoms of its condition; the fixpoint finds every atom and action instance
//! reachable when deletes are ignored, so only those are ever grounded.

use super::lifted::{LAtom, LTerm};
use rustc_hash::FxHashMap;

const UNBOUND: u32 = u32::MAX;

/// The set of reached ground atoms, indexed for joins.
#[derive(Debug)]
pub struct FactDb {
    arity: Vec<usize>,
    counts: Vec<usize>,
    tuples: Vec<Vec<u32>>,
    index: Vec<FxHashMap<(u32, u32), Vec<u32>>>,
    ids: FxHashMap<Box<[u32]>, u32>,
    /// Every fact: predicate and tuple index, in insertion order.
    pub facts: Vec<(u32, u32)>,
}

impl FactDb {
    /// An empty database for predicates of the given arities.
    pub fn new(arity: Vec<usize>) -> Self {
        let n = arity.len();
        FactDb {
            counts: vec![0; n],
            arity,
            tuples: vec![Vec::new(); n],
            index: vec![FxHashMap::default(); n],
            ids: FxHashMap::default(),
            facts: Vec::new(),
        }
    }

    fn key(pred: u32, args: &[u32]) -> Box<[u32]> {
        let mut k = Vec::with_capacity(args.len() + 1);
        k.push(pred);
        k.extend_from_slice(args);
        k.into_boxed_slice()
    }

    /// Inserts an atom; returns its id and whether it is new.
    pub fn insert(&mut self, pred: u32, args: &[u32]) -> (u32, bool) {
        let key = Self::key(pred, args);
        if let Some(&id) = self.ids.get(&key) {
            return (id, false);
        }
        let id = self.facts.len() as u32;
        let p = pred as usize;
        let t = self.count(pred) as u32;
        self.tuples[p].extend_from_slice(args);
        for (pos, &o) in args.iter().enumerate() {
            self.index[p].entry((pos as u32, o)).or_default().push(t);
        }
        self.facts.push((pred, t));
        self.counts[p] += 1;
        self.ids.insert(key, id);
        (id, true)
    }

    /// The id of an atom, if reached.
    pub fn get(&self, pred: u32, args: &[u32]) -> Option<u32> {
        self.ids.get(&Self::key(pred, args) as &[u32]).copied()
    }

    /// Number of reached atoms of a predicate.
    pub fn count(&self, pred: u32) -> usize {
        self.counts[pred as usize]
    }

    /// The argument tuples of a predicate's reached atoms, in insertion order.
    pub fn tuples_of(&self, pred: u32) -> impl Iterator<Item = &[u32]> {
        let a = self.arity[pred as usize];
        let all = &self.tuples[pred as usize];
        (0..self.counts[pred as usize]).map(move |t| &all[t * a..(t + 1) * a])
    }

    /// The arguments of fact `id`.
    pub fn args(&self, id: u32) -> (u32, &[u32]) {
        let (p, t) = self.facts[id as usize];
        let a = self.arity[p as usize];
        (
            p,
            &self.tuples[p as usize][t as usize * a..(t as usize + 1) * a],
        )
    }
}

/// A rule of the relaxed program, over local variables `0..vars`.
#[derive(Debug, Clone)]
pub struct Rule {
    /// The objects each variable ranges over (sorted).
    pub domains: Vec<Vec<u32>>,
    /// Positive body atoms over local variables.
    pub atoms: Vec<LAtom>,
    /// Equalities (`true`) and inequalities (`false`) between terms.
    pub eqs: Vec<(bool, LTerm, LTerm)>,
}

impl Rule {
    fn order(&self, db: &FactDb, first: Option<usize>) -> Vec<usize> {
        let mut bound = vec![false; self.domains.len()];
        let mut left: Vec<usize> = (0..self.atoms.len()).collect();
        let mut order = Vec::with_capacity(left.len());
        let take = |i: usize, bound: &mut Vec<bool>, order: &mut Vec<usize>| {
            for t in &self.atoms[i].args {
                if let LTerm::Var(v) = t {
                    bound[*v as usize] = true;
                }
            }
            order.push(i);
        };
        if let Some(f) = first {
            left.retain(|&i| i != f);
            take(f, &mut bound, &mut order);
        }
        while !left.is_empty() {
            // Prefer atoms whose arguments are bound, then small predicates.
            let score = |i: usize| {
                let a = &self.atoms[i];
                let free = a
                    .args
                    .iter()
                    .filter(|t| matches!(t, LTerm::Var(v) if !bound[*v as usize]))
                    .count();
                let all_free = free == a.args.len() && !a.args.is_empty();
                (all_free, free, db.count(a.pred))
            };
            let (k, _) = left
                .iter()
                .enumerate()
                .min_by_key(|(_, i)| score(**i))
                .unwrap_or((0, &0));
            let i = left.remove(k);
            take(i, &mut bound, &mut order);
        }
        order
    }

    /// Calls `emit` for every binding satisfying the body in `db`. With `delta = (i, lo, hi)`,
    /// atom `i` only matches tuples `lo..hi` of its predicate.
    pub fn enumerate(
        &self,
        db: &FactDb,
        delta: Option<(usize, usize, usize)>,
        emit: &mut dyn FnMut(&[u32]),
    ) {
        let order = self.order(db, delta.map(|d| d.0));
        let mut binding = vec![UNBOUND; self.domains.len()];
        let range = delta.map(|(_, lo, hi)| (lo, hi));
        self.join(db, &order, 0, range, &mut binding, emit);
    }

    fn join(
        &self,
        db: &FactDb,
        order: &[usize],
        k: usize,
        range: Option<(usize, usize)>,
        b: &mut Vec<u32>,
        emit: &mut dyn FnMut(&[u32]),
    ) {
        let Some(&ai) = order.get(k) else {
            self.free_vars(0, b, emit);
            return;
        };
        let atom = &self.atoms[ai];
        let p = atom.pred as usize;
        let arity = atom.args.len();
        let value = |t: &LTerm, b: &[u32]| match t {
            LTerm::Obj(o) => *o,
            LTerm::Var(v) => b[*v as usize],
        };
        let (lo, hi) = if k == 0 {
            range.unwrap_or((0, db.count(atom.pred)))
        } else {
            (0, db.count(atom.pred))
        };
        if arity == 0 {
            if db.get(atom.pred, &[]).is_some() && lo == 0 && hi > 0 {
                self.join(db, order, k + 1, range, b, emit);
            }
            return;
        }
        // Candidate tuples: the shortest index list among bound positions, or a scan.
        let mut best: Option<&Vec<u32>> = None;
        for (pos, t) in atom.args.iter().enumerate() {
            let v = value(t, b);
            if v != UNBOUND {
                match db.index[p].get(&(pos as u32, v)) {
                    None => return,
                    Some(list) if best.is_none_or(|bl| list.len() < bl.len()) => best = Some(list),
                    _ => {}
                }
            }
        }
        let tuples = &db.tuples[p];
        let mut newly = [0u32; 16];
        let mut try_tuple = |t: usize, b: &mut Vec<u32>| {
            let args = &tuples[t * arity..(t + 1) * arity];
            let mut n_new = 0;
            let mut ok = true;
            for (pos, term) in atom.args.iter().enumerate() {
                match term {
                    LTerm::Obj(o) => ok = *o == args[pos],
                    LTerm::Var(v) => {
                        let slot = &mut b[*v as usize];
                        if *slot == UNBOUND {
                            if self.domains[*v as usize].binary_search(&args[pos]).is_err() {
                                ok = false;
                            } else {
                                *slot = args[pos];
                                if n_new < newly.len() {
                                    newly[n_new] = *v;
                                    n_new += 1;
                                } else {
                                    ok = false;
                                }
                            }
                        } else {
                            ok = *slot == args[pos];
                        }
                    }
                }
                if !ok {
                    break;
                }
            }
            if ok {
                self.join(db, order, k + 1, range, b, emit);
            }
            for &v in &newly[..n_new] {
                b[v as usize] = UNBOUND;
            }
        };
        match best {
            Some(list) => {
                let start = list.partition_point(|&t| (t as usize) < lo);
                for &t in &list[start..] {
                    if t as usize >= hi {
                        break;
                    }
                    try_tuple(t as usize, b);
                }
            }
            None => {
                for t in lo..hi {
                    try_tuple(t, b);
                }
            }
        }
    }

    fn free_vars(&self, v: usize, b: &mut Vec<u32>, emit: &mut dyn FnMut(&[u32])) {
        if v == b.len() {
            if self.eqs_hold(b) {
                emit(b);
            }
            return;
        }
        if b[v] != UNBOUND {
            self.free_vars(v + 1, b, emit);
            return;
        }
        for i in 0..self.domains[v].len() {
            b[v] = self.domains[v][i];
            if self.eqs_hold(b) {
                self.free_vars(v + 1, b, emit);
            }
        }
        b[v] = UNBOUND;
    }

    fn eqs_hold(&self, b: &[u32]) -> bool {
        let value = |t: &LTerm| match t {
            LTerm::Obj(o) => *o,
            LTerm::Var(v) => b[*v as usize],
        };
        self.eqs.iter().all(|(pos, x, y)| {
            let (x, y) = (value(x), value(y));
            x == UNBOUND || y == UNBOUND || (x == y) == *pos
        })
    }
}

/// Runs the fixpoint. `rules[i]` fires `on_match(i, binding, db)`, which may insert facts.
pub fn fixpoint(
    rules: &[Rule],
    db: &mut FactDb,
    on_match: &mut dyn FnMut(usize, &[u32], &mut FactDb),
) {
    let n_preds = db.arity.len();
    let mut prev: Vec<usize> = (0..n_preds as u32).map(|p| db.count(p)).collect();
    let mut found: Vec<(usize, Vec<u32>)> = Vec::new();
    for (ri, rule) in rules.iter().enumerate() {
        rule.enumerate(db, None, &mut |b| found.push((ri, b.to_vec())));
        for (ri, b) in found.drain(..) {
            on_match(ri, &b, db);
        }
    }
    loop {
        let cur: Vec<usize> = (0..n_preds as u32).map(|p| db.count(p)).collect();
        if cur == prev {
            break;
        }
        for (ri, rule) in rules.iter().enumerate() {
            for (ai, atom) in rule.atoms.iter().enumerate() {
                let p = atom.pred as usize;
                if cur[p] > prev[p] {
                    rule.enumerate(db, Some((ai, prev[p], cur[p])), &mut |b| {
                        found.push((ri, b.to_vec()))
                    });
                }
            }
            for (ri, b) in found.drain(..) {
                on_match(ri, &b, db);
            }
        }
        prev = cur;
    }
}
