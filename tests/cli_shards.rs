//! `migu suite` across machines: `--list`, `--shard`, `--results` (a process and a result
//! file per run, skipped on a rerun) and `migu suite merge` (duplicates, missing runs and
//! mixed provenance refused).

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn migu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Three tabletop scenes, one of them infeasible, in a folder of their own.
fn suite() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).unwrap();
    for s in ["01_pick_place", "03_near", "09_infeasible"] {
        let from = format!(
            "{}/domains/tabletop/scenes/{s}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        std::fs::copy(from, scenes.join(format!("{s}.json"))).unwrap();
    }
    (dir, scenes)
}

/// The run ids of shard `shard` of the suite with `seeds` seeds.
fn shard_ids(scenes: &Path, seeds: &str, shard: &str) -> Vec<String> {
    let args = [
        "suite",
        p(scenes),
        "--seeds",
        seeds,
        "--shard",
        shard,
        "--list",
    ];
    ok(&migu(&args)).lines().map(String::from).collect()
}

/// Runs shard `shard` of the suite with `seeds` seeds into `results`.
fn run_shard(scenes: &Path, seeds: &str, shard: &str, results: &Path) {
    let args = [
        "suite",
        p(scenes),
        "--seeds",
        seeds,
        "--shard",
        shard,
        "--results",
        p(results),
    ];
    ok(&migu(&args));
}

/// The runs of a suite's JSON by id, without their times (which differ run to run).
fn runs(json: &str) -> BTreeMap<String, Value> {
    let v: Value = serde_json::from_str(json).unwrap();
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.as_object_mut().unwrap().remove("seconds");
            (r["id"].as_str().unwrap().to_string(), r)
        })
        .collect()
}

#[test]
fn four_shards_merged_equal_one_run_run_for_run() {
    let (dir, scenes) = suite();
    let listed: Vec<String> = ok(&migu(&["suite", p(&scenes), "--seeds", "3", "--list"]))
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(listed.len(), 9);
    assert!(listed.contains(&"01_pick_place/adaptive/s2".to_string()));
    // The shards split the runs: every run in exactly one.
    let mut shard_of = BTreeMap::new();
    for k in 1..=4 {
        for id in shard_ids(&scenes, "3", &format!("{k}/4")) {
            assert!(
                shard_of.insert(id.clone(), k).is_none(),
                "{id} in two shards"
            );
        }
    }
    assert_eq!(shard_of.len(), 9);
    // A run's shard depends on its id alone: with a fourth seed, no run moves.
    for id in shard_ids(&scenes, "4", "2/4") {
        assert!(shard_of.get(&id).is_none_or(|&k| k == 2), "{id} moved");
    }
    let single = runs(&ok(&migu(&["suite", p(&scenes), "--seeds", "3", "--json"])));
    let results: Vec<PathBuf> = (1..=4).map(|k| dir.path().join(format!("r{k}"))).collect();
    for (k, r) in results.iter().enumerate() {
        run_shard(&scenes, "3", &format!("{}/4", k + 1), r);
    }
    let args: Vec<&str> = ["suite", "merge"]
        .into_iter()
        .chain(results.iter().map(|r| p(r)))
        .chain(["--json"])
        .collect();
    let merged = runs(&ok(&migu(&args)));
    assert_eq!(merged, single, "the same runs, seeds and plans");
    assert!(single.values().any(|r| r["plan"].is_string()));
    // The merge prints the table a single run prints.
    let table: Vec<&str> = ["suite", "merge"]
        .into_iter()
        .chain(results.iter().map(|r| p(r)))
        .collect();
    let text = ok(&migu(&table));
    assert!(text.starts_with("scene ") && text.contains("09_infeasible.json"));

    // A rerun skips runs that have a result: the files are left as they were.
    let file = std::fs::read_dir(&results[0])
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|f| !f.ends_with("manifest.json"));
    let before = file.as_ref().map(|f| std::fs::read_to_string(f).unwrap());
    run_shard(&scenes, "3", "1/4", &results[0]);
    assert_eq!(file.map(|f| std::fs::read_to_string(f).unwrap()), before);
}

#[test]
fn a_merge_refuses_missing_runs_duplicates_and_mixed_provenance() {
    let (dir, scenes) = suite();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run_shard(&scenes, "2", "1/2", &a);
    run_shard(&scenes, "2", "2/2", &b);
    let refused = |args: &[&str], expected: &str| {
        let o = migu(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
    };
    refused(&["suite", "merge", p(&a)], "have no result");
    // A run's file in both folders.
    let any = std::fs::read_dir(&b)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|f| !f.ends_with("manifest.json"))
        .unwrap();
    let copy = a.join(any.file_name().unwrap());
    std::fs::copy(&any, &copy).unwrap();
    refused(&["suite", "merge", p(&a), p(&b)], "duplicate");
    std::fs::remove_file(&copy).unwrap();
    // Another experiment (other seeds) in the same folder, and in a merge.
    refused(
        &[
            "suite",
            p(&scenes),
            "--seeds",
            "3",
            "--shard",
            "1/2",
            "--results",
            p(&a),
        ],
        "another experiment",
    );
    let c = dir.path().join("c");
    ok(&migu(&[
        "suite",
        p(&scenes),
        "--seeds",
        "1",
        "--results",
        p(&c),
    ]));
    refused(&["suite", "merge", p(&a), p(&b), p(&c)], "mixed provenance");
    ok(&migu(&["suite", "merge", p(&a), p(&b)]));
    // Bad shards and run ids are bad input, naming the flag.
    for bad in ["0/4", "5/4", "x", "1/0"] {
        refused(&["suite", p(&scenes), "--shard", bad, "--list"], "M/N");
    }
    refused(
        &["suite", p(&scenes), "--run-id", "nowhere/adaptive/s0"],
        "--run-id",
    );
}

#[test]
fn runs_past_their_limits_are_recorded_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "{}/domains/tabletop/scenes/08_packed.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let ended = |limit: &[&str]| -> Value {
        let r = dir.path().join(limit.join("").replace('-', ""));
        let mut args = vec!["suite", &scene, "--seeds", "1", "--results", p(&r)];
        args.extend(limit);
        let o = migu(&args);
        // The run did not end as the scene declares: exit 1, its record written.
        assert_eq!(
            o.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let file = std::fs::read_dir(&r)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|f| !f.ends_with("manifest.json"))
            .unwrap();
        serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
    };
    // The packed scene takes seconds of CPU: a second's limit ends it.
    let cpu = ended(&["--cpu-limit", "1"]);
    assert!(
        cpu["ended"].as_str().unwrap().starts_with("cpu-limit"),
        "{cpu}"
    );
    assert_eq!(cpu["limits"]["cpu_s"], 1);
    let wall = ended(&["--wall-limit", "0.5"]);
    assert_eq!(wall["ended"], "wall-limit", "{wall}");
    for rec in [&cpu, &wall] {
        assert!(
            rec["result"]["reason"]
                .as_str()
                .unwrap()
                .contains("process ended")
        );
        assert_eq!(rec["result"]["solved"], false);
        for key in ["revision", "program", "settings_hash"] {
            assert!(rec["provenance"][key].is_string());
        }
        assert!(rec["host"].is_string() && rec["started"].is_number());
    }
}

#[test]
fn pddl_bench_shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let bench = format!("{}/domains/classical", env!("CARGO_MANIFEST_DIR"));
    let ids = ok(&migu(&["pddl", "bench", &bench, "--list"]));
    assert!(ids.lines().any(|l| l == "porters/p02.pddl"), "{ids}");
    let problems = |json: &str| -> Vec<Value> {
        let v: Value = serde_json::from_str(json).unwrap();
        v["problems"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let mut r = r.clone();
                r.as_object_mut().unwrap().remove("time_s");
                r
            })
            .collect()
    };
    let single = problems(&ok(&migu(&[
        "pddl",
        "bench",
        &bench,
        "--time-limit",
        "20",
        "--json",
    ])));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (shard, d) in [("1/2", &a), ("2/2", &b)] {
        ok(&migu(&[
            "pddl",
            "bench",
            &bench,
            "--time-limit",
            "20",
            "--shard",
            shard,
            "--results",
            p(d),
        ]));
    }
    let merged = problems(&ok(&migu(&["suite", "merge", p(&a), p(&b), "--json"])));
    assert_eq!(merged, single);
    assert_eq!(merged.len(), ids.lines().count());
}

#[test]
fn motionbenchmaker_shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("mbm.json");
    // Two tiny problems of one joint: free, and a goal beyond the joint's limit (invalid).
    let problems = serde_json::json!({
        "robot": "fetch", "joints": ["shoulder_pan_joint"],
        "problems": {"one": [
            {"start": [0.0], "goals": [[0.3]], "valid": true},
            {"start": [0.1], "goals": [[-0.4]], "valid": true},
            {"start": [0.0], "goals": [[0.5]], "valid": false}
        ]}
    });
    std::fs::write(&file, problems.to_string()).unwrap();
    let rows = |json: &str| -> Vec<Value> {
        let v: Value = serde_json::from_str(json).unwrap();
        let mut rows: Vec<Value> = v["problems"].as_array().unwrap().clone();
        for r in &mut rows {
            r.as_object_mut().unwrap().remove("time_ms");
        }
        rows
    };
    let ids = ok(&migu(&["bench", "mbm", p(&file), "--list"]));
    assert_eq!(ids.lines().collect::<Vec<_>>(), ["one/0", "one/1", "one/2"]);
    let single = rows(&ok(&migu(&["bench", "mbm", p(&file), "--json"])));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (shard, d) in [("1/2", &a), ("2/2", &b)] {
        ok(&migu(&[
            "bench",
            "mbm",
            p(&file),
            "--shard",
            shard,
            "--results",
            p(d),
        ]));
    }
    let mut merged = rows(&ok(&migu(&["suite", "merge", p(&a), p(&b), "--json"])));
    merged.sort_by_key(|r| r["index"].as_u64());
    assert_eq!(
        merged, single,
        "the same problems, outcomes, paths and work"
    );
}

#[test]
fn end_to_end_shards_merge_into_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let tasks = format!(
        "{}/domains/e2e/tabletop_bottles",
        env!("CARGO_MANIFEST_DIR")
    );
    let ids = ok(&migu(&["bench", "e2e", &tasks, "--list"]));
    assert_eq!(ids.lines().collect::<Vec<_>>(), ["r1", "r2", "r3"]);
    let runs = |json: &str| -> (Value, Vec<String>) {
        let v: Value = serde_json::from_str(json).unwrap();
        let mut rs: Vec<String> = v["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                let mut r = r.clone();
                r.as_object_mut().unwrap().remove("seconds");
                r.to_string()
            })
            .collect();
        rs.sort();
        (v["variants"].clone(), rs)
    };
    let single = runs(&ok(&migu(&["bench", "e2e", &tasks, "--json"])));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for (shard, d) in [("1/2", &a), ("2/2", &b)] {
        ok(&migu(&[
            "bench",
            "e2e",
            &tasks,
            "--shard",
            shard,
            "--results",
            p(d),
        ]));
    }
    let merged = runs(&ok(&migu(&["suite", "merge", p(&a), p(&b), "--json"])));
    assert_eq!(merged, single, "the same four-variant table, run for run");
    // Other settings are another experiment.
    let o = migu(&["bench", "e2e", &tasks, "--seed", "1", "--results", p(&a)]);
    assert_eq!(o.status.code(), Some(2));
}
