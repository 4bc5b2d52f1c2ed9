//! A benchmark problem as a scene: obstacles and surfaces from the fixed objects, movable
//! objects with their grasp templates and stacking points, start poses put on their
//! supports, the goal in the domain's words, and Fetch where the benchmark puts its robot.

use super::meshes::{self, Mesh};
use super::stages;
use super::symbolic::{self, Fact, RestingVocabulary, Types};
use super::xml::{Region, XmlObject, XmlProblem};
use super::{BenchmarkError, BenchmarkFiles, BenchmarkProblem};
use crate::manipulation::placement::CLEARANCE;
use crate::scene::{
    DomainName, Floor, GraspTemplate, Holds, Movable, Obstacle, Pose, RobotSpec, Scene, Shape,
    Surface,
};
use migu_pddl::ast::{Condition, Domain, Problem};
use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use std::collections::{BTreeMap, BTreeSet};

/// How far a start pose may be from its support and still count as on it (m): the
/// published poses are rounded, and some stand a centimetre off their region's plane.
const SNAP_DISTANCE: f64 = 0.02;
/// A snap larger than this is reported (m).
const REPORTED_SNAP: f64 = 2e-3;
/// How far beyond the arm's reach from the fixed base a place may be before the mobile
/// domain is used (m).
const REACH_MARGIN: f64 = 0.0;

/// A support a start pose may be put on.
enum Support<'a> {
    /// A fixed object's region (in its frame, at its pose).
    Region(&'a XmlObject, Region),
    /// A movable object's stacking point, at its (already settled) pose.
    Stack(Point3<f64>),
}

fn is_point(r: &Region) -> bool {
    (0..3).all(|k| (r.max[k] - r.min[k]).abs() < 1e-9)
}

/// Where `o` rests at the start: the object whose attachments list it, else the nearest
/// support within [`SNAP_DISTANCE`] under its origin; and its pose put exactly on it.
fn settle(
    o: &XmlObject,
    pose: &Isometry3<f64>,
    xml: &XmlProblem,
    settled: &BTreeMap<String, Isometry3<f64>>,
    supports: &BTreeSet<String>,
) -> Option<(String, Isometry3<f64>)> {
    let origin = Point3::from(pose.translation.vector);
    let candidates = xml
        .objects
        .iter()
        .filter(|s| s.name != o.name && supports.contains(&s.name));
    let mut best: Option<(f64, &XmlObject, Support)> = None;
    for s in candidates {
        let Some(region) = s.sssp else { continue };
        let listed = s.attachments.iter().any(|a| a == &o.name);
        let (dz, support) = if s.moveable {
            let Some(sp) = settled.get(&s.name) else {
                continue;
            };
            let point = Point3::new(region.min[0], region.min[1], region.min[2]);
            // The gap is the file's own, against where it puts the support: a published
            // tower whose every level stands a few millimetres high is settled level by
            // level without the gaps adding up.
            let published = s.pose * point;
            let dxy = (origin - published).xy().norm();
            if !listed && dxy > SNAP_DISTANCE {
                continue;
            }
            ((origin.z - published.z).abs(), Support::Stack(sp * point))
        } else {
            let local = s.pose.inverse() * origin;
            let inside = (0..2).all(|k| {
                local[k] >= region.min[k] - SNAP_DISTANCE
                    && local[k] <= region.max[k] + SNAP_DISTANCE
            });
            if !listed && !inside {
                continue;
            }
            ((local.z - region.min[2]).abs(), Support::Region(s, region))
        };
        if !listed && dz > SNAP_DISTANCE {
            continue;
        }
        let rank = if listed { -1.0 } else { dz };
        if best.as_ref().is_none_or(|(r, _, _)| rank < *r) {
            best = Some((rank, s, support));
        }
    }
    let (_, s, support) = best?;
    let at = match support {
        Support::Stack(at) => at + Vector3::new(0.0, 0.0, CLEARANCE),
        Support::Region(s, r) => {
            let local = s.pose.inverse() * origin;
            let clamp = |k: usize| local[k].clamp(r.min[k], r.max[k]);
            s.pose * Point3::new(clamp(0), clamp(1), r.min[2] + CLEARANCE)
        }
    };
    Some((
        s.name.clone(),
        Isometry3::from_parts(Translation3::from(at.coords), pose.rotation),
    ))
}

/// A movable object's shape in a frame of our choosing: a box mesh centred in x and y
/// becomes a box about its centre (`offset` is that centre in the benchmark's frame), any
/// other mesh stays a mesh in the benchmark's frame.
fn movable_shape(mesh: &Mesh, path: &str) -> (Shape, Vector3<f64>) {
    match meshes::as_box(mesh) {
        Some((c, h)) if c.xy().norm() < 1e-6 => (Shape::Box { half_extents: h }, c),
        _ => (mesh_shape(mesh, path), Vector3::zeros()),
    }
}

fn mesh_shape(mesh: &Mesh, path: &str) -> Shape {
    Shape::Mesh {
        path: path.to_string(),
        vertices: mesh.vertices.clone(),
        triangles: mesh.triangles.clone(),
    }
}

/// The obstacles of a fixed object: a box for each part of its mesh that is one, the rest
/// as one mesh; each at its own pose.
fn obstacle_parts(name: &str, mesh: &Mesh, pose: &Isometry3<f64>, path: &str) -> Vec<Obstacle> {
    let mut rest = Mesh::default();
    let mut out = Vec::new();
    for part in meshes::components(mesh) {
        match meshes::as_box(&part) {
            Some((c, h)) => out.push((Shape::Box { half_extents: h }, c)),
            None => {
                let offset = rest.vertices.len() as u32;
                rest.vertices.extend(&part.vertices);
                rest.triangles
                    .extend(part.triangles.iter().map(|t| t.map(|i| i + offset)));
            }
        }
    }
    if !rest.triangles.is_empty() {
        out.insert(0, (mesh_shape(&rest, path), Vector3::zeros()));
    }
    out.into_iter()
        .enumerate()
        .map(|(k, (shape, c))| Obstacle {
            name: format!("{name}.{k}"),
            shape,
            pose: Pose::from_isometry(&(pose * Translation3::from(c))),
        })
        .collect()
}

/// The goal in the tabletop and mobile domains' words.
fn goal_text(c: &Condition, v: &RestingVocabulary) -> Result<String, BenchmarkError> {
    let join = |head: &str, cs: &[Condition]| -> Result<String, BenchmarkError> {
        let parts = cs
            .iter()
            .map(|c| goal_text(c, v))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(format!("({head} {})", parts.join(" ")))
    };
    match c {
        Condition::And(cs) => join("and", cs),
        Condition::Or(cs) => join("or", cs),
        Condition::Not(inner) => Ok(format!("(not {})", goal_text(inner, v)?)),
        Condition::Atom(a) => {
            let args: Vec<String> = a.args.iter().map(|t| t.name().text.clone()).collect();
            let p = &a.predicate.text;
            if v.resting.contains(p) && args.len() == 2 {
                Ok(format!("(on {} {})", args[0], args[1]))
            } else if v.holding.as_ref() == Some(p) && args.len() == 1 {
                Ok(format!("(holding {})", args[0]))
            } else {
                Err(BenchmarkError::Unsupported(format!(
                    "the goal's `({p} {})` has no counterpart in the tabletop and mobile domains, which express (on x y) and (holding x)",
                    args.join(" ")
                )))
            }
        }
        _ => Err(BenchmarkError::Unsupported(
            "the goal uses a quantifier, an implication or an equality; only conjunctions and disjunctions of (on x y) and (holding x) are planned".into(),
        )),
    }
}

fn show(f: &Fact) -> String {
    if f.1.is_empty() {
        format!("({})", f.0)
    } else {
        format!("({} {})", f.0, f.1.join(" "))
    }
}

/// Builds the scene of a benchmark problem; see the module documentation for the mapping.
pub(super) fn build(
    files: &BenchmarkFiles,
    xml: XmlProblem,
    domain: Domain,
    problem: Problem,
    options: &super::LoadOptions,
    mut warnings: Vec<String>,
) -> Result<BenchmarkProblem, BenchmarkError> {
    let given = &options.names;
    let pddl_names: Vec<String> = domain
        .constants
        .iter()
        .chain(&problem.objects)
        .map(|t| t.name.text.clone())
        .collect();
    let xml_names: Vec<String> = xml.objects.iter().map(|o| o.name.clone()).collect();
    let names = super::names::match_names(&pddl_names, &xml_names, given)
        .map_err(|e| BenchmarkError::Names(format!("{}: {e}", files.xml.display())))?;
    let pddl_of: BTreeMap<&str, &str> = names
        .iter()
        .map(|(p, x)| (x.as_str(), p.as_str()))
        .collect();
    let scene_name = |x: &str| {
        pddl_of
            .get(x)
            .map_or_else(|| x.to_lowercase(), |p| p.to_string())
    };
    for p in &pddl_names {
        if !names.contains_key(p) {
            warnings.push(format!(
                "the PDDL object `{p}` matches no object of {}; it has no geometry",
                files.xml.display()
            ));
        }
    }
    // Meshes, each read once.
    let mut mesh_of: BTreeMap<String, (Mesh, String)> = BTreeMap::new();
    for o in &xml.objects {
        if mesh_of.contains_key(&o.geom) {
            continue;
        }
        let path = files
            .mesh_dirs
            .iter()
            .map(|d| d.join(&o.geom))
            .find(|p| p.is_file())
            .ok_or_else(|| BenchmarkError::Io {
                path: format!("{}:{}", files.xml.display(), o.line),
                message: format!(
                    "the mesh `{}` of `{}` is in none of {}",
                    o.geom,
                    o.name,
                    files
                        .mesh_dirs
                        .iter()
                        .map(|d| d.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        let mesh = meshes::load(&path)?;
        mesh_of.insert(o.geom.clone(), (mesh, path.display().to_string()));
    }
    for o in &xml.objects {
        for s in &o.sop {
            let upright = s.rotation.angle() < 1e-3 && s.axis.z.abs() > 1.0 - 1e-6;
            if !upright || s.distance.abs() > 1e-9 {
                return Err(BenchmarkError::Unsupported(format!(
                    "{}:{}: `{}` has a stable pose other than upright at any turn about z; the planner places objects upright only",
                    files.xml.display(),
                    o.line,
                    o.name
                )));
            }
        }
    }
    // Supports: fixed objects the PDDL names that have a region, movables with a point.
    let supports: BTreeSet<String> = xml
        .objects
        .iter()
        .filter(|o| o.sssp.is_some() && (o.moveable || pddl_of.contains_key(o.name.as_str())))
        .map(|o| o.name.clone())
        .collect();
    let mut movables: Vec<&XmlObject> = xml.objects.iter().filter(|o| o.moveable).collect();
    movables.sort_by(|a, b| a.pose.translation.z.total_cmp(&b.pose.translation.z));
    let mut settled: BTreeMap<String, Isometry3<f64>> = BTreeMap::new();
    for o in &movables {
        let pose = match settle(o, &o.pose, &xml, &settled, &supports) {
            Some((on, p)) => {
                let moved = (p.translation.vector - o.pose.translation.vector).norm();
                if moved > REPORTED_SNAP {
                    warnings.push(format!(
                        "{}:{}: `{}` put on its support `{on}`, moved {:.1} mm (the file's pose does not touch it)",
                        files.xml.display(),
                        o.line,
                        o.name,
                        1e3 * moved
                    ));
                }
                p
            }
            None => {
                warnings.push(format!(
                    "{}:{}: `{}` rests on nothing the PDDL names at the start",
                    files.xml.display(),
                    o.line,
                    o.name
                ));
                o.pose
            }
        };
        settled.insert(o.name.clone(), pose);
    }
    let vocabulary = RestingVocabulary::of(&domain);
    let candidates: Vec<String> = supports.iter().map(|s| scene_name(s)).collect();
    let mut scene = Scene {
        domain: DomainName::Tabletop,
        floor: None,
        robot: RobotSpec {
            name: "fetch".into(),
            base: Pose::default(),
            configuration: crate::tabletop::FETCH_TUCKED
                .iter()
                .map(|(n, v)| (n.to_string(), *v))
                .collect(),
        },
        obstacles: Vec::new(),
        surfaces: Vec::new(),
        objects: Vec::new(),
        held: None,
        points: BTreeMap::new(),
        cameras: BTreeMap::new(),
        goal: Vec::new(),
        stages: Vec::new(),
        feasible: true,
    };
    for o in &xml.objects {
        let (mesh, path) = &mesh_of[&o.geom];
        let name = scene_name(&o.name);
        if !o.moveable {
            let parts = obstacle_parts(&name, mesh, &o.pose, path);
            if let (Some(region), true) = (o.sssp, supports.contains(&o.name)) {
                // The region in the frame of the first part.
                let first = &parts[0];
                let offset = o.pose.inverse() * first.pose.isometry();
                let c = offset.translation.vector;
                scene.surfaces.push(Surface {
                    name: name.clone(),
                    on: first.name.clone(),
                    min: [region.min[0] - c.x, region.min[1] - c.y],
                    max: [region.max[0] - c.x, region.max[1] - c.y],
                    z: Some(region.min[2] - c.z),
                    holds: Holds::Origin,
                });
                if (region.max[2] - region.min[2]).abs() > 1e-9 {
                    warnings.push(format!(
                        "{}:{}: the region of `{}` spans heights {}..{}; objects are placed at its lowest",
                        files.xml.display(),
                        o.line,
                        o.name,
                        region.min[2],
                        region.max[2]
                    ));
                }
            }
            scene.obstacles.extend(parts);
            continue;
        }
        let (shape, c) = movable_shape(mesh, path);
        let shift = Translation3::from(c);
        let pose = settled[&o.name] * shift;
        let grasps = o
            .grasps
            .iter()
            .flat_map(|g| {
                let tool = shift.inverse() * g.template;
                // A free axis through our origin turns as it did about theirs only when the
                // shift lies along it; else the turns are listed.
                match g.axis {
                    Some(a) if c.cross(&a).norm() < 1e-9 => vec![(tool, Some(a))],
                    Some(a) => (0..crate::manipulation::TEMPLATE_TURNS)
                        .map(|k| {
                            let turn = nalgebra::UnitQuaternion::from_axis_angle(
                                &nalgebra::Unit::new_normalize(a),
                                k as f64 * std::f64::consts::TAU
                                    / crate::manipulation::TEMPLATE_TURNS as f64,
                            );
                            (
                                shift.inverse()
                                    * Isometry3::from_parts(Translation3::identity(), turn)
                                    * g.template,
                                None,
                            )
                        })
                        .collect(),
                    None => vec![(tool, None)],
                }
                .into_iter()
                .map(|(tool, axis)| GraspTemplate {
                    tool: Pose::from_isometry(&tool),
                    axis: axis.map(|a| a.into()),
                    kind: g.kind.clone(),
                })
                .collect::<Vec<_>>()
            })
            .collect();
        let stack_at = o.sssp.map(|r| {
            if !is_point(&r) {
                warnings.push(format!(
                    "{}:{}: `{}` takes objects on a region; they are stacked at its centre",
                    files.xml.display(),
                    o.line,
                    o.name
                ));
            }
            let mid = Vector3::from([0, 1, 2].map(|k| 0.5 * (r.min[k] + r.max[k]))) - c;
            mid.into()
        });
        let rests_on =
            symbolic::allowed_supports(&domain, &problem, &vocabulary, &name, &candidates);
        scene.objects.push(Movable {
            attributes: [("benchmark_name".to_string(), o.name.clone().into())].into(),
            grasps,
            stack_at,
            rests_on: Some(rests_on),
            ..Movable::new(name, shape, Pose::from_isometry(&pose))
        });
    }
    separate(&mut scene, &files.xml.display().to_string(), &mut warnings);
    // The goal, its conjuncts one literal each.
    let in_problem = |e: BenchmarkError| {
        BenchmarkError::Unsupported(format!("{}: {e}", files.problem.display()))
    };
    let goal = goal_text(&problem.goal, &vocabulary).map_err(in_problem)?;
    scene.goal = match &problem.goal {
        Condition::And(cs) => cs
            .iter()
            .map(|c| goal_text(c, &vocabulary))
            .collect::<Result<_, _>>()
            .map_err(in_problem)?,
        _ => vec![goal],
    };
    let placement = place_robot(
        &mut scene,
        &xml,
        options.base,
        &files.xml.display().to_string(),
        &mut warnings,
    )?;
    // Numbers the XML allows but a scene does not (a coordinate of a kilometre and more).
    scene.validate().map_err(|(path, message)| {
        BenchmarkError::Unsupported(format!(
            "{}: the scene it describes cannot be planned: {path}: {message}",
            files.xml.display()
        ))
    })?;
    // The start as the geometry gives it, beside the published `:init`.
    let types = Types::new(&domain, &problem);
    let start: BTreeMap<String, Isometry3<f64>> = scene
        .objects
        .iter()
        .map(|o| (o.name.to_lowercase(), o.pose.isometry()))
        .collect();
    let init = symbolic::symbolic_state(&scene, &vocabulary, &types, &domain, &start, None);
    let published: BTreeSet<Fact> = problem
        .init
        .iter()
        .filter_map(|i| match i {
            migu_pddl::ast::InitItem::Fact(a) if vocabulary.decides(&a.predicate.text) => {
                Some(a.fact())
            }
            _ => None,
        })
        .collect();
    for f in published.difference(&init) {
        warnings.push(format!(
            "{}: the published :init holds {} but the geometry does not; the plan is checked from the geometry",
            files.problem.display(),
            show(f)
        ));
    }
    for f in init.difference(&published) {
        warnings.push(format!(
            "{}: the geometry gives {}, which the published :init lacks; the plan is checked from the geometry",
            files.problem.display(),
            show(f)
        ));
    }
    // A long task is solved through the states of a classical plan of it.
    let statics = symbolic::static_facts(&domain, &problem);
    // With the base fixed, within the stack heights the arm can finish.
    let capacities = match (scene.domain, migu_robots::Robot::named("fetch")) {
        (DomainName::Tabletop, Ok(robot)) => {
            crate::manipulation::stack_capacities(&robot, &scene, crate::tabletop::DOMAIN)
        }
        _ => BTreeMap::new(),
    };
    for (surface, k) in &capacities {
        warnings.push(format!(
            "{}: from the fixed base the arm can finish a stack on `{surface}` at most {k} high; the staging plan keeps within it",
            files.xml.display()
        ));
    }
    // Two objects that overlap on two points are never there at once.
    let clashes = crate::manipulation::point_clashes(&scene);
    for c in &clashes {
        warnings.push(format!(
            "{}: {c} at every turn the planner stands them at; the staging plan never has both there",
            files.xml.display()
        ));
    }
    let staging = stages::plan_stages(
        &domain,
        &problem,
        &statics,
        &init,
        &vocabulary,
        &capacities,
        &clashes,
    );
    let infeasible = match staging {
        stages::Staging::Planned(s) => {
            scene.stages = s;
            None
        }
        stages::Staging::Unsolvable if clashes.is_empty() => Some(
            "the benchmark's PDDL task has no plan from the geometric start (the classical planner searched every state it reaches)"
                .to_string(),
        ),
        stages::Staging::Unsolvable => Some(format!(
            "no plan exists: the benchmark's PDDL task has none in which no two objects stand on points where they overlap (the classical planner searched every state it reaches), and {}",
            clashes
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        )),
    };
    // Objects in the way of a move are parked first.
    if infeasible.is_none()
        && let Ok(robot) = migu_robots::Robot::named("fetch")
    {
        let (stages, detours) = crate::manipulation::stages_clear_of_blockers(&robot, &scene, 0);
        scene.stages = stages;
        for d in detours {
            warnings.push(format!("{}: the staging plan: {d}", files.xml.display()));
        }
    }
    Ok(BenchmarkProblem {
        name: files
            .xml
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned(),
        scene,
        domain,
        problem,
        init: init.iter().map(show).collect(),
        names,
        warnings,
        placement,
        vocabulary,
        infeasible,
    })
}

/// How far an object put in the same place as another is moved to free it (m), at most.
const MAX_SEPARATION: f64 = 0.3;

/// Moves an object that the file puts where another already stands (the published clutter
/// problem has two such pairs) to the nearest free spot on the same support, with a warning.
fn separate(scene: &mut Scene, file: &str, warnings: &mut Vec<String>) {
    use crate::geometry::WorldShape;
    let placed = |o: &Movable| WorldShape::new(&o.name, &o.shape, &o.pose.isometry());
    let overlaps = |a: &WorldShape, b: &WorldShape| {
        crate::recheck::depth(&a.shape_pose, &*a.shape, &b.shape_pose, &*b.shape)
            > crate::manipulation::TOUCH_TOLERANCE
    };
    for i in 1..scene.objects.len() {
        let shape = placed(&scene.objects[i]);
        let Some(other) = scene.objects[..i]
            .iter()
            .find(|o| overlaps(&shape, &placed(o)))
        else {
            continue;
        };
        let other = other.name.clone();
        let o = scene.objects[i].clone();
        let at = o.pose.isometry();
        let Some(support) = crate::manipulation::support_of(scene, &o.shape, &at) else {
            continue;
        };
        // Rings of spots a centimetre apart, nearest first.
        let step = 0.01;
        let rings = (MAX_SEPARATION / step) as i32;
        let found = (1..=rings).find_map(|r| {
            (0..8 * r).find_map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / f64::from(8 * r);
                let mut p = at;
                p.translation.x += f64::from(r) * step * a.cos();
                p.translation.y += f64::from(r) * step * a.sin();
                let moved = Movable {
                    pose: Pose::from_isometry(&p),
                    ..o.clone()
                };
                let w = placed(&moved);
                let free = scene
                    .objects
                    .iter()
                    .enumerate()
                    .all(|(j, x)| j == i || !overlaps(&w, &placed(x)));
                let same = crate::manipulation::support_of(scene, &o.shape, &p).as_deref()
                    == Some(support.as_str());
                (free && same).then_some((p, f64::from(r) * step))
            })
        });
        if let Some((p, d)) = found {
            warnings.push(format!(
                "{file}: `{}` stands where `{other}` stands at the start; moved {:.0} mm on `{support}` to the nearest free spot",
                o.name,
                1e3 * d
            ));
            scene.objects[i].pose = Pose::from_isometry(&p);
        }
    }
}

/// Puts Fetch where the benchmark puts its robot (the base pose's x, y and heading) or where
/// `chosen` says, on the floor (the lowest point of the fixed geometry: the published base
/// heights disagree with the tables' feet in several files); the mobile domain when the base
/// may move, a support or object lies beyond the arm's reach from there, or no grasp of an
/// object where it stands has an arm solution clear of the fixed world. Returns the sentence
/// saying so.
fn place_robot(
    scene: &mut Scene,
    xml: &XmlProblem,
    chosen: Option<[f64; 3]>,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<String, BenchmarkError> {
    let robot_xml = xml.robots.first();
    let basepose = robot_xml.map_or_else(Isometry3::identity, |r| r.basepose);
    let floor = scene
        .obstacles
        .iter()
        .map(|o| {
            let w = crate::geometry::WorldShape::new(&o.name, &o.shape, &o.pose.isometry());
            f64::from(w.aabb.mins.z)
        })
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() {
        floor
    } else {
        basepose.translation.z
    };
    let (given, whose) = match chosen {
        Some(b) => (b, "as given"),
        None => (
            [
                basepose.translation.x,
                basepose.translation.y,
                basepose.rotation.euler_angles().2,
            ],
            "the benchmark's base pose",
        ),
    };
    let robot = migu_robots::Robot::named("fetch")
        .map_err(|e| BenchmarkError::Unsupported(e.to_string()))?;
    let reach = robot
        .group(crate::tabletop::DOMAIN.arm_group)
        .ok()
        .and_then(|g| crate::manipulation::arm_reach(&robot, g));
    stand(scene, given, floor);
    let movebase = robot_xml.is_some_and(|r| r.movebase);
    let mut far = farthest(scene, reach.as_ref());
    let mut whose = whose.to_string();
    // The benchmark's base is the PR2's: where Fetch's arm misses a place from it, the
    // nearest base that reaches them all.
    if chosen.is_none() && !movebase && far.is_none() {
        match crate::manipulation::choose_stance(&robot, scene) {
            crate::manipulation::Stance::Given => {}
            crate::manipulation::Stance::Chosen {
                base,
                missed,
                tried,
            } => {
                stand(scene, base, floor);
                far = farthest(scene, reach.as_ref());
                whose = format!(
                    "chosen: from the benchmark's base pose (x {:.3}, y {:.3}, heading {:.1}°) Fetch's arm misses {missed}; this is the pose nearest it, of {tried} tried around the places, from which some grasp has an approach at every object's start and on every surface it may go",
                    given[0],
                    given[1],
                    given[2].to_degrees()
                );
                warnings.push(format!(
                    "{file}: from the benchmark's base pose Fetch's arm misses {missed}: the base stands at x {:.3}, y {:.3}, heading {:.1}° instead (`--base` to choose)",
                    base[0],
                    base[1],
                    base[2].to_degrees()
                ));
            }
            crate::manipulation::Stance::Unreached { missed, tried } => warnings.push(format!(
                "{file}: from the benchmark's base pose Fetch's arm misses {missed}, and so does each of the {tried} poses around the places nearest it: the benchmark's base is kept"
            )),
        }
    }
    let placed = scene.robot.base.isometry();
    let (x, y, yaw) = (
        placed.translation.x,
        placed.translation.y,
        placed.rotation.euler_angles().2,
    );
    // Why the fixed base will not do: beyond the bound, or, within it, an object the arm
    // finds no solution for (one low beside the base).
    let beyond = far.map(|(what, d)| format!("`{what}` lies {d:.2} m beyond the arm's reach"));
    let beyond = beyond.or_else(|| {
        if movebase {
            return None;
        }
        let unreached =
            crate::manipulation::ungraspable_from_base(&robot, scene, crate::tabletop::DOMAIN);
        unreached
            .first()
            .map(|o| format!("no grasp of `{o}` where it stands has an arm solution"))
    });
    let sentence_base = format!(
        "Fetch's base at x {x:.3}, y {y:.3}, heading {:.1}° ({whose}) on the floor at z {floor:.3} (the lowest point of the fixed geometry; the file gives {:.3})",
        yaw.to_degrees(),
        basepose.translation.z
    );
    if movebase || beyond.is_some() {
        scene.floor = Some(open_floor(scene, reach.as_ref()));
        // The base drives with the arm in the carry configuration, inside the footprint:
        // tucked beside the torso, the hand sweeps over a table's edge as the base turns.
        scene.robot.configuration = crate::mobile::CARRY
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .collect();
    }
    let placement = match (&beyond, movebase) {
        (_, true) => {
            scene.domain = DomainName::Mobile;
            format!("{sentence_base}; the base may move: the mobile domain")
        }
        (Some(why), false) => {
            scene.domain = DomainName::Mobile;
            warnings.push(format!(
                "{file}: the benchmark fixes the base, but {why} from it: planned in the mobile domain"
            ));
            format!("{sentence_base}; {why} from there, so the base moves: the mobile domain")
        }
        (None, false) => format!(
            "{sentence_base}; everything within the arm's reach: the tabletop domain, the base fixed"
        ),
    };
    Ok(placement)
}

/// Stands the robot at `[x, y, yaw]` on the floor at `floor`.
fn stand(scene: &mut Scene, [x, y, yaw]: [f64; 3], floor: f64) {
    scene.robot.base = Pose::from_isometry(&Isometry3::from_parts(
        Translation3::new(x, y, floor),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    ));
}

/// The object or surface farthest beyond the arm's reach from the scene's base, and by how
/// much (m), if any lies beyond it by more than [`REACH_MARGIN`].
fn farthest(scene: &Scene, reach: Option<&crate::manipulation::ArmReach>) -> Option<(String, f64)> {
    let r = reach?;
    let base = scene.robot.base.isometry();
    let mut far: Option<(String, f64)> = None;
    let mut consider = |what: &str, p: Point3<f64>| {
        let d = r.beyond(&base, &p);
        if d > REACH_MARGIN && far.as_ref().is_none_or(|(_, e)| d > *e) {
            far = Some((what.to_string(), d));
        }
    };
    for o in &scene.objects {
        consider(&o.name, Point3::from(o.pose.xyz));
    }
    for s in &scene.surfaces {
        if let Some((surf, ob)) = scene.surface(&s.name) {
            // The region's point nearest the base.
            let top = ob.pose.isometry();
            let local = top.inverse() * Point3::from(base.translation.vector);
            let near = Point3::new(
                local.x.clamp(surf.min[0], surf.max[0]),
                local.y.clamp(surf.min[1], surf.max[1]),
                surf.plane(ob),
            );
            consider(&s.name, top * near);
        }
    }
    far
}

/// The floor a benchmark's base may drive on. The files have no floor or walls, so the base
/// may stand anywhere around the furniture: the box around the fixed geometry and the start,
/// grown by how far the base may stand from what its hand holds (the shoulder's offset plus
/// the arm's length, 1 m without a model), so every pose the reach sampler proposes, and a
/// base backing away from a table to turn, lies inside.
fn open_floor(scene: &Scene, reach: Option<&crate::manipulation::ArmReach>) -> Floor {
    let margin = reach.map_or(1.0, |r| {
        let [low, high] = r.shoulder;
        low.coords.xy().norm().max(high.coords.xy().norm()) + r.length
    });
    let b = scene.robot.base.xyz;
    let (mut lo, mut hi) = ([b[0], b[1]], [b[0], b[1]]);
    for o in &scene.obstacles {
        let w = crate::geometry::WorldShape::new(&o.name, &o.shape, &o.pose.isometry());
        lo = [
            lo[0].min(w.aabb.mins.x.into()),
            lo[1].min(w.aabb.mins.y.into()),
        ];
        hi = [
            hi[0].max(w.aabb.maxs.x.into()),
            hi[1].max(w.aabb.maxs.y.into()),
        ];
    }
    Floor {
        min: [lo[0] - margin, lo[1] - margin],
        max: [hi[0] + margin, hi[1] + margin],
    }
}

impl BenchmarkProblem {
    /// Plans the scene ([`plan_scene`](crate::manipulation::plan_scene)), or reports no plan
    /// at once when reading the problem proved there is none.
    pub fn plan(
        &self,
        config: &crate::solver::SolverConfig,
        options: &crate::manipulation::PlanningOptions,
    ) -> crate::Result<crate::manipulation::SceneOutcome> {
        match &self.infeasible {
            Some(reason) => Ok(crate::manipulation::SceneOutcome::NoPlan(
                crate::solver::TampFailure {
                    reason: reason.clone(),
                    statistics: Default::default(),
                },
            )),
            None => crate::manipulation::plan_scene(&self.scene, config, options),
        }
    }

    /// Re-checks a plan of the scene against the benchmark's PDDL model: the symbolic
    /// states the geometry passes through, joined by the benchmark's own actions (found
    /// by the classical planner), and the whole sequence validated from the geometric start
    /// to the published goal.
    pub fn check_plan(&self, plan: &crate::manipulation::ScenePlan) -> symbolic::PlanCheck {
        let types = Types::new(&self.domain, &self.problem);
        let statics = symbolic::static_facts(&self.domain, &self.problem);
        let start: BTreeMap<String, Isometry3<f64>> = self
            .scene
            .objects
            .iter()
            .map(|o| (o.name.to_lowercase(), o.pose.isometry()))
            .collect();
        let states = symbolic::states_of(&start, plan, |poses, held| {
            symbolic::symbolic_state(
                &self.scene,
                &self.vocabulary,
                &types,
                &self.domain,
                poses,
                held,
            )
        });
        let mut steps = Vec::new();
        let mut current = states[0].clone();
        let mut next = 1;
        while next < states.len() {
            let found = (next..states.len()).find_map(|k| {
                symbolic::bridge(&self.domain, &self.problem, &statics, &current, &states[k])
                    .map(|s| (k, s))
            });
            match found {
                Some((k, s)) => {
                    steps.extend(s);
                    current = states[k].clone();
                    next = k + 1;
                }
                None => {
                    return symbolic::PlanCheck {
                        steps: steps.iter().map(|s| s.display()).collect(),
                        valid: false,
                        reason: Some(format!(
                            "no action of the benchmark's domain leads from the state after its step {} to any later state of the plan",
                            steps.len()
                        )),
                    };
                }
            }
        }
        let checked = symbolic::problem_from(&self.problem, &statics, &states[0], None);
        let (valid, reason) = match migu_pddl::validate::validate(&self.domain, &checked, &steps) {
            Ok(Ok(_)) => (true, None),
            Ok(Err(why)) => (false, Some(why.to_string())),
            Err(e) => (false, Some(e.to_string())),
        };
        symbolic::PlanCheck {
            steps: steps.iter().map(|s| s.display()).collect(),
            valid,
            reason,
        }
    }
}
