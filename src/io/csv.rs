//! Frames as CSV: one file per frame, one row per disc.

use crate::sim::World;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Header of a frame file.
pub const FRAME_HEADER: &str = "id,x,y,vx,vy,omega,radius";

/// Writes the discs of `world` as CSV to `out`.
pub fn write_frame(world: &World, out: &mut impl Write) -> std::io::Result<()> {
    let d = world.discs();
    writeln!(out, "{FRAME_HEADER}")?;
    for i in 0..d.len() {
        writeln!(
            out,
            "{},{},{},{},{},{},{}",
            i, d.pos[i].x, d.pos[i].y, d.vel[i].x, d.vel[i].y, d.omega[i], d.radius[i]
        )?;
    }
    Ok(())
}

/// Path of frame number `k` in `dir`.
pub fn frame_path(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("frame_{k:06}.csv"))
}

/// Writes frame `k` of `world` into `dir`, through a temporary file and a rename.
pub fn save_frame(world: &World, dir: &Path, k: usize) -> std::io::Result<PathBuf> {
    let path = frame_path(dir, k);
    crate::files::write_atomic_with(&path, |f| write_frame(world, f))?;
    Ok(path)
}
