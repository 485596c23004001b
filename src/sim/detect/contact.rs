//! The narrow phase of a pair: whether it is within reach, its geometry (normal, overlap), and
//! the record of a contact that the world reports and a saved state carries.
//!
//! Each is written once, over the lanes' [`Wide`] trait where the four-lane pair loop needs it
//! too: the detectors, the scalar pair loop, the lanes and the reports all take the same test
//! and the same arithmetic, so they agree to the bit.

use crate::sim::simd::Wide;
use glam::DVec2;

/// The square of the reach of two discs of radii summing to `radii` with the gap `margin`:
/// the one definition of the reach test below and of its complement.
#[inline(always)]
fn reach_squared<W: Wide>(radii: W, margin: W) -> W {
    let reach = radii + margin;
    reach * reach
}

/// True (lane by lane) when two discs whose centres are `dist2` apart squared, of radii
/// summing to `radii`, are within `margin` of touching: the test of every detector, of the
/// four-lane pair loop and of the near list's sift.
#[inline(always)]
pub fn within_reach<W: Wide>(dist2: W, radii: W, margin: W) -> W::Mask {
    dist2.lt(reach_squared(radii, margin))
}

/// The complement of [`within_reach`], lane by lane, except that a NaN is neither within nor
/// beyond: the scalar pair loop's test (a pair at a position not a number goes on to the law,
/// and the run's checks catch it there).
#[inline(always)]
pub fn beyond_reach<W: Wide>(dist2: W, radii: W, margin: W) -> W::Mask {
    dist2.ge(reach_squared(radii, margin))
}

/// True when a disc of radius `r` whose centre is `distance` from a wall primitive (along the
/// closest point's normal) is within `margin` of touching it.
#[inline(always)]
pub fn wall_within_reach(distance: f64, r: f64, margin: f64) -> bool {
    distance < r + margin
}

/// The geometry of a disc pair `i, j`, lane by lane: the distance of the centres, the unit
/// normal from `j` towards `i`, and the overlap.
#[derive(Clone, Copy, Debug)]
pub struct PairGeometry<W> {
    /// Distance between the centres (m).
    pub dist: W,
    /// The normal's x; not a number where the centres coincide (`dist` zero: the caller
    /// takes +y, as [`PairGeometry::discs`] does).
    pub nx: W,
    /// The normal's y; see `nx`.
    pub ny: W,
    /// Overlap: the radii's sum less the distance (m), negative for a gap.
    pub overlap: W,
}

impl<W: Wide> PairGeometry<W> {
    /// The geometry of centres `(dx, dy) = x_i - x_j` apart, `dist2 = dx^2 + dy^2`, of radii
    /// summing to `radii`.
    #[inline(always)]
    pub fn new(t: W::Token, dx: W, dy: W, dist2: W, radii: W) -> Self {
        let dist = dist2.sqrt();
        let inv = W::splat(t, 1.0) / dist;
        Self {
            dist,
            nx: dx * inv,
            ny: dy * inv,
            overlap: radii - dist,
        }
    }
}

impl PairGeometry<f64> {
    /// The geometry of discs at `pi` and `pj`, of radii `ri` and `rj`.
    #[inline(always)]
    pub fn discs(pi: DVec2, ri: f64, pj: DVec2, rj: f64) -> Self {
        let delta = pi - pj;
        Self::new((), delta.x, delta.y, delta.length_squared(), ri + rj)
    }

    /// The unit normal from `j` towards `i`; +y where the centres coincide (any normal would
    /// do; the detectors take +y too).
    #[inline(always)]
    pub fn normal(&self) -> DVec2 {
        if self.dist > 0.0 {
            DVec2::new(self.nx, self.ny)
        } else {
            DVec2::Y
        }
    }
}

/// A contact, kept from step to step for its tangential history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The disc.
    pub i: u32,
    /// The other disc (disc-disc) or the wall primitive (disc-wall).
    pub j: u32,
    /// Tangential spring force along `normal.perp()` (N): the history carried on.
    pub ft: f64,
    /// Tangential force applied at the last evaluation (N): the spring `ft` plus Rayleigh's
    /// tangential dashpot, capped, as the law gave it. The disc-disc records carry the spring
    /// alone: the Verlet list keeps no dashpot part (the wall loads are what need it).
    pub ft_total: f64,
    /// Rolling resistance moment on `i` (N m).
    pub mr: f64,
    /// Normal force of the last step (N), >= 0 unless tension is allowed.
    pub normal_force: f64,
    /// Unit normal, from `j` towards `i`.
    pub normal: DVec2,
    /// Contact point (on the wall, or midway in the overlap).
    pub point: DVec2,
    /// Overlap (m).
    pub overlap: f64,
    /// Dashpot coefficient `2 zeta sqrt(kn m*)` (N s/m), fixed for the pair.
    pub damp: f64,
}

impl Contact {
    /// The force the contact applies to `i` (N): normal and tangential, as the law gave them.
    #[inline(always)]
    pub fn force(&self) -> DVec2 {
        applied(self.normal, self.normal_force, self.ft_total)
    }
}

/// The force of a contact along unit normal `n`: `normal_force` along it, `ft` along `n.perp()`.
#[inline(always)]
pub fn applied(n: DVec2, normal_force: f64, ft: f64) -> DVec2 {
    n * normal_force + n.perp() * ft
}
