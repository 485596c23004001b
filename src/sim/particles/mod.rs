//! The particles: discs (SAND's DBlock) and their materials, and [`Body`], the per-disc cache
//! that the integrator writes and the pair loop reads. Polygons (SAND's PBlock) join here.

pub mod discs;
pub mod material;
pub mod order;
pub mod polygons;

use glam::DVec2;

/// What the contact loop reads of a disc: the position and the velocities predicted to the
/// instant of the evaluation, with the radius and the inverse mass beside them (the material
/// it reads from [`discs::Discs`]). One cache line, its halves `pos, vel` and `omega, radius,
/// inv_mass` each one 256-bit load for the pair loop's lanes.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct Body {
    /// Centre (m).
    pub pos: DVec2,
    /// Predicted velocity (m/s).
    pub vel: DVec2,
    /// Predicted angular velocity (rad/s).
    pub omega: f64,
    /// Radius (m).
    pub radius: f64,
    /// Inverse mass (1/kg), zero for a fixed disc.
    pub inv_mass: f64,
    /// Zero: the eighth f64 of the line, read with the three before it.
    pub(crate) _pad: f64,
}

// The halves that `Body::halves` reads as four f64 each.
const _: () = {
    assert!(std::mem::size_of::<Body>() == 64);
    assert!(std::mem::offset_of!(Body, pos) == 0 && std::mem::offset_of!(Body, vel) == 16);
    assert!(std::mem::offset_of!(Body, omega) == 32 && std::mem::offset_of!(Body, _pad) == 56);
};

impl Body {
    /// The two halves of the line as four f64 each: `pos, vel` and `omega, radius, inv_mass,
    /// 0`, for the pair loop's 256-bit loads.
    #[inline(always)]
    pub(crate) fn halves(&self) -> [&[f64; 4]; 2] {
        let p = std::ptr::from_ref(self).cast::<[f64; 4]>();
        // SAFETY: a `Body` is `repr(C)`, eight f64 and no padding (asserted above): its 64
        // bytes are two `[f64; 4]`, borrowed for as long as `self`.
        unsafe { [&*p, &*p.add(1)] }
    }

    /// Disc `i` of `d` with the velocities as they are (no prediction).
    pub(crate) fn at_rest_of(d: &discs::Discs, i: usize) -> Self {
        Self {
            pos: d.pos[i],
            vel: d.vel[i],
            omega: d.omega[i],
            radius: d.radius[i],
            inv_mass: d.inv_mass[i],
            _pad: 0.0,
        }
    }
}
