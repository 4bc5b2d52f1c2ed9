//! `migu ground`: execute on a clear gesture, ask on an ambiguous one, then use the answer.

use std::process::Command;

fn migu(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// Asserts that the run exited 0, showing its stderr if not.
fn succeeded(o: &std::process::Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn shipped_observation_grounds_to_a_goal() {
    let o = migu(&["ground", "domains/observations/near_here/observation.json"]);
    succeeded(&o);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("decision: execute left spot") && s.contains("goal: (near apple r_g)"),
        "{s}"
    );
}

#[test]
fn ambiguous_gesture_asks_and_the_answer_decides() {
    let dir = tempfile::tempdir().unwrap();
    // Two candidates both cover the pointed spot (overlapping VLM boxes): the gesture
    // cannot tell them apart, the confidences are equal, so asking is worth it.
    let path = migu_grounding::synthetic::two_regions(dir.path()).unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["vlm"]["candidates"][1]["box"] = serde_json::json!([15, 45, 55, 85]);
    std::fs::write(&path, v.to_string()).unwrap();
    let p = path.to_str().unwrap();
    let o = migu(&["ground", p, "--json"]);
    // Not on a terminal and no --answer: the question is printed and the exit code says so.
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let here = &v["references"][1];
    assert_eq!(here["reference"]["phrase"], "here", "{v}");
    assert_eq!(here["decision"]["action"], "ask", "{v}");
    assert_eq!(v["pending"]["question"], "Do you mean the one on the left?");
    assert!(v["goal"].is_null());
    // Compact: a belief per candidate and its best point, no masked pixels.
    assert_eq!(here["candidates"].as_array().unwrap().len(), 2);
    assert!(here.get("spatial").is_none());
    for (answer, label) in [("yes", "left spot"), ("no", "right spot")] {
        let o = migu(&["ground", p, "--answer", answer, "--json"]);
        assert_eq!(o.status.code(), Some(0));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["goal"]["destination"]["label"], label, "{answer}");
        assert_eq!(v["goal"]["literal"], "(near apple r_g)");
        assert_eq!(v["goal"]["relation"], "near");
    }
    // The spatial belief over every masked pixel stays available.
    let o = migu(&["ground", p, "--answer", "yes", "--json", "--spatial"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["references"][1]["spatial"].as_array().unwrap().len() > 100);
}

#[test]
fn bad_observation_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("o.json");
    std::fs::write(&bad, "{\"camera\": {}}").unwrap();
    let o = migu(&["ground", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("o.json: camera"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn noise_parameters_are_options_and_bad_ones_are_refused() {
    let obs = "domains/observations/near_here/observation.json";
    let o = migu(&["ground", obs, "--sigma-u", "0.08", "--alpha-d", "0.05"]);
    succeeded(&o);
    let o = migu(&["ground", obs, "--sigma-u=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("expected a positive, finite number"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_bias_learned_on_a_stream_is_saved_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("set");
    let bias = dir.path().join("bias.json");
    let (set_s, bias_s) = (set.to_str().unwrap(), bias.to_str().unwrap());
    let o = migu(&[
        "ground",
        "generate",
        "--out",
        set_s,
        "--count",
        "12",
        "--seed",
        "2",
        "--side-bias-deg",
        "4",
    ]);
    succeeded(&o);
    let o = migu(&["ground", "bench", set_s, "--stream", "--save-bias", bias_s]);
    succeeded(&o);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("12 tasks by one person"), "{s}");
    let learned: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&bias).unwrap()).unwrap();
    assert!(learned["mean"][0].as_f64().unwrap() > 0.0, "{learned}");
    let obs = set.join("0000/observation.json");
    // The gesture is read with the bias taken out: another direction than without it.
    let direction = |extra: &[&str]| {
        let mut args = vec!["ground", obs.to_str().unwrap(), "--json", "--answer", "yes"];
        args.extend(extra);
        let o = migu(&args);
        succeeded(&o);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["references"][0]["direction"].clone()
    };
    assert!(direction(&[]).is_array());
    assert_ne!(direction(&[]), direction(&["--bias", bias_s]));
    // A file that is not a bias is refused with where it goes wrong.
    let read_as_bias = |text: &str| {
        std::fs::write(&bias, text).unwrap();
        let o = migu(&["ground", obs.to_str().unwrap(), "--bias", bias_s]);
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (code, e) = read_as_bias("{\"mean\": [0.0, 0.0],\n \"covariance\": [[1, 0], [0]]}");
    assert_ne!(code, Some(0));
    assert!(
        e.contains("bias.json") && e.contains("line 2, column"),
        "{e}"
    );
    let (_, e) =
        read_as_bias("{\"mean\": [0.0, 0.0], \"covariance\": [[1, 0], [0, -1]], \"updates\": 0}");
    assert!(e.contains("positive definite"), "{e}");
}
