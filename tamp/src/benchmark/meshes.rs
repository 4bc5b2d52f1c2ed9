//! The benchmark's OBJ meshes: read, split into connected parts, and a part that is an
//! axis-aligned box taken as a box (the robot's spheres test boxes analytically, meshes
//! through parry).

use super::BenchmarkError;
use migu_robots::solid::signed_volume;
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// A triangle mesh in an object's frame.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// Vertices (m).
    pub vertices: Vec<Point3<f64>>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads an OBJ file (every object in it, triangulated).
pub fn load(path: &Path) -> Result<Mesh, BenchmarkError> {
    let bad = |message: String| BenchmarkError::Mesh {
        file: path.display().to_string(),
        message,
    };
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj(path, &options).map_err(|e| bad(e.to_string()))?;
    let mut mesh = Mesh::default();
    for m in models {
        let offset = mesh.vertices.len() as u32;
        let p = &m.mesh.positions;
        mesh.vertices.extend(
            p.chunks_exact(3)
                .map(|c| Point3::new(f64::from(c[0]), f64::from(c[1]), f64::from(c[2]))),
        );
        mesh.triangles.extend(
            m.mesh
                .indices
                .chunks_exact(3)
                .map(|c| [c[0] + offset, c[1] + offset, c[2] + offset]),
        );
    }
    if mesh.triangles.is_empty() {
        return Err(bad("expected at least one face".into()));
    }
    if let Some(v) = mesh
        .vertices
        .iter()
        .find(|v| !v.coords.iter().all(|c| c.is_finite()))
    {
        return Err(bad(format!("a vertex is not finite: {v:?}")));
    }
    Ok(mesh)
}

/// A key for welding vertices that an exporter wrote twice (a tenth of a millimetre).
fn weld_key(p: &Point3<f64>) -> [i64; 3] {
    [p.x, p.y, p.z].map(|c| (c * 1e4).round() as i64)
}

/// The connected parts of a mesh (triangles sharing a vertex position), each with its own
/// vertices.
pub fn components(mesh: &Mesh) -> Vec<Mesh> {
    let mut id: HashMap<[i64; 3], usize> = HashMap::new();
    let welded: Vec<usize> = mesh
        .vertices
        .iter()
        .map(|v| {
            let n = id.len();
            *id.entry(weld_key(v)).or_insert(n)
        })
        .collect();
    let mut parent: Vec<usize> = (0..id.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| welded[i as usize]);
        for (x, y) in [(a, b), (b, c)] {
            let (rx, ry) = (find(&mut parent, x), find(&mut parent, y));
            parent[rx] = ry;
        }
    }
    let mut parts: Vec<(usize, Mesh, HashMap<u32, u32>)> = Vec::new();
    for t in &mesh.triangles {
        let root = find(&mut parent, welded[t[0] as usize]);
        let k = match parts.iter().position(|(r, _, _)| *r == root) {
            Some(k) => k,
            None => {
                parts.push((root, Mesh::default(), HashMap::new()));
                parts.len() - 1
            }
        };
        let (_, part, map) = &mut parts[k];
        let tri = t.map(|i| {
            *map.entry(i).or_insert_with(|| {
                part.vertices.push(mesh.vertices[i as usize]);
                part.vertices.len() as u32 - 1
            })
        });
        part.triangles.push(tri);
    }
    parts.into_iter().map(|(_, m, _)| m).collect()
}

/// The bounds of a mesh's vertices.
pub fn bounds(mesh: &Mesh) -> (Point3<f64>, Point3<f64>) {
    let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    for v in &mesh.vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    (lo, hi)
}

/// The centre and half extents of a mesh that fills its bounding box (a closed box mesh
/// aligned with its frame), else `None`.
pub fn as_box(mesh: &Mesh) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let (lo, hi) = bounds(mesh);
    let size = hi - lo;
    if size.iter().any(|&s| s < 1e-6) {
        return None;
    }
    let volume = signed_volume(&mesh.vertices, &mesh.triangles).abs();
    let full = size.x * size.y * size.z;
    ((volume - full).abs() <= 1e-3 * full).then(|| (nalgebra::center(&lo, &hi).coords, size / 2.0))
}
