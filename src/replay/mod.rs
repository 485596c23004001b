//! A run read back: the frames of a LAMMPS dump series (one LAMMPS itself wrote from
//! `sand export lammps`, or sand's own `--format lammps`), with their times, the discs' fields,
//! the probes computed on the frames and the exports of a run.
//!
//! The frames stay in their files: [`Replay`] holds the index of the series and reads one frame
//! when asked ([`Replay::frame`]), so that a series of a million discs a frame costs one frame
//! of memory. With the scene the run came from, a frame becomes a [`World`]
//! ([`Replay::world`]): the scene's walls and materials placed at the frame's time, the frame's
//! discs in it, the contacts found and the forces evaluated, so that every probe and every
//! export of `sand run` applies to it unchanged. What a frame cannot give back is the history
//! of the contacts (the tangential springs): forces that depend on it (friction, the wall
//! force's tangential part) are those of fresh contacts.
//!
//! Polygons come back too: from sand's own dump (each polygon an atom with its `angle`, the
//! outlines in `polygons.csv` beside the dump) and from a LAMMPS run of `sand export lammps`
//! of a scene with polygons (rounded/polygon bodies: positions in the export's micrometres,
//! orientations as quaternions, the outlines those of the exported scene). A polygon's angle
//! in a LAMMPS frame is its angle at the export plus its rotation since LAMMPS's first frame
//! (`q q0^-1`, a rotation about z under `enforce2d`, whatever body frame LAMMPS chose), its
//! spin the dumped angular momentum over sand's inertia.
//!
//! A LAMMPS body run needs no scene for its polygons: their outlines, masses and inertias are
//! read from the export's data file beside the dump ([`bodies`]), so that the export folder
//! alone (or the dump with `sand_export.json` and `data.sand` beside it) replays with the
//! polygons drawn. The scene, when given, replaces them with its own (the same polygons, with
//! the vertices the user gave) and adds its walls, materials and probes.

pub mod bodies;

use crate::io::lammps::SHAPES_FILE;
use crate::io::lammps_dump::{DumpError, DumpIndex, Frame};
use crate::io::lammps_export::{DATA_FILE, MANIFEST_FILE, Manifest};
use crate::io::{FrameFormat, Frames};
use crate::scene::polygons::PolygonSpec;
use crate::scene::{DiscSpec, Scene, SceneError, StateSpec, build};
use crate::sim::World;
use crate::sim::probes::Recorder;
use glam::DVec2;
use std::path::{Path, PathBuf};

/// What can go wrong replaying.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The dumps.
    #[error(transparent)]
    Dump(#[from] DumpError),
    /// The scene, or a frame made into a scene.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// A file.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The frames do not fit the scene.
    #[error("{0}")]
    Mismatch(String),
}

/// What a frame tells at a glance, computed from the frame alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSummary {
    /// Time (s, the scene's clock).
    pub time: f64,
    /// Atoms in the frame.
    pub discs: usize,
    /// Translational kinetic energy of the moving discs (J), from the frame's masses.
    pub kinetic: f64,
    /// Rotational kinetic energy (J) with a disc's inertia `m r^2 / 2`, as sand counts it.
    pub rotational: f64,
    /// Farthest disc surface along +x (m).
    pub front: f64,
}

/// A dump series and what it was made from.
#[derive(Clone, Debug)]
pub struct Replay {
    /// The frames.
    pub index: DumpIndex,
    /// The export's manifest, when the dumps came from `sand export lammps`.
    pub manifest: Option<Manifest>,
    /// The scene the run came from, when known.
    pub scene: Option<Scene>,
    /// Density of each disc of the scene (kg/m^3), for frames without masses.
    densities: Vec<f64>,
    /// The polygons' outlines, by polygon (the atoms after the discs).
    pub outlines: Vec<Outline>,
    /// The polygons' quaternions in the first frame (a LAMMPS body run).
    q0: Vec<[f64; 4]>,
}

/// A polygon of the replay: its atom id and what the frames do not hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Outline {
    /// Atom id in the dumps.
    pub id: u64,
    /// Vertices in the body frame (about the centroid, at angle 0), counter-clockwise (m).
    pub vertices: Vec<DVec2>,
    /// Rounding radius (m).
    pub rounding: f64,
    /// Material index in the scene (outlines read from a body export's data file: the atom
    /// type less one, as the replay without a scene colours its discs).
    pub material: u16,
    /// Angle at the export (rad): a LAMMPS frame's angles are counted from it.
    pub angle0: f64,
    /// Moment of inertia (kg m^2), for the spin from a LAMMPS angular momentum.
    pub inertia: f64,
    /// Density (kg/m^3).
    pub density: f64,
}

/// Reads `polygons.csv` ([`crate::io::lammps::SHAPES_HEADER`]).
fn read_shapes(path: &Path) -> Result<Vec<Outline>, ReplayError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let bad = |what: &str| {
            ReplayError::Mismatch(format!("{}: line {}: {what}", path.display(), n + 1))
        };
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 6 {
            return Err(bad(
                "six fields expected (id,polygon,material,rounding,sides,vertices)",
            ));
        }
        let id = f[0].parse().map_err(|_| bad("the id is not a number"))?;
        let material = f[2]
            .parse()
            .map_err(|_| bad("the material is not a number"))?;
        let rounding = f[3]
            .parse()
            .map_err(|_| bad("the rounding is not a number"))?;
        let v: Vec<f64> = f[5]
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|_| bad("a vertex is not a number"))?;
        if v.len() < 6 || !v.len().is_multiple_of(2) {
            return Err(bad("at least three vertices, x y each"));
        }
        out.push(Outline {
            id,
            vertices: v.chunks(2).map(|c| DVec2::new(c[0], c[1])).collect(),
            rounding,
            material,
            angle0: 0.0,
            inertia: 0.0,
            density: 0.0,
        });
    }
    Ok(out)
}

/// The polygons of a body export's data file `path` as outlines (ids `discs + 1` to
/// `discs + polygons` of the manifest `m`), at angle 0 in the world's orientation at the
/// export. Material indices are the atom types' less one, as the replay without a scene
/// colours discs.
fn read_bodies(path: &Path, m: &Manifest, unit: f64) -> Result<Vec<Outline>, ReplayError> {
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    let bodies = bodies::read(&text, unit)
        .map_err(|e| ReplayError::Mismatch(format!("{}: {e}", path.display())))?;
    let first = m.discs as u64 + 1;
    let polygons: Vec<&bodies::DataBody> = bodies
        .iter()
        .filter(|b| (first..first + m.polygons as u64).contains(&b.id))
        .collect();
    if polygons.len() != m.polygons {
        return Err(ReplayError::Mismatch(format!(
            "{}: {} of the manifest's {} polygons (atoms {first} to {}) are bodies of it",
            path.display(),
            polygons.len(),
            m.polygons,
            first + m.polygons as u64 - 1
        )));
    }
    Ok(polygons
        .into_iter()
        .map(|b| {
            let vertices = bodies::outline(&b.core, b.rounding);
            let area = crate::sim::polygon::shape::properties(&vertices).0;
            Outline {
                id: b.id,
                rounding: b.rounding,
                material: b.kind.saturating_sub(1) as u16,
                angle0: 0.0,
                inertia: b.inertia,
                density: b.mass / area,
                vertices,
            }
        })
        .collect())
}

/// The polygons of `world` as outlines, atom ids after its discs.
fn outlines_of(world: &World) -> Vec<Outline> {
    let (d, p) = (world.discs(), world.polygons());
    (0..p.len())
        .map(|k| Outline {
            id: (d.len() + k + 1) as u64,
            vertices: p.shape[k].vertices().to_vec(),
            rounding: p.rounding(k),
            material: p.material[k],
            angle0: p.angle[k],
            inertia: p.inertia[k],
            density: p.density[k],
        })
        .collect()
}

/// The rotation about z from `q0` to `q` (rad): the z part of `q q0^-1`.
fn rotation_since(q: [f64; 4], q0: [f64; 4]) -> f64 {
    let [w1, x1, y1, z1] = q;
    let [w0, x0, y0, z0] = [q0[0], -q0[1], -q0[2], -q0[3]];
    let w = w1 * w0 - x1 * x0 - y1 * y0 - z1 * z0;
    let z = w1 * z0 + x1 * y0 - y1 * x0 + z1 * w0;
    2.0 * z.atan2(w)
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> ReplayError {
    ReplayError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl Replay {
    /// Opens dump files, or a folder: the export folder of `sand export lammps` (its dump,
    /// manifest and scene), or a folder of `sand run --format lammps` frames.
    pub fn open(paths: &[PathBuf]) -> Result<Self, ReplayError> {
        let mut files = Vec::new();
        let mut manifest = None;
        let mut scene = None;
        // The export folder the manifest came from: the data file is there.
        let mut export_dir = None;
        for p in paths {
            if p.is_dir() {
                let m = p.join(MANIFEST_FILE);
                if m.is_file() {
                    let text = std::fs::read_to_string(&m).map_err(|e| io_err(&m, e))?;
                    let parsed: Manifest =
                        serde_json::from_str(&text).map_err(|e| io_err(&m, e))?;
                    files.push(p.join(&parsed.dump));
                    manifest = Some(parsed);
                    export_dir = Some(p.clone());
                    let s = p.join(crate::io::lammps_export::SCENE_FILE);
                    if s.is_file() {
                        scene = Some(Scene::load(&s)?);
                    }
                } else if p.join("dump.lammpstrj").is_file() {
                    files.push(p.join("dump.lammpstrj"));
                } else {
                    return Err(ReplayError::Mismatch(format!(
                        "{}: neither {MANIFEST_FILE} nor dump.lammpstrj in it",
                        p.display()
                    )));
                }
            } else {
                files.push(p.clone());
                if manifest.is_none()
                    && let Some(dir) = p.parent()
                    && dir.join(MANIFEST_FILE).is_file()
                {
                    let m = dir.join(MANIFEST_FILE);
                    let text = std::fs::read_to_string(&m).map_err(|e| io_err(&m, e))?;
                    manifest = serde_json::from_str(&text).ok();
                    export_dir = Some(dir.to_path_buf());
                }
            }
        }
        let index = DumpIndex::open(&files)?;
        // sand's dump of a world with polygons names each atom's `sides` (0 for a disc); the
        // outlines are beside it.
        let mut outlines = Vec::new();
        if let Some(f) = index
            .frames
            .iter()
            .find(|f| f.columns.iter().any(|c| c == "sides"))
        {
            let shapes = f.path.with_file_name(SHAPES_FILE);
            if !shapes.is_file() {
                return Err(ReplayError::Mismatch(format!(
                    "{}: timestep {}: the dump holds polygons (a `sides` column) but {} is \
                     not beside it: the outlines `sand run --format lammps` writes",
                    f.path.display(),
                    f.step,
                    shapes.display()
                )));
            }
            outlines = read_shapes(&shapes)?;
        }
        // A LAMMPS body run: the outlines from the export's data file, when it is there (a
        // scene given later brings its own).
        if let (true, Some(m), Some(dir)) = (outlines.is_empty(), &manifest, &export_dir)
            && m.polygons > 0
            && dir.join(DATA_FILE).is_file()
        {
            let unit = m.length_unit.unwrap_or(crate::io::lammps_body::LENGTH_UNIT);
            outlines = read_bodies(&dir.join(DATA_FILE), m, unit)?;
        }
        let mut r = Self {
            index,
            manifest,
            scene: None,
            densities: Vec::new(),
            outlines,
            q0: Vec::new(),
        };
        r.read_q0()?;
        if let Some(s) = scene {
            r.set_scene(s)?;
        }
        Ok(r)
    }

    /// The polygons' quaternions in the first frame of a LAMMPS body run, the reference of
    /// their rotations (nothing to do for other dumps, or without outlines).
    fn read_q0(&mut self) -> Result<(), ReplayError> {
        self.q0.clear();
        if self.outlines.is_empty() || self.manifest.as_ref().is_none_or(|m| m.polygons == 0) {
            return Ok(());
        }
        let f0 = self.index.frame(0)?;
        let q = f0.quat.as_ref().ok_or_else(|| {
            ReplayError::Mismatch(
                "a LAMMPS body dump without quaternions (c_quat[1..4]): the polygons' angles \
                 cannot be read"
                    .into(),
            )
        })?;
        self.q0 = self
            .outlines
            .iter()
            .map(|o| {
                f0.id
                    .binary_search(&o.id)
                    .map(|i| q[i])
                    .unwrap_or([1.0, 0.0, 0.0, 0.0])
            })
            .collect();
        Ok(())
    }

    /// Sets the scene the run came from (its walls, materials and probes).
    pub fn set_scene(&mut self, scene: Scene) -> Result<(), ReplayError> {
        let index = crate::scene::build::material_indices(&scene);
        crate::scene::validate::validate(&scene)?;
        self.densities = crate::scene::build::discs(&scene, &index).density;
        let has_polygons = !scene.polygons.is_empty()
            || !scene.polygon_generators.is_empty()
            || !scene.voronoi_fills.is_empty();
        if has_polygons {
            // The outlines, inertias and densities of the scene's polygons (the dump's
            // `polygons.csv` has the outlines only).
            let world = build(&scene)?;
            let from_scene = outlines_of(&world);
            if !self.outlines.is_empty() && self.outlines.len() != from_scene.len() {
                return Err(ReplayError::Mismatch(format!(
                    "the dumps hold {} polygons, the scene {}",
                    self.outlines.len(),
                    from_scene.len()
                )));
            }
            self.outlines = from_scene;
            self.read_q0()?;
        }
        self.scene = Some(scene);
        Ok(())
    }

    /// The outline of atom `i` of frame `f` (read with [`Self::frame`]) placed in the world,
    /// counter-clockwise, if the atom is a polygon: its body-frame vertices turned by the
    /// frame's angle and moved to its centroid.
    pub fn outline_at(&self, f: &Frame, i: usize) -> Option<Vec<DVec2>> {
        let o = &self.outlines[self.polygon_of(f.id[i])?];
        let rot = DVec2::from_angle(f.angle.as_ref().map_or(0.0, |a| a[i]));
        Some(
            o.vertices
                .iter()
                .map(|v| f.pos[i] + rot.rotate(*v))
                .collect(),
        )
    }

    /// The polygon index of atom `id`, if it is a polygon.
    pub fn polygon_of(&self, id: u64) -> Option<usize> {
        self.outlines.binary_search_by_key(&id, |o| o.id).ok()
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// True without frames (never, once opened).
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Time of frame `k` on the scene's clock (s): the dump's time from the start of the
    /// LAMMPS run plus the scene's start time; without `ITEM: TIME`, the step times the
    /// manifest's step (or the step number).
    pub fn time(&self, k: usize) -> f64 {
        let f = &self.index.frames[k];
        let (t0, dt) = self
            .manifest
            .as_ref()
            .map_or((0.0, 1.0), |m| (m.start_time, m.dt));
        match f.time {
            Some(t) => t0 + t,
            None => t0 + f.step as f64 * dt,
        }
    }

    /// Reads frame `k`, in SI units: a body export's micrometres made metres, its polygons'
    /// angles from their quaternions and spins from their angular momenta.
    pub fn frame(&self, k: usize) -> Result<Frame, ReplayError> {
        let mut f = self.index.frame(k)?;
        if let Some(u) = self.manifest.as_ref().and_then(|m| m.length_unit) {
            for p in &mut f.pos {
                *p *= u;
            }
            for v in &mut f.vel {
                *v *= u;
            }
            if let Some(r) = &mut f.radius {
                for x in r {
                    *x *= u;
                }
            }
            if let (Some(q), Some(l)) = (&f.quat, &f.angmom) {
                let mut angle = vec![0.0; f.len()];
                for i in 0..f.len() {
                    if let Some(p) = self.polygon_of(f.id[i]) {
                        let o = &self.outlines[p];
                        let q0 = self.q0.get(p).copied().unwrap_or([1.0, 0.0, 0.0, 0.0]);
                        angle[i] = o.angle0 + rotation_since(q[i], q0);
                        f.omega[i] = l[i] * u * u / o.inertia;
                    }
                }
                f.angle = Some(angle);
            }
        }
        Ok(f)
    }

    /// Disc index in the scene of atom `id`: atoms are numbered from 1 in the scene's order.
    fn disc_of(id: u64) -> usize {
        id.saturating_sub(1) as usize
    }

    /// Whether an atom of `kind` is a fixed disc.
    fn fixed(&self, kind: u32, disc: usize) -> bool {
        if let Some(m) = &self.manifest {
            return m
                .types
                .iter()
                .find(|t| t.id == kind)
                .is_some_and(|t| t.fixed);
        }
        self.scene
            .as_ref()
            .and_then(|s| s.discs.get(disc))
            .is_some_and(|d| d.fixed)
    }

    /// Summary of a frame read with [`Self::frame`] as frame `k`.
    pub fn summary(&self, k: usize, f: &Frame) -> FrameSummary {
        let (mut kinetic, mut rotational, mut front) = (0.0, 0.0, f64::NEG_INFINITY);
        for i in 0..f.len() {
            let r = f.radius.as_ref().map_or(0.0, |r| r[i]);
            front = front.max(f.pos[i].x + r);
            let disc = Self::disc_of(f.id[i]);
            if self.fixed(f.kind[i], disc) {
                continue;
            }
            let m = match &f.mass {
                Some(m) => m[i],
                None => {
                    self.densities.get(disc).copied().unwrap_or(0.0) * std::f64::consts::PI * r * r
                }
            };
            kinetic += 0.5 * m * f.vel[i].length_squared();
            rotational += 0.25 * m * r * r * f.omega[i] * f.omega[i];
        }
        FrameSummary {
            time: self.time(k),
            discs: f.len(),
            kinetic,
            rotational,
            front,
        }
    }

    /// The scene at frame `k`: the scene's walls, materials, settings and probes, with the
    /// frame's discs (materials, layers and fixed flags from the atom types or the scene's
    /// discs, densities from the frame's masses) at the frame's time.
    pub fn frame_scene(&self, k: usize, f: &Frame) -> Result<Scene, ReplayError> {
        let scene = self.scene.as_ref().ok_or_else(|| {
            ReplayError::Mismatch("a frame becomes a world only with its scene (--scene)".into())
        })?;
        let radius = f.radius.as_ref().ok_or_else(|| {
            ReplayError::Mismatch("the dump has no radius column: dump ... radius".into())
        })?;
        let index = crate::scene::build::material_indices(scene);
        let originals = crate::scene::build::discs(scene, &index);
        let names: Vec<&String> = scene.materials.keys().collect();
        let mut discs = Vec::with_capacity(f.len());
        let mut polygons = Vec::with_capacity(self.outlines.len());
        let materials: Vec<&String> = scene.materials.keys().collect();
        for i in 0..f.len() {
            if let Some(p) = self.polygon_of(f.id[i]) {
                let o = &self.outlines[p];
                let spec = self.polygon_spec(scene, f, i, o, &materials)?;
                polygons.push(spec);
                continue;
            }
            let disc = Self::disc_of(f.id[i]);
            let (material, layer, fixed) = match &self.manifest {
                Some(m) => {
                    let t = m.types.iter().find(|t| t.id == f.kind[i]).ok_or_else(|| {
                        ReplayError::Mismatch(format!(
                            "atom type {} not in the manifest",
                            f.kind[i]
                        ))
                    })?;
                    if t.wall {
                        continue;
                    }
                    (t.material.clone(), t.layer, t.fixed)
                }
                None => {
                    if disc >= originals.len() {
                        return Err(ReplayError::Mismatch(format!(
                            "atom {} beyond the scene's {} discs",
                            f.id[i],
                            originals.len()
                        )));
                    }
                    (
                        names[originals.material[disc] as usize].clone(),
                        originals.layer[disc],
                        originals.is_fixed(disc),
                    )
                }
            };
            let r = radius[i];
            let density = match &f.mass {
                Some(m) => m[i] / (std::f64::consts::PI * r * r),
                None => self.densities.get(disc).copied().ok_or_else(|| {
                    ReplayError::Mismatch(format!("atom {} has no mass and no disc", f.id[i]))
                })?,
            };
            let mut d = DiscSpec::new(f.pos[i], r, &material);
            d.density = Some(density);
            d.vel = if fixed { DVec2::ZERO } else { f.vel[i] };
            d.omega = if fixed { 0.0 } else { f.omega[i] };
            d.fixed = fixed;
            d.layer = layer;
            discs.push(d);
        }
        let mut s = scene.clone();
        s.discs = discs;
        s.generators.clear();
        if !self.outlines.is_empty() {
            s.polygons = polygons;
            s.polygon_generators.clear();
            s.voronoi_fills.clear();
        }
        // A state: no initial-overlap check (a flowing frame overlaps), walls at its time.
        s.state = Some(StateSpec {
            time: self.time(k),
            step: f.step,
            contacts: Vec::new(),
            wall_contacts: Vec::new(),
            ..StateSpec::default()
        });
        Ok(s)
    }

    /// Polygon atom `i` of frame `f` as a scene polygon of outline `o`: material, layer and
    /// fixed flag from the atom type (an export) or the scene's polygon.
    fn polygon_spec(
        &self,
        scene: &Scene,
        f: &Frame,
        i: usize,
        o: &Outline,
        materials: &[&String],
    ) -> Result<PolygonSpec, ReplayError> {
        let k = self.polygon_of(f.id[i]).unwrap_or(0);
        let angle = f.angle.as_ref().map_or(0.0, |a| a[i]);
        let (material, layer, fixed) = match &self.manifest {
            Some(m) if m.polygons > 0 => {
                let t = m.types.iter().find(|t| t.id == f.kind[i]).ok_or_else(|| {
                    ReplayError::Mismatch(format!("atom type {} not in the manifest", f.kind[i]))
                })?;
                (t.material.clone(), t.layer, t.fixed)
            }
            _ => {
                let spec = scene.polygons.get(k);
                let name = materials
                    .get(o.material as usize)
                    .map(|s| (*s).clone())
                    .ok_or_else(|| {
                        ReplayError::Mismatch(format!(
                            "polygon {k}: material {} not in the scene",
                            o.material
                        ))
                    })?;
                (
                    name,
                    spec.map_or(0, |s| s.layer),
                    spec.is_some_and(|s| s.fixed),
                )
            }
        };
        let density = match (&f.mass, o.density > 0.0) {
            (_, true) => o.density,
            (Some(m), false) => m[i] / crate::sim::polygon::shape::properties(&o.vertices).0,
            (None, false) => {
                return Err(ReplayError::Mismatch(format!(
                    "polygon atom {} has no mass and no scene polygon",
                    f.id[i]
                )));
            }
        };
        Ok(PolygonSpec {
            vertices: o.vertices.clone(),
            material,
            density: Some(density),
            rounding: Some(o.rounding),
            pos: Some(f.pos[i]),
            angle,
            vel: if fixed { DVec2::ZERO } else { f.vel[i] },
            omega: if fixed { 0.0 } else { f.omega[i] },
            fixed,
            layer,
            force: None,
            torque: None,
        })
    }

    /// Frame `k` as a world (see the module's documentation).
    pub fn world(&self, k: usize) -> Result<World, ReplayError> {
        let f = self.frame(k)?;
        Ok(build(&self.frame_scene(k, &f)?)?)
    }

    /// The scene's probes sampled on every frame. A wall's impulse is the sum of its force at
    /// each frame times the time to the next (the rectangle rule on the frames: the bounces
    /// between frames are not seen).
    pub fn probes(&self) -> Result<Option<(Recorder, Vec<String>)>, ReplayError> {
        let Some(scene) = &self.scene else {
            return Ok(None);
        };
        if scene.probes.is_empty() {
            return Ok(None);
        }
        let mut rec: Option<Recorder> = None;
        for k in 0..self.len() {
            let w = self.world(k)?;
            let r = match &mut rec {
                Some(r) => r,
                None => rec.insert(Recorder::new(crate::scene::probes::probes_of(
                    &self.frame_scene(k, &self.frame(k)?)?,
                    w.discs().len(),
                    Some(w.polygons().len()),
                )?)),
            };
            r.sample(&w);
            if k + 1 < self.len() {
                let steps = ((self.time(k + 1) - self.time(k)) / w.settings().dt).round() as u64;
                for _ in 0..steps {
                    r.after_step(&w);
                }
            }
        }
        let names = scene.probes.iter().map(|p| p.name().to_string()).collect();
        Ok(rec.map(|r| (r, names)))
    }

    /// Writes every frame into `dir` in `format` (as `sand run --out` does), and the probes'
    /// series beside them; returns the number of frames written.
    pub fn export(
        &self,
        dir: &Path,
        format: FrameFormat,
        contacts: bool,
    ) -> Result<usize, ReplayError> {
        let mut frames = Frames::new(dir, format, contacts).map_err(|e| io_err(dir, e))?;
        for k in 0..self.len() {
            let w = self.world(k)?;
            frames.write(&w).map_err(|e| io_err(dir, e))?;
        }
        if let Some((rec, names)) = self.probes()? {
            crate::io::series::write_all(&rec, &names, dir).map_err(|e| io_err(dir, e))?;
        }
        Ok(frames.count())
    }
}
