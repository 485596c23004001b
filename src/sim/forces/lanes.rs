//! The pair loop's common case, four pairs at a time: one material, the onset treatment on,
//! no stiffness-proportional damping, no rolling resistance (`PairInput::plain`).
//!
//! It evaluates the links of the near list ([`crate::sim::neighbours::Near`]): copies of the
//! list's links near contact, sifted from the list four at a time (no branch on the outcome,
//! which no predictor guesses) when a disc may have closed the near cutoff. The near links are
//! evaluated in groups of four, a block's groups at once, and their results added to the discs
//! in the links' order. The law of a lasting contact is straight-line arithmetic, the same
//! operations in the same order as [`crate::sim::contact::law`]'s lasting path, so a lane gives
//! the bits that the scalar law gives. Four independent chains of a square root and two
//! divisions run at once, which the scalar loop, bound by that chain's latency, cannot do. A
//! pair out of reach, or apart all step, is released in the lanes too; any other that is not a
//! lasting contact (onset, separation, coincident centres) takes the scalar law, in its place
//! in the order of the links: the results, and the order in which they are added to the discs,
//! are those of the scalar loop over the whole list.
//!
//! The law is written once over [`Wide`]: in plain per-lane arithmetic ([`F4`]) that the
//! compiler vectorises for any x86-64 (SSE2), and in AVX registers ([`super::lane::V4`]), its
//! inputs read by 256-bit loads, where the processor has AVX2 ([`crate::sim::cpu::use_avx2`]).

use super::lane::{F4, Mask, Wide};
use super::{PairForce, PairInput, View};
use crate::sim::material::NormalModel;
use crate::sim::neighbours::{Link, NearPart};
use crate::sim::world::Body;
use glam::DVec2;

/// How many links ahead the second disc's body is asked for (16 to 32 is best here at 1e5 and
/// 1e6 discs; 128 is a fifth slower).
const AHEAD: usize = 16;

/// Discs from which the bodies are asked for ahead: 2 MB of bodies. Below, they are in the
/// caches and the asking costs about 3% of the pair loop.
const PREFETCH_FROM: usize = 1 << 15;

/// Near links evaluated at a time (their groups' results live on the stack).
const BLOCK: usize = 256;

/// Four pairs' results, and which of them are lasting contacts.
#[derive(Clone, Copy, Default)]
struct Lanes {
    fx: [f64; 4],
    fy: [f64; 4],
    ti: [f64; 4],
    tj: [f64; 4],
    ft: [f64; 4],
    fn_: [f64; 4],
    /// Bit `s`: lane `s` is a lasting contact (its results hold).
    lasting: u32,
    /// Bit `s`: lane `s` overlaps more than the run allows.
    deep: u32,
    /// Bit `s`: lane `s` is out of reach, or apart now and all step long (the first case of
    /// `contact::onset_or_separation`).
    apart: u32,
}

impl PairInput<'_> {
    /// Evaluates the links of `links` listed in `near`, calling `emit(k, link, force)` for
    /// each pair `k` in contact, in the order of the links; returns whether some pair overlaps
    /// too deeply. With `sift`, `near` is first made anew: the links within that cutoff (see
    /// [`crate::sim::neighbours::Near`]), the others released. Compiled twice: for any x86-64
    /// (SSE2) and for AVX2, taken as [`crate::sim::cpu::use_avx2`] chose; the operations, and
    /// so the bits, are the same.
    #[inline(always)]
    pub(super) fn run_lanes(
        &self,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `use_avx2` chose AVX2 only where the processor has it.
            return unsafe { self.run_lanes_avx2(links, near, sift, emit) };
        }
        self.run_lanes_any::<false>(links, near, sift, emit)
    }

    /// [`Self::run_lanes`] with AVX2 instructions.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn run_lanes_avx2(
        &self,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        self.run_lanes_any::<true>(links, near, sift, emit)
    }

    /// [`Self::run_lanes`] for whatever instructions the caller is compiled for; `AVX2` (in
    /// [`Self::run_lanes_avx2`] only) evaluates the groups in AVX registers.
    #[inline(always)]
    fn run_lanes_any<const AVX2: bool>(
        &self,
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
            if AVX2 {
                // SAFETY: `AVX2` is set only in `run_lanes_avx2`, taken where the processor
                // has AVX2.
                unsafe { self.groups_avx2(&v, block, &mut results) };
            } else {
                self.groups(&v, block, &mut results);
            }
            #[cfg(not(target_arch = "x86_64"))]
            self.groups(&v, block, &mut results);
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
            l.fn_ = r.fn_[s];
            let f = PairForce {
                f: DVec2::new(r.fx[s], r.fy[s]),
                ti: r.ti[s],
                tj: r.tj[s],
            };
            emit(k as usize, l, &f);
        } else if r.apart & (1 << s) != 0 {
            l.release();
        } else if let Some((f, too_deep)) = self.other(v, l) {
            emit(k as usize, l, &f);
            return too_deep;
        }
        false
    }

    /// A near link that is neither a lasting contact nor apart: the scalar law, out of the
    /// loop (it is rare, and inlined it would take the registers of the common case).
    #[inline(never)]
    fn other(&self, v: &View, l: &mut Link) -> Option<(PairForce, bool)> {
        self.pair::<false, true>(v, l)
    }

    /// Makes `near` copies of the links within `cutoff` (the detectors' test with `cutoff` for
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
        // The room for every link was for the sift only.
        near.links.shrink_to_fit();
        near.from.shrink_to_fit();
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

    /// [`Self::groups`] with [`Self::lanes_avx2`]. Where the bodies outgrow the caches, the
    /// second disc's body of the links [`AHEAD`] on is asked for ahead (the first discs' come
    /// in order, which the processor foresees; the second discs' are spread over two rows).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn groups_avx2(&self, v: &View, links: &[Link], out: &mut [Lanes]) {
        if v.bodies.len() >= PREFETCH_FROM {
            // SAFETY: compiled for AVX2, and called where the processor has it.
            unsafe { self.groups_avx2_with::<true>(v, links, out) }
        } else {
            // SAFETY: as above.
            unsafe { self.groups_avx2_with::<false>(v, links, out) }
        }
    }

    /// [`Self::groups_avx2`], asking for bodies ahead with `PREFETCH`.
    ///
    /// # Safety
    /// The processor must have AVX2 (the function is inlined into [`Self::groups_avx2`],
    /// compiled for it).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn groups_avx2_with<const PREFETCH: bool>(
        &self,
        v: &View,
        links: &[Link],
        out: &mut [Lanes],
    ) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let (whole, rest) = links.as_chunks::<4>();
        for (g, (l, out)) in whole.iter().zip(&mut *out).enumerate() {
            if PREFETCH {
                for l in links.get(4 * g + AHEAD..4 * g + AHEAD + 4).unwrap_or(&[]) {
                    if let Some(b) = v.bodies.get(l.j as usize) {
                        // SAFETY: SSE, which every x86-64 has; a prefetch reads nothing.
                        unsafe { _mm_prefetch::<_MM_HINT_T0>(std::ptr::from_ref(b).cast()) };
                    }
                }
            }
            // SAFETY: the processor has AVX2 (the caller's contract).
            *out = unsafe { self.lanes_avx2(v, l.each_ref()) };
        }
        if let Some(l) = padded(rest) {
            // SAFETY: as above.
            out[whole.len()] = unsafe { self.lanes_avx2(v, l) };
        }
    }

    /// The test of [`PairInput::pair`] for up to four links with the margin `cutoff`: bit `s`
    /// set when the pair `four[s]` is within reach (lanes past the end repeat the last link).
    #[inline(always)]
    fn within(&self, v: &View, four: &[Link], cutoff: f64) -> u32 {
        let Some(l) = padded(four) else {
            return 0;
        };
        let [bi, bj] = bodies(v, l);
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        let dx = lane(&|s| bi[s].pos.x - bj[s].pos.x);
        let dy = lane(&|s| bi[s].pos.y - bj[s].pos.y);
        let reach = lane(&|s| bi[s].radius + bj[s].radius) + F4::splat(cutoff);
        (dx * dx + dy * dy).lt(reach * reach).bits()
    }

    /// The lasting-contact law for the four links `l`, their inputs gathered lane by lane.
    #[inline(always)]
    fn lanes(&self, v: &View, l: [&Link; 4]) -> Lanes {
        let [bi, bj] = bodies(v, l);
        let lane = |f: &dyn Fn(usize) -> f64| F4(std::array::from_fn(f));
        self.law4(Inputs {
            ri: lane(&|s| bi[s].radius),
            rj: lane(&|s| bj[s].radius),
            dx: lane(&|s| bi[s].pos.x - bj[s].pos.x),
            dy: lane(&|s| bi[s].pos.y - bj[s].pos.y),
            dvx: lane(&|s| bi[s].vel.x - bj[s].vel.x),
            dvy: lane(&|s| bi[s].vel.y - bj[s].vel.y),
            wi: lane(&|s| bi[s].omega),
            wj: lane(&|s| bj[s].omega),
            im: lane(&|s| bi[s].inv_mass + bj[s].inv_mass),
            damp: lane(&|s| l[s].damp),
            ft_old: lane(&|s| l[s].ft),
            fn_old: lane(&|s| l[s].fn_),
        })
    }

    /// [`Self::lanes`] with the inputs read by 256-bit loads (a disc's `pos, vel`, its
    /// `omega, radius, inv_mass`, a link's `damp, ft, fn_`) and turned into lanes by
    /// transposes, the law in AVX registers: the same operations on the same values.
    ///
    /// # Safety
    /// The processor must have AVX2 (the function is inlined into [`Self::run_lanes_avx2`],
    /// compiled for it).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn lanes_avx2(&self, v: &View, l: [&Link; 4]) -> Lanes {
        use super::lane::{V4, transpose};
        // No lanes in closures here: closures are not compiled for AVX2.
        let body = |k: u32| std::ptr::from_ref(&v.bodies[k as usize]).cast::<f64>();
        let bi = [body(l[0].i), body(l[1].i), body(l[2].i), body(l[3].i)];
        let bj = [body(l[0].j), body(l[1].j), body(l[2].j), body(l[3].j)];
        // SAFETY: the processor has AVX2 (the caller's contract). `Body` is `repr(C)`, eight
        // f64: `pos, vel` the first four, `omega, radius, inv_mass, _pad` the next four.
        // `Link` is `repr(C)` with `damp, ft, fn_, mr` in a row.
        let (motion, own_i, own_j, link) = unsafe {
            (
                [
                    V4::load(bi[0]) - V4::load(bj[0]),
                    V4::load(bi[1]) - V4::load(bj[1]),
                    V4::load(bi[2]) - V4::load(bj[2]),
                    V4::load(bi[3]) - V4::load(bj[3]),
                ],
                [
                    V4::load(bi[0].add(4)),
                    V4::load(bi[1].add(4)),
                    V4::load(bi[2].add(4)),
                    V4::load(bi[3].add(4)),
                ],
                [
                    V4::load(bj[0].add(4)),
                    V4::load(bj[1].add(4)),
                    V4::load(bj[2].add(4)),
                    V4::load(bj[3].add(4)),
                ],
                [
                    V4::load(&raw const l[0].damp),
                    V4::load(&raw const l[1].damp),
                    V4::load(&raw const l[2].damp),
                    V4::load(&raw const l[3].damp),
                ],
            )
        };
        let [dx, dy, dvx, dvy] = transpose(motion);
        let [wi, ri, imi, _] = transpose(own_i);
        let [wj, rj, imj, _] = transpose(own_j);
        let [damp, ft_old, fn_old, _] = transpose(link);
        self.law4(Inputs {
            ri,
            rj,
            dx,
            dy,
            dvx,
            dvy,
            wi,
            wj,
            im: imi + imj,
            damp,
            ft_old,
            fn_old,
        })
    }

    /// The lasting-contact law of four pairs (see the module doc; the operations are those of
    /// `PairInput::touch` and `contact::law`, lane by lane).
    #[inline(always)]
    fn law4<W: Wide>(&self, x: Inputs<W>) -> Lanes {
        let Inputs {
            ri,
            rj,
            dx,
            dy,
            dvx,
            dvy,
            wi,
            wj,
            im,
            damp,
            ft_old,
            fn_old,
        } = x;
        let p = &self.first;
        let zero = W::splat(0.0);
        let (kn, dt) = (W::splat(p.kn), W::splat(self.dt));
        let h = W::splat(0.5 * self.dt);

        let dist2 = dx * dx + dy * dy;
        let dist = dist2.sqrt();
        let inv = W::splat(1.0) / dist;
        let (nx, ny) = (dx * inv, dy * inv);
        let overlap = ri + rj - dist;
        // vn = dv.n, vt = dv.t - (wi ri + wj rj), with t = n.perp() = (-ny, nx).
        let vn = dvx * nx + dvy * ny;
        let vt = (dvx * -ny + dvy * nx) - (wi * ri + wj * rj);
        // contact::base_rate and contact::lasting_normal_force.
        let base = -vn + h * im * fn_old;
        let hm = h * im;
        let f = (kn * overlap + damp * base) / (W::splat(1.0) + damp * hm);
        let front = base - dt * im * f;
        // The reach test of `PairInput::pair`: the near list may hold pairs out of reach.
        let reach = ri + rj + W::splat(self.margin);
        let (inside, outside) = (dist2.lt(reach * reach), dist2.ge(reach * reach));
        let mut lasting = inside
            & overlap.gt(h * base)
            & (overlap + h * front).gt(zero)
            & overlap.gt(zero)
            & dist.gt(zero);
        if self.model == NormalModel::Clamped {
            lasting &= f.gt(h * (kn * (base - hm * f) - damp * im * f).abs());
        }
        // contact::with_tangential with the whole step in contact.
        let ft = if p.mu > 0.0 {
            let cap = W::splat(p.mu) * f.gt(zero).select(f, zero);
            let x = ft_old - W::splat(p.kt) * vt * dt;
            x.gt(cap).select(cap, x.lt(-cap).select(-cap, x))
        } else {
            zero
        };
        // contact::onset_or_separation's first case: apart now, and all step long.
        let one = W::splat(1.0);
        let apart = outside
            | overlap.le(zero)
                & base
                    .gt(zero)
                    .select(
                        overlap + h * base,
                        fn_old.eq(zero).select(overlap - h * base, one),
                    )
                    .le(zero);
        let smaller = ri.lt(rj).select(ri, rj);
        let deep = overlap.gt(W::splat(self.max_overlap) * smaller);
        Lanes {
            fx: (nx * f + -ny * ft).lanes(),
            fy: (ny * f + nx * ft).lanes(),
            ti: (-ri * ft).lanes(),
            tj: (-rj * ft).lanes(),
            ft: ft.lanes(),
            fn_: f.lanes(),
            lasting: lasting.bits(),
            deep: deep.bits(),
            apart: apart.bits(),
        }
    }
}

/// Up to four links as four, the last repeated (a block's last group, short of four, or the
/// sift's); `None` where there is none.
#[inline(always)]
fn padded(rest: &[Link]) -> Option<[&Link; 4]> {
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
struct Inputs<W> {
    ri: W,
    rj: W,
    dx: W,
    dy: W,
    dvx: W,
    dvy: W,
    wi: W,
    wj: W,
    im: W,
    damp: W,
    ft_old: W,
    fn_old: W,
}
