//! An OpenAI-compatible chat endpoint (a llama.cpp or vLLM server, or any such API) for the
//! paper's language-model steps: splitting an instruction into its references, and scoring
//! each candidate for each reference as the VLM would. Off unless configured; the key comes
//! from the environment only.

use super::errors::{E2eError, Result};
use migu_grounding::instruction::{Instruction, Reference, Relation, Role};
use migu_grounding::observation::Observation;
use serde_json::{Value, json};

/// Where the model is and which one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LlmConfig {
    /// Base URL of the API, such as `http://127.0.0.1:8080/v1` (`/chat/completions` is added).
    pub url: String,
    /// The model name the server expects.
    pub model: String,
    /// A bearer token (`MIGU_LLM_API_KEY`), for hosted APIs.
    pub api_key: Option<String>,
    /// Seconds to wait for an answer.
    pub timeout_s: u64,
}

impl LlmConfig {
    /// The endpoint given, else `MIGU_LLM_URL` (and `MIGU_LLM_MODEL`, `MIGU_LLM_API_KEY`);
    /// `None` when neither is set.
    pub fn from_args_or_env(url: Option<&str>, model: Option<&str>) -> Option<LlmConfig> {
        let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        let url = url.map(str::to_string).or_else(|| env("MIGU_LLM_URL"))?;
        Some(LlmConfig {
            url,
            model: model
                .map(str::to_string)
                .or_else(|| env("MIGU_LLM_MODEL"))
                .unwrap_or_else(|| "default".into()),
            api_key: env("MIGU_LLM_API_KEY"),
            timeout_s: 60,
        })
    }
}

fn llm(m: impl Into<String>) -> E2eError {
    E2eError::Llm(m.into())
}

/// One chat turn whose answer must be a JSON object: the parsed object.
pub fn chat_json(cfg: &LlmConfig, system: &str, user: &str) -> Result<Value> {
    let url = format!("{}/chat/completions", cfg.url.trim_end_matches('/'));
    let body = json!({
        "model": cfg.model,
        "temperature": 0,
        "seed": 0,
        "response_format": {"type": "json_object"},
        "messages": [{"role": "system", "content": system}, {"role": "user", "content": user}],
    });
    let mut req = minreq::post(&url)
        .with_header("Content-Type", "application/json")
        .with_body(body.to_string())
        .with_timeout(cfg.timeout_s);
    if let Some(key) = &cfg.api_key {
        req = req.with_header("Authorization", format!("Bearer {key}"));
    }
    let resp = req.send().map_err(|e| llm(format!("{url}: {e}")))?;
    let text = resp.as_str().map_err(|e| llm(format!("{url}: {e}")))?;
    if !(200..300).contains(&resp.status_code) {
        return Err(llm(format!("{url}: HTTP {}: {text}", resp.status_code)));
    }
    let v: Value = serde_json::from_str(text).map_err(|e| llm(format!("{url}: not JSON: {e}")))?;
    let content = v["choices"][0]["message"]["content"]
        .as_str()
        .ok_or_else(|| llm(format!("{url}: no choices[0].message.content in {v}")))?;
    // Some servers wrap the object in a Markdown fence.
    let inner = content
        .trim()
        .trim_start_matches("```json")
        .trim_start_matches("```")
        .trim_end_matches("```");
    serde_json::from_str(inner).map_err(|e| {
        llm(format!(
            "the model's answer is not a JSON object ({e}): {content}"
        ))
    })
}

const SPLIT: &str = "You split a spoken instruction to a robot into the things it refers to. \
Answer with a JSON object {\"relation\": \"holding\" | \"on\" | \"near\", \"references\": \
[{\"phrase\": words of the instruction, \"role\": \"object\" | \"destination\", \"noun\": the \
content words (category, colour) or \"\", \"pointed\": true if the phrase is deictic (this, \
that, here, there)}]}. One reference (role object) when the object is to be picked up and \
held; two (the object first, then the destination) when it is to be put somewhere.";

/// The instruction's references, as the model splits them; checked for the shape
/// [`migu_grounding::instruction::parse`] gives.
pub fn split(cfg: &LlmConfig, instruction: &str) -> Result<Instruction> {
    let v = chat_json(cfg, SPLIT, instruction)?;
    let bad = |m: &str| llm(format!("the model's split {m}: {v}"));
    let relation: Relation = serde_json::from_value(v["relation"].clone())
        .map_err(|_| bad("has no relation holding, on or near"))?;
    let references: Vec<Reference> = serde_json::from_value(v["references"].clone())
        .map_err(|e| bad(&format!("has malformed references ({e})")))?;
    let expected = if relation == Relation::Holding { 1 } else { 2 };
    if references.len() != expected || references[0].role != Role::Object {
        return Err(bad(&format!(
            "should have {expected} reference(s), the object's first"
        )));
    }
    if expected == 2 && references[1].role != Role::Destination {
        return Err(bad("should have the destination second"));
    }
    Ok(Instruction {
        relation,
        relation_stated: true,
        references,
    })
}

const SCORE: &str = "You score how well candidates seen by a robot's camera match phrases of an \
instruction. Answer with a JSON object {\"scores\": [[one number in [0, 1] per candidate, in \
order] per phrase, in order]}.";

/// The model's confidence of every candidate for every reference, written into the
/// observation's `confidences` (the VLM step, from the candidates' labels and attributes).
pub fn score(cfg: &LlmConfig, instruction: &Instruction, obs: &mut Observation) -> Result<()> {
    let cands: Vec<Value> = obs
        .vlm
        .candidates
        .iter()
        .enumerate()
        .map(|(i, c)| json!({"index": i, "label": c.label, "kind": c.kind, "attributes": c.attributes}))
        .collect();
    let phrases: Vec<&str> = instruction
        .references
        .iter()
        .map(|r| r.phrase.as_str())
        .collect();
    let user = json!({"instruction": obs.instruction, "phrases": phrases, "candidates": cands});
    let v = chat_json(cfg, SCORE, &user.to_string())?;
    let scores: Vec<Vec<f64>> = serde_json::from_value(v["scores"].clone())
        .map_err(|e| llm(format!("the model's scores are malformed ({e}): {v}")))?;
    let n = obs.vlm.candidates.len();
    if scores.len() != phrases.len()
        || scores
            .iter()
            .any(|s| s.len() != n || s.iter().any(|x| !(0.0..=1.0).contains(x)))
    {
        return Err(llm(format!(
            "expected {} rows of {n} scores in [0, 1], got {v}",
            phrases.len()
        )));
    }
    for (i, c) in obs.vlm.candidates.iter_mut().enumerate() {
        c.confidences = Some(scores.iter().map(|row| row[i]).collect());
    }
    Ok(())
}
