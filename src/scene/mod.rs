//! The scene: the user's document, as JSON.
//!
//! A [`Scene`] holds materials, discs, walls, generators and run settings. It is loaded and
//! checked here ([`Scene::from_json`], [`validate`]), compiled into a [`crate::sim::World`]
//! ([`build`]), and written back ([`Scene::to_json`]); a saved state of a run is a scene too
//! ([`state::capture`]), with positions, velocities, the time and the contact history filled in,
//! so it reopens, edits and continues. The format is documented in `docs/scene-format.md`.

pub mod build;
pub mod error;
mod locate;
mod overlaps;
pub mod polygons;
pub mod probes;
pub mod spline;
pub mod state;
pub mod validate;
mod wall;

pub use build::{build, build_with};
pub use error::SceneError;
pub use wall::{SplineWallSpec, WallShape, WallSpec};

use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Version of the format this build writes and reads.
pub const VERSION: u32 = 1;

/// The whole document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Format version; must be [`VERSION`].
    pub version: u32,
    /// Gravity (m/s^2).
    #[serde(default = "default_gravity")]
    pub gravity: DVec2,
    /// Run settings.
    #[serde(default)]
    pub settings: RunSettings,
    /// Materials by name.
    pub materials: BTreeMap<String, MaterialSpec>,
    /// Explicit parameters for pairs of materials, overriding the mixing rule.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pairs: Vec<PairSpec>,
    /// Discs placed one by one.
    #[serde(default)]
    pub discs: Vec<DiscSpec>,
    /// Walls.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// Lattice generators, expanded after `discs` in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub generators: Vec<GeneratorSpec>,
    /// Polygons placed one by one.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygons: Vec<polygons::PolygonSpec>,
    /// Random convex polygons on lattices, expanded after `polygons` in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon_generators: Vec<polygons::PolygonGeneratorSpec>,
    /// Voronoi fills of regions with polygons, expanded after the polygon generators.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub voronoi_fills: Vec<polygons::VoronoiSpec>,
    /// Probes recorded during a run, every `settings.probe_every` steps.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<probes::ProbeSpec>,
    /// Run state (time and contact history) of a saved run; absent in a fresh scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state: Option<StateSpec>,
}

fn default_gravity() -> DVec2 {
    DVec2::new(0.0, -9.81)
}

/// The default step as a fraction of the critical one: about 22 steps per undamped contact.
/// Velocity Verlet shortens a contact by `(w0 dt)^2 / 24` (`w0 dt = 2 DEFAULT_DT_SAFETY` at
/// most): 8e-4 here, within the 1e-3 that restitution and duration are held to (at 0.1 of the
/// critical step it is 1.7e-3). See docs/BENCHMARKS.md, "Speed against error".
pub const DEFAULT_DT_SAFETY: f64 = 0.07;

fn default_safety() -> f64 {
    DEFAULT_DT_SAFETY
}

fn default_true() -> bool {
    true
}

fn default_max_overlap() -> f64 {
    0.5
}

fn default_initial_overlap() -> f64 {
    0.05
}

/// Settings of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Time step (s); absent: `dt_safety` times the critical step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Fraction of the critical step used when `dt` is absent.
    #[serde(default = "default_safety")]
    pub dt_safety: f64,
    /// Allow a `dt` above the critical step (to study divergence).
    #[serde(default)]
    pub allow_unstable_dt: bool,
    /// `"clamped"` (no attraction, default) or `"tension"` (the dashpot may pull).
    #[serde(default)]
    pub normal_model: NormalModelSpec,
    /// Exact treatment of contact onset within a step (default on).
    #[serde(default = "default_true")]
    pub onset: bool,
    /// Divergence: largest overlap as a fraction of the smaller radius.
    #[serde(default = "default_max_overlap")]
    pub max_overlap: f64,
    /// Divergence: largest motion in one step as a fraction of the radius.
    #[serde(default = "default_max_overlap")]
    pub max_step_motion: f64,
    /// Divergence: largest speed (m/s); absent: no bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// Largest overlap allowed at the start, as a fraction of the smaller radius.
    #[serde(default = "default_initial_overlap")]
    pub max_initial_overlap: f64,
    /// Probes are sampled every this many steps.
    #[serde(default = "default_probe_every")]
    pub probe_every: u64,
    /// Damping beyond the contacts' dashpots; absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingSpec>,
    /// Neighbour-list skin as a fraction of the mean disc diameter; 0 detects every step.
    #[serde(default = "default_skin")]
    pub neighbour_skin: f64,
    /// Broad phase that builds the neighbour list.
    #[serde(default)]
    pub broad_phase: BroadPhaseSpec,
}

fn default_skin() -> f64 {
    0.1
}

/// The broad phase, as written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BroadPhaseSpec {
    /// NBS when the largest radius is at most twice the smallest, the hierarchy above.
    #[default]
    Auto,
    /// Munjiza's NBS, cells of the largest diameter.
    Nbs,
    /// A hierarchy of grids, one per size class.
    Hierarchical,
}

fn default_probe_every() -> u64 {
    100
}

fn default_ratio() -> f64 {
    0.5
}

/// A damping scheme, as written (see `sim::laws::damping`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DampingSpec {
    /// Cundall's local non-viscous damping, `F_d = -alpha |F| sign(v)` per component.
    Local {
        /// In [0, 1).
        alpha: f64,
    },
    /// Mass-proportional viscous damping, `F_d = -c m v`.
    Viscous {
        /// Coefficient (1/s).
        c: f64,
    },
    /// Rayleigh damping `C = a M + b K`, at the contact level.
    Rayleigh {
        /// `a` (1/s).
        mass: f64,
        /// `b` (s).
        stiffness: f64,
    },
    /// Adaptive viscous damping, one coefficient for all discs.
    AutoGlobal {
        /// Power absorbed over the rate of change of kinetic energy.
        #[serde(default = "default_ratio")]
        ratio: f64,
    },
    /// Adaptive viscous damping, one coefficient per disc.
    AutoLocal {
        /// Power absorbed over the rate of change of kinetic energy.
        #[serde(default = "default_ratio")]
        ratio: f64,
    },
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            dt: None,
            dt_safety: default_safety(),
            allow_unstable_dt: false,
            normal_model: NormalModelSpec::default(),
            onset: true,
            max_overlap: default_max_overlap(),
            max_step_motion: default_max_overlap(),
            max_speed: None,
            max_initial_overlap: default_initial_overlap(),
            probe_every: default_probe_every(),
            damping: None,
            neighbour_skin: default_skin(),
            broad_phase: BroadPhaseSpec::Auto,
        }
    }
}

/// The normal force model, as written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalModelSpec {
    /// Force clamped at zero.
    #[default]
    Clamped,
    /// Tension allowed.
    Tension,
}

/// A material.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Density (kg/m^3).
    pub density: f64,
    /// Normal stiffness (N/m).
    pub kn: f64,
    /// Tangential stiffness (N/m).
    pub kt: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Restitution, in (0, 1].
    pub restitution: f64,
    /// Rolling resistance coefficient; 0 (default) turns it off.
    #[serde(default)]
    pub rolling_friction: f64,
}

/// Explicit parameters for one pair of materials; absent values follow the mixing rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    /// The two material names.
    pub materials: [String; 2],
    /// Normal stiffness.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// Tangential stiffness.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kt: Option<f64>,
    /// Friction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Restitution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Rolling friction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_friction: Option<f64>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_zero_vec(v: &DVec2) -> bool {
    *v == DVec2::ZERO
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn is_zero_u32(x: &u32) -> bool {
    *x == 0
}

/// One disc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscSpec {
    /// Centre (m).
    pub pos: DVec2,
    /// Radius (m).
    pub radius: f64,
    /// Material name.
    pub material: String,
    /// Density (kg/m^3); absent: the material's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Velocity (m/s).
    #[serde(default, skip_serializing_if = "is_zero_vec")]
    pub vel: DVec2,
    /// Angular velocity (rad/s).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub omega: f64,
    /// Rotation angle (rad).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle: f64,
    /// A fixed disc never moves.
    #[serde(default, skip_serializing_if = "is_false")]
    pub fixed: bool,
    /// Layer tag (stratigraphy).
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub layer: u32,
    /// Force of the last evaluation (saved states only: the integrator's state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<DVec2>,
    /// Torque of the last evaluation (saved states only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
}

/// The kinds of wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// A segment `a`-`b`.
    Segment,
    /// A polyline through `points`, `closed` for a polygon.
    Polyline,
    /// An arc: `center`, `radius`, `start`, `sweep` (radians, counter-clockwise).
    Arc,
    /// A half-space: `point`, `normal`.
    Plane,
    /// A cubic spline through the control `points`, linearised into a polyline.
    Spline,
}

/// An end condition of an open spline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SplineEndSpec {
    /// Second derivative zero at the end.
    #[default]
    Natural,
    /// Tangent given by `start_tangent` / `end_tangent`.
    Clamped,
}

/// How a spline's parameter runs along its control points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ParametrisationSpec {
    /// Cumulative chord length: any shape (overhangs, loops, closed curves).
    #[default]
    Chord,
    /// Square root of the chord length: tighter around sharp turns.
    Centripetal,
    /// SAND's `y = F(x)`: x strictly increasing, the tridiagonal algorithm of the thesis.
    FunctionOfX,
}

/// Prescribed rigid motion of a wall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSpec {
    /// Velocity (m/s).
    #[serde(default)]
    pub velocity: DVec2,
    /// Angular velocity (rad/s) about `pivot`.
    #[serde(default)]
    pub omega: f64,
    /// Pivot of the rotation, in the wall's starting position.
    #[serde(default)]
    pub pivot: DVec2,
    /// Start of the motion (s).
    #[serde(default)]
    pub from: f64,
    /// End of the motion (s); absent: never.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
}

/// Lattice arrangement, as written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LatticeKindSpec {
    /// Square lattice.
    Regular,
    /// Hexagonal lattice.
    Dense,
}

/// A lattice generator (SAND's Figure 4.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorSpec {
    /// `"regular"` or `"dense"`.
    pub kind: LatticeKindSpec,
    /// Columns.
    pub n: usize,
    /// Rows.
    pub m: usize,
    /// Centre of the first disc.
    pub origin: DVec2,
    /// `[Rmin, Rmax]`.
    pub radius: [f64; 2],
    /// `[rho_min, rho_max]`; absent: the material's density.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<[f64; 2]>,
    /// Material name.
    pub material: String,
    /// Seed of the random radii and densities.
    #[serde(default)]
    pub seed: u64,
    /// Initial velocity of every disc.
    #[serde(default, skip_serializing_if = "is_zero_vec")]
    pub vel: DVec2,
    /// Layer tag of every disc.
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub layer: u32,
}

/// The state of a run in progress, in a saved scene.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    /// Simulated time (s).
    pub time: f64,
    /// Steps done.
    #[serde(default)]
    pub step: u64,
    /// Disc-disc contacts with their history.
    #[serde(default)]
    pub contacts: Vec<ContactSpec>,
    /// Disc-wall contacts with their history.
    #[serde(default)]
    pub wall_contacts: Vec<WallContactSpec>,
    /// Polygon contacts with their history.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub polygon_contacts: Vec<polygons::PolygonContactSpec>,
}

/// A disc-disc contact's history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// First disc (index in the scene's discs).
    pub i: usize,
    /// Second disc.
    pub j: usize,
    /// Tangential spring force (N).
    pub ft: f64,
    /// Rolling moment (N m).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mr: f64,
    /// Dashpot coefficient (N s/m).
    pub damp: f64,
    /// Normal force of the last step (N): the implicit rate of the next step starts from it.
    #[serde(rename = "fn", default)]
    pub normal_force: f64,
}

/// A disc-wall contact's history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallContactSpec {
    /// Disc index.
    pub disc: usize,
    /// Wall index.
    pub wall: usize,
    /// Segment of the wall (0 but for polylines).
    #[serde(default)]
    pub segment: usize,
    /// Tangential spring force (N).
    pub ft: f64,
    /// Tangential force applied at the last step (N): the spring plus Rayleigh's tangential
    /// dashpot, the wall's load being rebuilt from it. Absent: the spring alone (no Rayleigh
    /// damping, or a file written before it was saved).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ft_total: Option<f64>,
    /// Rolling moment (N m).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub mr: f64,
    /// Dashpot coefficient (N s/m).
    pub damp: f64,
    /// Normal force of the last step (N): the implicit rate of the next step starts from it.
    #[serde(rename = "fn", default)]
    pub normal_force: f64,
}

impl MaterialSpec {
    /// A sand-like material (2650 kg/m^3, kn 1e6 N/m, kt 5e5 N/m, friction 0.5, restitution
    /// 0.5): what a new document or a new material starts from.
    pub fn sand() -> Self {
        Self {
            density: 2650.0,
            kn: 1e6,
            kt: 5e5,
            friction: 0.5,
            restitution: 0.5,
            rolling_friction: 0.0,
        }
    }
}

impl GeneratorSpec {
    /// The core's lattice of this generator; `material_density` stands in for an absent
    /// density range.
    pub fn lattice(&self, material_density: f64) -> crate::sim::lattice::Lattice {
        use crate::sim::lattice::{Lattice, LatticeKind};
        Lattice {
            kind: match self.kind {
                LatticeKindSpec::Regular => LatticeKind::Regular,
                LatticeKindSpec::Dense => LatticeKind::Dense,
            },
            n: self.n,
            m: self.m,
            origin: self.origin,
            radius: self.radius,
            density: self.density.unwrap_or([material_density, material_density]),
            seed: self.seed,
        }
    }
}

impl DiscSpec {
    /// A disc at rest at `pos`, of `radius` and `material`, with the material's density.
    pub fn new(pos: DVec2, radius: f64, material: &str) -> Self {
        Self {
            pos,
            radius,
            material: material.to_string(),
            density: None,
            vel: DVec2::ZERO,
            omega: 0.0,
            angle: 0.0,
            fixed: false,
            layer: 0,
            force: None,
            torque: None,
        }
    }
}

impl Scene {
    /// A scene with nothing in it: no material, disc or wall, every setting at its default.
    pub fn empty() -> Self {
        // Parsed rather than written out, so that every field the format gains gets its default.
        Self::from_json(&format!("{{\"version\": {VERSION}, \"materials\": {{}}}}"))
            .expect("the empty scene parses")
    }

    /// Parses a scene from JSON text; syntax and type errors carry line and column, and the
    /// element they are in (`discs[3].pos`).
    pub fn from_json(text: &str) -> Result<Self, SceneError> {
        serde_json::from_str(text).map_err(|e| {
            // A file of another version fails on its new fields first: say why instead.
            #[derive(Deserialize)]
            struct Version {
                version: u32,
            }
            if let Ok(v) = serde_json::from_str::<Version>(text)
                && v.version != VERSION
            {
                return SceneError::invalid(
                    "version",
                    format!("this build reads version {VERSION}, got {}", v.version),
                );
            }
            let message = e.to_string();
            // serde_json ends its message with the position, which the error shows already.
            let message = match message.rsplit_once(" at line ") {
                Some((m, _)) => m.to_string(),
                None => message,
            };
            let at = wall::field_path(locate::path_at(text, e.line(), e.column()), &message);
            SceneError::Parse {
                line: e.line(),
                column: e.column().max(1),
                at,
                message: locate::plain_message(&message),
            }
        })
    }

    /// Reads and parses a scene file (not validated: see [`validate::validate`]). Only a
    /// regular file of at most [`crate::files::MAX_INPUT_BYTES`] is read.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        Self::load_bounded(path, crate::files::MAX_INPUT_BYTES)
    }

    /// [`Self::load`] with another size bound (bytes): a script's memory limit.
    pub fn load_bounded(path: &Path, max_bytes: u64) -> Result<Self, SceneError> {
        let text = crate::files::read_text(path, max_bytes).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json(&text)
    }

    /// The scene as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a scene always serialises")
    }

    /// Writes the scene to `path` through a temporary file and a rename, so that a crash never
    /// leaves half a file; no temporary file survives a failure, and only a regular file (or a
    /// new name) is replaced (see [`crate::files::write_atomic`]).
    pub fn save(&self, path: &Path) -> Result<(), SceneError> {
        crate::files::write_atomic(path, self.to_json().as_bytes()).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }
}
