//! The pair loop's common case, four pairs at a time: one material, no stiffness-proportional
//! damping, no rolling resistance (`PairInput::lanes_kernel`); the onset treatment on or off.
//!
//! It evaluates the links of the near list ([`crate::sim::detect::Near`]): copies of the list's
//! links near contact, sifted from the list four at a time (no branch on the outcome, which no
//! predictor guesses) when a disc may have closed the near cutoff. The near links are evaluated
//! in groups of four, a block's groups at once, and their results added to the discs in the
//! links' order. The law of a lasting contact is straight-line arithmetic: the functions of the
//! scalar law's lasting path ([`lasting_normal_force`], [`tangential_force`], the pair geometry
//! and the reach test), instantiated on four lanes, so a lane gives the bits that the scalar
//! law gives. Four independent chains of a square root and two divisions run at once, which the
//! scalar loop, bound by that chain's latency, cannot do. A pair out of reach, or apart all
//! step, is released in the lanes too; any other that is not a lasting contact (onset,
//! separation, coincident centres) takes the scalar law, in its place in the order of the
//! links: the results, and the order in which they are added to the discs, are those of the
//! scalar loop over the whole list.
//!
//! The lanes are plain per-lane arithmetic ([`F4`]) that the compiler vectorises for any x86-64
//! (SSE2), or AVX registers where the run holds an AVX2 token: their loads and the prefetch of
//! the second discs' bodies are in `lanes_avx2.rs`.

use super::pairs::{PairForce, PairInput, View};
use crate::sim::detect::contact::{PairGeometry, within_reach};
use crate::sim::detect::neighbours::{Link, NearPart};
use crate::sim::laws::{
    Normal, Tangential, base_rate, lasting_normal_force, pushing, tangential_force,
};
use crate::sim::particles::Body;
use crate::sim::particles::material::NormalModel;
use crate::sim::simd::{F4, Four, Mask, Wide};
use glam::DVec2;

/// Near links evaluated at a time (their groups' results live on the stack).
const BLOCK: usize = 256;

/// Four pairs' results, and which of them are lasting contacts.
#[derive(Clone, Copy, Default)]
pub(super) struct Lanes {
    fx: [f64; 4],
    fy: [f64; 4],
    ti: [f64; 4],
    tj: [f64; 4],
    ft: [f64; 4],
    normal_force: [f64; 4],
    /// Bit `s`: lane `s` is a lasting contact (its results hold).
    lasting: u32,
    /// Bit `s`: lane `s` overlaps more than the run allows.
    deep: u32,
    /// Bit `s`: lane `s` is out of reach, or apart now and all step long (the first case of
    /// `laws::onset_or_separation`).
    apart: u32,
}

impl PairInput<'_> {
    /// Evaluates the links of `links` listed in `near`, calling `emit(k, link, force)` for
    /// each pair `k` in contact, in the order of the links; returns whether some pair overlaps
    /// too deeply. With `sift`, `near` is first made anew: the links within that cutoff (see
    /// [`crate::sim::detect::Near`]), the others released. Compiled twice: for any x86-64
    /// (SSE2) and for AVX2, taken where the run holds an AVX2 token; the operations, and so
    /// the bits, are the same.
    #[inline(always)]
    pub(super) fn run_lanes(
        &self,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = self.avx2 {
            // SAFETY: the token proves the processor has AVX2.
            return unsafe { self.run_lanes_avx2(avx2, links, near, sift, emit) };
        }
        self.run_lanes_any(None, links, near, sift, emit)
    }

    /// [`Self::run_lanes`] for whatever instructions the caller is compiled for; with the
    /// `avx2` token (in `run_lanes_avx2` only) the groups are evaluated in AVX registers.
    #[inline(always)]
    pub(super) fn run_lanes_any(
        &self,
        avx2: Option<crate::sim::simd::Avx2>,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        mut emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        let v = self.view();
        if let Some(cutoff) = sift {
            self.sift(&v, links, near, cutoff);
        }
        let mut deep = false;
        let mut results = [Lanes::default(); BLOCK / 4];
        let NearPart {
            links: near, from, ..
        } = near;
        // The law of every group of four of a block, then the results in the links' order.
        for (block, from) in near.chunks_mut(BLOCK).zip(from.chunks(BLOCK)) {
            #[cfg(target_arch = "x86_64")]
            if let Some(t) = avx2 {
                // SAFETY: the token proves the processor has AVX2.
                unsafe { self.groups_avx2(t, &v, block, &mut results) };
            } else {
                self.groups(&v, block, &mut results);
            }
            #[cfg(not(target_arch = "x86_64"))]
            {
                let _ = avx2;
                self.groups(&v, block, &mut results);
            }
            // Whole groups lane by lane with the lane a constant (the loop unrolled, each
            // lane's tests on constant bits); then the last, short group.
            let (whole, rest) = block.as_chunks_mut::<4>();
            let (whole_from, rest_from) = from.as_chunks::<4>();
            for ((group, from), r) in whole.iter_mut().zip(whole_from).zip(&results) {
                deep |= r.deep & r.lasting != 0;
                for s in 0..4 {
                    deep |= self.lane(&v, r, s, &mut group[s], from[s], &mut emit);
                }
            }
            if let Some(r) = results.get(whole.len()).filter(|_| !rest.is_empty()) {
                deep |= r.deep & r.lasting != 0;
                for (s, (l, &k)) in rest.iter_mut().zip(rest_from).enumerate() {
                    deep |= self.lane(&v, r, s, l, k, &mut emit);
                }
            }
        }
        deep
    }

    /// The result of lane `s` of `r` for its link `l` (`k` in the part's share of the list):
    /// its state kept and its force emitted for a lasting contact, released if apart, else the
    /// scalar law's; returns whether the scalar law found it too deep.
    #[inline(always)]
    fn lane(
        &self,
        v: &View,
        r: &Lanes,
        s: usize,
        l: &mut Link,
        k: u32,
        emit: &mut impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        if r.lasting & (1 << s) != 0 {
            l.touching = true;
            l.ft = r.ft[s];
            l.normal_force = r.normal_force[s];
            let f = PairForce {
                f: DVec2::new(r.fx[s], r.fy[s]),
                ti: r.ti[s],
                tj: r.tj[s],
            };
            emit(k as usize, l, &f);
        } else if r.apart & (1 << s) != 0 {
            l.release();
        } else if let Some((f, too_deep)) = self.neither(v, l) {
            emit(k as usize, l, &f);
            return too_deep;
        }
        false
    }

    /// A near link that is neither a lasting contact nor apart: the scalar law, out of the
    /// loop (it is rare, and inlined it would take the registers of the common case).
    #[inline(never)]
    fn neither(&self, v: &View, l: &mut Link) -> Option<(PairForce, bool)> {
        self.pair::<false, true>(v, l)
    }

    /// Makes `near` copies of the links within `cutoff` ([`within_reach`] with `cutoff` for
    /// the margin), in order, and releases the others: they are out of reach until the next
    /// sift. Four links at a time, with no branch on the outcome, which no predictor guesses.
    #[inline(always)]
    fn sift(&self, v: &View, links: &mut [Link], near: &mut NearPart, cutoff: f64) {
        let n = links.len();
        near.links.clear();
        near.links.reserve_exact(n);
        near.from.clear();
        near.from.reserve_exact(n);
        // Every link is written at `count`, which then grows only for a link inside: room for
        // all of them, not filled first.
        let (to, from) = (
            &mut near.links.spare_capacity_mut()[..n],
            &mut near.from.spare_capacity_mut()[..n],
        );
        let mut count = 0;
        for (q, four) in links.chunks_mut(4).enumerate() {
            let within = self.within(v, four, cutoff);
            for (s, l) in four.iter_mut().enumerate() {
                let inside = (within >> s) & 1;
                to[count].write(*l);
                from[count].write((4 * q + s) as u32);
                count += inside as usize;
                // One branch, on a case that is rare (a contact that ended): out of reach and
                // touching at the last step.
                if u32::from(l.touching) > inside {
                    l.release();
                }
            }
        }
        // SAFETY: the first `count` of each were written (a link is written at `count` before
        // `count` passes it).
        unsafe {
            near.links.set_len(count);
            near.from.set_len(count);
        }
        near.keep_room(n);
    }

    /// The groups of four of `links` (a last group of fewer repeats its last link) evaluated
    /// into `out`.
    #[inline(always)]
    fn groups(&self, v: &View, links: &[Link], out: &mut [Lanes]) {
        let (whole, rest) = links.as_chunks::<4>();
        for (l, out) in whole.iter().zip(&mut *out) {
            *out = self.lanes(v, l.each_ref());
        }
        if let Some(l) = padded(rest) {
            out[whole.len()] = self.lanes(v, l);
        }
    }

    /// The reach test of [`PairInput::pair`] for up to four links with the margin `cutoff`:
    /// bit `s` set when the pair `four[s]` is within reach (lanes past the end repeat the last
    /// link).
    #[inline(always)]
    fn within(&self, v: &View, four: &[Link], cutoff: f64) -> u32 {
        let Some(l) = padded(four) else {
            return 0;
        };
        let [bi, bj] = bodies(v, l);
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        let dx = lane(&|s| bi[s].pos.x - bj[s].pos.x);
        let dy = lane(&|s| bi[s].pos.y - bj[s].pos.y);
        let radii = lane(&|s| bi[s].radius + bj[s].radius);
        within_reach(dx * dx + dy * dy, radii, F4::splat((), cutoff)).bits()
    }

    /// The lasting-contact law for the four links `l`, their inputs gathered lane by lane.
    #[inline(always)]
    fn lanes(&self, v: &View, l: [&Link; 4]) -> Lanes {
        let [bi, bj] = bodies(v, l);
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        self.law4(
            (),
            Inputs {
                ri: lane(&|s| bi[s].radius),
                rj: lane(&|s| bj[s].radius),
                dx: lane(&|s| bi[s].pos.x - bj[s].pos.x),
                dy: lane(&|s| bi[s].pos.y - bj[s].pos.y),
                dvx: lane(&|s| bi[s].vel.x - bj[s].vel.x),
                dvy: lane(&|s| bi[s].vel.y - bj[s].vel.y),
                omega_i: lane(&|s| bi[s].omega),
                omega_j: lane(&|s| bj[s].omega),
                im: lane(&|s| bi[s].inv_mass + bj[s].inv_mass),
                damp: lane(&|s| l[s].damp),
                ft_old: lane(&|s| l[s].ft),
                normal_force_old: lane(&|s| l[s].normal_force),
            },
        )
    }

    /// The lasting-contact law of four pairs, lane by lane: the pair geometry, the rates, the
    /// normal and tangential forces of the scalar law's lasting path, and which lanes it holds
    /// for (see the module doc).
    #[inline(always)]
    pub(super) fn law4<W: Four>(&self, t: W::Token, x: Inputs<W>) -> Lanes {
        let Inputs {
            ri,
            rj,
            dx,
            dy,
            dvx,
            dvy,
            omega_i,
            omega_j,
            im,
            damp,
            ft_old,
            normal_force_old,
        } = x;
        let p = &self.first;
        let (zero, one) = (W::splat(t, 0.0), W::splat(t, 1.0));
        let (dt, h) = (W::splat(t, self.dt), W::splat(t, 0.5 * self.dt));
        let radii = ri + rj;
        let dist2 = dx * dx + dy * dy;
        let g = PairGeometry::new(t, dx, dy, dist2, radii);
        let (nx, ny, overlap) = (g.nx, g.ny, g.overlap);
        // vn = dv.n, vt = dv.t - (omega_i ri + omega_j rj), with t = n.perp() = (-ny, nx).
        let vn = dvx * nx + dvy * ny;
        let vt = (dvx * -ny + dvy * nx) - (omega_i * ri + omega_j * rj);
        let base = base_rate(vn, h, im, normal_force_old);
        let kn = W::splat(t, p.kn);
        let (f, lasting) = if self.onset {
            let normal = Normal {
                kn,
                damp,
                im,
                overlap,
                base,
                dt,
                h,
            };
            lasting_normal_force(t, self.model, normal)
        } else {
            // The sampled law (`laws::normal_force` without the onset treatment): a contact
            // is one while it overlaps now.
            let f = kn * overlap + damp * -vn;
            let f = match self.model {
                NormalModel::Clamped => f.gt(zero).select(f, zero),
                NormalModel::Tension => f,
            };
            (f, overlap.gt(zero))
        };
        // The reach test of `PairInput::pair`: the near list may hold pairs out of reach.
        let inside = within_reach(dist2, radii, W::splat(t, self.margin));
        let lasting = lasting & inside & g.dist.gt(zero);
        let tangential = Tangential {
            pushing: pushing(t, f),
            ft_old,
            vt,
            dt,
            frac: None,
        };
        let (ft, _) = tangential_force(t, p, 0.0, tangential);
        // laws::onset_or_separation's first case: apart now, and all step long; without the
        // onset treatment, apart now.
        let apart = if self.onset {
            !inside
                | overlap.le(zero)
                    & base
                        .gt(zero)
                        .select(
                            overlap + h * base,
                            normal_force_old.eq(zero).select(overlap - h * base, one),
                        )
                        .le(zero)
        } else {
            !inside | overlap.le(zero)
        };
        let smaller = ri.lt(rj).select(ri, rj);
        let deep = overlap.gt(W::splat(t, self.max_overlap) * smaller);
        Lanes {
            fx: (nx * f + -ny * ft).lanes(),
            fy: (ny * f + nx * ft).lanes(),
            ti: (-ri * ft).lanes(),
            tj: (-rj * ft).lanes(),
            ft: ft.lanes(),
            normal_force: f.lanes(),
            lasting: lasting.bits(),
            deep: deep.bits(),
            apart: apart.bits(),
        }
    }
}

/// Up to four links as four, the last repeated (a block's last group, short of four, or the
/// sift's); `None` where there is none.
#[inline(always)]
pub(super) fn padded(rest: &[Link]) -> Option<[&Link; 4]> {
    let last = rest.len().checked_sub(1)?;
    Some([
        &rest[0],
        &rest[1.min(last)],
        &rest[2.min(last)],
        &rest[3.min(last)],
    ])
}

/// The first and the second discs' bodies of four links. Written out: an array's `map` is
/// left a call here, outside the AVX2 code.
#[inline(always)]
fn bodies<'a>(v: &View<'a>, l: [&Link; 4]) -> [[&'a Body; 4]; 2] {
    let body = |k: u32| &v.bodies[k as usize];
    [
        [body(l[0].i), body(l[1].i), body(l[2].i), body(l[3].i)],
        [body(l[0].j), body(l[1].j), body(l[2].j), body(l[3].j)],
    ]
}

/// The inputs of four pairs' law, lane `s` for pair `s`: the radii, the relative position
/// and velocity `i - j`, the spins, the sum of the inverse masses and the link's state.
pub(super) struct Inputs<W> {
    pub(super) ri: W,
    pub(super) rj: W,
    pub(super) dx: W,
    pub(super) dy: W,
    pub(super) dvx: W,
    pub(super) dvy: W,
    pub(super) omega_i: W,
    pub(super) omega_j: W,
    pub(super) im: W,
    pub(super) damp: W,
    pub(super) ft_old: W,
    pub(super) normal_force_old: W,
}
