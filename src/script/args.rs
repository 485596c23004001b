//! Reading the named-field tables the `sand` functions take, with errors that name the function
//! and the field.

use glam::DVec2;
use mlua::{Function, Table, Value};

/// An error of a `sand` function's arguments or of what it was asked to do; the Lua side adds
/// the caller's file and line.
#[derive(Debug, Clone)]
pub struct ApiError(pub String);

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ApiError {}

/// An [`ApiError`] as a Lua error.
pub fn api_err(message: impl Into<String>) -> mlua::Error {
    mlua::Error::external(ApiError(message.into()))
}

/// The type of a value as Lua names it.
pub fn type_of(v: &Value) -> &'static str {
    match v {
        Value::Integer(_) | Value::Number(_) => "number",
        Value::Error(_) => "error",
        v => v.type_name(),
    }
}

/// A number from a value, refusing NaN and infinities.
pub fn number(func: &str, field: &str, v: &Value) -> mlua::Result<f64> {
    let x = match v {
        Value::Integer(i) => *i as f64,
        Value::Number(x) => *x,
        v => {
            return Err(api_err(format!(
                "{func}: `{field}` must be a number, got {}",
                type_of(v)
            )));
        }
    };
    if !x.is_finite() {
        return Err(api_err(format!(
            "{func}: `{field}` must be a finite number, got {x}"
        )));
    }
    Ok(x)
}

/// A point from `{x, y}` or `{x = .., y = ..}`.
pub fn point(func: &str, field: &str, v: &Value) -> mlua::Result<DVec2> {
    let bad = || {
        api_err(format!(
            "{func}: `{field}` must be a point {{x, y}}, got {}",
            type_of(v)
        ))
    };
    let Value::Table(t) = v else {
        return Err(bad());
    };
    // Exactly two values, `{x, y}` or `{x = .., y = ..}`: a third (a 3D point, a list of
    // points passed by mistake) is refused, not dropped. At most three keys are looked at.
    let mut keys = 0;
    let mut positional = true;
    for pair in t.pairs::<Value, Value>() {
        let (k, _) = pair?;
        keys += 1;
        positional &= matches!(k, Value::Integer(1 | 2));
        let named = matches!(&k, Value::String(s) if matches!(s.as_bytes().as_ref(), b"x" | b"y"));
        if keys > 2 || !(positional || named) {
            let n = t.raw_len();
            return Err(api_err(format!(
                "{func}: `{field}` must be a point {{x, y}} of two numbers, got a table with {}",
                if n > 2 {
                    format!("{n} elements")
                } else {
                    "other keys".to_string()
                }
            )));
        }
    }
    let (x, y): (Value, Value) = match t.raw_get::<Value>(1)? {
        Value::Nil => (t.raw_get("x")?, t.raw_get("y")?),
        x => (x, t.raw_get(2)?),
    };
    if x.is_nil() || y.is_nil() {
        return Err(bad());
    }
    Ok(DVec2::new(
        number(func, &format!("{field}.x"), &x)?,
        number(func, &format!("{field}.y"), &y)?,
    ))
}

/// A named-field argument table, its keys checked against the function's fields.
pub struct Args {
    func: String,
    table: Table,
}

impl Args {
    /// Checks that `v` is a table whose keys are all among `fields`; `example` shows a call.
    pub fn new(func: &str, v: Value, fields: &[&str], example: &str) -> mlua::Result<Self> {
        let Value::Table(table) = v else {
            return Err(api_err(format!(
                "{func}: expects a table of named fields, got {}; e.g. {example}",
                type_of(&v)
            )));
        };
        for pair in table.pairs::<Value, Value>() {
            let (k, _) = pair?;
            match &k {
                Value::String(s) => {
                    let s = s.to_string_lossy();
                    if !fields.contains(&s.as_str()) {
                        return Err(api_err(format!(
                            "{func}: unknown field `{s}` (its fields: {})",
                            fields.join(", ")
                        )));
                    }
                }
                k => {
                    return Err(api_err(format!(
                        "{func}: unexpected positional value at key {} (use named fields, e.g. {example})",
                        k.to_string().unwrap_or_default()
                    )));
                }
            }
        }
        Ok(Self {
            func: func.to_string(),
            table,
        })
    }

    /// The function's name, for messages.
    pub fn func(&self) -> &str {
        &self.func
    }

    /// The raw value of a field (nil when absent).
    pub fn value(&self, field: &str) -> mlua::Result<Value> {
        self.table.raw_get(field)
    }

    fn missing(&self, field: &str) -> mlua::Error {
        api_err(format!("{}: `{field}` is required", self.func))
    }

    /// An optional number.
    pub fn num(&self, field: &str) -> mlua::Result<Option<f64>> {
        match self.value(field)? {
            Value::Nil => Ok(None),
            v => number(&self.func, field, &v).map(Some),
        }
    }

    /// A required number.
    pub fn req_num(&self, field: &str) -> mlua::Result<f64> {
        self.num(field)?.ok_or_else(|| self.missing(field))
    }

    /// An optional non-negative integer.
    pub fn uint(&self, field: &str) -> mlua::Result<Option<u64>> {
        match self.num(field)? {
            None => Ok(None),
            Some(x) if x >= 0.0 && x.fract() == 0.0 && x <= 2f64.powi(53) => Ok(Some(x as u64)),
            Some(x) => Err(api_err(format!(
                "{}: `{field}` must be an integer >= 0, got {x}",
                self.func
            ))),
        }
    }

    /// A required non-negative integer.
    pub fn req_uint(&self, field: &str) -> mlua::Result<u64> {
        self.uint(field)?.ok_or_else(|| self.missing(field))
    }

    /// An optional boolean.
    pub fn bool(&self, field: &str) -> mlua::Result<Option<bool>> {
        match self.value(field)? {
            Value::Nil => Ok(None),
            Value::Boolean(b) => Ok(Some(b)),
            v => Err(api_err(format!(
                "{}: `{field}` must be true or false, got {}",
                self.func,
                type_of(&v)
            ))),
        }
    }

    /// An optional string.
    pub fn string(&self, field: &str) -> mlua::Result<Option<String>> {
        match self.value(field)? {
            Value::Nil => Ok(None),
            Value::String(s) => Ok(Some(s.to_str()?.to_string())),
            v => Err(api_err(format!(
                "{}: `{field}` must be a string, got {}",
                self.func,
                type_of(&v)
            ))),
        }
    }

    /// An optional point.
    pub fn point(&self, field: &str) -> mlua::Result<Option<DVec2>> {
        match self.value(field)? {
            Value::Nil => Ok(None),
            v => point(&self.func, field, &v).map(Some),
        }
    }

    /// A required point.
    pub fn req_point(&self, field: &str) -> mlua::Result<DVec2> {
        self.point(field)?.ok_or_else(|| self.missing(field))
    }

    /// An optional list of points, at most `max` of them.
    pub fn points(&self, field: &str, max: usize) -> mlua::Result<Option<Vec<DVec2>>> {
        let t = match self.value(field)? {
            Value::Nil => return Ok(None),
            Value::Table(t) => t,
            v => {
                return Err(api_err(format!(
                    "{}: `{field}` must be a list of points {{{{x, y}}, ...}}, got {}",
                    self.func,
                    type_of(&v)
                )));
            }
        };
        let n = t.raw_len();
        if n > max {
            return Err(api_err(format!(
                "{}: `{field}` has {n} points, more than the limit of {max}",
                self.func
            )));
        }
        let mut out = Vec::with_capacity(n);
        for k in 1..=n {
            let v: Value = t.raw_get(k)?;
            out.push(point(&self.func, &format!("{field}[{k}]"), &v)?);
        }
        Ok(Some(out))
    }

    /// A required list of points.
    pub fn req_points(&self, field: &str, max: usize) -> mlua::Result<Vec<DVec2>> {
        self.points(field, max)?.ok_or_else(|| self.missing(field))
    }

    /// A field that may be a function (a rule): `Ok(Some(f))` if it is one.
    pub fn function(&self, field: &str) -> mlua::Result<Option<Function>> {
        match self.value(field)? {
            Value::Function(f) => Ok(Some(f)),
            _ => Ok(None),
        }
    }

    /// An optional field that must be a function when given.
    pub fn rule(&self, field: &str) -> mlua::Result<Option<Function>> {
        match self.value(field)? {
            Value::Nil => Ok(None),
            Value::Function(f) => Ok(Some(f)),
            v => Err(api_err(format!(
                "{}: `{field}` must be a function, got {}",
                self.func,
                type_of(&v)
            ))),
        }
    }
}
