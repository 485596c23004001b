//! The dense settled pile of `shared/bench/lammps/` (LAMMPS's `pile_10k.data`), rebuilt as a
//! sand scene with the same discs and law; tiled side by side for larger N, cut to its lowest
//! rows for smaller N. Without the data file, a hexagonal lattice of the same size stands in.

use crate::scene::{Scene, build_with};
use crate::sim::DiscInit;
use crate::sim::detect::Broad;
use crate::sim::{DVec2, Discs, Settings, World, WorldBuilder};
use serde_json::{Value, json};
use std::path::Path;

/// One disc of the data file: centre and radius (m).
#[derive(Clone, Copy, Debug)]
pub struct Atom {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Radius.
    pub r: f64,
}

/// The settled pile: discs and box width.
#[derive(Clone, Debug)]
pub struct Pile {
    /// Discs, lowest first.
    pub atoms: Vec<Atom>,
    /// Box width (m).
    pub width: f64,
    /// Where they come from.
    pub source: String,
}

/// Reads LAMMPS's `Atoms # sphere` rows (id type diameter density x y z ...).
pub fn read_data(path: &Path) -> Option<Pile> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut width = None;
    let mut atoms = Vec::new();
    let mut in_atoms = false;
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if line.contains("xlo xhi") {
            width = Some(f[1].parse::<f64>().ok()? - f[0].parse::<f64>().ok()?);
        } else if line.starts_with("Atoms") {
            in_atoms = true;
        } else if in_atoms && f.len() >= 7 {
            let d: f64 = f[2].parse().ok()?;
            atoms.push(Atom {
                x: f[4].parse().ok()?,
                y: f[5].parse().ok()?,
                r: 0.5 * d,
            });
        } else if in_atoms && !atoms.is_empty() && !line.trim().is_empty() {
            break;
        }
    }
    atoms.sort_by(|a, b| a.y.total_cmp(&b.y));
    Some(Pile {
        atoms,
        width: width?,
        source: path.display().to_string(),
    })
}

/// The pile of the data file beside the project (`../shared/bench/lammps/pile_10k.data`), or a
/// lattice of 10,000 equal discs (1 mm) touching, when the file is not there.
pub fn reference() -> Pile {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    for p in [
        here.join("../shared/bench/lammps/pile_10k.data"),
        here.join("shared/bench/lammps/pile_10k.data"),
    ] {
        if let Some(pile) = read_data(&p) {
            return pile;
        }
    }
    let (n, r) = (100, 1e-3);
    let atoms = (0..10_000)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            let shift = if j % 2 == 1 { r } else { 0.0 };
            Atom {
                x: r + 2.0 * r * i as f64 + shift,
                y: r + j as f64 * 3f64.sqrt() * r,
                r,
            }
        })
        .collect();
    Pile {
        atoms,
        width: 2.0 * r * n as f64 + r,
        source: "a hexagonal lattice of 1 mm discs (no data file found)".into(),
    }
}

impl Pile {
    /// The pile with `n` discs: copies side by side, or the lowest `n` discs.
    pub fn sized(&self, n: usize) -> (Vec<Atom>, f64) {
        if n <= self.atoms.len() {
            return (self.atoms[..n].to_vec(), self.width);
        }
        let copies = n.div_ceil(self.atoms.len());
        let mut out = Vec::with_capacity(n);
        for c in 0..copies {
            for a in &self.atoms {
                if out.len() == n {
                    break;
                }
                out.push(Atom {
                    x: a.x + c as f64 * self.width,
                    ..*a
                });
            }
        }
        (out, copies as f64 * self.width)
    }
}

/// The sand scene of a pile: LAMMPS's law (kn 1e5 N/m, kt 2/7 kn, restitution 0.5, friction
/// 0.5, dt 1e-6 s), density 2500 (a disc's mass here, a sphere's in LAMMPS), floor and side
/// walls. `edit` adjusts the JSON (terms on and off).
pub fn scene(atoms: &[Atom], width: f64, edit: impl FnOnce(&mut Value)) -> Scene {
    let discs: Vec<Value> = atoms
        .iter()
        .map(|a| json!({"pos": [a.x, a.y], "radius": a.r, "material": "grain"}))
        .collect();
    let mut v = json!({
        "version": 1, "gravity": [0.0, -9.81],
        "settings": {"dt": 1e-6, "max_initial_overlap": 1.0},
        "materials": {"grain": {"density": 2500.0, "kn": 1e5, "kt": 1e5 * 2.0 / 7.0,
                                "friction": 0.5, "restitution": 0.5}},
        "discs": discs,
        "walls": [
            {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "grain"},
            {"type": "plane", "point": [0.0, 0.0], "normal": [1.0, 0.0], "material": "grain"},
            {"type": "plane", "point": [width, 0.0], "normal": [-1.0, 0.0], "material": "grain"}
        ]
    });
    edit(&mut v);
    serde_json::from_value(v).expect("pile scene parses")
}

/// The world of a pile scene.
pub fn world(scene: &Scene) -> World {
    build_with(scene, super::kernel()).expect("the pile builds")
}

/// The world of the plain pile scene, its discs pushed straight into the core (no scene
/// document of a million discs on the way: what the memory figure must not count).
pub fn world_direct(atoms: &[Atom], width: f64, broad: Broad) -> World {
    let empty = world(&scene(&[], width, |_| {}));
    let mut discs = Discs::default();
    for a in atoms {
        discs.push(DiscInit {
            pos: DVec2::new(a.x, a.y),
            vel: DVec2::ZERO,
            omega: 0.0,
            angle: 0.0,
            radius: a.r,
            density: 2500.0,
            material: 0,
            fixed: false,
            layer: 0,
        });
    }
    let mean = atoms.iter().map(|a| a.r).sum::<f64>() / atoms.len().max(1) as f64;
    let settings = Settings {
        skin: 0.1 * 2.0 * mean,
        broad,
        ..*empty.settings()
    };
    WorldBuilder::new(
        discs,
        empty.materials().to_vec(),
        empty.pairs().clone(),
        settings,
    )
    .walls(empty.walls().to_vec())
    .kernel(super::kernel())
    .build()
    .expect("the pile builds")
}
