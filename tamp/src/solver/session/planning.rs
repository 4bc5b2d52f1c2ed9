//! Planning calls and plan checks: the planning task over real and optimistic facts, the
//! support-tracking replay of a plan, and the final checks of a bound plan.

use super::*;
use crate::solver::optimistic::Optimistic;

impl<V: Clone + 'static> Session<'_, V> {
    /// Searches the planning task over real facts and, if given, optimistic ones, within
    /// `max_expansions` if given. With optimistic facts, motions the domain splits are
    /// searched in halves; a pair in the plan becomes its action over a new optimistic
    /// instance of its stream, added to `opt` (see [`halves`](super::halves)).
    pub fn search(
        &mut self,
        mut opt: Option<&mut Optimistic>,
        max_expansions: Option<u64>,
    ) -> Option<IdPlan> {
        let t0 = Instant::now();
        self.stats.searches += 1;
        let split = opt.as_ref().and(self.split.as_ref());
        let problem = self.planning_problem(opt.as_deref().map(|o| &o.facts), split.is_some());
        let domain = split.map_or(&self.planning_domain, |s| &s.domain);
        let halves: Vec<halves::Halves> = split.map_or_else(Vec::new, |s| s.halves.clone());
        let remaining = self.config.time_limit.saturating_sub(self.start.elapsed());
        let cfg = SearchConfig {
            algorithm: Algorithm::Lama,
            time_limit: Some(remaining),
            max_expansions,
            anytime: false,
        };
        let result = migu_pddl::solve(domain, &problem, &cfg);
        if let Ok(r) = &result {
            crate::solver::trace(|| {
                format!(
                    "search: {} objects, {} init, {:?} in {:.1} ms: {}",
                    problem.objects.len(),
                    problem.init.len(),
                    (
                        r.statistics.facts,
                        r.statistics.operators,
                        r.statistics.axioms
                    ),
                    t0.elapsed().as_secs_f64() * 1e3,
                    r.plan
                        .as_ref()
                        .map_or("none".into(), |p| p.len().to_string())
                )
            });
        }
        self.stats.search_seconds += t0.elapsed().as_secs_f64();
        let steps = match result {
            Ok(sol) => sol.plan?,
            Err(e) => {
                // The task is built from checked parts; an error here is a solver bug.
                debug_assert!(false, "planning task rejected: {e}");
                return None;
            }
        };
        let mut plan = Vec::new();
        let mut begun: Option<(usize, Vec<Obj>)> = None;
        for s in steps {
            let args = s
                .args
                .iter()
                .map(|n| self.objects.id(n))
                .collect::<Option<Vec<_>>>()?;
            if let Some(h) = halves.iter().position(|h| h.begin == s.action) {
                begun = Some((h, args));
                continue;
            }
            if let Some(h) = halves.iter().position(|h| h.end == s.action) {
                let (b, first) = begun.take().filter(|(b, _)| *b == h)?;
                let opt = opt.as_deref_mut()?;
                plan.push(self.join_halves(&halves[b], &first, &args, opt)?);
                continue;
            }
            let a = self
                .task
                .domain
                .actions
                .iter()
                .position(|x| x.name.text == s.action)?;
            plan.push((a, args));
        }
        Some(plan)
    }

    /// The action a begin-end pair of halves stands for, its trajectory a placeholder of a new
    /// optimistic instance of the motion's stream.
    fn join_halves(
        &mut self,
        h: &halves::Halves,
        begin: &[Obj],
        end: &[Obj],
        opt: &mut Optimistic,
    ) -> Option<(usize, Vec<Obj>)> {
        let s = self.streams.iter().position(|x| x.name == h.stream)?;
        let mut args: Vec<Option<Obj>> = h
            .args
            .iter()
            .map(|from| match *from {
                halves::ArgFrom::Begin(i) => begin.get(i).copied(),
                halves::ArgFrom::End(i) => end.get(i).copied(),
                halves::ArgFrom::Output(_) => None,
            })
            .collect();
        let inputs = h
            .inputs
            .iter()
            .map(|&i| args[i])
            .collect::<Option<Vec<Obj>>>()?;
        let level = self.instance_level(s, &inputs);
        let outputs = self.push_optimistic(opt, s, inputs, None, level);
        for (slot, from) in args.iter_mut().zip(&h.args) {
            if let halves::ArgFrom::Output(j) = *from {
                *slot = outputs.get(j).copied();
            }
        }
        Some((h.action, args.into_iter().collect::<Option<Vec<_>>>()?))
    }

    /// The planning task over real facts and `opt`; with `halves`, for the domain whose
    /// motions are split (no motion half done at the start or the end).
    pub(super) fn planning_problem(&self, opt: Option<&FactBase>, halves: bool) -> Problem {
        let p = &self.task.problem;
        let mut objects = p.objects.clone();
        let known: FxHashSet<&str> = p
            .objects
            .iter()
            .chain(&self.task.domain.constants)
            .map(|o| o.name.text.as_str())
            .collect();
        for o in 0..self.objects.len() as Obj {
            let n = self.objects.name(o);
            if !known.contains(n) {
                objects.push(Typed::untyped(n));
            }
        }
        let mut init = Vec::new();
        let mut push = |pred: &str, args: &[Obj]| {
            init.push(InitItem::Fact(Atom {
                predicate: Name::new(pred),
                args: args
                    .iter()
                    .map(|&o| Term::Const(Name::new(self.objects.name(o))))
                    .collect(),
                span: Default::default(),
            }))
        };
        for base in [Some(&self.init_state), Some(&self.real), opt]
            .into_iter()
            .flatten()
        {
            for (pr, a) in base.iter_sorted() {
                if self.declared.contains(&pr) {
                    push(self.preds.name(pr), a);
                }
            }
        }
        let mut failed: Vec<&Fact> = self
            .tests
            .iter()
            .filter(|(_, v)| !**v)
            .map(|(f, _)| f)
            .collect();
        failed.retain(|(p, _)| self.declared.contains(p));
        failed.sort();
        for (pr, a) in failed {
            push(&failed_name(self.preds.name(*pr)), a);
        }
        let mut goal = rewrite_condition(&p.goal, &self.oracle_names());
        if halves {
            let idle = Atom {
                predicate: Name::new(halves::IDLE),
                args: Vec::new(),
                span: Default::default(),
            };
            init.push(InitItem::Fact(idle.clone()));
            goal = Condition::And(vec![goal, Condition::Atom(idle)]);
        }
        Problem {
            name: p.name.clone(),
            domain: p.domain.clone(),
            requirements: p.requirements.clone(),
            objects,
            init,
            goal,
            metric: None,
            source: p.source.clone(),
            warnings: Vec::new(),
        }
    }

    pub(super) fn oracle_names(&self) -> FxHashSet<String> {
        self.oracles
            .keys()
            .map(|&p| self.preds.name(p).to_string())
            .collect()
    }

    pub(super) fn logic<'s>(&'s self, opt: Option<&'s FactBase>) -> Logic<'s, V> {
        Logic::new(
            &self.task.domain,
            &self.preds,
            &self.kinds,
            &self.objects,
            &self.types,
            Facts {
                real: &self.real,
                optimistic: opt,
                tests: &self.tests,
            },
        )
    }

    /// Replays a plan on the lifted model. Optimistically: the needs of every step and of the
    /// goal, `None` if some step does not apply. Otherwise: `Some(vec![])` iff the plan is valid
    /// on real facts alone.
    pub fn replay(&self, plan: &IdPlan, opt: Option<&FactBase>) -> Option<Vec<PlacedNeed>> {
        let optimistic = opt.is_some();
        let logic = self.logic(opt);
        let mut state = self.init_state.clone();
        let mut out = Vec::new();
        for (a, args) in plan {
            let action = &self.task.domain.actions[*a];
            let env = logic.bind(action, args);
            logic.new_state();
            let needs = logic.prove(&action.precondition, true, &env, &state, optimistic)?;
            let (next, more) = logic.apply(action, &env, &state, optimistic);
            for need in needs.into_iter().chain(more) {
                out.push(PlacedNeed {
                    need,
                    state: state.clone(),
                });
            }
            state = next;
        }
        logic.new_state();
        let needs = logic.prove(
            &self.task.problem.goal,
            true,
            &FxHashMap::default(),
            &state,
            optimistic,
        )?;
        out.extend(needs.into_iter().map(|need| PlacedNeed {
            need,
            state: state.clone(),
        }));
        Some(out)
    }

    /// A solution's steps over object ids; `None` when a step names an unknown action or
    /// object.
    pub fn id_plan(&self, steps: &[super::super::TampStep]) -> Option<IdPlan> {
        let actions = &self.task.domain.actions;
        steps
            .iter()
            .map(|st| {
                let a = actions
                    .iter()
                    .position(|x| x.name.text.eq_ignore_ascii_case(&st.action))?;
                let args: Option<Vec<Obj>> = st.args.iter().map(|n| self.objects.id(n)).collect();
                Some((a, args?))
            })
            .collect()
    }

    /// Makes the state after `plan` (from the current start) the start: the next stage of a
    /// staged solve plans from there.
    pub fn advance(&mut self, plan: &IdPlan) {
        let logic = self.logic(None);
        let mut state = self.init_state.clone();
        for (a, args) in plan {
            let action = &self.task.domain.actions[*a];
            let env = logic.bind(action, args);
            logic.new_state();
            state = logic.apply(action, &env, &state, false).0;
        }
        drop(logic);
        self.init_state = state;
    }

    /// The problem of going on from the current start (moved on by [`advance`](Self::advance)):
    /// the problem's objects and the values the start holds, with the facts about them
    /// (certified by streams, or tests that passed), and every such value by name. A fresh
    /// session of it plans the next stage of a staged solve.
    pub fn state_problem(&self) -> (Problem, std::collections::BTreeMap<String, V>) {
        let problem = self.real_problem(&Vec::new());
        let mut values = self.task.values.clone();
        for t in &problem.objects {
            if let Some(o) = self.objects.id(&t.name.text)
                && let Some(crate::stream::Object::Value(v)) = self.objects.real(o)
            {
                values
                    .entry(t.name.text.to_lowercase())
                    .or_insert_with(|| v.clone());
            }
        }
        (problem, values)
    }

    /// Checks a plan over real objects on real facts, then with the PDDL validator on the
    /// original domain (costs from the function implementations), and packages it.
    pub fn finish(&mut self, plan: &IdPlan) -> Result<TampSolution<V>, String> {
        match self.replay(plan, None) {
            Some(n) if n.is_empty() => {}
            _ => return Err("the bound plan does not hold on real facts".into()),
        }
        let steps: Vec<PlanStep> = plan
            .iter()
            .map(|(a, args)| PlanStep {
                action: self.task.domain.actions[*a].name.text.clone(),
                args: args
                    .iter()
                    .map(|&o| self.objects.name(o).to_string())
                    .collect(),
                line: 0,
            })
            .collect();
        let problem = self.real_problem(plan);
        let cost = match migu_pddl::validate::validate(&self.task.domain, &problem, &steps) {
            Ok(Ok(v)) => v.cost,
            Ok(Err(why)) => return Err(format!("the PDDL validator rejects the plan: {why}")),
            Err(e) => return Err(format!("the PDDL validator could not run: {e}")),
        };
        let mut values = BTreeMap::new();
        for (_, args) in plan {
            for &o in args {
                if let Some(Object::Value(v)) = self.objects.real(o) {
                    values.insert(self.objects.name(o).to_string(), v.clone());
                }
            }
        }
        Ok(TampSolution {
            steps: steps
                .into_iter()
                .map(|s| TampStep {
                    action: s.action,
                    args: s.args,
                })
                .collect(),
            values,
            cost,
            statistics: self.stats.clone(),
        })
    }

    /// The problem over real facts and evaluated tests, with function values for the plan.
    pub(super) fn real_problem(&self, plan: &IdPlan) -> Problem {
        let mut problem = self.planning_problem(None, false);
        problem.goal = self.task.problem.goal.clone();
        problem.metric = self.task.problem.metric.clone();
        // Only the problem's objects, the values the start holds (a stage's start: where the
        // stages before left things) and the plan's arguments matter to the plan's checks;
        // the other values would only slow the validator's quantifiers down.
        let mut keep: FxHashSet<String> = self
            .task
            .problem
            .objects
            .iter()
            .chain(&self.task.domain.constants)
            .map(|o| o.name.text.clone())
            .collect();
        for (_, args) in plan {
            keep.extend(args.iter().map(|&o| self.objects.name(o).to_string()));
        }
        for (_, args) in self.init_state.iter_sorted() {
            keep.extend(args.iter().map(|&o| self.objects.name(o).to_string()));
        }
        problem.objects.retain(|o| keep.contains(&o.name.text));
        problem.init.retain(|i| match i {
            InitItem::Fact(a) => {
                !a.predicate.text.ends_with("__failed")
                    && a.args.iter().all(|t| keep.contains(&t.name().text))
            }
            _ => true,
        });
        let mut tests: Vec<&Fact> = self
            .tests
            .iter()
            .filter(|(_, v)| **v)
            .map(|(f, _)| f)
            .collect();
        tests.sort();
        for (p, args) in tests {
            let relevant = args.iter().all(|&o| keep.contains(self.objects.name(o)));
            if self.declared.contains(p) && relevant {
                problem.init.push(InitItem::Fact(self.atom(*p, args)));
            }
        }
        for item in &self.task.problem.init {
            if let InitItem::Value(..) = item {
                problem.init.push(item.clone());
            }
        }
        // Function values of the plan's cost terms.
        let mut seen = FxHashSet::default();
        for (a, args) in plan {
            let action = &self.task.domain.actions[*a];
            let env: FxHashMap<String, Obj> = action
                .params
                .iter()
                .zip(args)
                .map(|(p, &o)| (p.name.text.clone(), o))
                .collect();
            effect_functions(&action.effect, &mut |f| {
                if f.args.is_empty() && f.predicate.text == "total-cost" {
                    return;
                }
                let Some(Implementation::Function { eval, .. }) =
                    self.registry.get(&f.predicate.text)
                else {
                    return;
                };
                let Some(ids) = f
                    .args
                    .iter()
                    .map(|t| match t {
                        Term::Var(v) => env.get(&v.text).copied(),
                        Term::Const(c) => self.objects.id(&c.text),
                    })
                    .collect::<Option<Vec<Obj>>>()
                else {
                    return;
                };
                if seen.insert((f.predicate.text.clone(), ids.clone())) {
                    let objs: Vec<Object<V>> = ids.iter().map(|&o| self.to_object(o)).collect();
                    let atom = Atom {
                        predicate: f.predicate.clone(),
                        args: ids
                            .iter()
                            .map(|&o| Term::Const(Name::new(self.objects.name(o))))
                            .collect(),
                        span: Default::default(),
                    };
                    problem.init.push(InitItem::Value(atom, eval(&objs)));
                }
            });
        }
        problem
    }

    pub(super) fn atom(&self, p: u32, args: &[Obj]) -> Atom {
        Atom {
            predicate: Name::new(self.preds.name(p)),
            args: args
                .iter()
                .map(|&o| Term::Const(Name::new(self.objects.name(o))))
                .collect(),
            span: Default::default(),
        }
    }
}
