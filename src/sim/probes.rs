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
    /// A measurement circle (PFC's): porosity, coordination number, mean stress tensor and
    /// mean velocity of the discs inside (see [`measure_circle`]).
    Circle {
        /// Centre (m).
        center: DVec2,
        /// Radius (m).
        radius: f64,
    },
    /// The unbalanced-force ratio ([`unbalanced_ratio`]): how far from equilibrium.
    Unbalanced,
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
            Probe::Circle { .. } => "circle",
            Probe::Unbalanced => "unbalanced",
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
            Probe::Circle { .. } => CIRCLE_COLUMNS.map(String::from).to_vec(),
            Probe::Unbalanced => vec!["ratio".into()],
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

    /// Takes a sample of every probe at the end of a stretch of [`World::advance`]: the wall
    /// impulses are the World's own sums ([`World::wall_impulse`], which the run started from
    /// zero with the recording), the same sums, to the bit, as [`Self::after_step`] after
    /// every step would make.
    pub fn sample_stretch(&mut self, world: &World) {
        for (k, p) in self.probes.iter().enumerate() {
            if let Probe::WallForce { wall } = p {
                self.impulse[k] = world.wall_impulse().get(*wall).copied().unwrap_or_default();
            }
        }
        self.sample(world);
    }

    /// Takes a sample of every probe.
    pub fn sample(&mut self, world: &World) {
        self.times.push(world.time);
        for k in 0..self.probes.len() {
            let row = self.measure(k, world);
            self.samples[k].push(row);
        }
    }

    /// The row of probe `k` now. Long for one arm per kind of probe, each its own measure.
    fn measure(&self, k: usize, world: &World) -> Vec<f64> {
        let d = &world.discs;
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
                vec![tr + rot, tr, rot, world.elastic_energy()]
            }
            Probe::Coordination => {
                let moving = (0..d.len()).filter(|&i| !d.is_fixed(i)).count().max(1);
                let ends = 2 * world.disc_contacts().len() + world.wall_contacts.len();
                vec![ends as f64 / moving as f64]
            }
            Probe::WallForce { wall } => {
                let f = world.wall_force.get(wall).copied().unwrap_or(DVec2::NAN);
                let j = self.impulse[k];
                vec![f.x, f.y, j.x, j.y]
            }
            Probe::Front { direction } => {
                let front = (0..d.len())
                    .map(|i| d.pos[i].dot(direction) + d.radius[i])
                    .fold(f64::NEG_INFINITY, f64::max);
                vec![front]
            }
            Probe::Circle { center, radius } => {
                measure_circle(world, center, radius).row().to_vec()
            }
            Probe::Unbalanced => vec![unbalanced_ratio(world).unwrap_or(f64::NAN)],
        }
    }
}

/// Columns of a measurement circle's sample, in the order of [`CircleMeasure::row`].
pub const CIRCLE_COLUMNS: [&str; 9] = [
    "porosity",
    "coordination",
    "sxx",
    "syy",
    "sxy",
    "pressure",
    "vx",
    "vy",
    "discs",
];

/// What a measurement circle reads of the discs whose centres lie in it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CircleMeasure {
    /// Void fraction of the circle: one less the area of the discs inside it (each disc's
    /// exact intersection with the circle) over the circle's area.
    pub porosity: f64,
    /// Contacts per disc (centre inside), each disc-disc contact counting once for each of
    /// its discs inside and each wall contact once; NaN without a disc.
    pub coordination: f64,
    /// Mean stress (Pa, i.e. N/m over the unit thickness), tension positive, Love-Weber:
    /// `sigma = (1/A) sum_p sum_c (x_c - x_p) (x) f_c`, over the discs `p` whose centre is in
    /// the circle of area `A` and their contacts `c` at `x_c`, `f_c` the force on `p`; the
    /// symmetric part (`[xx, yy, xy]`). A disc-disc contact with both discs inside adds its
    /// branch vector times its force.
    pub stress: [f64; 3],
    /// Mean velocity of the discs inside (m/s), NaN without a disc.
    pub velocity: DVec2,
    /// Discs whose centre is inside.
    pub discs: usize,
}

impl CircleMeasure {
    /// The values as [`CIRCLE_COLUMNS`] names them; `pressure` is `-(sxx + syy) / 2`,
    /// positive in compression.
    pub fn row(&self) -> [f64; 9] {
        let [xx, yy, xy] = self.stress;
        [
            self.porosity,
            self.coordination,
            xx,
            yy,
            xy,
            -0.5 * (xx + yy),
            self.velocity.x,
            self.velocity.y,
            self.discs as f64,
        ]
    }
}

/// Area of the intersection of a disc of radius `r` and a circle of radius `big`, their
/// centres `d` apart (the lens of two circles): the sum of the two circular segments cut by
/// the common chord, each `rho^2 theta - x h` for the chord at distance `x` from the centre and
/// of half length `h`, `theta = atan2(h, x)` (an arc cosine loses the angle's digits when the
/// chord is short, as for a small disc on a large circle).
pub fn lens_area(d: f64, r: f64, big: f64) -> f64 {
    if d >= r + big {
        return 0.0;
    }
    if d <= (big - r).abs() {
        let m = r.min(big);
        return std::f64::consts::PI * m * m;
    }
    let k = (-d + r + big) * (d + r - big) * (d - r + big) * (d + r + big);
    let h = 0.5 * k.max(0.0).sqrt() / d;
    let segment = |rho: f64, x: f64| rho * rho * h.atan2(x) - x * h;
    segment(r, (d * d + r * r - big * big) / (2.0 * d))
        + segment(big, (d * d + big * big - r * r) / (2.0 * d))
}

/// The force of contact `c` on its disc `c.i`: the normal force along the normal (from `j`
/// to `i`) and the tangential force along the normal's perpendicular.
fn contact_force(c: &super::Contact) -> DVec2 {
    c.normal * c.normal_force + c.normal.perp() * c.ft
}

/// Measures the circle of centre `center` and radius `radius` (see [`CircleMeasure`]).
pub fn measure_circle(world: &World, center: DVec2, radius: f64) -> CircleMeasure {
    let d = &world.discs;
    let area = std::f64::consts::PI * radius * radius;
    let inside = |i: usize| d.pos[i].distance_squared(center) <= radius * radius;
    let (mut solid, mut n, mut vel) = (0.0, 0usize, DVec2::ZERO);
    for i in 0..d.len() {
        solid += lens_area(d.pos[i].distance(center), d.radius[i], radius);
        if inside(i) {
            n += 1;
            vel += d.vel[i];
        }
    }
    let (mut ends, mut s) = (0usize, [0.0f64; 4]);
    let mut add = |arm: DVec2, f: DVec2| {
        s[0] += arm.x * f.x;
        s[1] += arm.y * f.y;
        s[2] += arm.x * f.y;
        s[3] += arm.y * f.x;
    };
    for c in world.disc_contacts() {
        let (i, j) = (c.i as usize, c.j as usize);
        let f = contact_force(c);
        if inside(i) {
            ends += 1;
            add(c.point - d.pos[i], f);
        }
        if inside(j) {
            ends += 1;
            add(c.point - d.pos[j], -f);
        }
    }
    for c in &world.wall_contacts {
        let i = c.i as usize;
        if inside(i) {
            ends += 1;
            add(c.point - d.pos[i], contact_force(c));
        }
    }
    let per_disc = |x: f64| if n > 0 { x / n as f64 } else { f64::NAN };
    CircleMeasure {
        porosity: 1.0 - solid / area,
        coordination: per_disc(ends as f64),
        stress: [s[0] / area, s[1] / area, 0.5 * (s[2] + s[3]) / area],
        velocity: DVec2::new(per_disc(vel.x), per_disc(vel.y)),
        discs: n,
    }
}

/// The unbalanced-force ratio: the mean magnitude of the net force on the free discs (what
/// the last evaluation left unbalanced: contacts, gravity and damping) over the mean
/// magnitude of the contact forces (disc-disc and disc-wall). It tends to zero as a sample
/// settles (PFC's usual criterion is 1e-5 to 1e-3); `None` when there is no contact or no
/// free disc, where the ratio means nothing.
pub fn unbalanced_ratio(world: &World) -> Option<f64> {
    let d = &world.discs;
    let (mut net, mut free) = (0.0, 0usize);
    for i in 0..d.len() {
        if !d.is_fixed(i) {
            net += d.force[i].length();
            free += 1;
        }
    }
    let (mut total, mut count) = (0.0, 0usize);
    for c in world.disc_contacts().iter().chain(&world.wall_contacts) {
        total += contact_force(c).length();
        count += 1;
    }
    if free == 0 || count == 0 || total <= 0.0 {
        return None;
    }
    Some((net / free as f64) / (total / count as f64))
}
