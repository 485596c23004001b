//! The wall functions of `sand`: segment, polyline, arc, plane and spline, each checked by the
//! core's validation (and a spline by its linearisation) before it is added.

use super::Ctx;
use super::api::{check, material_or_default, scratch};
use super::args::{Args, api_err};
use crate::scene::{
    MotionSpec, ParametrisationSpec, Scene, SceneError, SplineEndSpec, SplineWallSpec, WallShape,
    WallSpec,
};
use glam::DVec2;
use mlua::Value;

/// Number of wall points (control points, vertices) in the scene, for the limit.
fn point_count(scene: &Scene) -> usize {
    scene
        .walls
        .iter()
        .map(|w| 1 + w.shape.points().map_or(0, Vec::len))
        .sum()
}

/// The fields every wall takes. `until` is a Lua keyword: `to` is its name in scripts (and
/// `["until"]` is accepted too).
const COMMON: [&str; 6] = ["material", "name", "from", "to", "until", "motion"];

/// `to`, or `["until"]`, not both.
fn until(a: &Args) -> mlua::Result<Option<f64>> {
    match (a.num("to")?, a.num("until")?) {
        (Some(_), Some(_)) => Err(api_err(format!(
            "{}: give `to` or `until`, not both (they are the same)",
            a.func()
        ))),
        (t, u) => Ok(t.or(u)),
    }
}

fn motion(func: &str, v: Value) -> mlua::Result<Option<MotionSpec>> {
    if v.is_nil() {
        return Ok(None);
    }
    let f = format!("{func}: motion");
    let a = Args::new(
        &f,
        v,
        &["velocity", "omega", "pivot", "from", "to", "until"],
        "motion={velocity={-0.2, 0}, from=0.1, to=0.6}",
    )?;
    Ok(Some(MotionSpec {
        velocity: a.point("velocity")?.unwrap_or(DVec2::ZERO),
        omega: a.num("omega")?.unwrap_or(0.0),
        pivot: a.point("pivot")?.unwrap_or(DVec2::ZERO),
        from: a.num("from")?.unwrap_or(0.0),
        until: until(&a)?,
    }))
}

/// A wall with the common fields of `a` and the shape that `shape` reads from `a` (after the
/// common fields, which are checked first).
fn wall_base(
    ctx: &Ctx,
    a: &Args,
    shape: impl FnOnce(&Args) -> mlua::Result<WallShape>,
) -> mlua::Result<WallSpec> {
    let material = material_or_default(a.func(), &ctx.scene.borrow(), a.string("material")?)?;
    let name = a.string("name")?;
    let from = a.num("from")?;
    let until = until(a)?;
    let motion = motion(a.func(), a.value("motion")?)?;
    Ok(WallSpec {
        name,
        from,
        until,
        motion,
        ..WallSpec::new(shape(a)?, &material)
    })
}

/// Checks a wall with the core's validation (and a spline's linearisation) and adds it;
/// returns its number (from 1).
fn add_wall(ctx: &Ctx, func: &str, w: WallSpec) -> mlua::Result<usize> {
    let mut s = scratch(&ctx.scene.borrow());
    s.walls.push(w.clone());
    check(func, &s, "walls[0]", &[])?;
    if let WallShape::Spline(spline) = &w.shape {
        crate::scene::spline::segment_count("walls[0]", spline).map_err(|e| match e {
            SceneError::Invalid { at, message } => {
                let field = at.trim_start_matches("walls[0]").trim_start_matches('.');
                if field.is_empty() {
                    api_err(format!("{func}: {message}"))
                } else {
                    api_err(format!("{func}: `{field}`: {message}"))
                }
            }
            e => api_err(format!("{func}: {e}")),
        })?;
    }
    let mut scene = ctx.scene.borrow_mut();
    let points = 1 + w.shape.points().map_or(0, Vec::len);
    if point_count(&scene) + points > ctx.limits.max_points {
        return Err(api_err(format!(
            "{func}: the walls would pass the limit of {} points",
            ctx.limits.max_points
        )));
    }
    scene.walls.push(w);
    Ok(scene.walls.len())
}

fn fields(extra: &[&'static str]) -> Vec<&'static str> {
    let mut f: Vec<&str> = extra.to_vec();
    f.extend(COMMON);
    f
}

pub fn segment(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.segment";
    let a = Args::new(
        F,
        v,
        &fields(&["a", "b"]),
        "sand.segment{a={0, 0}, b={1, 0}, material=\"steel\"}",
    )?;
    let w = wall_base(ctx, &a, |a| {
        Ok(WallShape::Segment {
            a: a.req_point("a")?,
            b: a.req_point("b")?,
        })
    })?;
    add_wall(ctx, F, w)
}

pub fn polyline(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.polyline";
    let a = Args::new(
        F,
        v,
        &fields(&["points", "closed"]),
        "sand.polyline{points={{0, 0.3}, {0, 0}, {0.2, 0}}, material=\"steel\"}",
    )?;
    let w = wall_base(ctx, &a, |a| {
        Ok(WallShape::Polyline {
            points: a.req_points("points", ctx.limits.max_points)?,
            closed: a.bool("closed")?,
        })
    })?;
    add_wall(ctx, F, w)
}

pub fn arc(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.arc";
    let a = Args::new(
        F,
        v,
        &fields(&["center", "radius", "start", "sweep"]),
        "sand.arc{center={0.1, 0.2}, radius=0.05, start=math.pi, sweep=math.pi, material=\"steel\"}",
    )?;
    let w = wall_base(ctx, &a, |a| {
        Ok(WallShape::Arc {
            center: a.req_point("center")?,
            radius: a.req_num("radius")?,
            start: a.num("start")?.unwrap_or(0.0),
            sweep: a.num("sweep")?.unwrap_or(std::f64::consts::TAU),
        })
    })?;
    add_wall(ctx, F, w)
}

pub fn plane(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.plane";
    let a = Args::new(
        F,
        v,
        &fields(&["point", "normal"]),
        "sand.plane{point={0, 0}, normal={0, 1}, material=\"steel\"}",
    )?;
    let w = wall_base(ctx, &a, |a| {
        Ok(WallShape::Plane {
            point: a.req_point("point")?,
            normal: a.req_point("normal")?,
        })
    })?;
    add_wall(ctx, F, w)
}

fn end_condition(a: &Args, field: &str) -> mlua::Result<Option<SplineEndSpec>> {
    match a.string(field)?.as_deref() {
        None => Ok(None),
        Some("natural") => Ok(Some(SplineEndSpec::Natural)),
        Some("clamped") => Ok(Some(SplineEndSpec::Clamped)),
        Some(s) => Err(api_err(format!(
            "{}: `{field}` must be \"natural\" or \"clamped\", got \"{s}\"",
            a.func()
        ))),
    }
}

pub fn spline(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.spline";
    let a = Args::new(
        F,
        v,
        &fields(&[
            "points",
            "closed",
            "start_tangent",
            "end_tangent",
            "start_condition",
            "end_condition",
            "parametrisation",
            "tolerance",
            "curvature",
        ]),
        "sand.spline{points={{0, 0.3}, {0.3, 0.1}, {0.8, 0}}, material=\"steel\"}",
    )?;
    let w = wall_base(ctx, &a, |a| spline_shape(ctx, a))?;
    add_wall(ctx, F, w)
}

/// The spline of `sand.spline`'s arguments.
fn spline_shape(ctx: &Ctx, a: &Args) -> mlua::Result<WallShape> {
    const F: &str = "sand.spline";
    let mut w = SplineWallSpec::through(a.req_points("points", ctx.limits.max_points)?);
    w.closed = a.bool("closed")?;
    w.start_tangent = a.point("start_tangent")?;
    w.end_tangent = a.point("end_tangent")?;
    // A tangent given means a clamped end, unless the condition says otherwise (and is refused).
    let clamped = |t: Option<DVec2>| t.map(|_| SplineEndSpec::Clamped);
    w.start_condition = end_condition(a, "start_condition")?.or(clamped(w.start_tangent));
    w.end_condition = end_condition(a, "end_condition")?.or(clamped(w.end_tangent));
    w.parametrisation = match a.string("parametrisation")?.as_deref() {
        None => None,
        Some("chord") => Some(ParametrisationSpec::Chord),
        Some("centripetal") => Some(ParametrisationSpec::Centripetal),
        Some("function_of_x") => Some(ParametrisationSpec::FunctionOfX),
        Some(s) => {
            return Err(api_err(format!(
                "{F}: `parametrisation` must be \"chord\", \"centripetal\" or \"function_of_x\", got \"{s}\""
            )));
        }
    };
    w.tolerance = a.num("tolerance")?;
    w.curvature = a.num("curvature")?;
    Ok(WallShape::Spline(w))
}
