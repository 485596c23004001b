//! A scene with polygons as a LAMMPS run: `atom_style body rounded/polygon`, `pair_style
//! body/rounded/polygon` (the BODY package; Fraige et al. 2008), what `sand export lammps`
//! writes when the world holds polygons ([`super::lammps_export::export`] comes here).
//!
//! LAMMPS's rounded polygon is sand's: a convex core with every point of it rounded by a disc
//! of radius `r_s`. Each polygon is one body whose vertices are sand's *core* vertices and
//! whose rounded diameter is `2 r_s`, so that the faces are where the user drew them. What is
//! matched, and what cannot be (written in the deck's `# DIFFERS:` lines and docs/polygons.md):
//!
//! - **Units.** The deck is `units lj` with the length unit [`LENGTH_UNIT`] (1 micrometre),
//!   kilograms and seconds: LAMMPS's pair style calls two bodies in contact for its dashpots
//!   when their gap is below a fixed `EPSILON = 1e-3` length units, which in metres would damp
//!   millimetre grains 1 mm apart; in micrometres the gap is 1 nm, well below the overlaps
//!   (`m g / kn`, tens of nm for the bench's grains). Stiffnesses (N/m = kg/s^2) and dashpots
//!   (kg/s) keep their numbers; positions, velocities and gravity are scaled by 1e6, inertias
//!   by 1e12.
//! - **Discs** in a mixed scene are one-vertex bodies (LAMMPS's rounded disc) of rounded
//!   diameter `2 r`: their mass is the disc's, their inertia `m r^2 / 2`, the disc's.
//! - **The normal law**: `pair_coeff` per pair of atom types with sand's `kn` and no cohesion
//!   (`k_na = 0`); each vertex-edge contact carries `kn delta`, as sand's contact points do.
//!   `delta_ua` is set to the largest particle size, so that LAMMPS's contact-length scaling
//!   `j_a = delta_a / (2 delta_ua)` stays 1 (below 1 it is clamped to 1): no extra stiffness.
//! - **The dashpot**: LAMMPS's `c_n` is one number for every pair, not `2 zeta sqrt(kn m*)`
//!   per pair: it is set so that two polygons of the mean mass meeting face to face (two
//!   contacts in LAMMPS, as sand's dashpot rule has) part at the pair's restitution:
//!   `c_n = 2 zeta sqrt(kn m / 4)` (m* = m / 2 shared by two springs). Lighter pairs are
//!   damped more, heavier ones less.
//! - **Friction**: LAMMPS's rounded polygons have no tangential spring and no Coulomb limit:
//!   the tangential force is a dashpot `-c_t v_t`. `c_t` is set to `c_n sqrt(kt / kn)` (the
//!   tangential spring's frequency at the same damping ratio). Its `mu` ("normal friction
//!   coefficient during gross sliding") is given sand's friction; the 2021 code adds `mu`
//!   times the elastic normal force along the normal at vertex-edge contacts, a normal
//!   stiffness `(1 + mu) kn` between bodies (not against `fix wall/body/polygon`).
//! - **Walls**: an axis-aligned plane is `fix wall/body/polygon` (`xplane`/`yplane`, its
//!   pair's `kn`, `c_n` as above for the mean mass against a wall, `c_t` likewise; no
//!   friction limit either). Segments, polylines, arcs and splines are chains of frozen
//!   one-vertex bodies on the wall, as the disc export's wall atoms. Other planes, moving and
//!   timed walls are not exported (listed).
//! - Only the first two separate contacts of a pair of bodies are kept by LAMMPS (its
//!   `MAX_CONTACTS`/`EFF_CONTACTS`); sand keeps every contact point.

use super::lammps_export::{
    AtomType, Clock, DATA_FILE, DUMP_FILE, Export, ExportOptions, Manifest, describe_wall,
    wall_pieces,
};
use crate::scene::{Scene, SceneError};
use crate::sim::walls::Shape;
use crate::sim::{ContactParams, World};
use glam::DVec2;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// LAMMPS's length unit in the deck (m): one micrometre (see the module's documentation).
pub const LENGTH_UNIT: f64 = 1e-6;

/// Wall rods' rounded radius as a fraction of the smallest particle rounding (a polygon's
/// `r_s`, a quarter of a disc's radius).
pub const WALL_ROD_FRACTION: f64 = 0.5;

/// Wall rods' length as a multiple of the largest particle size: a particle spans at most one
/// joint of two rods, and a rod's enclosing radius (which sets LAMMPS's cutoff for the pair)
/// stays a few particle sizes.
pub const WALL_ROD_LENGTH: f64 = 2.0;

/// A length in the deck's unit.
fn len(x: f64) -> f64 {
    x / LENGTH_UNIT
}

/// A number as LAMMPS reads it.
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// One particle of the export: a disc (one vertex) or a polygon (its core).
struct Body {
    /// Centroid (m).
    pos: DVec2,
    vel: DVec2,
    omega: f64,
    mass: f64,
    inertia: f64,
    /// Core vertices about the centroid, in the world's orientation (m).
    vertices: Vec<DVec2>,
    /// Rounding radius (m).
    rounding: f64,
    /// Atom type.
    kind: u32,
    fixed: bool,
}

/// Atom types key: material, layer, fixed.
type Key = (u16, u32, bool);

/// Builds the export of a world with polygons (discs, polygons and walls as the module says).
pub fn export(scene: &Scene, world: &World, opts: &ExportOptions) -> Result<Export, SceneError> {
    let (d, p) = (world.discs(), world.polygons());
    let clock = Clock::of(world, opts);
    let Clock {
        dt,
        t0,
        steps,
        every,
    } = clock;
    let mut not_exported = Vec::new();
    let mut notes = Vec::new();

    // Atom types: the particles' (material, layer, fixed), then one per wall material.
    let mut keys: BTreeMap<Key, u32> = BTreeMap::new();
    for i in 0..d.len() {
        keys.insert((d.material[i], d.layer[i], d.is_fixed(i)), 0);
    }
    for i in 0..p.len() {
        keys.insert((p.material[i], p.layer[i], p.is_fixed(i)), 0);
    }
    let mut types = Vec::new();
    for (k, (key, id)) in keys.iter_mut().enumerate() {
        *id = k as u32 + 1;
        types.push(AtomType {
            id: *id,
            material: world.materials()[key.0 as usize].name.clone(),
            layer: key.1,
            fixed: key.2,
            wall: false,
        });
    }

    let mut bodies = Vec::with_capacity(d.len() + p.len());
    for i in 0..d.len() {
        bodies.push(Body {
            pos: d.pos[i],
            vel: d.vel[i],
            omega: d.omega[i],
            mass: d.mass[i],
            inertia: 0.5 * d.mass[i] * d.radius[i] * d.radius[i],
            vertices: vec![DVec2::ZERO],
            rounding: d.radius[i],
            kind: keys[&(d.material[i], d.layer[i], d.is_fixed(i))],
            fixed: d.is_fixed(i),
        });
    }
    let mut size_max = 0.0f64;
    let mut rounding_min = f64::INFINITY;
    for i in 0..p.len() {
        let rot = DVec2::from_angle(p.angle[i]);
        // The body frame's core (about the centroid), turned to the polygon's angle.
        let core = p.rounded[i]
            .core()
            .vertices()
            .iter()
            .map(|v| rot.rotate(*v))
            .collect();
        size_max = size_max.max(2.0 * p.radius(i));
        rounding_min = rounding_min.min(p.rounding(i));
        bodies.push(Body {
            pos: p.pos[i],
            vel: p.vel[i],
            omega: p.omega[i],
            mass: p.mass[i],
            inertia: p.inertia[i],
            vertices: core,
            rounding: p.rounding(i),
            kind: keys[&(p.material[i], p.layer[i], p.is_fixed(i))],
            fixed: p.is_fixed(i),
        });
    }
    for i in 0..d.len() {
        size_max = size_max.max(2.0 * d.radius[i]);
        rounding_min = rounding_min.min(0.25 * d.radius[i]);
    }
    if !rounding_min.is_finite() {
        rounding_min = 1e-4;
    }
    let moving: Vec<&Body> = bodies.iter().filter(|b| !b.fixed).collect();
    let mean_mass = if moving.is_empty() {
        1.0
    } else {
        moving.iter().map(|b| b.mass).sum::<f64>() / moving.len() as f64
    };

    // Walls: chains of frozen rods (two-vertex bodies). LAMMPS 2021's fix wall/body/polygon
    // lets a polygon's core pass its plane before it pushes (measured: a square dropped
    // from rest on it falls through its rounded radius and its core); rods meet the bodies
    // through the pair style, as particles do.
    let rw = WALL_ROD_FRACTION * rounding_min;
    let rod = WALL_ROD_LENGTH * size_max.max(1e-9);
    let mut wall_atoms: Vec<[DVec2; 2]> = Vec::new();
    let mut wall_kinds: Vec<u32> = Vec::new();
    let mut wall_types: BTreeMap<u16, u32> = BTreeMap::new();
    let (lo, hi) = bodies.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.pos), hi.max(b.pos)),
    );
    let margin = 2.0 * rod;
    for (w, wall) in world.walls().iter().enumerate() {
        let what = describe_wall(scene, w);
        if wall.motion.is_some() || wall.from > t0 || wall.until.is_finite() {
            if wall.is_present(t0) || wall.from > t0 {
                not_exported.push(format!(
                    "wall {w} ({what}): moving and timed walls are not exported with polygons"
                ));
            }
            continue;
        }
        let pieces: Vec<Vec<DVec2>> = match &wall.shape {
            Shape::Plane { point, normal } => {
                // The plane where the particles are (their centres' box and two rods more),
                // moved back by the rods' rounding so that their surface is the plane.
                let n = normal.normalize();
                let t = n.perp();
                let (a, b) = (lo - DVec2::splat(margin), hi + DVec2::splat(margin));
                let s: Vec<f64> = [a, DVec2::new(b.x, a.y), b, DVec2::new(a.x, b.y)]
                    .iter()
                    .map(|c| (*c - *point).dot(t))
                    .collect();
                let (s0, s1) = s
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(x, y), v| {
                        (x.min(*v), y.max(*v))
                    });
                let back = *point - rw * n;
                // Joints at whole rods from the plane's point: where they fall is known from
                // the scene alone.
                let (j0, j1) = ((s0 / rod).floor() as i64, (s1 / rod).ceil() as i64);
                vec![(j0..=j1).map(|j| back + t * (j as f64 * rod)).collect()]
            }
            shape => wall_pieces(shape, rod),
        };
        let next = wall_types.len() as u32;
        let ty = *wall_types
            .entry(wall.material)
            .or_insert(keys.len() as u32 + 1 + next);
        for piece in pieces {
            for pair in piece.windows(2) {
                wall_atoms.push([pair[0], pair[1]]);
                wall_kinds.push(ty);
            }
        }
    }
    for (&m, &id) in &wall_types {
        types.push(AtomType {
            id,
            material: world.materials()[m as usize].name.clone(),
            layer: 0,
            fixed: true,
            wall: true,
        });
    }

    // The law: the first moving particles' material against itself sets the global
    // coefficients (LAMMPS's pair style has one c_n, c_t, mu for all pairs).
    let mat_main = bodies
        .iter()
        .find(|b| !b.fixed)
        .map_or(0, |b| material_of_kind(&types, world, b.kind));
    let main = world.pairs().get(mat_main, mat_main);
    let c_n = 2.0 * main.zeta * (main.kn * mean_mass / 4.0).sqrt();
    let c_t = c_n * (main.kt / main.kn).sqrt();
    let delta_ua = len(size_max.max(1e-9));
    let mut pairs_seen: Vec<(usize, usize)> = Vec::new();
    for a in &types {
        for b in types.iter().filter(|b| b.id >= a.id) {
            let (ma, mb) = (
                material_of_kind(&types, world, a.id),
                material_of_kind(&types, world, b.id),
            );
            let q: &ContactParams = world.pairs().get(ma, mb);
            if !(a.wall && b.wall)
                && (q.mu != main.mu || q.zeta != main.zeta || q.kt != main.kt)
                && !pairs_seen.contains(&(ma, mb))
            {
                pairs_seen.push((ma, mb));
                notes.push(format!(
                    "materials {} and {}: friction, restitution and kt are those of {} against \
                     itself (LAMMPS's body/rounded/polygon has one c_n, c_t and mu for all pairs; \
                     only kn is per pair)",
                    a.material,
                    b.material,
                    world.materials()[mat_main].name
                ));
            }
        }
    }
    notes.push(format!(
        "the normal dashpot is one c_n = {} kg/s for every pair: 2 zeta sqrt(kn m / 4) for the \
         mean mass {} kg (two contacts on a face, as sand's N-contact rule), not sand's \
         2 zeta sqrt(kn m* / N) per pair",
        num(c_n),
        num(mean_mass)
    ));
    notes.push(format!(
        "friction: no tangential spring (kt) and no Coulomb limit in LAMMPS's rounded \
         polygons: the tangential force is the dashpot c_t v_t, c_t = c_n sqrt(kt / kn) = {} \
         kg/s; its mu ({}) adds mu times the elastic normal force along the normal at \
         vertex-edge contacts between bodies (a stiffer normal, (1 + mu) kn)",
        num(c_t),
        main.mu
    ));
    notes.push(
        "LAMMPS keeps the first two separate contacts of a pair of bodies; sand keeps every \
         contact point (two flush faces: up to four)"
            .into(),
    );
    if scene.settings.damping.is_some() {
        not_exported.push(
            "settings.damping: LAMMPS has no counterpart of sand's damping schemes for bodies"
                .into(),
        );
    }
    if !d.is_empty() {
        notes.push(
            "discs are one-vertex bodies (LAMMPS's rounded discs): their contacts with each \
             other have the same dashpots c_n, c_t and no friction limit"
                .into(),
        );
    }
    if !wall_atoms.is_empty() {
        notes.push(format!(
            "walls are chains of frozen rods (two-vertex bodies) {} m long, rounded by {} m: \
             a plane's rods lie that far behind it (their surface is the plane), a segment's, \
             a polyline's and an arc's chords are centred on it (the wall {} m thicker on each \
             side); a face across the joint of two rods touches both",
            num(rod),
            num(rw),
            num(rw)
        ));
    }

    let vmax = bodies
        .iter()
        .map(|b| b.vertices.len())
        .max()
        .unwrap_or(1)
        .max(1);
    let skin = if world.settings().skin > 0.0 {
        world.settings().skin
    } else {
        0.1 * size_max
    };
    let data = data_file(
        &bodies,
        &wall_atoms,
        &wall_kinds,
        rw,
        types.len(),
        4.0 * (size_max + skin),
    );

    let mut deck = String::new();
    let _ = writeln!(
        deck,
        "# sand export: {} polygons, {} discs (one-vertex bodies), {} walls ({} wall rods), \
         {steps} steps of {} s from t = {} s",
        p.len(),
        d.len(),
        world.walls().len(),
        wall_atoms.len(),
        num(dt),
        num(t0)
    );
    deck.push_str(
        "# LAMMPS BODY package: atom_style body rounded/polygon, pair_style body/rounded/polygon.\n\
         # Units: lj with length 1 um, mass 1 kg, time 1 s (see docs/polygons.md, LAMMPS).\n\
         # Run: lmp -in in.sand. Frames: dump.sand (positions in um, quaternions); `sand import DIR`\n\
         # replays them with the polygons' outlines from this data file's Bodies.\n",
    );
    for n in &not_exported {
        let _ = writeln!(deck, "# NOT EXPORTED: {n}");
    }
    for n in &notes {
        let _ = writeln!(deck, "# DIFFERS: {n}");
    }
    let _ = writeln!(
        deck,
        "dimension 2\nunits lj\natom_style body rounded/polygon 1 {vmax}\natom_modify map array\n\
         boundary m m p\nnewton on\ncomm_modify vel yes\nread_data {DATA_FILE}"
    );
    let _ = writeln!(
        deck,
        "pair_style body/rounded/polygon {} {} {} {} 0",
        num(c_n),
        num(c_t),
        num(main.mu),
        num(delta_ua)
    );
    for a in &types {
        for b in types.iter().filter(|b| b.id >= a.id) {
            let q = world.pairs().get(
                material_of_kind(&types, world, a.id),
                material_of_kind(&types, world, b.id),
            );
            let _ = writeln!(deck, "pair_coeff {} {} {} 0", a.id, b.id, num(q.kn));
        }
    }
    let ids = |f: &dyn Fn(&AtomType) -> bool| -> String {
        types
            .iter()
            .filter(|t| f(t))
            .map(|t| t.id.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let group = |deck: &mut String, name: &str, list: String| {
        if list.is_empty() {
            let _ = writeln!(deck, "group {name} empty");
        } else {
            let _ = writeln!(deck, "group {name} type {list}");
        }
    };
    group(&mut deck, "particles", ids(&|t| !t.wall));
    group(&mut deck, "mobile", ids(&|t| !t.wall && !t.fixed));
    group(&mut deck, "frozen", ids(&|t| t.fixed));
    let _ = writeln!(deck, "neighbor {} bin", num(len(skin)));
    deck.push_str("neigh_modify delay 0 every 1 check yes exclude group frozen frozen\n");
    let _ = writeln!(deck, "timestep {}", num(dt));
    deck.push_str("fix integrate mobile nve/body\n");
    let g = world.settings().gravity;
    if g != DVec2::ZERO {
        let _ = writeln!(
            deck,
            "fix gravity mobile gravity {} vector {} {} 0",
            num(len(g.length())),
            num(g.x / g.length()),
            num(g.y / g.length())
        );
    }
    deck.push_str("fix flat all enforce2d\n");
    let _ = writeln!(
        deck,
        "compute quat particles property/atom quatw quati quatj quatk\n\
         dump frames particles custom {every} {DUMP_FILE} id type x y z vx vy vz radius angmomz mass \
         c_quat[1] c_quat[2] c_quat[3] c_quat[4]\n\
         dump_modify frames time yes format float %.10g\n\
         thermo_style custom step time atoms ke cpu\nthermo_modify norm no\nthermo {}\nrun {steps}",
        every.max(steps / 20).max(1)
    );

    Ok(Export {
        data,
        deck,
        late: Vec::new(),
        manifest: Manifest::new(
            world,
            clock,
            types,
            wall_atoms.len(),
            not_exported,
            notes,
            Some(LENGTH_UNIT),
        ),
        scene: scene.to_json(),
    })
}

/// The material index of atom type `kind`.
fn material_of_kind(types: &[AtomType], world: &World, kind: u32) -> usize {
    types
        .iter()
        .find(|t| t.id == kind)
        .and_then(|t| world.materials().iter().position(|m| m.name == t.material))
        .unwrap_or(0)
}

/// The data file: every particle a body (id `k + 1` in the discs' then the polygons' order),
/// the wall atoms after them.
fn data_file(
    bodies: &[Body],
    walls: &[[DVec2; 2]],
    wall_kinds: &[u32],
    rw: f64,
    ntypes: usize,
    pad: f64,
) -> String {
    let n = bodies.len() + walls.len();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for b in bodies {
        let r = b.vertices.iter().map(|v| v.length()).fold(0.0, f64::max) + b.rounding;
        lo = lo.min(b.pos - DVec2::splat(r));
        hi = hi.max(b.pos + DVec2::splat(r));
    }
    for x in walls.iter().flatten() {
        lo = lo.min(*x - DVec2::splat(rw));
        hi = hi.max(*x + DVec2::splat(rw));
    }
    if n == 0 {
        (lo, hi) = (DVec2::ZERO, DVec2::splat(1e-3));
    }
    // LAMMPS bins the box by the pair cutoff (two enclosing radii and the skin): a box much
    // smaller than a few cutoffs is refused ("box size << cutoff").
    let pad = (0.05 * (hi - lo).max_element()).max(pad).max(1e-6);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sand export: polygons and discs as rounded/polygon bodies (lengths in um)\n\n\
         {n} atoms\n{n} bodies\n{ntypes} atom types\n{} {} xlo xhi\n{} {} ylo yhi\n\
         {} {} zlo zhi\n\nAtoms\n",
        num(len(lo.x - pad)),
        num(len(hi.x + pad)),
        num(len(lo.y - pad)),
        num(len(hi.y + pad)),
        // LAMMPS 2021 bins z as well in 2D: a thin z extent against the cutoff is refused.
        num(-len(pad)),
        num(len(pad))
    );
    let wall_mass = bodies.iter().map(|b| b.mass).fold(0.0, f64::max).max(1e-9);
    for (k, b) in bodies.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} 1 {} {} {} 0",
            k + 1,
            b.kind,
            num(b.mass),
            num(len(b.pos.x)),
            num(len(b.pos.y))
        );
    }
    for (k, (ends, ty)) in walls.iter().zip(wall_kinds).enumerate() {
        let x = 0.5 * (ends[0] + ends[1]);
        let _ = writeln!(
            s,
            "{} {ty} 1 {} {} {} 0",
            bodies.len() + k + 1,
            num(wall_mass),
            num(len(x.x)),
            num(len(x.y))
        );
    }
    s.push_str("\nVelocities\n\n");
    for (k, b) in bodies.iter().enumerate() {
        // Body atoms' velocity lines: id vx vy vz lx ly lz (angular momentum).
        let _ = writeln!(
            s,
            "{} {} {} 0 0 0 {}",
            k + 1,
            num(len(b.vel.x)),
            num(len(b.vel.y)),
            num(len(len(b.inertia * b.omega)))
        );
    }
    // Every atom has a velocity line, the frozen rods too.
    for k in 0..walls.len() {
        let _ = writeln!(s, "{} 0 0 0 0 0 0", bodies.len() + k + 1);
    }
    s.push_str("\nBodies\n\n");
    let body = |s: &mut String, id: usize, mass: f64, inertia: f64, v: &[DVec2], r: f64| {
        let _ = writeln!(s, "{id} 1 {}", 6 + 3 * v.len() + 1);
        let _ = writeln!(s, "{}", v.len());
        // A lamina: Ixx + Iyy = Izz. Unequal in-plane values keep the principal axes those
        // given (LAMMPS diagonalises the tensor); the replay reads rotations relative to the
        // first frame's quaternion, whatever body frame LAMMPS chose.
        let izz = len(len(inertia));
        let _ = mass;
        let _ = writeln!(
            s,
            "{} {} {} 0 0 0",
            num(0.4 * izz),
            num(0.6 * izz),
            num(izz)
        );
        for q in v {
            let _ = writeln!(s, "{} {} 0", num(len(q.x)), num(len(q.y)));
        }
        let _ = writeln!(s, "{}", num(len(2.0 * r)));
    };
    for (k, b) in bodies.iter().enumerate() {
        body(&mut s, k + 1, b.mass, b.inertia, &b.vertices, b.rounding);
    }
    for (k, ends) in walls.iter().enumerate() {
        // A frozen rod: never integrated, its inertia only has to be valid (a thin rod's).
        let half = 0.5 * (ends[1] - ends[0]);
        let inertia = wall_mass * (2.0 * half).length_squared() / 12.0;
        body(
            &mut s,
            bodies.len() + k + 1,
            wall_mass,
            inertia,
            &[-half, half],
            rw,
        );
    }
    s
}
