//! Every subcommand given a missing file, an empty file, a folder instead of a file, garbage,
//! and an output path that cannot be written: the documented exit code (2 for bad input, 4
//! for an output that cannot be written) and a message that names the path. Never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn migu(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(std::process::Stdio::null())
        .env_remove("MIGU_LLM_URL")
        .output()
        .unwrap()
}

/// Valid inputs the commands take, and the broken ones.
struct Files {
    _dir: tempfile::TempDir,
    missing: PathBuf,
    empty: PathBuf,
    folder: PathBuf,
    garbage: PathBuf,
    /// A path whose parent is a file: no one, root included, can write it.
    unwritable: PathBuf,
    mbm: PathBuf,
    plan: PathBuf,
    pddl_dir: PathBuf,
    e2e_dir: PathBuf,
    ground_dir: PathBuf,
}

const SCENE: &str = "domains/tabletop/scenes/01_pick_place.json";
const OBSERVATION: &str = "domains/observations/near_here/observation.json";
const TASK: &str = "domains/e2e/tabletop_bottles/r1";
const DOMAIN: &str = "domains/classical/porters/domain.pddl";
const PROBLEM: &str = "domains/classical/porters/p02.pddl";
const MOTION_SCENE: &str = "domains/scenes/table_box.json";
const GOAL: &str = r#"{"torso_lift_joint": 0.3, "shoulder_pan_joint": 0.2, "shoulder_lift_joint": 0.3, "elbow_flex_joint": 1.2, "wrist_flex_joint": 1.2, "upperarm_roll_joint": 0.0}"#;

fn files() -> Files {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    std::fs::write(p("empty.json"), "").unwrap();
    std::fs::create_dir(p("folder.json")).unwrap();
    std::fs::write(p("garbage.json"), b"\x00\x01{[ not json at all \xff").unwrap();
    std::fs::write(p("a_file"), "").unwrap();
    std::fs::write(
        p("mbm.json"),
        serde_json::json!({
            "robot": "fetch", "joints": ["shoulder_pan_joint"],
            "problems": {"one": [{"start": [0.0], "goals": [[0.3]], "valid": true}]}
        })
        .to_string(),
    )
    .unwrap();
    let plan = p("plan.json");
    let o = migu(&["plan".into(), SCENE.into(), "--out".into(), s(&plan)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let pddl = p("pddl");
    std::fs::create_dir_all(pddl.join("porters")).unwrap();
    for f in [DOMAIN, PROBLEM] {
        let name = Path::new(f).file_name().unwrap();
        std::fs::copy(f, pddl.join("porters").join(name)).unwrap();
    }
    let e2e = p("e2e");
    std::fs::create_dir_all(e2e.join("t")).unwrap();
    for f in ["observation.json", "truth.json", "depth.png", "hold_0.png"] {
        let from = Path::new(TASK).join(f);
        if from.exists() {
            std::fs::copy(&from, e2e.join("t").join(f)).unwrap();
        }
    }
    // The task's scene, where its observation and truth name it.
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(e2e.join("t/truth.json")).unwrap()).unwrap();
    let scene = Path::new(TASK).join(truth["scene"].as_str().unwrap());
    let scene_copy = e2e.join("t").join(truth["scene"].as_str().unwrap());
    std::fs::create_dir_all(scene_copy.parent().unwrap()).unwrap();
    std::fs::copy(&scene, &scene_copy).unwrap();
    let ground = p("ground");
    let o = migu(&[
        "ground".into(),
        "generate".into(),
        "--out".into(),
        s(&ground),
        "--count".into(),
        "2".into(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    Files {
        missing: p("missing.json"),
        empty: p("empty.json"),
        folder: p("folder.json"),
        garbage: p("garbage.json"),
        unwritable: p("a_file").join("out.json"),
        mbm: p("mbm.json"),
        plan,
        pddl_dir: pddl,
        e2e_dir: e2e,
        ground_dir: ground,
        _dir: dir,
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs `args` with `{}` replaced by `path`; the exit code is `code` and stderr names `path`.
fn expect(args: &[&str], path: &Path, code: i32) {
    let args: Vec<String> = args.iter().map(|a| a.replace("{}", &s(path))).collect();
    let o = migu(&args);
    let err = text(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(code),
        "migu {}: expected exit {code}\nstderr: {err}",
        args.join(" ")
    );
    assert!(
        err.contains(&s(path)),
        "migu {}: the message does not name {}\nstderr: {err}",
        args.join(" "),
        s(path)
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// Each command with `{}` where an input file goes.
fn file_inputs(f: &Files) -> Vec<Vec<String>> {
    let plan = s(&f.plan);
    let mut v: Vec<Vec<&str>> = vec![
        vec!["plan", "{}"],
        vec!["check", "{}", &plan],
        vec!["check", SCENE, "{}"],
        vec!["run", "{}", OBSERVATION],
        vec!["run", SCENE, "{}"],
        vec![
            "render",
            "{}",
            "--target",
            "bottle",
            "--out",
            "/tmp/migu-render-unused",
        ],
        vec!["ground", "{}"],
        vec!["view", "{}", "--out", "/tmp/migu-view-unused.html"],
        vec![
            "view",
            &plan,
            "--scene",
            "{}",
            "--out",
            "/tmp/migu-view-unused.html",
        ],
        vec!["pddl", "parse", "{}"],
        vec!["pddl", "plan", "{}", PROBLEM],
        vec!["pddl", "plan", DOMAIN, "{}"],
        vec!["pddl", "validate", "{}", PROBLEM, &plan],
        vec!["pddl", "validate", DOMAIN, "{}", &plan],
        vec!["pddl", "validate", DOMAIN, PROBLEM, "{}"],
        vec!["motion", "plan", "{}", "--group", "arm", "--goal", GOAL],
        vec!["bench", "mbm", "{}"],
        vec!["robots", "info", "{}"],
        vec!["robots", "spheres", "{}"],
        vec!["robots", "info", "fetch", "--config", "{}"],
        vec![
            "robots",
            "bench-irm",
            "fetch",
            "--map",
            "{}",
            "--targets",
            "1",
        ],
    ];
    v.iter_mut()
        .map(|a| a.iter().map(|x| x.to_string()).collect())
        .collect()
}

/// Each command with `{}` where an input folder goes.
fn folder_inputs() -> Vec<Vec<&'static str>> {
    vec![
        vec!["suite", "{}", "--seeds", "1"],
        vec!["suite", "merge", "{}"],
        vec!["pddl", "bench", "{}"],
        vec!["bench", "e2e", "{}"],
        vec!["bench", "base-poses", "{}"],
        vec!["ground", "bench", "{}"],
    ]
}

#[test]
fn missing_empty_folder_and_garbage_inputs_are_bad_input_naming_the_path() {
    let f = files();
    for cmd in file_inputs(&f) {
        let args: Vec<&str> = cmd.iter().map(String::as_str).collect();
        for bad in [&f.missing, &f.empty, &f.folder, &f.garbage] {
            // A robot name that is not a file is looked up among the shipped robots.
            if args[..2] == ["robots", "info"] && args[2] == "{}" && bad == &f.missing {
                continue;
            }
            // An empty IPC plan is a plan of no steps: the validator judges it.
            if args[..2] == ["pddl", "validate"] && args[4] == "{}" && bad == &f.empty {
                continue;
            }
            expect(&args, bad, 2);
        }
    }
    // A folder with nothing of the kind the command reads.
    let nothing = f.folder.join("nothing");
    std::fs::create_dir(&nothing).unwrap();
    for args in folder_inputs() {
        for bad in [&f.missing, &f.empty, &f.garbage, &nothing] {
            expect(&args, bad, 2);
        }
    }
}

#[test]
fn an_output_that_cannot_be_written_exits_4_naming_the_path() {
    let f = files();
    let out = ["--out", "{}"];
    let with = |mut a: Vec<String>| {
        a.extend(out.iter().map(|x| x.to_string()));
        a
    };
    let strings = |a: &[&str]| a.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let cmds: Vec<Vec<String>> = vec![
        with(strings(&["plan", SCENE])),
        with(strings(&["check", SCENE, &s(&f.plan)])),
        with(strings(&[
            "run",
            "domains/e2e/scenes/tabletop_bottles.json",
            &format!("{TASK}/observation.json"),
            "--answer",
            "yes",
            "--answer",
            "yes",
            "--answer",
            "yes",
        ])),
        with(strings(&[
            "ground",
            OBSERVATION,
            "--answer",
            "yes",
            "--answer",
            "yes",
        ])),
        with(strings(&["pddl", "plan", DOMAIN, PROBLEM])),
        with(strings(&[
            "pddl",
            "bench",
            &s(&f.pddl_dir),
            "--time-limit",
            "10",
        ])),
        with(strings(&[
            "motion",
            "plan",
            MOTION_SCENE,
            "--group",
            "arm_with_torso",
            "--goal",
            GOAL,
        ])),
        with(strings(&["bench", "mbm", &s(&f.mbm)])),
        with(strings(&["bench", "base-poses", "domains/mobile/scenes"])),
        with(strings(&[
            "bench",
            "e2e",
            &s(&f.e2e_dir),
            "--time-limit",
            "5",
        ])),
        with(strings(&["ground", "bench", &s(&f.ground_dir)])),
        with(strings(&[
            "suite",
            "domains/tabletop/scenes/01_pick_place.json",
            "--seeds",
            "1",
        ])),
        with(strings(&["robots", "info", "fetch"])),
        with(strings(&["robots", "spheres", "fetch"])),
        with(strings(&["robots", "bench-ik", "fetch", "--targets", "5"])),
        with(strings(&["robots", "bench-irm", "fetch", "--targets", "5"])),
        with(strings(&["robots", "acm", "fetch", "--samples", "10"])),
        with(strings(&["robots", "irm", "fetch", "--samples", "100"])),
        with(strings(&["generate", "shelf-pick", "--count", "1"])),
        with(strings(&["generate", "e2e", "--count", "1"])),
        with(strings(&["ground", "generate", "--count", "1"])),
        with(strings(&["render", SCENE, "--target", "bottle"])),
    ];
    // The pages: `--view`, `--report` and `view --out`.
    let plan = s(&f.plan);
    let pages: Vec<Vec<String>> = vec![
        strings(&["view", &plan, "--out", "{}"]),
        strings(&["plan", SCENE, "--view", "{}"]),
        strings(&["suite", SCENE, "--seeds", "1", "--report", "{}"]),
        strings(&["suite", SCENE, "--seeds", "1", "--results", "{}"]),
        strings(&["pddl", "bench", &s(&f.pddl_dir), "--report", "{}"]),
        strings(&["bench", "mbm", &s(&f.mbm), "--report", "{}"]),
        strings(&[
            "bench",
            "e2e",
            &s(&f.e2e_dir),
            "--time-limit",
            "5",
            "--report",
            "{}",
        ]),
    ];
    for args in cmds.into_iter().chain(pages) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        expect(&args, &f.unwritable, 4);
    }
}

#[test]
fn odd_arguments_are_bad_input_with_the_flag_named() {
    let f = files();
    let mbm = s(&f.mbm);
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["plan", "--time-limit", "inf"], "--time-limit"),
        (vec!["plan", "--time-limit", "1e400"], "--time-limit"),
        (vec!["plan", "--time-limit", "NaN"], "--time-limit"),
        (vec!["plan", "--time-limit", "0"], "--time-limit"),
        (vec!["plan", "--time-limit=-1"], "--time-limit"),
        (vec!["plan", "--seed=-3"], "--seed"),
        (vec!["plan", "--algorithm", "greedy"], "--algorithm"),
        (
            vec!["suite", "domains/tabletop/scenes", "--jobs", "0"],
            "--jobs",
        ),
        (
            vec!["suite", "domains/tabletop/scenes", "--seeds", "0"],
            "--seeds",
        ),
        (
            vec!["bench", "mbm", &mbm, "--time-limit=-1"],
            "--time-limit",
        ),
        (vec!["bench", "e2e", "domains/e2e", "--jobs", "0"], "--jobs"),
        (
            vec!["pddl", "bench", "domains/classical", "--jobs", "0"],
            "--jobs",
        ),
        (
            vec!["pddl", "plan", DOMAIN, PROBLEM, "--time-limit", "inf"],
            "--time-limit",
        ),
        (
            vec![
                "motion",
                "plan",
                SCENE,
                "--group",
                "arm",
                "--goal",
                "{",
                "--time-limit",
                "5",
            ],
            "--goal",
        ),
        (
            vec!["run", SCENE, OBSERVATION, "--time-limit=-inf"],
            "--time-limit",
        ),
        (vec!["ground", OBSERVATION, "--sigma-u", "inf"], "--sigma-u"),
        (
            vec![
                "motion",
                "plan",
                MOTION_SCENE,
                "--group",
                "arm",
                "--goal",
                r#"{"shoulder_pan_joint": 9}"#,
            ],
            "--goal",
        ),
        (
            vec![
                "render",
                SCENE,
                "--target",
                "bottle",
                "--out",
                "/tmp/x",
                "--informativeness",
                "2",
            ],
            "--informativeness",
        ),
        (
            vec![
                "generate",
                "e2e",
                "--out",
                "/tmp/x",
                "--landmark-noise-px",
                "-1",
            ],
            "--landmark-noise-px",
        ),
        (
            vec![
                "ground",
                "generate",
                "--out",
                "/tmp/x",
                "--side-bias-deg",
                "90",
            ],
            "--side-bias-deg",
        ),
        (
            vec!["robots", "bench-ik", "fetch", "--targets", "0"],
            "--targets",
        ),
    ];
    for (args, flag) in cases {
        let o = migu(&args.iter().map(|a| a.to_string()).collect::<Vec<_>>());
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "migu {}: {err}", args.join(" "));
        assert!(err.contains(flag), "migu {}: {err}", args.join(" "));
    }
}

#[test]
fn every_help_states_the_exit_codes() {
    for cmd in [
        vec!["--help"],
        vec!["plan", "--help"],
        vec!["pddl", "plan", "--help"],
        vec!["robots", "ik", "--help"],
        vec!["bench", "e2e", "--help"],
    ] {
        let o = migu(&cmd.iter().map(|a| a.to_string()).collect::<Vec<_>>());
        let out = text(&o.stdout);
        assert_eq!(o.status.code(), Some(0));
        assert!(
            out.contains("Exit codes") && out.contains("4  an output could not be written"),
            "{cmd:?}: {out}"
        );
    }
}
