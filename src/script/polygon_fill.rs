//! `sand.polygon_lattice{...}` and `sand.voronoi{...}`: the scene file's polygon generators
//! (random convex polygons on the regular and dense lattices, Voronoi fills of a rectangle
//! or a convex region) from Lua, each polygon then passed to rule functions, as
//! `sand.lattice` passes its discs: `keep`, `material`, `layer`, `density`.
//!
//! The polygons are made by the scene's own expansion of the generator (the same seed gives
//! the same polygons as the file's `polygon_generators` / `voronoi_fills`), then listed one by
//! one in `polygons` (body-frame vertices and centroid), so that the rules can change each.
//! A lattice's rules are called with the site `(i, j, x, y)`, a fill's with the fragment
//! `(k, x, y, area)`; the density rule gets the drawn density as a fifth argument.

use super::Ctx;
use super::api::{check, material_or_default, scratch};
use super::args::{Args, api_err, number};
use crate::scene::polygons::{MAX_POLYGONS, PolygonGeneratorSpec, PolygonSpec, VoronoiSpec};
use crate::scene::{LatticeKindSpec, Scene};
use crate::sim::lattice::Lattice;
use crate::sim::{DVec2, Polygons};
use mlua::{Function, Value};

/// The rules of a polygon generator.
struct Rules {
    keep: Option<Function>,
    material: Option<Function>,
    layer: Option<Function>,
    density: Option<Function>,
}

impl Rules {
    fn read(a: &Args) -> mlua::Result<Self> {
        Ok(Self {
            keep: a.rule("keep")?,
            material: a.function("material")?,
            layer: a.function("layer")?,
            density: a.function("density")?,
        })
    }
}

/// Where a rule is called: its arguments, and how a message names the place.
#[derive(Clone, Copy)]
struct Site {
    /// The first two arguments: `(i, j)` on a lattice, `(k, area)` in a fill (the area is the
    /// fourth argument).
    a: f64,
    b: f64,
    pos: DVec2,
    lattice: bool,
}

impl Site {
    fn call(&self, f: &Function, extra: Option<f64>) -> mlua::Result<Value> {
        let (x, y) = (self.pos.x, self.pos.y);
        if self.lattice {
            let (i, j) = (self.a as u64, self.b as u64);
            match extra {
                Some(z) => f.call((i, j, x, y, z)),
                None => f.call((i, j, x, y)),
            }
        } else {
            let k = self.a as u64;
            match extra {
                Some(z) => f.call((k, x, y, self.b, z)),
                None => f.call((k, x, y, self.b)),
            }
        }
    }

    fn name(&self) -> String {
        if self.lattice {
            format!("site i = {}, j = {}", self.a, self.b)
        } else {
            format!("fragment {}", self.a)
        }
    }
}

/// The polygon `i` of `made` as a listed polygon (body frame and centroid), after the rules;
/// `None` where `keep` drops it.
fn listed(
    func: &str,
    ctx: &Ctx,
    rules: &Rules,
    base: &str,
    made: &Polygons,
    i: usize,
    site: Site,
) -> mlua::Result<Option<PolygonSpec>> {
    if let Some(k) = &rules.keep {
        match site.call(k, None)? {
            Value::Nil | Value::Boolean(false) => return Ok(None),
            _ => {}
        }
    }
    let at = site.name();
    let material = match &rules.material {
        None => base.to_string(),
        Some(r) => super::rules::material(func, ctx, site.call(r, None)?, &at)?,
    };
    let layer = match &rules.layer {
        None => made.layer[i],
        Some(r) => super::rules::layer(func, &site.call(r, None)?, &at)?,
    };
    let density = match &rules.density {
        None => made.density[i],
        Some(r) => super::rules::density(func, &site.call(r, Some(made.density[i]))?, &at)?,
    };
    Ok(Some(PolygonSpec {
        vertices: made.shape[i].vertices().to_vec(),
        material,
        density: Some(density),
        rounding: Some(made.rounding(i)),
        pos: Some(made.pos[i]),
        angle: made.angle[i],
        vel: made.vel[i],
        omega: 0.0,
        fixed: false,
        layer,
        force: None,
        torque: None,
    }))
}

/// The polygons of a scratch scene holding one generator.
fn made(func: &str, s: &Scene) -> mlua::Result<Polygons> {
    let index = crate::scene::build::material_indices(s);
    crate::scene::polygons::polygons(s, &index)
        .map(|(p, _)| p)
        .map_err(|e| api_err(format!("{func}: {e}")))
}

/// Appends `out` to the scene's polygons, within [`MAX_POLYGONS`]; returns how many.
fn append(func: &str, ctx: &Ctx, out: Vec<PolygonSpec>) -> mlua::Result<usize> {
    let mut scene = ctx.scene.borrow_mut();
    if scene.polygons.len() + out.len() > MAX_POLYGONS {
        return Err(api_err(format!("{func}: at most {MAX_POLYGONS} polygons")));
    }
    let n = out.len();
    scene.polygons.extend(out);
    Ok(n)
}

/// The base material: the one named (a string), the only one defined, or (with a material
/// rule) the first defined.
fn base_material(func: &str, ctx: &Ctx, a: &Args) -> mlua::Result<String> {
    match a.value("material")? {
        Value::Function(_) => {
            let s = ctx.scene.borrow();
            s.materials
                .keys()
                .next()
                .cloned()
                .ok_or_else(|| api_err(format!("{func}: no material is defined yet")))
        }
        _ => material_or_default(func, &ctx.scene.borrow(), a.string("material")?),
    }
}

/// A `[min, max]` range from `name_min` and `name_max`, or one `name`; `None` if neither.
fn range(func: &str, a: &Args, name: &str) -> mlua::Result<Option<[f64; 2]>> {
    let lo = a.num(&format!("{name}_min"))?;
    let hi = a.num(&format!("{name}_max"))?;
    let one = match a.value(name)? {
        Value::Nil | Value::Function(_) => None,
        v => Some(number(func, name, &v)?),
    };
    match (lo, hi, one) {
        (Some(lo), Some(hi), None) => Ok(Some([lo, hi])),
        (None, None, Some(x)) => Ok(Some([x, x])),
        (None, None, None) => Ok(None),
        _ => Err(api_err(format!(
            "{func}: give both `{name}_min` and `{name}_max`, or one `{name}`"
        ))),
    }
}

/// `sand.polygon_lattice{kind, n, m, x0, y0, size_min, size_max (or size), sides_min,
/// sides_max (or sides), elongation_min, elongation_max, density_min, density_max (or
/// density: a number or a rule), material (a name or a rule), seed, rounding, vx, vy, layer
/// (a number or a rule), keep}`: returns the number of polygons added.
pub fn polygon_lattice(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.polygon_lattice";
    let a = Args::new(
        F,
        v,
        &[
            "kind",
            "n",
            "m",
            "x0",
            "y0",
            "size_min",
            "size_max",
            "size",
            "sides_min",
            "sides_max",
            "sides",
            "elongation_min",
            "elongation_max",
            "elongation",
            "density_min",
            "density_max",
            "density",
            "material",
            "seed",
            "rounding",
            "vx",
            "vy",
            "layer",
            "keep",
        ],
        "sand.polygon_lattice{kind=\"dense\", n=10, m=5, x0=0.01, y0=0.01, size_min=0.008, size_max=0.01, sides_min=4, sides_max=8, material=\"rock\"}",
    )?;
    let kind = super::rules::lattice_kind(F, &a)?;
    let size = range(F, &a, "size")?.ok_or_else(|| {
        api_err(format!(
            "{F}: give `size_min` and `size_max`, or one `size`"
        ))
    })?;
    let sides = range(F, &a, "sides")?.ok_or_else(|| {
        api_err(format!(
            "{F}: give `sides_min` and `sides_max`, or one `sides`"
        ))
    })?;
    let whole = |x: f64, what: &str| {
        if x >= 0.0 && x.fract() == 0.0 && x <= 1e6 {
            Ok(x as usize)
        } else {
            Err(api_err(format!(
                "{F}: `{what}` must be a whole number, got {x}"
            )))
        }
    };
    let rules = Rules::read(&a)?;
    let base = base_material(F, ctx, &a)?;
    let g = PolygonGeneratorSpec {
        kind,
        n: a.req_uint("n")? as usize,
        m: a.req_uint("m")? as usize,
        origin: DVec2::new(a.req_num("x0")?, a.req_num("y0")?),
        size,
        sides: [whole(sides[0], "sides_min")?, whole(sides[1], "sides_max")?],
        elongation: range(F, &a, "elongation")?.unwrap_or([1.0, 1.0]),
        density: range(F, &a, "density")?,
        material: base.clone(),
        seed: a.uint("seed")?.unwrap_or(0),
        rounding: a.num("rounding")?,
        vel: super::rules::velocity(&a)?,
        layer: super::rules::fixed_layer(F, &a)?,
    };
    if g.n.saturating_mul(g.m) > MAX_POLYGONS {
        return Err(api_err(format!("{F}: at most {MAX_POLYGONS} polygons")));
    }
    let mut s = scratch(&ctx.scene.borrow());
    s.polygon_generators.push(g.clone());
    check(
        F,
        &s,
        "polygon_generators[0]",
        &[
            ("origin", "x0, y0"),
            ("size", "size_min, size_max"),
            ("sides", "sides_min, sides_max"),
            ("elongation", "elongation_min, elongation_max"),
            ("density", "density_min, density_max"),
            ("n", "n, m"),
        ],
    )?;
    let made = made(F, &s)?;
    let rho = s.materials[&base].density;
    let sites = Lattice {
        kind: match kind {
            LatticeKindSpec::Regular => crate::sim::lattice::LatticeKind::Regular,
            LatticeKindSpec::Dense => crate::sim::lattice::LatticeKind::Dense,
        },
        n: g.n,
        m: g.m,
        origin: g.origin,
        radius: [0.5 * size[0], 0.5 * size[1]],
        density: g.density.unwrap_or([rho, rho]),
        seed: g.seed,
    }
    .discs();
    // No borrow of the scene is held while a rule runs: rules may call `sand` functions.
    let mut out = Vec::with_capacity(made.len());
    for (k, site) in sites.iter().enumerate() {
        let at = Site {
            a: site.i as f64,
            b: site.j as f64,
            pos: made.pos[k],
            lattice: true,
        };
        out.extend(listed(F, ctx, &rules, &base, &made, k, at)?);
    }
    append(F, ctx, out)
}

/// `sand.voronoi{x0, y0, x1, y1 (a rectangle) or region={{x, y}, ...} (convex,
/// counter-clockwise), cells, gap, relax, seed, density_min, density_max (or density: a
/// number or a rule), material (a name or a rule), rounding, vx, vy, layer (a number or a
/// rule), keep}`: returns the number of fragments added.
pub fn voronoi(ctx: &Ctx, v: Value) -> mlua::Result<usize> {
    const F: &str = "sand.voronoi";
    let a = Args::new(
        F,
        v,
        &[
            "x0",
            "y0",
            "x1",
            "y1",
            "region",
            "cells",
            "gap",
            "relax",
            "seed",
            "density_min",
            "density_max",
            "density",
            "material",
            "rounding",
            "vx",
            "vy",
            "layer",
            "keep",
        ],
        "sand.voronoi{x0=0, y0=0, x1=0.5, y1=0.2, cells=100, gap=0.001, material=\"rock\"}",
    )?;
    let region = a.points("region", ctx.limits.max_points)?;
    let rect = match (a.num("x0")?, a.num("y0")?, a.num("x1")?, a.num("y1")?) {
        (Some(x0), Some(y0), Some(x1), Some(y1)) => Some([DVec2::new(x0, y0), DVec2::new(x1, y1)]),
        (None, None, None, None) => None,
        _ => {
            return Err(api_err(format!(
                "{F}: a rectangle needs all of `x0`, `y0`, `x1`, `y1`"
            )));
        }
    };
    let rules = Rules::read(&a)?;
    let base = base_material(F, ctx, &a)?;
    let cells = a.req_uint("cells")? as usize;
    if cells > MAX_POLYGONS {
        return Err(api_err(format!("{F}: at most {MAX_POLYGONS} polygons")));
    }
    let spec = VoronoiSpec {
        rect,
        region,
        cells,
        gap: a.req_num("gap")?,
        relax: a.uint("relax")?.unwrap_or(0) as usize,
        seed: a.uint("seed")?.unwrap_or(0),
        density: range(F, &a, "density")?,
        material: base.clone(),
        rounding: a.num("rounding")?,
        vel: super::rules::velocity(&a)?,
        layer: super::rules::fixed_layer(F, &a)?,
    };
    let mut s = scratch(&ctx.scene.borrow());
    s.voronoi_fills.push(spec.clone());
    check(
        F,
        &s,
        "voronoi_fills[0]",
        &[
            ("rect", "x0, y0, x1, y1"),
            ("density", "density_min, density_max"),
        ],
    )?;
    let made = made(F, &s)?;
    let mut out = Vec::with_capacity(made.len());
    for k in 0..made.len() {
        let at = Site {
            a: k as f64,
            b: made.shape[k].area(),
            pos: made.pos[k],
            lattice: false,
        };
        out.extend(listed(F, ctx, &rules, &base, &made, k, at)?);
    }
    append(F, ctx, out)
}
