//! Probes: measurements of a run, sampled every K steps (SAND extracted flow-depth and
//! velocity profiles and the path of a particle of interest; debris-flow users also need the
//! load on a barrier and the run-out).
//!
//! Each probe gives a row of named values per sample. Profiles give one value per bin.

use super::World;
use glam::DVec2;

/// A probe, in core terms.
#[derive(Clone, Debug, PartialEq)]
pub enum Probe {
    /// Flow depth along the line `from`-`to` (the bed): in each of `bins` bins along it, the
    /// height above the line of the highest moving disc's top (speed above `moving`).
    Depth {
        /// Start of the bed line.
        from: DVec2,
        /// End of the bed line.
        to: DVec2,
        /// Bins along it.
        bins: usize,
        /// Speed above which a disc counts as moving (m/s).
        moving: f64,
    },
    /// Velocity across the depth at the station `x = at` (discs whose centre is within
    /// `half_width` of it): mean velocity along x in each of `bins` height bins from `bottom`
    /// to `top`.
    Velocity {
        /// Abscissa of the station.
        at: f64,
        /// Half width of the window.
        half_width: f64,
        /// Lowest height.
        bottom: f64,
        /// Highest height.
        top: f64,
        /// Height bins.
        bins: usize,
    },
    /// A tracked disc: position, velocity, spin.
    Track {
        /// Disc index.
        disc: usize,
    },
    /// Kinetic energy, translational and rotational, and the elastic energy in the contacts.
    Energy,
    /// Mean coordination number (contacts per moving disc, each disc-disc contact counting
    /// for both discs).
    Coordination,
    /// Resultant contact force on a wall and its impulse since the start of the recording.
    WallForce {
        /// Wall index.
        wall: usize,
    },
    /// Run-out: the farthest point of any disc along `direction`.
    Front {
        /// Unit direction of the flow.
        direction: DVec2,
    },
}

impl Probe {
    /// Short name, for plots and file names.
    pub fn name(&self) -> &'static str {
        match self {
            Probe::Depth { .. } => "depth",
            Probe::Velocity { .. } => "velocity",
            Probe::Track { .. } => "track",
            Probe::Energy => "energy",
            Probe::Coordination => "coordination",
            Probe::WallForce { .. } => "wall_force",
            Probe::Front { .. } => "front",
        }
    }

    /// Names of the values of a sample.
    pub fn columns(&self) -> Vec<String> {
        match self {
            Probe::Depth { bins, .. } => (0..*bins).map(|k| format!("depth_{k}")).collect(),
            Probe::Velocity { bins, .. } => (0..*bins).map(|k| format!("vx_{k}")).collect(),
            Probe::Track { .. } => ["x", "y", "vx", "vy", "omega"].map(String::from).to_vec(),
            Probe::Energy => ["kinetic", "translational", "rotational", "elastic"]
                .map(String::from)
                .to_vec(),
            Probe::Coordination => vec!["coordination".into()],
            Probe::WallForce { .. } => ["fx", "fy", "impulse_x", "impulse_y"]
                .map(String::from)
                .to_vec(),
            Probe::Front { .. } => vec!["front".into()],
        }
    }

    /// Bin centres of a profile, along its axis (m), or `None` for a time series.
    pub fn bin_centres(&self) -> Option<Vec<f64>> {
        match *self {
            Probe::Depth { from, to, bins, .. } => {
                let len = from.distance(to);
                Some(
                    (0..bins)
                        .map(|k| (k as f64 + 0.5) * len / bins as f64)
                        .collect(),
                )
            }
            Probe::Velocity {
                bottom, top, bins, ..
            } => Some(
                (0..bins)
                    .map(|k| bottom + (k as f64 + 0.5) * (top - bottom) / bins as f64)
                    .collect(),
            ),
            _ => None,
        }
    }
}

/// Probes and what they recorded.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// The probes.
    pub probes: Vec<Probe>,
    /// Sample times (s).
    pub times: Vec<f64>,
    /// For each probe, its samples (one row per time).
    pub samples: Vec<Vec<Vec<f64>>>,
    impulse: Vec<DVec2>,
}

impl Recorder {
    /// A recorder of `probes`.
    pub fn new(probes: Vec<Probe>) -> Self {
        let n = probes.len();
        Self {
            probes,
            times: Vec::new(),
            samples: vec![Vec::new(); n],
            impulse: vec![DVec2::ZERO; n],
        }
    }

    /// Called after every step: integrates the wall impulses (a bounce lasts a few steps, so
    /// they cannot wait for the samples). The force of a step acts over it: `F dt`.
    pub fn after_step(&mut self, world: &World) {
        for (k, p) in self.probes.iter().enumerate() {
            if let Probe::WallForce { wall } = p
                && let Some(f) = world.wall_force.get(*wall)
            {
                self.impulse[k] += *f * world.settings.dt;
            }
        }
    }

    /// Takes a sample of every probe.
    pub fn sample(&mut self, world: &World) {
        self.times.push(world.time);
        for k in 0..self.probes.len() {
            let row = self.measure(k, world);
            self.samples[k].push(row);
        }
    }

    fn measure(&self, k: usize, w: &World) -> Vec<f64> {
        let d = &w.discs;
        match self.probes[k] {
            Probe::Depth {
                from,
                to,
                bins,
                moving,
            } => {
                let axis = (to - from).normalize_or_zero();
                let normal = axis.perp();
                let len = from.distance(to);
                let mut depth = vec![0.0f64; bins];
                for i in 0..d.len() {
                    if d.is_fixed(i) || d.vel[i].length() <= moving {
                        continue;
                    }
                    let rel = d.pos[i] - from;
                    let s = rel.dot(axis);
                    if !(0.0..len).contains(&s) {
                        continue;
                    }
                    let b = ((s / len * bins as f64) as usize).min(bins - 1);
                    depth[b] = depth[b].max(rel.dot(normal) + d.radius[i]);
                }
                depth
            }
            Probe::Velocity {
                at,
                half_width,
                bottom,
                top,
                bins,
            } => {
                let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
                for i in 0..d.len() {
                    let p = d.pos[i];
                    if (p.x - at).abs() > half_width || p.y < bottom || p.y >= top {
                        continue;
                    }
                    let b =
                        (((p.y - bottom) / (top - bottom) * bins as f64) as usize).min(bins - 1);
                    sum[b] += d.vel[i].x;
                    count[b] += 1;
                }
                sum.iter()
                    .zip(&count)
                    .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
                    .collect()
            }
            Probe::Track { disc } => {
                if disc >= d.len() {
                    return vec![f64::NAN; 5];
                }
                vec![
                    d.pos[disc].x,
                    d.pos[disc].y,
                    d.vel[disc].x,
                    d.vel[disc].y,
                    d.omega[disc],
                ]
            }
            Probe::Energy => {
                let (mut tr, mut rot) = (0.0, 0.0);
                for i in 0..d.len() {
                    if !d.is_fixed(i) {
                        tr += 0.5 * d.mass[i] * d.vel[i].length_squared();
                        rot += 0.5 * d.inertia(i) * d.omega[i] * d.omega[i];
                    }
                }
                vec![tr + rot, tr, rot, w.elastic_energy()]
            }
            Probe::Coordination => {
                let moving = (0..d.len()).filter(|&i| !d.is_fixed(i)).count().max(1);
                let ends = 2 * w.disc_contacts().len() + w.wall_contacts.len();
                vec![ends as f64 / moving as f64]
            }
            Probe::WallForce { wall } => {
                let f = w.wall_force.get(wall).copied().unwrap_or(DVec2::NAN);
                let j = self.impulse[k];
                vec![f.x, f.y, j.x, j.y]
            }
            Probe::Front { direction } => {
                let front = (0..d.len())
                    .map(|i| d.pos[i].dot(direction) + d.radius[i])
                    .fold(f64::NEG_INFINITY, f64::max);
                vec![front]
            }
        }
    }
}
