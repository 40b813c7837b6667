//! stsc's JSON text: every number rounded to 10 significant digits in one
//! place, members that do not apply left out, and a layout that keeps short
//! arrays (Bezier keys) on one line. Every `--format json` output and
//! every JSON file stsc writes goes through [`to_json`] or [`rounded`] and
//! [`to_pretty`] (docs/json-format.md).

use serde::Serialize;
use serde_json::{Value, json};

use crate::number::round_significant;

/// `value` as stsc writes JSON: numbers rounded, members that do not apply
/// left out, pretty-printed, ending with a newline.
pub fn to_json<T: Serialize>(value: &T) -> String {
    let value = serde_json::to_value(value).expect("stsc's outputs serialise");
    to_pretty(&rounded(value))
}

/// Rounds every number to 10 significant digits (and noise below 1e-12 to
/// 0), the one rounding of every JSON stsc writes, and leaves out the
/// members of objects that are `null` (an `Option` that is `None`): in
/// stsc's JSON a value that does not apply is absent.
pub fn rounded(value: Value) -> Value {
    match value {
        Value::Number(n) => match n.as_f64() {
            Some(f) if !(n.is_i64() || n.is_u64()) => json!(round_significant(f, 10)),
            _ => Value::Number(n),
        },
        Value::Array(items) => Value::Array(items.into_iter().map(rounded).collect()),
        Value::Object(map) => {
            Value::Object(map.into_iter().filter(|(_, v)| !v.is_null()).map(|(k, v)| (k, rounded(v))).collect())
        }
        other => other,
    }
}

/// Pretty-prints JSON with two-space indents, but writes arrays of scalars
/// (and arrays of such arrays, like Bezier keys) on one line, so that a
/// key reads `[0.5, [2, -0.1, 0], [2, 0.1, 0]]` as in the Python export.
pub fn to_pretty(value: &Value) -> String {
    let mut out = String::new();
    pretty(value, 0, &mut out);
    out.push('\n');
    out
}

fn pretty(value: &Value, indent: usize, out: &mut String) {
    match value {
        Value::Object(map) if !map.is_empty() => {
            block(('{', '}'), map.iter().map(|(k, v)| (Some(k), v)), indent, out);
        }
        Value::Array(items) if !items.is_empty() && !inline(value) => {
            block(('[', ']'), items.iter().map(|v| (None, v)), indent, out);
        }
        Value::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                pretty(v, indent, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&serde_json::to_string(scalar).expect("scalars serialise")),
    }
}

/// An object's members or an array's items, one per line, indented one
/// level deeper than the brackets.
fn block<'v>(
    (open, close): (char, char),
    entries: impl ExactSizeIterator<Item = (Option<&'v String>, &'v Value)>,
    indent: usize,
    out: &mut String,
) {
    out.push(open);
    out.push('\n');
    let n = entries.len();
    for (i, (key, v)) in entries.enumerate() {
        out.push_str(&"  ".repeat(indent + 1));
        if let Some(key) = key {
            out.push_str(&serde_json::to_string(key).expect("strings serialise"));
            out.push_str(": ");
        }
        pretty(v, indent + 1, out);
        if i + 1 < n {
            out.push(',');
        }
        out.push('\n');
    }
    out.push_str(&"  ".repeat(indent));
    out.push(close);
}

/// Arrays of scalars, or of arrays of scalars, go on one line.
fn inline(value: &Value) -> bool {
    fn scalar(v: &Value) -> bool {
        !matches!(v, Value::Array(_) | Value::Object(_))
    }
    match value {
        Value::Array(items) => {
            items.iter().all(|v| scalar(v) || matches!(v, Value::Array(inner) if inner.iter().all(scalar)))
        }
        _ => false,
    }
}
