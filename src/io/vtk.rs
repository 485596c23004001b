//! Frames as VTK XML files that ParaView opens: a `.vtu` of the discs per frame (points with
//! radius, velocity, spin, material and layer), a `.vtu` of the walls (lines), optionally a
//! `.vtu` of the contact forces (lines with the normal force), a `.vtu` of the polygons
//! (polygon cells) when there are any, and a `.pvd` collection that lists every frame with its
//! time.

use crate::sim::World;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn array(
    out: &mut String,
    name: &str,
    components: usize,
    kind: &str,
    values: impl Iterator<Item = String>,
) {
    let _ = write!(
        out,
        "<DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">"
    );
    // Never an empty element: readers (meshio) expect text even for zero values.
    out.push('\n');
    for v in values {
        out.push_str(&v);
        out.push(' ');
    }
    out.push_str("</DataArray>\n");
}

/// An unstructured grid of `points` (x, y) with cells of `cell_size` points each (1: vertices,
/// 2: lines), and point data arrays `(name, components, values)`.
fn grid(
    points: &[[f64; 2]],
    cell_size: usize,
    point_data: &[(&str, usize, Vec<f64>)],
    cell_data: &[(&str, Vec<f64>)],
) -> String {
    let n = points.len();
    let cells = n / cell_size;
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{cells}\">"
    );
    s.push_str("<PointData>\n");
    for (name, comps, values) in point_data {
        array(
            &mut s,
            name,
            *comps,
            "Float64",
            values.iter().map(|v| format!("{v}")),
        );
    }
    s.push_str("</PointData>\n<CellData>\n");
    for (name, values) in cell_data {
        array(
            &mut s,
            name,
            1,
            "Float64",
            values.iter().map(|v| format!("{v}")),
        );
    }
    s.push_str("</CellData>\n<Points>\n");
    array(
        &mut s,
        "Points",
        3,
        "Float64",
        points.iter().map(|p| format!("{} {} 0", p[0], p[1])),
    );
    s.push_str("</Points>\n<Cells>\n");
    array(
        &mut s,
        "connectivity",
        1,
        "Int64",
        (0..n).map(|k| k.to_string()),
    );
    array(
        &mut s,
        "offsets",
        1,
        "Int64",
        (1..=cells).map(|k| (k * cell_size).to_string()),
    );
    let kind = if cell_size == 1 { 1 } else { 3 };
    array(
        &mut s,
        "types",
        1,
        "UInt8",
        (0..cells).map(|_| kind.to_string()),
    );
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The discs of `world` as a VTU document.
pub fn discs_vtu(world: &World) -> String {
    let d = world.discs();
    let points: Vec<[f64; 2]> = d.pos.iter().map(|p| [p.x, p.y]).collect();
    grid(
        &points,
        1,
        &[
            ("radius", 1, d.radius.clone()),
            (
                "velocity",
                3,
                d.vel.iter().flat_map(|v| [v.x, v.y, 0.0]).collect(),
            ),
            ("spin", 1, d.omega.clone()),
            (
                "material",
                1,
                d.material.iter().map(|&m| m as f64).collect(),
            ),
            ("layer", 1, d.layer.iter().map(|&l| l as f64).collect()),
        ],
        &[],
    )
}

/// The polygons of `world` as a VTU document: one polygon cell (VTK type 7) per polygon, its
/// outline as given (the corners sharp: the rounding is in the `rounding` field), with its
/// velocity, spin, angle, rounding radius, material and layer as cell data.
pub fn polygons_vtu(world: &World) -> String {
    let p = world.polygons();
    let (mut points, mut offsets, mut outline) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..p.len() {
        p.world_vertices(i, &mut outline);
        points.extend(outline.iter().map(|v| [v.x, v.y]));
        offsets.push(points.len());
    }
    let n = points.len();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{}\">",
        p.len()
    );
    s.push_str("<CellData>\n");
    let fields: [(&str, usize, Vec<f64>); 6] = [
        (
            "velocity",
            3,
            p.vel.iter().flat_map(|v| [v.x, v.y, 0.0]).collect(),
        ),
        ("spin", 1, p.omega.clone()),
        ("angle", 1, p.angle.clone()),
        ("rounding", 1, (0..p.len()).map(|i| p.rounding(i)).collect()),
        (
            "material",
            1,
            p.material.iter().map(|&m| m as f64).collect(),
        ),
        ("layer", 1, p.layer.iter().map(|&l| l as f64).collect()),
    ];
    for (name, comps, values) in &fields {
        array(
            &mut s,
            name,
            *comps,
            "Float64",
            values.iter().map(|v| format!("{v}")),
        );
    }
    s.push_str("</CellData>\n<Points>\n");
    array(
        &mut s,
        "Points",
        3,
        "Float64",
        points.iter().map(|q| format!("{} {} 0", q[0], q[1])),
    );
    s.push_str("</Points>\n<Cells>\n");
    array(
        &mut s,
        "connectivity",
        1,
        "Int64",
        (0..n).map(|k| k.to_string()),
    );
    array(
        &mut s,
        "offsets",
        1,
        "Int64",
        offsets.iter().map(|k| k.to_string()),
    );
    array(
        &mut s,
        "types",
        1,
        "UInt8",
        (0..p.len()).map(|_| "7".to_string()),
    );
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The walls present now, as line cells (arcs as short chords).
pub fn walls_vtu(world: &World) -> String {
    let mut points = Vec::new();
    let mut wall = Vec::new();
    for (p, active) in world.prims().iter().zip(world.active()) {
        if !active {
            continue;
        }
        // Planes: 10 m either side of their point, enough for any scene of this scale.
        let pts = p.shape.points(10.0);
        for w in pts.windows(2) {
            points.push([w[0].x, w[0].y]);
            points.push([w[1].x, w[1].y]);
            wall.push(p.wall as f64);
        }
    }
    grid(&points, 2, &[], &[("wall", wall)])
}

/// The contacts as lines between the centres (and from a disc to its wall contact point), with
/// the normal force as cell data.
pub fn contacts_vtu(world: &World) -> String {
    let d = world.discs();
    let mut points = Vec::new();
    let mut force = Vec::new();
    for c in world.disc_contacts() {
        let (a, b) = (d.pos[c.i as usize], d.pos[c.j as usize]);
        points.push([a.x, a.y]);
        points.push([b.x, b.y]);
        force.push(c.normal_force);
    }
    for c in world.wall_contacts() {
        let a = d.pos[c.i as usize];
        points.push([a.x, a.y]);
        points.push([c.point.x, c.point.y]);
        force.push(c.normal_force);
    }
    grid(&points, 2, &[], &[("normal_force", force)])
}

/// Writes VTK frames into a folder and keeps the `.pvd` collection up to date.
pub struct VtkSeries {
    dir: PathBuf,
    contacts: bool,
    entries: Vec<(f64, String)>,
}

fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    crate::files::write_atomic(path, text.as_bytes())
}

impl VtkSeries {
    /// A series in `dir`; `contacts` adds the contact-force files.
    pub fn new(dir: &Path, contacts: bool) -> Self {
        Self {
            dir: dir.to_path_buf(),
            contacts,
            entries: Vec::new(),
        }
    }

    /// Writes frame `k` and rewrites `frames.pvd` (so a run stopped early leaves a valid one).
    pub fn write(&mut self, world: &World, k: usize) -> std::io::Result<()> {
        // A part with nothing in it (no contact yet, no wall present) is left out of the
        // frame: a VTU with no points is not read by every reader.
        let mut parts = vec![(format!("discs_{k:06}.vtu"), discs_vtu(world))];
        if world.active().iter().any(|a| *a) {
            parts.push((format!("walls_{k:06}.vtu"), walls_vtu(world)));
        }
        if !world.polygons().is_empty() {
            parts.push((format!("polygons_{k:06}.vtu"), polygons_vtu(world)));
        }
        if self.contacts && world.contact_count() > 0 {
            parts.push((format!("contacts_{k:06}.vtu"), contacts_vtu(world)));
        }
        for (name, text) in &parts {
            write_atomic(&self.dir.join(name), text)?;
            self.entries.push((world.time(), name.clone()));
        }
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n",
        );
        for (t, name) in &self.entries {
            let part = if name.starts_with("discs") {
                0
            } else if name.starts_with("walls") {
                1
            } else if name.starts_with("polygons") {
                3
            } else {
                2
            };
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{t}\" part=\"{part}\" file=\"{name}\"/>"
            );
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        write_atomic(&self.dir.join("frames.pvd"), &pvd)
    }
}
