//! The `migu pddl` commands as a user runs them: exit codes, outputs and messages.

use std::path::PathBuf;
use std::process::{Command, Output};

fn migu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("migu runs")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const D: &str = "domains/classical/courier/domain.pddl";
const P: &str = "domains/classical/courier/p01.pddl";

#[test]
fn demo_runs_without_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("demo.plan");
    let out = migu(&["pddl", "plan", "--out", plan.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("built-in demo"));
    let v = migu(&[
        "pddl",
        "validate",
        "domains/classical/porters/domain.pddl",
        "domains/classical/porters/p02.pddl",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(v.status.code(), Some(0), "{}", text(&v.stdout));
}

#[test]
fn plan_prints_and_writes_a_valid_plan() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("courier.plan");
    let out = migu(&[
        "pddl",
        "plan",
        D,
        P,
        "--search",
        "astar",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let printed = text(&out.stdout);
    assert_eq!(std::fs::read_to_string(&plan).unwrap(), printed);
    assert!(
        printed.ends_with("; cost = 8 (general cost)\n"),
        "{printed}"
    );
    assert!(text(&out.stderr).contains("expansions"));
    let v = migu(&["pddl", "validate", D, P, plan.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0));
    assert_eq!(text(&v.stdout), "valid: 5 steps, cost 8\n");
}

#[test]
fn no_plan_exits_1_with_the_reason() {
    let out = migu(&[
        "pddl",
        "plan",
        "domains/classical/vault/domain.pddl",
        "domains/classical/vault/p01.pddl",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("no plan exists"),
        "{}",
        text(&out.stderr)
    );
    let out = migu(&[
        "pddl",
        "plan",
        "domains/classical/porters/domain.pddl",
        "domains/classical/porters/p02.pddl",
        "--max-expansions",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("expansion limit"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn bad_input_exits_2_with_location_and_leaves_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.pddl");
    std::fs::write(&bad, "(define (problem p) (:domain courier)\n  (:objects x - place)\n  (:init (van-at y))\n  (:goal (van-at x)))").unwrap();
    let plan = dir.path().join("never.plan");
    let out = migu(&[
        "pddl",
        "plan",
        D,
        bad.to_str().unwrap(),
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.starts_with("error: ") && err.contains("bad.pddl:3:18: undefined object `y`"),
        "{err}"
    );
    assert!(!plan.exists());
    let missing = migu(&["pddl", "parse", "no/such/file.pddl"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(text(&missing.stderr).contains("no/such/file.pddl"));
}

#[test]
fn invalid_plan_exits_1_with_the_step() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("bad.plan");
    std::fs::write(&plan, "(drive depot a)\n(unload k1 a)\n").unwrap();
    let out = migu(&["pddl", "validate", D, P, plan.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        text(&out.stdout),
        "invalid: step 2 (line 2): precondition of (unload k1 a) is not satisfied: (loaded k1)\n"
    );
}

#[test]
fn parse_summarises_each_file() {
    let out = migu(&["pddl", "parse", D, P]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    let lines: Vec<&str> = s.lines().collect();
    assert_eq!(lines.len(), 2);
    assert!(lines[0].contains("domain courier: 2 types"), "{s}");
    assert!(
        lines[1].contains("problem detour for domain courier")
            && lines[1].contains("checked against domain courier"),
        "{s}"
    );
    let out = migu(&["pddl", "parse", "pddl/tests/data/tabletop-stream.pddl"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains(
            "stream tabletop-test: 5 streams (1 tests), 1 functions, 1 predicates, 1 rules"
        )
    );
    // Checked against a domain, a stream fact must agree with the domain's arity.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("stream.pddl");
    std::fs::write(&bad, "(define (stream s)\n (:stream g :inputs (?k) :domain (at ?k) :outputs (?p) :certified (loaded ?k ?p)))").unwrap();
    let out = migu(&["pddl", "parse", D, bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("stream.pddl:2:35: wrong arity: predicate `at` takes 2 argument(s), given 1"),
        "{err}"
    );
}

#[test]
fn bench_runs_a_folder_and_writes_json() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("bench.json");
    let out = migu(&[
        "pddl",
        "bench",
        "domains/classical",
        "--time-limit",
        "20",
        "--jobs",
        "2",
        "--out",
        json.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["domains"]["courier"]["solved"], 1);
    assert_eq!(v["domains"]["vault"]["solved"], 0);
    assert_eq!(v["domains"]["porters"]["problems"], 2);
    let problems = v["problems"].as_array().unwrap();
    assert_eq!(problems.len(), 8);
    assert!(
        problems
            .iter()
            .filter(|p| p["domain"] != "vault")
            .all(|p| p["valid"] == true)
    );
    assert!(text(&out.stdout).contains("total: 7 of 8 solved and valid"));
}

#[test]
fn anytime_improves_to_the_optimum_and_is_refused_without_lama() {
    let out = migu(&["pddl", "plan", D, P, "--anytime"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).ends_with("; cost = 8 (general cost)\n"),
        "{}",
        text(&out.stdout)
    );
    let out = migu(&["pddl", "plan", D, P, "--search", "astar", "--anytime"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--anytime") && text(&out.stderr).contains("lama"),
        "{}",
        text(&out.stderr)
    );
}
