//! `sand.lattice`: SAND's regular and dense generators (the core's [`Lattice`], same seed, same
//! discs), with optional rules: Lua functions of the site that choose the radius, density,
//! material or layer of each disc, or leave the site empty.

use super::Ctx;
use super::api::{check, material_or_default, room_for_discs, scratch};
use super::args::{Args, api_err, number, type_of};
use crate::scene::{DiscSpec, GeneratorSpec, LatticeKindSpec};
use crate::sim::lattice::{Lattice, LatticeDisc};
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

/// What `sand.lattice` was asked for: the generator's values and the rules.
struct Request {
    kind: LatticeKindSpec,
    n: usize,
    m: usize,
    origin: DVec2,
    rmin: f64,
    rmax: f64,
    radius_rule: Option<Function>,
    /// `[min, max]`, or `None` for the material's.
    density: Option<[f64; 2]>,
    density_rule: Option<Function>,
    material: PerDisc<String>,
    layer: PerDisc<u64>,
    keep: Option<Function>,
    seed: u64,
    vel: DVec2,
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
    let req = request(ctx, &a)?;
    let core = checked_lattice(ctx, &req)?;
    // No borrow of the scene is held while a rule runs: rules may call `sand` functions.
    let mut out = Vec::with_capacity(if req.keep.is_some() { 0 } else { req.n * req.m });
    for d in core.discs() {
        if let Some(disc) = disc_at(ctx, &req, &d)? {
            out.push(disc);
        }
    }
    let added = out.len();
    room_for_discs(F, ctx, added)?;
    ctx.scene.borrow_mut().discs.extend(out);
    Ok(added)
}

/// Reads the arguments, in the order their errors are reported.
fn request(ctx: &Ctx, a: &Args) -> mlua::Result<Request> {
    let kind = super::rules::lattice_kind(F, a)?;
    let n = a.req_uint("n")? as usize;
    let m = a.req_uint("m")? as usize;
    let origin = DVec2::new(a.req_num("x0")?, a.req_num("y0")?);
    let (radius_rule, rmin, rmax) = radius_range(a)?;
    let (density_rule, density) = density_range(a)?;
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
    Ok(Request {
        kind,
        n,
        m,
        origin,
        rmin,
        rmax,
        radius_rule,
        density,
        density_rule,
        material,
        layer,
        keep: a.rule("keep")?,
        seed: a.uint("seed")?.unwrap_or(0),
        vel: super::rules::velocity(a)?,
    })
}

/// The radius: a range, one number, or a rule over the range (`rmax` at least).
fn radius_range(a: &Args) -> mlua::Result<(Option<Function>, f64, f64)> {
    let rule = a.function("radius")?;
    let fixed = match (&rule, a.value("radius")?) {
        (None, Value::Nil) | (Some(_), _) => None,
        (None, v) => Some(number(F, "radius", &v)?),
    };
    let (rmin, rmax) = match (a.num("rmin")?, a.num("rmax")?, fixed) {
        (Some(lo), Some(hi), None) => (lo, hi),
        (None, None, Some(r)) => (r, r),
        (None, Some(hi), None) if rule.is_some() => (hi, hi),
        _ => {
            return Err(api_err(format!(
                "{F}: give `rmin` and `rmax` (or one `radius`; with a radius rule, at least `rmax`)"
            )));
        }
    };
    Ok((rule, rmin, rmax))
}

/// The density: a range, one number, a rule, or the material's (`None`).
fn density_range(a: &Args) -> mlua::Result<(Option<Function>, Option<[f64; 2]>)> {
    let rule = a.function("density")?;
    let fixed = match (&rule, a.value("density")?) {
        (None, Value::Nil) | (Some(_), _) => None,
        (None, v) => Some(number(F, "density", &v)?),
    };
    let range = match (a.num("density_min")?, a.num("density_max")?, fixed) {
        (Some(lo), Some(hi), None) => Some([lo, hi]),
        (None, None, Some(d)) => Some([d, d]),
        (None, None, None) => None,
        _ => {
            return Err(api_err(format!(
                "{F}: give both `density_min` and `density_max`, or one `density`"
            )));
        }
    };
    Ok((rule, range))
}

/// The core's lattice of the request, after the core's own checks of the generator it is (with
/// the first material for a material rule) and of the room left for its discs.
fn checked_lattice(ctx: &Ctx, req: &Request) -> mlua::Result<Lattice> {
    let base = match &req.material {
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
        kind: req.kind,
        n: req.n,
        m: req.m,
        origin: req.origin,
        radius: [req.rmin, req.rmax],
        density: req.density,
        material: base.clone(),
        seed: req.seed,
        vel: req.vel,
        layer: 0,
    };
    let mut s = scratch(&ctx.scene.borrow());
    s.generators.push(g.clone());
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
    room_for_discs(F, ctx, req.n * req.m)?;
    let rho = ctx.scene.borrow().materials[&base].density;
    Ok(g.lattice(rho))
}

/// The disc of the lattice's site `d`, as the rules make it; `None` where `keep` leaves the
/// site empty.
fn disc_at(ctx: &Ctx, req: &Request, d: &LatticeDisc) -> mlua::Result<Option<DiscSpec>> {
    let (i, j, p) = (d.i, d.j, d.pos);
    if let Some(k) = &req.keep {
        match call(k, "keep", i, j, p, None)? {
            Value::Nil | Value::Boolean(false) => return Ok(None),
            _ => {}
        }
    }
    let radius = match &req.radius_rule {
        None => d.radius,
        Some(r) => {
            let r = rule_number(r, "radius", i, j, p, d.radius)?;
            let rmax = req.rmax;
            if !(r > 0.0 && r <= rmax) {
                return Err(api_err(format!(
                    "{F}: the radius rule gave {r} at i = {i}, j = {j}: it must be in (0, rmax = {rmax}] (sites are 2 rmax apart)"
                )));
            }
            r
        }
    };
    let density = match &req.density_rule {
        None => req.density.map(|_| d.density),
        Some(r) => {
            let v = call(r, "density", i, j, p, Some(d.density))?;
            Some(super::rules::density(F, &v, &format!("i = {i}, j = {j}"))?)
        }
    };
    let material = material_at(ctx, &req.material, i, j, p)?;
    let layer = layer_at(&req.layer, i, j, p)?;
    Ok(Some(DiscSpec {
        density,
        vel: req.vel,
        layer: u32::try_from(layer)
            .map_err(|_| api_err(format!("{F}: `layer` is too large: {layer}")))?,
        ..DiscSpec::new(p, radius, &material)
    }))
}

/// The material of site `(i, j)`: the fixed one, or the rule's, which must be defined.
fn material_at(
    ctx: &Ctx,
    material: &PerDisc<String>,
    i: usize,
    j: usize,
    p: DVec2,
) -> mlua::Result<String> {
    match material {
        PerDisc::Fixed(name) => Ok(name.clone()),
        PerDisc::Rule(r) => {
            let v = call(r, "material", i, j, p, None)?;
            super::rules::material(F, ctx, v, &format!("i = {i}, j = {j}"))
        }
    }
}

/// The layer of site `(i, j)`: the fixed one, or the rule's, a non-negative integer.
fn layer_at(layer: &PerDisc<u64>, i: usize, j: usize, p: DVec2) -> mlua::Result<u64> {
    match layer {
        PerDisc::Fixed(l) => Ok(*l),
        PerDisc::Rule(r) => {
            let v = call(r, "layer", i, j, p, None)?;
            Ok(super::rules::layer(F, &v, &format!("i = {i}, j = {j}"))?.into())
        }
    }
}
