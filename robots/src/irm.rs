//! Inverse-reachability maps: where to put the base so the arm can reach a tool pose.
//!
//! Built by sampling a group (the arm with torso), recording tool poses in the base frame.
//! A pose is split into what a planar base motion cannot change — height, roll and pitch,
//! the map's key — and what it can: the radius and azimuth of the tool position around the
//! base and the tool heading, kept as a histogram per key. For a target in the world the
//! key selects a histogram; each bin gives a base pose (x, y, yaw), most-sampled first.

use crate::chain::Chain;
use crate::errors::{Result, RobotError};
use crate::robot::{Group, Robot};
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;

const MAGIC: &[u8; 8] = b"MIGUIRM1";

/// Key: height cell, roll bin, pitch bin. Value: radius cell, azimuth bin, heading bin.
type Cell = (u16, u8, u8);

/// Resolution of the map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IrmGrid {
    /// Height and radius cell (m).
    pub cell: f64,
    /// Lowest height covered (m, base frame).
    pub z_min: f64,
    /// Bins of roll over [-π, π).
    pub roll_bins: u8,
    /// Bins of pitch over [-π/2, π/2].
    pub pitch_bins: u8,
    /// Bins of the azimuth of the tool position over [-π, π).
    pub azimuth_bins: u8,
    /// Bins of the tool heading over [-π, π).
    pub heading_bins: u8,
    /// Most-sampled bins kept per key (the map is drawn from most reachable first).
    pub max_bins: u32,
}

impl Default for IrmGrid {
    fn default() -> Self {
        IrmGrid {
            cell: 0.05,
            z_min: -0.5,
            roll_bins: 18,
            pitch_bins: 9,
            azimuth_bins: 24,
            heading_bins: 24,
            max_bins: 64,
        }
    }
}

/// Where the map came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IrmHeader {
    /// Robot name.
    pub robot: String,
    /// Group sampled.
    pub group: String,
    /// Configurations sampled.
    pub samples: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Resolution.
    pub grid: IrmGrid,
}

/// One bin of a key's histogram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Bin {
    radius: u16,
    azimuth: u8,
    heading: u8,
    count: u32,
}

/// A base pose proposed for a target, with the share of samples that support it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BasePose {
    /// x in the world (m).
    pub x: f64,
    /// y in the world (m).
    pub y: f64,
    /// Heading in the world (rad).
    pub yaw: f64,
    /// Samples in this bin over samples with this key.
    pub score: f64,
}

/// An inverse-reachability map.
#[derive(Debug, Clone, PartialEq)]
pub struct InverseReachability {
    /// Provenance and resolution.
    pub header: IrmHeader,
    /// Histograms by key, bins most-sampled first.
    map: HashMap<Cell, (u32, Vec<Bin>)>,
}

fn bin(angle: f64, lo: f64, hi: f64, n: u8) -> u8 {
    let t = ((angle - lo) / (hi - lo)).clamp(0.0, 1.0 - 1e-12);
    (t * f64::from(n)) as u8
}

fn center(b: u8, lo: f64, hi: f64, n: u8) -> f64 {
    lo + (f64::from(b) + 0.5) * (hi - lo) / f64::from(n)
}

impl IrmGrid {
    fn key(&self, pose: &Isometry3<f64>) -> Option<Cell> {
        let (roll, pitch, _) = pose.rotation.euler_angles();
        let z = ((pose.translation.z - self.z_min) / self.cell).floor();
        if !(0.0..f64::from(u16::MAX)).contains(&z) {
            return None;
        }
        Some((
            z as u16,
            bin(roll, -PI, PI, self.roll_bins),
            bin(pitch, -PI / 2.0, PI / 2.0, self.pitch_bins),
        ))
    }
}

impl InverseReachability {
    /// Samples `samples` configurations of `group` and builds the map. Deterministic for a seed.
    pub fn build(robot: &Robot, group: &Group, samples: usize, seed: u64, grid: IrmGrid) -> Self {
        let chain = Chain::new(robot, group, true, &robot.reference);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut counts: HashMap<Cell, HashMap<Cell, u32>> = HashMap::new();
        let mut q = vec![0.0; group.variables.len()];
        for _ in 0..samples {
            group.sample_into(&mut rng, &mut q);
            let pose = chain.forward(&q);
            let Some(key) = grid.key(&pose) else { continue };
            let (_, _, heading) = pose.rotation.euler_angles();
            let t = pose.translation.vector;
            let r = (t.x.hypot(t.y) / grid.cell)
                .floor()
                .min(f64::from(u16::MAX - 1)) as u16;
            let value = (
                r,
                bin(t.y.atan2(t.x), -PI, PI, grid.azimuth_bins),
                bin(heading, -PI, PI, grid.heading_bins),
            );
            *counts.entry(key).or_default().entry(value).or_default() += 1;
        }
        let map = counts
            .into_iter()
            .map(|(k, hist)| {
                let mut bins: Vec<Bin> = hist
                    .into_iter()
                    .map(|((radius, azimuth, heading), count)| Bin {
                        radius,
                        azimuth,
                        heading,
                        count,
                    })
                    .collect();
                bins.sort_by(|a, b| {
                    b.count.cmp(&a.count).then(
                        (a.radius, a.azimuth, a.heading).cmp(&(b.radius, b.azimuth, b.heading)),
                    )
                });
                let total = bins.iter().map(|b| b.count).sum();
                bins.truncate(grid.max_bins as usize);
                (k, (total, bins))
            })
            .collect();
        InverseReachability {
            header: IrmHeader {
                robot: robot.model.name.clone(),
                group: group.name.clone(),
                samples,
                seed,
                grid,
            },
            map,
        }
    }

    /// Base poses from which a tool pose `target` (in the world) was reached in sampling,
    /// most-sampled first, at most `max`.
    pub fn base_poses(&self, target: &Isometry3<f64>, max: usize) -> Vec<BasePose> {
        let g = &self.header.grid;
        let Some(key) = g.key(target) else {
            return Vec::new();
        };
        let Some((total, bins)) = self.map.get(&key) else {
            return Vec::new();
        };
        let (_, _, heading_w) = target.rotation.euler_angles();
        let (px, py) = (target.translation.x, target.translation.y);
        bins.iter()
            .take(max)
            .map(|b| {
                let r = (f64::from(b.radius) + 0.5) * g.cell;
                let azimuth = center(b.azimuth, -PI, PI, g.azimuth_bins);
                let heading = center(b.heading, -PI, PI, g.heading_bins);
                let yaw = heading_w - heading;
                let (s, c) = (yaw + azimuth).sin_cos();
                let wrapped = (yaw + PI).rem_euclid(2.0 * PI) - PI;
                BasePose {
                    x: px - r * c,
                    y: py - r * s,
                    yaw: wrapped,
                    score: f64::from(b.count) / f64::from(*total),
                }
            })
            .collect()
    }

    /// Number of keys and bins.
    pub fn size(&self) -> (usize, usize) {
        (
            self.map.len(),
            self.map.values().map(|(_, b)| b.len()).sum(),
        )
    }

    /// Writes the map: magic, header JSON, then each key with its bins (little-endian).
    pub fn write(&self, path: &Path) -> Result<()> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        let header = serde_json::to_vec(&self.header).map_err(|e| RobotError::Data {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        let mut keys: Vec<_> = self.map.keys().copied().collect();
        keys.sort_unstable();
        out.extend_from_slice(&(keys.len() as u32).to_le_bytes());
        for k in keys {
            let (_, bins) = &self.map[&k];
            out.extend_from_slice(&k.0.to_le_bytes());
            out.extend_from_slice(&[k.1, k.2]);
            out.extend_from_slice(&(bins.len() as u32).to_le_bytes());
            out.extend_from_slice(&self.map[&k].0.to_le_bytes());
            for b in bins {
                out.extend_from_slice(&b.radius.to_le_bytes());
                out.extend_from_slice(&[b.azimuth, b.heading]);
                out.extend_from_slice(&b.count.to_le_bytes());
            }
        }
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, &out)
            .and_then(|()| std::fs::rename(&tmp, path))
            .map_err(|e| RobotError::Write {
                path: path.display().to_string(),
                message: e.to_string(),
            })
    }

    /// Reads a map written by [`write`](Self::write).
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| RobotError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_bytes(&path.display().to_string(), &bytes)
    }

    /// Parses a map from its bytes; `name` is used in errors.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Self> {
        let err = |at: usize, m: &str| RobotError::Data {
            path: name.to_string(),
            message: format!("byte {at}: {m}"),
        };
        let mut at = 0usize;
        let mut take = |n: usize| -> Result<&[u8]> {
            let s = bytes
                .get(at..at + n)
                .ok_or_else(|| err(at, "the file ends early (truncated?)"))?;
            at += n;
            Ok(s)
        };
        if take(8)? != MAGIC {
            return Err(err(0, "not an inverse-reachability map (bad magic)"));
        }
        let u32_at = |s: &[u8]| u32::from_le_bytes([s[0], s[1], s[2], s[3]]);
        let hlen = u32_at(take(4)?) as usize;
        let header: IrmHeader = serde_json::from_slice(take(hlen)?)
            .map_err(|e| err(12, &format!("bad header: {e}")))?;
        let nkeys = u32_at(take(4)?) as usize;
        let mut map = HashMap::with_capacity(nkeys);
        for _ in 0..nkeys {
            let k = take(12)?;
            let key = (u16::from_le_bytes([k[0], k[1]]), k[2], k[3]);
            let n = u32_at(&k[4..8]) as usize;
            let total = u32_at(&k[8..12]);
            let raw = take(
                n.checked_mul(8)
                    .ok_or_else(|| err(0, "bin count overflows"))?,
            )?;
            let bins: Vec<Bin> = raw
                .chunks_exact(8)
                .map(|c| Bin {
                    radius: u16::from_le_bytes([c[0], c[1]]),
                    azimuth: c[2],
                    heading: c[3],
                    count: u32_at(&c[4..8]),
                })
                .collect();
            map.insert(key, (total, bins));
        }
        if at != bytes.len() {
            return Err(err(at, "unexpected bytes after the last key"));
        }
        Ok(InverseReachability { header, map })
    }
}
