//! Exports of a run: frames as CSV, VTK (ParaView) or a LAMMPS dump (OVITO), and probe series
//! as CSV; a scene as a LAMMPS run ([`lammps_export`]) and LAMMPS dumps read back
//! ([`lammps_dump`]).

pub mod csv;
pub mod lammps;
pub mod lammps_body;
pub mod lammps_dump;
pub mod lammps_export;
pub mod series;
pub mod vtk;

use crate::sim::World;
use std::path::{Path, PathBuf};

/// The file format of frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FrameFormat {
    /// One CSV file per frame.
    #[default]
    Csv,
    /// VTK XML (`.vtu` per frame, `frames.pvd` collection) for ParaView.
    Vtk,
    /// One LAMMPS text dump for OVITO.
    Lammps,
}

/// Writes the frames of a run into a folder, in one format.
pub struct Frames {
    dir: PathBuf,
    count: usize,
    sink: Sink,
}

enum Sink {
    Csv,
    Vtk(vtk::VtkSeries),
    Lammps(std::io::BufWriter<std::fs::File>),
}

impl Frames {
    /// Frames into `dir` (created if missing); `contacts` adds contact forces to VTK frames.
    pub fn new(dir: &Path, format: FrameFormat, contacts: bool) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let sink = match format {
            FrameFormat::Csv => Sink::Csv,
            FrameFormat::Vtk => Sink::Vtk(vtk::VtkSeries::new(dir, contacts)),
            FrameFormat::Lammps => Sink::Lammps(std::io::BufWriter::new(std::fs::File::create(
                dir.join("dump.lammpstrj"),
            )?)),
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            count: 0,
            sink,
        })
    }

    /// Writes the next frame.
    pub fn write(&mut self, world: &World) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Csv => {
                csv::save_frame(world, &self.dir, self.count)?;
            }
            Sink::Vtk(series) => series.write(world, self.count)?,
            Sink::Lammps(out) => {
                if self.count == 0 && !world.polygons().is_empty() {
                    crate::files::write_atomic_with(&self.dir.join(lammps::SHAPES_FILE), |f| {
                        lammps::write_shapes(world, f)
                    })?;
                }
                lammps::write_block(world, out)?;
                std::io::Write::flush(out)?;
            }
        }
        self.count += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn count(&self) -> usize {
        self.count
    }
}
