//! The polygons of a body export read back from its data file (`data.sand`, the `Atoms` and
//! `Bodies` sections [`crate::io::lammps_body`] writes): a LAMMPS run of an exported scene
//! with polygons replays with their outlines from the export folder alone, without the scene.
//! The data file is what LAMMPS ran, so it is in every folder a run came from.
//!
//! A body's vertices in the data file are the polygon's core (the user's polygon moved in by
//! its rounding radius `r_s`) about its centroid, turned to its angle at the export, and its
//! last value is the rounded diameter `2 r_s`. The outline drawn is the core moved out by
//! `r_s` ([`outline`]). That is the user's polygon, to rounding, unless one of its edges was
//! shorter than its two corners' tangent lengths: such an edge has no core edge
//! ([`crate::sim::polygon::Rounded::core`]), LAMMPS's body has no such face, and the outline
//! has none either (its two neighbours meet in a sharper corner).

use glam::DVec2;

/// A body of the data file, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct DataBody {
    /// Atom id.
    pub id: u64,
    /// Atom type, from the `Atoms` section.
    pub kind: u32,
    /// Mass (kg), from the `Atoms` section.
    pub mass: f64,
    /// Moment of inertia about z (kg m^2): `Izz` of the body's inertia line.
    pub inertia: f64,
    /// Core vertices about the centroid, in the world's orientation at the export (m).
    pub core: Vec<DVec2>,
    /// Rounding radius (m): half the rounded diameter.
    pub rounding: f64,
}

/// What is wrong with a data file, and where.
#[derive(Debug, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct DataError {
    /// Line number, from 1.
    pub line: usize,
    /// What was wrong.
    pub message: String,
}

/// The whitespace-separated words of a section, with their line numbers: LAMMPS reads a
/// body's values across lines, so the reader does too.
struct Words<'a> {
    words: std::vec::IntoIter<(usize, &'a str)>,
    last_line: usize,
}

impl<'a> Words<'a> {
    fn next<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, DataError> {
        let Some((line, w)) = self.words.next() else {
            return Err(DataError {
                line: self.last_line,
                message: format!("the section ends where {what} was expected"),
            });
        };
        self.last_line = line;
        w.parse().map_err(|_| DataError {
            line,
            message: format!("expected {what}, got `{w}`"),
        })
    }

    fn is_empty(&self) -> bool {
        self.words.as_slice().is_empty()
    }
}

/// The sections of a data file by their keyword line (`Atoms`, `Bodies`, ... with an
/// optional `# comment`), each as its lines with their numbers.
fn sections(text: &str) -> Vec<(&str, Vec<(usize, &str)>)> {
    const KEYWORDS: [&str; 4] = ["Atoms", "Velocities", "Bodies", "Masses"];
    let mut out: Vec<(&str, Vec<(usize, &str)>)> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(k) = KEYWORDS.iter().find(|k| line == **k) {
            out.push((k, Vec::new()));
        } else if let Some((_, lines)) = out.last_mut()
            && !line.is_empty()
        {
            lines.push((n + 1, line));
        }
    }
    out
}

/// The bodies of a body export's data file whose lengths are in `unit` metres (the export's
/// [`crate::io::lammps_body::LENGTH_UNIT`]), in the file's order.
pub fn read(text: &str, unit: f64) -> Result<Vec<DataBody>, DataError> {
    let sections = sections(text);
    let section = |name: &str| sections.iter().find(|(k, _)| *k == name).map(|(_, l)| l);
    let missing = |name: &str| DataError {
        line: text.lines().count(),
        message: format!("no `{name}` section: not the data file of a body export"),
    };
    // Atoms of `atom_style body`: id type bodyflag mass x y z.
    let mut atoms = std::collections::BTreeMap::new();
    for &(line, l) in section("Atoms").ok_or_else(|| missing("Atoms"))? {
        let f: Vec<&str> = l.split_whitespace().collect();
        let parsed = match f.as_slice() {
            [id, kind, _, mass, ..] => id
                .parse::<u64>()
                .ok()
                .zip(kind.parse::<u32>().ok())
                .zip(mass.parse::<f64>().ok()),
            _ => None,
        };
        let Some(((id, kind), mass)) = parsed else {
            return Err(DataError {
                line,
                message: format!("`{l}` is not a body atom (id type bodyflag mass x y z)"),
            });
        };
        atoms.insert(id, (kind, mass));
    }
    let lines = section("Bodies").ok_or_else(|| missing("Bodies"))?;
    let mut words = Words {
        words: lines
            .iter()
            .flat_map(|&(n, l)| l.split_whitespace().map(move |w| (n, w)))
            .collect::<Vec<_>>()
            .into_iter(),
        last_line: lines.first().map_or(0, |l| l.0),
    };
    let mut out = Vec::new();
    while !words.is_empty() {
        // `id Ni Nd`, then Ni integers (the vertex count) and Nd doubles: the inertia's six
        // components, x y z per vertex, the rounded diameter.
        let id: u64 = words.next("a body's atom id")?;
        let (ni, nd): (usize, usize) = (words.next("Ni")?, words.next("Nd")?);
        let line = words.last_line;
        let bad = |message: String| DataError { line, message };
        if ni != 1 {
            return Err(bad(format!("body {id}: Ni {ni}, a rounded polygon has 1")));
        }
        let nv: usize = words.next("the number of vertices")?;
        if nv == 0 || nd != 6 + 3 * nv + 1 {
            return Err(bad(format!(
                "body {id}: {nv} vertices and Nd {nd}, a rounded polygon has 6 + 3 n + 1"
            )));
        }
        let mut inertia = [0.0; 6];
        for x in &mut inertia {
            *x = words.next("an inertia component")?;
        }
        let mut core = Vec::with_capacity(nv);
        for _ in 0..nv {
            let (x, y, _z): (f64, f64, f64) = (
                words.next("a vertex's x")?,
                words.next("a vertex's y")?,
                words.next("a vertex's z")?,
            );
            core.push(DVec2::new(x, y) * unit);
        }
        let diameter: f64 = words.next("the rounded diameter")?;
        let (kind, mass) = *atoms
            .get(&id)
            .ok_or_else(|| bad(format!("body {id} has no line in `Atoms`")))?;
        out.push(DataBody {
            id,
            kind,
            mass,
            inertia: inertia[2] * unit * unit,
            core,
            rounding: 0.5 * diameter * unit,
        });
    }
    Ok(out)
}

/// The convex counter-clockwise `core` moved out by `rounding`: the polygon whose corners, each
/// rounded by an arc of radius `rounding`, make the rounded body. Each vertex `v` goes to where
/// the lines of its two edges, moved out by `rounding`, meet: `v + r (n0 + n1) / (1 + n0 . n1)`
/// with `n0`, `n1` the edges' unit outward normals (the point at distance `r` from both lines).
/// A core of fewer than three vertices (a disc's one, a rod's two) is returned as it is.
pub fn outline(core: &[DVec2], rounding: f64) -> Vec<DVec2> {
    let m = core.len();
    if m < 3 {
        return core.to_vec();
    }
    let normal = |k: usize| {
        let e = core[(k + 1) % m] - core[k];
        DVec2::new(e.y, -e.x) / e.length()
    };
    (0..m)
        .map(|k| {
            let (n0, n1) = (normal((k + m - 1) % m), normal(k));
            core[k] + rounding * (n0 + n1) / (1.0 + n0.dot(n1))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::lammps_body::LENGTH_UNIT;
    use crate::io::lammps_export::{ExportOptions, export};
    use crate::scene::{Scene, build};

    /// A scene's polygons, exported and read back from the data file: each body's outline is
    /// the polygon's own, turned to its angle (the data file's shortest round-trip decimals
    /// and the offset's arithmetic: a few ulps of the size), and its mass and inertia are
    /// sand's.
    #[test]
    fn a_body_exports_data_file_gives_back_the_polygons() {
        let scene = Scene::from_json(
            r#"{"version": 1,
                "materials": {"rock": {"density": 2500, "kn": 1e6, "kt": 5e5, "friction": 0.5,
                                       "restitution": 0.5}},
                "walls": [{"type": "plane", "point": [0, 0], "normal": [0, 1],
                           "material": "rock"}],
                "discs": [{"pos": [-0.01, 0.003], "radius": 0.001, "material": "rock"}],
                "polygons": [
                  {"vertices": [[0.0, 0.001], [0.004, 0.001], [0.0045, 0.004], [0.001, 0.005]],
                   "material": "rock", "angle": 0.7, "rounding": 0.0003},
                  {"vertices": [[0.006, 0.001], [0.010, 0.001], [0.008, 0.005]],
                   "material": "rock", "angle": -2.0}
                ]}"#,
        )
        .unwrap();
        let world = build(&scene).unwrap();
        let e = export(
            &scene,
            &world,
            &ExportOptions {
                duration_s: 0.0,
                dump_every: 1,
            },
        )
        .unwrap();
        let bodies = read(&e.data, LENGTH_UNIT).unwrap();
        let (d, p) = (world.discs(), world.polygons());
        assert!(bodies.len() > d.len() + p.len(), "the walls' rods too");
        for k in 0..p.len() {
            let b = &bodies[d.len() + k];
            assert_eq!(b.id as usize, d.len() + k + 1);
            let rot = DVec2::from_angle(p.angle[k]);
            let want: Vec<DVec2> = p.shape[k]
                .vertices()
                .iter()
                .map(|v| rot.rotate(*v))
                .collect();
            let got = outline(&b.core, b.rounding);
            assert_eq!(got.len(), want.len(), "polygon {k}");
            let tol = 1e-13 * p.radius(k);
            for (g, w) in got.iter().zip(&want) {
                assert!(g.distance(*w) < tol, "polygon {k}: {g} against {w}");
            }
            assert!((b.rounding - p.rounding(k)).abs() < 1e-15 * p.rounding(k));
            assert!((b.mass - p.mass[k]).abs() < 1e-15 * p.mass[k]);
            assert!((b.inertia - p.inertia[k]).abs() < 1e-12 * p.inertia[k]);
        }
    }

    #[test]
    fn a_truncated_body_says_where() {
        let text = "x\n\nAtoms\n\n1 1 1 0.5 0 0 0\n\nBodies\n\n1 1 16\n3\n1 1 2 0 0 0\n0 0 0\n";
        let e = read(text, 1.0).unwrap_err();
        assert_eq!(e.line, 12, "{e}");
        assert!(e.to_string().contains("a vertex's x"), "{e}");
        let e = read("x\n\nAtoms\n\n1 1 1 0.5 0 0 0\n", 1.0).unwrap_err();
        assert!(e.to_string().contains("no `Bodies` section"), "{e}");
    }
}
