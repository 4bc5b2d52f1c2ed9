//! The observation file: camera, depth, hand landmark frames, eye, instruction and the
//! VLM's candidates, with files (depth, masks) beside it.

use crate::boxes::BoxConvention;
use crate::errors::{GroundingError, Result};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Pinhole intrinsics and the camera's pose in the world (optical frame: z forward,
/// x right, y down).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Focal length x (px).
    pub fx: f64,
    /// Focal length y (px).
    pub fy: f64,
    /// Principal point x (px).
    pub cx: f64,
    /// Principal point y (px).
    pub cy: f64,
    /// Image width (px).
    pub width: usize,
    /// Image height (px).
    pub height: usize,
    /// Camera position in the world (the camera's own frame is the world without one).
    #[serde(default)]
    pub xyz: Option<[f64; 3]>,
    /// Camera orientation in the world `[x, y, z, w]` (identity without one).
    #[serde(default)]
    pub quaternion: Option<[f64; 4]>,
    /// A camera of the planning scene whose pose this is, instead of `xyz` and `quaternion`
    /// (the program that joins grounding and planning fills the pose in).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene_camera: Option<String>,
}

impl Camera {
    /// The world's vertical: `+z` of a posed camera's world, else the image's up (`-y` of
    /// the camera's own frame, vertical for a level camera).
    pub fn up(&self) -> nalgebra::Vector3<f64> {
        if self.xyz.is_some() || self.quaternion.is_some() {
            nalgebra::Vector3::z()
        } else {
            -nalgebra::Vector3::y()
        }
    }

    /// Camera-to-world transform.
    pub fn pose(&self) -> Isometry3<f64> {
        let [x, y, z, w] = self.quaternion.unwrap_or([0.0, 0.0, 0.0, 1.0]);
        Isometry3::from_parts(
            Translation3::from(self.xyz.unwrap_or_default()),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        )
    }

    /// The world point seen at pixel `(u, v)` at depth `z` (m, along the optical axis).
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        self.back_project_from(&self.pose(), u, v, z)
    }

    /// As [`back_project`](Self::back_project), with the camera pose computed once by the caller.
    #[inline]
    pub fn back_project_from(&self, pose: &Isometry3<f64>, u: f64, v: f64, z: f64) -> Point3<f64> {
        pose * Point3::new((u - self.cx) / self.fx * z, (v - self.cy) / self.fy * z, z)
    }
}

/// Where the depth image is.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum DepthSource {
    /// A 16-bit greyscale PNG in millimetres (0 = invalid).
    PngMm(PathBuf),
    /// Little-endian float32 metres, row-major, `width * height` values.
    RawF32M(PathBuf),
}

/// One detected hand of one frame, as MediaPipe Hands gives it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hand {
    /// "Left" or "Right".
    #[serde(default)]
    pub handedness: String,
    /// Detection score.
    #[serde(default = "one")]
    pub score: f64,
    /// 21 landmarks, normalised image x, y in [0, 1] (z, if given, is ignored).
    pub landmarks: Vec<Vec<f64>>,
}

fn one() -> f64 {
    1.0
}

/// One frame of the landmark stream.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandFrame {
    /// Seconds.
    pub timestamp: f64,
    /// Hands detected (possibly none).
    #[serde(default)]
    pub hands: Vec<Hand>,
    /// The depth image taken with this frame, when the stream has one per frame (the
    /// observation's `depth` otherwise): a finger is read against the depth of its instant.
    #[serde(default)]
    pub depth: Option<DepthSource>,
}

impl HandFrame {
    /// The hand the detector is surest of, the one whose finger is read.
    pub fn best_hand(&self) -> Option<&Hand> {
        self.hands.iter().max_by(|a, b| a.score.total_cmp(&b.score))
    }
}

/// The eye: a world position, or an offset from the back-projected index base (landmark 5).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Eye {
    /// World position.
    Position([f64; 3]),
    /// Offset added to the world position of landmark 5.
    OffsetFromHand([f64; 3]),
    /// Not seen (`"eye": "unseen"`): an average eye, on the finger's line (eye–fingertip
    /// alignment) [`AVERAGE_EYE_TO_FINGERTIP_M`] behind the fingertip.
    Unseen,
}

/// How far behind the fingertip an unseen eye is put (m): an adult's eye to the fingertip
/// of the arm stretched out to point, about 0.6 m (arm length, less the shoulder's offset
/// from the eye along the line).
pub const AVERAGE_EYE_TO_FINGERTIP_M: f64 = 0.6;

/// A candidate mask.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum MaskSource {
    /// An 8-bit PNG the size of the image; non-zero is inside.
    Png(PathBuf),
    /// Uncompressed run-length encoding as COCO writes it: column-major counts starting
    /// with a run of zeros, and the `[height, width]` size.
    Rle {
        /// Image size `[height, width]`.
        size: [usize; 2],
        /// Alternating run lengths, zeros first.
        counts: Vec<usize>,
    },
}

/// Object or region.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// A thing to act on.
    Object,
    /// A place (its grounded point is continuous).
    Region,
}

/// One VLM candidate.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateSpec {
    /// The scene object, surface or region it is (required where a scene is planned).
    #[serde(default)]
    pub id: Option<String>,
    /// Label.
    pub label: String,
    /// Confidence in [0, 1].
    pub confidence: f64,
    /// Confidence per reference of a two-reference instruction (object's first), when the
    /// VLM was asked about each phrase; `confidence` serves every reference otherwise.
    #[serde(default)]
    pub confidences: Option<Vec<f64>>,
    /// Object or region.
    pub kind: Kind,
    /// Box in the file's convention.
    #[serde(rename = "box")]
    pub bbox: [f64; 4],
    /// Attribute values for clarification (colour, size, shape, relative position, ...).
    #[serde(default)]
    pub attributes: BTreeMap<String, String>,
    /// Optional mask; the box is used when absent.
    #[serde(default)]
    pub mask: Option<MaskSource>,
    /// The robot cannot move it (a fixture of the scene, or too wide for any grasp), so it is
    /// never the object an instruction moves, only a destination. Binding to a scene sets it.
    #[serde(default)]
    pub fixed: bool,
    /// Things can be put on it (a region, a surface, a tray, a stackable box), so it may be the
    /// destination of "put ... on": binding to a scene clears it for what cannot carry.
    #[serde(default = "carries_by_default")]
    pub carries: bool,
}

fn carries_by_default() -> bool {
    true
}

/// The VLM output.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vlm {
    /// How the boxes are written.
    pub convention: BoxConvention,
    /// The candidates.
    pub candidates: Vec<CandidateSpec>,
}

/// An observation file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Observation {
    /// The camera.
    pub camera: Camera,
    /// The depth image.
    pub depth: DepthSource,
    /// The hand landmark stream.
    pub hands: Vec<HandFrame>,
    /// The eye.
    pub eye: Eye,
    /// The spoken instruction.
    pub instruction: String,
    /// The object the instruction moves, when it names one (for goals such as
    /// `(near apple r_g)`); the pointed candidate is the target.
    #[serde(default)]
    pub moved_object: Option<String>,
    /// The VLM output.
    pub vlm: Vlm,
    /// Covariance of the hand direction, if known (else estimated from the fit).
    #[serde(default)]
    pub fit_covariance: Option<[[f64; 3]; 3]>,
    /// Folder that relative paths resolve against (set on load).
    #[serde(skip)]
    pub base_dir: PathBuf,
}

impl Observation {
    /// Reads and checks an observation file; errors name the field.
    pub fn load(path: &Path) -> Result<Observation> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| GroundingError::Io {
            path: file.clone(),
            message: e.to_string(),
        })?;
        Observation::from_json(&file, &text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Reads and checks an observation from JSON text named `file`; relative paths (depth,
    /// masks) resolve against `base_dir`.
    pub fn from_json(file: &str, text: &str, base_dir: &Path) -> Result<Observation> {
        let file = file.to_string();
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut o: Observation =
            serde_path_to_error::deserialize(de).map_err(|e| GroundingError::Input {
                file: file.clone(),
                path: e.path().to_string(),
                message: e.into_inner().to_string(),
            })?;
        o.base_dir = base_dir.to_path_buf();
        o.check().map_err(|(p, m)| GroundingError::Input {
            file,
            path: p,
            message: m,
        })?;
        Ok(o)
    }

    fn check(&self) -> std::result::Result<(), (String, String)> {
        let c = &self.camera;
        if !(c.fx > 0.0 && c.fy > 0.0 && c.width > 0 && c.height > 0) {
            return Err((
                "camera".into(),
                "fx, fy must be positive and width, height non-zero".into(),
            ));
        }
        if c.xyz
            .iter()
            .flatten()
            .chain(c.quaternion.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(("camera".into(), "xyz and quaternion must be finite".into()));
        }
        if let Some(q) = c.quaternion {
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (n - 1.0).abs() > 1e-3 {
                return Err((
                    "camera.quaternion".into(),
                    format!("expected a unit quaternion [x, y, z, w], its norm is {n}"),
                ));
            }
        }
        for (i, f) in self.hands.iter().enumerate() {
            for (j, h) in f.hands.iter().enumerate() {
                if h.landmarks.len() != 21 || h.landmarks.iter().any(|l| l.len() < 2) {
                    return Err((
                        format!("hands[{i}].hands[{j}].landmarks"),
                        format!(
                            "expected 21 landmarks of [x, y], found {}",
                            h.landmarks.len()
                        ),
                    ));
                }
            }
        }
        for (i, cand) in self.vlm.candidates.iter().enumerate() {
            if !(0.0..=1.0).contains(&cand.confidence) {
                return Err((
                    format!("vlm.candidates[{i}].confidence"),
                    format!("expected a number in [0, 1], found {}", cand.confidence),
                ));
            }
            for (k, c) in cand.confidences.iter().flatten().enumerate() {
                if !(0.0..=1.0).contains(c) {
                    return Err((
                        format!("vlm.candidates[{i}].confidences[{k}]"),
                        format!("expected a number in [0, 1], found {c}"),
                    ));
                }
            }
        }
        if self.vlm.candidates.is_empty() {
            return Err((
                "vlm.candidates".into(),
                "expected at least one candidate".into(),
            ));
        }
        Ok(())
    }

    /// A path relative to the observation file.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.base_dir.join(p)
        }
    }
}
