//! Which scene object each PDDL object is. The benchmark's files name them differently
//! (`d1` and `disc1`, `a` and `block_a`, `bs3` and `stick_blue3`, `red-tray` and
//! `red_tray`); a PDDL name matches an XML name, in order of preference, when they are equal
//! once `-` is read as `_`; when its letters are a word of the XML name and the numbers
//! agree; when its letters are the initials of the XML name's words, in any order; when its
//! letters begin a word of it. Each PDDL name takes its best level, and a match must be
//! one to one; names given explicitly come first.

use super::BenchmarkError;
use std::collections::BTreeMap;

/// Letters and trailing number of a name: `stick_blue3` is (`["stick", "blue"]`, `3`).
fn split(name: &str) -> (Vec<String>, String) {
    let n = name.to_lowercase().replace('-', "_");
    let digits: String = n
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit())
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    let stem = &n[..n.len() - digits.len()];
    let words = stem
        .split('_')
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect();
    (words, digits)
}

/// How well `pddl` matches `xml`: 0 best, `None` no match.
fn level(pddl: &str, xml: &str) -> Option<u8> {
    let norm = |s: &str| s.to_lowercase().replace('-', "_");
    if norm(pddl) == norm(xml) {
        return Some(0);
    }
    let (pw, pn) = split(pddl);
    let (xw, xn) = split(xml);
    if pn != xn || pw.len() != 1 || xw.is_empty() {
        return None;
    }
    let letters = &pw[0];
    if xw.iter().any(|w| w == letters) {
        return Some(1);
    }
    let mut initials: Vec<char> = xw.iter().filter_map(|w| w.chars().next()).collect();
    let mut given: Vec<char> = letters.chars().collect();
    initials.sort_unstable();
    given.sort_unstable();
    if xw.len() > 1 && initials == given {
        return Some(2);
    }
    xw.iter()
        .any(|w| w.starts_with(letters.as_str()))
        .then_some(3)
}

/// The XML name of each PDDL name that matches one (PDDL names that match none are left
/// out); `given` maps PDDL names to XML names explicitly. Ambiguities are errors that name
/// the candidates.
pub fn match_names(
    pddl: &[String],
    xml: &[String],
    given: &BTreeMap<String, String>,
) -> Result<BTreeMap<String, String>, BenchmarkError> {
    let mut out: BTreeMap<String, String> = BTreeMap::new();
    for (p, x) in given {
        if !xml.iter().any(|n| n == x) {
            return Err(BenchmarkError::Names(format!(
                "--name {p}={x}: the scene has no object `{x}`"
            )));
        }
        out.insert(p.to_lowercase(), x.clone());
    }
    for p in pddl {
        if out.contains_key(p) {
            continue;
        }
        let taken: Vec<&String> = out.values().collect();
        let scored: Vec<(u8, &String)> = xml
            .iter()
            .filter(|x| !taken.contains(x))
            .filter_map(|x| level(p, x).map(|l| (l, x)))
            .collect();
        let Some(best) = scored.iter().map(|(l, _)| *l).min() else {
            continue;
        };
        let at_best: Vec<&String> = scored
            .iter()
            .filter(|(l, _)| *l == best)
            .map(|(_, x)| *x)
            .collect();
        if at_best.len() > 1 {
            return Err(BenchmarkError::Names(format!(
                "the PDDL object `{p}` matches several scene objects ({}); give one with --name {p}=NAME",
                at_best
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        out.insert(p.clone(), at_best[0].clone());
    }
    let mut seen: BTreeMap<&String, &String> = BTreeMap::new();
    for (p, x) in &out {
        if let Some(first) = seen.insert(x, p) {
            return Err(BenchmarkError::Names(format!(
                "the PDDL objects `{first}` and `{p}` both match the scene object `{x}`; give one with --name {p}=NAME"
            )));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_benchmark_files_name_match_as_published() {
        let pddl = names(&[
            "peg1", "d1", "d2", "a", "red-tray", "bs1", "rt2", "gt1", "table1",
        ]);
        let xml = names(&[
            "peg1",
            "disc1",
            "disc2",
            "block_a",
            "red_tray",
            "stick_blue1",
            "target_red2",
            "target_green1",
            "stick_green1",
            "table1",
        ]);
        let m = match_names(&pddl, &xml, &BTreeMap::new()).unwrap();
        let get = |p: &str| m.get(p).map(String::as_str);
        assert_eq!(get("d1"), Some("disc1"));
        assert_eq!(get("a"), Some("block_a"));
        assert_eq!(get("red-tray"), Some("red_tray"));
        assert_eq!(get("bs1"), Some("stick_blue1"));
        assert_eq!(get("rt2"), Some("target_red2"));
        assert_eq!(get("gt1"), Some("target_green1"));
        assert_eq!(get("table1"), Some("table1"));
    }

    #[test]
    fn an_ambiguous_name_is_refused_unless_given() {
        let pddl = names(&["s1"]);
        let xml = names(&["stick1", "sphere1"]);
        let e = match_names(&pddl, &xml, &BTreeMap::new()).unwrap_err();
        assert!(e.to_string().contains("`s1` matches several"), "{e}");
        let given = [("s1".to_string(), "sphere1".to_string())].into();
        let m = match_names(&pddl, &xml, &given).unwrap();
        assert_eq!(m["s1"], "sphere1");
    }
}
