//! An end-to-end task: a scene, an observation of a person instructing the robot in it,
//! and the true goal: the literals a plan must achieve and the scene id each reference of
//! the instruction means (which is how a simulated person answers questions truthfully).

use super::errors::{E2eError, Result};
use migu_grounding::decision::Query;
use migu_grounding::observation::Observation;
use migu_grounding::pipeline::Answerer;
use migu_tamp::scene::GoalPoint;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The true goal of a task (`truth.json` beside the observation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    /// The scene file, relative to the task folder.
    pub scene: PathBuf,
    /// Literals the final state must satisfy, such as `(on cup left)`.
    pub goal: Vec<String>,
    /// Points the literals name.
    #[serde(default)]
    pub points: BTreeMap<String, GoalPoint>,
    /// The scene id each reference of the instruction means, in order.
    pub references: Vec<String>,
    /// What the task tests (`semantic/pick`, `geometric/region`, ...), for tables by kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// The gesture as the person made it, one per pointing hold (rendered tasks): for
    /// measuring how well a pipeline reads the finger, apart from how well the person aims.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gestures: Vec<TrueGesture>,
}

/// One pointing hold as made: the eye, the index finger's base and tip (world frame, m).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrueGesture {
    /// The dominant eye.
    pub eye: [f64; 3],
    /// The index finger's base (MCP joint).
    pub finger_base: [f64; 3],
    /// The fingertip.
    pub fingertip: [f64; 3],
}

/// A task as found on disk.
#[derive(Debug, Clone)]
pub struct Task {
    /// Its folder.
    pub dir: PathBuf,
    /// The scene file.
    pub scene: PathBuf,
    /// The observation file.
    pub observation: PathBuf,
    /// The true goal.
    pub truth: Truth,
}

impl Task {
    /// Reads the task in `dir` (`observation.json` and `truth.json`).
    pub fn load(dir: &Path) -> Result<Task> {
        let path = dir.join("truth.json");
        let text = std::fs::read_to_string(&path).map_err(|e| E2eError::Task {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let de = &mut serde_json::Deserializer::from_str(&text);
        let truth: Truth = serde_path_to_error::deserialize(de).map_err(|e| E2eError::Task {
            path: path.display().to_string(),
            message: format!("{}: {}", e.path(), e.inner()),
        })?;
        if truth.references.is_empty() {
            return Err(E2eError::Task {
                path: path.display().to_string(),
                message: "references: expected the id of at least one reference".into(),
            });
        }
        Ok(Task {
            scene: dir.join(&truth.scene),
            observation: dir.join("observation.json"),
            dir: dir.to_path_buf(),
            truth,
        })
    }

    /// Every task below `dir` (folders holding `observation.json` and `truth.json`), in
    /// path order.
    pub fn find(dir: &Path) -> Result<Vec<Task>> {
        let mut out = Vec::new();
        collect(dir, &mut out).map_err(|e| E2eError::Task {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
        out.sort();
        if out.is_empty() {
            return Err(E2eError::Task {
                path: dir.display().to_string(),
                message: "no tasks (folders with observation.json and truth.json)".into(),
            });
        }
        out.iter().map(|d| Task::load(d)).collect()
    }
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    if dir.join("truth.json").is_file() && dir.join("observation.json").is_file() {
        out.push(dir.to_path_buf());
    }
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.is_dir() {
            collect(&p, out)?;
        }
    }
    Ok(())
}

/// A person who answers every question truthfully: yes when the candidate they mean for
/// the reference asked about has the attribute value asked.
pub struct TruthfulAnswers<'a> {
    observation: &'a Observation,
    truth: &'a Truth,
}

impl<'a> TruthfulAnswers<'a> {
    /// The person meaning `truth`'s references in `observation`.
    pub fn new(observation: &'a Observation, truth: &'a Truth) -> Self {
        TruthfulAnswers { observation, truth }
    }
}

impl Answerer for TruthfulAnswers<'_> {
    fn answer(&mut self, reference: usize, q: &Query) -> Option<bool> {
        let meant = self.truth.references.get(reference)?;
        let c = self.observation.vlm.candidates.iter().find(|c| {
            c.id.as_deref()
                .is_some_and(|id| id.eq_ignore_ascii_case(meant))
        });
        Some(c.is_some_and(|c| c.attributes.get(&q.attribute) == Some(&q.value)))
    }
}
