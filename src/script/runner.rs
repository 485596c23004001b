//! `sand.run` (build the scene into a world, run it headless with the core's run loop, and keep
//! its end state as the scene), `sand.save` and `sand.load`: the only ways a script reaches the
//! file system.

use super::Ctx;
use super::api::one_arg;
use super::args::{Args, api_err, type_of};
use crate::run::{Goal, run_until as run_world};
use crate::scene::validate::validate;
use crate::scene::{Scene, SceneError, build, state};
use crate::sim::SimError;
use mlua::{Lua, Table, Value};
use std::path::Path;

/// Steps between two looks at the stop flag during a run.
const STOP_EVERY: u64 = 64;

/// Why a run ended early.
enum RunEnd {
    Sim(SimError),
    Stopped,
}

impl From<SimError> for RunEnd {
    fn from(e: SimError) -> Self {
        RunEnd::Sim(e)
    }
}

/// `sand.run`. Long for its sequence (arguments, build, goal, the run under the script's
/// guard, the summary table), each step short and used once.
fn run(lua: &Lua, ctx: &Ctx, v: Value) -> mlua::Result<Table> {
    const F: &str = "sand.run";
    let a = Args::new(
        F,
        v,
        &["time", "steps", "to", "until_ratio"],
        "sand.run{time=0.5}, sand.run{steps=1000} or sand.run{until_ratio=1e-4, time=5}",
    )?;
    let (time, steps, until) = (a.num("time")?, a.uint("steps")?, a.num("to")?);
    let ratio = a.num("until_ratio")?;
    if let Some(x) = ratio
        && !(x.is_finite() && x > 0.0)
    {
        return Err(api_err(format!(
            "{F}: `until_ratio` must be a positive number, got {x}"
        )));
    }
    let scene = ctx.scene.borrow().clone();
    let mut world = build(&scene).map_err(|e| match e {
        SceneError::Sim(SimError::Diverged(d)) => {
            let m = format!("{F}: diverged: {d}");
            ctx.diverged.replace(Some(m.clone()));
            api_err(m)
        }
        e => api_err(format!("{F}: the scene does not build: {e}")),
    })?;
    let goal = match (time, steps, until) {
        (Some(t), None, None) if t >= 0.0 => Goal::Time(world.time() + t),
        (None, Some(n), None) => Goal::Steps(n),
        (None, None, Some(t)) => Goal::Time(t),
        (Some(t), None, None) => {
            return Err(api_err(format!("{F}: `time` must be >= 0, got {t}")));
        }
        _ => {
            return Err(api_err(format!(
                "{F}: give one of `time` (seconds to run), `to` (a time to reach) or `steps`"
            )));
        }
    };
    let n = goal.steps_from(&world);
    let guard = &ctx.guard;
    // The simulation's time is not the script's: the deadline moves on with each batch, read
    // on the guard's clock (on the tests' ticking clock a run lasts as many readings as it
    // has batches).
    let last = std::cell::Cell::new(guard.now());
    let extend = || {
        let now = guard.now();
        guard.extend(now.saturating_duration_since(last.replace(now)));
    };
    let settled = |w: &crate::sim::World| {
        ratio.is_some_and(|x| crate::sim::probes::unbalanced_ratio(w).is_some_and(|r| r < x))
    };
    let result = run_world::<RunEnd>(
        &mut world,
        n,
        STOP_EVERY,
        settled,
        |_, _| {
            extend();
            if guard.stop_requested() {
                Err(RunEnd::Stopped)
            } else {
                Ok(())
            }
        },
        |_| {},
    );
    extend();
    let summary = match result {
        Ok(s) => s,
        Err(RunEnd::Stopped) => {
            return Err(api_err(format!(
                "{F}: stopped by the user at t = {} s",
                world.time()
            )));
        }
        Err(RunEnd::Sim(e)) => {
            let m = match e {
                SimError::Diverged(d) => format!("{F}: diverged: {d}"),
                e => format!("{F}: {e}"),
            };
            ctx.diverged.replace(Some(m.clone()));
            return Err(api_err(m));
        }
    };
    *ctx.scene.borrow_mut() = state::capture(&scene, &world);
    let t = lua.create_table()?;
    t.set("steps", summary.steps)?;
    t.set("time", summary.time)?;
    t.set("wall_s", summary.wall_s)?;
    t.set("discs", summary.discs)?;
    t.set("polygons", summary.polygons)?;
    t.set("contacts", summary.contacts)?;
    t.set("kinetic_energy", summary.kinetic_energy)?;
    t.set("dt", world.settings().dt)?;
    if let Some(r) = crate::sim::probes::unbalanced_ratio(&world) {
        t.set("unbalanced_ratio", r)?;
    }
    if ratio.is_some() {
        t.set("settled", settled(&world))?;
    }
    Ok(t)
}

fn path_arg(ctx: &Ctx, func: &str, v: &Value) -> mlua::Result<String> {
    if !ctx.limits.files {
        return Err(api_err(format!(
            "{func}: files are not available to scripts here"
        )));
    }
    match v {
        Value::String(s) => Ok(s.to_str()?.to_string()),
        v => Err(api_err(format!(
            "{func}: expects a file path, got {}",
            type_of(v)
        ))),
    }
}

fn save(ctx: &Ctx, v: Value) -> mlua::Result<()> {
    let path = path_arg(ctx, "sand.save", &v)?;
    let scene = ctx.scene.borrow().clone();
    scene
        .save(Path::new(&path))
        .map_err(|e| api_err(format!("sand.save: {e}")))
}

fn load(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    let path = path_arg(ctx, "sand.load", &v)?;
    // The file is read into the host's memory, which the script's limit covers too.
    let max = ctx.limits.memory_bytes as u64;
    let scene = Scene::load_bounded(Path::new(&path), max).map_err(|e| match e {
        SceneError::Io { .. } => api_err(format!("sand.load: {e}")),
        e => api_err(format!("sand.load: {path}: {e}")),
    })?;
    validate(&scene).map_err(|e| api_err(format!("sand.load: {path}: {e}")))?;
    let n = super::api::disc_count(&scene);
    if n > ctx.limits.max_discs {
        return Err(api_err(format!(
            "sand.load: {path} has {n} discs, more than the limit of {}",
            ctx.limits.max_discs
        )));
    }
    *ctx.scene.borrow_mut() = scene;
    Ok(n)
}

/// Registers `run`, `save` and `load` into `raw`.
pub fn register(lua: &Lua, raw: &Table, ctx: &std::rc::Rc<Ctx>) -> mlua::Result<()> {
    let c = ctx.clone();
    raw.set(
        "run",
        lua.create_function(move |lua, v: mlua::MultiValue| run(lua, &c, one_arg("sand.run", v)?))?,
    )?;
    let c = ctx.clone();
    raw.set(
        "save",
        lua.create_function(move |_, v: mlua::MultiValue| save(&c, one_arg("sand.save", v)?))?,
    )?;
    let c = ctx.clone();
    raw.set(
        "load",
        lua.create_function(move |_, v: mlua::MultiValue| load(&c, one_arg("sand.load", v)?))?,
    )?;
    Ok(())
}
