//! Problems in the TAMP benchmark's format (Lagriffoul et al. 2018), this project's own
//! (`domains/tmp_benchmark/make_problems.py`): read as published, planned, and re-checked
//! against the benchmark's own PDDL model in its own actions; broken files refused with
//! the file, line and column.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

const STACK: &str = "domains/tmp_benchmark/stack/stack_xml/stack2.xml";
const RINGS: &str = "domains/tmp_benchmark/rings/rings_xml/rings2.xml";

fn migu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap()
}

/// A JSON array of strings.
fn strings(v: &Value) -> Vec<&str> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap())
        .collect()
}

fn planned(xml: &str, seed: &str) -> Value {
    let out = migu(&["plan", xml, "--json", "--seed", seed, "--time-limit", "120"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_stacking_problem_is_planned_and_checked_in_the_benchmarks_own_actions() {
    let v = planned(STACK, "0");
    assert_eq!(v["status"], "planned");
    assert_eq!(v["domain"], "tabletop");
    let b = &v["benchmark"];
    assert_eq!(b["valid"], true, "{b}");
    // b starts on the tray and must end on a: picked from the tray, stacked on a.
    let plan = strings(&b["plan"]);
    assert_eq!(plan, ["(pickup b green-tray)", "(stack b a)"], "{b}");
    assert_eq!(b["names"]["a"], "block_a");
    assert_eq!(b["names"]["green-tray"], "green_tray");
    let init = strings(&b["init"]);
    for fact in [
        "(on-surface a table)",
        "(on-surface b green-tray)",
        "(clear a)",
        "(arm-empty)",
    ] {
        assert!(init.contains(&fact), "{init:?}");
    }
    // The types the domain uses undeclared are reported, not refused.
    let warnings = b["warnings"].to_string();
    assert!(
        warnings.contains("type `objs` is used without a `:types` declaration"),
        "{warnings}"
    );
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    let a = planned(STACK, "3");
    let b = planned(STACK, "3");
    assert_eq!(a["steps"], b["steps"]);
}

#[test]
fn rings_on_pegs_are_moved_by_hanois_own_rule() {
    let v = planned(RINGS, "0");
    let b = &v["benchmark"];
    assert_eq!(b["valid"], true, "{b}");
    let plan = strings(&b["plan"]);
    // Two discs from peg1 to peg3, the small one never under the large: three moves.
    assert_eq!(plan.len(), 3, "{plan:?}");
    assert!(plan.iter().all(|s| s.starts_with("(move ")), "{plan:?}");
    assert_eq!(
        plan,
        [
            "(move d1 d2 peg2)",
            "(move d2 peg1 peg3)",
            "(move d1 peg2 d2)"
        ]
    );
    // Each place of the plan in the scene's own actions: a disc on a peg or on the other.
    let steps = v["steps"].as_array().unwrap();
    assert!(steps.iter().any(|s| s["action"] == "place"));
}

#[test]
fn a_suite_takes_benchmark_scenes_and_counts_their_actions() {
    let out = migu(&[
        "suite",
        STACK,
        "--seeds",
        "2",
        "--json",
        "--time-limit",
        "60",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = &v["scenes"][0];
    assert_eq!(row["solved"], 2);
    assert_eq!(row["recheck_failures"], 0);
    assert_eq!(row["median_actions"], 2.0);
}

/// Copies the stacking problem into a folder, with `edit` applied to its XML.
fn broken(edit: impl Fn(&str) -> String) -> (tempfile::TempDir, std::path::PathBuf) {
    copied("stack", "stack2.xml", edit)
}

/// Copies one of the project's benchmark problems (`domains/tmp_benchmark/<problem>`) into a
/// folder, with `edit` applied to its XML `xml`.
fn copied(
    problem: &str,
    xml: &str,
    edit: impl Fn(&str) -> String,
) -> (tempfile::TempDir, std::path::PathBuf) {
    fn copy_tree(from: &Path, to: &Path) {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                copy_tree(&e.path(), &to.join(e.file_name()));
            } else {
                std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
            }
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("domains/tmp_benchmark")
        .join(problem);
    copy_tree(&root, dir.path());
    let path = dir.path().join(format!("{problem}_xml")).join(xml);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, edit(&text)).unwrap();
    (dir, path)
}

fn refused(path: &Path) -> String {
    let out = migu(&["plan", path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn broken_benchmark_files_are_refused_with_where_and_why() {
    // A pose that is not a rotation.
    let (_d, p) = broken(|x| {
        x.replacen(
            "<pose>1.000 -0.000 0.000 0.750",
            "<pose>2.000 -0.000 0.000 0.750",
            1,
        )
    });
    let e = refused(&p);
    assert!(
        e.contains("stack2.xml:") && e.contains("expected a rotation in <pose>"),
        "{e}"
    );
    // Eleven numbers where twelve belong.
    let (_d, p) = broken(|x| {
        x.replacen(
            "0.000 0.000 1.000 0.000</pose>",
            "0.000 0.000 1.000</pose>",
            1,
        )
    });
    assert!(
        std::fs::read_to_string(&p)
            .unwrap()
            .contains("1.000</pose>")
    );
    let e = refused(&p);
    assert!(e.contains("expected 12 numbers in <pose>, found 11"), "{e}");
    // A mesh that is not there.
    let (_d, p) = broken(|x| x.replacen("<geom>tray.obj</geom>", "<geom>plate.obj</geom>", 1));
    let e = refused(&p);
    assert!(
        e.contains("the mesh `plate.obj` of `green_tray` is in none of"),
        "{e}"
    );
    // Not XML at all, and cut short.
    let (_d, p) = broken(|x| x[..x.len() / 2].to_string());
    let e = refused(&p);
    assert!(e.contains("stack2.xml:"), "{e}");
    // A benchmark flag given with a scene that is not a benchmark problem.
    let out = migu(&[
        "plan",
        "domains/tabletop/scenes/01_pick_place.json",
        "--name",
        "a=b",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("--name: applies to a TAMP-benchmark scene"),
        "{e}"
    );
    // A stable pose the planner cannot take (lying on its side).
    let (_d, p) = broken(|x| {
        x.replacen(
            "<sop><template>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0</template>",
            "<sop><template>1.0 0.0 0.0 0.0 0.0 -1.0 0.0 1.0 0.0</template>",
            1,
        )
    });
    let e = refused(&p);
    assert!(e.contains("stable pose other than upright"), "{e}");
}

#[test]
fn two_objects_put_in_one_place_are_separated_with_a_warning() {
    // block_a given block_b's pose, on the tray: the published clutter problem has two such.
    let (_d, p) = broken(|x| {
        let b = "1.000 -0.000 0.000 0.650 0.000 1.000 0.000 0.250 0.000 0.000 1.000 0.726";
        x.replacen(
            "1.000 -0.000 0.000 0.650 0.000 1.000 0.000 -0.150 0.000 0.000 1.000 0.722",
            b,
            1,
        )
    });
    let out = migu(&["plan", p.to_str().unwrap(), "--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("`b` stands where `a` stands at the start; moved"),
        "{stderr}"
    );
    assert!(
        stderr.contains("on `green-tray` to the nearest free spot"),
        "{stderr}"
    );
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

#[test]
fn a_published_tower_standing_a_little_high_at_every_level_is_settled_level_by_level() {
    // block_a 7 mm over the table, block_b 17 mm over where the file puts a's top: within
    // the 20 mm snap distance of the file's own pose for a, 23 mm over a once a is settled.
    let (_d, p) = broken(|x| {
        x.replacen(
            "1.000 -0.000 0.000 0.650 0.000 1.000 0.000 0.250 0.000 0.000 1.000 0.726",
            "1.000 -0.000 0.000 0.650 0.000 1.000 0.000 -0.150 0.000 0.000 1.000 0.794",
            1,
        )
        .replacen(
            "1.000 -0.000 0.000 0.650 0.000 1.000 0.000 -0.150 0.000 0.000 1.000 0.722",
            "1.000 -0.000 0.000 0.650 0.000 1.000 0.000 -0.150 0.000 0.000 1.000 0.727",
            1,
        )
    });
    let out = migu(&["plan", p.to_str().unwrap(), "--json"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("rests on nothing"), "{stderr}");
    assert!(
        stderr.contains("`block_b` put on its support `block_a`, moved 22.0 mm"),
        "{stderr}"
    );
    assert!(stderr.contains("the geometry gives (on b a)"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

#[test]
fn a_benchmark_problem_is_found_from_a_relative_path_in_its_own_folder_or_its_xmls() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("domains/tmp_benchmark/stack");
    for (dir, xml) in [
        (root.clone(), "stack_xml/stack2.xml"),
        (root.join("stack_xml"), "stack2.xml"),
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_migu"))
            .args(["plan", xml, "--json", "--time-limit", "120"])
            .current_dir(&dir)
            .stdin(std::process::Stdio::null())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(0),
            "from {}: {stderr}",
            dir.display()
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["benchmark"]["valid"], true, "{v}");
    }
}

#[test]
fn the_base_can_be_placed_for_fetch_and_a_bad_pose_is_refused() {
    let out = migu(&[
        "plan",
        STACK,
        "--json",
        "--base",
        "-0.05,0.02,10",
        "--time-limit",
        "120",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let placement = v["benchmark"]["placement"].as_str().unwrap();
    assert!(
        placement.contains("x -0.050, y 0.020, heading 10.0° (as given)"),
        "{placement}"
    );
    assert_eq!(v["benchmark"]["valid"], true, "{v}");
    for bad in ["1,2", "1,2,x", "1,2,inf"] {
        let out = migu(&["plan", STACK, "--base", bad]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        assert!(stderr.contains("expected X,Y,HEADING"), "{stderr}");
    }
    let out = migu(&["plan", "--base", "1,2,3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--base"));
}

#[test]
fn a_published_base_from_which_fetch_misses_a_place_is_moved_to_one_that_reaches_them_all() {
    // The published robot faces away from the pegs: within the arm's length of them, but
    // Fetch's shoulder turns a quarter turn either way, so no grasp is reached.
    let (_d, p) = copied("rings", "rings2.xml", |x| {
        x.replace(
            "<basepose>1.000 -0.000 0.000 0.000 0.000 1.000 0.000",
            "<basepose>-1.000 0.000 0.000 0.000 0.000 -1.000 0.000",
        )
    });
    let v = planned(p.to_str().unwrap(), "0");
    assert_eq!(
        v["domain"], "tabletop",
        "the base stays fixed where it was put"
    );
    let b = &v["benchmark"];
    assert_eq!(b["valid"], true, "{b}");
    assert_eq!(strings(&b["plan"]).len(), 3, "{b}");
    let placement = b["placement"].as_str().unwrap();
    assert!(
        placement.contains("chosen: from the benchmark's base pose")
            && placement.contains("heading -180.0°")
            && placement.contains("Fetch's arm misses"),
        "{placement}"
    );
    // Where it stands faces the pegs (at x 0.62): a heading within a quarter turn of +x.
    let heading: f64 = placement
        .strip_prefix("Fetch's base at x ")
        .and_then(|r| r.split("heading ").nth(1))
        .and_then(|r| r.split('°').next())
        .and_then(|h| h.parse().ok())
        .unwrap_or_else(|| panic!("{placement}"));
    assert!(heading.abs() < 90.0, "{placement}");
    let warnings = b["warnings"].to_string();
    assert!(
        warnings.contains("the base stands at x") && warnings.contains("`--base` to choose"),
        "{warnings}"
    );
}

#[test]
fn pegs_too_close_for_two_discs_side_by_side_are_proved_to_have_no_plan() {
    // The outer pegs moved in to 7 cm from the middle one: the two discs (radii 4 and 5
    // cm) overlap on neighbouring pegs, and every two-disc Hanoi plan stands them so.
    let (_d, p) = copied("rings", "rings2.xml", |x| {
        x.replace("0.000 1.000 0.000 0.200", "0.000 1.000 0.000 0.070")
            .replace("0.000 1.000 0.000 -0.200", "0.000 1.000 0.000 -0.070")
    });
    let out = migu(&["plan", p.to_str().unwrap(), "--seed", "0", "--json"]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "no_plan", "{v}");
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.starts_with("no plan exists")
            && reason.contains("`d2` on `peg1` and `d1` on `peg2` overlap by at least"),
        "{reason}"
    );
    // Neighbouring pegs only: the outer two stand 14 cm apart, room for both.
    assert!(!reason.contains("on `peg3` and `d1` on `peg1`"), "{reason}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the staging plan never has both there"),
        "{stderr}"
    );
}
