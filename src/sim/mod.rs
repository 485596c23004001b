//! The DEM core: discs, walls, contact detection, the contact law and the integrator.
//!
//! Nothing here touches a file, a Lua state or a display; the [`World`] is built by
//! `scene::build` (or by hand in tests) and advanced by [`World::step`].

pub mod contact;
mod cpu;
pub mod damping;
pub mod detect;
pub mod discs;
pub mod error;
mod forces;
pub mod geometry;
mod integrate;
pub mod lattice;
pub mod material;
pub mod neighbours;
pub mod polygon;
pub mod polyline;
pub mod probes;
pub mod spline;
pub mod timestep;
pub mod walls;
pub mod world;

pub use damping::Damping;
pub use discs::Discs;
pub use error::{Divergence, SimError};
pub use material::{ContactParams, Material, NormalModel, PairTable};
pub use walls::{Motion, Shape, Wall};
pub use world::{PhaseTimes, Settings, World};

/// 2D vectors in f64, as everywhere in the core.
pub use glam::DVec2;
