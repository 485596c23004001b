//! The pair loop's scalar kernel: the law of [`crate::sim::laws`] for one disc-disc pair of the
//! Verlet list, compiled for the scene's case (rolling resistance or not, one plain material or
//! not), and the choice between it and the four lanes.

use crate::sim::detect::contact::{PairGeometry, applied, beyond_reach};
use crate::sim::detect::neighbours::{Link, NearPart};
use crate::sim::laws::{LawInput, law};
use crate::sim::particles::Body;
use crate::sim::particles::material::{ContactParams, NormalModel, PairTable};
use crate::sim::simd::Avx2;
use crate::sim::world::World;
use glam::DVec2;

/// What one disc-disc contact applies to `i` (and, opposite, to `j`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairForce {
    /// Force on `i` (N).
    pub(super) f: DVec2,
    /// Torque on `i` (N m).
    pub(super) ti: f64,
    /// Torque on `j` (N m).
    pub(super) tj: f64,
}

/// Everything a disc-disc pair reads: the loop's invariants, copied out of the world so that
/// the loop keeps them in registers.
pub(super) struct PairInput<'a> {
    pub(super) bodies: &'a [Body],
    pub(super) material: &'a [u16],
    pub(super) pairs: &'a PairTable,
    /// True when the scene has one material: `first` then serves every pair.
    pub(super) one_material: bool,
    /// The parameters of the first material with itself.
    pub(super) first: ContactParams,
    pub(super) model: NormalModel,
    pub(super) onset: bool,
    pub(super) dt: f64,
    /// The step's margin: the gap below which a pair is evaluated (m).
    pub(super) margin: f64,
    /// Rayleigh's stiffness-proportional coefficient (s).
    pub(super) beta: f64,
    pub(super) max_overlap: f64,
    /// The lanes take AVX2 with this token ([`crate::sim::Kernel`]).
    pub(super) avx2: Option<Avx2>,
}

/// The per-disc arrays of the pair loop, all of one length, so that one bounds check of a
/// link's discs covers them all.
pub(super) struct View<'a> {
    pub(super) bodies: &'a [Body],
    pub(super) material: &'a [u16],
}

impl<'a> PairInput<'a> {
    pub(super) fn new(world: &'a World, margin: f64) -> Self {
        let s = &world.settings;
        Self {
            bodies: &world.scratch.bodies,
            material: &world.discs.material,
            pairs: &world.pairs,
            one_material: world.pairs.len() == 1,
            first: world.pairs.first(),
            model: s.model,
            onset: s.onset,
            dt: s.dt,
            margin,
            beta: s.damping.contact_stiffness(),
            max_overlap: s.max_overlap,
            avx2: world.avx2,
        }
    }

    /// The per-disc arrays, cut to the bodies' length (taken in the loop's own function, so
    /// that the compiler sees the lengths equal).
    #[inline(always)]
    pub(super) fn view(&self) -> View<'a> {
        let n = self.bodies.len();
        View {
            bodies: self.bodies,
            material: &self.material[..n],
        }
    }

    /// True for the common case that the kernel with `PLAIN` serves: one material, no
    /// stiffness-proportional damping.
    fn one_plain_material(&self) -> bool {
        self.one_material && self.beta == 0.0
    }

    /// The contact of `l` now (updating its history), or `None` when the pair does not touch;
    /// with it, whether it overlaps more than the run allows. `ROLL` false leaves rolling
    /// resistance out (no pair of the scene has any).
    #[inline(always)]
    pub(super) fn pair<const ROLL: bool, const PLAIN: bool>(
        &self,
        v: &View,
        l: &mut Link,
    ) -> Option<(PairForce, bool)> {
        let (iu, ju) = (l.i as usize, l.j as usize);
        let (bi, bj) = (&v.bodies[iu], &v.bodies[ju]);
        let radii = bi.radius + bj.radius;
        let delta = bi.pos - bj.pos;
        let dist2 = delta.length_squared();
        if beyond_reach(dist2, radii, self.margin) {
            l.release();
            return None;
        }
        let g = PairGeometry::new((), delta.x, delta.y, dist2, radii);
        if g.dist > 0.0 {
            self.touch::<ROLL, PLAIN>(v, l, g.overlap, DVec2::new(g.nx, g.ny))
        } else {
            self.coincident::<ROLL, PLAIN>(v, l, g)
        }
    }

    /// Two discs whose centres coincide: the normal of [`PairGeometry::normal`].
    #[cold]
    #[inline(never)]
    fn coincident<const ROLL: bool, const PLAIN: bool>(
        &self,
        v: &View,
        l: &mut Link,
        g: PairGeometry<f64>,
    ) -> Option<(PairForce, bool)> {
        self.touch::<ROLL, PLAIN>(v, l, g.overlap, g.normal())
    }

    /// [`Self::pair`] for two discs within reach, overlapping by `overlap` along the unit
    /// normal `n`.
    #[inline(always)]
    fn touch<const ROLL: bool, const PLAIN: bool>(
        &self,
        v: &View,
        l: &mut Link,
        overlap: f64,
        n: DVec2,
    ) -> Option<(PairForce, bool)> {
        let (iu, ju) = (l.i as usize, l.j as usize);
        let (bi, bj) = (&v.bodies[iu], &v.bodies[ju]);
        let (ri, rj) = (bi.radius, bj.radius);
        let t = n.perp();
        // The spins move the contact points along `t` only.
        let dv = bi.vel - bj.vel;
        // With PLAIN there is one material.
        let params = if PLAIN || self.one_material {
            &self.first
        } else {
            self.pairs
                .get(v.material[iu] as usize, v.material[ju] as usize)
        };
        let out = law(&LawInput {
            params,
            model: self.model,
            overlap,
            vn: dv.dot(n),
            vt: dv.dot(t) - (bi.omega * ri + bj.omega * rj),
            omega_rel: if ROLL { bi.omega - bj.omega } else { 0.0 },
            r_eff: if ROLL { ri * rj / (ri + rj) } else { 0.0 },
            damp: l.damp,
            dt: self.dt,
            ft: l.ft,
            mr: l.mr,
            onset: self.onset,
            inv_mass: bi.inv_mass + bj.inv_mass,
            normal_force_old: l.normal_force,
            beta: if PLAIN { 0.0 } else { self.beta },
        });
        if out.frac == 0.0 {
            l.release();
            return None;
        }
        l.touching = true;
        l.ft = out.ft;
        l.normal_force = out.normal_force;
        let f = applied(n, out.normal_force, out.ft_total);
        let force = if ROLL {
            l.mr = out.mr;
            PairForce {
                f,
                ti: -ri * out.ft_total + out.mr,
                tj: -rj * out.ft_total - out.mr,
            }
        } else {
            PairForce {
                f,
                ti: -ri * out.ft_total,
                tj: -rj * out.ft_total,
            }
        };
        let smaller = if ri < rj { ri } else { rj };
        Some((force, overlap > self.max_overlap * smaller))
    }

    /// Evaluates `links` with the scalar kernel, calling `emit(k, link, force)` for each pair
    /// `k` in contact, in the order of the links; returns whether some pair overlaps too
    /// deeply.
    #[inline(always)]
    fn run_scalar<const ROLL: bool, const PLAIN: bool>(
        &self,
        links: &mut [Link],
        mut emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        let v = self.view();
        let mut deep = false;
        for (k, l) in links.iter_mut().enumerate() {
            if let Some((o, too_deep)) = self.pair::<ROLL, PLAIN>(&v, l) {
                emit(k, l, &o);
                deep |= too_deep;
            }
        }
        deep
    }

    /// True when the scene takes the four-lane kernel ([`lanes`]), which evaluates the links
    /// of the near list only ([`crate::sim::detect::neighbours::Near`]).
    pub(super) fn lanes_kernel(&self) -> bool {
        !self.pairs.rolling() && self.one_plain_material()
    }

    /// Evaluates `links` with the kernel for this scene (see [`Self::run_scalar`]). The
    /// four-lane kernel evaluates the near links of `near`, after sifting them from `links`
    /// anew when `sift` gives a cutoff; the scalar kernels evaluate every link.
    pub(super) fn run(
        &self,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        if self.lanes_kernel() {
            return self.run_lanes(links, near, sift, emit);
        }
        match (self.pairs.rolling(), self.one_plain_material()) {
            (false, _) => self.run_scalar::<false, false>(links, emit),
            (true, true) => self.run_scalar::<true, true>(links, emit),
            (true, false) => self.run_scalar::<true, false>(links, emit),
        }
    }
}
