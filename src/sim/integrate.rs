//! The loops of velocity Verlet over the discs, in chunks on rayon's threads. Each disc is
//! updated on its own and the reductions are maxima, so the result does not depend on how the
//! discs are shared among threads.

use super::discs::Discs;
use super::world::Body;
use glam::DVec2;
use rayon::prelude::*;

/// Discs per parallel task.
const CHUNK: usize = 1024;

/// The bounds a disc must keep after a kick: on the square of its speed, absolutely and per
/// radius.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds {
    /// The largest speed, squared (m^2/s^2).
    pub max_speed2: f64,
    /// The largest speed per metre of radius (1/s): the largest motion in a step, in radii,
    /// over the step.
    pub per_radius: f64,
}

impl Bounds {
    pub(crate) fn new(max_speed: f64, max_step_motion: f64, dt: f64) -> Self {
        Self {
            max_speed2: max_speed * max_speed,
            per_radius: max_step_motion / dt,
        }
    }

    /// What is wrong with a disc at `x`, of radius `r`, moving at `v` and turning at `w`
    /// after a kick: `[not finite, too fast, too far in a step]`, with no branch.
    #[inline(always)]
    fn faults(&self, x: DVec2, v: DVec2, w: f64, r: f64) -> [bool; 3] {
        let v2 = v.length_squared();
        let reach = self.per_radius * r;
        // A NaN or an infinity carries into the sum (as would an overflow, far past any sound
        // run); where the sum is finite, so is `v2`.
        let finite = (w + x.x + x.y + v2).is_finite();
        [!finite, v2 > self.max_speed2, v2 > reach * reach]
    }

    /// True when the disc is sound (see [`Self::faults`]); `&`, not `&&`: no branch.
    #[inline(always)]
    fn sound(&self, x: DVec2, v: DVec2, w: f64, r: f64) -> bool {
        let [nan, fast, far] = self.faults(x, v, w, r);
        !(nan | fast | far)
    }
}

/// What is wrong with a disc after a kick (see [`Bounds::faults`]), the first of the three.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Fault {
    NotANumber,
    TooFast,
    TooFar,
}

/// The fault of disc `i` after its kick, if any.
pub(crate) fn fault(d: &Discs, i: usize, bounds: &Bounds) -> Option<Fault> {
    match bounds.faults(d.pos[i], d.vel[i], d.omega[i], d.radius[i]) {
        [true, _, _] => Some(Fault::NotANumber),
        [_, true, _] => Some(Fault::TooFast),
        [_, _, true] => Some(Fault::TooFar),
        _ => None,
    }
}

/// What a drift found: the largest squared speed of the drift and of the prediction, and the
/// first disc (if any) at fault after the kick that came before it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Drifted {
    pub drift2: f64,
    pub pred2: f64,
    pub fault: Option<usize>,
}

impl Drifted {
    const NONE: Self = Self {
        drift2: 0.0,
        pred2: 0.0,
        fault: None,
    };

    fn join(self, o: Self) -> Self {
        Self {
            drift2: self.drift2.max(o.drift2),
            pred2: self.pred2.max(o.pred2),
            fault: match (self.fault, o.fault) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            },
        }
    }
}

/// The first half kick and the drift: `v += a dt/2`, `x += v dt` (spin likewise); fills the
/// contact loop's bodies with the positions and the velocities predicted to the end of the
/// step (`v + a dt/2`), and sets each force to the body force (gravity), ready for the
/// contacts. Without `spin` (no disc turns and nothing can make a torque) the rotation is left
/// alone.
///
/// With `kick`, the second half kick of the step before comes first, in the same pass (the
/// same operations on each disc as [`kick`] then the drift): a disc at fault after it is not
/// drifted, and the result names the first such disc (the run stops there).
pub(crate) fn drift(
    d: &mut Discs,
    bodies: &mut Vec<Body>,
    gravity: DVec2,
    dt: f64,
    spin: bool,
    kick: Option<&Bounds>,
) -> Drifted {
    match kick {
        // The bounds are not read without the kick.
        None => drift_pass::<false>(d, bodies, gravity, dt, spin, &Bounds::new(0.0, 0.0, 1.0)),
        Some(b) => drift_pass::<true>(d, bodies, gravity, dt, spin, b),
    }
}

/// [`drift`], compiled with the kick (`KICK`, checked against `bounds`) or without.
fn drift_pass<const KICK: bool>(
    d: &mut Discs,
    bodies: &mut Vec<Body>,
    gravity: DVec2,
    dt: f64,
    spin: bool,
    bounds: &Bounds,
) -> Drifted {
    bodies.resize(d.len(), Body::default());
    (
        d.pos.par_chunks_mut(CHUNK),
        d.vel.par_chunks_mut(CHUNK),
        d.angle.par_chunks_mut(CHUNK),
        d.omega.par_chunks_mut(CHUNK),
        d.force.par_chunks_mut(CHUNK),
        d.torque.par_chunks_mut(CHUNK),
        d.mass.par_chunks(CHUNK),
        d.inv_mass.par_chunks(CHUNK),
        d.inv_inertia.par_chunks(CHUNK),
        d.radius.par_chunks(CHUNK),
        bodies.par_chunks_mut(CHUNK),
    )
        .into_par_iter()
        .enumerate()
        .map(|(c, (x, v, angle, w, f, t, m, im, ii, r, b))| {
            let n = x.len();
            let (v, angle, w, f, t) = (
                &mut v[..n],
                &mut angle[..n],
                &mut w[..n],
                &mut f[..n],
                &mut t[..n],
            );
            let (m, im, ii, r, b) = (&m[..n], &im[..n], &ii[..n], &r[..n], &mut b[..n]);
            let h = 0.5 * dt;
            let mut out = Drifted::NONE;
            // The first disc at fault, if any.
            let mut first = usize::MAX;
            for k in 0..n {
                if KICK {
                    half_kick(&mut v[k], &mut w[k], f[k], t[k], im[k], ii[k], h, spin);
                    // A disc at fault after the kick is left as the kick left it.
                    let sound = bounds.sound(x[k], v[k], w[k], r[k]);
                    first = first.min(if sound { usize::MAX } else { k });
                    if !sound {
                        continue;
                    }
                }
                let (mut pv, mut pw) = (DVec2::ZERO, 0.0);
                if im[k] > 0.0 {
                    let a = f[k] * im[k];
                    v[k] += a * h;
                    x[k] += v[k] * dt;
                    pv = v[k] + a * h;
                    if spin {
                        let alpha = t[k] * ii[k];
                        w[k] += alpha * h;
                        angle[k] += w[k] * dt;
                        pw = w[k] + alpha * h;
                    }
                }
                f[k] = body_force(gravity, m[k], im[k]);
                t[k] = 0.0;
                b[k] = Body {
                    pos: x[k],
                    vel: pv,
                    omega: pw,
                    radius: r[k],
                    inv_mass: im[k],
                    _pad: 0.0,
                };
                // Maxima by selects (a NaN is left out, as `f64::max` leaves it; the kick's
                // checks catch it).
                let (v2, p2) = (v[k].length_squared(), pv.length_squared());
                out.drift2 = if v2 > out.drift2 { v2 } else { out.drift2 };
                out.pred2 = if p2 > out.pred2 { p2 } else { out.pred2 };
            }
            out.fault = (first < n).then(|| c * CHUNK + first);
            out
        })
        .reduce(|| Drifted::NONE, Drifted::join)
}

/// The second half kick of one disc, `v += f (im h)` (spin likewise, with `spin`); a fixed disc
/// (`im` zero) is left alone.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn half_kick(v: &mut DVec2, w: &mut f64, f: DVec2, t: f64, im: f64, ii: f64, h: f64, spin: bool) {
    if im > 0.0 {
        *v += f * (im * h);
        if spin {
            *w += t * (ii * h);
        }
    }
}

/// The weight of a disc of mass `m`, none for a fixed disc (`inv_mass` zero).
#[inline]
fn body_force(gravity: DVec2, m: f64, inv_mass: f64) -> DVec2 {
    if inv_mass > 0.0 {
        gravity * m
    } else {
        DVec2::ZERO
    }
}

/// Sets each force to the body force and each torque to zero.
pub(crate) fn reset_forces(d: &mut Discs, gravity: DVec2) {
    for i in 0..d.len() {
        d.force[i] = body_force(gravity, d.mass[i], d.inv_mass[i]);
        d.torque[i] = 0.0;
    }
}

/// The second half kick, `v += a dt/2`; returns true when some disc is at fault after it
/// ([`Bounds::faults`]; the caller then finds which).
pub(crate) fn kick(d: &mut Discs, dt: f64, bounds: &Bounds, spin: bool) -> bool {
    (
        d.vel.par_chunks_mut(CHUNK),
        d.omega.par_chunks_mut(CHUNK),
        d.force.par_chunks(CHUNK),
        d.torque.par_chunks(CHUNK),
        d.inv_mass.par_chunks(CHUNK),
        d.inv_inertia.par_chunks(CHUNK),
        d.pos.par_chunks(CHUNK),
        d.radius.par_chunks(CHUNK),
    )
        .into_par_iter()
        .map(|(v, w, f, t, im, ii, x, r)| {
            let n = v.len();
            let (w, f, t, im, ii, x, r) = (
                &mut w[..n],
                &f[..n],
                &t[..n],
                &im[..n],
                &ii[..n],
                &x[..n],
                &r[..n],
            );
            let h = 0.5 * dt;
            let mut sound = true;
            for k in 0..n {
                half_kick(&mut v[k], &mut w[k], f[k], t[k], im[k], ii[k], h, spin);
                sound &= bounds.sound(x[k], v[k], w[k], r[k]);
            }
            !sound
        })
        .reduce(|| false, |a, b| a || b)
}
