//! The validator re-simulates the lifted model: it names the first failing step and the
//! unsatisfied literal, and it agrees with the ground model on random executions.

use migu_pddl::ground::ground;
use migu_pddl::plan::parse_plan;
use migu_pddl::search::SuccessorGenerator;
use migu_pddl::validate::validate;
use migu_pddl::{parse_domain, parse_problem};

fn example(dir: &str) -> (migu_pddl::ast::Domain, migu_pddl::ast::Problem) {
    let base = format!("{}/../domains/classical/{dir}", env!("CARGO_MANIFEST_DIR"));
    let d = std::fs::read_to_string(format!("{base}/domain.pddl")).unwrap();
    let p = std::fs::read_to_string(format!("{base}/p01.pddl")).unwrap();
    (
        parse_domain("domain.pddl", &d).unwrap(),
        parse_problem("p01.pddl", &p).unwrap(),
    )
}

fn check(dir: &str, plan: &str) -> Result<f64, String> {
    let (d, p) = example(dir);
    let steps = parse_plan("plan", plan).unwrap();
    validate(&d, &p, &steps)
        .unwrap()
        .map(|v| v.cost)
        .map_err(|e| e.to_string())
}

#[test]
fn valid_plan_with_conditional_effects_and_existentials() {
    assert_eq!(
        check(
            "switchboard",
            "(flip s1 hall)\n(walk hall office)\n; a comment\n(flip s3 office)\n"
        ),
        Ok(3.0)
    );
}

#[test]
fn first_failing_step_and_literal_are_named() {
    let e = check(
        "porters",
        "(pick p1 hall left)\n(move hall store)\n(drop p1 store right)\n",
    )
    .unwrap_err();
    assert_eq!(
        e,
        "step 3 (line 3): precondition of (drop p1 store right) is not satisfied: (carry p1 right)"
    );
}

#[test]
fn negative_and_derived_preconditions_are_checked() {
    // a is wet through s-b-a, so s-a cannot be serviced yet.
    let e = check("irrigation", "(service s a)\n").unwrap_err();
    assert_eq!(
        e,
        "step 1 (line 1): precondition of (service s a) is not satisfied: (not (wet a))"
    );
}

#[test]
fn existential_precondition_failure_is_explained() {
    // After s1 toggles l2 and l3, flipping s3 in the hall would need a lit lamp or a torch there.
    let e = check("switchboard", "(walk hall office)\n(flip s2 office)\n").unwrap_err();
    assert!(e.starts_with("step 2 (line 2): precondition of (flip s2 office) is not satisfied: no alternative of (or ...) holds: (torch); no binding satisfies (exists (?l) (and (in ?l office) (lit ?l)))"), "{e}");
}

#[test]
fn unsatisfied_goal_is_reported() {
    let e = check("stacks", "(unstack c a)\n(put-down c)\n").unwrap_err();
    assert_eq!(e, "the goal is not satisfied after the plan: (on a b)");
}

#[test]
fn unknown_action_wrong_arity_and_wrong_type() {
    assert_eq!(
        check("stacks", "(fly a)\n").unwrap_err(),
        "step 1 (line 1): unknown action `fly` in (fly a)"
    );
    assert_eq!(
        check("stacks", "(stack a)\n").unwrap_err(),
        "step 1 (line 1): action `stack` takes 2 argument(s), the plan gives 1"
    );
    assert_eq!(
        check("porters", "(move hall p1)\n").unwrap_err(),
        "step 1 (line 1): argument `p1` of (move hall p1) is not an object of type room"
    );
}

#[test]
fn costs_follow_the_metric() {
    let plan = "(load k1 depot)\n(drive depot a)\n(drive a b)\n(drive b c)\n(unload k1 c)\n";
    assert_eq!(check("courier", plan), Ok(8.0));
}

#[test]
fn malformed_plan_is_a_located_error() {
    let e = parse_plan("x.plan", "(move a b)\n  move c\n")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "x.plan:2:3: expected a plan step `(action arg ...)`, found `move`"
    );
}

/// Random executions of the ground task are accepted step by step by the lifted validator:
/// grounding (quantifiers, conditional effects, derived predicates) agrees with the semantics.
#[test]
fn validator_agrees_with_grounding_on_random_walks() {
    for dir in [
        "switchboard",
        "irrigation",
        "porters",
        "stacks",
        "courier",
        "vault",
    ] {
        let (d, p) = example(dir);
        let task = ground(&d, &p).unwrap();
        let succ = SuccessorGenerator::new(&task);
        let mut rng = 0x9e3779b97f4a7c15u64;
        for _ in 0..20 {
            let mut state = task.initial_state();
            let mut full = Vec::new();
            let mut next = Vec::new();
            let mut ops = Vec::new();
            let mut plan = Vec::new();
            for _ in 0..25 {
                task.expand(&state, &mut full);
                succ.applicable(&task, &full, &mut ops);
                if ops.is_empty() {
                    break;
                }
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                let op = ops[(rng % ops.len() as u64) as usize] as usize;
                task.apply(op, &state, &full, &mut next);
                std::mem::swap(&mut state, &mut next);
                plan.push(task.operators[op].display());
            }
            let steps = parse_plan("walk", &plan.join("\n")).unwrap();
            match validate(&d, &p, &steps).unwrap() {
                Ok(_) => {}
                Err(e) => assert!(
                    e.step.is_none(),
                    "{dir}: ground model and validator disagree: {e}"
                ),
            }
        }
    }
}

#[test]
fn the_validator_reads_a_quantifier_that_shadows_the_head() {
    // The rule's `exists (?n)` binds its own `?n`: the body does not read the head's, so
    // one open valve from a wet node wets every node (a mutation the fuzz test found, where
    // the planner's plan reached the goal and the validator bound the head's `?n` from
    // `(open ?m ?n)` inside the quantifier).
    let base = format!(
        "{}/../domains/classical/irrigation",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(format!("{base}/domain.pddl")).unwrap();
    let shadowing = text.replace(
        "(:derived (wet ?n - node) (exists (?m - node) (and (wet ?m) (open ?m ?n))))",
        "(:derived (wet ?n - node) (exists (?n ?m - node) (and (wet ?m) (open ?m ?n))))",
    );
    assert_ne!(shadowing, text, "the rule is where the test expects it");
    let d = parse_domain("domain.pddl", &shadowing).unwrap();
    let p = parse_problem(
        "p01.pddl",
        &std::fs::read_to_string(format!("{base}/p01.pddl")).unwrap(),
    )
    .unwrap();
    let sol = migu_pddl::solve(&d, &p, &Default::default()).unwrap();
    let plan = sol.plan.expect("a plan");
    let v = validate(&d, &p, &plan).unwrap();
    assert!(v.is_ok(), "{v:?}");
}
