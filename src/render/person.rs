//! The simulated person: where they stand, how they point (their dominant eye, fingertip
//! and the aim point in line, the aim missing the target by an angular error that grows
//! with distance, with an upward bias), and the MediaPipe hand landmarks a camera sees over
//! approach, hold and retraction.

use super::raycast::{Hit, Pinhole};
use migu_tamp::geometry::WorldShape;
use migu_tamp::scene::{DomainName, Scene, Shape};
use nalgebra::{Isometry3, Point3, Rotation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Frames per second of the landmark stream.
pub const FPS: f64 = 30.0;
/// From the eye to the fingertip of an outstretched arm (m).
const ARM: f64 = 0.6;
/// From the index finger's base (MCP) to its tip (m), in three equal segments.
const FINGER: f64 = 0.09;

/// How the person points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pointer {
    /// Standard deviation of the aim (degrees) at 0 m; it grows by `per_metre_deg` a metre.
    pub base_deg: f64,
    /// Growth of the aim error with distance (degrees per metre).
    pub per_metre_deg: f64,
    /// Systematic upward aim error (degrees).
    pub vertical_bias_deg: f64,
    /// Landmark detector noise (px).
    pub landmark_noise_px: f64,
    /// Error of the eye position the observation gives (m, per axis).
    pub eye_noise_m: f64,
}

impl Pointer {
    /// A person whose aim has no error: the finger as they mean it.
    pub fn exact() -> Pointer {
        Pointer {
            base_deg: 0.0,
            per_metre_deg: 0.0,
            vertical_bias_deg: 0.0,
            landmark_noise_px: 0.0,
            eye_noise_m: 0.0,
        }
    }
}

impl Default for Pointer {
    fn default() -> Self {
        Pointer {
            base_deg: 1.5,
            per_metre_deg: 1.0,
            vertical_bias_deg: 3.0,
            landmark_noise_px: 0.7,
            eye_noise_m: 0.02,
        }
    }
}

/// One pointing pose: the index finger base to tip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Finger {
    /// The index MCP joint (landmark 5).
    pub base: Point3<f64>,
    /// The fingertip (landmark 8).
    pub tip: Point3<f64>,
}

impl Finger {
    /// Landmarks 5-8 in the world.
    pub fn joints(&self) -> [Point3<f64>; 4] {
        [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].map(|s| self.base + (self.tip - self.base) * s)
    }

    /// The hand as shapes for the depth image: the finger a capsule, the palm a sphere.
    pub fn shapes(&self) -> Vec<(Shape, Isometry3<f64>)> {
        let axis = (self.tip - self.base).normalize();
        let rot = UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(
                &Vector3::x_axis(),
                std::f64::consts::PI,
            ))
        });
        let mid = self.base + (self.tip - self.base) * 0.5;
        vec![
            (
                Shape::Capsule {
                    radius: 0.009,
                    length: FINGER,
                },
                Isometry3::from_parts(mid.coords.into(), rot),
            ),
            (
                Shape::Sphere { radius: 0.035 },
                Isometry3::translation(
                    self.base.x - axis.x * 0.045,
                    self.base.y - axis.y * 0.045,
                    self.base.z - axis.z * 0.045,
                ),
            ),
        ]
    }
}

/// Where the person stands and points from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stance {
    /// The dominant eye.
    pub eye: Point3<f64>,
    /// The hand at rest (where approach starts and retraction ends).
    pub rest: Point3<f64>,
}

/// The finger pointing from `stance` at `target` with the person's aim error.
pub fn aim(stance: &Stance, target: &Point3<f64>, p: &Pointer, rng: &mut ChaCha8Rng) -> Finger {
    let n01 = Normal::new(0.0, 1.0).expect("unit normal");
    let to = (target - stance.eye).normalize();
    let sigma = (p.base_deg + p.per_metre_deg * (target - stance.eye).norm()).to_radians();
    let up = (Vector3::z() - to * to.z).normalize();
    let side = to.cross(&up).normalize();
    let pitch = n01.sample(rng) * sigma + p.vertical_bias_deg.to_radians();
    let yaw = n01.sample(rng) * sigma;
    let dir = (to + up * pitch.tan() + side * yaw.tan()).normalize();
    let tip = stance.eye + dir * ARM;
    // The finger lies along the eye-fingertip line.
    Finger {
        base: tip - dir * FINGER,
        tip,
    }
}

/// A standing place around `target`: clear of every obstacle, the robot and the floor's
/// edge. With `facing`, on the far side of the target from the robot (within 50° of
/// straight across), as a person instructing a robot faces it; else anywhere around.
/// `None` when the draw fails (the caller draws again).
pub fn stance(
    scene: &Scene,
    targets: &[(WorldShape, Hit)],
    target: &Point3<f64>,
    facing: bool,
    rng: &mut ChaCha8Rng,
) -> Option<Stance> {
    // In a room, on its floor; at a table, anywhere near it (a person may stand where the
    // fixed base's floor does not reach).
    let (lo, hi) = scene.floor();
    let grow = if scene.domain == DomainName::Mobile {
        0.0
    } else {
        1.0
    };
    let (lo, hi) = ([lo[0] - grow, lo[1] - grow], [hi[0] + grow, hi[1] + grow]);
    let robot = scene.robot.base.xyz;
    let across = (target.y - robot[1]).atan2(target.x - robot[0]);
    let angle = if facing {
        across + rng.random_range(-50f64..50.0).to_radians()
    } else {
        rng.random_range(0.0..std::f64::consts::TAU)
    };
    let dist = rng.random_range(0.7..1.6);
    let (x, y) = (target.x + dist * angle.cos(), target.y + dist * angle.sin());
    let clear = 0.3;
    if x < lo[0] + clear || x > hi[0] - clear || y < lo[1] + clear || y > hi[1] - clear {
        return None;
    }
    if (x - robot[0]).hypot(y - robot[1]) < 0.7 {
        return None;
    }
    let blocked = targets.iter().any(|(ws, _)| {
        let (mn, mx) = (ws.aabb.mins, ws.aabb.maxs);
        let c = clear as f32;
        (x as f32) > mn.x - c
            && (x as f32) < mx.x + c
            && (y as f32) > mn.y - c
            && (y as f32) < mx.y + c
            && mn.z < 1.8
    });
    if blocked {
        return None;
    }
    let height = rng.random_range(1.5..1.72);
    let towards = Vector3::new(target.x - x, target.y - y, 0.0).normalize();
    let right = towards.cross(&Vector3::z());
    Some(Stance {
        eye: Point3::new(x, y, height),
        rest: Point3::new(x, y, height - 0.75) + right * 0.25,
    })
}

/// Whether the finger is seen well: every landmark `margin` px inside the image and
/// consecutive landmarks at least `min_gap_px` apart (a finger along the line of sight is
/// foreshortened to a dot).
pub fn finger_visible(cam: &Pinhole, f: &Finger, margin: f64, min_gap_px: f64) -> bool {
    let j = f.joints();
    j.iter().all(|p| cam.sees(p, margin))
        && j.windows(2).all(|w| {
            let (a, b) = (cam.project(&w[0]), cam.project(&w[1]));
            (a.0 - b.0).hypot(a.1 - b.1) >= min_gap_px
        })
}

/// A phase of the landmark stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// The hand moves (approach, between holds, retraction).
    Moving,
    /// The hand holds pointing pose `k`.
    Hold(usize),
}

/// One frame: its time, its phase and the finger (none when the hand is out of view).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Seconds.
    pub time: f64,
    /// Moving or holding.
    pub phase: Phase,
    /// The 21 landmarks, normalised image coordinates; `None` when not all are in view.
    pub landmarks: Option<Vec<[f64; 2]>>,
}

/// The landmark stream: from rest, to each pointing pose in turn (held `hold_frames`
/// frames with tremor), and back to rest. Landmarks carry detector noise.
pub fn frames(
    cam: &Pinhole,
    stance: &Stance,
    fingers: &[Finger],
    pointer: &Pointer,
    hold_frames: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Frame> {
    let noise = Normal::new(0.0, pointer.landmark_noise_px.max(1e-9)).expect("noise");
    let tremor = Normal::new(0.0, 0.0015).expect("tremor");
    let rest = Finger {
        base: stance.rest,
        tip: stance.rest + Vector3::new(0.0, 0.0, -FINGER),
    };
    let mut poses: Vec<(Phase, Finger)> = Vec::new();
    let moving = |from: &Finger, to: &Finger, n: usize, out: &mut Vec<(Phase, Finger)>| {
        for i in 1..=n {
            let s = i as f64 / (n + 1) as f64;
            let s = s * s * (3.0 - 2.0 * s); // ease in and out
            out.push((
                Phase::Moving,
                Finger {
                    base: from.base + (to.base - from.base) * s,
                    tip: from.tip + (to.tip - from.tip) * s,
                },
            ));
        }
    };
    let mut last = rest;
    for (k, f) in fingers.iter().enumerate() {
        moving(&last, f, 9, &mut poses);
        for _ in 0..hold_frames {
            let jitter = Vector3::new(tremor.sample(rng), tremor.sample(rng), tremor.sample(rng));
            poses.push((
                Phase::Hold(k),
                Finger {
                    base: f.base + jitter,
                    tip: f.tip + jitter,
                },
            ));
        }
        last = *f;
    }
    moving(&last, &rest, 7, &mut poses);
    let (w, h) = (cam.width as f64, cam.height as f64);
    poses
        .into_iter()
        .enumerate()
        .map(|(i, (phase, f))| {
            let joints = f.joints();
            let seen = joints.iter().all(|p| cam.sees(p, 1.0));
            let landmarks = seen.then(|| {
                let px: Vec<[f64; 2]> = joints
                    .iter()
                    .map(|p| {
                        let (u, v, _) = cam.project(p);
                        [(u + noise.sample(rng)) / w, (v + noise.sample(rng)) / h]
                    })
                    .collect();
                // The other fingers curled at the index base; the wrist behind it.
                let (u5, v5) = (px[0][0], px[0][1]);
                let (dx, dy) = (px[0][0] - px[3][0], px[0][1] - px[3][1]);
                let mut all = vec![[u5, v5]; 21];
                all[0] = [u5 + dx, v5 + dy];
                all[5..9].copy_from_slice(&px);
                all
            });
            Frame {
                time: i as f64 / FPS,
                phase,
                landmarks,
            }
        })
        .collect()
}
