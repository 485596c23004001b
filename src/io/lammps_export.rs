//! A scene as a LAMMPS run: a data file (`data.sand`) and an input deck (`in.sand`) that run
//! the same discs, law and walls with LAMMPS's GRANULAR package, on one core or on MPI
//! (`mpirun -np N lmp -in in.sand`), and dump frames that `sand import` replays.
//!
//! What is matched, and how (docs/scale-out.md says why each choice):
//!
//! - **Discs** are `atom_style sphere` atoms in `dimension 2` with `fix enforce2d`. LAMMPS gives
//!   a 2D atom a sphere's mass `4/3 pi r^3 rho`: each atom's density is set to
//!   `3 rho_disc / (4 r)`, so that its mass is the disc's `rho pi r^2`. Its inertia stays a
//!   sphere's, `2/5 m r^2` against the disc's `1/2 m r^2`: LAMMPS spins a disc up 1.25 times
//!   faster under the same torque (a disc rolling down a slope accelerates at `5/7 g sin` in
//!   LAMMPS, `2/3 g sin` in sand, 7% more) and its rotational energy is 0.8 of sand's at the
//!   same spin. Nothing can be set in a data file to change it.
//! - **The law** is `pair_style granular` with one `pair_coeff` per pair of atom types:
//!   `hooke` with sand's `kn`, `tangential linear_history` with `kt`, no tangential dashpot and
//!   `mu`, `rolling sds` with sand's rolling stiffness (`kt r*^2` as a moment, i.e. `kt` as
//!   LAMMPS's force-per-length) and `mu_roll` where the pair has rolling resistance, and
//!   `limit_damping` where sand clamps the normal force at zero. The dashpot: sand's is
//!   `2 zeta sqrt(kn m*)`, with `zeta` set from the pair's restitution; LAMMPS's `damping
//!   tsuji` is `alpha(e) sqrt(kn m*)`, with `alpha` a polynomial of the coefficient it is
//!   given, so the coefficient written is the one whose `alpha` is `2 zeta`
//!   ([`tsuji_coefficient`]): the same dashpot for every pair of masses.
//! - **Walls**: an axis-aligned plane is `fix wall/gran` (`xplane`/`yplane`), another plane a
//!   `region plane`; a segment is a `region block` of zero thickness (`side out`, rotated to the
//!   segment's angle), whose surface is the segment with its two round ends, as sand's; these
//!   regions are walls by `fix wall/gran/region`, one fix per wall and disc material (a wall
//!   fix has one set of coefficients). Polylines, splines (their sand segments) and arcs, for
//!   which no region fits without adding a contact at every joint, are chains of frozen wall
//!   atoms (`fix freeze`, which also gives the contact the disc's own mass as `m*`, as a wall
//!   does in sand): atoms of radius `rw` a quarter of the smallest disc radius, their centres
//!   on the wall `rw` apart. Timed walls are run segments that add (`fix`, or `read_data add
//!   append` of the wall's atoms) and remove (`unfix`, `delete_atoms`) them; moving walls move
//!   their region (`move`, `rotate` by variables of the time) or their atoms (`fix move
//!   variable`).
//! - What has no counterpart is listed in [`Export::not_exported`], in the deck's comments and
//!   on the terminal by `sand export`.

use crate::scene::{Scene, SceneError, WallKind};
use crate::sim::particles::material::NormalModel;
use crate::sim::walls::{Motion, PrimShape, Shape};
use crate::sim::{ContactParams, World};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Wall atoms' radius as a fraction of the smallest disc radius.
pub const WALL_ATOM_FRACTION: f64 = 0.25;

/// Wall atoms' spacing along the wall, as a fraction of their radius: neighbours overlap by
/// half a radius, so that no disc finds a gap, and the bump a disc of radius `r` feels along
/// the chain is `(r + rw) - sqrt((r + rw)^2 - s^2 / 4)`, `s^2 / (8 (r + rw))` (0.006 r for the
/// smallest disc).
pub const WALL_ATOM_SPACING: f64 = 1.0;

/// File names in the export folder.
pub const DATA_FILE: &str = "data.sand";
/// The input deck.
pub const DECK_FILE: &str = "in.sand";
/// The dump LAMMPS writes.
pub const DUMP_FILE: &str = "dump.sand";
/// What `sand import` reads beside the dump: the atom types and the run's constants.
pub const MANIFEST_FILE: &str = "sand_export.json";
/// The scene exported, beside the deck: `sand import DIR` finds its walls and probes there.
pub const SCENE_FILE: &str = "scene.json";

/// What the export is asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// Simulated time to run (s), from the scene's time.
    pub duration_s: f64,
    /// A frame every this many steps (and at the start).
    pub dump_every: u64,
}

/// One atom type of the export.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AtomType {
    /// LAMMPS type number (from 1).
    pub id: u32,
    /// Material name.
    pub material: String,
    /// Layer tag of the discs of this type (0 for wall atoms).
    pub layer: u32,
    /// Fixed discs (frozen atoms).
    pub fixed: bool,
    /// Wall atoms (not discs).
    pub wall: bool,
}

/// What `sand import` needs to read the dumps back as the scene's discs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Discs of the scene: atoms 1 to `discs`, disc `k` is atom `k + 1`.
    pub discs: usize,
    /// Wall atoms (ids after the discs; not in the dumps).
    pub wall_atoms: usize,
    /// Atom types.
    pub types: Vec<AtomType>,
    /// Time step (s).
    pub dt: f64,
    /// Steps between frames.
    pub dump_every: u64,
    /// Scene time at LAMMPS's step 0 (s): LAMMPS's dumped time starts at 0.
    pub start_time: f64,
    /// Steps of the run.
    pub steps: u64,
    /// The dump file the deck writes.
    pub dump: String,
    /// What was not exported.
    pub not_exported: Vec<String>,
    /// What was exported but behaves differently in LAMMPS.
    #[serde(default)]
    pub differences: Vec<String>,
    /// Polygons of the scene (bodies after the discs: polygon `k` is atom `discs + k + 1`);
    /// 0 for a disc export.
    #[serde(default)]
    pub polygons: usize,
    /// The deck's length unit in metres when it is not the metre (the body export's
    /// micrometre, [`super::lammps_body::LENGTH_UNIT`]): the dump's positions and velocities
    /// are in it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_unit: Option<f64>,
}

/// The run's clock: the step, the scene time LAMMPS's step 0 is, the steps the deck runs and
/// the dump's period, from the world and the options (one rule for both exports).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Time step (s).
    pub dt: f64,
    /// Scene time at LAMMPS's step 0 (s).
    pub t0: f64,
    /// Steps of the run: the duration in whole steps.
    pub steps: u64,
    /// Steps between frames (at least 1).
    pub every: u64,
}

impl Clock {
    /// The clock of `world` run for `opts`.
    pub fn of(world: &World, opts: &ExportOptions) -> Self {
        let dt = world.settings().dt;
        Self {
            dt,
            t0: world.time(),
            steps: (opts.duration_s / dt).round().max(0.0) as u64,
            every: opts.dump_every.max(1),
        }
    }
}

impl Manifest {
    /// The manifest of an export of `world` on `clock`: its discs (atoms 1 to `discs`) and
    /// polygons (the bodies after them), `wall_atoms` after those, the atom types, what was not
    /// exported and what differs, and the deck's length unit when it is not the metre.
    pub fn new(
        world: &World,
        clock: Clock,
        types: Vec<AtomType>,
        wall_atoms: usize,
        not_exported: Vec<String>,
        differences: Vec<String>,
        length_unit: Option<f64>,
    ) -> Self {
        Self {
            discs: world.discs().len(),
            wall_atoms,
            types,
            dt: clock.dt,
            dump_every: clock.every,
            start_time: clock.t0,
            steps: clock.steps,
            dump: DUMP_FILE.into(),
            not_exported,
            differences,
            polygons: world.polygons().len(),
            length_unit,
        }
    }
}

/// A scene made into LAMMPS input.
#[derive(Clone, Debug)]
pub struct Export {
    /// The data file.
    pub data: String,
    /// The input deck.
    pub deck: String,
    /// Data files of walls that appear later (`read_data ... add append`), by file name.
    pub late: Vec<(String, String)>,
    /// The manifest.
    pub manifest: Manifest,
    /// The scene, as JSON.
    pub scene: String,
}

impl Export {
    /// What was not exported (also in the deck's comments).
    pub fn not_exported(&self) -> &[String] {
        &self.manifest.not_exported
    }

    /// What was exported but differs in LAMMPS (also in the deck's comments).
    pub fn differences(&self) -> &[String] {
        &self.manifest.differences
    }

    /// Writes the files into `dir` (created if missing).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join(DATA_FILE), &self.data)?;
        std::fs::write(dir.join(DECK_FILE), &self.deck)?;
        for (name, text) in &self.late {
            std::fs::write(dir.join(name), text)?;
        }
        std::fs::write(dir.join(SCENE_FILE), &self.scene)?;
        let json = serde_json::to_string_pretty(&self.manifest).expect("a manifest serialises");
        std::fs::write(dir.join(MANIFEST_FILE), json)
    }
}

/// The damping coefficient of LAMMPS's `damping tsuji` for a given `e`:
/// `alpha = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4 - 18.022 e^5 + 4.8218 e^6`
/// (Tsuji et al. 1992, as pair_granular.cpp computes it), the dashpot being
/// `alpha sqrt(kn m*)`.
pub fn tsuji_alpha(e: f64) -> f64 {
    let c = [1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218];
    c.iter().rev().fold(0.0, |acc, k| acc * e + k)
}

/// The coefficient to give `damping tsuji` so that its dashpot is sand's `2 zeta sqrt(kn m*)`:
/// `alpha(e) = 2 zeta`, by bisection (alpha falls from 1.2728 at 0 to 3e-4 at 1). `None` when
/// `2 zeta` is beyond `alpha(0)` (sand's damping ratio above 0.636, restitutions below about
/// 0.04 clamped, 0.1 with tension): LAMMPS then gets `alpha(0)`, less damping than sand.
pub fn tsuji_coefficient(zeta: f64) -> Option<f64> {
    let target = 2.0 * zeta;
    if target <= tsuji_alpha(1.0) {
        return Some(1.0);
    }
    if target > tsuji_alpha(0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if tsuji_alpha(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// A number as LAMMPS reads it, exactly (the shortest form that reads back to the same double).
fn num(x: f64) -> String {
    let s = format!("{x:e}");
    // `{:e}` of an integer-valued double is `1e5`: LAMMPS reads it.
    s
}

/// A number inside a LAMMPS formula: in parentheses, so that a negative one after an
/// operator reads.
fn fnum(x: f64) -> String {
    format!("({})", num(x))
}

/// `0.5 (x + |x|)`: LAMMPS's formulas have no `max` of two numbers.
fn pos_part(x: &str) -> String {
    format!("0.5*(({x})+abs({x}))")
}

/// The law of a pair, as `pair_coeff` and `fix wall/gran granular` take it; records an
/// approximation in `notes`.
fn law(p: &ContactParams, model: NormalModel, what: &str, notes: &mut Vec<String>) -> String {
    let e = tsuji_coefficient(p.zeta).unwrap_or_else(|| {
        notes.push(format!(
            "{what}: sand's damping ratio {:.3} is beyond LAMMPS's damping tsuji (0.636 at \
             most): exported with 0.636, less dissipative",
            p.zeta
        ));
        0.0
    });
    let mut s = format!(
        "hooke {} {} tangential linear_history {} 0 {}",
        num(p.kn),
        num(e),
        num(p.kt),
        num(p.mu)
    );
    if p.mu_roll > 0.0 {
        let _ = write!(s, " rolling sds {} 0 {}", num(p.kt), num(p.mu_roll));
    }
    s.push_str(" damping tsuji");
    if model == NormalModel::Clamped {
        s.push_str(" limit_damping");
    }
    s
}

/// Scene time `x` in LAMMPS's clock: `time` in a LAMMPS formula is the time since step 0.
fn clock(t0: f64) -> String {
    if t0 == 0.0 {
        "time".into()
    } else {
        format!("(time+{})", fnum(t0))
    }
}

/// Variables for the motion of wall `k`: returns the names of the elapsed-motion variable
/// `s` (seconds of motion done) and writes their definitions.
fn motion_vars(deck: &mut String, k: usize, m: &Motion, t0: f64) -> String {
    let u = pos_part(&format!("{}-{}", clock(t0), fnum(m.from)));
    let _ = writeln!(deck, "variable wall{k}_u equal {u}");
    if m.until.is_finite() {
        let d = fnum((m.until - m.from).max(0.0));
        let _ = writeln!(
            deck,
            "variable wall{k}_s equal 0.5*(v_wall{k}_u+{d}-abs(v_wall{k}_u-{d}))"
        );
    } else {
        let _ = writeln!(deck, "variable wall{k}_s equal v_wall{k}_u");
    }
    format!("v_wall{k}_s")
}

/// How a wall goes to LAMMPS.
enum WallOut {
    /// `fix wall/gran` with this plane argument (`yplane 0 NULL`).
    Plane(String),
    /// `fix wall/gran/region` on this region.
    Region(String),
    /// A chain of frozen atoms: first and one past the last index into the wall atoms.
    Atoms(usize, usize),
}

/// What makes the discs of one atom type: material, layer and whether they are fixed (ordered
/// in that order, which numbers the types).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct DiscType {
    material: u16,
    layer: u32,
    fixed: bool,
}

impl DiscType {
    fn of(d: &crate::sim::Discs, i: usize) -> Self {
        Self {
            material: d.material[i],
            layer: d.layer[i],
            fixed: d.is_fixed(i),
        }
    }
}

/// A wall atom: position, atom type, wall index and atom id.
type WallAtom = (DVec2, u32, usize, usize);

/// What every section of the deck shares: the run's constants, the atom types and the walls
/// as LAMMPS takes them.
struct Plan<'a> {
    scene: &'a Scene,
    world: &'a World,
    dt: f64,
    /// Scene time at LAMMPS's step 0 (s).
    t0: f64,
    steps: u64,
    /// Steps between frames.
    every: u64,
    model: NormalModel,
    /// Atom types: the discs' (numbered by `disc_types`), then one per wall material.
    types: Vec<AtomType>,
    disc_types: BTreeMap<DiscType, u32>,
    /// Per wall: true when it is a chain of atoms.
    atom_walls: Vec<bool>,
    /// Smallest disc radius (m), 1 mm without discs.
    r_min: f64,
    /// Wall atoms' radius (m).
    rw: f64,
    /// Wall atoms' spacing along the wall (m).
    spacing: f64,
    /// All wall atoms, ids after the discs, present at the start or not.
    wall_atoms: Vec<WallAtom>,
    /// Per wall: how it goes to LAMMPS.
    outs: Vec<WallOut>,
    /// Materials of the moving discs, each with a group `mat{m}` and its own wall fixes.
    mobile_materials: Vec<usize>,
}

/// Builds the export of `scene`; `world` is the scene built (`scene::build`). A world with
/// polygons is written as LAMMPS bodies ([`super::lammps_body`]: `atom_style body
/// rounded/polygon`, its discs one-vertex bodies).
///
/// The deck is written top to bottom in LAMMPS's order, one step per section; the comments at
/// its head (what is not exported, what differs) are inserted last, once every section has
/// said its differences.
pub fn export(scene: &Scene, world: &World, opts: &ExportOptions) -> Result<Export, SceneError> {
    if !world.polygons().is_empty() {
        return super::lammps_body::export(scene, world, opts);
    }
    let plan = Plan::new(scene, world, opts);
    let mut notes = Vec::new();
    let mut deck = String::new();
    let head_at = plan.header(&mut deck);
    plan.pair_coeffs(&mut deck, &mut notes);
    plan.groups(&mut deck);
    plan.integration(&mut deck);
    plan.regions(&mut deck);
    plan.wall_law_notes(&mut notes);
    let late = plan.run(&mut deck);
    let not_exported = plan.not_exported();
    plan.differences(&mut notes);
    // Several atom types share a material pair: each difference is said once.
    let mut seen = std::collections::BTreeSet::new();
    notes.retain(|n| seen.insert(n.clone()));
    let mut head = String::new();
    for n in &not_exported {
        let _ = writeln!(head, "# NOT EXPORTED: {n}");
    }
    for n in &notes {
        let _ = writeln!(head, "# DIFFERS: {n}");
    }
    deck.insert_str(head_at, &head);
    let data = plan.start_data();
    let Plan {
        world,
        dt,
        t0,
        steps,
        every,
        types,
        wall_atoms,
        ..
    } = plan;
    Ok(Export {
        data,
        deck,
        late,
        manifest: Manifest::new(
            world,
            Clock {
                dt,
                t0,
                steps,
                every,
            },
            types,
            wall_atoms.len(),
            not_exported,
            notes,
            None,
        ),
        scene: scene.to_json(),
    })
}

impl<'a> Plan<'a> {
    /// The atom types, the wall atoms and how each wall goes.
    fn new(scene: &'a Scene, world: &'a World, opts: &ExportOptions) -> Self {
        let d = world.discs();
        let clock = Clock::of(world, opts);
        let atom_walls: Vec<bool> = world
            .walls()
            .iter()
            .map(|w| matches!(w.shape, Shape::Polyline { .. } | Shape::Arc { .. }))
            .collect();
        let (types, disc_types, wall_types) = atom_types(world, &atom_walls);
        let r_min = (0..d.len())
            .map(|i| d.radius[i])
            .fold(f64::INFINITY, f64::min);
        let r_min = if r_min.is_finite() { r_min } else { 1e-3 };
        let rw = WALL_ATOM_FRACTION * r_min;
        let spacing = WALL_ATOM_SPACING * rw;
        let mut wall_atoms = Vec::new();
        let mut outs = Vec::with_capacity(world.walls().len());
        for (w, wall) in world.walls().iter().enumerate() {
            if atom_walls[w] {
                let start = wall_atoms.len();
                let ty = wall_types[&wall.material];
                atom_chain(&mut wall_atoms, &wall.shape, w, ty, spacing, d.len());
                outs.push(WallOut::Atoms(start, wall_atoms.len()));
            } else {
                outs.push(wall_out(&wall.shape, wall.motion.is_none()));
            }
        }
        let mut mobile_materials: Vec<usize> = types
            .iter()
            .filter(|t| !t.wall && !t.fixed)
            .map(|t| material_of(world, t))
            .collect();
        mobile_materials.dedup();
        mobile_materials.sort_unstable();
        mobile_materials.dedup();
        Self {
            scene,
            world,
            dt: clock.dt,
            t0: clock.t0,
            steps: clock.steps,
            every: clock.every,
            model: world.settings().model,
            types,
            disc_types,
            atom_walls,
            r_min,
            rw,
            spacing,
            wall_atoms,
            outs,
            mobile_materials,
        }
    }

    /// The material index of an atom type.
    fn mat_of(&self, t: &AtomType) -> usize {
        material_of(self.world, t)
    }

    /// The deck's opening comments and settings, to the pair style; returns where the head
    /// comments (what is not exported, what differs) go.
    fn header(&self, deck: &mut String) -> usize {
        let _ = writeln!(
            deck,
            "# sand export: {} discs, {} walls ({} wall atoms), {} steps of {} s from t = {} s",
            self.world.discs().len(),
            self.world.walls().len(),
            self.wall_atoms.len(),
            self.steps,
            num(self.dt),
            num(self.t0)
        );
        deck.push_str(
            "# Run: lmp -in in.sand    or on N ranks: mpirun -np N lmp -in in.sand\n\
             # Frames: dump.sand every K steps (LAMMPS text dump, time first); `sand import DIR`\n\
             # replays them. See docs/scale-out.md for what differs from sand and why.\n",
        );
        let head_at = deck.len();
        deck.push_str(
            "dimension 2\nunits si\natom_style sphere\nboundary m m p\nnewton off\n\
             comm_modify vel yes\n",
        );
        let _ = writeln!(deck, "read_data {DATA_FILE}");
        // On MPI, the cuts between ranks put as many atoms on each (a scene's discs seldom fill
        // its box evenly); nothing on one rank.
        deck.push_str("balance 1.1 shift xy 20 1.05\n");
        deck.push_str("pair_style granular\n");
        head_at
    }

    /// One `pair_coeff` per pair of atom types; the pairs' differences go to `notes`.
    fn pair_coeffs(&self, deck: &mut String, notes: &mut Vec<String>) {
        let types = &self.types;
        for a in types {
            for b in types.iter().filter(|b| b.id >= a.id) {
                let p = self.world.pairs().get(self.mat_of(a), self.mat_of(b));
                let law = if a.wall && b.wall {
                    // Frozen atoms never meet (excluded below), but every pair needs
                    // coefficients.
                    law(p, self.model, "", &mut Vec::new())
                } else {
                    let what = format!("materials {} and {}", a.material, b.material);
                    law(p, self.model, &what, notes)
                };
                let _ = writeln!(deck, "pair_coeff {} {} {law}", a.id, b.id);
            }
        }
    }

    /// Groups: the discs, the moving ones, those of each material, the frozen atoms, and the
    /// atoms of each wall present at the start.
    fn groups(&self, deck: &mut String) {
        let ids = |f: &dyn Fn(&AtomType) -> bool| -> Vec<String> {
            self.types
                .iter()
                .filter(|t| f(t))
                .map(|t| t.id.to_string())
                .collect()
        };
        let line_group = |deck: &mut String, name: &str, ids: Vec<String>| {
            if ids.is_empty() {
                let _ = writeln!(deck, "group {name} empty");
            } else {
                let _ = writeln!(deck, "group {name} type {}", ids.join(" "));
            }
        };
        line_group(deck, "discs", ids(&|t| !t.wall));
        line_group(deck, "mobile", ids(&|t| !t.wall && !t.fixed));
        line_group(deck, "frozen", ids(&|t| t.fixed));
        for &m in &self.mobile_materials {
            let name = format!("mat{m}");
            line_group(
                deck,
                &name,
                ids(&|t| !t.wall && !t.fixed && self.mat_of(t) == m),
            );
            let _ = writeln!(
                deck,
                "# group mat{m}: material {}",
                self.world.materials()[m].name
            );
        }
        let n = self.world.discs().len();
        for (w, o) in self.outs.iter().enumerate() {
            if let WallOut::Atoms(a, b) = o
                && b > a
                && self.world.walls()[w].is_present(self.t0)
            {
                let _ = writeln!(deck, "group wall{w} id {}:{}", n + a + 1, n + b);
            }
        }
    }

    /// The neighbour list, the time step and the fixes that move the discs.
    fn integration(&self, deck: &mut String) {
        let settings = self.world.settings();
        let skin = if settings.skin > 0.0 {
            settings.skin
        } else {
            0.2 * self.r_min
        };
        let _ = writeln!(deck, "neighbor {} bin", num(skin));
        deck.push_str("neigh_modify delay 0 every 1 check yes exclude group frozen frozen\n");
        let _ = writeln!(deck, "timestep {}", num(self.dt));
        deck.push_str("fix freeze frozen freeze\nfix integrate mobile nve/sphere\n");
        let g = settings.gravity;
        if g != DVec2::ZERO {
            let _ = writeln!(
                deck,
                "fix gravity mobile gravity {} vector {} {} 0",
                num(g.length()),
                num(g.x / g.length()),
                num(g.y / g.length())
            );
        }
        deck.push_str("fix flat all enforce2d\n");
    }

    /// The regions of the region walls and their motions' variables, defined once. A moving
    /// plane is a region; a wall of atoms moves by `fix move` when it is added.
    fn regions(&self, deck: &mut String) {
        for (w, o) in self.outs.iter().enumerate() {
            if let WallOut::Region(spec) = o {
                self.region(deck, w, spec);
            }
        }
    }

    /// The region of wall `w`, from its `spec` at rest.
    fn region(&self, deck: &mut String, w: usize, spec: &str) {
        let wall = &self.world.walls()[w];
        let mut spec = spec.to_owned();
        let angle0 = match &wall.shape {
            Shape::Segment { a, b } => (*b - *a).to_angle(),
            _ => 0.0,
        };
        let centre = match &wall.shape {
            Shape::Segment { a, b } => 0.5 * (*a + *b),
            _ => DVec2::ZERO,
        };
        match &wall.motion {
            None => {
                // An axis-aligned segment is a static block of zero width (a rotated region is
                // transformed for every atom at every step).
                if let Shape::Segment { a, b } = &wall.shape
                    && a.x == b.x
                {
                    spec = block(a.x, a.x, a.y.min(b.y), a.y.max(b.y));
                } else if let Shape::Segment { a, b } = &wall.shape
                    && a.y == b.y
                {
                    spec = block(a.x.min(b.x), a.x.max(b.x), a.y, a.y);
                } else if angle0 != 0.0 {
                    let _ = writeln!(deck, "variable wall{w}_angle equal {}", num(angle0));
                    let _ = write!(
                        spec,
                        " rotate v_wall{w}_angle {} {} 0 0 0 1",
                        num(centre.x),
                        num(centre.y)
                    );
                }
            }
            Some(m) => {
                motion_vars(deck, w, m, self.t0);
                // LAMMPS rotates a region about a fixed point, then moves it: the block is laid
                // along x where the rotation by the segment's angle about the pivot takes it
                // onto the segment.
                let laid = m.pivot + DVec2::from_angle(-angle0).rotate(centre - m.pivot);
                if let Shape::Segment { a, b } = &wall.shape {
                    let half = 0.5 * a.distance(*b);
                    spec = block(laid.x - half, laid.x + half, laid.y, laid.y);
                }
                let _ = writeln!(
                    deck,
                    "variable wall{w}_angle equal {}+{}*v_wall{w}_s",
                    fnum(angle0),
                    fnum(m.omega)
                );
                let _ = writeln!(
                    deck,
                    "variable wall{w}_dx equal {}*v_wall{w}_s",
                    fnum(m.velocity.x)
                );
                let _ = writeln!(
                    deck,
                    "variable wall{w}_dy equal {}*v_wall{w}_s",
                    fnum(m.velocity.y)
                );
                let _ = write!(
                    spec,
                    " move v_wall{w}_dx v_wall{w}_dy NULL rotate v_wall{w}_angle {} {} 0 0 0 1",
                    num(m.pivot.x),
                    num(m.pivot.y)
                );
            }
        }
        let _ = writeln!(deck, "region wall{w} {spec}");
    }

    /// A wall fix's law, like a pair's, may be beyond damping tsuji: said once per pair of a
    /// mobile material and a wall material.
    fn wall_law_notes(&self, notes: &mut Vec<String>) {
        let world = self.world;
        let mut wall_pairs: Vec<(usize, u16)> = Vec::new();
        for wall in world.walls() {
            for &m in &self.mobile_materials {
                if !wall_pairs.contains(&(m, wall.material)) {
                    wall_pairs.push((m, wall.material));
                    let p = world.pairs().get(m, wall.material as usize);
                    let what = format!(
                        "material {} against walls of {}",
                        world.materials()[m].name,
                        world.materials()[wall.material as usize].name
                    );
                    law(p, self.model, &what, notes);
                }
            }
        }
    }

    /// The wall fixes and atoms present at the start, the dump, then the run in segments
    /// between the steps at which walls appear or go; returns the data files of the walls
    /// of atoms that appear later.
    fn run(&self, deck: &mut String) -> Vec<(String, String)> {
        let world = self.world;
        let (t0, dt, steps) = (self.t0, self.dt, self.steps);
        for w in 0..world.walls().len() {
            let _ = writeln!(deck, "# wall {w}: {}", describe(self.scene, w));
            if world.walls()[w].is_present(t0) {
                self.add_wall(deck, w);
                self.move_wall_atoms(deck, w);
            }
        }
        let every = self.every;
        let _ = writeln!(
            deck,
            "dump frames discs custom {every} {DUMP_FILE} id type x y z vx vy vz radius omegaz mass"
        );
        let _ = writeln!(
            deck,
            "dump_modify frames time yes format float %.10g\nthermo_style custom step time atoms ke cpu\n\
             thermo_modify norm no\nthermo {}",
            every.max(steps / 20).max(1)
        );
        // Steps at which a wall appears or goes: the first step whose time reaches the bound,
        // as sand places walls at each step's time.
        let step_of = |t: f64| ((t - t0) / dt - 1e-9).ceil().max(0.0) as u64;
        let mut events: Vec<(u64, usize, bool)> = Vec::new();
        for (w, wall) in world.walls().iter().enumerate() {
            if wall.from >= wall.until {
                continue; // never present
            }
            let appears = wall.from > t0 && step_of(wall.from) < steps;
            if appears {
                events.push((step_of(wall.from), w, true));
            }
            if (appears || wall.is_present(t0))
                && wall.until.is_finite()
                && step_of(wall.until) < steps
            {
                events.push((step_of(wall.until), w, false));
            }
        }
        // A wall that comes and goes within one step is added before it is removed.
        events.sort_by_key(|e| (e.0, e.1, !e.2));
        let mut late = Vec::new();
        let mut done = 0u64;
        for (at, w, appear) in events {
            if at > done {
                let _ = writeln!(deck, "run {}", at - done);
                done = at;
            }
            if appear {
                let _ = writeln!(deck, "# wall {w} appears at step {at}");
                if let WallOut::Atoms(a, b) = self.outs[w]
                    && b > a
                {
                    let name = format!("wall{w}.data");
                    late.push((
                        name.clone(),
                        data_file(
                            &format!("sand export: the atoms of wall {w}"),
                            &self.wall_atoms[a..b],
                            self.types.len(),
                            self.rw,
                            None,
                        ),
                    ));
                    let _ = writeln!(
                        deck,
                        "read_data {name} add append group wall{w}\ngroup frozen union frozen wall{w}"
                    );
                }
                self.add_wall(deck, w);
                self.move_wall_atoms(deck, w);
            } else {
                let _ = writeln!(deck, "# wall {w} goes at step {at}");
                self.remove_wall(deck, w);
            }
        }
        if steps > done {
            let _ = writeln!(deck, "run {}", steps - done);
        }
        late
    }

    /// The fixes of wall `w` (one per mobile material; none for a wall of atoms, which the
    /// pair style meets).
    fn add_wall(&self, deck: &mut String, w: usize) {
        let (style, arg) = match &self.outs[w] {
            WallOut::Plane(arg) => ("wall/gran", arg.clone()),
            WallOut::Region(_) => ("wall/gran/region", format!("region wall{w}")),
            WallOut::Atoms(..) => return,
        };
        for &m in &self.mobile_materials {
            let p = self
                .world
                .pairs()
                .get(m, self.world.walls()[w].material as usize);
            let _ = writeln!(
                deck,
                "fix wall{w}_m{m} mat{m} {style} granular {} {arg}",
                law(p, self.model, "", &mut Vec::new())
            );
        }
    }

    /// Takes wall `w` away: its fixes, or its atoms and their motion.
    fn remove_wall(&self, deck: &mut String, w: usize) {
        match &self.outs[w] {
            WallOut::Plane(_) | WallOut::Region(_) => {
                for &m in &self.mobile_materials {
                    let _ = writeln!(deck, "unfix wall{w}_m{m}");
                }
            }
            WallOut::Atoms(a, b) if b > a => {
                if self.world.walls()[w].motion.is_some() {
                    let _ = writeln!(deck, "unfix wall{w}_move\nunfix wall{w}_x0");
                }
                let _ = writeln!(deck, "delete_atoms group wall{w} compress no");
            }
            WallOut::Atoms(..) => {}
        }
    }

    /// The `fix move` of a moving wall of atoms: each atom's displacement from where it was
    /// added, and its velocity, as the wall's motion gives them.
    fn move_wall_atoms(&self, deck: &mut String, w: usize) {
        let t0 = self.t0;
        if let (WallOut::Atoms(a, b), Some(m)) = (&self.outs[w], &self.world.walls()[w].motion)
            && b > a
        {
            let s = motion_vars(deck, w, m, t0);
            let (px, py) = (fnum(m.pivot.x), fnum(m.pivot.y));
            let (vx, vy, om) = (fnum(m.velocity.x), fnum(m.velocity.y), fnum(m.omega));
            let _ = writeln!(deck, "fix wall{w}_x0 wall{w} store/state 0 x y");
            let _ = writeln!(deck, "variable wall{w}_c equal cos({om}*{s})");
            let _ = writeln!(deck, "variable wall{w}_n equal sin({om}*{s})");
            let _ = writeln!(
                deck,
                "variable wall{w}_X atom {px}+{vx}*{s}+v_wall{w}_c*(f_wall{w}_x0[1]-{px})-v_wall{w}_n*(f_wall{w}_x0[2]-{py})-f_wall{w}_x0[1]"
            );
            let _ = writeln!(
                deck,
                "variable wall{w}_Y atom {py}+{vy}*{s}+v_wall{w}_n*(f_wall{w}_x0[1]-{px})+v_wall{w}_c*(f_wall{w}_x0[2]-{py})-f_wall{w}_x0[2]"
            );
            let on = if m.until.is_finite() {
                format!(
                    "({}>={})*({}<{})",
                    clock(t0),
                    fnum(m.from),
                    clock(t0),
                    fnum(m.until)
                )
            } else {
                format!("({}>={})", clock(t0), fnum(m.from))
            };
            let _ = writeln!(
                deck,
                "variable wall{w}_VX atom {on}*({vx}-{om}*(y-({py}+{vy}*{s})))"
            );
            let _ = writeln!(
                deck,
                "variable wall{w}_VY atom {on}*({vy}+{om}*(x-({px}+{vx}*{s})))"
            );
            let _ = writeln!(
                deck,
                "fix wall{w}_move wall{w} move variable v_wall{w}_X v_wall{w}_Y NULL v_wall{w}_VX v_wall{w}_VY NULL"
            );
        }
    }

    /// What has no counterpart in LAMMPS.
    fn not_exported(&self) -> Vec<String> {
        let scene = self.scene;
        let mut not_exported = Vec::new();
        if let Some(damping) = &scene.settings.damping {
            not_exported.push(format!(
                "settings.damping ({damping:?}): LAMMPS has no counterpart of sand's damping \
                 schemes in the granular package; the run has the contacts' dashpots only"
            ));
        }
        if let Some(state) = &scene.state
            && (!state.contacts.is_empty() || !state.wall_contacts.is_empty())
        {
            not_exported.push(format!(
                "state.contacts and state.wall_contacts ({} and {}): the tangential and rolling \
                 history of the saved state; LAMMPS starts every contact afresh",
                state.contacts.len(),
                state.wall_contacts.len()
            ));
        }
        for (k, p) in scene.probes.iter().enumerate() {
            let how = match p {
                crate::scene::probes::ProbeSpec::WallForce { .. } => {
                    "LAMMPS has no compute for the force on a wall/gran fix or a group of wall \
                     atoms by wall; `sand import --scene` recomputes it on the frames without \
                     the tangential history"
                }
                _ => "computed on the frames by `sand import --scene`",
            };
            not_exported.push(format!("probes[{k}] ({}): {how}", p.name()));
        }
        if self.world.discs().angle.iter().any(|&a| a != 0.0) {
            not_exported
                .push("discs' angles: no physics for a round disc; LAMMPS starts at 0".into());
        }
        not_exported.extend(
            ["settings.max_overlap, max_step_motion, max_speed: sand's divergence checks"]
                .map(String::from),
        );
        not_exported
    }

    /// What is exported but behaves differently in LAMMPS, beyond the laws' dashpots.
    fn differences(&self, notes: &mut Vec<String>) {
        if self.world.settings().onset {
            notes.push(
                "settings.onset: sand averages the law over a step where a contact starts or \
                 ends; LAMMPS samples it (first order at onset; the difference falls as dt)"
                    .into(),
            );
        }
        for (w, wall) in self.world.walls().iter().enumerate() {
            if self.atom_walls[w]
                && let Some(m) = &wall.motion
                && m.omega != 0.0
            {
                notes.push(format!(
                    "walls[{w}]: the wall atoms of a turning wall translate with it but do not \
                     spin: the surface velocity is off by {} rad/s times the atom radius",
                    num(m.omega)
                ));
            }
        }
        if !self.wall_atoms.is_empty() {
            notes.push(format!(
                "polylines, splines and arcs are chains of frozen atoms of radius {} m, {} m \
                 apart: their surface stands {} m off the line (both sides), with a bump of {} m \
                 for the smallest disc",
                num(self.rw),
                num(self.spacing),
                num(self.rw),
                num(bump(self.r_min, self.rw, self.spacing))
            ));
        }
    }

    /// The data file: the discs, then the wall atoms present at the start. Ids stay those of
    /// the full list: a late wall's atoms are appended after.
    fn start_data(&self) -> String {
        let world = self.world;
        let start_atoms: Vec<WallAtom> = self
            .wall_atoms
            .iter()
            .copied()
            .filter(|a| world.walls()[a.2].is_present(self.t0))
            .collect();
        data_file(
            &format!(
                "sand export: {} discs, {} wall atoms",
                world.discs().len(),
                start_atoms.len()
            ),
            &start_atoms,
            self.types.len(),
            self.rw,
            Some((
                world,
                &self.disc_types,
                &bounds(world, &self.wall_atoms, self.rw),
            )),
        )
    }
}

/// The atom types: one per (material, layer, fixed) of the discs, then one per material of
/// the walls of atoms; with the numbers of the discs' types and of the wall materials' types.
fn atom_types(
    world: &World,
    atom_walls: &[bool],
) -> (Vec<AtomType>, BTreeMap<DiscType, u32>, BTreeMap<u16, u32>) {
    let d = world.discs();
    let mut disc_types: BTreeMap<DiscType, u32> = BTreeMap::new();
    for i in 0..d.len() {
        disc_types.insert(DiscType::of(d, i), 0);
    }
    let mut types = Vec::new();
    for (key, id) in disc_types.iter_mut() {
        *id = types.len() as u32 + 1;
        types.push(AtomType {
            id: *id,
            material: world.materials()[key.material as usize].name.clone(),
            layer: key.layer,
            fixed: key.fixed,
            wall: false,
        });
    }
    let mut wall_types: BTreeMap<u16, u32> = BTreeMap::new();
    for (w, wall) in world.walls().iter().enumerate() {
        if atom_walls[w] {
            wall_types.insert(wall.material, 0);
        }
    }
    for (mat, id) in wall_types.iter_mut() {
        *id = types.len() as u32 + 1;
        types.push(AtomType {
            id: *id,
            material: world.materials()[*mat as usize].name.clone(),
            layer: 0,
            fixed: true,
            wall: true,
        });
    }
    (types, disc_types, wall_types)
}

/// The material index of atom type `t` (by its material's name).
fn material_of(world: &World, t: &AtomType) -> usize {
    world
        .materials()
        .iter()
        .position(|m| m.name == t.material)
        .unwrap_or(0)
}

/// Appends the atoms of wall `w` (of type `ty`) to `atoms`: its primitives in their reference
/// position sampled `spacing` apart, ids after the `n_discs` discs and the atoms before.
/// The pieces of `shape` as points at most `spacing` apart along each piece (segments and
/// arcs; a plane gives its point): what the body export lays its rods between.
pub(super) fn wall_pieces(shape: &Shape, spacing: f64) -> Vec<Vec<DVec2>> {
    reference_prims(shape)
        .iter()
        .map(|p| sample(p, spacing))
        .collect()
}

/// What wall `w` of `scene` is, for the body export's comments: its kind, material and name.
pub(super) fn describe_wall(scene: &Scene, w: usize) -> String {
    let spec = &scene.walls[w];
    let mut s = format!("{:?}, material {}", spec.kind(), spec.material).to_lowercase();
    if let Some(n) = &spec.name {
        let _ = write!(s, ", `{n}`");
    }
    s
}

fn atom_chain(
    atoms: &mut Vec<WallAtom>,
    shape: &Shape,
    w: usize,
    ty: u32,
    spacing: f64,
    n_discs: usize,
) {
    let open_end = match shape {
        Shape::Polyline { closed, .. } => !closed,
        _ => true,
    };
    let sides = reference_prims(shape);
    for (k, side) in sides.iter().enumerate() {
        let pts = sample(side, spacing);
        // A joint's atom is the next side's first: not written twice.
        let last = k + 1 == sides.len();
        let take = if last && open_end {
            pts.len()
        } else {
            pts.len() - 1
        };
        for x in pts.into_iter().take(take) {
            let id = n_discs + atoms.len() + 1;
            atoms.push((x, ty, w, id));
        }
    }
}

/// How a plane or a segment goes: an axis-aligned plane at rest is a `fix wall/gran` plane,
/// any other plane and every segment a region (at rest; `Plan::region` turns and moves it).
fn wall_out(shape: &Shape, at_rest: bool) -> WallOut {
    match shape {
        Shape::Plane { point, normal } => {
            let axis = |c: f64| c.abs() < 1e-12;
            if at_rest && (axis(normal.x) || axis(normal.y)) {
                let (dir, at, up) = if axis(normal.y) {
                    ("xplane", point.x, normal.x > 0.0)
                } else {
                    ("yplane", point.y, normal.y > 0.0)
                };
                WallOut::Plane(if up {
                    format!("{dir} {} NULL", num(at))
                } else {
                    format!("{dir} NULL {}", num(at))
                })
            } else {
                WallOut::Region(format!(
                    "plane {} {} 0 {} {} 0 side in units box",
                    num(point.x),
                    num(point.y),
                    num(normal.x),
                    num(normal.y)
                ))
            }
        }
        Shape::Segment { a, b } => {
            let c = 0.5 * (*a + *b);
            let half = 0.5 * a.distance(*b);
            WallOut::Region(block(c.x - half, c.x + half, c.y, c.y))
        }
        _ => unreachable!("polylines and arcs are atom walls"),
    }
}

/// A region block of zero thickness where `y0 == y1` (or `x0 == x1`): a segment's surface, with
/// its round ends (`side out`).
fn block(x0: f64, x1: f64, y0: f64, y1: f64) -> String {
    format!(
        "block {} {} {} {} INF INF side out units box",
        num(x0),
        num(x1),
        num(y0),
        num(y1)
    )
}

/// The bump a disc of radius `r` feels rolling along a chain of atoms of radius `rw`, `s`
/// apart: its centre's height over an atom less its height over the gap between two.
pub fn bump(r: f64, rw: f64, s: f64) -> f64 {
    let l = r + rw;
    l - (l * l - 0.25 * s * s).max(0.0).sqrt()
}

/// Box bounds: the discs, the wall atoms and the planes' points, with room around them (the
/// boundary is shrink-wrapped with these as its least extent, `boundary m m p`).
fn bounds(world: &World, atoms: &[WallAtom], rw: f64) -> [DVec2; 2] {
    let d = &world.discs();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for i in 0..d.len() {
        lo = lo.min(d.pos[i] - d.radius[i]);
        hi = hi.max(d.pos[i] + d.radius[i]);
    }
    for a in atoms {
        lo = lo.min(a.0 - rw);
        hi = hi.max(a.0 + rw);
    }
    for p in world.prims() {
        for x in p.shape.points(0.0) {
            lo = lo.min(x);
            hi = hi.max(x);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return [DVec2::ZERO, DVec2::ONE];
    }
    let pad = 0.05 * (hi - lo).max_element().max(1e-3);
    [lo - pad, hi + pad]
}

/// What a data file of the discs needs: the world, the atom type of each (material, layer,
/// fixed), the box bounds.
type DiscsData<'a> = (&'a World, &'a BTreeMap<DiscType, u32>, &'a [DVec2; 2]);

/// A data file of the discs (when `discs` is given) and the wall `atoms`, with their ids.
fn data_file(
    title: &str,
    atoms: &[WallAtom],
    n_types: usize,
    rw: f64,
    discs: Option<DiscsData>,
) -> String {
    let n_discs = discs.map_or(0, |(w, ..)| w.discs().len());
    let mut s = String::with_capacity(80 * (n_discs + atoms.len()) + 1024);
    let _ = writeln!(
        s,
        "{title}\n\n{} atoms\n{n_types} atom types\n",
        n_discs + atoms.len()
    );
    if let Some((w, _, b)) = discs {
        let zr = 2.0 * w.discs().max_radius().max(rw).max(1e-6);
        let _ = writeln!(
            s,
            "{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n",
            num(b[0].x),
            num(b[1].x),
            num(b[0].y),
            num(b[1].y),
            num(-zr),
            num(zr)
        );
    }
    if n_discs + atoms.len() == 0 {
        return s;
    }
    s.push_str("Atoms # sphere\n\n");
    if let Some((w, disc_types, _)) = discs {
        let d = &w.discs();
        for i in 0..d.len() {
            let ty = disc_types[&DiscType::of(d, i)];
            // The sphere's mass 4/3 pi r^3 rho' is the disc's rho pi r^2.
            let rho = 0.75 * d.density[i] / d.radius[i];
            let _ = writeln!(
                s,
                "{} {ty} {} {} {} {} 0",
                i + 1,
                num(2.0 * d.radius[i]),
                num(rho),
                num(d.pos[i].x),
                num(d.pos[i].y)
            );
        }
    }
    for (x, ty, _, id) in atoms {
        // Frozen: the density only keeps LAMMPS's checks happy (a frozen atom's mass is not
        // used for m*).
        let _ = writeln!(
            s,
            "{id} {ty} {} 1000 {} {} 0",
            num(2.0 * rw),
            num(x.x),
            num(x.y)
        );
    }
    if let Some((w, ..)) = discs {
        let d = &w.discs();
        s.push_str("\nVelocities\n\n");
        for i in 0..d.len() {
            let _ = writeln!(
                s,
                "{} {} {} 0 0 0 {}",
                i + 1,
                num(d.vel[i].x),
                num(d.vel[i].y),
                num(d.omega[i])
            );
        }
        for (.., id) in atoms {
            let _ = writeln!(s, "{id} 0 0 0 0 0 0");
        }
    }
    s
}

/// The primitives of a wall in its reference position (the start of its motion, where the
/// deck's motion counts from): a polyline's sides, or the arc.
fn reference_prims(shape: &Shape) -> Vec<PrimShape> {
    match shape {
        Shape::Polyline { points, closed } => {
            let n = points.len();
            let m = if *closed { n } else { n - 1 };
            (0..m)
                .map(|s| PrimShape::Segment {
                    a: points[s],
                    b: points[(s + 1) % n],
                })
                .collect()
        }
        Shape::Arc {
            center,
            radius,
            start,
            sweep,
        } => vec![PrimShape::Arc {
            center: *center,
            radius: *radius,
            start: *start,
            sweep: *sweep,
        }],
        Shape::Segment { a, b } => vec![PrimShape::Segment { a: *a, b: *b }],
        Shape::Plane { point, normal } => vec![PrimShape::Plane {
            point: *point,
            normal: *normal,
        }],
    }
}

/// Points `spacing` apart (at most) along a segment or an arc, both ends included.
fn sample(shape: &PrimShape, spacing: f64) -> Vec<DVec2> {
    match *shape {
        PrimShape::Segment { a, b } => {
            let n = (a.distance(b) / spacing).ceil().max(1.0) as usize;
            (0..=n).map(|k| a.lerp(b, k as f64 / n as f64)).collect()
        }
        PrimShape::Arc {
            center,
            radius,
            start,
            sweep,
        } => {
            let n = (radius * sweep / spacing).ceil().max(1.0) as usize;
            (0..=n)
                .map(|k| center + DVec2::from_angle(start + sweep * k as f64 / n as f64) * radius)
                .collect()
        }
        PrimShape::Plane { point, .. } => vec![point],
    }
}

/// A wall for the deck's comments.
fn describe(scene: &Scene, w: usize) -> String {
    let spec = &scene.walls[w];
    let kind = match spec.kind() {
        WallKind::Segment => "segment: region block, wall/gran/region",
        WallKind::Plane => "plane: wall/gran or region plane",
        WallKind::Polyline => "polyline: frozen wall atoms",
        WallKind::Spline => "spline (its segments): frozen wall atoms",
        WallKind::Arc => "arc: frozen wall atoms",
    };
    let mut s = format!("{kind}, material {}", spec.material);
    if let Some(n) = &spec.name {
        let _ = write!(s, ", `{n}`");
    }
    if let Some(f) = spec.from {
        let _ = write!(s, ", from {f} s");
    }
    if let Some(u) = spec.until {
        let _ = write!(s, ", until {u} s");
    }
    if spec.motion.is_some() {
        s.push_str(", moving");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tsuji_coefficient_gives_sands_dashpot() {
        // alpha falls monotonically over [0, 1]: the bisection's premise.
        let mut last = f64::INFINITY;
        for k in 0..=1000 {
            let a = tsuji_alpha(k as f64 / 1000.0);
            assert!(a < last, "alpha not decreasing at {k}");
            last = a;
        }
        for zeta in [0.01, 0.1, 0.2154, 0.4, 0.6] {
            let e = tsuji_coefficient(zeta).unwrap();
            assert!((tsuji_alpha(e) - 2.0 * zeta).abs() < 1e-12, "zeta {zeta}");
        }
        assert_eq!(tsuji_coefficient(0.7), None);
    }

    /// Both exports (discs; with polygons, the bodies) make their manifests by one rule: for
    /// the same clock (a saved state at t = 0.25 s, dt 1e-6 s, 0.0033 s of run, a frame every
    /// 700 steps) the same `dt`, start time, steps and period, the counts of what each holds,
    /// the deck's unit, and a manifest that reads back as written.
    #[test]
    fn both_exports_make_their_manifest_by_one_rule() {
        let scene = |polygons: &str| {
            Scene::from_json(&format!(
                r#"{{"version": 1, "settings": {{"dt": 1e-6}},
                  "materials": {{"a": {{"density": 2500, "kn": 1e5, "kt": 5e4, "friction": 0.5,
                                       "restitution": 0.5}}}},
                  "walls": [{{"type": "plane", "point": [0, 0], "normal": [0, 1],
                             "material": "a"}}],
                  "discs": [{{"pos": [0.0, 0.01], "radius": 0.005, "material": "a"}}],
                  "polygons": [{polygons}],
                  "state": {{"time": 0.25, "step": 250000}}}}"#
            ))
            .unwrap()
        };
        let opts = ExportOptions {
            duration_s: 0.0033,
            dump_every: 700,
        };
        let manifest = |s: &Scene| export(s, &crate::scene::build(s).unwrap(), &opts).unwrap();
        let discs = manifest(&scene("")).manifest;
        let bodies = manifest(&scene(
            r#"{"vertices": [[0.02, 0.001], [0.024, 0.001], [0.022, 0.004]], "material": "a"}"#,
        ))
        .manifest;
        for m in [&discs, &bodies] {
            assert_eq!(
                (m.dt, m.start_time, m.steps, m.dump_every, m.dump.as_str()),
                (1e-6, 0.25, 3300, 700, DUMP_FILE)
            );
            assert_eq!(m.discs, 1);
            let back: Manifest = serde_json::from_str(&serde_json::to_string(m).unwrap()).unwrap();
            assert_eq!(&back, m);
        }
        assert_eq!((discs.polygons, bodies.polygons), (0, 1));
        assert_eq!(
            (discs.length_unit, bodies.length_unit),
            (None, Some(super::super::lammps_body::LENGTH_UNIT))
        );
        assert!(bodies.wall_atoms > 0, "the floor's rods");
    }

    /// A scene of two discs of `restitution` on a plane and a segment.
    fn two_discs(restitution: f64) -> (Scene, World) {
        let scene = Scene::from_json(&format!(
            r#"{{"version": 1, "materials": {{"a": {{"density": 2500, "kn": 1e5, "kt": 5e4,
                "friction": 0.5, "restitution": {restitution}}}}},
              "walls": [{{"type": "plane", "point": [0, 0], "normal": [0, 1], "material": "a"}},
                        {{"type": "segment", "a": [0.1, 0], "b": [0.2, 0.1], "material": "a",
                          "until": 0.01}}],
              "discs": [{{"pos": [0.0, 0.01], "radius": 0.005, "material": "a"}},
                        {{"pos": [0.03, 0.01], "radius": 0.004, "material": "a", "layer": 1}}]}}"#
        ))
        .unwrap();
        let world = crate::scene::build(&scene).unwrap();
        (scene, world)
    }

    #[test]
    fn a_damping_beyond_tsuji_is_said_for_pairs_and_walls() {
        let opts = ExportOptions {
            duration_s: 0.02,
            dump_every: 10,
        };
        let (s, w) = two_discs(0.5);
        let e = export(&s, &w, &opts).unwrap();
        assert!(e.differences().iter().all(|d| !d.contains("tsuji")));
        let (s, w) = two_discs(0.001);
        let e = export(&s, &w, &opts).unwrap();
        let said: Vec<&String> = e
            .differences()
            .iter()
            .filter(|d| d.contains("tsuji"))
            .collect();
        // The pair a-a (two layers, two types: three pairs of types) and a against its walls.
        assert!(
            said.iter().any(|d| d.contains("materials a and a")),
            "{said:?}"
        );
        assert!(
            said.iter().any(|d| d.contains("against walls of a")),
            "{said:?}"
        );
        // The gate goes at the first step at or after 0.01 s, as sand removes it.
        let at = (0.01 / w.settings().dt - 1e-9).ceil() as u64;
        assert!(
            e.deck.contains(&format!(
                "run {at}\n# wall 1 goes at step {at}\nunfix wall1_m0"
            )),
            "{}",
            e.deck
        );
        // Two types (the layers), each disc's sphere mass its disc mass.
        assert_eq!(e.manifest.types.len(), 2);
        let row = e.data.lines().find(|l| l.starts_with("2 2 ")).unwrap();
        let v: Vec<f64> = row.split(' ').map(|x| x.parse().unwrap()).collect();
        let sphere = 4.0 / 3.0 * std::f64::consts::PI * (v[2] / 2.0).powi(3) * v[3];
        assert!((sphere - w.discs().mass[1]).abs() < 1e-12 * w.discs().mass[1]);
    }

    #[test]
    fn the_bump_of_a_chain_is_small() {
        let r = 1e-3;
        let rw = WALL_ATOM_FRACTION * r;
        let b = bump(r, rw, WALL_ATOM_SPACING * rw);
        // s^2 / (8 (r + rw)) to first order.
        let approx = (WALL_ATOM_SPACING * rw).powi(2) / (8.0 * (r + rw));
        assert!((b - approx).abs() < 0.01 * approx, "{b} {approx}");
        assert!(b < 0.01 * r);
    }
}
