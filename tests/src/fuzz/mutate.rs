//! The mutations: structured ones on a valid file's JSON tree (fields dropped, duplicated,
//! renamed, given the wrong type, NaN, ±inf, huge and negative numbers, empty and long arrays,
//! deep nesting, long strings, corrupt base64) and raw ones on its bytes (bits flipped, bytes
//! that are not UTF-8, ranges cut, repeated or truncated).

use base64::Engine as _;
use rand::{Rng, RngExt};
use serde_json::{Map, Value};

/// How long the long arrays are: most are 1 000 elements, one in [`LONG_EVERY`] of them
/// 10 000 and one in [`HUGE_EVERY`] 10^6 (the input a parser must refuse without a runaway
/// allocation), each within a budget of text ([`SHORT_BYTES`], [`LONG_BYTES`], [`HUGE_BYTES`])
/// so that the inputs themselves stay a few MB. Parsing a long array costs milliseconds, so
/// they are drawn rarely enough that a million inputs per parser take minutes.
const SHORT_ARRAY: usize = 1_000;
const LONG_ARRAY: usize = 10_000;
const HUGE_ARRAY: usize = 1_000_000;
const LONG_EVERY: u32 = 50;
const HUGE_EVERY: u32 = 10_000;
const SHORT_BYTES: usize = 16 << 10;
const LONG_BYTES: usize = 1 << 20;
const HUGE_BYTES: usize = 48 << 20;

/// What stands in a tree for a long array until the text is written: a string no valid file
/// holds, replaced in the text by the array (its element's text repeated), so that a long
/// array is neither cloned element by element nor serialised twice.
const LONG_MARK: &str = "\u{1}long array\u{1}";

/// How deep the deep nesting of a tree goes (serde_json's limit is 128); raw mutations nest
/// [`DEEP_TEXT`] deep.
const DEEP: usize = 200;
const DEEP_TEXT: usize = 50_000;

/// A mutated input from `seed` (a valid file, its text and its JSON tree when it has one).
pub fn mutate(rng: &mut impl Rng, text: &str, tree: Option<&Value>) -> Vec<u8> {
    match (tree, rng.random_range(0..10u32)) {
        (Some(tree), 0..=6) => {
            let mut v = tree.clone();
            let mut long = None;
            for _ in 0..rng.random_range(1..=3u32) {
                long = mutate_tree(rng, &mut v);
                if long.is_some() {
                    // An array grew long: no more mutations, and no indentation (it would
                    // multiply the text).
                    break;
                }
            }
            // Written into a buffer of about the seed's size (no growth by doubling).
            let mut buf = Vec::with_capacity(text.len() + text.len() / 2);
            let written = if long.is_some() || rng.random_bool(0.7) {
                serde_json::to_writer(&mut buf, &v)
            } else {
                serde_json::to_writer_pretty(&mut buf, &v)
            };
            let mut out = match written {
                Ok(()) => String::from_utf8(buf).unwrap_or_default(),
                Err(_) => String::new(),
            };
            if rng.random_bool(0.2) {
                out = special_number(rng, &out);
            }
            if rng.random_bool(0.1) {
                out = duplicate_key(rng, &out);
            }
            if let Some(long) = long {
                out = long.write_into(&out);
            }
            out.into_bytes()
        }
        _ => mutate_bytes(rng, text.as_bytes()),
    }
}

/// A mutated share link from a valid one: `head` (what precedes `s=`), its scenario's JSON text
/// and tree, and the whole link `raw`. Six in ten are a mutated scenario, well encoded; one in
/// 500 a 10 MB link; the rest the link's bytes mutated.
pub fn share_link(
    rng: &mut impl Rng,
    head: &str,
    scenario: &str,
    tree: Option<&Value>,
    raw: &[u8],
) -> Vec<u8> {
    match rng.random_range(0..10u32) {
        0..=5 => {
            let m = mutate(rng, scenario, tree);
            let enc = base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(m);
            format!("{head}s={enc}").into_bytes()
        }
        6 if rng.random_ratio(1, 50) => format!("{head}s={}", "A".repeat(10 << 20)).into_bytes(),
        _ => mutate_bytes(rng, raw),
    }
}

/// Raw mutations of `bytes`, one to eight of them.
pub fn mutate_bytes(rng: &mut impl Rng, bytes: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..rng.random_range(1..=8u32) {
        let n = b.len();
        match rng.random_range(0..8u32) {
            0 if n > 0 => {
                let i = rng.random_range(0..n);
                b[i] ^= 1 << rng.random_range(0..8u32);
            }
            1 if n > 0 => {
                let i = rng.random_range(0..n);
                b[i] = rng.random();
            }
            2 => {
                // Bytes that are not UTF-8, or a random run.
                let i = rng.random_range(0..=n);
                let run: Vec<u8> = match rng.random_range(0..3u32) {
                    0 => vec![0xff, 0xfe],
                    1 => vec![0xc3],
                    _ => (0..rng.random_range(1..16)).map(|_| rng.random()).collect(),
                };
                b.splice(i..i, run);
            }
            3 if n > 0 => {
                let i = rng.random_range(0..n);
                let j = rng.random_range(i..=n.min(i + 64));
                b.drain(i..j);
            }
            4 if n > 0 => {
                let i = rng.random_range(0..n);
                let j = rng.random_range(i..=n.min(i + 64));
                let copy = b[i..j].to_vec();
                b.splice(i..i, copy);
            }
            5 if n > 0 => b.truncate(rng.random_range(0..n)),
            6 if rng.random_ratio(1, 20) => {
                let i = rng.random_range(0..=n);
                let open = if rng.random_bool(0.5) { b'[' } else { b'{' };
                b.splice(i..i, std::iter::repeat_n(open, DEEP_TEXT));
            }
            _ => {
                let i = rng.random_range(0..=n);
                let token: &[u8] = [
                    b"NaN".as_slice(),
                    b"-1",
                    b"1e999",
                    b"{",
                    b"]",
                    b"\"",
                    b",",
                    b"null",
                ][rng.random_range(0..8)];
                b.splice(i..i, token.iter().copied());
            }
        }
    }
    b
}

/// An array grown long: its element's text and its length, written in place of [`LONG_MARK`].
struct LongArray {
    element: String,
    len: usize,
}

impl LongArray {
    /// `text` (a tree's JSON) with the mark replaced by the array.
    fn write_into(&self, text: &str) -> String {
        let mark = serde_json::to_string(LONG_MARK).unwrap_or_default();
        let Some(at) = text.find(&mark) else {
            return text.to_string();
        };
        let mut out = String::with_capacity(text.len() + self.len * (self.element.len() + 1));
        out.push_str(&text[..at]);
        out.push('[');
        for k in 0..self.len {
            if k > 0 {
                out.push(',');
            }
            out.push_str(&self.element);
        }
        out.push(']');
        out.push_str(&text[at + mark.len()..]);
        out
    }
}

/// Applies one structured mutation at a random node of `v`; the array that grew long, if one did.
fn mutate_tree(rng: &mut impl Rng, v: &mut Value) -> Option<LongArray> {
    let count = count_nodes(v);
    let target = rng.random_range(0..count);
    let mut seen = 0;
    nth_node(v, target, &mut seen).and_then(|node| mutate_node(rng, node))
}

fn count_nodes(v: &Value) -> usize {
    1 + match v {
        Value::Array(a) => a.iter().map(count_nodes).sum(),
        Value::Object(o) => o.values().map(count_nodes).sum(),
        _ => 0,
    }
}

fn nth_node<'a>(v: &'a mut Value, n: usize, seen: &mut usize) -> Option<&'a mut Value> {
    if *seen == n {
        return Some(v);
    }
    *seen += 1;
    match v {
        Value::Array(a) => a.iter_mut().find_map(|c| nth_node(c, n, seen)),
        Value::Object(o) => o.values_mut().find_map(|c| nth_node(c, n, seen)),
        _ => None,
    }
}

fn mutate_node(rng: &mut impl Rng, v: &mut Value) -> Option<LongArray> {
    match v {
        Value::Object(o) if !o.is_empty() && rng.random_bool(0.5) => {
            let keys: Vec<String> = o.keys().cloned().collect();
            let key = keys[rng.random_range(0..keys.len())].clone();
            match rng.random_range(0..3u32) {
                0 => {
                    o.remove(&key);
                }
                1 => {
                    let value = o.remove(&key).unwrap_or(Value::Null);
                    o.insert(format!("{key}_"), value);
                }
                _ => {
                    o.insert("unknown_field".into(), Value::from(1));
                }
            }
        }
        Value::Array(a) if rng.random_bool(0.5) => match rng.random_range(0..4u32) {
            0 => a.clear(),
            1 if !a.is_empty() => {
                a.remove(rng.random_range(0..a.len()));
            }
            2 if !a.is_empty() => {
                let e = &a[rng.random_range(0..a.len())];
                let element = serde_json::to_string(e).unwrap_or_default();
                let size = element.len() + 1;
                let (n, budget) = if rng.random_ratio(1, HUGE_EVERY) {
                    (HUGE_ARRAY, HUGE_BYTES)
                } else if rng.random_ratio(1, LONG_EVERY) {
                    (LONG_ARRAY, LONG_BYTES)
                } else {
                    (SHORT_ARRAY, SHORT_BYTES)
                };
                let len = n.min(budget / size).max(a.len());
                *v = Value::from(LONG_MARK);
                return Some(LongArray { element, len });
            }
            _ if !a.is_empty() => {
                let e = a[rng.random_range(0..a.len())].clone();
                a.push(e);
            }
            _ => {}
        },
        Value::String(s) if rng.random_bool(0.5) => match rng.random_range(0..4u32) {
            0 => s.truncate(rng.random_range(0..=s.len()).min(s.len())),
            1 if !s.is_empty() => {
                // A character that base64 does not have, or one cut off the end.
                let i = rng.random_range(0..s.len());
                if s.is_char_boundary(i) && s.is_char_boundary(i + 1) {
                    s.replace_range(i..i + 1, "!");
                }
            }
            2 => s.push_str(&"A".repeat(rng.random_range(1..4))),
            // A long string: 5 000 characters, one in ten of them 100 000.
            _ => {
                *s = "x".repeat(if rng.random_ratio(1, 10) {
                    100_000
                } else {
                    5_000
                })
            }
        },
        Value::Number(n) if rng.random_bool(0.5) => {
            let x = n.as_f64().unwrap_or(0.0);
            *v = match rng.random_range(0..6u32) {
                0 => Value::from(-x),
                1 => Value::from(x * 1e6),
                2 => Value::from(0),
                3 => Value::from(u64::MAX),
                4 => Value::from(-1e308),
                _ => Value::from(1e308),
            };
        }
        _ => {
            *v = match rng.random_range(0..9u32) {
                0 => Value::Null,
                1 => Value::Bool(true),
                2 => Value::from(-1),
                3 => Value::from("text"),
                4 => Value::Array(Vec::new()),
                5 => Value::Object(Map::new()),
                6 => Value::from(1e300),
                7 => {
                    let mut deep = Value::from(0);
                    for _ in 0..DEEP {
                        deep = Value::Array(vec![deep]);
                    }
                    deep
                }
                _ => Value::from(0.5),
            };
        }
    }
    None
}

/// Replaces one number of the JSON text `s` by `NaN`, `Infinity`, `-Infinity` or `1e999`.
fn special_number(rng: &mut impl Rng, s: &str) -> String {
    // A number starts with a digit or '-' right after ':', ' ', '[' or ','; the bytes are
    // scanned twice (count, then the chosen one) rather than collected.
    let b = s.as_bytes();
    let starts = || {
        (1..b.len()).filter(|&i| {
            (b[i].is_ascii_digit() || b[i] == b'-') && matches!(b[i - 1], b':' | b' ' | b'[' | b',')
        })
    };
    let n = starts().count();
    if n == 0 {
        return s.to_string();
    }
    let Some(i) = starts().nth(rng.random_range(0..n)) else {
        return s.to_string();
    };
    let end = b[i..]
        .iter()
        .position(|&c| !(c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E')))
        .map_or(b.len(), |k| i + k);
    let token = ["NaN", "Infinity", "-Infinity", "1e999"][rng.random_range(0..4)];
    format!("{}{token}{}", &s[..i], &s[end..])
}

/// Repeats one `"key": value` pair of the JSON text `s` right after itself (a duplicated
/// field, which a tree cannot hold).
fn duplicate_key(rng: &mut impl Rng, s: &str) -> String {
    let keys: Vec<usize> = s.match_indices("\":").map(|(i, _)| i).collect();
    if keys.is_empty() {
        return s.to_string();
    }
    let colon = keys[rng.random_range(0..keys.len())];
    let Some(open) = s[..colon].rfind('"') else {
        return s.to_string();
    };
    let end = s[colon..].find([',', '}']).map_or(s.len(), |k| colon + k);
    format!("{},{}{}", &s[..end], &s[open..end], &s[end..])
}
