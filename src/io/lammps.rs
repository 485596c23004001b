//! Frames as a LAMMPS text dump (`ITEM:` blocks), which OVITO reads: one file, one block per
//! frame, a disc per atom with its radius, velocity and spin (z is 0: a 2D run). LAMMPS's
//! `read_dump` reads it, and so does [`super::lammps_dump`].

use crate::sim::World;
use std::io::Write;

/// Appends the discs of `world` as one dump block to `out`.
pub fn write_block(world: &World, out: &mut impl Write) -> std::io::Result<()> {
    let d = world.discs();
    let (mut lo, mut hi) = (
        crate::sim::DVec2::splat(f64::INFINITY),
        crate::sim::DVec2::splat(f64::NEG_INFINITY),
    );
    for (p, r) in d.pos.iter().zip(&d.radius) {
        lo = lo.min(*p - crate::sim::DVec2::splat(*r));
        hi = hi.max(*p + crate::sim::DVec2::splat(*r));
    }
    if d.is_empty() {
        (lo, hi) = (crate::sim::DVec2::ZERO, crate::sim::DVec2::ONE);
    }
    let rmax = d.max_radius().max(1e-9);
    // LAMMPS writes the time before the timestep (`dump_modify time yes`), and its own
    // reader (`read_dump`, reader_native) refuses the other order.
    writeln!(out, "ITEM: TIME\n{}", world.time())?;
    writeln!(out, "ITEM: TIMESTEP\n{}", world.steps())?;
    writeln!(out, "ITEM: NUMBER OF ATOMS\n{}", d.len())?;
    writeln!(out, "ITEM: BOX BOUNDS ff ff pp")?;
    writeln!(
        out,
        "{} {}\n{} {}\n{} {}",
        lo.x, hi.x, lo.y, hi.y, -rmax, rmax
    )?;
    writeln!(out, "ITEM: ATOMS id type x y z vx vy vz radius omegaz")?;
    for i in 0..d.len() {
        writeln!(
            out,
            "{} {} {} {} 0 {} {} 0 {} {}",
            i + 1,
            d.material[i] as usize + 1,
            d.pos[i].x,
            d.pos[i].y,
            d.vel[i].x,
            d.vel[i].y,
            d.radius[i],
            d.omega[i]
        )?;
    }
    Ok(())
}
