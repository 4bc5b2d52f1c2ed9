//! Finds applicable operators without testing every operator: each operator is keyed by
//! one positive precondition, and only operators keyed by a true fact are tested.

use crate::task::{Bits, GroundTask, holds};

/// Applicable-operator lookup for one task.
pub struct SuccessorGenerator {
    starts: Vec<u32>,
    ops: Vec<u32>,
    unkeyed: Vec<u32>,
}

impl SuccessorGenerator {
    /// Indexes the operators of `task`.
    pub fn new(task: &GroundTask) -> Self {
        let n = task.facts.len();
        let mut uses = vec![0u32; n];
        for op in &task.operators {
            for l in op.pre.iter().filter(|l| l.is_positive()) {
                uses[l.fact() as usize] += 1;
            }
        }
        // Key by the least-used positive precondition: it is the most selective.
        let mut key: Vec<Option<u32>> = Vec::with_capacity(task.operators.len());
        let mut count = vec![0u32; n + 1];
        for op in &task.operators {
            let k = op
                .pre
                .iter()
                .filter(|l| l.is_positive())
                .map(|l| l.fact())
                .min_by_key(|&f| uses[f as usize]);
            if let Some(f) = k {
                count[f as usize + 1] += 1;
            }
            key.push(k);
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let starts = count.clone();
        let mut fill = count;
        let mut ops = vec![0u32; task.operators.len()];
        let mut unkeyed = Vec::new();
        for (i, k) in key.iter().enumerate() {
            match k {
                Some(f) => {
                    ops[fill[*f as usize] as usize] = i as u32;
                    fill[*f as usize] += 1;
                }
                None => unkeyed.push(i as u32),
            }
        }
        SuccessorGenerator {
            starts,
            ops,
            unkeyed,
        }
    }

    /// Appends to `out` every operator applicable in the full state `full`, in index order.
    pub fn applicable(&self, task: &GroundTask, full: &Bits, out: &mut Vec<u32>) {
        out.clear();
        let n = task.facts.len();
        for (wi, &w) in full.iter().enumerate() {
            let mut w = w;
            while w != 0 {
                let f = wi * 64 + w.trailing_zeros() as usize;
                w &= w - 1;
                if f >= n {
                    break;
                }
                for &op in &self.ops[self.starts[f] as usize..self.starts[f + 1] as usize] {
                    if task.operators[op as usize]
                        .pre
                        .iter()
                        .all(|&l| holds(full, l))
                    {
                        out.push(op);
                    }
                }
            }
        }
        for &op in &self.unkeyed {
            if task.operators[op as usize]
                .pre
                .iter()
                .all(|&l| holds(full, l))
            {
                out.push(op);
            }
        }
        out.sort_unstable();
    }
}
