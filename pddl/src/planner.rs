//! The planner as one call: ground a lifted task, search it, return the plan with statistics.

use crate::ast::{Domain, Problem};
use crate::errors::Result;
use crate::ground::ground;
use crate::plan::PlanStep;
use crate::search::{SearchConfig, SearchOutcome, SearchStatistics, search};
use crate::task::GroundTask;
use serde::Serialize;
use std::time::Instant;

/// Sizes and timings of one planner call.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Statistics {
    /// State facts after grounding.
    pub facts: usize,
    /// Derived facts (including those introduced for complex conditions).
    pub derived_facts: usize,
    /// Ground actions.
    pub operators: usize,
    /// Ground axioms.
    pub axioms: usize,
    /// Seconds spent grounding.
    pub ground_seconds: f64,
    /// The search's counters.
    pub search: SearchStatistics,
}

/// What a planner call returns.
#[derive(Debug, Clone, Serialize)]
pub struct Solution {
    /// How the search ended.
    pub outcome: SearchOutcome,
    /// The plan, when one was found.
    pub plan: Option<Vec<PlanStep>>,
    /// Statistics.
    pub statistics: Statistics,
}

impl Solution {
    /// The plan's cost, when there is a plan.
    pub fn cost(&self) -> Option<u64> {
        match self.outcome {
            SearchOutcome::Plan { cost, .. } => Some(cost),
            _ => None,
        }
    }
}

/// Grounds and solves a problem. Errors are inconsistencies in the domain or problem.
pub fn solve(domain: &Domain, problem: &Problem, config: &SearchConfig) -> Result<Solution> {
    let start = Instant::now();
    let task = ground(domain, problem)?;
    let ground_seconds = start.elapsed().as_secs_f64();
    let mut cfg = *config;
    cfg.time_limit = cfg.time_limit.map(|t| t.saturating_sub(start.elapsed()));
    let mut solution = solve_ground(&task, &cfg);
    solution.statistics.ground_seconds = ground_seconds;
    Ok(solution)
}

/// Solves an already ground task (the TAMP solver's entry point, built in memory).
pub fn solve_ground(task: &GroundTask, config: &SearchConfig) -> Solution {
    let (outcome, search_stats) = search(task, config);
    let plan = match &outcome {
        SearchOutcome::Plan { operators, .. } => Some(
            operators
                .iter()
                .map(|&o| {
                    let op = &task.operators[o as usize];
                    PlanStep {
                        action: op.name.clone(),
                        args: op.args.clone(),
                        line: 0,
                    }
                })
                .collect(),
        ),
        _ => None,
    };
    Solution {
        outcome,
        plan,
        statistics: Statistics {
            facts: task.num_base,
            derived_facts: task.facts.len() - task.num_base,
            operators: task.operators.len(),
            axioms: task.axioms.len(),
            ground_seconds: 0.0,
            search: search_stats,
        },
    }
}
