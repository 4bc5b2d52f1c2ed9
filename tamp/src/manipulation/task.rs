//! A scene as a TAMP task of a domain: the scene's objects, surfaces, goal points and start
//! as PDDL facts with their values, and its goal literals checked against the domain.

use super::value::Value;
use super::world::planar_of;
use super::{DomainSpec, rests_on, support_of};
use crate::errors::{Result, TampError};
use crate::scene::Scene;
use crate::solver::TampProblem;
use std::collections::BTreeMap;

fn pddl_error(file: &str, e: impl std::fmt::Display) -> TampError {
    TampError::Query(format!("{file}: {e}"))
}

/// The task of a scene in `spec`: its domain and streams, the scene's objects, surfaces,
/// points and start (the arm at `start`; in the mobile domain also the base where the scene
/// puts it), and its goal literals. Errors name what is wrong.
pub fn task(scene: &Scene, spec: DomainSpec, start: &[f64]) -> Result<TampProblem<Value>> {
    let domain_file = format!("{}/domain.pddl", spec.name);
    let stream_file = format!("{}/stream.pddl", spec.name);
    let domain = migu_pddl::parse_domain(&domain_file, spec.domain)
        .map_err(|e| pddl_error(&domain_file, e))?;
    let streams = migu_pddl::parse_stream_file(&stream_file, spec.streams)
        .map_err(|e| pddl_error(&stream_file, e))?;
    let mut values = BTreeMap::new();
    let mut objects = Vec::new();
    let mut init = vec!["(HandEmpty)".to_string(), "(CanMove)".into()];
    if spec.mobile {
        objects.push("bq0".to_string());
        init.push("(BConf bq0)".into());
        init.push("(AtBConf bq0)".into());
        values.insert(
            "bq0".to_string(),
            Value::BaseConf {
                xyyaw: planar_of(&scene.robot.base),
            },
        );
    } else {
        objects.push("q0".to_string());
        init.push("(Conf q0)".into());
        init.push("(AtConf q0)".into());
        values.insert("q0".to_string(), Value::Conf { q: start.to_vec() });
    }
    let lower = |s: &str| s.to_lowercase();
    for s in &scene.surfaces {
        objects.push(lower(&s.name));
        init.push(format!("(Surface {})", lower(&s.name)));
        if s.holds == crate::scene::Holds::Origin && s.min == s.max {
            init.push(format!("(Single {})", lower(&s.name)));
        }
    }
    for (name, p) in &scene.points {
        objects.push(lower(name));
        init.push(format!("(Point {})", lower(name)));
        values.insert(
            lower(name),
            Value::Point {
                xyz: p.xyz,
                radius: p.radius,
                on: p.on.clone(),
            },
        );
    }
    let held = scene.held.as_ref().map(|h| lower(&h.object));
    for o in &scene.objects {
        let n = lower(&o.name);
        objects.push(n.clone());
        init.push(format!("(Graspable {n})"));
        for s in &scene.surfaces {
            if scene.may_rest_on(o, &s.name) {
                init.push(format!("(Stackable {n} {})", lower(&s.name)));
            }
        }
        for o2 in &scene.objects {
            if o2.name != o.name && scene.may_rest_on(o, &o2.name) {
                init.push(format!("(Support {n} {})", lower(&o2.name)));
            }
        }
        if let Some(h) = scene.held.as_ref().filter(|_| held.as_deref() == Some(&n)) {
            let g = format!("g0-{n}");
            objects.push(g.clone());
            init.push(format!("(Grasp {n} {g})"));
            init.push(format!("(AtGrasp {n} {g})"));
            init.retain(|f| f != "(HandEmpty)");
            values.insert(
                g,
                Value::Grasp {
                    grasp: h.grasp.clone(),
                    kind: "given".into(),
                },
            );
            continue;
        }
        let p = format!("p0-{n}");
        objects.push(p.clone());
        init.push(format!("(Pose {n} {p})"));
        init.push(format!("(AtPose {n} {p})"));
        if let Some(s) = support_of(scene, &o.shape, &o.pose.isometry()) {
            init.push(format!("(Supported {n} {p} {})", lower(&s)));
        }
        values.insert(
            p,
            Value::Pose {
                pose: o.pose.clone(),
            },
        );
    }
    // Objects resting on objects at the start.
    for o in &scene.objects {
        for o2 in &scene.objects {
            if o.name != o2.name && rests_on(&o.shape, &o.pose.isometry(), o2, &o2.pose.isometry())
            {
                let (a, b) = (lower(&o.name), lower(&o2.name));
                init.push(format!("(SupportedBy {a} p0-{a} {b} p0-{b})"));
            }
        }
    }
    if scene.goal.is_empty() {
        return Err(TampError::Query("the scene has no goal".into()));
    }
    // Each literal alone first, so that an error names `goal[i]` and its column, not a
    // place in generated text.
    let head = format!(
        "(define (problem scene) (:domain {})\n(:objects {})\n(:init {})\n(:goal (and\n",
        domain.name.text,
        objects.join(" "),
        init.join(" ")
    );
    for (index, literal) in scene.goal.iter().enumerate() {
        let goal_error = |column: Option<usize>, message: String| TampError::Goal {
            index,
            literal: literal.clone(),
            column,
            message,
        };
        let text = format!("{head}{literal}\n)))\n");
        let located = |e: migu_pddl::PddlError| match e {
            migu_pddl::PddlError::Syntax {
                line,
                column,
                message,
                ..
            }
            | migu_pddl::PddlError::Unsupported {
                line,
                column,
                message,
                ..
            } => goal_error((line == 4).then_some(column), message),
            other => goal_error(None, other.to_string()),
        };
        let problem = migu_pddl::parse_problem("goal", &text).map_err(located)?;
        if matches!(&problem.goal, migu_pddl::ast::Condition::And(cs) if cs.is_empty()) {
            return Err(goal_error(
                None,
                "expected a literal such as `(on bottle left)`".into(),
            ));
        }
        migu_pddl::check::check_problem(&domain, &problem).map_err(|e| match located(e) {
            TampError::Goal {
                index,
                literal,
                column,
                message,
            } => TampError::Goal {
                index,
                literal,
                column,
                message: format!("not a goal of the {} domain: {message}", spec.name),
            },
            other => other,
        })?;
    }
    let text = format!(
        "(define (problem scene) (:domain {})\n(:objects {})\n(:init {})\n(:goal (and {})))\n",
        domain.name.text,
        objects.join(" "),
        init.join(" "),
        scene.goal.join(" ")
    );
    let problem =
        migu_pddl::parse_problem("scene goal", &text).map_err(|e| pddl_error("the goal", e))?;
    migu_pddl::check::check_problem(&domain, &problem).map_err(|e| {
        TampError::Query(format!(
            "the scene's goal is not a goal of the {} domain: {e}",
            spec.name
        ))
    })?;
    let stages = scene
        .stages
        .iter()
        .enumerate()
        .map(|(k, literals)| {
            let text = format!("{head}{}\n)))\n", literals.join(" "));
            let stage = migu_pddl::parse_problem("stage", &text)
                .and_then(|p| migu_pddl::check::check_problem(&domain, &p).map(|()| p.goal))
                .map_err(|e| {
                    TampError::Query(format!(
                        "stages[{k}]: not a goal of the {} domain: {e}",
                        spec.name
                    ))
                })?;
            Ok(stage)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(TampProblem {
        domain,
        streams,
        problem,
        values,
        stages,
    })
}
