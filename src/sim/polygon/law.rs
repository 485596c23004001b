//! The normal law of one contact point of a rounded polygon, its dashpot, and the critical
//! time step of a polygon.
//!
//! Each contact point of [`super::narrow`] carries the disc's linear spring-dashpot: the
//! stiffness `kn` is a force per unit overlap (N/m, for the unit thickness), the same number as
//! for discs, so that a disc pressing a polygon's face feels what it feels against a wall. A
//! face carries two such springs, one at each end of the part in contact; the face's stiffness
//! against translation is then `2 kn` and against rocking `kn l^2 / 2` for a contact of length
//! `l` (the two springs `l / 2` from its middle).
//!
//! Restitution: the damping ratio `zeta` is found from the pair's restitution as for discs
//! (`material::zeta_clamped` for the clamped law, `material::zeta_tension` with tension
//! allowed). A pair in contact at `N` points with equal overlaps is one oscillator of
//! stiffness `N kn` and mass `m*`; each point's dashpot is `2 zeta sqrt(kn m* / N)`, so that the
//! pair's damping ratio is `zeta` and the restitution the material's, whatever `N`
//! ([`dashpot`]). `m*` is the translational effective mass, as for discs.

use super::uses::NormalModel;

/// Normal force (N) of one contact point: `kn overlap + damp rate`, with `rate` the rate of
/// the overlap (m/s, positive when closing). Clamped at zero unless tension is allowed.
#[inline]
pub fn normal_force(kn: f64, damp: f64, overlap: f64, rate: f64, model: NormalModel) -> f64 {
    let f = kn * overlap + damp * rate;
    match model {
        NormalModel::Clamped => f.max(0.0),
        NormalModel::Tension => f,
    }
}

/// Dashpot coefficient (N s/m) of each of the `points` contact points of one pair with
/// damping ratio `zeta`, stiffness `kn` (N/m) and effective mass `m_eff` (kg; a polygon's own
/// mass against a wall): `2 zeta sqrt(kn m_eff / points)`.
#[inline]
pub fn dashpot(zeta: f64, kn: f64, m_eff: f64, points: usize) -> f64 {
    2.0 * zeta * (kn * m_eff / points.max(1) as f64).sqrt()
}

/// The inverse of the effective mass (1/kg) a force along a normal sees at a contact point at
/// `lever` (m) from the centroid of a body of `mass` (kg) and `inertia` (kg m^2):
/// `1/m + lever^2 / I`. `lever` is at most the polygon's bounding radius.
#[inline]
pub fn inverse_mass_at(mass: f64, inertia: f64, lever: f64) -> f64 {
    1.0 / mass + lever * lever / inertia
}

/// Critical time step (s) of velocity Verlet for a body (or pair) held by `points` springs of
/// stiffness `kn` (N/m), each seeing the inverse mass `inverse_mass` (1/kg, from
/// [`inverse_mass_at`], summed over the two bodies of a pair), with damping ratio `zeta`.
///
/// The stiffest mode `w^2 = lambda_max(M^-1 K)` is bounded by the trace of `M^-1 K`, a sum of
/// one term per spring `kn (1/m + (r x n)^2 / I)`; so `w^2 <= points kn inverse_mass` and
/// `dt = (2 / w) (sqrt(1 + zeta^2) - zeta)` is safe. For a square of side `L` on a floor (two
/// springs, lever `L / sqrt 2`) the bound gives `w^2 = 8 kn / m` where the rocking mode has
/// `3 kn / m`: the estimate is `sqrt(8/3) = 1.63` times too small, on the safe side.
pub fn critical_step(kn: f64, zeta: f64, inverse_mass: f64, points: usize) -> f64 {
    let w = (points.max(1) as f64 * kn * inverse_mass).sqrt();
    2.0 / w * ((1.0 + zeta * zeta).sqrt() - zeta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_and_dashpot_split() {
        assert_eq!(
            normal_force(10.0, 2.0, 0.1, -1.0, NormalModel::Clamped),
            0.0
        );
        assert_eq!(
            normal_force(10.0, 2.0, 0.1, -1.0, NormalModel::Tension),
            -1.0
        );
        // Four points, each a quarter of the mass: the sum of the four dashpots is the
        // dashpot of one spring 4 kn on m*: 2 zeta sqrt(4 kn m*).
        let (z, k, m) = (0.3, 1e5, 2.0);
        assert!((4.0 * dashpot(z, k, m, 4) - 2.0 * z * (4.0 * k * m).sqrt()).abs() < 1e-9);
    }
}
