//! Pure generators of polygons: random convex polygons, and the Voronoi fragments of a convex
//! region (angular grains that tile it, with a gap between neighbours).
//!
//! Both are seeded (ChaCha8), so a scene generates the same grains on every machine.

use super::clip::{area, clean, clip_half_plane, offset_inward};
use super::shape::{Polygon, PolygonError, cross, properties, validate};
use glam::DVec2;
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};
use std::f64::consts::TAU;
use thiserror::Error;

/// Why a generator's parameters are refused.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum GenerateError {
    /// The range of the number of sides is empty or below 3.
    #[error("sides must be a range of at least 3, got {lo} to {hi}")]
    Sides {
        /// Lower bound.
        lo: usize,
        /// Upper bound.
        hi: usize,
    },
    /// A range of real parameters is not finite, inverted or out of its domain.
    #[error("{what} must be a finite range with {domain}, got {lo} to {hi}")]
    Range {
        /// Which parameter.
        what: &'static str,
        /// What it must satisfy.
        domain: &'static str,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// The region to fill is not a convex polygon.
    #[error("the region to fill: {0}")]
    Region(PolygonError),
    /// No cell asked for.
    #[error("a Voronoi fill needs at least one cell")]
    NoCells,
    /// The gap is negative or not finite.
    #[error("the gap {0} must be a finite number >= 0")]
    Gap(f64),
}

/// A uniform draw in `[lo, hi)` from the top 53 bits of the generator.
fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Random convex polygons: vertices on an ellipse at jittered angles, turned at random.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomPolygons {
    /// Number of sides, inclusive range, each at least 3.
    pub sides: (usize, usize),
    /// Ratio of the ellipse's axes (>= 1): 1 for round grains, 3 for elongated ones.
    pub elongation: (f64, f64),
    /// Diameter of the bounding circle about the centroid (m): the grain fits a lattice cell
    /// of this size, as a disc of that diameter does.
    pub size: (f64, f64),
}

/// The jitter of the vertices' angles, as a fraction of the mean angle `2 pi / n` between
/// them: consecutive vertices stay at least `(1 - JITTER) 2 pi / n` apart, so no edge is
/// vanishingly short.
const JITTER: f64 = 0.6;

impl RandomPolygons {
    /// Checks the ranges.
    pub fn check(&self) -> Result<(), GenerateError> {
        let (lo, hi) = self.sides;
        if lo < 3 || hi < lo {
            return Err(GenerateError::Sides { lo, hi });
        }
        let range = |what, domain, (lo, hi): (f64, f64), ok: bool| {
            if lo.is_finite() && hi.is_finite() && lo <= hi && ok {
                Ok(())
            } else {
                Err(GenerateError::Range {
                    what,
                    domain,
                    lo,
                    hi,
                })
            }
        };
        range(
            "elongation",
            "values >= 1",
            self.elongation,
            self.elongation.0 >= 1.0,
        )?;
        range("size", "values > 0", self.size, self.size.0 > 0.0)
    }

    /// One polygon, its centroid at the origin of the returned body frame.
    pub fn draw(&self, rng: &mut ChaCha8Rng) -> Result<Polygon, GenerateError> {
        let (lo, hi) = self.sides;
        let n = lo + (rng.next_u64() % (hi - lo + 1) as u64) as usize;
        let e = uniform(rng, self.elongation.0, self.elongation.1);
        let size = uniform(rng, self.size.0, self.size.1);
        let turn = DVec2::from_angle(uniform(rng, 0.0, TAU));
        let step = TAU / n as f64;
        let points: Vec<DVec2> = (0..n)
            .map(|k| {
                let a = (k as f64 + JITTER * uniform(rng, -0.5, 0.5)) * step;
                // Points on an ellipse in angular order are in convex position.
                turn.rotate(DVec2::new(a.cos(), a.sin() / e))
            })
            .collect();
        let (p, _) = Polygon::from_world(&points).map_err(GenerateError::Region)?;
        let scale = size / (2.0 * p.radius());
        let scaled: Vec<DVec2> = p.vertices().iter().map(|&v| v * scale).collect();
        Polygon::from_world(&scaled)
            .map(|(p, _)| p)
            .map_err(GenerateError::Region)
    }

    /// `count` polygons from `seed`.
    pub fn generate(&self, count: usize, seed: u64) -> Result<Vec<Polygon>, GenerateError> {
        self.check()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..count).map(|_| self.draw(&mut rng)).collect()
    }
}

/// A Voronoi fill of a convex region: random seeds (optionally moved towards their cells'
/// centroids by Lloyd's iterations for more even fragments), each seed's cell (the region
/// clipped by the bisectors with the other seeds), each cell shrunk by half the gap.
#[derive(Clone, Debug, PartialEq)]
pub struct VoronoiFill {
    /// The region, a convex counter-clockwise polygon (world coordinates, m).
    pub region: Vec<DVec2>,
    /// Number of cells.
    pub cells: usize,
    /// Gap between neighbouring fragments, and twice the gap to the region's boundary (m).
    pub gap: f64,
    /// Lloyd iterations (0: cells of uniformly random seeds).
    pub relax: usize,
    /// Seed of the generator.
    pub seed: u64,
}

/// One fragment of a Voronoi fill.
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    /// The fragment's shape in its body frame.
    pub polygon: Polygon,
    /// Its centroid in the world (m); the angle is zero.
    pub position: DVec2,
    /// The cell it was cut from (an index into [`VoronoiFragments::cells`]).
    pub cell: usize,
}

/// What a Voronoi fill gives.
#[derive(Clone, Debug, PartialEq)]
pub struct VoronoiFragments {
    /// The Voronoi cells, before the gap: they tile the region.
    pub cells: Vec<Vec<DVec2>>,
    /// The fragments: the cells shrunk by half the gap.
    pub fragments: Vec<Fragment>,
    /// Cells that the gap left without a valid polygon (smaller than the gap).
    pub dropped: usize,
}

impl VoronoiFill {
    /// A fill of the axis-aligned rectangle `[lo, hi]`.
    pub fn rectangle(
        lo: DVec2,
        hi: DVec2,
        cells: usize,
        gap: f64,
        relax: usize,
        seed: u64,
    ) -> Self {
        Self {
            region: vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)],
            cells,
            gap,
            relax,
            seed,
        }
    }

    /// Runs the fill.
    pub fn generate(&self) -> Result<VoronoiFragments, GenerateError> {
        validate(&self.region).map_err(GenerateError::Region)?;
        if self.cells == 0 {
            return Err(GenerateError::NoCells);
        }
        if !(self.gap.is_finite() && self.gap >= 0.0) {
            return Err(GenerateError::Gap(self.gap));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let (lo, hi) = bounds(&self.region);
        let mut seeds = Vec::with_capacity(self.cells);
        while seeds.len() < self.cells {
            let p = DVec2::new(uniform(&mut rng, lo.x, hi.x), uniform(&mut rng, lo.y, hi.y));
            if inside(&self.region, p) {
                seeds.push(p);
            }
        }
        let mut cells = voronoi_cells(&self.region, &seeds);
        for _ in 0..self.relax {
            for (s, c) in seeds.iter_mut().zip(&cells) {
                if c.len() >= 3 {
                    *s = properties(c).1;
                }
            }
            cells = voronoi_cells(&self.region, &seeds);
        }
        let scale = hi.distance(lo);
        let mut fragments = Vec::with_capacity(cells.len());
        let mut dropped = 0;
        for (k, c) in cells.iter().enumerate() {
            let shrunk = offset_inward(c, 0.5 * self.gap, 1e-12 * scale);
            match Polygon::from_world(&shrunk) {
                Ok((polygon, position)) => fragments.push(Fragment {
                    polygon,
                    position,
                    cell: k,
                }),
                Err(_) => dropped += 1,
            }
        }
        Ok(VoronoiFragments {
            cells,
            fragments,
            dropped,
        })
    }
}

fn bounds(poly: &[DVec2]) -> (DVec2, DVec2) {
    poly.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

/// Whether `p` is inside (or on) the convex counter-clockwise polygon.
fn inside(poly: &[DVec2], p: DVec2) -> bool {
    let n = poly.len();
    (0..n).all(|k| cross(poly[(k + 1) % n] - poly[k], p - poly[k]) >= 0.0)
}

/// The Voronoi cell of each seed within the convex region, by half-plane clipping against the
/// seeds near it. Seeds are bucketed on a grid of the mean cell size `s`; the buckets are
/// visited ring by ring, and a seed `d` away clips only if `d / 2` is below the cell's
/// farthest vertex from its own seed, so the rings stop once `r s >= 2 max |v - seed|`
/// (every seed beyond ring `r` is at least `r s` away).
fn voronoi_cells(region: &[DVec2], seeds: &[DVec2]) -> Vec<Vec<DVec2>> {
    let (lo, hi) = bounds(region);
    let s = (area(region) / seeds.len() as f64).sqrt();
    let nx = ((hi.x - lo.x) / s).ceil().max(1.0) as usize;
    let ny = ((hi.y - lo.y) / s).ceil().max(1.0) as usize;
    let bucket = |p: DVec2| {
        let i = (((p.x - lo.x) / s) as usize).min(nx - 1);
        let j = (((p.y - lo.y) / s) as usize).min(ny - 1);
        (i, j)
    };
    let mut grid = vec![Vec::new(); nx * ny];
    for (k, &p) in seeds.iter().enumerate() {
        let (i, j) = bucket(p);
        grid[j * nx + i].push(k);
    }
    let tol = 1e-12 * hi.distance(lo);
    let mut scratch = Vec::new();
    seeds
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let mut cell = region.to_vec();
            let (ci, cj) = bucket(p);
            for r in 0..=nx.max(ny) {
                let (i0, i1) = (ci as isize - r as isize, ci as isize + r as isize);
                let (j0, j1) = (cj as isize - r as isize, cj as isize + r as isize);
                for j in j0..=j1 {
                    for i in i0..=i1 {
                        let ring = i == i0 || i == i1 || j == j0 || j == j1;
                        if !ring || i < 0 || j < 0 || i >= nx as isize || j >= ny as isize {
                            continue;
                        }
                        for &m in &grid[j as usize * nx + i as usize] {
                            if m == k {
                                continue;
                            }
                            let q = seeds[m];
                            let n = q - p;
                            clip_half_plane(&cell, n, n.dot(0.5 * (p + q)), &mut scratch);
                            std::mem::swap(&mut cell, &mut scratch);
                        }
                    }
                }
                let reach = cell.iter().map(|v| v.distance(p)).fold(0.0, f64::max);
                if r as f64 * s >= 2.0 * reach {
                    break;
                }
            }
            clean(cell, tol)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::core::Core;
    use super::*;

    #[test]
    fn random_polygons_follow_their_ranges() {
        let spec = RandomPolygons {
            sides: (4, 8),
            elongation: (1.0, 2.0),
            size: (0.8e-3, 1.2e-3),
        };
        let ps = spec.generate(500, 7).unwrap();
        assert_eq!(ps, spec.generate(500, 7).unwrap(), "seeded");
        assert_ne!(ps, spec.generate(500, 8).unwrap());
        let mut seen = [false; 9];
        for p in &ps {
            let n = p.vertices().len();
            assert!((4..=8).contains(&n));
            seen[n] = true;
            let d = 2.0 * p.radius();
            assert!((0.8e-3 * (1.0 - 1e-12)..=1.2e-3 * (1.0 + 1e-12)).contains(&d));
            assert!(validate(p.vertices()).is_ok());
        }
        assert!(
            seen[4..=8].iter().all(|&s| s),
            "every number of sides drawn"
        );
        assert!(matches!(
            RandomPolygons {
                sides: (2, 5),
                ..spec
            }
            .generate(1, 0),
            Err(GenerateError::Sides { .. })
        ));
        assert!(matches!(
            RandomPolygons {
                elongation: (0.5, 1.0),
                ..spec
            }
            .generate(1, 0),
            Err(GenerateError::Range { .. })
        ));
    }

    /// With many sides the polygon is close to its ellipse: its narrowest width over its
    /// widest is the inverse of the elongation, to the polygon's sag `O(1/n^2)` (a few %).
    #[test]
    fn elongation_is_the_ratio_of_widths() {
        for &e in &[1.0, 2.0, 3.5] {
            let spec = RandomPolygons {
                sides: (48, 48),
                elongation: (e, e),
                size: (1.0, 1.0),
            };
            for p in spec.generate(10, 3).unwrap() {
                let widths: Vec<f64> = (0..720)
                    .map(|k| {
                        let u = DVec2::from_angle(k as f64 * TAU / 1440.0);
                        let proj = p.vertices().iter().map(|v| v.dot(u));
                        proj.clone().fold(f64::NEG_INFINITY, f64::max)
                            - proj.fold(f64::INFINITY, f64::min)
                    })
                    .collect();
                let (wmin, wmax) = widths
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
                assert!(
                    (wmax / wmin / e - 1.0).abs() < 0.03,
                    "e {e}: {}",
                    wmax / wmin
                );
            }
        }
    }

    /// Distance between two disjoint convex polygons: the least distance of a vertex of one
    /// to the other.
    fn separation(a: &[DVec2], b: &[DVec2]) -> f64 {
        let (ka, kb) = (Core::new(a.to_vec()), Core::new(b.to_vec()));
        let ab = a.iter().map(|&p| kb.foot(p).2);
        let ba = b.iter().map(|&p| ka.foot(p).2);
        ab.chain(ba).fold(f64::INFINITY, f64::min)
    }

    fn check_fill(fill: &VoronoiFill) {
        let out = fill.generate().unwrap();
        assert_eq!(out, fill.generate().unwrap(), "seeded");
        let region_area = area(&fill.region);
        let h = 0.5 * fill.gap;
        assert_eq!(out.cells.len(), fill.cells);
        assert_eq!(out.fragments.len() + out.dropped, fill.cells);
        // The cells tile the region: their areas sum to its area, to rounding.
        let total: f64 = out.cells.iter().map(|c| area(c)).sum();
        assert!((total - region_area).abs() < 1e-12 * region_area, "{total}");
        let region = Core::new(fill.region.clone());
        let mut world = Vec::new();
        for f in &out.fragments {
            let cell = &out.cells[f.cell];
            assert!(validate(cell).is_ok(), "cells are convex");
            f.polygon.world_vertices(f.position, 0.0, &mut world);
            // Inside the region, at least half the gap from its boundary.
            for &p in &world {
                assert!(region.foot(p).2 <= -h * (1.0 - 1e-9));
            }
            // The inner parallel polygon's area, where no edge vanished:
            // A - P h + h^2 sum cot(t_k / 2), t_k the interior angles.
            if world.len() == cell.len() {
                let n = cell.len();
                let perimeter: f64 = (0..n).map(|k| cell[k].distance(cell[(k + 1) % n])).sum();
                let cots: f64 = (0..n)
                    .map(|k| {
                        let (a, b, c) = (cell[(k + n - 1) % n], cell[k], cell[(k + 1) % n]);
                        let t = (a - b).angle_to(c - b).abs();
                        1.0 / (0.5 * t).tan()
                    })
                    .sum();
                let expect = area(cell) - perimeter * h + h * h * cots;
                assert!((f.polygon.area() - expect).abs() < 1e-9 * area(cell));
            }
        }
        // Neighbours are a gap apart.
        let placed: Vec<Vec<DVec2>> = out
            .fragments
            .iter()
            .map(|f| {
                let mut w = Vec::new();
                f.polygon.world_vertices(f.position, 0.0, &mut w);
                w
            })
            .collect();
        let mut near = 0;
        for i in 0..placed.len() {
            for j in i + 1..placed.len() {
                let (fi, fj) = (&out.fragments[i], &out.fragments[j]);
                if fi.position.distance(fj.position)
                    > fi.polygon.radius() + fj.polygon.radius() + fill.gap
                {
                    continue;
                }
                near += 1;
                assert!(separation(&placed[i], &placed[j]) >= fill.gap * (1.0 - 1e-9));
            }
        }
        assert!(near >= placed.len(), "neighbours were checked");
        let kept: f64 = out.fragments.iter().map(|f| f.polygon.area()).sum();
        println!(
            "voronoi: {} fragments, {} dropped, {:.2}% of the region in gaps",
            out.fragments.len(),
            out.dropped,
            100.0 * (1.0 - kept / region_area)
        );
    }

    #[test]
    fn voronoi_fill_of_a_rectangle() {
        check_fill(&VoronoiFill::rectangle(
            DVec2::new(-0.5, 0.0),
            DVec2::new(0.5, 0.4),
            300,
            2e-3,
            2,
            11,
        ));
    }

    #[test]
    fn voronoi_fill_of_a_hexagon_without_relaxation() {
        let region: Vec<DVec2> = (0..6)
            .map(|k| DVec2::new(3.0, 1.0) + DVec2::from_angle(k as f64 * TAU / 6.0) * 2.0)
            .collect();
        check_fill(&VoronoiFill {
            region,
            cells: 150,
            gap: 0.01,
            relax: 0,
            seed: 5,
        });
    }

    #[test]
    fn voronoi_refuses_bad_input() {
        let mut f = VoronoiFill::rectangle(DVec2::ZERO, DVec2::ONE, 10, 0.01, 0, 1);
        f.gap = -1.0;
        assert_eq!(f.generate(), Err(GenerateError::Gap(-1.0)));
        f.gap = 0.0;
        f.cells = 0;
        assert_eq!(f.generate(), Err(GenerateError::NoCells));
        f.cells = 3;
        f.region.reverse();
        assert_eq!(
            f.generate(),
            Err(GenerateError::Region(PolygonError::Clockwise))
        );
    }
}
