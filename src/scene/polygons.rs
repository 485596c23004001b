//! Polygon particles in the scene file: polygons one by one, random convex polygons on the
//! regular and dense lattices, Voronoi fills of a region; their validation (each error names
//! the element), their expansion into the core's [`Polygons`], the overlap check at the start,
//! and their part of a saved state (docs/scene-format.md, "Polygons").

use super::error::num;
use super::{LatticeKindSpec, Scene, SceneError, is_false, is_zero, is_zero_u32, is_zero_vec};
use crate::sim::detect::polygons::{PolygonContact, PolygonPair};
use crate::sim::lattice::{Lattice, LatticeKind};
use crate::sim::polygon::{PointFeature, Polygon, PolygonError, RandomPolygons, VoronoiFill};
use crate::sim::{PolygonInit, Polygons, World};

use glam::DVec2;
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Rounding radius of a polygon's corners when none is given, as a fraction of its bounding
/// radius (docs/polygons.md: well above the overlaps, well below the size).
pub const DEFAULT_ROUNDING: f64 = 0.05;

/// Largest number of polygons a scene may hold, listed and generated together.
pub const MAX_POLYGONS: usize = 2_000_000;

/// One polygon particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Vertices (m), counter-clockwise, convex, at least 3: in the world for a polygon placed
    /// by them; about the centroid (the body frame) when `pos` is given.
    pub vertices: Vec<DVec2>,
    /// Material name.
    pub material: String,
    /// Density (kg/m^3); absent: the material's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Rounding radius of the corners (m); absent: [`DEFAULT_ROUNDING`] of the bounding radius
    /// (halved until the shape takes it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rounding: Option<f64>,
    /// Centroid (m): with it, `vertices` are the body frame's (what a saved state writes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pos: Option<DVec2>,
    /// Rotation of the body about its centroid (rad, counter-clockwise).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle: f64,
    /// Velocity of the centroid (m/s).
    #[serde(default, skip_serializing_if = "is_zero_vec")]
    pub vel: DVec2,
    /// Angular velocity (rad/s).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub omega: f64,
    /// A fixed polygon never moves.
    #[serde(default, skip_serializing_if = "is_false")]
    pub fixed: bool,
    /// Layer tag.
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub layer: u32,
    /// Force of the last evaluation (saved states only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<DVec2>,
    /// Torque of the last evaluation (saved states only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
}

/// Random convex polygons on a lattice (the disc generators' lattices): each polygon drawn by
/// [`RandomPolygons`] with its bounding circle the lattice disc's, so none overlap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonGeneratorSpec {
    /// `"regular"` or `"dense"`.
    pub kind: LatticeKindSpec,
    /// Columns.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Centre of the first polygon's bounding circle.
    pub origin: DVec2,
    /// Bounding diameters `[min, max]` (m); the lattice's spacing is the largest.
    pub size: [f64; 2],
    /// Number of sides `[min, max]`, at least 3.
    pub sides: [usize; 2],
    /// Axis ratio of the ellipse the vertices are drawn on, `[min, max]`, at least 1.
    #[serde(default = "unit_range")]
    pub elongation: [f64; 2],
    /// Densities `[min, max]`; absent: the material's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<[f64; 2]>,
    /// Material name.
    pub material: String,
    /// Seed of the random shapes, sizes and densities.
    #[serde(default)]
    pub seed: u64,
    /// Rounding radius (m); absent: as for one polygon.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rounding: Option<f64>,
    /// Velocity of every polygon.
    #[serde(default, skip_serializing_if = "is_zero_vec")]
    pub vel: DVec2,
    /// Layer tag of every polygon.
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub layer: u32,
}

fn unit_range() -> [f64; 2] {
    [1.0, 1.0]
}

/// A Voronoi fill: angular fragments that tile a convex region with a gap between them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VoronoiSpec {
    /// A rectangle `[lower left, upper right]` to fill; or give `region`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rect: Option<[DVec2; 2]>,
    /// A convex counter-clockwise polygon to fill; or give `rect`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<Vec<DVec2>>,
    /// Number of cells (seeds).
    pub cells: usize,
    /// Gap between neighbouring fragments (m).
    pub gap: f64,
    /// Lloyd iterations (rounder, more even cells).
    #[serde(default)]
    pub relax: usize,
    /// Seed of the cells and densities.
    #[serde(default)]
    pub seed: u64,
    /// Densities `[min, max]`; absent: the material's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<[f64; 2]>,
    /// Material name.
    pub material: String,
    /// Rounding radius (m); absent: as for one polygon.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rounding: Option<f64>,
    /// Velocity of every fragment.
    #[serde(default, skip_serializing_if = "is_zero_vec")]
    pub vel: DVec2,
    /// Layer tag of every fragment.
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub layer: u32,
}

impl VoronoiSpec {
    /// The core's fill.
    fn fill(&self) -> VoronoiFill {
        let region = match (&self.rect, &self.region) {
            (Some([lo, hi]), _) => vec![*lo, DVec2::new(hi.x, lo.y), *hi, DVec2::new(lo.x, hi.y)],
            (None, Some(r)) => r.clone(),
            (None, None) => Vec::new(),
        };
        VoronoiFill {
            region,
            cells: self.cells,
            gap: self.gap,
            relax: self.relax,
            seed: self.seed,
        }
    }
}

/// The feature of a polygon contact, as written: `{"vertex": 2}` (a core vertex of the
/// polygon), `{"point": 1}` (of the other body: a core vertex, a wall's end), `"single"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureSpec {
    /// A core vertex of the polygon.
    Vertex(u16),
    /// A point of the other body.
    Point(u16),
    /// The single contact of a disc or of the convex side of an arc.
    Single,
}

/// What the other body of a saved polygon contact is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OtherSpec {
    /// Another polygon (`other` its index in `polygons`).
    Polygon,
    /// A disc (`other` its index in `discs`).
    Disc,
    /// A wall (`other` its index in `walls`, with `segment`).
    Wall,
}

/// A polygon contact's history, in a saved state: what the run continues from to the bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonContactSpec {
    /// The polygon (index in `polygons`).
    pub polygon: usize,
    /// What the other body is.
    pub with: OtherSpec,
    /// Its index.
    pub other: usize,
    /// Segment of the wall (0 but for polylines and splines).
    #[serde(default, skip_serializing_if = "is_zero_usize")]
    pub segment: usize,
    /// The feature that touches.
    pub feature: FeatureSpec,
    /// Tangential spring force (N).
    pub ft: f64,
    /// Tangential force applied at the last step (N).
    pub ft_total: f64,
    /// Rolling moment (N m).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mr: f64,
    /// Normal force of the last step (N).
    #[serde(rename = "fn")]
    pub normal_force: f64,
    /// Unit normal, from the other body to the polygon.
    pub normal: DVec2,
    /// Contact point (m).
    pub point: DVec2,
    /// Overlap (m).
    pub overlap: f64,
}

fn is_zero_usize(x: &usize) -> bool {
    *x == 0
}

type Check = Result<(), SceneError>;

fn invalid(at: &str, message: String) -> SceneError {
    SceneError::invalid(at, message)
}

fn finite_point(at: &str, p: DVec2) -> Check {
    if p.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            at,
            format!("must be finite, got [{}, {}]", num(p.x), num(p.y)),
        ))
    }
}

fn finite(at: &str, x: f64) -> Check {
    if x.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            at,
            format!("must be a finite number, got {}", num(x)),
        ))
    }
}

fn positive(at: &str, x: f64) -> Check {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(invalid(at, format!("must be positive, got {}", num(x))))
    }
}

fn range(at: &str, r: [f64; 2], least: f64, what: &str) -> Check {
    if r[0].is_finite() && r[1].is_finite() && r[0] >= least && r[0] <= r[1] && r[0] > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            at,
            format!(
                "must be [min, max] with {what} and min <= max, got [{}, {}]",
                num(r[0]),
                num(r[1])
            ),
        ))
    }
}

fn material(scene: &Scene, at: &str, name: &str) -> Check {
    if scene.materials.contains_key(name) {
        Ok(())
    } else {
        Err(invalid(at, format!("unknown material \"{name}\"")))
    }
}

/// The polygon of a spec's vertices, or the refusal naming the vertex or edge.
fn shape(at: &str, p: &PolygonSpec) -> Result<(Polygon, DVec2), SceneError> {
    let refuse = |e: PolygonError| invalid(&format!("{at}.vertices"), e.to_string());
    match p.pos {
        Some(pos) => Ok((Polygon::from_body(&p.vertices).map_err(refuse)?, pos)),
        None => {
            let (world, centroid) = Polygon::from_world(&p.vertices).map_err(refuse)?;
            // Canonical: the body frame's own numbers, as a saved state reads them back.
            Ok((
                Polygon::from_body(world.vertices()).map_err(refuse)?,
                centroid,
            ))
        }
    }
}

/// The rounding radius of `shape`: `given`, or [`DEFAULT_ROUNDING`] of its bounding radius,
/// halved until its core keeps an area.
fn rounding(at: &str, shape: &Polygon, given: Option<f64>) -> Result<f64, SceneError> {
    let fits = |r: f64| crate::sim::polygon::Rounded::new(shape, r).is_ok();
    match given {
        Some(r) if fits(r) => Ok(r),
        Some(r) => Err(invalid(
            &format!("{at}.rounding"),
            format!(
                "{} must be positive and leave the polygon a core (below its inradius)",
                num(r)
            ),
        )),
        None => {
            let mut r = DEFAULT_ROUNDING * shape.radius();
            for _ in 0..8 {
                if fits(r) {
                    return Ok(r);
                }
                r *= 0.5;
            }
            Err(invalid(
                &format!("{at}.vertices"),
                "the polygon is too thin to round its corners".into(),
            ))
        }
    }
}

/// Checks the polygons, polygon generators and Voronoi fills of `scene`.
pub fn validate(scene: &Scene) -> Check {
    for (k, p) in scene.polygons.iter().enumerate() {
        let at = format!("polygons[{k}]");
        material(scene, &format!("{at}.material"), &p.material)?;
        if let Some(pos) = p.pos {
            finite_point(&format!("{at}.pos"), pos)?;
        }
        let (s, _) = shape(&at, p)?;
        rounding(&at, &s, p.rounding)?;
        if let Some(d) = p.density {
            positive(&format!("{at}.density"), d)?;
        }
        finite_point(&format!("{at}.vel"), p.vel)?;
        finite(&format!("{at}.omega"), p.omega)?;
        finite(&format!("{at}.angle"), p.angle)?;
    }
    let mut total = scene.polygons.len();
    for (k, g) in scene.polygon_generators.iter().enumerate() {
        let at = format!("polygon_generators[{k}]");
        material(scene, &format!("{at}.material"), &g.material)?;
        finite_point(&format!("{at}.origin"), g.origin)?;
        range(&format!("{at}.size"), g.size, 0.0, "min > 0")?;
        range(&format!("{at}.elongation"), g.elongation, 1.0, "min >= 1")?;
        if g.sides[0] < 3 || g.sides[0] > g.sides[1] || g.sides[1] > 64 {
            return Err(invalid(
                &format!("{at}.sides"),
                format!(
                    "must be [min, max] with 3 <= min <= max <= 64, got [{}, {}]",
                    g.sides[0], g.sides[1]
                ),
            ));
        }
        if let Some(d) = g.density {
            range(&format!("{at}.density"), d, 0.0, "min > 0")?;
        }
        if let Some(r) = g.rounding {
            positive(&format!("{at}.rounding"), r)?;
        }
        finite_point(&format!("{at}.vel"), g.vel)?;
        total = total.saturating_add(g.n.saturating_mul(g.m));
    }
    for (k, v) in scene.voronoi_fills.iter().enumerate() {
        let at = format!("voronoi_fills[{k}]");
        material(scene, &format!("{at}.material"), &v.material)?;
        match (&v.rect, &v.region) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(invalid(&at, "give one of rect and region".into()));
            }
            (Some([lo, hi]), None) => {
                finite_point(&format!("{at}.rect"), *lo)?;
                finite_point(&format!("{at}.rect"), *hi)?;
                if !(hi.x > lo.x && hi.y > lo.y) {
                    return Err(invalid(
                        &format!("{at}.rect"),
                        "must be [lower left, upper right] with some area".into(),
                    ));
                }
            }
            (None, Some(r)) => {
                crate::sim::polygon::shape::validate(r)
                    .map_err(|e| invalid(&format!("{at}.region"), e.to_string()))?;
            }
        }
        if v.cells == 0 {
            return Err(invalid(&format!("{at}.cells"), "must be at least 1".into()));
        }
        if !(v.gap.is_finite() && v.gap >= 0.0) {
            return Err(invalid(
                &format!("{at}.gap"),
                format!("must be a finite number >= 0, got {}", num(v.gap)),
            ));
        }
        if v.relax > 100 {
            return Err(invalid(
                &format!("{at}.relax"),
                format!("at most 100 Lloyd iterations, got {}", v.relax),
            ));
        }
        if let Some(d) = v.density {
            range(&format!("{at}.density"), d, 0.0, "min > 0")?;
        }
        if let Some(r) = v.rounding {
            positive(&format!("{at}.rounding"), r)?;
        }
        finite_point(&format!("{at}.vel"), v.vel)?;
        total = total.saturating_add(v.cells);
    }
    if total > MAX_POLYGONS {
        return Err(invalid(
            "polygons",
            format!("{total} polygons listed and generated: at most {MAX_POLYGONS}"),
        ));
    }
    Ok(())
}

/// Where each polygon of the built world comes from, for messages.
#[derive(Clone, Debug, Default)]
pub struct PolygonOrigins {
    /// `(list, element, index within it)` of each polygon, in the world's order.
    origin: Vec<(&'static str, usize, usize)>,
}

impl PolygonOrigins {
    /// The element that made polygon `i`, with `field` after it: `polygons[3].vertices`, or
    /// `voronoi_fills[0] (its fragment 7, polygon 12 of the scene)`.
    pub fn name(&self, i: usize, field: &str) -> String {
        let dot = if field.is_empty() { "" } else { "." };
        match self.origin.get(i) {
            Some(("polygons", k, _)) => format!("polygons[{k}]{dot}{field}"),
            Some((list, k, j)) => {
                format!("{list}[{k}]{dot}{field} (its polygon {j}, polygon {i} of the scene)")
            }
            None => format!("polygon {i}{dot}{field}"),
        }
    }
}

/// Uniform number in `[lo, hi)` from the top 53 bits.
fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

/// The polygons of a validated scene: `polygons` first, then each generator's, then each
/// Voronoi fill's, in order; with where each comes from.
pub fn polygons(
    scene: &Scene,
    index: &BTreeMap<&str, u16>,
) -> Result<(Polygons, PolygonOrigins), SceneError> {
    let mut out = Polygons::default();
    let mut origins = PolygonOrigins::default();
    let push = |out: &mut Polygons, at: &str, p: PolygonInit| {
        out.push(p)
            .map(|_| ())
            .map_err(|e| invalid(at, e.to_string()))
    };
    for (k, p) in scene.polygons.iter().enumerate() {
        let at = format!("polygons[{k}]");
        let (s, pos) = shape(&at, p)?;
        let r = rounding(&at, &s, p.rounding)?;
        push(
            &mut out,
            &at,
            PolygonInit {
                shape: s,
                rounding: r,
                pos,
                angle: p.angle,
                vel: p.vel,
                omega: p.omega,
                density: p.density.unwrap_or(scene.materials[&p.material].density),
                material: index[p.material.as_str()],
                fixed: p.fixed,
                layer: p.layer,
            },
        )?;
        let i = out.len() - 1;
        out.force[i] = p.force.unwrap_or(DVec2::ZERO);
        out.torque[i] = p.torque.unwrap_or(0.0);
        origins.origin.push(("polygons", k, 0));
    }
    for (k, g) in scene.polygon_generators.iter().enumerate() {
        let at = format!("polygon_generators[{k}]");
        let rho = scene.materials[&g.material].density;
        let lattice = Lattice {
            kind: match g.kind {
                LatticeKindSpec::Regular => LatticeKind::Regular,
                LatticeKindSpec::Dense => LatticeKind::Dense,
            },
            n: g.n,
            m: g.m,
            origin: g.origin,
            radius: [0.5 * g.size[0], 0.5 * g.size[1]],
            density: g.density.unwrap_or([rho, rho]),
            seed: g.seed,
        };
        // The shapes from a stream of their own: the sizes and densities are the lattice's.
        let mut rng = ChaCha8Rng::seed_from_u64(g.seed ^ 0x9E37_79B9_7F4A_7C15);
        for (j, site) in lattice.discs().into_iter().enumerate() {
            let draw = RandomPolygons {
                sides: (g.sides[0], g.sides[1]),
                elongation: (g.elongation[0], g.elongation[1]),
                size: (2.0 * site.radius, 2.0 * site.radius),
            };
            let drawn = draw
                .draw(&mut rng)
                .map_err(|e| invalid(&at, e.to_string()))?;
            let s =
                Polygon::from_body(drawn.vertices()).map_err(|e| invalid(&at, e.to_string()))?;
            let r = rounding(&at, &s, g.rounding)?;
            push(
                &mut out,
                &at,
                PolygonInit {
                    shape: s,
                    rounding: r,
                    pos: site.pos,
                    angle: 0.0,
                    vel: g.vel,
                    omega: 0.0,
                    density: site.density,
                    material: index[g.material.as_str()],
                    fixed: false,
                    layer: g.layer,
                },
            )?;
            origins.origin.push(("polygon_generators", k, j));
        }
    }
    for (k, v) in scene.voronoi_fills.iter().enumerate() {
        let at = format!("voronoi_fills[{k}]");
        let rho = scene.materials[&v.material].density;
        let fill = v
            .fill()
            .generate()
            .map_err(|e| invalid(&at, e.to_string()))?;
        let mut rng = ChaCha8Rng::seed_from_u64(v.seed ^ 0xD1B5_4A32_D192_ED03);
        for (j, f) in fill.fragments.iter().enumerate() {
            let s = Polygon::from_body(f.polygon.vertices())
                .map_err(|e| invalid(&at, e.to_string()))?;
            let r = rounding(&at, &s, v.rounding)?;
            let density = v.density.map_or(rho, |d| uniform(&mut rng, d));
            push(
                &mut out,
                &at,
                PolygonInit {
                    shape: s,
                    rounding: r,
                    pos: f.position,
                    angle: 0.0,
                    vel: v.vel,
                    omega: 0.0,
                    density,
                    material: index[v.material.as_str()],
                    fixed: false,
                    layer: v.layer,
                },
            )?;
            origins.origin.push(("voronoi_fills", k, j));
        }
    }
    Ok((out, origins))
}

/// Refuses polygons that overlap at the start by more than `fraction` of the smaller rounding
/// radius (of a polygon, or a disc's radius), naming the elements (a disc deep in a polygon,
/// or a polygon across a wall, are found the same way).
pub fn check_overlaps(
    scene: &Scene,
    polygons: &Polygons,
    discs: &crate::sim::Discs,
    walls: &[crate::sim::Wall],
    origins: &PolygonOrigins,
    fraction: f64,
) -> Check {
    let Some(o) = crate::sim::polygon_overlap(polygons, discs, walls, 0.0, fraction) else {
        return Ok(());
    };
    let other = match o.pair {
        PolygonPair::Polygon => origins.name(o.b, ""),
        PolygonPair::Disc => super::build::disc_name(scene, o.b, ""),
        PolygonPair::Wall => format!("walls[{}]", o.b),
    };
    Err(invalid(
        &origins.name(o.a, ""),
        format!(
            "overlaps {other} by {} m at the start, {} of the rounding radius (bound \
             settings.max_initial_overlap = {fraction})",
            num(o.overlap),
            num(o.overlap / o.size)
        ),
    ))
}

/// The saved polygon contacts of `scene`'s state as the core's, or the refusal naming the
/// entry; `ranges` are the walls' primitives.
pub fn saved_contacts(
    scene: &Scene,
    ranges: &[std::ops::Range<usize>],
    polygons: usize,
    discs: usize,
) -> Result<Vec<PolygonContact>, SceneError> {
    let Some(state) = &scene.state else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(state.polygon_contacts.len());
    for (k, c) in state.polygon_contacts.iter().enumerate() {
        let at = format!("state.polygon_contacts[{k}]");
        if c.polygon >= polygons {
            return Err(invalid(
                &format!("{at}.polygon"),
                format!("{polygons} polygons"),
            ));
        }
        let (pair, b) = match c.with {
            OtherSpec::Polygon if c.other < polygons && c.other > c.polygon => {
                (PolygonPair::Polygon, c.other)
            }
            OtherSpec::Disc if c.other < discs => (PolygonPair::Disc, c.other),
            OtherSpec::Wall if c.other < ranges.len() && c.segment < ranges[c.other].len() => {
                (PolygonPair::Wall, ranges[c.other].start + c.segment)
            }
            _ => {
                return Err(invalid(
                    &format!("{at}.other"),
                    "names no polygon after the first, disc or wall segment of the scene".into(),
                ));
            }
        };
        out.push(PolygonContact {
            pair,
            a: c.polygon as u32,
            b: b as u32,
            feature: match c.feature {
                FeatureSpec::Vertex(i) => PointFeature::Vertex(i),
                FeatureSpec::Point(i) => PointFeature::Point(i),
                FeatureSpec::Single => PointFeature::Single,
            },
            ft: c.ft,
            ft_total: c.ft_total,
            mr: c.mr,
            normal_force: c.normal_force,
            normal: c.normal,
            point: c.point,
            overlap: c.overlap,
        });
    }
    Ok(out)
}

/// Polygon `i` of `p` as a listed polygon, written as a saved state writes it: its body-frame
/// vertices, centroid, angle, rounding, density, motion, force and torque (`names`: the
/// material names in the order of the world's material indices). Built again it is the same
/// polygon to the bit.
pub fn spec_of(p: &Polygons, i: usize, names: &[&String]) -> PolygonSpec {
    PolygonSpec {
        vertices: p.shape[i].vertices().to_vec(),
        material: names[p.material[i] as usize].clone(),
        density: Some(p.density[i]),
        rounding: Some(p.rounding(i)),
        pos: Some(p.pos[i]),
        angle: p.angle[i],
        vel: p.vel[i],
        omega: p.omega[i],
        fixed: p.is_fixed(i),
        layer: p.layer[i],
        force: Some(p.force[i]),
        torque: Some(p.torque[i]),
    }
}

/// The polygons and polygon contacts of `world`, for a saved state: each polygon one by one
/// by its body-frame vertices and centroid, each contact with its history.
pub fn capture(original: &Scene, world: &World) -> (Vec<PolygonSpec>, Vec<PolygonContactSpec>) {
    let p = world.polygons();
    let names: Vec<&String> = original.materials.keys().collect();
    let polygons = (0..p.len()).map(|i| spec_of(p, i, &names)).collect();
    let contacts = world
        .polygon_contacts()
        .iter()
        .map(|c| {
            let (with, other, segment) = match c.pair {
                PolygonPair::Polygon => (OtherSpec::Polygon, c.b as usize, 0),
                PolygonPair::Disc => (OtherSpec::Disc, c.b as usize, 0),
                PolygonPair::Wall => {
                    let wall = world.prims()[c.b as usize].wall as usize;
                    let segment = c.b as usize - world.wall_prims()[wall].start;
                    (OtherSpec::Wall, wall, segment)
                }
            };
            PolygonContactSpec {
                polygon: c.a as usize,
                with,
                other,
                segment,
                feature: match c.feature {
                    PointFeature::Vertex(i) => FeatureSpec::Vertex(i),
                    PointFeature::Point(i) => FeatureSpec::Point(i),
                    PointFeature::Single => FeatureSpec::Single,
                },
                ft: c.ft,
                ft_total: c.ft_total,
                mr: c.mr,
                normal_force: c.normal_force,
                normal: c.normal,
                point: c.point,
                overlap: c.overlap,
            }
        })
        .collect();
    (polygons, contacts)
}

/// Mean radius of the discs and the polygons' bounding circles together, for the skin; the
/// discs' own `disc_mean` when there are no polygons (a disc-only scene's skin is unchanged).
pub fn mean_radius(discs: &crate::sim::Discs, polygons: &Polygons, disc_mean: f64) -> f64 {
    if polygons.is_empty() {
        return disc_mean;
    }
    let n = discs.len() + polygons.len();
    let sum: f64 = discs.radius.iter().sum::<f64>()
        + (0..polygons.len()).map(|i| polygons.radius(i)).sum::<f64>();
    sum / n as f64
}
