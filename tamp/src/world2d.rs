//! PDDLStream's 2D `continuous_tamp` world: a gripper above a line, 2 x 2 blocks on
//! regions of the line. Streams for its unchanged `domain.pddl` and `stream.pddl`, the
//! problem as a JSON file, and an independent geometric replay of plans.

use crate::solver::{TampProblem, TampSolution};
use crate::stream::{Batch, FnGenerator, Object, Registry, StreamError, read_input, read_symbol};
use migu_pddl::ast::{Atom, Condition, InitItem, Metric, Name, NumExpr, Problem, Term, Typed};
use migu_pddl::source::Source;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Block width and height.
pub const BLOCK: f64 = 2.0;
/// Height of a configuration above a grasped block's centre.
const GRASP_OFFSET: f64 = 1.0;
/// Height at which the gripper travels between columns.
const TRAVEL_HEIGHT: f64 = 6.0;

/// The domain file, as PDDLStream ships it.
pub const DOMAIN: &str = include_str!("../../domains/continuous_tamp/domain.pddl");
/// The stream file, as PDDLStream ships it.
pub const STREAMS: &str = include_str!("../../domains/continuous_tamp/stream.pddl");

/// A value of the 2D world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Value2d {
    /// A block's centre.
    Pose {
        /// (x, y).
        xy: [f64; 2],
    },
    /// A block's centre relative to the gripper.
    Grasp {
        /// (dx, dy).
        offset: [f64; 2],
    },
    /// The gripper's position.
    Conf {
        /// (x, y).
        xy: [f64; 2],
    },
    /// A polyline of gripper positions.
    Traj {
        /// The waypoints.
        path: Vec<[f64; 2]>,
    },
}

/// A 2D problem: blocks on a line, regions as intervals, a goal region per block.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World2d {
    /// Blocks by name: the x of each centre (resting on the line).
    pub blocks: BTreeMap<String, f64>,
    /// Regions by name: [low, high] along the line.
    pub regions: BTreeMap<String, [f64; 2]>,
    /// The gripper's start, where it must end.
    pub robot: [f64; 2],
    /// Which region each goal block must end in.
    pub goal: BTreeMap<String, String>,
    /// Whether the problem has a solution.
    #[serde(default = "yes")]
    pub feasible: bool,
}

fn yes() -> bool {
    true
}

fn xy(o: &Object<Value2d>) -> [f64; 2] {
    match o.value() {
        Some(v) => point_of(v).unwrap_or([f64::NAN, f64::NAN]),
        None => [f64::NAN, f64::NAN],
    }
}

fn point_of(v: &Value2d) -> Option<[f64; 2]> {
    match v {
        Value2d::Pose { xy } | Value2d::Conf { xy } => Some(*xy),
        Value2d::Grasp { offset } => Some(*offset),
        Value2d::Traj { .. } => None,
    }
}

/// Input `k` of a stream or test as a point (a pose, configuration or grasp offset).
fn xy_in(stream: &str, inputs: &[Object<Value2d>], k: usize) -> Result<[f64; 2], StreamError> {
    read_input(
        stream,
        inputs,
        k,
        "a pose, configuration or grasp",
        point_of,
    )
}

impl World2d {
    /// Reads a world; errors name the field.
    pub fn from_json(file: &str, text: &str) -> Result<World2d, crate::TampError> {
        let bad = |path: String, message: String| crate::TampError::Scene {
            file: file.to_string(),
            path,
            message,
        };
        let de = &mut serde_json::Deserializer::from_str(text);
        let w: World2d = serde_path_to_error::deserialize(de)
            .map_err(|e| bad(e.path().to_string(), e.into_inner().to_string()))?;
        for (b, r) in &w.goal {
            if !w.blocks.contains_key(b) {
                return Err(bad(format!("goal.{b}"), format!("no block named `{b}`")));
            }
            if !w.regions.contains_key(r) {
                return Err(bad(format!("goal.{b}"), format!("no region named `{r}`")));
            }
        }
        for (r, [lo, hi]) in &w.regions {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(bad(
                    format!("regions.{r}"),
                    "expected [low, high] with low < high".into(),
                ));
            }
        }
        Ok(w)
    }

    fn region(&self, name: &str) -> Option<[f64; 2]> {
        self.regions.get(name).copied()
    }

    /// The TAMP task: PDDLStream's domain and streams, this world's objects and goal.
    pub fn task(&self) -> Result<TampProblem<Value2d>, migu_pddl::PddlError> {
        let domain = migu_pddl::parse_domain("continuous_tamp/domain.pddl", DOMAIN)?;
        let streams = migu_pddl::parse_stream_file("continuous_tamp/stream.pddl", STREAMS)?;
        let fact = |p: &str, args: &[&str]| {
            InitItem::Fact(Atom {
                predicate: Name::new(p),
                args: args.iter().map(|a| Term::Const(Name::new(*a))).collect(),
                span: Default::default(),
            })
        };
        let mut objects = vec![Typed::untyped("r"), Typed::untyped("q0")];
        let mut init = vec![
            fact("robot", &["r"]),
            fact("canmove", &["r"]),
            fact("handempty", &["r"]),
            fact("conf", &["q0"]),
            fact("atconf", &["r", "q0"]),
        ];
        init.push(InitItem::Value(
            Atom {
                predicate: Name::new("cost"),
                args: Vec::new(),
                span: Default::default(),
            },
            1.0,
        ));
        let mut values = BTreeMap::new();
        values.insert("q0".to_string(), Value2d::Conf { xy: self.robot });
        for r in self.regions.keys() {
            let r = r.to_lowercase();
            objects.push(Typed::untyped(&r));
            init.push(fact("region", &[&r]));
        }
        for (b, x) in &self.blocks {
            let b = b.to_lowercase();
            let p = format!("p0-{b}");
            objects.push(Typed::untyped(&b));
            objects.push(Typed::untyped(&p));
            init.push(fact("block", &[&b]));
            init.push(fact("pose", &[&b, &p]));
            init.push(fact("atpose", &[&b, &p]));
            for r in self.regions.keys() {
                init.push(fact("placeable", &[&b, &r.to_lowercase()]));
            }
            values.insert(
                p,
                Value2d::Pose {
                    xy: [*x, BLOCK / 2.0],
                },
            );
        }
        let mut goal: Vec<Condition> = self
            .goal
            .iter()
            .map(|(b, r)| {
                Condition::Atom(Atom {
                    predicate: Name::new("in"),
                    args: vec![Term::Const(Name::new(b)), Term::Const(Name::new(r))],
                    span: Default::default(),
                })
            })
            .collect();
        goal.push(Condition::Atom(Atom {
            predicate: Name::new("atconf"),
            args: vec![Term::Const(Name::new("r")), Term::Const(Name::new("q0"))],
            span: Default::default(),
        }));
        let problem = Problem {
            name: Name::new("world2d"),
            domain: domain.name.clone(),
            requirements: Vec::new(),
            objects,
            init,
            goal: Condition::And(goal),
            metric: Some(Metric {
                minimize: true,
                expr: NumExpr::Fluent(Atom {
                    predicate: Name::new("total-cost"),
                    args: Vec::new(),
                    span: Default::default(),
                }),
            }),
            source: Source::memory(),
            warnings: Vec::new(),
        };
        Ok(TampProblem {
            domain,
            streams,
            problem,
            values,
            stages: Vec::new(),
        })
    }

    /// Solver settings that suit this world: its streams cost microseconds, so one skeleton
    /// attempt per search (more would retry plans anchored on bad poses, see the notes).
    pub fn config(
        seed: u64,
        algorithm: crate::solver::SolverAlgorithm,
    ) -> crate::solver::SolverConfig {
        crate::solver::SolverConfig {
            seed,
            algorithm,
            attempts_per_search: 1,
            ..Default::default()
        }
    }

    /// The stream implementations.
    pub fn registry(&self) -> Registry<Value2d> {
        let regions: BTreeMap<String, [f64; 2]> = self
            .regions
            .iter()
            .map(|(k, v)| (k.to_lowercase(), *v))
            .collect();
        let mut reg = Registry::new();
        let sample_regions = regions.clone();
        reg.stream("s-region", 2, 1, move |call| {
            let region = sample_regions
                .get(read_symbol(call.stream, call.inputs, 1)?)
                .copied();
            let mut rng = ChaCha8Rng::seed_from_u64(call.seed);
            Ok(Box::new(FnGenerator(move || match region {
                Some([lo, hi]) if hi - lo >= BLOCK => {
                    let x = rng.random_range(lo + BLOCK / 2.0..=hi - BLOCK / 2.0);
                    Batch::one(vec![Value2d::Pose {
                        xy: [x, BLOCK / 2.0],
                    }])
                }
                _ => Batch::done(),
            })))
        });
        reg.stream("s-grasp", 1, 1, |_| {
            Ok(Box::new(FnGenerator(|| {
                Batch::last(vec![Value2d::Grasp {
                    offset: [0.0, -GRASP_OFFSET],
                }])
            })))
        });
        reg.stream("s-ik", 3, 1, |call| {
            let p = xy_in(call.stream, call.inputs, 1)?;
            let g = xy_in(call.stream, call.inputs, 2)?;
            Ok(Box::new(FnGenerator(move || {
                Batch::last(vec![Value2d::Conf {
                    xy: [p[0] - g[0], p[1] - g[1]],
                }])
            })))
        });
        reg.stream("s-motion", 2, 1, |call| {
            let a = xy_in(call.stream, call.inputs, 0)?;
            let b = xy_in(call.stream, call.inputs, 1)?;
            Ok(Box::new(FnGenerator(move || {
                let path = vec![a, [a[0], TRAVEL_HEIGHT], [b[0], TRAVEL_HEIGHT], b];
                Batch::last(vec![Value2d::Traj { path }])
            })))
        });
        reg.test("t-cfree", 4, |name, i| {
            Ok(i[0] == i[2]
                || (xy_in(name, i, 1)?[0] - xy_in(name, i, 3)?[0]).abs() >= BLOCK - 1e-9)
        });
        let contain_regions = regions;
        reg.test("t-region", 3, move |name, i| {
            let x = xy_in(name, i, 1)?[0];
            let region = contain_regions.get(read_symbol(name, i, 2)?);
            Ok(region.is_some_and(|[lo, hi]| {
                lo - 1e-9 <= x - BLOCK / 2.0 && x + BLOCK / 2.0 <= hi + 1e-9
            }))
        });
        reg.function("dist", 2, |i| {
            let (a, b) = (xy(&i[0]), xy(&i[1]));
            (a[0] - b[0]).hypot(a[1] - b[1])
        });
        reg.function("duration", 1, |i| match i[0].value() {
            Some(Value2d::Traj { path }) => path
                .windows(2)
                .map(|w| (w[0][0] - w[1][0]).hypot(w[0][1] - w[1][1]))
                .sum(),
            _ => 0.0,
        });
        reg
    }

    /// Re-simulates a plan geometrically, independently of the streams: every motion sampled
    /// at 0.01, blocks never overlapping, held blocks above the line, pick and place
    /// configurations consistent with poses and grasps, and the goal reached.
    pub fn replay(&self, plan: &TampSolution<Value2d>) -> Result<(), crate::ReplayError> {
        self.replay_steps(plan).map_err(crate::ReplayError)
    }

    fn replay_steps(&self, plan: &TampSolution<Value2d>) -> Result<(), String> {
        let mut blocks: BTreeMap<String, [f64; 2]> = self
            .blocks
            .iter()
            .map(|(b, x)| (b.to_lowercase(), [*x, BLOCK / 2.0]))
            .collect();
        let mut conf = self.robot;
        let mut held: Option<(String, [f64; 2])> = None;
        let get = |name: &str| -> Result<[f64; 2], String> {
            match plan.value(name) {
                Some(Value2d::Pose { xy } | Value2d::Conf { xy }) => Ok(*xy),
                Some(Value2d::Grasp { offset }) => Ok(*offset),
                _ if name == "q0" => Ok(self.robot),
                _ => self
                    .blocks
                    .iter()
                    .find(|(b, _)| format!("p0-{}", b.to_lowercase()) == name)
                    .map(|(_, x)| [*x, BLOCK / 2.0])
                    .ok_or_else(|| format!("`{name}` has no position")),
            }
        };
        let near = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6;
        let overlaps = |a: [f64; 2], b: [f64; 2]| {
            (a[0] - b[0]).abs() < BLOCK - 1e-6 && (a[1] - b[1]).abs() < BLOCK - 1e-6
        };
        for (k, step) in plan.steps.iter().enumerate() {
            let at = |m: String| format!("step {} ({}): {m}", k + 1, step.action);
            let a = &step.args;
            match step.action.as_str() {
                "move" => {
                    let (q1, q2) = (get(&a[1])?, get(&a[3])?);
                    let Some(Value2d::Traj { path }) = plan.value(&a[2]) else {
                        return Err(at(format!("`{}` is not a trajectory", a[2])));
                    };
                    if !near(path[0], q1)
                        || !near(*path.last().unwrap_or(&q1), q2)
                        || !near(conf, q1)
                    {
                        return Err(at("the trajectory does not join the configurations".into()));
                    }
                    for w in path.windows(2) {
                        let n =
                            ((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / 0.01).ceil() as usize;
                        for i in 0..=n.max(1) {
                            let t = i as f64 / n.max(1) as f64;
                            let q = [
                                w[0][0] + t * (w[1][0] - w[0][0]),
                                w[0][1] + t * (w[1][1] - w[0][1]),
                            ];
                            if let Some((b, g)) = &held {
                                let c = [q[0] + g[0], q[1] + g[1]];
                                if c[1] < BLOCK / 2.0 - 1e-6 {
                                    return Err(at(format!("held `{b}` goes below the line")));
                                }
                                if let Some((o, _)) = blocks.iter().find(|(_, p)| overlaps(c, **p))
                                {
                                    return Err(at(format!("held `{b}` hits `{o}`")));
                                }
                            }
                            if let Some((o, _)) = blocks.iter().find(|(_, p)| {
                                (q[0] - p[0]).abs() < BLOCK / 2.0 - 1e-6
                                    && q[1] < p[1] + BLOCK / 2.0 - 1e-6
                            }) {
                                return Err(at(format!("the gripper hits `{o}`")));
                            }
                        }
                    }
                    conf = q2;
                }
                "pick" | "place" => {
                    let (b, p, g, q) = (a[1].clone(), get(&a[2])?, get(&a[3])?, get(&a[4])?);
                    if !near(conf, q) || !near([q[0] + g[0], q[1] + g[1]], p) {
                        return Err(at("configuration, grasp and pose disagree".into()));
                    }
                    if step.action == "pick" {
                        if blocks.get(&b).is_none_or(|x| !near(*x, p)) || held.is_some() {
                            return Err(at(format!(
                                "`{b}` is not at that pose, or the hand is full"
                            )));
                        }
                        blocks.remove(&b);
                        held = Some((b, g));
                    } else {
                        if held.as_ref().is_none_or(|(h, _)| *h != b) {
                            return Err(at(format!("`{b}` is not held")));
                        }
                        if (p[1] - BLOCK / 2.0).abs() > 1e-6 {
                            return Err(at(format!("`{b}` is not placed on the line")));
                        }
                        if let Some((o, _)) = blocks.iter().find(|(_, x)| overlaps(p, **x)) {
                            return Err(at(format!("`{b}` is placed into `{o}`")));
                        }
                        blocks.insert(b, p);
                        held = None;
                    }
                }
                other => return Err(at(format!("unknown action `{other}`"))),
            }
        }
        for (b, r) in &self.goal {
            let [lo, hi] = self.region(r).unwrap_or([0.0, 0.0]);
            let x = blocks.get(&b.to_lowercase()).map(|p| p[0]);
            if x.is_none_or(|x| x - BLOCK / 2.0 < lo - 1e-6 || x + BLOCK / 2.0 > hi + 1e-6) {
                return Err(format!("the goal fails: `{b}` is not in `{r}`"));
            }
        }
        if !near(conf, self.robot) {
            return Err("the goal fails: the gripper is not back at its start".into());
        }
        Ok(())
    }
}
