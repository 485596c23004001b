//! What the generators of the Lua API (`sand.lattice`, `sand.polygon_lattice`,
//! `sand.voronoi`) read alike: the lattice's kind, the velocity and the fixed layer of every
//! particle, and the checks of what a rule function returned (a material, a layer, a
//! density), one place for each message; `at` names the site (`i = 0, j = 1`, `site i = 0,
//! j = 1`, `fragment 3`).

use super::Ctx;
use super::args::{Args, api_err, number, type_of};
use crate::scene::LatticeKindSpec;
use crate::sim::DVec2;
use mlua::Value;

/// `kind`: `"dense"` (the default) or `"regular"`.
pub(super) fn lattice_kind(func: &str, a: &Args) -> mlua::Result<LatticeKindSpec> {
    match a.string("kind")?.as_deref() {
        Some("dense") | None => Ok(LatticeKindSpec::Dense),
        Some("regular") => Ok(LatticeKindSpec::Regular),
        Some(s) => Err(api_err(format!(
            "{func}: `kind` must be \"dense\" or \"regular\", got \"{s}\""
        ))),
    }
}

/// `vx`, `vy` (m/s), 0 where absent.
pub(super) fn velocity(a: &Args) -> mlua::Result<DVec2> {
    Ok(DVec2::new(
        a.num("vx")?.unwrap_or(0.0),
        a.num("vy")?.unwrap_or(0.0),
    ))
}

/// `layer` as a number (0 where absent, and where a rule gives each particle its own).
pub(super) fn fixed_layer(func: &str, a: &Args) -> mlua::Result<u32> {
    match a.value("layer")? {
        Value::Function(_) => Ok(0),
        _ => u32::try_from(a.uint("layer")?.unwrap_or(0))
            .map_err(|_| api_err(format!("{func}: `layer` is too large"))),
    }
}

/// The material rule's value `v` at `at`: a name the scene defines.
pub(super) fn material(func: &str, ctx: &Ctx, v: Value, at: &str) -> mlua::Result<String> {
    match v {
        Value::String(s) => {
            let s = s.to_str()?.to_string();
            if !ctx.scene.borrow().materials.contains_key(&s) {
                return Err(api_err(format!(
                    "{func}: the material rule gave `{s}` at {at}, which is not defined"
                )));
            }
            Ok(s)
        }
        v => Err(api_err(format!(
            "{func}: the material rule must return a material name, got {} at {at}",
            type_of(&v)
        ))),
    }
}

/// The layer rule's value `v` at `at`: an integer from 0 to `u32::MAX`.
pub(super) fn layer(func: &str, v: &Value, at: &str) -> mlua::Result<u32> {
    let l = number(func, &format!("layer rule (at {at})"), v)?;
    if !(l >= 0.0 && l.fract() == 0.0 && l <= u32::MAX as f64) {
        return Err(api_err(format!(
            "{func}: the layer rule gave {l} at {at}: it must be an integer >= 0"
        )));
    }
    Ok(l as u32)
}

/// The density rule's value `v` at `at` (kg/m^3): a positive number (finite: `number`
/// refuses the others).
pub(super) fn density(func: &str, v: &Value, at: &str) -> mlua::Result<f64> {
    let rho = number(func, &format!("density rule (at {at})"), v)?;
    if rho <= 0.0 {
        return Err(api_err(format!(
            "{func}: the density rule gave {rho} at {at}: it must be positive"
        )));
    }
    Ok(rho)
}
