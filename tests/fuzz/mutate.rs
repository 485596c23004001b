//! The mutations of the example scenes: numbers pushed to extremes, values of other types,
//! fields removed, added and renamed, elements duplicated and swapped, text cut and bytes
//! changed.

use super::{below, chance, pick};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// Numbers that break naive code: zeros, signs, the ends of the float range, huge integers.
pub(crate) const EXTREMES: [f64; 18] = [
    0.0,
    -0.0,
    -1.0,
    1.0,
    0.5,
    2.0,
    1e-300,
    5e-324,
    -1e-300,
    1e308,
    -1e308,
    1.7976931348623157e308,
    1e16,
    1e19,
    4e9,
    1e6,
    1e-12,
    3.0,
];

/// Strings a scene knows, so that renames land on real names as often as not.
pub(crate) const WORDS: [&str; 24] = [
    "segment",
    "polyline",
    "arc",
    "plane",
    "spline",
    "regular",
    "dense",
    "local",
    "viscous",
    "rayleigh",
    "auto_global",
    "clamped",
    "tension",
    "natural",
    "chord",
    "function_of_x",
    "nbs",
    "hierarchical",
    "sand",
    "steel",
    "m",
    "",
    "x",
    "velocity",
];

/// Field names of the format, for fields added where they may not belong.
pub(crate) const FIELDS: [&str; 20] = [
    "pos", "radius", "material", "a", "b", "points", "closed", "center", "start", "sweep", "point",
    "normal", "kind", "n", "m", "origin", "seed", "motion", "from", "until",
];

fn random_number(r: &mut ChaCha8Rng, x: Option<f64>) -> Value {
    let v = match (below(r, 4), x) {
        (0, Some(x)) => x * pick(r, &[-1.0, 10.0, 1e3, 1e-3, 1e100, 1e-100, 0.0]),
        (1, Some(x)) => x + pick(r, &[1.0, -1.0, 0.5]),
        _ => *pick(r, &EXTREMES),
    };
    // JSON has no NaN or infinity: serde_json writes them as null, a case of its own.
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

fn random_value(r: &mut ChaCha8Rng) -> Value {
    match below(r, 10) {
        0 => json!("x"),
        1 => json!(true),
        2 => Value::Null,
        3 => json!([]),
        4 => json!({}),
        5 => json!([0, 0, 0]),
        6 => json!([1, 2]),
        7 => json!(u64::MAX),
        8 => json!(-9_223_372_036_854_775_807i64),
        _ => random_number(r, None),
    }
}

/// A random node of `v` (the root included), as a path of keys and indices.
fn random_path(r: &mut ChaCha8Rng, v: &Value) -> Vec<Value> {
    let mut path = Vec::new();
    let mut at = v;
    loop {
        let next = match at {
            Value::Object(m) if !m.is_empty() && !chance(r, 0.15) => {
                let k = m.keys().nth(below(r, m.len())).unwrap().clone();
                let child = &m[&k];
                path.push(Value::String(k));
                child
            }
            Value::Array(a) if !a.is_empty() && !chance(r, 0.15) => {
                let k = below(r, a.len());
                path.push(json!(k));
                &a[k]
            }
            _ => return path,
        };
        at = next;
    }
}

fn node<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    let mut at = v;
    for k in path {
        at = match k {
            Value::String(s) => &mut at[s.as_str()],
            k => &mut at[k.as_u64().unwrap() as usize],
        };
    }
    at
}

/// One mutation of the document `v`.
fn mutate(r: &mut ChaCha8Rng, v: &mut Value) {
    let path = random_path(r, v);
    let op = below(r, 12).min(11);
    // Unknown fields and renamed keys are refused at the parse: rarer, so that most cases
    // reach validation and the build.
    let op = match op {
        9 | 10 => 1,
        11 => 3,
        op => op,
    };
    // Operations on the parent need the node's key.
    if op == 0 && !path.is_empty() {
        let (last, parent) = path.split_last().unwrap();
        match (node(v, parent), last) {
            (Value::Object(m), Value::String(k)) => {
                m.remove(k);
            }
            (Value::Array(a), k) => {
                a.remove(k.as_u64().unwrap() as usize);
            }
            _ => {}
        }
        return;
    }
    let n = node(v, &path);
    match op {
        1 | 2 => {
            // Numbers stay numbers here (a wrong type is op 3): most cases then pass the
            // parse and reach validation, the build and the run.
            if let Some(x) = n.as_f64() {
                *n = random_number(r, Some(x));
            }
        }
        3 => *n = random_value(r),
        4 => {
            if let Value::Array(a) = n
                && !a.is_empty()
            {
                let e = a[below(r, a.len())].clone();
                let times = *pick(r, &[1, 2, 10, 100]);
                a.extend(std::iter::repeat_n(e, times));
            }
        }
        5 => {
            if let Value::Object(m) = n {
                m.insert(pick(r, &FIELDS).to_string(), random_value(r));
            }
        }
        6 => {
            if n.is_string() {
                *n = json!(pick(r, &WORDS));
            } else if let Value::Object(m) = n
                && let Some(k) = m.keys().nth(below(r, m.len().max(1))).cloned()
            {
                let val = m.remove(&k).unwrap();
                m.insert(pick(r, &WORDS).to_string(), val);
            }
        }
        7 => {
            if let Value::Array(a) = n
                && a.len() >= 2
            {
                let (i, j) = (below(r, a.len()), below(r, a.len()));
                a.swap(i, j);
            }
        }
        _ => {
            // Integers scaled up: generators of millions of discs, seeds at the type's end.
            if let Some(x) = n.as_u64() {
                *n = json!(x.saturating_mul(*pick(r, &[10, 1000, 1 << 20, u64::MAX])));
            }
        }
    }
}

/// Text-level damage: the file cut short, a byte changed, a byte inserted.
fn damage(r: &mut ChaCha8Rng, text: &mut Vec<u8>) {
    if text.is_empty() {
        return;
    }
    let k = below(r, text.len());
    match below(r, 3) {
        0 => text.truncate(k),
        1 => text[k] = *pick(r, b"{}[],:\"0-e.9 \\\x00\xff"),
        _ => text.insert(k, *pick(r, b"{}[],:\"0-e.9")),
    }
}

pub(crate) fn example_scenes() -> Vec<(String, Value)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("hard")] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        paths.sort();
        for p in paths {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            out.push((p.file_name().unwrap().to_string_lossy().into_owned(), v));
        }
    }
    out
}

/// A mutated scene's text.
pub(crate) fn mutated_scene(r: &mut ChaCha8Rng, scenes: &[(String, Value)]) -> (String, Vec<u8>) {
    let (name, base) = pick(r, scenes);
    let mut v = base.clone();
    for _ in 0..1 + below(r, 4) {
        mutate(r, &mut v);
    }
    let mut text = if chance(r, 0.5) {
        serde_json::to_vec_pretty(&v).unwrap()
    } else {
        serde_json::to_vec(&v).unwrap()
    };
    if chance(r, 0.1) {
        damage(r, &mut text);
    }
    (name.clone(), text)
}
