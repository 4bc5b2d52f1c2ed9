//! Motions in two halves for the optimistic search.
//!
//! An optimistic motion for every pair of configurations grows as their square: a few
//! thousand IK solutions make millions of placeholder trajectories, and every search grounds
//! each of them with its collision axioms. A motion action whose trajectory is an output of
//! a *leaf* stream (one no generator reads, such as `plan-free-motion`) is therefore split,
//! in the optimistic search only, into a `begin` half that leaves the start and an `end` half
//! that arrives at the goal: 2N operators instead of N². A begin-end pair in a found plan
//! becomes the original action again, over a new placeholder trajectory of a new optimistic
//! instance of the stream, so the replay and the skeleton see what they always saw. Nothing
//! may happen between two halves (a global idle fact), and trajectories already computed keep
//! their whole action.

use super::{Domain, FxHashSet, Name, Signature, Term};
use migu_pddl::ast::{Action, Atom, Condition, Effect};
use migu_pddl::stream::StreamFile;

/// The fact that no motion is half done.
pub(super) const IDLE: &str = "migu__idle";

/// Where an argument of the original action comes from in a begin-end pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ArgFrom {
    /// The begin half's argument at this position.
    Begin(usize),
    /// The end half's argument at this position.
    End(usize),
    /// The stream output at this position (a new placeholder).
    Output(usize),
}

/// One motion action split in two.
#[derive(Debug, Clone)]
pub(super) struct Halves {
    /// The action, an index into the task's domain.
    pub action: usize,
    /// The stream whose output the trajectory is (its name).
    pub stream: String,
    /// The begin half's name.
    pub begin: String,
    /// The end half's name.
    pub end: String,
    /// Where each parameter of the action comes from.
    pub args: Vec<ArgFrom>,
    /// The action parameter each stream input is.
    pub inputs: Vec<usize>,
}

/// The planning domain with its motions split, and what was split.
#[derive(Debug, Clone)]
pub(super) struct SplitDomain {
    pub domain: Domain,
    pub halves: Vec<Halves>,
}

/// Splits the motion actions of `planning` (the domain the planner sees), given the stream
/// file and which of its streams are leaves. `None` when no action can be split.
pub(super) fn split(
    planning: &Domain,
    file: &StreamFile,
    leaf: &dyn Fn(&str) -> bool,
) -> Option<SplitDomain> {
    let mut changed: FxHashSet<String> = FxHashSet::default();
    for a in &planning.actions {
        super::effect_atoms(&a.effect, &mut |at| {
            changed.insert(at.predicate.text.clone());
        });
    }
    let derived: FxHashSet<&str> = planning
        .derived
        .iter()
        .map(|d| d.head.name.text.as_str())
        .collect();
    let fixed = |c: &Condition| {
        let mut ps = Vec::new();
        condition_predicates(c, &mut ps);
        ps.iter()
            .all(|p| !changed.contains(*p) && !derived.contains(p))
    };
    let mut halves = Vec::new();
    let mut added: Vec<Action> = Vec::new();
    let mut mids: Vec<Signature> = Vec::new();
    for (k, action) in planning.actions.iter().enumerate() {
        let Some((h, begin, end, mid)) = file
            .streams
            .iter()
            .filter(|s| !s.is_test() && leaf(&s.name.text))
            .find_map(|s| split_action(k, action, s, &fixed))
        else {
            continue;
        };
        halves.push(h);
        added.extend([begin, end]);
        mids.push(mid);
    }
    if halves.is_empty() {
        return None;
    }
    let mut domain = planning.clone();
    let idle = Condition::Atom(atom(IDLE, &[]));
    for a in &mut domain.actions {
        a.precondition = Condition::And(vec![a.precondition.clone(), idle.clone()]);
    }
    domain.actions.extend(added);
    domain.predicates.push(Signature {
        name: Name::new(IDLE),
        params: Vec::new(),
    });
    domain.predicates.extend(mids);
    Some(SplitDomain { domain, halves })
}

/// The streams whose optimistic instances the halves replace: every action that reads what
/// they certify is split on them, and the goal does not read it.
pub(super) fn replaced_streams(
    domain: &Domain,
    goal: &Condition,
    file: &StreamFile,
    halves: &[Halves],
) -> Vec<String> {
    let mut out = Vec::new();
    for s in &file.streams {
        let name = &s.name.text;
        if !halves.iter().any(|h| &h.stream == name) {
            continue;
        }
        let certified: Vec<&str> = s
            .certified
            .iter()
            .map(|c| c.predicate.text.as_str())
            .collect();
        let reads = |c: &Condition| {
            let mut ps = Vec::new();
            condition_predicates(c, &mut ps);
            ps.iter().any(|p| certified.contains(p))
        };
        let whole_readers = domain.actions.iter().enumerate().any(|(k, a)| {
            reads(&a.precondition) && !halves.iter().any(|h| h.action == k && &h.stream == name)
        });
        if !whole_readers && !reads(goal) {
            out.push(name.clone());
        }
    }
    out
}

/// The halves of `action` on stream `s`, its mid-motion predicate, if the action moves along
/// an output of `s` it does nothing else with.
fn split_action(
    k: usize,
    action: &Action,
    s: &migu_pddl::stream::StreamDecl,
    fixed: &dyn Fn(&Condition) -> bool,
) -> Option<(Halves, Action, Action, Signature)> {
    let params: Vec<&str> = action.params.iter().map(|p| p.name.text.as_str()).collect();
    let conjuncts = conjuncts(&action.precondition);
    // The witness: a precondition atom the stream certifies, its inputs and outputs all
    // parameters of the action.
    let (inputs, outputs) = conjuncts.iter().find_map(|c| {
        let Condition::Atom(a) = c else { return None };
        s.certified
            .iter()
            .find_map(|cert| bind_stream(s, cert, a, &params))
    })?;
    let output_vars: Vec<&str> = outputs.iter().map(|&i| params[i]).collect();
    let stream_vars: Vec<&str> = s
        .inputs
        .iter()
        .chain(&s.outputs)
        .map(|n| n.text.as_str())
        .collect();
    let to_action = |t: &Term| -> Term {
        match t {
            Term::Var(v) => match stream_vars.iter().position(|x| *x == v.text) {
                Some(i) if i < inputs.len() => Term::Var(Name::new(params[inputs[i]])),
                Some(i) => Term::Var(Name::new(params[outputs[i - inputs.len()]])),
                None => t.clone(),
            },
            other => other.clone(),
        }
    };
    let certified: Vec<Atom> = s
        .certified
        .iter()
        .map(|c| Atom {
            args: c.args.iter().map(to_action).collect(),
            ..c.clone()
        })
        .collect();
    // What the action asks of the trajectory: the stream's facts, or that something does not
    // hold of it (a fresh placeholder has no failed test). Anything else keeps it whole.
    let mut kept: Vec<Condition> = Vec::new();
    for c in conjuncts {
        let mentions = vars(&c).iter().any(|v| output_vars.contains(&v.as_str()));
        match &c {
            _ if !mentions => kept.push(c),
            Condition::Atom(a) if certified.iter().any(|c| same(c, a)) => {}
            Condition::Not(_) => {}
            _ => return None,
        }
    }
    // The stream's domain stands for the trajectory: what the motion needs of its ends.
    kept.extend(s.domain.iter().map(|d| {
        Condition::Atom(Atom {
            args: d.args.iter().map(to_action).collect(),
            ..d.clone()
        })
    }));
    let effects = effects(&action.effect)?;
    if effects.iter().any(|(_, a)| {
        atom_vars(a)
            .iter()
            .any(|v| output_vars.contains(&v.as_str()))
    }) {
        return None;
    }
    // The end half's own parameters: made true by the action, never deleted, and asked only
    // in static facts, so checking them after the begin half changes nothing.
    let ends: Vec<&str> = params
        .iter()
        .copied()
        .filter(|p| !output_vars.contains(p))
        .filter(|p| {
            effects
                .iter()
                .any(|(add, a)| *add && atom_vars(a).iter().any(|v| v == p))
                && !effects
                    .iter()
                    .any(|(add, a)| !*add && atom_vars(a).iter().any(|v| v == p))
                && kept
                    .iter()
                    .filter(|c| vars(c).iter().any(|v| v == p))
                    .all(fixed)
        })
        .collect();
    if ends.is_empty() {
        return None;
    }
    let at_end = |vs: Vec<String>| vs.iter().any(|v| ends.contains(&v.as_str()));
    let (end_pre, begin_pre): (Vec<Condition>, Vec<Condition>) =
        kept.into_iter().partition(|c| at_end(vars(c)));
    let (end_eff, begin_eff): (Vec<Change>, Vec<Change>) =
        effects.into_iter().partition(|(_, a)| at_end(atom_vars(a)));
    let mut used_at_end: FxHashSet<String> = end_pre.iter().flat_map(vars).collect();
    used_at_end.extend(end_eff.iter().flat_map(|(_, a)| atom_vars(a)));
    let typed = |p: &str| action.params.iter().find(|t| t.name.text == p).cloned();
    let begin_params: Vec<&str> = params
        .iter()
        .copied()
        .filter(|p| !output_vars.contains(p) && !ends.contains(p))
        .collect();
    let shared: Vec<&str> = begin_params
        .iter()
        .copied()
        .filter(|p| used_at_end.contains(*p))
        .collect();
    let end_params: Vec<&str> = params
        .iter()
        .copied()
        .filter(|p| ends.contains(p) || shared.contains(p))
        .collect();
    let name = &action.name.text;
    let mid_name = format!("migu__mid__{name}");
    let mid = atom(&mid_name, &shared);
    let idle = atom(IDLE, &[]);
    // Each half asks for one token and gives the other: idle, then mid-motion, then idle.
    let half =
        |prefix: &str, ps: &[&str], pre: Vec<Condition>, eff: Vec<Change>, token: (Atom, Atom)| {
            let (asked, given) = token;
            Action {
                name: Name::new(format!("migu__{prefix}__{name}")),
                params: ps.iter().filter_map(|p| typed(p)).collect(),
                precondition: Condition::And(
                    pre.into_iter()
                        .chain([Condition::Atom(asked.clone())])
                        .collect(),
                ),
                effect: Effect::And(
                    eff.into_iter()
                        .map(|(add, a)| {
                            if add {
                                Effect::Add(a)
                            } else {
                                Effect::Delete(a)
                            }
                        })
                        .chain([Effect::Delete(asked), Effect::Add(given)])
                        .collect(),
                ),
            }
        };
    let begin = half(
        "begin",
        &begin_params,
        begin_pre,
        begin_eff,
        (idle.clone(), mid.clone()),
    );
    let end = half("end", &end_params, end_pre, end_eff, (mid, idle));
    let args = params
        .iter()
        .map(|p| {
            if let Some(j) = output_vars.iter().position(|o| o == p) {
                ArgFrom::Output(j)
            } else if let Some(j) = begin_params.iter().position(|b| b == p) {
                ArgFrom::Begin(j)
            } else {
                ArgFrom::End(end_params.iter().position(|e| e == p).unwrap_or(0))
            }
        })
        .collect();
    let signature = Signature {
        name: Name::new(mid_name),
        params: shared.iter().filter_map(|p| typed(p)).collect(),
    };
    let halves = Halves {
        action: k,
        stream: s.name.text.clone(),
        begin: begin.name.text.clone(),
        end: end.name.text.clone(),
        args,
        inputs,
    };
    Some((halves, begin, end, signature))
}

/// The action parameters of the stream's inputs and outputs when `cert`, certified by `s`,
/// matches the precondition atom `a` with every input and output a parameter.
fn bind_stream(
    s: &migu_pddl::stream::StreamDecl,
    cert: &Atom,
    a: &Atom,
    params: &[&str],
) -> Option<(Vec<usize>, Vec<usize>)> {
    if cert.predicate.text != a.predicate.text || cert.args.len() != a.args.len() {
        return None;
    }
    let slot = |var: &Name| -> Option<usize> {
        let at = cert
            .args
            .iter()
            .position(|t| matches!(t, Term::Var(v) if v.text == var.text))?;
        match &a.args[at] {
            Term::Var(v) => params.iter().position(|p| *p == v.text),
            Term::Const(_) => None,
        }
    };
    let inputs = s.inputs.iter().map(slot).collect::<Option<Vec<_>>>()?;
    let outputs = s.outputs.iter().map(slot).collect::<Option<Vec<_>>>()?;
    Some((inputs, outputs))
}

/// An atom over variables or constants named as written.
fn atom(predicate: &str, args: &[&str]) -> Atom {
    Atom {
        predicate: Name::new(predicate),
        args: args
            .iter()
            .map(|a| {
                if a.starts_with('?') {
                    Term::Var(Name::new(*a))
                } else {
                    Term::Const(Name::new(*a))
                }
            })
            .collect(),
        span: Default::default(),
    }
}

/// Whether two atoms are written alike (wherever they were written).
fn same(a: &Atom, b: &Atom) -> bool {
    a.predicate.text == b.predicate.text
        && a.args.len() == b.args.len()
        && a.args.iter().zip(&b.args).all(|(x, y)| {
            matches!(
                (x, y),
                (Term::Var(_), Term::Var(_)) | (Term::Const(_), Term::Const(_))
            ) && x.name().text == y.name().text
        })
}

/// The top-level conjuncts of a condition.
fn conjuncts(c: &Condition) -> Vec<Condition> {
    match c {
        Condition::And(cs) => cs.iter().flat_map(conjuncts).collect(),
        other => vec![other.clone()],
    }
}

/// An effect: whether the atom is added (else deleted), and the atom.
type Change = (bool, Atom);

/// The effects as (added, atom), `None` when one is conditional or universal.
fn effects(e: &Effect) -> Option<Vec<Change>> {
    match e {
        Effect::And(es) => {
            let mut out = Vec::new();
            for e in es {
                out.extend(effects(e)?);
            }
            Some(out)
        }
        Effect::Add(a) => Some(vec![(true, a.clone())]),
        Effect::Delete(a) => Some(vec![(false, a.clone())]),
        Effect::Numeric(..) => Some(Vec::new()),
        Effect::Forall(..) | Effect::When(..) => None,
    }
}

/// The variables of an atom.
fn atom_vars(a: &Atom) -> Vec<String> {
    a.args
        .iter()
        .filter_map(|t| match t {
            Term::Var(v) => Some(v.text.clone()),
            Term::Const(_) => None,
        })
        .collect()
}

/// The free variables of a condition.
fn vars(c: &Condition) -> Vec<String> {
    c.free_variables(&[]).into_iter().map(|n| n.text).collect()
}

/// The predicates a condition reads.
fn condition_predicates<'a>(c: &'a Condition, out: &mut Vec<&'a str>) {
    c.for_each_atom(&mut |a| out.push(&a.predicate.text));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files() -> (Domain, StreamFile) {
        let domain = migu_pddl::parse_domain(
            "domain.pddl",
            include_str!("../../../../domains/tabletop/domain.pddl"),
        )
        .unwrap();
        let file = migu_pddl::parse_stream_file(
            "stream.pddl",
            include_str!("../../../../domains/tabletop/stream.pddl"),
        )
        .unwrap();
        (domain, file)
    }

    fn tabletop() -> SplitDomain {
        let (domain, file) = files();
        split(&domain, &file, &|s| s.starts_with("plan-")).unwrap()
    }

    fn action<'a>(d: &'a Domain, name: &str) -> &'a Action {
        d.actions.iter().find(|a| a.name.text == name).unwrap()
    }

    fn params(a: &Action) -> Vec<&str> {
        a.params.iter().map(|p| p.name.text.as_str()).collect()
    }

    #[test]
    fn a_motion_splits_into_leaving_its_start_and_reaching_its_goal() {
        let sd = tabletop();
        let names: Vec<&str> = sd.halves.iter().map(|h| h.begin.as_str()).collect();
        assert_eq!(
            names,
            ["migu__begin__move_free", "migu__begin__move_holding"]
        );
        let d = &sd.domain;
        // The free motion: its start, then its goal; nothing of the trajectory is left.
        assert_eq!(params(action(d, "migu__begin__move_free")), ["?q1"]);
        assert_eq!(params(action(d, "migu__end__move_free")), ["?q2"]);
        // The held object and grasp go from one half to the other.
        assert_eq!(
            params(action(d, "migu__begin__move_holding")),
            ["?q1", "?o", "?g"]
        );
        assert_eq!(
            params(action(d, "migu__end__move_holding")),
            ["?q2", "?o", "?g"]
        );
        let free = &sd.halves[0];
        assert_eq!(
            free.args,
            [ArgFrom::Begin(0), ArgFrom::End(0), ArgFrom::Output(0)]
        );
        assert_eq!(free.inputs, [0, 1]);
        // Every whole action waits for a motion in halves to end.
        for a in ["pick", "place", "move_free"] {
            let mut ps = Vec::new();
            condition_predicates(&action(d, a).precondition, &mut ps);
            assert!(ps.contains(&IDLE), "{a}");
        }
    }

    #[test]
    fn an_action_that_keeps_its_trajectory_stays_whole() {
        // `pick` reads the IK's trajectory, which is no leaf stream's: never split.
        let sd = tabletop();
        assert!(sd.halves.iter().all(|h| h.action != 2 && h.action != 3));
        // With no leaf stream, nothing is split.
        let (domain, file) = files();
        assert!(split(&domain, &file, &|_| false).is_none());
    }
}
