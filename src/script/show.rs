//! How `print` shows a value: as Lua's `tostring` does for everything but tables, which are
//! shown by their contents (`{1, 2, x = 3}`), nested a few levels and cut after a bound, so a
//! console never prints `table: 0x...` nor floods itself with a huge table.

use mlua::{Table, Value};

/// Levels of nested tables shown; deeper ones read `{…}`.
pub const MAX_DEPTH: usize = 3;
/// Entries shown of one table; the rest read `…`.
pub const MAX_ENTRIES: usize = 40;
/// Characters of one shown value, at most (about).
pub const MAX_CHARS: usize = 2000;

/// The text `print` shows for `v`.
pub fn show(v: &Value) -> mlua::Result<String> {
    let mut out = String::new();
    write(v, 0, &mut out)?;
    if out.len() > MAX_CHARS {
        let cut = (0..=MAX_CHARS)
            .rev()
            .find(|&k| out.is_char_boundary(k))
            .unwrap_or(0);
        out.truncate(cut);
        out.push('…');
    }
    Ok(out)
}

fn write(v: &Value, depth: usize, out: &mut String) -> mlua::Result<()> {
    match v {
        Value::Table(t) => table(t, depth, out),
        Value::String(s) if depth > 0 => {
            out.push_str(&format!("{:?}", s.to_string_lossy()));
            Ok(())
        }
        v => {
            out.push_str(&v.to_string()?);
            Ok(())
        }
    }
}

fn table(t: &Table, depth: usize, out: &mut String) -> mlua::Result<()> {
    if depth >= MAX_DEPTH {
        out.push_str("{…}");
        return Ok(());
    }
    // The sequence first, in order; then the other keys, sorted by how they read (Lua's own
    // order of a hash part is arbitrary).
    let n = t.raw_len();
    let mut parts: Vec<String> = Vec::new();
    let mut more = false;
    for k in 1..=n {
        if parts.len() >= MAX_ENTRIES || out.len() > MAX_CHARS {
            more = true;
            break;
        }
        let mut s = String::new();
        write(&t.raw_get::<Value>(k)?, depth + 1, &mut s)?;
        parts.push(s);
    }
    let mut keyed: Vec<(String, Value)> = Vec::new();
    for pair in t.pairs::<Value, Value>() {
        let (k, v) = pair?;
        if let Value::Integer(i) = k
            && i >= 1
            && (i as usize) <= n
        {
            continue;
        }
        let key = match &k {
            Value::String(s) => {
                let s = s.to_string_lossy();
                let ident = !s.is_empty()
                    && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && !s.starts_with(|c: char| c.is_ascii_digit());
                if ident { s } else { format!("[{s:?}]") }
            }
            k => format!("[{}]", k.to_string()?),
        };
        keyed.push((key, v));
        if keyed.len() > 4 * MAX_ENTRIES {
            more = true;
            break;
        }
    }
    keyed.sort_by(|a, b| a.0.cmp(&b.0));
    for (key, v) in keyed {
        if parts.len() >= MAX_ENTRIES {
            more = true;
            break;
        }
        let mut s = format!("{key} = ");
        write(&v, depth + 1, &mut s)?;
        parts.push(s);
    }
    if more {
        parts.push("…".into());
    }
    out.push('{');
    out.push_str(&parts.join(", "));
    out.push('}');
    Ok(())
}
