//! Execute or clarify: a one-step belief-space decision between executing the most likely
//! hypothesis and asking one yes/no attribute question first.

use std::collections::BTreeMap;

/// A yes/no question: does the intended candidate have `attribute` = `value`?
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Query {
    /// The attribute (colour, size, shape, relative position, ...).
    pub attribute: String,
    /// The value asked about.
    pub value: String,
    /// The question to say, such as "Do you mean the red one?".
    pub question: String,
}

/// Rewards and costs of the decision.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DecisionParams {
    /// Share of belief kept when pruning unlikely hypotheses.
    pub keep: f64,
    /// Reward of executing with the right hypothesis, R_success.
    pub reward: f64,
    /// Cost of asking, C_query.
    pub query_cost: f64,
}

impl Default for DecisionParams {
    fn default() -> Self {
        DecisionParams {
            keep: 0.9,
            reward: 1.0,
            query_cost: 0.1,
        }
    }
}

/// What to do.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "action", rename_all = "lowercase")]
pub enum Decision {
    /// Execute the hypothesis.
    Execute {
        /// Candidate index.
        hypothesis: usize,
        /// V_exec.
        value: f64,
    },
    /// Ask first.
    Ask {
        /// The question.
        query: Query,
        /// V_query of the best question.
        value: f64,
        /// V_exec, for comparison.
        execute_value: f64,
    },
}

/// The smallest set of most likely hypotheses holding at least `keep` of the belief,
/// renormalised; others get zero. Ties in belief are broken by index.
pub fn prune(belief: &[f64], keep: f64) -> Vec<f64> {
    let mut order: Vec<usize> = (0..belief.len()).collect();
    order.sort_by(|&a, &b| belief[b].total_cmp(&belief[a]).then(a.cmp(&b)));
    let total: f64 = belief.iter().sum();
    let mut out = vec![0.0; belief.len()];
    let mut acc = 0.0;
    for &i in &order {
        if acc >= keep * total - 1e-12 && acc > 0.0 {
            break;
        }
        out[i] = belief[i];
        acc += belief[i];
    }
    let s: f64 = out.iter().sum();
    if s > 0.0 {
        out.iter_mut().for_each(|b| *b /= s);
    }
    out
}

/// The most likely hypothesis (lowest index on ties) and V_exec = b(h*) R.
pub fn execute_value(belief: &[f64], reward: f64) -> (usize, f64) {
    let (i, b) = belief
        .iter()
        .enumerate()
        .fold(
            (0, f64::NEG_INFINITY),
            |acc, (i, &b)| if b > acc.1 { (i, b) } else { acc },
        );
    (i, b.max(0.0) * reward)
}

/// The belief after answer `yes` (or no) to "has `attribute` = `value`", and that answer's
/// probability, under the deterministic answer model.
pub fn update(
    belief: &[f64],
    attrs: &[BTreeMap<String, String>],
    attribute: &str,
    value: &str,
    yes: bool,
) -> (Vec<f64>, f64) {
    let lik = |i: usize| {
        let phi = attrs
            .get(i)
            .and_then(|a| a.get(attribute))
            .is_some_and(|v| v == value);
        if phi == yes { 1.0 } else { 0.0 }
    };
    let joint: Vec<f64> = belief.iter().enumerate().map(|(i, b)| lik(i) * b).collect();
    let p: f64 = joint.iter().sum();
    let post = if p > 0.0 {
        joint.iter().map(|j| j / p).collect()
    } else {
        belief.to_vec()
    };
    (post, p)
}

/// V_query of one question.
pub fn query_value(
    belief: &[f64],
    attrs: &[BTreeMap<String, String>],
    attribute: &str,
    value: &str,
    p: &DecisionParams,
) -> f64 {
    let mut v = -p.query_cost;
    for yes in [true, false] {
        let (post, py) = update(belief, attrs, attribute, value, yes);
        if py > 0.0 {
            v += py * execute_value(&post, p.reward).1;
        }
    }
    v
}

/// The lower-case words of a text.
pub(crate) fn words_of(text: &str) -> Vec<String> {
    text.to_lowercase()
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(String::from)
        .collect()
}

/// Whether `words` state an attribute value: every word of it is one of them.
pub(crate) fn states(words: &[String], value: &str) -> bool {
    let mut vws = value.split_whitespace().peekable();
    vws.peek().is_some() && vws.all(|vw| words.iter().any(|w| *w == vw.to_lowercase()))
}

/// Every question that splits the retained candidates into two non-empty groups, for
/// attributes the instruction does not already name.
pub fn queries(
    belief: &[f64],
    attrs: &[BTreeMap<String, String>],
    instruction: &str,
) -> Vec<Query> {
    let words = words_of(instruction);
    let retained: Vec<usize> = (0..belief.len()).filter(|&i| belief[i] > 0.0).collect();
    let mut names: Vec<&String> = retained
        .iter()
        .filter_map(|&i| attrs.get(i))
        .flat_map(|a| a.keys())
        .collect();
    names.sort();
    names.dedup();
    let mut out = Vec::new();
    for name in names {
        let values: Vec<&String> = retained
            .iter()
            .filter_map(|&i| attrs.get(i).and_then(|a| a.get(name)))
            .collect();
        // Named in the instruction: the attribute or one of its values is a word of it.
        let named = words.iter().any(|w| w == &name.to_lowercase())
            || values.iter().any(|v| states(&words, v));
        if named {
            continue;
        }
        let mut distinct = values.clone();
        distinct.sort();
        distinct.dedup();
        for v in distinct {
            let yes = retained
                .iter()
                .filter(|&&i| attrs.get(i).and_then(|a| a.get(name)) == Some(v))
                .count();
            if yes > 0 && yes < retained.len() {
                out.push(Query {
                    attribute: name.clone(),
                    value: v.clone(),
                    question: phrase(name, v),
                });
            }
        }
    }
    out
}

/// "Do you mean the red one?" / "Do you mean the one on the left?".
pub fn phrase(attribute: &str, value: &str) -> String {
    match attribute {
        "relative_position" | "position" | "relative position" => {
            format!("Do you mean the one on the {value}?")
        }
        _ => format!("Do you mean the {value} one?"),
    }
}

/// Prunes the belief, then executes or asks the best question, whichever is worth more.
pub fn decide(
    belief: &[f64],
    attrs: &[BTreeMap<String, String>],
    instruction: &str,
    p: &DecisionParams,
) -> (Decision, Vec<f64>) {
    let b = prune(belief, p.keep);
    let (h, v_exec) = execute_value(&b, p.reward);
    let mut best: Option<(f64, Query)> = None;
    for q in queries(&b, attrs, instruction) {
        let v = query_value(&b, attrs, &q.attribute, &q.value, p);
        if best.as_ref().is_none_or(|(bv, _)| v > *bv) {
            best = Some((v, q));
        }
    }
    let decision = match best {
        Some((v, query)) if v > v_exec => Decision::Ask {
            query,
            value: v,
            execute_value: v_exec,
        },
        _ => Decision::Execute {
            hypothesis: h,
            value: v_exec,
        },
    };
    (decision, b)
}
