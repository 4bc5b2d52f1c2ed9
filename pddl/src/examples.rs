//! Small ground tasks built in code, for tests, benchmarks and documentation.

use crate::task::{CondEffect, GroundTask, Literal, Operator};

/// A robot on a line of `places` places, starting at the first, to reach the last:
/// `2 (places - 1)` ground `go` actions and a plan of length `places - 1`.
pub fn line_task(places: u32) -> GroundTask {
    let n = places.max(1);
    let mut t = GroundTask {
        facts: (0..n).map(|i| format!("(at s{i})")).collect(),
        num_base: n as usize,
        init: vec![0],
        goal: vec![Literal::pos(n - 1)],
        layer_starts: vec![0, 0],
        ..GroundTask::default()
    };
    for i in 0..n - 1 {
        for (from, to) in [(i, i + 1), (i + 1, i)] {
            t.operators.push(Operator {
                name: "go".into(),
                args: vec![format!("s{from}"), format!("s{to}")],
                pre: vec![Literal::pos(from)],
                effects: vec![
                    CondEffect {
                        condition: vec![],
                        fact: to,
                        add: true,
                    },
                    CondEffect {
                        condition: vec![],
                        fact: from,
                        add: false,
                    },
                ],
                cost: 1,
            });
        }
    }
    t
}
