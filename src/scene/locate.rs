//! Where a JSON parse error is, as an element path (`discs[3].pos`), and the parser's message
//! in the user's words (no Rust type names such as `u32` or `struct WallSpec`).

/// One open container while scanning.
enum Frame {
    /// An object and its key of the moment (`None` before the first).
    Object(Option<String>),
    /// An array and the index of its element of the moment.
    Array(usize),
}

/// Byte offset of `line`, `column` (1-based, serde_json's; column 0 is the end of the previous
/// line) in `text`, clamped to it.
fn offset(text: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for _ in 1..line.max(1) {
        match text[start..].find('\n') {
            Some(k) => start += k + 1,
            None => return text.len(),
        }
    }
    (start + column).min(text.len())
}

/// The path of the element that holds byte `offset(line, column)` of `text`: keys joined with
/// dots, array indices in brackets; empty at the top level. One pass over the text up to there.
pub fn path_at(text: &str, line: usize, column: usize) -> String {
    let end = offset(text, line, column);
    let bytes = &text.as_bytes()[..end];
    let mut stack: Vec<Frame> = Vec::new();
    let mut k = 0;
    while k < bytes.len() {
        match bytes[k] {
            b'"' => {
                let from = k + 1;
                k += 1;
                while k < bytes.len() && bytes[k] != b'"' {
                    k += if bytes[k] == b'\\' { 2 } else { 1 };
                }
                let to = k.min(bytes.len());
                // A string in key position names the element of the moment.
                if let Some(Frame::Object(key)) = stack.last_mut()
                    && key.is_none()
                {
                    *key = Some(String::from_utf8_lossy(&bytes[from..to]).into_owned());
                }
            }
            b'{' => stack.push(Frame::Object(None)),
            b'[' => stack.push(Frame::Array(0)),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Frame::Object(key)) => *key = None,
                Some(Frame::Array(i)) => *i += 1,
                None => {}
            },
            _ => {}
        }
        k += 1;
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Object(Some(key)) => {
                if !path.is_empty() {
                    path.push('.');
                }
                // A pasted megabyte of key is not repeated in full.
                let key: String = key.chars().take(64).collect();
                path.push_str(&key);
            }
            Frame::Object(None) => {}
            Frame::Array(i) => path.push_str(&format!("[{i}]")),
        }
    }
    path
}

/// Rust's names of the scene's types, as the user knows them.
const NAMES: [(&str, &str); 26] = [
    ("struct Scene", "a scene object"),
    ("struct RunSettings", "a settings object"),
    ("struct MaterialSpec", "a material object"),
    ("struct PairSpec", "a pair object"),
    ("struct DiscSpec", "a disc object"),
    ("struct WallFields", "a wall object"),
    ("struct MotionSpec", "a motion object"),
    ("struct GeneratorSpec", "a generator object"),
    ("struct StateSpec", "a state object"),
    ("struct ContactSpec", "a contact object"),
    ("struct WallContactSpec", "a wall contact object"),
    ("struct DVec2", "a point [x, y]"),
    (
        "internally tagged enum DampingSpec",
        "a damping object with a `kind`",
    ),
    (
        "internally tagged enum ProbeSpec",
        "a probe object with a `kind`",
    ),
    ("enum ", "one of the names "),
    ("u8", "a non-negative integer"),
    ("u16", "a non-negative integer"),
    ("u32", "a non-negative integer"),
    ("u64", "a non-negative integer"),
    ("usize", "a non-negative integer"),
    ("i32", "an integer"),
    ("i64", "an integer"),
    ("f64", "a number"),
    ("f32", "a number"),
    ("a sequence", "a list [...]"),
    ("a map", "an object {...}"),
];

/// The parser's message without Rust's type names; "trailing characters" inside a value is
/// serde_json's way of saying a list was longer than its type allows.
pub fn plain_message(message: &str) -> String {
    let mut m = message.to_string();
    for (from, to) in NAMES {
        m = replace_word(&m, from, to);
    }
    // Any other `struct Name` that got through.
    while let Some(k) = m.find("struct ") {
        let rest = &m[k + 7..];
        let n = rest
            .find(|c: char| !c.is_alphanumeric() && c != '_')
            .unwrap_or(rest.len());
        m = format!("{}an object{}", &m[..k], &rest[n..]);
    }
    if m == "trailing characters" {
        m = "unexpected text after the end of the value (a list with too many elements, or \
             a second document)"
            .to_string();
    }
    // A pasted megabyte of string is not repeated in the message.
    if m.len() > 300 {
        let cut = (0..=300)
            .rev()
            .find(|&k| m.is_char_boundary(k))
            .unwrap_or(0);
        m = format!("{}...", &m[..cut]);
    }
    m
}

/// `s` with `from` replaced by `to` where `from` is not part of a longer word.
fn replace_word(s: &str, from: &str, to: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(k) = rest.find(from) {
        let before = rest[..k].chars().next_back();
        let after = rest[k + from.len()..].chars().next();
        let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
        out.push_str(&rest[..k]);
        if word(before) || (word(after) && !from.ends_with(' ')) {
            out.push_str(from);
        } else {
            out.push_str(to);
        }
        rest = &rest[k + from.len()..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_of_positions() {
        let text = r#"{"discs": [{"pos": [0, 0]}, {"pos": [1, "x"]}], "walls": []}"#;
        let col = text.find("\"x\"").unwrap() + 1;
        assert_eq!(path_at(text, 1, col), "discs[1].pos[1]");
        let text = "{\n  \"settings\": {\n    \"dt\": true\n  }\n}";
        assert_eq!(path_at(text, 3, 10), "settings.dt");
        assert_eq!(path_at("{}", 1, 1), "");
    }

    #[test]
    fn rust_names_are_replaced() {
        assert_eq!(
            plain_message("invalid type: string \"a\", expected u32"),
            "invalid type: string \"a\", expected a non-negative integer"
        );
        assert_eq!(
            plain_message("invalid type: integer `3`, expected struct WallFields"),
            "invalid type: integer `3`, expected a wall object"
        );
        assert_eq!(
            plain_message("invalid type: integer `3`, expected struct Foo"),
            "invalid type: integer `3`, expected an object"
        );
    }
}
