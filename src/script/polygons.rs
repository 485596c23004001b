//! `sand.polygon{...}`: a convex polygon particle added to the scene, checked by the scene's
//! own validation (the same errors as the file's, named by the Lua fields).

use super::Ctx;
use super::api::{Motion, check, material_or_default, scratch};
use super::args::{Args, api_err};
use crate::scene::polygons::{MAX_POLYGONS, PolygonSpec};
use mlua::Value;

/// `sand.polygon{vertices={{x, y}, ...}, material=..., density, rounding, vx, vy, omega,
/// angle, fixed, layer}`: the vertices in the world, counter-clockwise; returns the number of
/// polygons listed.
pub fn polygon(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.polygon";
    let a = Args::new(
        F,
        v,
        &[
            "vertices", "material", "density", "rounding", "vx", "vy", "omega", "angle", "fixed",
            "layer",
        ],
        "sand.polygon{vertices={{0, 0}, {0.01, 0}, {0.01, 0.01}, {0, 0.01}}, material=\"rock\"}",
    )?;
    let vertices = a.req_points("vertices", ctx.limits.max_points)?;
    let material = material_or_default(F, &ctx.scene.borrow(), a.string("material")?)?;
    let m = Motion::read(F, &a)?;
    let p = PolygonSpec {
        vertices,
        material,
        density: a.num("density")?,
        rounding: a.num("rounding")?,
        pos: None,
        angle: m.angle,
        vel: m.vel,
        omega: m.omega,
        fixed: m.fixed,
        layer: m.layer,
        force: None,
        torque: None,
    };
    let mut s = scratch(&ctx.scene.borrow());
    s.polygons.push(p.clone());
    check(F, &s, "polygons[0]", &[("vel", "vx, vy")])?;
    let mut scene = ctx.scene.borrow_mut();
    if scene.polygons.len() >= MAX_POLYGONS {
        return Err(api_err(format!("{F}: at most {MAX_POLYGONS} polygons")));
    }
    scene.polygons.push(p);
    Ok(scene.polygons.len())
}
