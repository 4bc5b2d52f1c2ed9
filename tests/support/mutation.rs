//! Mutations of valid inputs for the property tests of every input format: structural ones
//! of JSON (a field removed, a value of the wrong type, an absurd or negative number, an empty
//! array, an unknown id, an element repeated or dropped) and textual ones of any file
//! (truncation, swapped tokens, a byte replaced, junk, `NaN` and `1e400` for a number).

use proptest::prelude::*;
use serde_json::Value;

/// One change to a JSON document, at the node chosen by `at` (modulo the node count).
#[derive(Debug, Clone)]
pub enum JsonMutation {
    /// Removes the node from its object or array.
    Remove(usize),
    /// Replaces the node with one of [`replacements`].
    Replace(usize, usize),
    /// Repeats an array element, or the first one of an array node.
    Repeat(usize),
    /// Keeps only the first half of an array node.
    Halve(usize),
}

/// One change to a file's text.
#[derive(Debug, Clone)]
pub enum TextMutation {
    /// Keeps the first `n` bytes (modulo the length).
    Truncate(usize),
    /// Swaps two tokens.
    Swap(usize, usize),
    /// Replaces one byte.
    Byte(usize, u8),
    /// Inserts junk.
    Insert(usize, Vec<u8>),
    /// Replaces the k-th number with a non-number or an out-of-range one.
    Number(usize, usize),
}

/// Values a node may be replaced with: wrong types, absurd and negative magnitudes, empty
/// containers, an id nothing has.
pub fn replacements() -> Vec<Value> {
    serde_json::from_str(
        r#"[null, true, "x", "no_such_id", 0, -1, 1e300, -1e300, 1e-300, 123456789012,
            0.5, -0.5, [], {}, [1, 2], [0, 0, 0], {"type": "box"}, 3.0e8, "", 2.5]"#,
    )
    .expect("valid JSON")
}

/// What a number may be replaced with in the text.
const NUMBERS: [&str; 8] = [
    "NaN", "inf", "-inf", "1e400", "-1e400", "1e999999", "0x10", "--1",
];

/// A structural mutation.
pub fn json_mutation() -> impl Strategy<Value = JsonMutation> {
    let n = replacements().len();
    prop_oneof![
        any::<usize>().prop_map(JsonMutation::Remove),
        (any::<usize>(), 0..n).prop_map(|(a, k)| JsonMutation::Replace(a, k)),
        any::<usize>().prop_map(JsonMutation::Repeat),
        any::<usize>().prop_map(JsonMutation::Halve),
    ]
}

/// A textual mutation.
pub fn text_mutation() -> impl Strategy<Value = TextMutation> {
    prop_oneof![
        any::<usize>().prop_map(TextMutation::Truncate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| TextMutation::Swap(a, b)),
        (
            any::<usize>(),
            prop::sample::select(b"{}[]:,\"0-e. \nxa".to_vec())
        )
            .prop_map(|(a, c)| TextMutation::Byte(a, c)),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..6))
            .prop_map(|(a, b)| TextMutation::Insert(a, b)),
        (any::<usize>(), 0..NUMBERS.len()).prop_map(|(a, k)| TextMutation::Number(a, k)),
    ]
}

/// How many nodes the document has (pre-order).
fn count(v: &Value) -> usize {
    1 + match v {
        Value::Array(a) => a.iter().map(count).sum(),
        Value::Object(o) => o.values().map(count).sum(),
        _ => 0,
    }
}

/// The node at pre-order index `k` (0 is the root), with a way to reach its parent.
fn node_mut(v: &mut Value, k: usize) -> Option<&mut Value> {
    if k == 0 {
        return Some(v);
    }
    let mut k = k - 1;
    let children: Vec<&mut Value> = match v {
        Value::Array(a) => a.iter_mut().collect(),
        Value::Object(o) => o.values_mut().collect(),
        _ => return None,
    };
    for c in children {
        let n = count(c);
        if k < n {
            return node_mut(c, k);
        }
        k -= n;
    }
    None
}

/// Removes the child at pre-order index `k` (not the root).
fn remove(v: &mut Value, k: usize) -> bool {
    let mut k = k;
    match v {
        Value::Array(a) => {
            for i in 0..a.len() {
                if k == 0 {
                    a.remove(i);
                    return true;
                }
                k -= 1;
                let n = count(&a[i]);
                if k < n {
                    return remove(&mut a[i], k);
                }
                k -= n;
            }
        }
        Value::Object(o) => {
            let keys: Vec<String> = o.keys().cloned().collect();
            for key in keys {
                if k == 0 {
                    o.remove(&key);
                    return true;
                }
                k -= 1;
                let child = o.get_mut(&key).expect("key listed");
                let n = count(child);
                if k < n {
                    return remove(child, k);
                }
                k -= n;
            }
        }
        _ => {}
    }
    false
}

/// Applies a structural mutation.
pub fn apply_json(doc: &mut Value, m: &JsonMutation) {
    let n = count(doc);
    match m {
        JsonMutation::Remove(at) => {
            remove(doc, at % n);
        }
        JsonMutation::Replace(at, k) => {
            if let Some(node) = node_mut(doc, at % n) {
                *node = replacements()[*k].clone();
            }
        }
        JsonMutation::Repeat(at) => {
            if let Some(Value::Array(a)) = node_mut(doc, at % n)
                && let Some(first) = a.first().cloned()
            {
                a.push(first);
            }
        }
        JsonMutation::Halve(at) => {
            if let Some(Value::Array(a)) = node_mut(doc, at % n) {
                a.truncate(a.len() / 2);
            }
        }
    }
}

/// Applies a textual mutation.
pub fn apply_text(text: &str, m: &TextMutation) -> String {
    let bytes = text.as_bytes();
    let n = bytes.len().max(1);
    let out: Vec<u8> = match m {
        TextMutation::Truncate(i) => bytes[..i % n].to_vec(),
        TextMutation::Swap(a, b) => {
            let mut toks: Vec<&str> = text
                .split_inclusive(|c: char| c.is_whitespace() || ",:[]{}<>\"".contains(c))
                .collect();
            if toks.len() > 1 {
                let (i, j) = (a % toks.len(), b % toks.len());
                toks.swap(i, j);
            }
            toks.concat().into_bytes()
        }
        TextMutation::Byte(i, c) => {
            let mut v = bytes.to_vec();
            if !v.is_empty() {
                v[i % n] = *c;
            }
            v
        }
        TextMutation::Insert(i, junk) => {
            let s = (i % n).min(bytes.len());
            [&bytes[..s], junk, &bytes[s..]].concat()
        }
        TextMutation::Number(k, r) => {
            // The k-th run of digits (with its sign, point and exponent) is replaced.
            let is_num = |c: u8| c.is_ascii_digit() || b".eE+-".contains(&c);
            let starts: Vec<usize> = (0..bytes.len())
                .filter(|&i| bytes[i].is_ascii_digit() && (i == 0 || !is_num(bytes[i - 1])))
                .collect();
            if starts.is_empty() {
                bytes.to_vec()
            } else {
                let s = starts[k % starts.len()];
                let e = (s..bytes.len())
                    .find(|&i| !is_num(bytes[i]))
                    .unwrap_or(bytes.len());
                [&bytes[..s], NUMBERS[*r].as_bytes(), &bytes[e..]].concat()
            }
        }
    };
    String::from_utf8_lossy(&out).into_owned()
}

/// A mutated copy of a JSON document: one or two structural mutations, then, when given, a
/// textual one.
pub fn mutate_json(
    text: &str,
    a: &JsonMutation,
    b: Option<&JsonMutation>,
    t: Option<&TextMutation>,
) -> String {
    let mut doc: Value = serde_json::from_str(text).expect("the seed file is valid JSON");
    apply_json(&mut doc, a);
    if let Some(b) = b {
        apply_json(&mut doc, b);
    }
    let out = serde_json::to_string_pretty(&doc).expect("a JSON value serialises");
    match t {
        Some(t) => apply_text(&out, t),
        None => out,
    }
}
