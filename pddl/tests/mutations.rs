//! No input panics: valid files mutated by truncation, token swaps, deletions, duplications
//! and random bytes are either refused with a located error or parsed, checked, grounded
//! and searched (with a small expansion limit) without panicking.

use migu_pddl::source::Source;
use migu_pddl::{SearchConfig, parse_domain, parse_file, parse_problem, solve};
use proptest::prelude::*;

const FILES: &[(&str, &str)] = &[
    (
        include_str!("../../domains/classical/switchboard/domain.pddl"),
        include_str!("../../domains/classical/switchboard/p01.pddl"),
    ),
    (
        include_str!("../../domains/classical/irrigation/domain.pddl"),
        include_str!("../../domains/classical/irrigation/p01.pddl"),
    ),
    (
        include_str!("../../domains/classical/courier/domain.pddl"),
        include_str!("../../domains/classical/courier/p01.pddl"),
    ),
    (
        include_str!("../../domains/classical/stacks/domain.pddl"),
        include_str!("../../domains/classical/stacks/p01.pddl"),
    ),
];

const STREAMS: &str = include_str!("data/tabletop-stream.pddl");

#[derive(Debug, Clone)]
enum Mutation {
    Truncate(usize),
    SwapTokens(usize, usize),
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, Vec<u8>),
    Replace(usize, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapTokens(a, b)),
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0usize..80).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(a, b)| Mutation::Insert(a, b)),
        (
            any::<usize>(),
            prop::sample::select(b"()?-:; \n=aZ0".to_vec())
        )
            .prop_map(|(a, c)| Mutation::Replace(a, c)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let bytes = text.as_bytes();
    let n = bytes.len().max(1);
    let out: Vec<u8> = match m {
        Mutation::Truncate(i) => bytes[..i % n].to_vec(),
        Mutation::SwapTokens(a, b) => {
            let mut toks: Vec<&str> = text
                .split_inclusive(|c: char| c.is_whitespace() || c == '(' || c == ')')
                .collect();
            if toks.len() > 1 {
                let (i, j) = (a % toks.len(), b % toks.len());
                toks.swap(i, j);
            }
            toks.concat().into_bytes()
        }
        Mutation::Delete(i, len) => {
            let s = i % n;
            let e = (s + len).min(bytes.len());
            [&bytes[..s], &bytes[e..]].concat()
        }
        Mutation::Duplicate(i, len) => {
            let s = i % n;
            let e = (s + len).min(bytes.len());
            [&bytes[..e], &bytes[s..e], &bytes[e..]].concat()
        }
        Mutation::Insert(i, junk) => {
            let s = i % n;
            [
                &bytes[..s.min(bytes.len())],
                junk,
                &bytes[s.min(bytes.len())..],
            ]
            .concat()
        }
        Mutation::Replace(i, c) => {
            let mut v = bytes.to_vec();
            if !v.is_empty() {
                v[i % n] = *c;
            }
            v
        }
    };
    String::from_utf8_lossy(&out).into_owned()
}

/// Parses, and where that works grounds and searches; returns whether an error was reported.
fn exercise(domain: &str, problem: &str) -> bool {
    let cfg = SearchConfig {
        max_expansions: Some(200),
        ..SearchConfig::default()
    };
    match (
        parse_domain("d.pddl", domain),
        parse_problem("p.pddl", problem),
    ) {
        (Ok(d), Ok(p)) => match solve(&d, &p, &cfg) {
            Ok(sol) => {
                if let Some(plan) = &sol.plan {
                    // Every plan found, even for a mutated task, must validate.
                    let v =
                        migu_pddl::validate::validate(&d, &p, plan).expect("the task was accepted");
                    assert!(v.is_ok(), "invalid plan for a mutated task: {v:?}");
                }
                false
            }
            Err(e) => located(&e),
        },
        (Err(e), _) | (_, Err(e)) => located(&e),
    }
}

fn located(e: &migu_pddl::PddlError) -> bool {
    let s = e.to_string();
    assert!(!s.is_empty());
    if let migu_pddl::PddlError::Syntax { line, column, .. }
    | migu_pddl::PddlError::Unsupported { line, column, .. } = e
    {
        assert!(*line >= 1 && *column >= 1, "{s}");
    }
    true
}

proptest! {
    // A fixed seed: the same cases on every run, as CI needs (a random one found the
    // shadowed quantifier of `the_validator_reads_a_quantifier_that_shadows_the_head` once).
    #![proptest_config(ProptestConfig {
        cases: 4000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_223),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_domains_never_panic(which in 0..FILES.len(), m in mutation()) {
        let (d, p) = FILES[which];
        exercise(&apply(d, &m), p);
    }

    #[test]
    fn mutated_problems_never_panic(which in 0..FILES.len(), m in mutation(), m2 in mutation()) {
        let (d, p) = FILES[which];
        exercise(d, &apply(&apply(p, &m), &m2));
    }

    #[test]
    fn mutated_stream_files_never_panic(m in mutation(), m2 in mutation()) {
        let text = apply(&apply(STREAMS, &m), &m2);
        if let Err(e) = parse_file(Source::new("s.pddl", text)) {
            located(&e);
        }
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let _ = parse_file(Source::new("r.pddl", text));
    }
}

#[test]
fn unmutated_inputs_are_accepted() {
    for (d, p) in FILES {
        assert!(!exercise(d, p));
    }
    assert!(parse_file(Source::new("s.pddl", STREAMS)).is_ok());
}
