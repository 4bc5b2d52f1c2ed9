//! `migu run --llm-url`: the instruction split and the candidates scored by an
//! OpenAI-compatible chat endpoint, here a mock server on a local port.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::Command;
use std::sync::{Arc, Mutex};

/// A server that answers each chat request with `reply(body)` (status, content), and keeps
/// every request it saw (headers and body).
fn serve(
    reply: impl Fn(&serde_json::Value) -> (u16, String) + Send + 'static,
) -> (String, Arc<Mutex<Vec<String>>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/v1", listener.local_addr().unwrap());
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = seen.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let (mut head, mut length) = (String::new(), 0usize);
            loop {
                let mut line = String::new();
                if reader.read_line(&mut line).unwrap_or(0) == 0 || line == "\r\n" {
                    break;
                }
                if let Some(v) = line.to_lowercase().strip_prefix("content-length:") {
                    length = v.trim().parse().unwrap_or(0);
                }
                head.push_str(&line);
            }
            let mut body = vec![0u8; length];
            reader.read_exact(&mut body).unwrap();
            let text = String::from_utf8_lossy(&body).to_string();
            log.lock().unwrap().push(format!("{head}\n{text}"));
            let request: serde_json::Value = serde_json::from_str(&text).unwrap();
            let (status, content) = reply(&request);
            let answer = serde_json::json!({"choices": [{"message": {"role": "assistant", "content": content}}]})
                .to_string();
            let _ = write!(
                stream,
                "HTTP/1.1 {status} OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{answer}",
                answer.len()
            );
        }
    });
    (url, seen)
}

/// The model a test wants: splits "fetch the thing I point at" into one object, and scores
/// the candidate labelled `cup` high for it.
fn model(request: &serde_json::Value) -> (u16, String) {
    let system = request["messages"][0]["content"].as_str().unwrap();
    let user = request["messages"][1]["content"].as_str().unwrap();
    if system.contains("split") {
        let split = serde_json::json!({"relation": "holding", "references": [
            {"phrase": "the thing I point at", "role": "object", "noun": "", "pointed": true}]});
        return (200, split.to_string());
    }
    let u: serde_json::Value = serde_json::from_str(user).unwrap();
    let row: Vec<f64> = u["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| if c["label"] == "cup" { 0.9 } else { 0.1 })
        .collect();
    (
        200,
        format!("```json\n{}\n```", serde_json::json!({"scores": [row]})),
    )
}

/// `migu run` on the cup task with the endpoint at `url` and `extra` arguments.
fn run_with(url: &str, extra: &[&str]) -> std::process::Output {
    let (scene, obs) = task();
    Command::new(env!("CARGO_BIN_EXE_migu"))
        .arg("run")
        .arg(&scene)
        .arg(&obs)
        .args(["--llm-url", url])
        .args(extra)
        .env("MIGU_LLM_API_KEY", "test-key")
        .output()
        .unwrap()
}

fn task() -> (PathBuf, PathBuf) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    (
        root.join("domains/e2e/scenes/tabletop_cup_among.json"),
        root.join("domains/e2e/tabletop_cup_among/r1/observation.json"),
    )
}

#[test]
fn the_model_splits_and_scores_and_the_plan_follows() {
    let (url, seen) = serve(model);
    let (scene, obs) = task();
    let out = Command::new(env!("CARGO_BIN_EXE_migu"))
        .arg("run")
        .arg(&scene)
        .arg(&obs)
        .args([
            "--json",
            "--llm-url",
            &url,
            "--llm-model",
            "mock",
            "--answer",
            "yes",
        ])
        .env("MIGU_LLM_API_KEY", "test-key")
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["language"], "llm:mock");
    let refs = report["grounding"]["references"].as_array().unwrap();
    assert_eq!(refs[0]["reference"]["phrase"], "the thing I point at");
    assert_eq!(report["goal"]["literals"][0], "(holding cup)");
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 2, "one split, one scoring");
    assert!(seen.iter().all(|r| r.contains("Bearer test-key")));
    assert!(seen.iter().all(|r| r.contains("\"model\":\"mock\"")));
}

#[test]
fn a_failing_endpoint_is_an_error_naming_it() {
    let (url, _) = serve(|_| (500, "overloaded".into()));
    let out = run_with(&url, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("language model") && err.contains("HTTP 500"),
        "{err}"
    );
}

#[test]
fn a_split_out_of_shape_is_refused() {
    let (url, _) = serve(|_| {
        (
            200,
            serde_json::json!({"relation": "on", "references": [
            {"phrase": "x", "role": "destination", "noun": "", "pointed": true}]})
            .to_string(),
        )
    });
    let out = run_with(&url, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("should have 2 reference(s)"), "{err}");
}
