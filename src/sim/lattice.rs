//! SAND's lattice generators (thesis Figure 4.3): regular and dense (hexagonal) grids of discs
//! with random radius and density.
//!
//! Regular: `x = x0 + 2 i Rmax`, `y = y0 + 2 j Rmax`. Dense: rows `sqrt(3) Rmax` apart, odd rows
//! shifted by `Rmax`. Disc `(i, j)` for `j` in `0..m` (rows), `i` in `0..n` (columns), in that
//! order. Radius `Rmin + (Rmax - Rmin) Z1` and density `rho_min + (rho_max - rho_min) Z2`, with
//! `Z1`, `Z2` two successive uniform numbers in `[0, 1)` per disc from ChaCha8 seeded with `seed`:
//! the same seed gives the same discs on every machine. (SAND's figure draws one `Z` for both;
//! two independent draws let radius and density vary independently, which is what a user asks
//! for when giving two ranges.)

use glam::DVec2;
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// Lattice arrangement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LatticeKind {
    /// Square grid of spacing `2 Rmax`.
    Regular,
    /// Hexagonal grid: rows `sqrt(3) Rmax` apart, odd rows shifted by `Rmax`.
    Dense,
}

/// A lattice generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// Arrangement.
    pub kind: LatticeKind,
    /// Columns.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Centre of disc (0, 0).
    pub origin: DVec2,
    /// Radius range `[Rmin, Rmax]`.
    pub radius: [f64; 2],
    /// Density range `[rho_min, rho_max]`.
    pub density: [f64; 2],
    /// Seed of the random numbers.
    pub seed: u64,
}

/// One generated disc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeDisc {
    /// Column.
    pub i: usize,
    /// Row.
    pub j: usize,
    /// Centre.
    pub pos: DVec2,
    /// Radius.
    pub radius: f64,
    /// Density.
    pub density: f64,
}

/// Uniform number in `[0, 1)` from the top 53 bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Lattice {
    /// Centre of lattice site `(i, j)`.
    pub fn site(&self, i: usize, j: usize) -> DVec2 {
        let rmax = self.radius[1];
        match self.kind {
            LatticeKind::Regular => {
                self.origin + DVec2::new(2.0 * i as f64 * rmax, 2.0 * j as f64 * rmax)
            }
            LatticeKind::Dense => {
                let shift = if j % 2 == 1 { rmax } else { 0.0 };
                self.origin
                    + DVec2::new(2.0 * i as f64 * rmax + shift, j as f64 * 3f64.sqrt() * rmax)
            }
        }
    }

    /// The discs, row by row.
    pub fn discs(&self) -> Vec<LatticeDisc> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let [rmin, rmax] = self.radius;
        let [dmin, dmax] = self.density;
        let mut out = Vec::with_capacity(self.n * self.m);
        for j in 0..self.m {
            for i in 0..self.n {
                let z1 = unit(&mut rng);
                let z2 = unit(&mut rng);
                out.push(LatticeDisc {
                    i,
                    j,
                    pos: self.site(i, j),
                    radius: rmin + (rmax - rmin) * z1,
                    density: dmin + (dmax - dmin) * z2,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(kind: LatticeKind) -> Lattice {
        Lattice {
            kind,
            n: 4,
            m: 3,
            origin: DVec2::new(1.0, 2.0),
            radius: [0.004, 0.006],
            density: [2500.0, 2700.0],
            seed: 7,
        }
    }

    #[test]
    fn sites_follow_figure_4_3() {
        let r = lattice(LatticeKind::Regular);
        assert_eq!(r.site(0, 0), DVec2::new(1.0, 2.0));
        assert!((r.site(3, 2) - DVec2::new(1.0 + 6.0 * 0.006, 2.0 + 4.0 * 0.006)).length() < 1e-15);
        let d = lattice(LatticeKind::Dense);
        let s = d.site(2, 1);
        assert!(
            (s - DVec2::new(1.0 + 4.0 * 0.006 + 0.006, 2.0 + 3f64.sqrt() * 0.006)).length() < 1e-15
        );
        // Neighbours in a dense lattice are exactly 2 Rmax apart: no overlap, no gap at Rmax.
        assert!((d.site(0, 0).distance(d.site(0, 1)) - 0.012).abs() < 1e-15);
    }

    #[test]
    fn same_seed_same_discs_and_ranges_hold() {
        let a = lattice(LatticeKind::Dense).discs();
        let b = lattice(LatticeKind::Dense).discs();
        assert_eq!(a, b);
        assert_eq!(a.len(), 12);
        assert!(a.iter().all(|d| (0.004..0.006).contains(&d.radius)));
        assert!(a.iter().all(|d| (2500.0..2700.0).contains(&d.density)));
        let mut other = lattice(LatticeKind::Dense);
        other.seed = 8;
        assert_ne!(a, other.discs());
    }
}
