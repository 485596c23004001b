//! Integration: the loops of velocity Verlet over the discs, in chunks on rayon's threads.
//! Each disc is updated on its own and the reductions are maxima, so the result does not
//! depend on how the discs are shared among threads. The drift four discs at a time in AVX2
//! registers is apart, in `avx2.rs`, with the same operations; the critical time step is in
//! [`timestep`].

#[cfg(target_arch = "x86_64")]
mod avx2;
pub mod polygons;
pub mod timestep;

use crate::sim::particles::Body;
use crate::sim::particles::discs::Discs;
use crate::sim::simd::Avx2;
use glam::DVec2;
use rayon::prelude::*;

/// Fewest discs per parallel task.
const CHUNK: usize = 1024;

/// Discs per parallel task for `n` discs: one range per thread (at least [`CHUNK`], a whole
/// number of four-disc lanes), the same ranges in every pass, so that each thread drifts and
/// kicks the same discs step after step (their lines stay in its core's cache, and the pair
/// loop's part of the list, cut at about the same disc, reads what it drifted). Small tasks
/// that threads steal from each other moved the discs between cores at every step.
fn chunk_len(n: usize) -> usize {
    n.div_ceil(rayon::current_num_threads())
        .next_multiple_of(4)
        .max(CHUNK)
}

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

    /// What is wrong with a disc at `x`, of radius `r`, moving at `v` and turning at `omega`
    /// after a kick: `[not finite, too fast, too far in a step]`, with no branch.
    #[inline(always)]
    fn faults(&self, x: DVec2, v: DVec2, omega: f64, r: f64) -> [bool; 3] {
        let v2 = v.length_squared();
        let reach = self.per_radius * r;
        // A NaN or an infinity carries into the sum (as would an overflow, far past any sound
        // run); where the sum is finite, so is `v2`.
        let finite = (omega + x.x + x.y + v2).is_finite();
        [!finite, v2 > self.max_speed2, v2 > reach * reach]
    }

    /// True when the disc is sound (see [`Self::faults`]); `&`, not `&&`: no branch.
    #[inline(always)]
    fn sound(&self, x: DVec2, v: DVec2, omega: f64, r: f64) -> bool {
        let [nan, fast, far] = self.faults(x, v, omega, r);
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
///
/// With an AVX2 token, four discs are done at a time, with the same operations and so the
/// same bits.
pub(crate) fn drift(d: &mut Discs, bodies: &mut Vec<Body>, x: Drift) -> Drifted {
    let pass = Pass {
        gravity: x.gravity,
        dt: x.dt,
        h: 0.5 * x.dt,
        spin: x.spin,
        // The bounds are not read without the kick.
        bounds: x.kick.copied().unwrap_or(Bounds::new(0.0, 0.0, 1.0)),
    };
    match x.kick {
        None => drift_pass::<false>(d, bodies, &pass, x.avx2),
        Some(_) => drift_pass::<true>(d, bodies, &pass, x.avx2),
    }
}

/// What a drift reads besides the discs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Drift<'a> {
    /// Gravity (m/s^2).
    pub gravity: DVec2,
    /// The time step (s).
    pub dt: f64,
    /// False when the rotation is left alone (no disc turns, nothing makes a torque).
    pub spin: bool,
    /// The second half kick of the step before, checked against these bounds, first.
    pub kick: Option<&'a Bounds>,
    /// Four discs at a time in AVX2 registers, with this proof that the processor has it.
    pub avx2: Option<Avx2>,
}

/// What each disc's drift reads besides the disc.
#[derive(Clone, Copy, Debug)]
struct Pass {
    gravity: DVec2,
    dt: f64,
    /// Half the step.
    h: f64,
    spin: bool,
    bounds: Bounds,
}

/// One chunk of the discs: every slice of one length.
struct Chunk<'a> {
    x: &'a mut [DVec2],
    v: &'a mut [DVec2],
    angle: &'a mut [f64],
    omega: &'a mut [f64],
    f: &'a mut [DVec2],
    t: &'a mut [f64],
    m: &'a [f64],
    im: &'a [f64],
    ii: &'a [f64],
    r: &'a [f64],
    b: &'a mut [Body],
}

/// One disc's kick (with `KICK`) and drift, its squared speeds taken into `out`'s maxima;
/// false, and the disc left as the kick left it, where it is at fault after the kick. The disc
/// is `[pos, vel, force]`, `[angle, omega, torque]`, `[mass, inv_mass, inv_inertia, radius]`
/// and its body.
#[inline(always)]
fn kick_and_drift<const KICK: bool>(
    p: &Pass,
    [x, v, f]: [&mut DVec2; 3],
    [angle, omega, t]: [&mut f64; 3],
    [m, im, ii, r]: [f64; 4],
    b: &mut Body,
    out: &mut Drifted,
) -> bool {
    if KICK {
        half_kick(v, omega, *f, *t, im, ii, p.h, p.spin);
        if !p.bounds.sound(*x, *v, *omega, r) {
            return false;
        }
    }
    let (mut pv, mut pw) = (DVec2::ZERO, 0.0);
    if im > 0.0 {
        let a = *f * im;
        *v += a * p.h;
        *x += *v * p.dt;
        pv = *v + a * p.h;
        if p.spin {
            let alpha = *t * ii;
            *omega += alpha * p.h;
            *angle += *omega * p.dt;
            pw = *omega + alpha * p.h;
        }
    }
    *f = body_force(p.gravity, m, im);
    *t = 0.0;
    *b = Body {
        pos: *x,
        vel: pv,
        omega: pw,
        radius: r,
        inv_mass: im,
        _pad: 0.0,
    };
    // Maxima by selects (a NaN is left out, as `f64::max` leaves it; the kick's checks catch
    // it).
    let (v2, p2) = (v.length_squared(), pv.length_squared());
    out.drift2 = if v2 > out.drift2 { v2 } else { out.drift2 };
    out.pred2 = if p2 > out.pred2 { p2 } else { out.pred2 };
    true
}

/// [`drift`], compiled with the kick (`KICK`, checked against the pass's bounds) or without,
/// four discs at a time with an `avx2` token.
fn drift_pass<const KICK: bool>(
    d: &mut Discs,
    bodies: &mut Vec<Body>,
    p: &Pass,
    avx2: Option<Avx2>,
) -> Drifted {
    bodies.resize(d.len(), Body::default());
    let len = chunk_len(d.len());
    let count = d.len().div_ceil(len);
    let (mut x, mut v, mut angle, mut omega, mut f, mut t) = (
        d.pos.chunks_mut(len),
        d.vel.chunks_mut(len),
        d.angle.chunks_mut(len),
        d.omega.chunks_mut(len),
        d.force.chunks_mut(len),
        d.torque.chunks_mut(len),
    );
    let (mut m, mut im, mut ii, mut r, mut b) = (
        d.mass.chunks(len),
        d.inv_mass.chunks(len),
        d.inv_inertia.chunks(len),
        d.radius.chunks(len),
        bodies.chunks_mut(len),
    );
    let mut chunks = Vec::with_capacity(count);
    // Every array has the discs' length: the chunks come out together.
    while let (Some(x), Some(v), Some(angle), Some(omega), Some(f), Some(t)) = (
        x.next(),
        v.next(),
        angle.next(),
        omega.next(),
        f.next(),
        t.next(),
    ) {
        let (Some(m), Some(im), Some(ii), Some(r), Some(b)) =
            (m.next(), im.next(), ii.next(), r.next(), b.next())
        else {
            break;
        };
        chunks.push(Chunk {
            x,
            v,
            angle,
            omega,
            f,
            t,
            m,
            im,
            ii,
            r,
            b,
        });
    }
    // Chunk `c` on thread `c` of a hot stretch, as the pair loop's part `c` (see
    // `crate::sim::step::parts`).
    crate::sim::step::parts(chunks, |c, chunk| {
        let n = chunk.x.len();
        let mut out = Drifted::NONE;
        let first = drift_chunk::<KICK>(chunk, p, avx2, &mut out);
        out.fault = (first < n).then(|| c * len + first);
        out
    })
    .into_iter()
    .fold(Drifted::NONE, Drifted::join)
}

/// [`drift_pass`] for one chunk of the discs: four at a time with an `avx2` token, else one by
/// one. Returns the first disc at fault after the kick (`usize::MAX` for none).
#[inline(always)]
fn drift_chunk<const KICK: bool>(
    c: Chunk,
    p: &Pass,
    avx2: Option<Avx2>,
    out: &mut Drifted,
) -> usize {
    let mut first = usize::MAX;
    #[cfg(target_arch = "x86_64")]
    if let Some(avx2) = avx2 {
        // SAFETY: the token proves the processor has AVX2.
        unsafe {
            if p.spin {
                avx2::drift4::<KICK, true>(avx2, c, p, out, &mut first);
            } else {
                avx2::drift4::<KICK, false>(avx2, c, p, out, &mut first);
            }
        };
        return first;
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = avx2;
    let Chunk {
        x,
        v,
        angle,
        omega,
        f,
        t,
        m,
        im,
        ii,
        r,
        b,
    } = c;
    // One length for all, so that one bounds check of a disc covers them.
    let n = x.len();
    let (v, angle, omega, f, t) = (
        &mut v[..n],
        &mut angle[..n],
        &mut omega[..n],
        &mut f[..n],
        &mut t[..n],
    );
    let (m, im, ii, r, b) = (&m[..n], &im[..n], &ii[..n], &r[..n], &mut b[..n]);
    let p = *p;
    for k in 0..n {
        let disc = [&mut x[k], &mut v[k], &mut f[k]];
        let spin = [&mut angle[k], &mut omega[k], &mut t[k]];
        let sound =
            kick_and_drift::<KICK>(&p, disc, spin, [m[k], im[k], ii[k], r[k]], &mut b[k], out);
        first = first.min(if sound { usize::MAX } else { k });
    }
    first
}

/// The second half kick of one disc, `v += f (im h)` (spin likewise, with `spin`); a fixed disc
/// (`im` zero) is left alone.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn half_kick(
    v: &mut DVec2,
    omega: &mut f64,
    f: DVec2,
    t: f64,
    im: f64,
    ii: f64,
    h: f64,
    spin: bool,
) {
    if im > 0.0 {
        *v += f * (im * h);
        if spin {
            *omega += t * (ii * h);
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
    let chunk = chunk_len(d.len());
    (
        d.vel.par_chunks_mut(chunk),
        d.omega.par_chunks_mut(chunk),
        d.force.par_chunks(chunk),
        d.torque.par_chunks(chunk),
        d.inv_mass.par_chunks(chunk),
        d.inv_inertia.par_chunks(chunk),
        d.pos.par_chunks(chunk),
        d.radius.par_chunks(chunk),
    )
        .into_par_iter()
        .map(|(v, omega, f, t, im, ii, x, r)| {
            let n = v.len();
            let (omega, f, t, im, ii, x, r) = (
                &mut omega[..n],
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
                half_kick(&mut v[k], &mut omega[k], f[k], t[k], im[k], ii[k], h, spin);
                sound &= bounds.sound(x[k], v[k], omega[k], r[k]);
            }
            !sound
        })
        .reduce(|| false, |a, b| a || b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::particles::discs::DiscInit;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{Rng, SeedableRng};

    fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Two chunks and a ragged tail of random discs, one in 37 fixed, and at fault after the
    /// kick: disc 1029 (not a number) with `nan`, 1500 (too fast) with `fast`, 1900 (too far in
    /// a step) with `far`.
    fn discs([nan, fast, far]: [bool; 3]) -> Discs {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut d = Discs::default();
        for k in 0..2 * CHUNK + 7 {
            let mut u = |lo, hi| uniform(&mut rng, lo, hi);
            d.push(DiscInit {
                pos: DVec2::new(u(-1.0, 1.0), u(-1.0, 1.0)),
                vel: DVec2::new(u(-1.0, 1.0), u(-1.0, 1.0)),
                omega: u(-100.0, 100.0),
                angle: u(-3.0, 3.0),
                radius: u(0.5e-3, 1.5e-3),
                density: u(1000.0, 3000.0),
                material: 0,
                fixed: k % 37 == 5,
                layer: 0,
            });
            d.force[k] = DVec2::new(u(-1e-3, 1e-3), u(-1e-3, 1e-3));
            d.torque[k] = u(-1e-7, 1e-7);
        }
        if nan {
            d.force[1029] = DVec2::new(f64::NAN, 0.0);
        }
        if fast {
            // 235 to 6400 m/s after the kick, above the bound on speed (1e3 m/s), but less
            // than half of its (widened) radius in a step.
            d.force[1500] = DVec2::new(1e6, 0.0);
            d.radius[1500] = 1.0;
        }
        if far {
            // Within the bound on speed (1e3 m/s) but 100 m/s is 1 mm (a radius or more) in a
            // step.
            d.vel[1900] = DVec2::new(0.0, 100.0);
        }
        d
    }

    fn bits(d: &Discs, b: &[Body], out: &Drifted) -> Vec<u64> {
        let v2 = |v: &[DVec2]| v.iter().flat_map(|p| [p.x, p.y]).collect::<Vec<_>>();
        let mut all = [v2(&d.pos), v2(&d.vel), v2(&d.force)].concat();
        all.extend([&d.angle, &d.omega, &d.torque].into_iter().flatten());
        all.extend(b.iter().flat_map(|b| {
            [
                b.pos.x, b.pos.y, b.vel.x, b.vel.y, b.omega, b.radius, b.inv_mass, b._pad,
            ]
        }));
        all.extend([out.drift2, out.pred2]);
        let mut bits: Vec<u64> = all.iter().map(|x| x.to_bits()).collect();
        bits.push(out.fault.map_or(u64::MAX, |i| i as u64));
        bits
    }

    /// The four-disc drift gives the bits of the disc-by-disc one, with and without the kick
    /// and the spin, with fixed discs, discs at fault and a chunk's tail.
    #[test]
    fn the_avx2_drift_gives_the_bits_of_the_scalar_one() {
        let Some(token) = Avx2::detect() else {
            eprintln!("SKIPPED: no AVX2 on this processor, only the scalar drift runs");
            return;
        };
        let cases = [
            ([false; 3], None),
            ([true, true, true], Some(1029)),
            ([false, true, true], Some(1500)),
            ([false, false, true], Some(1900)),
        ];
        for (faults, first) in cases {
            for spin in [false, true] {
                let p = Pass {
                    gravity: DVec2::new(0.3, -9.81),
                    dt: 1e-5,
                    h: 0.5e-5,
                    spin,
                    bounds: Bounds::new(1e3, 0.5, 1e-5),
                };
                let run = |kick: bool, avx2: Option<Avx2>| {
                    let (mut d, mut b) = (discs(faults), Vec::new());
                    let out = if kick {
                        drift_pass::<true>(&mut d, &mut b, &p, avx2)
                    } else {
                        drift_pass::<false>(&mut d, &mut b, &p, avx2)
                    };
                    (bits(&d, &b, &out), out.fault)
                };
                for kick in [false, true] {
                    let (avx, fault) = run(kick, Some(token));
                    let (scalar, _) = run(kick, None);
                    let case = format!("faults {faults:?}, kick {kick}, spin {spin}");
                    assert_eq!(fault, first.filter(|_| kick), "{case}");
                    assert!(avx == scalar, "{case}");
                }
            }
        }
    }
}
