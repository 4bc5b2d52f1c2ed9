//! The instruction's references, by deterministic rules: "pick up that cup" is one object
//! reference; "put this there" and "move that cup next to this plate" are two, the moved
//! object first and the destination second (the paper's preprocessing step, which it does
//! with a language model). Each reference a person points for is grounded with its own
//! pointing hold, in order.

use serde::Serialize;

/// What the instruction asks of the chosen references.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Relation {
    /// Pick the object up and keep it: `(holding o)`.
    Holding,
    /// Put the object on the destination: `(on o s)`.
    On,
    /// Put the object near the destination: `(near o r_g)`.
    Near,
}

/// What a reference names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// The object acted on (only object candidates can be it).
    Object,
    /// Where it goes (a region or an object).
    Destination,
}

/// One reference of an instruction.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Reference {
    /// The words that make it, such as "that cup" or "here".
    pub phrase: String,
    /// Its role.
    pub role: Role,
    /// Its content words ("cup", "left table"), empty for a bare "this" or "here".
    pub noun: String,
    /// Whether it is deictic ("this", "that", "here", "there"): a gesture picks it.
    pub pointed: bool,
}

/// An instruction split into a relation and its references, the object's first.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Instruction {
    /// What is asked.
    pub relation: Relation,
    /// Whether the relation came from a word of the instruction ("on", "near", ...); when it
    /// did not ("put this there"), the destination's kind decides it.
    pub relation_stated: bool,
    /// The references: one for `Holding`, object then destination otherwise.
    pub references: Vec<Reference>,
}

const DEICTIC: [&str; 6] = ["this", "that", "these", "those", "here", "there"];
const PLACE_DEICTIC: [&str; 2] = ["here", "there"];
// Not "can": it is a category ("put the can here") more often than a request here.
const FILLER: [&str; 16] = [
    "the", "a", "an", "it", "up", "me", "please", "one", "of", "to", "top", "you", "could", "now",
    "and", "over",
];
const MOVE_VERBS: [&str; 8] = [
    "put", "place", "move", "set", "drop", "bring", "carry", "leave",
];
const HOLD_VERBS: [&str; 8] = [
    "pick", "grab", "take", "get", "hold", "lift", "fetch", "hand",
];

/// The relation a preposition starts, and how many words it has.
fn relation_at(words: &[&str], i: usize) -> Option<(Relation, usize)> {
    let w = words[i];
    let next = words.get(i + 1).copied();
    match w {
        "on" if next == Some("top") => Some((Relation::On, 3)), // "on top of"
        "on" | "onto" | "in" | "into" | "inside" => Some((Relation::On, 1)),
        "next" | "close" if next == Some("to") => Some((Relation::Near, 2)),
        "near" | "beside" | "by" | "nearby" | "around" => Some((Relation::Near, 1)),
        _ => None,
    }
}

fn reference(words: &[&str], role: Role) -> Reference {
    let pointed = words.iter().any(|w| DEICTIC.contains(w));
    let noun: Vec<&str> = words
        .iter()
        .copied()
        .filter(|w| !DEICTIC.contains(w) && !FILLER.contains(w))
        .collect();
    Reference {
        phrase: words.join(" "),
        role,
        noun: noun.join(" "),
        pointed,
    }
}

/// Splits an instruction into its relation and references. A sentence with a placing verb
/// ("put", "move", ...) or a destination word ("here", "there", "on", "near", ...) has two
/// references, split at the preposition or the place word; otherwise one object reference
/// to hold.
pub fn parse(text: &str) -> Instruction {
    let lower = text.to_lowercase();
    let words: Vec<&str> = lower
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    let verb = words
        .iter()
        .position(|w| MOVE_VERBS.contains(w) || HOLD_VERBS.contains(w));
    let mut start = verb.map_or(0, |v| v + 1);
    if words.get(start) == Some(&"up") {
        start += 1; // "pick up"
    }
    let mover = verb.is_some_and(|v| MOVE_VERBS.contains(&words[v]));
    // The first preposition after the object phrase, else the first place word.
    let split = (start..words.len())
        .find_map(|i| relation_at(&words, i).map(|(r, n)| (i, i + n, Some(r))))
        .or_else(|| {
            (start + 1..words.len())
                .find(|&i| PLACE_DEICTIC.contains(&words[i]))
                // "over there" is one place.
                .map(|i| i - usize::from(i > start + 1 && words[i - 1] == "over"))
                .map(|i| (i, i, None))
        });
    match split {
        Some((at, dest_from, relation)) if mover || relation.is_some() || at > start => {
            Instruction {
                relation: relation.unwrap_or(Relation::On),
                relation_stated: relation.is_some(),
                references: vec![
                    reference(&words[start..at], Role::Object),
                    reference(&words[dest_from..], Role::Destination),
                ],
            }
        }
        _ => Instruction {
            relation: Relation::Holding,
            relation_stated: true,
            references: vec![reference(&words[start..], Role::Object)],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refs(i: &Instruction) -> Vec<(&str, Role, &str, bool)> {
        i.references
            .iter()
            .map(|r| (r.phrase.as_str(), r.role, r.noun.as_str(), r.pointed))
            .collect()
    }

    #[test]
    fn one_reference_to_hold() {
        let i = parse("Pick up that cup");
        assert_eq!(i.relation, Relation::Holding);
        assert_eq!(refs(&i), vec![("that cup", Role::Object, "cup", true)]);
        let i = parse("grab the red bottle, please");
        assert_eq!(i.relation, Relation::Holding);
        assert_eq!(i.references[0].noun, "red bottle");
        assert!(!i.references[0].pointed);
    }

    #[test]
    fn two_references_split_at_the_preposition() {
        let i = parse("put the apple near here");
        assert_eq!(i.relation, Relation::Near);
        assert_eq!(
            refs(&i),
            vec![
                ("the apple", Role::Object, "apple", false),
                ("here", Role::Destination, "", true)
            ]
        );
        let i = parse("Move that cup next to this plate.");
        assert_eq!(i.relation, Relation::Near);
        assert_eq!(
            refs(&i),
            vec![
                ("that cup", Role::Object, "cup", true),
                ("this plate", Role::Destination, "plate", true)
            ]
        );
        let i = parse("put the bottle on top of the tray");
        assert_eq!(i.relation, Relation::On);
        assert_eq!(i.references[1].noun, "tray");
    }

    proptest::proptest! {
        #[test]
        fn any_text_parses_to_one_or_two_references(text in ".{0,80}") {
            let i = parse(&text);
            proptest::prop_assert!(matches!(i.references.len(), 1 | 2));
            proptest::prop_assert_eq!(i.references[0].role, Role::Object);
            proptest::prop_assert_eq!(i.relation == Relation::Holding, i.references.len() == 1);
        }
    }

    #[test]
    fn a_place_word_alone_is_the_destination() {
        let i = parse("put this there");
        assert_eq!(i.relation, Relation::On);
        assert!(!i.relation_stated);
        assert_eq!(
            refs(&i),
            vec![
                ("this", Role::Object, "", true),
                ("there", Role::Destination, "", true)
            ]
        );
        let i = parse("put that over there");
        assert_eq!(
            refs(&i),
            vec![
                ("that", Role::Object, "", true),
                ("over there", Role::Destination, "", true)
            ]
        );
    }
}
