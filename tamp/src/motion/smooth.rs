//! Shortcutting: replace a stretch of the path by a straight segment wherever it is free.

use super::RrtOptions;
use crate::collision::Checker;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// First drops every waypoint the path can skip, front to back; then tries random
/// shortcuts between points on the path. Deterministic for `o.seed`.
pub fn shortcut(checker: &mut Checker, mut path: Vec<Vec<f64>>, o: &RrtOptions) -> Vec<Vec<f64>> {
    // Greedy pass: from each kept point, jump to the farthest point reachable directly.
    let mut i = 0;
    while i + 2 < path.len() {
        let mut j = path.len() - 1;
        while j > i + 1 && !checker.segment_valid(&path[i].clone(), &path[j].clone(), o.resolution)
        {
            j -= 1;
        }
        path.drain(i + 1..j);
        i += 1;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed ^ 0x5eed);
    for _ in 0..o.shortcut_attempts {
        if path.len() < 3 {
            break;
        }
        // Two points on two different segments, at random fractions.
        let s1 = rng.random_range(0..path.len() - 1);
        let s2 = rng.random_range(0..path.len() - 1);
        let (s1, s2) = (s1.min(s2), s1.max(s2));
        if s1 == s2 {
            continue;
        }
        let (t1, t2): (f64, f64) = (rng.random(), rng.random());
        let lerp = |a: &[f64], b: &[f64], t: f64| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x + (y - x) * t)
                .collect::<Vec<f64>>()
        };
        let p1 = lerp(&path[s1], &path[s1 + 1], t1);
        let p2 = lerp(&path[s2], &path[s2 + 1], t2);
        // The pieces kept around the shortcut are new segments too: check them on their own grid.
        if checker.segment_valid(&p1, &p2, o.resolution)
            && checker.segment_valid(&path[s1].clone(), &p1, o.resolution)
            && checker.segment_valid(&p2, &path[s2 + 1].clone(), o.resolution)
        {
            let mut next = path[..=s1].to_vec();
            next.push(p1);
            next.push(p2);
            next.extend_from_slice(&path[s2 + 1..]);
            path = next;
        }
    }
    path.dedup_by(|a, b| a.iter().zip(b.iter()).all(|(x, y)| (x - y).abs() < 1e-12));
    path
}
