//! `sand.lattice`: SAND's regular and dense generators (the core's [`Lattice`], same seed, same
//! discs), with optional rules: Lua functions of the site that choose the radius, density,
//! material or layer of each disc, or leave the site empty.

use super::Ctx;
use super::api::{check, material_or_default, room_for_discs, scratch};
use super::args::{Args, api_err, number, type_of};
use crate::scene::{DiscSpec, GeneratorSpec, LatticeKindSpec};
use crate::sim::lattice::{Lattice, LatticeKind};
use glam::DVec2;
use mlua::{Function, Value};

const F: &str = "sand.lattice";

/// A per-disc value: the same for every disc, or a rule.
enum PerDisc<T> {
    Fixed(T),
    Rule(Function),
}

/// Calls a rule at site `(i, j)`, position `p`, with `drawn` (the core's random value) as a
/// fifth argument when there is one.
fn call(
    rule: &Function,
    what: &str,
    i: usize,
    j: usize,
    p: DVec2,
    drawn: Option<f64>,
) -> mlua::Result<Value> {
    let v: Value = match drawn {
        Some(z) => rule.call((i, j, p.x, p.y, z))?,
        None => rule.call((i, j, p.x, p.y))?,
    };
    if v.is_nil() && what != "keep" {
        return Err(api_err(format!(
            "{F}: the `{what}` rule returned nothing at site i = {i}, j = {j}"
        )));
    }
    Ok(v)
}

fn rule_number(
    rule: &Function,
    what: &str,
    i: usize,
    j: usize,
    p: DVec2,
    drawn: f64,
) -> mlua::Result<f64> {
    let v = call(rule, what, i, j, p, Some(drawn))?;
    number(F, &format!("{what} rule (at i = {i}, j = {j})"), &v)
}

/// Adds the lattice's discs to the scene; returns how many.
pub fn lattice(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    let a = Args::new(
        F,
        v,
        &[
            "kind",
            "n",
            "m",
            "x0",
            "y0",
            "rmin",
            "rmax",
            "radius",
            "density_min",
            "density_max",
            "density",
            "material",
            "seed",
            "vx",
            "vy",
            "layer",
            "keep",
        ],
        "sand.lattice{kind=\"dense\", n=10, m=5, x0=0.01, y0=0.01, rmin=0.004, rmax=0.005, material=\"sand\"}",
    )?;
    let kind = match a.string("kind")?.as_deref() {
        Some("dense") | None => LatticeKindSpec::Dense,
        Some("regular") => LatticeKindSpec::Regular,
        Some(s) => {
            return Err(api_err(format!(
                "{F}: `kind` must be \"dense\" or \"regular\", got \"{s}\""
            )));
        }
    };
    let n = a.req_uint("n")? as usize;
    let m = a.req_uint("m")? as usize;
    let origin = DVec2::new(a.req_num("x0")?, a.req_num("y0")?);

    // Radius: a range, one number, or a rule over the range.
    let radius_rule = a.function("radius")?;
    let fixed_radius = match (&radius_rule, a.value("radius")?) {
        (None, Value::Nil) | (Some(_), _) => None,
        (None, v) => Some(number(F, "radius", &v)?),
    };
    let (rmin, rmax) = match (a.num("rmin")?, a.num("rmax")?, fixed_radius) {
        (Some(lo), Some(hi), None) => (lo, hi),
        (None, None, Some(r)) => (r, r),
        (None, Some(hi), None) if radius_rule.is_some() => (hi, hi),
        _ => {
            return Err(api_err(format!(
                "{F}: give `rmin` and `rmax` (or one `radius`; with a radius rule, at least `rmax`)"
            )));
        }
    };

    // Density: a range, one number, a rule, or the material's.
    let density_rule = a.function("density")?;
    let fixed_density = match (&density_rule, a.value("density")?) {
        (None, Value::Nil) | (Some(_), _) => None,
        (None, v) => Some(number(F, "density", &v)?),
    };
    let density = match (a.num("density_min")?, a.num("density_max")?, fixed_density) {
        (Some(lo), Some(hi), None) => Some([lo, hi]),
        (None, None, Some(d)) => Some([d, d]),
        (None, None, None) => None,
        _ => {
            return Err(api_err(format!(
                "{F}: give both `density_min` and `density_max`, or one `density`"
            )));
        }
    };

    let material = match a.value("material")? {
        Value::Function(f) => PerDisc::Rule(f),
        Value::Nil => PerDisc::Fixed(material_or_default(F, &ctx.scene.borrow(), None)?),
        Value::String(s) => PerDisc::Fixed(s.to_str()?.to_string()),
        v => {
            return Err(api_err(format!(
                "{F}: `material` must be a name or a function, got {}",
                type_of(&v)
            )));
        }
    };
    let layer = match a.value("layer")? {
        Value::Function(f) => PerDisc::Rule(f),
        _ => PerDisc::Fixed(a.uint("layer")?.unwrap_or(0)),
    };
    let keep = a.rule("keep")?;
    let seed = a.uint("seed")?.unwrap_or(0);
    let vel = DVec2::new(a.num("vx")?.unwrap_or(0.0), a.num("vy")?.unwrap_or(0.0));

    // The core's own checks, on the generator this is (with the first material for a rule).
    let base = match &material {
        PerDisc::Fixed(name) => name.clone(),
        PerDisc::Rule(_) => material_or_default(F, &ctx.scene.borrow(), None).or_else(|_| {
            ctx.scene
                .borrow()
                .materials
                .keys()
                .next()
                .cloned()
                .ok_or_else(|| api_err(format!("{F}: no material is defined yet")))
        })?,
    };
    let g = GeneratorSpec {
        kind,
        n,
        m,
        origin,
        radius: [rmin, rmax],
        density,
        material: base.clone(),
        seed,
        vel,
        layer: 0,
    };
    let mut s = scratch(&ctx.scene.borrow());
    s.generators.push(g);
    check(
        F,
        &s,
        "generators[0]",
        &[
            ("origin", "x0, y0"),
            ("radius", "rmin, rmax"),
            ("radius[0]", "rmin"),
            ("radius[1]", "rmax"),
            ("density", "density_min, density_max"),
            ("density[0]", "density_min"),
            ("density[1]", "density_max"),
            ("n", "n, m"),
        ],
    )?;
    room_for_discs(F, ctx, n * m)?;

    let rho = ctx.scene.borrow().materials[&base].density;
    let core = Lattice {
        kind: match kind {
            LatticeKindSpec::Regular => LatticeKind::Regular,
            LatticeKindSpec::Dense => LatticeKind::Dense,
        },
        n,
        m,
        origin,
        radius: [rmin, rmax],
        density: density.unwrap_or([rho, rho]),
        seed,
    };
    // No borrow of the scene is held while a rule runs: rules may call `sand` functions.
    let mut out = Vec::with_capacity(if keep.is_some() { 0 } else { n * m });
    for d in core.discs() {
        let (i, j, p) = (d.i, d.j, d.pos);
        if let Some(k) = &keep {
            match call(k, "keep", i, j, p, None)? {
                Value::Nil | Value::Boolean(false) => continue,
                _ => {}
            }
        }
        let radius = match &radius_rule {
            None => d.radius,
            Some(r) => {
                let r = rule_number(r, "radius", i, j, p, d.radius)?;
                if !(r > 0.0 && r <= rmax) {
                    return Err(api_err(format!(
                        "{F}: the radius rule gave {r} at i = {i}, j = {j}: it must be in (0, rmax = {rmax}] (sites are 2 rmax apart)"
                    )));
                }
                r
            }
        };
        let density = match &density_rule {
            None => density.map(|_| d.density),
            Some(r) => {
                let rho = rule_number(r, "density", i, j, p, d.density)?;
                if rho <= 0.0 {
                    return Err(api_err(format!(
                        "{F}: the density rule gave {rho} at i = {i}, j = {j}: it must be positive"
                    )));
                }
                Some(rho)
            }
        };
        let material = match &material {
            PerDisc::Fixed(name) => name.clone(),
            PerDisc::Rule(r) => match call(r, "material", i, j, p, None)? {
                Value::String(s) => {
                    let s = s.to_str()?.to_string();
                    if !ctx.scene.borrow().materials.contains_key(&s) {
                        return Err(api_err(format!(
                            "{F}: the material rule gave `{s}` at i = {i}, j = {j}, which is not defined"
                        )));
                    }
                    s
                }
                v => {
                    return Err(api_err(format!(
                        "{F}: the material rule must return a material name, got {} at i = {i}, j = {j}",
                        type_of(&v)
                    )));
                }
            },
        };
        let layer = match &layer {
            PerDisc::Fixed(l) => *l,
            PerDisc::Rule(r) => {
                let v = call(r, "layer", i, j, p, None)?;
                let l = number(F, &format!("layer rule (at i = {i}, j = {j})"), &v)?;
                if !(l >= 0.0 && l.fract() == 0.0 && l <= u32::MAX as f64) {
                    return Err(api_err(format!(
                        "{F}: the layer rule gave {l} at i = {i}, j = {j}: it must be an integer >= 0"
                    )));
                }
                l as u64
            }
        };
        out.push(DiscSpec {
            pos: p,
            radius,
            material,
            density,
            vel,
            omega: 0.0,
            angle: 0.0,
            fixed: false,
            layer: u32::try_from(layer)
                .map_err(|_| api_err(format!("{F}: `layer` is too large: {layer}")))?,
            force: None,
            torque: None,
        });
    }
    let added = out.len();
    room_for_discs(F, ctx, added)?;
    ctx.scene.borrow_mut().discs.extend(out);
    Ok(added)
}
