//! `sand`: a 2D Discrete Element Method (DEM) editor and viewer for granular flows.
//!
//! The crate follows SAND's cycle: particle geometry, contact detection, physical laws,
//! visualisation. Its modules depend on one another in one direction only:
//!
//! - [`sim`]: the DEM core (discs, walls, NBS contact detection, the Cundall-Strack law, the
//!   integrator). It knows nothing of files, Lua or the GUI.
//! - [`scene`]: the user's document (JSON): load, validate, save, and build a [`sim::World`].
//! - [`io`]: exports of a run (CSV frames).
//! - [`run`]: the headless run loop.
//! - [`replay`]: a run read back from LAMMPS dumps (frames, probes, exports).
//! - [`script`]: the Lua API (`sand.*`) over the scene, sandboxed.

pub mod app;
pub mod bench;
pub mod io;
pub mod replay;
pub mod run;
pub mod scene;
pub mod script;
pub mod sim;
