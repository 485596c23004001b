//! The DEM core: discs, walls, contact detection, the contact law and the integrator.
//!
//! The folders follow SAND's cycle, each phase of the step in its own (docs/ARCHITECTURE.md
//! maps the step to the files):
//!
//! - [`particles`]: the discs, their materials, and the per-disc cache the pair loop reads;
//! - [`walls`]: wall shapes, their primitives (segments, arcs, planes), closest points and the
//!   polyline joint rule, spline linearisation;
//! - [`detect`]: the broad phase (NBS, the hierarchy of grids, brute force), the Verlet list
//!   with its near list, the reach test and the pair geometry;
//! - [`laws`]: the Cundall-Strack contact law and the damping schemes;
//! - `forces`: the pair loop over the Verlet list (scalar, four-lane, the thread split) and the
//!   disc-wall contacts;
//! - `integrate`: velocity Verlet (its AVX2 drift apart), the critical time step;
//! - `simd`: the four-lane arithmetic the law is written over, and the AVX2 token.
//!
//! Nothing here touches a file, a Lua state or a display; a [`World`] is made by a
//! [`WorldBuilder`] (by `scene::build`, or by hand in tests) and advanced by [`World::step`].

mod builder;
pub mod detect;
pub mod error;
mod forces;
pub mod integrate;
pub mod lattice;
pub mod laws;
pub mod particles;
pub mod polygon;
mod polygon_step;
pub mod probes;
pub mod simd;
mod step;
pub mod walls;
pub mod world;

pub use detect::Broad;
pub use detect::contact::Contact;
pub use error::{Divergence, SimError};
pub use laws::damping::Damping;
pub use particles::discs::{DiscInit, Discs};
pub use particles::material::{ContactParams, Material, NormalModel, PairTable};
pub use particles::polygons::{PolygonInit, Polygons};
pub use polygon_step::{PolygonOverlap, polygon_overlap};
pub use simd::Kernel;
pub use walls::{Motion, Shape, Wall};
pub use world::{PhaseTimes, Settings, World, WorldBuilder};

/// 2D vectors in f64, as everywhere in the core.
pub use glam::DVec2;
