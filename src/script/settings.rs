//! `sand.settings`: the run settings and gravity, read and written; `damping` goes through
//! serde, as in the scene file.

use super::Ctx;
use super::api::{check, scratch};
use super::args::{Args, api_err, number, type_of};
use crate::scene::NormalModelSpec;
use mlua::{Lua, Table, Value};

/// `false` clears an optional setting; a number sets it.
fn optional(a: &Args, field: &str, current: Option<f64>) -> mlua::Result<Option<f64>> {
    match a.value(field)? {
        Value::Nil => Ok(current),
        Value::Boolean(false) => Ok(None),
        v => number(a.func(), field, &v).map(Some),
    }
}

/// `sand.settings`: sets the settings given, returns them all. Long for one line per setting,
/// read and then written back (data, not logic).
pub fn settings(lua: &Lua, ctx: &Ctx, v: Value) -> mlua::Result<Table> {
    const F: &str = "sand.settings";
    if !v.is_nil() {
        let a = Args::new(
            F,
            v,
            &[
                "dt",
                "dt_safety",
                "allow_unstable_dt",
                "gravity",
                "normal_model",
                "onset",
                "max_overlap",
                "max_step_motion",
                "max_speed",
                "max_initial_overlap",
                "damping",
            ],
            "sand.settings{gravity={0, -9.81}, dt_safety=0.1}",
        )?;
        let scene = ctx.scene.borrow().clone();
        let mut st = scene.settings.clone();
        st.dt = optional(&a, "dt", st.dt)?;
        st.max_speed = optional(&a, "max_speed", st.max_speed)?;
        st.dt_safety = a.num("dt_safety")?.unwrap_or(st.dt_safety);
        st.allow_unstable_dt = a.bool("allow_unstable_dt")?.unwrap_or(st.allow_unstable_dt);
        st.onset = a.bool("onset")?.unwrap_or(st.onset);
        st.max_overlap = a.num("max_overlap")?.unwrap_or(st.max_overlap);
        st.max_step_motion = a.num("max_step_motion")?.unwrap_or(st.max_step_motion);
        st.max_initial_overlap = a
            .num("max_initial_overlap")?
            .unwrap_or(st.max_initial_overlap);
        st.normal_model = match a.string("normal_model")?.as_deref() {
            None => st.normal_model,
            Some("clamped") => NormalModelSpec::Clamped,
            Some("tension") => NormalModelSpec::Tension,
            Some(s) => {
                return Err(api_err(format!(
                    "{F}: `normal_model` must be \"clamped\" or \"tension\", got \"{s}\""
                )));
            }
        };
        match a.value("damping")? {
            Value::Nil => {}
            Value::Boolean(false) => st.damping = None,
            v => {
                let json = to_json(F, "damping", &v, 0)?;
                st.damping = Some(serde_json::from_value(json).map_err(|e| {
                    api_err(format!(
                        "{F}: `damping`: {e} (e.g. damping={{kind=\"local\", alpha=0.7}})"
                    ))
                })?);
            }
        }
        let gravity = a.point("gravity")?.unwrap_or(scene.gravity);
        let mut s = scratch(&scene);
        s.settings = st.clone();
        s.gravity = gravity;
        check(F, &s, "settings", &[])?;
        let mut scene = ctx.scene.borrow_mut();
        scene.settings = st;
        scene.gravity = gravity;
    }
    let scene = ctx.scene.borrow();
    let s = &scene.settings;
    let t = lua.create_table()?;
    t.set("dt", s.dt)?;
    t.set("dt_safety", s.dt_safety)?;
    t.set("allow_unstable_dt", s.allow_unstable_dt)?;
    t.set(
        "gravity",
        lua.create_sequence_from([scene.gravity.x, scene.gravity.y])?,
    )?;
    t.set(
        "normal_model",
        match s.normal_model {
            NormalModelSpec::Clamped => "clamped",
            NormalModelSpec::Tension => "tension",
        },
    )?;
    t.set("onset", s.onset)?;
    t.set("max_overlap", s.max_overlap)?;
    t.set("max_step_motion", s.max_step_motion)?;
    t.set("max_speed", s.max_speed)?;
    t.set("max_initial_overlap", s.max_initial_overlap)?;
    if let Some(d) = &s.damping {
        let json = serde_json::to_value(d).map_err(|e| api_err(format!("{F}: {e}")))?;
        t.set("damping", from_json(lua, &json)?)?;
    }
    Ok(t)
}

/// A Lua value as JSON, for the parts of the scene read through serde (`damping`).
fn to_json(func: &str, field: &str, v: &Value, depth: usize) -> mlua::Result<serde_json::Value> {
    use serde_json::Value as J;
    if depth > 16 {
        return Err(api_err(format!("{func}: `{field}` is nested too deeply")));
    }
    Ok(match v {
        Value::Nil => J::Null,
        Value::Boolean(b) => J::Bool(*b),
        Value::Integer(i) => J::from(*i),
        Value::Number(_) => J::from(number(func, field, v)?),
        Value::String(s) => J::String(s.to_str()?.to_string()),
        Value::Table(t) => {
            let n = t.raw_len();
            if n > 0 {
                let mut out = Vec::with_capacity(n);
                for k in 1..=n {
                    out.push(to_json(func, field, &t.raw_get::<Value>(k)?, depth + 1)?);
                }
                J::Array(out)
            } else {
                let mut out = serde_json::Map::new();
                for pair in t.pairs::<Value, Value>() {
                    let (k, v) = pair?;
                    let Value::String(k) = k else {
                        return Err(api_err(format!("{func}: `{field}` must have named fields")));
                    };
                    out.insert(
                        k.to_str()?.to_string(),
                        to_json(func, field, &v, depth + 1)?,
                    );
                }
                J::Object(out)
            }
        }
        v => {
            return Err(api_err(format!(
                "{func}: `{field}` cannot hold a {}",
                type_of(v)
            )));
        }
    })
}

/// JSON as a Lua value.
fn from_json(lua: &Lua, j: &serde_json::Value) -> mlua::Result<Value> {
    use serde_json::Value as J;
    Ok(match j {
        J::Null => Value::Nil,
        J::Bool(b) => Value::Boolean(*b),
        J::Number(x) => Value::Number(x.as_f64().unwrap_or(0.0)),
        J::String(s) => Value::String(lua.create_string(s)?),
        J::Array(a) => {
            let t = lua.create_table()?;
            for (k, v) in a.iter().enumerate() {
                t.raw_set(k + 1, from_json(lua, v)?)?;
            }
            Value::Table(t)
        }
        J::Object(o) => {
            let t = lua.create_table()?;
            for (k, v) in o {
                t.raw_set(k.as_str(), from_json(lua, v)?)?;
            }
            Value::Table(t)
        }
    })
}
