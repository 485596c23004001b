//! Hard cases (issue 8): scenes where naive DEM codes explode, creep or tunnel. Each scene is in
//! `assets/scenes/hard/`, each test asserts the criterion of `docs/hard-cases.md` and prints
//! the measured figure (`cargo test --release --test hard_cases -- --nocapture`). The two
//! heaviest cases run at full size only with `--ignored`; a scaled variant runs in the suite.

mod common;
use common::rel;
use sand::scene::{DEFAULT_DT_SAFETY, Scene, SceneError, build};
use sand::sim::detect::{Candidates, Nbs, brute_force};
use sand::sim::{DVec2, Damping, SimError, World};
use serde_json::{Value, json};
use std::path::PathBuf;

fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/hard/{name}.json"))
}

/// A hard scene as JSON, for the tests to vary.
fn load(name: &str) -> Value {
    let text = std::fs::read_to_string(scene_path(name)).expect("hard scene exists");
    serde_json::from_str(&text).expect("hard scene is JSON")
}

fn try_world(v: &Value) -> Result<World, SceneError> {
    build(&serde_json::from_value::<Scene>(v.clone()).expect("scene parses"))
}

fn world(v: &Value) -> World {
    try_world(v).expect("hard scene builds")
}

/// Weight of the moving discs (N).
fn weight(w: &World) -> f64 {
    let d = &w.discs;
    (0..d.len())
        .filter(|&i| !d.is_fixed(i))
        .map(|i| d.mass[i])
        .sum::<f64>()
        * w.settings.gravity.length()
}

/// Kinetic plus contact-spring plus gravitational energy (J), the last from `y = 0`.
fn energy(w: &World) -> f64 {
    let d = &w.discs;
    let potential: f64 = (0..d.len())
        .filter(|&i| !d.is_fixed(i))
        .map(|i| -d.mass[i] * w.settings.gravity.dot(d.pos[i]))
        .sum();
    d.kinetic_energy() + w.elastic_energy() + potential
}

/// Gravitational energy of the moving discs above their lowest possible centres (J).
fn potential_above_floor(w: &World) -> f64 {
    let d = &w.discs;
    let g = w.settings.gravity.length();
    (0..d.len())
        .filter(|&i| !d.is_fixed(i))
        .map(|i| d.mass[i] * g * (d.pos[i].y - d.radius[i]).max(0.0))
        .sum()
}

fn critical_of(v: &Value) -> f64 {
    let mut probe = v.clone();
    probe["settings"]["dt"] = json!(1.0);
    probe["settings"]["allow_unstable_dt"] = json!(false);
    match try_world(&probe) {
        Err(SceneError::Sim(SimError::StepAboveCritical { critical, .. })) => critical,
        other => panic!("a 1 s step should be refused, got {other:?}"),
    }
}

fn diverged(r: Result<(), SimError>) -> sand::sim::Divergence {
    match r {
        Err(SimError::Diverged(d)) => d,
        other => panic!("expected a divergence, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------
// Stiff and light

#[test]
fn stiff_and_light_runs_stable_on_the_automatic_step() {
    let v = load("stiff_light");
    let mut w = world(&v);
    let (e0, wt) = (energy(&w), weight(&w));
    let mut gain: f64 = 0.0;
    // About 600 periods of a disc on its contact (w0 dt = 2 DEFAULT_DT_SAFETY, with the pair's
    // mass): long enough for any instability to grow by orders of magnitude, and for the
    // dashpots to settle the pile.
    let steps = (600.0 * std::f64::consts::TAU / (2.0 * DEFAULT_DT_SAFETY)) as u64;
    for _ in 0..steps {
        w.step().expect("stable on the automatic step");
        gain = gain.max(energy(&w) - e0);
    }
    let reaction = -w.wall_force[0].y;
    let r = 1e-4;
    eprintln!(
        "stiff_light: dt {:.3e} s, energy gain {:.3e} of m g r, floor reaction / weight - 1 = {:.3e}",
        w.settings.dt,
        gain / (wt * r),
        reaction / wt - 1.0
    );
    // Energy created, in units of the pile's weight times a radius: the dashpots only remove
    // energy, so any gain is the integrator's. 1e-6 of `W r` is far above rounding and far
    // below what an instability gives (it doubles the energy within a few steps).
    assert!(gain < 1e-6 * wt * r, "energy gained: {gain:e} J");
    // Settled: the floor carries the weight (side walls are frictionless); 1e-6 is the
    // residual of a pile damped over hundreds of periods.
    assert!(
        rel(reaction, wt) < 1e-6,
        "reaction {reaction} vs weight {wt}"
    );
}

#[test]
fn stiff_and_light_step_above_critical_is_refused() {
    let v = load("stiff_light");
    let critical = critical_of(&v);
    let mut above = v.clone();
    above["settings"]["dt"] = json!(1.1 * critical);
    match try_world(&above) {
        Err(SceneError::Sim(SimError::StepAboveCritical { dt, critical: c })) => {
            assert_eq!(c, critical);
            assert_eq!(dt, 1.1 * critical);
        }
        other => panic!("10% above critical must be refused, got {other:?}"),
    }
    let mut below = v.clone();
    below["settings"]["dt"] = json!(0.99 * critical);
    assert!(try_world(&below).is_ok(), "just below critical is accepted");
    eprintln!("stiff_light: critical step {critical:.4e} s");
}

/// A disc released at zero overlap on the floor, undamped (tension model, e = 1, no friction:
/// the critical step is exactly `2 sqrt(m / kn)`), run `steps` steps at `fraction` of the
/// critical step. Returns the deepest overlap over the static one, or None if it diverged.
fn grazing_bounce(fraction: f64, onset: bool, steps: usize) -> Option<f64> {
    let r = 1e-4;
    let mut v = json!({
        "version": 1, "gravity": [0.0, -9.81],
        "settings": {"normal_model": "tension", "onset": onset},
        "materials": {"m": common::material(1e9, 5e8, 0.0, 1.0, 2650.0)},
        "discs": [{"pos": [0.0, r], "radius": r, "material": "m"}],
        "walls": [{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0], "material": "m"}]
    });
    let critical = critical_of(&v);
    let m = common::disc_mass(r, 2650.0);
    assert!(rel(critical, 2.0 * (m / 1e9).sqrt()) < 1e-12);
    v["settings"]["dt"] = json!(fraction * critical);
    v["settings"]["allow_unstable_dt"] = json!(fraction > 1.0);
    let mut w = world(&v);
    let mut deepest: f64 = 0.0;
    for _ in 0..steps {
        w.step().ok()?;
        deepest = deepest.max(r - w.discs.pos[0].y);
    }
    Some(deepest / (m * 9.81 / 1e9))
}

/// The refusal line is the real stability limit of the integrator: plain velocity Verlet
/// (onset off) is bounded at 0.98 of it and unstable at 1.1 of it, when allowed. With the
/// onset treatment on (the default), the automatic step is bounded too.
#[test]
fn stiff_and_light_critical_step_is_the_true_limit() {
    // Released at rest at zero overlap, the exact motion swings to twice the static overlap,
    // and a stable Verlet orbit never passes its starting point (the modified energy is
    // conserved): 2 (1 + 1e-4) leaves room for the kink of the law at zero overlap only.
    let plain = grazing_bounce(0.98, false, 10_000).expect("stable below critical");
    assert!(
        plain < 2.0 * (1.0 + 1e-4),
        "plain Verlet at 0.98 critical swings {plain}"
    );
    // Above it the oscillation grows geometrically while the disc is in contact; the disc then
    // leaves the floor, so the growth saturates in bounces (measured: ~6e4 static overlaps at
    // 1.02 to 2 times critical) rather than in a numerical overflow. 1e3 separates the two.
    let above = grazing_bounce(1.1, false, 10_000);
    assert!(
        above.is_none_or(|s| s > 1e3),
        "1.1 critical stays bounded: {above:?}"
    );
    // 1e5 steps at 0.1 of critical (above the automatic step) with onset on: about 3,000 bounces at the grazing point.
    let auto = grazing_bounce(0.1, true, 100_000).expect("stable at 0.1 of critical");
    assert!(
        auto < 2.0 * (1.0 + 1e-4),
        "onset at 0.1 critical swings {auto}"
    );
    eprintln!(
        "stiff_light grazing bounce: plain Verlet at 0.98 critical {plain:.7}, at 1.1 {above:?}, \
         onset at 0.1 {auto:.7}"
    );
}

/// Measures (does not assert) the stability of the onset treatment near the critical step,
/// for docs/hard-cases.md: it is not that of plain Verlet.
#[test]
#[ignore = "a measurement for the documentation"]
fn onset_treatment_near_the_critical_step() {
    for fraction in [0.1, 0.5, 0.8, 0.9, 0.95, 0.98] {
        let swing = grazing_bounce(fraction, true, 100_000);
        eprintln!("onset on, {fraction} of critical: swing {swing:?} static overlaps");
    }
}

// ---------------------------------------------------------------------------------------
// Wide size ratio

fn detect(w: &World, margin: f64, nbs: bool) -> Candidates {
    let input = w.detect_input(margin);
    let mut out = Candidates::default();
    if nbs {
        Nbs::new().detect(&input, &mut out);
    } else {
        brute_force(&input, &mut out);
    }
    out.sort();
    out
}

#[test]
fn wide_size_ratio_contacts_match_brute_force_and_floor_carries_the_weight() {
    let mut w = world(&load("wide_ratio"));
    let d = &w.discs;
    let ratio = d.max_radius() / d.radius.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(rel(ratio, 20.0) < 1e-12, "Rmax/Rmin = {ratio}");
    let mut checks = 0;
    while w.time < 1.5 {
        w.step().unwrap();
        if w.steps.is_multiple_of(1000) {
            checks += 1;
            for margin in [0.0, 1e-4] {
                assert_eq!(
                    detect(&w, margin, true),
                    detect(&w, margin, false),
                    "step {}",
                    w.steps
                );
            }
            // Every touching pair is a contact of the world, and nothing else is (a contact
            // may start within the step: its gap is below the detection margin).
            let touching = detect(&w, 0.0, false);
            let mut kept: Vec<[u32; 2]> = w.disc_contacts().iter().map(|c| [c.i, c.j]).collect();
            kept.sort();
            for pair in &touching.discs {
                assert!(kept.binary_search(pair).is_ok(), "contact {pair:?} lost");
            }
            // A contact with a gap is one that closes within the half step around now: its
            // gap is below the pair's approach over that time (twice that, for the change of
            // velocity between the prediction and the end of the step).
            let v = &w.discs.vel;
            for c in w.disc_contacts() {
                let approach =
                    (v[c.i as usize].length() + v[c.j as usize].length()) * w.settings.dt;
                assert!(-c.overlap <= approach, "far contact {c:?}");
            }
        }
    }
    let (reaction, wt) = (-w.wall_force[0].y, weight(&w));
    eprintln!(
        "wide_ratio: {} discs, {checks} checks, floor reaction / weight - 1 = {:.3e}, KE {:.3e} J",
        w.discs.len(),
        reaction / wt - 1.0,
        w.discs.kinetic_energy()
    );
    // Side walls are frictionless, so only the floor can hold the pile up; the tolerance is the
    // remaining unbalanced force of a pile settled by local damping for 1.5 s (its kinetic
    // energy is then ~1e-23 J): 1e-9 leaves room for rounding and none for a lost contact.
    assert!(
        rel(reaction, wt) < 1e-9,
        "reaction {reaction} vs weight {wt}"
    );
}

// ---------------------------------------------------------------------------------------
// Fast impact on a thin wall

#[test]
fn fast_impact_on_a_thin_wall_never_tunnels() {
    let v = load("fast_impact");
    let mut w = world(&v);
    let (r, speed, e) = (0.01, 100.0, 0.8);
    let m = w.discs.mass[0];
    let mut in_contact = 0;
    let mut deepest: f64 = 0.0;
    for _ in 0..2000 {
        w.step().unwrap();
        let x = w.discs.pos[0].x;
        assert!(x < 0.0, "the centre reached the wall at step {}", w.steps);
        deepest = deepest.max(x + r);
        in_contact += usize::from(!w.wall_contacts.is_empty());
    }
    let rebound = -w.discs.vel[0].x / speed;
    let bound = speed * (m / 1e10).sqrt();
    eprintln!(
        "fast_impact: dt {:.3e} s ({:.4} r per step), {in_contact} steps in contact, deepest \
         overlap {:.4} r, restitution {rebound:.5}",
        w.settings.dt,
        speed * w.settings.dt / r,
        deepest / r
    );
    // The undamped overlap `v sqrt(m / kn)` bounds the damped one.
    assert!(deepest < bound, "overlap {deepest} beyond {bound}");
    // The contact lasts ~t_c / dt = pi sqrt(m / kn) / dt steps: about 15 at a tenth of the
    // critical step; it must be seen at each of them, not skipped.
    assert!(in_contact >= 10, "contact seen in {in_contact} steps only");
    // The clamped law's exact restitution is the material's; the onset treatment leaves
    // ~5e-4 (README); 2e-3 allows for the coarse sampling of a 15-step contact.
    assert!(rel(rebound, e) < 2e-3, "restitution {rebound}");
}

#[test]
fn fast_moving_wall_pushes_and_never_passes_a_disc() {
    let mut v = load("fast_impact");
    v["discs"][0]["vel"] = json!([0.0, 0.0]);
    v["walls"][0]["a"] = json!([0.02, -0.05]);
    v["walls"][0]["b"] = json!([0.02, 0.05]);
    v["walls"][0]["motion"] = json!({"velocity": [-100.0, 0.0]});
    let mut w = world(&v);
    for _ in 0..2000 {
        w.step().unwrap();
        let wall_x = 0.02 - 100.0 * w.time;
        assert!(
            w.discs.pos[0].x < wall_x,
            "wall passed the disc at step {}",
            w.steps
        );
    }
    let out = -w.discs.vel[0].x;
    eprintln!("fast_impact (moving wall): disc leaves at {out:.3} m/s");
    // A moving wall of infinite mass: the disc leaves at (1 + e) v_wall; the same 2e-3 as above.
    assert!(rel(out, 180.0) < 2e-3, "{out}");
}

#[test]
fn fast_impact_on_a_soft_wall_stops_before_the_centre_crosses() {
    // kn 1e6: the overlap needed to stop the disc, v sqrt(m/kn) = 9 radii, cannot exist. On the
    // automatic step (a tenth of critical) the disc would move 1.4 radii per step: refused
    // before the run. On a step short enough to follow it, the run must stop (max_overlap)
    // while the contact is held, before the centre crosses the wall.
    let mut v = load("fast_impact");
    v["materials"]["grain"]["kn"] = json!(1e6);
    v["materials"]["grain"]["kt"] = json!(5e5);
    let message = try_world(&v).expect_err("refused").to_string();
    assert!(message.starts_with("discs[0].vel"), "{message}");
    v["settings"]["dt"] = json!(2e-5);
    let mut w = world(&v);
    let d = diverged((0..10_000).try_for_each(|_| w.step()));
    eprintln!("fast_impact (soft): {message}; on dt = 2e-5 s: {d}");
    assert_eq!(d.disc, 0);
    assert!(d.reason.contains("overlap"), "{}", d.reason);
    assert!(w.discs.pos[0].x < 0.0, "the centre crossed before the stop");
    assert_eq!(w.wall_contacts.len(), 1, "the contact is held at the stop");
}

#[test]
fn fast_impact_with_too_long_a_step_is_refused_before_the_run() {
    let mut v = load("fast_impact");
    v["materials"]["grain"]["kn"] = json!(1e6);
    v["materials"]["grain"]["kt"] = json!(5e5);
    // Below the critical step (1.4e-3 s) but 100 m/s moves the disc 10 radii per step.
    v["settings"]["dt"] = json!(1e-3);
    let message = try_world(&v).expect_err("refused").to_string();
    eprintln!("fast_impact (long step): {message}");
    assert!(message.starts_with("discs[0].vel"), "{message}");
    assert!(message.contains("of its radius in one step"), "{message}");
    // The same for a wall moving that fast.
    v["discs"][0]["vel"] = json!([0.0, 0.0]);
    v["walls"][0]["motion"] = json!({"velocity": [-100.0, 0.0]});
    let message = try_world(&v).expect_err("refused").to_string();
    assert!(message.starts_with("walls[0].motion"), "{message}");
}

// ---------------------------------------------------------------------------------------
// Initial overlaps

#[test]
fn initial_overlaps_are_refused_with_the_pairs() {
    let message = try_world(&load("initial_overlaps"))
        .expect_err("refused")
        .to_string();
    eprintln!("initial_overlaps: {message}");
    for pair in [
        "discs 0 and 1 by 30.0%",
        "discs 1 and 2 by 38.8%",
        "disc 2 and wall 0 by 10.0%",
    ] {
        assert!(message.contains(pair), "{pair} not in: {message}");
    }
    assert!(!message.contains("disc 3"), "{message}");
}

#[test]
fn accepted_initial_overlaps_release_no_more_than_their_stored_energy() {
    let mut v = load("initial_overlaps");
    v["settings"]["max_initial_overlap"] = json!(0.4);
    let mut w = world(&v);
    let e0 = energy(&w);
    let stored = w.elastic_energy();
    let mut fastest: f64 = 0.0;
    let mut gain: f64 = 0.0;
    while w.time < 0.5 {
        w.step().expect("no explosion");
        gain = gain.max(energy(&w) - e0);
        fastest = fastest.max(w.discs.vel.iter().map(|v| v.length()).fold(0.0, f64::max));
    }
    // All the stored spring energy given to the lightest disc alone, plus its fall: the
    // largest speed energy conservation allows.
    let m = w.discs.mass[0];
    let bound = (2.0 * (stored + gain.max(0.0)) / m + 2.0 * 9.81 * 0.002).sqrt();
    eprintln!(
        "initial_overlaps: stored {stored:.4e} J, largest speed {fastest:.4} m/s (energy bound \
         {bound:.4}), energy gain {:.3e} of the stored",
        gain / stored
    );
    // The onset treatment keeps collisions energy-neutral on average; a release may gain a
    // little in one step, bounded here by 1e-3 of the stored energy.
    assert!(gain < 1e-3 * stored, "energy gained {gain:e} J");
    assert!(fastest < bound);
}

// ---------------------------------------------------------------------------------------
// Static pile

/// Settles a pile with its local damping for `settle_s` seconds, then turns damping off and runs `steps` more.
/// Returns (largest displacement / radius, largest kinetic / potential energy).
fn creep(mut v: Value, n: usize, m: usize, settle_s: f64, steps: usize) -> (f64, f64) {
    v["generators"][0]["n"] = json!(n);
    v["generators"][0]["m"] = json!(m);
    let width = 2.0 * n as f64 * 0.005 + 0.005 + 0.001;
    v["walls"][2]["point"] = json!([width, 0.0]);
    let mut w = world(&v);
    while w.time < settle_s {
        w.step().unwrap();
    }
    w.settings.damping = Damping::None;
    let start = w.discs.pos.clone();
    let r_min = w.discs.radius.iter().copied().fold(f64::INFINITY, f64::min);
    let pe = potential_above_floor(&w);
    let (mut moved, mut ke): (f64, f64) = (0.0, 0.0);
    for k in 0..steps {
        w.step().unwrap();
        if k % 100 == 0 || k + 1 == steps {
            ke = ke.max(w.discs.kinetic_energy() / pe);
        }
    }
    for (a, b) in start.iter().zip(&w.discs.pos) {
        moved = moved.max(a.distance(*b) / r_min);
    }
    (moved, ke)
}

fn check_pile(name: &str, n: usize, m: usize, settle_s: f64, steps: usize) {
    let (moved, ke) = creep(load(name), n, m, settle_s, steps);
    eprintln!(
        "{name} {n}x{m}: largest displacement {moved:.3e} r, KE/PE {ke:.3e} over {steps} steps"
    );
    // The criteria of the issue: no displacement above 1e-6 of a radius, and kinetic energy
    // below 1e-12 of the potential energy (a pile creeping at 1e-6 r per 1e5 steps has
    // KE/PE ~ 1e-20: the bound only catches real motion, rattlers, or an instability).
    assert!(moved < 1e-6, "creep: {moved:e} radii");
    assert!(ke < 1e-12, "KE/PE {ke:e}");
}

// Scaled: 10 x 10 discs (ten layers, a tenth of the full depth and load), over the full
// 1e5 steps, since creep accumulates with time; the contact network and its law are the
// same as in the full pile, only shallower.
#[test]
fn static_pile_does_not_creep() {
    check_pile("static_pile", 10, 10, 2.0, 100_000);
}

#[test]
fn static_pile_with_rolling_friction_does_not_creep() {
    check_pile("static_pile_rolling", 10, 10, 2.0, 100_000);
}

#[test]
#[ignore = "10,000 discs over 1e5 steps: minutes on two cores"]
fn static_pile_full_size_does_not_creep() {
    check_pile("static_pile", 100, 100, 2.0, 100_000);
}

#[test]
#[ignore = "10,000 discs over 1e5 steps: minutes on two cores"]
fn static_pile_full_size_with_rolling_friction_does_not_creep() {
    check_pile("static_pile_rolling", 100, 100, 2.0, 100_000);
}

// ---------------------------------------------------------------------------------------
// Corners and vertices

/// Runs `w` to `t_end`, returns the largest energy gain over the start (J), calling `each`.
fn run_watching(w: &mut World, t_end: f64, mut each: impl FnMut(&World)) -> f64 {
    let e0 = energy(w);
    let mut gain: f64 = 0.0;
    while w.time < t_end {
        w.step().unwrap();
        gain = gain.max(energy(w) - e0);
        each(w);
    }
    gain
}

/// Net force on disc `i` from its contacts plus gravity, as the contact lists give it (N).
fn net_force(w: &World, i: usize) -> DVec2 {
    let mut f = w.settings.gravity * w.discs.mass[i];
    for c in w.wall_contacts.iter().filter(|c| c.i as usize == i) {
        f += c.normal * c.fn_ + c.normal.perp() * c.ft;
    }
    for c in w.disc_contacts() {
        let s = if c.i as usize == i {
            1.0
        } else if c.j as usize == i {
            -1.0
        } else {
            0.0
        };
        f += (c.normal * c.fn_ + c.normal.perp() * c.ft) * s;
    }
    f
}

// A gain of 1e-9 m g r is rounding: a spurious corner force doing work would give the order of
// the elastic energy of the contact, (m g)^2 / kn ~ 1e-5 m g r here.
const SPURIOUS: f64 = 1e-9;

#[test]
fn disc_in_a_30_degree_v_groove() {
    let mut w = world(&load("v_groove"));
    let (r, wt) = (0.01, weight(&w));
    let gain = run_watching(&mut w, 1.0, |w| assert_eq!(w.wall_contacts.len(), 2));
    let exact = wt / (2.0 * 15f64.to_radians().sin());
    let fns: Vec<f64> = w.wall_contacts.iter().map(|c| c.fn_).collect();
    let net = net_force(&w, 0);
    eprintln!(
        "v_groove: normal forces {:.6} {:.6} N (closed form {exact:.6}), net {:.2e} N, x {:.1e}, \
         gain {:.1e} m g r",
        fns[0],
        fns[1],
        net.length(),
        w.discs.pos[0].x,
        gain / (wt * r)
    );
    // Frictionless wedge: N = m g / (2 sin 15 deg), each flank. The overlap tilts nothing (the
    // geometry is symmetric), so only the settling residual remains: 1e-6.
    for f in fns {
        assert!(rel(f, exact) < 1e-6, "{f} vs {exact}");
    }
    assert!(net.length() < 1e-6 * wt);
    assert!(w.discs.pos[0].x.abs() < 1e-12, "pushed sideways");
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

#[test]
fn disc_on_a_convex_polyline_vertex() {
    let mut w = world(&load("polyline_vertex"));
    let (r, wt) = (0.01, weight(&w));
    let gain = run_watching(&mut w, 1.0, |w| assert_eq!(w.wall_contacts.len(), 1));
    let reaction = -w.wall_force[0];
    eprintln!(
        "polyline_vertex: reaction / weight - 1 = {:.2e}, x {:.1e}, gain {:.1e} m g r",
        reaction.y / wt - 1.0,
        w.discs.pos[0].x,
        gain / (wt * r)
    );
    // On the apex of a roof (slopes 30 deg): one contact (the vertex counted once), normal
    // vertical, so no sideways push at all: an unstable balance that holds exactly.
    assert!(rel(reaction.y, wt) < 1e-6 && reaction.x.abs() < 1e-12 * wt);
    assert!(w.discs.pos[0].x.abs() < 1e-12);
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

#[test]
fn disc_on_a_joint_of_a_spline_of_1000_segments() {
    let v = load("spline_joint");
    let mut w = world(&v);
    let segments = w.wall_prims[0].len();
    // The linearisation bisects adaptively, so the count comes in steps: about 1,000.
    assert!((1000..=1300).contains(&segments), "{segments} segments");
    // The joint nearest the valley floor, and the disc placed on it along the bisector.
    let ends: Vec<(DVec2, DVec2)> = w
        .prims
        .iter()
        .map(|p| match p.shape {
            sand::sim::walls::PrimShape::Segment { a, b } => (a, b),
            _ => unreachable!("a spline is segments"),
        })
        .collect();
    let k = (0..ends.len() - 1)
        .min_by(|&a, &b| ends[a].1.x.abs().total_cmp(&ends[b].1.x.abs()))
        .unwrap();
    let joint = ends[k].1;
    let normal = |(a, b): (DVec2, DVec2)| (b - a).normalize().perp();
    let bisector = (normal(ends[k]) + normal(ends[k + 1])).normalize();
    let r = 0.01;
    w.discs.pos[0] = joint + bisector * r;
    let wt = weight(&w);
    let gain = run_watching(&mut w, 2.0, |w| {
        assert_eq!(w.wall_contacts.len(), 1, "one contact at t = {}", w.time)
    });
    let reaction = -w.wall_force[0];
    eprintln!(
        "spline_joint: {segments} segments, joint at x = {:.2e}, reaction / weight - 1 = {:.2e}, \
         drift {:.2e} r, gain {:.1e} m g r",
        joint.x,
        reaction.y / wt - 1.0,
        w.discs.pos[0].distance(joint + bisector * r) / r,
        gain / (wt * r)
    );
    // One contact at each step (never two across the joint), and at rest the reaction is the
    // weight (1e-6: settling residual).
    assert!(rel(reaction.length(), wt) < 1e-6);
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

#[test]
fn disc_squeezed_between_a_wall_and_a_fixed_disc() {
    let mut w = world(&load("squeeze"));
    let (r, wt) = (0.01, weight(&w));
    // Placed touching both: after the first steps it keeps both contacts.
    let gain = run_watching(&mut w, 1.0, |w| {
        if w.time > 0.01 {
            assert_eq!(w.wall_contacts.len() + w.disc_contacts().len(), 2)
        }
    });
    let wall = w.wall_contacts[0].fn_;
    let n = w.disc_contacts()[0].normal
        * if w.disc_contacts()[0].i == 1 {
            1.0
        } else {
            -1.0
        };
    let measured_closed = wt * n.x.abs() / n.y;
    // Rigid geometry: centres 0.03 apart, 0.015 apart in x, so the normal is at 60 degrees.
    let rigid = wt / 60f64.to_radians().tan();
    let net = net_force(&w, 1);
    eprintln!(
        "squeeze: wall force {wall:.6} N, m g cot(phi) {measured_closed:.6} (rigid {rigid:.6}), \
         net {:.1e} N, gain {:.1e} m g r",
        net.length(),
        gain / (wt * r)
    );
    // Frictionless balance: N_wall = m g cot(phi) with the measured normal (1e-6: settling
    // residual); against the rigid angle, the overlaps (~m g / kn ~ 1e-3 r) shift phi by
    // ~1e-3 r / 0.03, hence 1e-3.
    assert!(rel(wall, measured_closed) < 1e-6);
    assert!(rel(wall, rigid) < 1e-3);
    assert!(net.length() < 1e-6 * wt);
    assert!(gain < SPURIOUS * wt * r, "energy created: {gain:e}");
}

// ---------------------------------------------------------------------------------------
// Moving walls

/// Asserts every disc centre lies in `[x0, x1] x [0, top(t)]`.
fn inside(w: &World, x0: f64, x1: f64, top: f64) {
    for (i, p) in w.discs.pos.iter().enumerate() {
        assert!(
            p.x > x0 && p.x < x1 && p.y > 0.0 && p.y < top,
            "disc {i} outside the container at step {}: {p}",
            w.steps
        );
    }
}

#[test]
fn gate_lifted_at_speed_keeps_every_disc_in_the_box() {
    let mut w = world(&load("gate_lift"));
    while w.time < 1.0 {
        w.step().unwrap();
        inside(&w, 0.0, 0.5, 0.3);
    }
    let out = w.discs.pos.iter().filter(|p| p.x > 0.1).count();
    eprintln!(
        "gate_lift: {out} of {} discs passed the gate",
        w.discs.len()
    );
    assert!(out > w.discs.len() / 4, "the gate opened: {out} discs out");
}

#[test]
fn piston_compressing_a_pile_keeps_every_disc_in_the_box() {
    let mut w = world(&load("piston"));
    let piston = |t: f64| 0.1 - 0.2 * (t.min(0.31) - 0.1).max(0.0);
    let wt = weight(&w);
    // The vertical balance over the last 0.1 s, step by step: its mean is the change of the
    // pile's vertical momentum over that time, which is small once the pile is at rest.
    let (mut balance, mut samples, mut lid_sum) = (0.0, 0.0, 0.0);
    while w.time < 0.8 {
        w.step().unwrap();
        inside(&w, 0.0, 0.106, piston(w.time));
        if w.time > 0.7 {
            let (floor, lid) = (-w.wall_force[0].y, w.wall_force[3].y);
            balance += floor - lid - wt;
            lid_sum += lid;
            samples += 1.0;
        }
    }
    let (balance, lid) = (balance / samples, lid_sum / samples);
    let top = (0..w.discs.len())
        .map(|i| w.discs.pos[i].y + w.discs.radius[i])
        .fold(0.0, f64::max);
    eprintln!(
        "piston: top of the pile {top:.5} m, piston at {:.5} m",
        piston(w.time)
    );
    eprintln!(
        "piston: piston load {lid:.3} N ({:.1} weights), mean (floor - piston - weight) / weight \
         over the last 0.1 s = {:.2e}",
        lid / wt,
        balance / wt
    );
    assert!(lid > wt, "the piston compresses the pile");
    // Frictionless side walls: the floor carries the weight and the piston's load. 1e-4 of the
    // weight over 0.1 s is a change of vertical speed of 1e-5 m/s of the whole pile, 0.4 s after
    // the piston stopped (one instant may be further off: the pile still rings).
    assert!((balance / wt).abs() < 1e-4, "{:.3e}", balance / wt);
}

// ---------------------------------------------------------------------------------------
// Long elastic run

/// Largest relative energy error of an elastic frictionless gas over `steps` steps, at the
/// steps when no contact is active (where velocity Verlet's sampled energy and its modified
/// energy agree); the largest over a sample every 100 steps, contacts included; and whether
/// the steps without contact were many and spread through the run.
fn gas_error(name: &str, steps: u64) -> (f64, f64, bool) {
    let mut w = world(&load(name));
    let e0 = energy(&w);
    let (mut free, mut any): (f64, f64) = (0.0, 0.0);
    let (mut samples, mut last) = (0, 0);
    for k in 0..steps {
        w.step().unwrap();
        let quiet = w.contact_count() == 0;
        if quiet || k % 100 == 0 {
            let err = rel(energy(&w), e0);
            if k % 100 == 0 {
                any = any.max(err);
            }
            if quiet {
                free = free.max(err);
                samples += 1;
                last = k;
            }
        }
    }
    eprintln!(
        "{name}: {} discs, {steps} steps, largest energy error {free:.3e} over {samples} \
         steps without contact (the last at step {last}), {any:.3e} over all samples",
        w.discs.len()
    );
    (free, any, samples > 100 && last > steps * 9 / 10)
}

// Scaled: 100 discs for 1e5 steps (20 s of gas at 0.2 m/s in a 0.2 m box, some 50 collisions
// per disc) against the full 1,000 discs for 1e6 steps. Velocity Verlet keeps a modified
// energy; the sampled one departs from it only during contacts, by about (w0 dt)^2 / 8 ~ 5e-3
// of their energy, so the drift is read where no contact is active. The onset treatment leaves
// an error per collision of either sign, which adds up as a random walk: relative to the
// total, N collisions of N discs give the same order whatever N, and ten times more steps ~3
// times more. Bounds: 1e-3 here, 1e-2 full.
#[test]
fn elastic_gas_keeps_its_energy() {
    let (worst, _, spread) = gas_error("elastic_gas_small", 100_000);
    assert!(spread, "steps without contact through the run");
    assert!(worst < 1e-3, "energy error {worst:e}");
}

#[test]
#[ignore = "1,000 discs over 1e6 steps: minutes on two cores"]
fn elastic_gas_full_size_keeps_its_energy() {
    // A thousand discs are rarely all apart: every 100th step, contacts included.
    let (_, worst, _) = gas_error("elastic_gas", 1_000_000);
    assert!(worst < 1e-2, "energy error {worst:e}");
}

// ---------------------------------------------------------------------------------------
// Divergence

#[test]
fn divergence_reports_step_disc_and_reason() {
    let v = load("divergence");
    let critical = critical_of(&json!({
        "version": 1, "gravity": v["gravity"], "materials": v["materials"],
        "discs": v["discs"], "walls": v["walls"]
    }));
    let mut w = world(&v);
    assert!(
        w.settings.dt > 2.0 * critical,
        "the step is forced above critical"
    );
    let d = diverged((0..1000).try_for_each(|_| w.step()));
    eprintln!(
        "divergence: dt / critical = {:.2}: {d}",
        w.settings.dt / critical
    );
    assert!(d.step > 0 && d.step < 1000 && d.disc < 3);
    assert!(!d.reason.is_empty());
}

#[test]
fn divergence_keeps_the_frames_already_written() {
    let dir = std::env::temp_dir().join(format!("sand_hard_divergence_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sand"))
        .args([
            "run",
            scene_path("divergence").to_str().unwrap(),
            "--steps",
            "1000",
        ])
        .args(["--every", "2", "--out", dir.to_str().unwrap(), "--quiet"])
        .output()
        .expect("sand runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    let step: u64 = stderr
        .split("diverged at step ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in {stderr}"));
    assert!(stderr.contains("disc ") && stderr.contains(':'), "{stderr}");
    // Frame 0 at the start, then one every 2 steps completed before the failing one.
    let expected = 1 + (step - 1) / 2;
    let mut frames: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    frames.sort();
    eprintln!(
        "divergence (CLI): {} frames kept: {}",
        frames.len(),
        stderr.trim()
    );
    assert_eq!(frames.len() as u64, expected, "{frames:?}");
    for f in &frames {
        assert_eq!(
            f.extension().unwrap(),
            "csv",
            "no temporary file left: {f:?}"
        );
        let text = std::fs::read_to_string(f).unwrap();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows.len(), 3, "{f:?} complete");
        for row in rows {
            assert!(
                row.split(',')
                    .all(|x| x.parse::<f64>().is_ok_and(f64::is_finite)),
                "{row}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn advance_stops_on_the_divergence_that_single_steps_give() {
    // `World::advance` does each kick and the next drift in one pass; on a divergence it must
    // report the step, the disc and the reason that one step at a time reports.
    let v = load("divergence");
    let mut one = world(&v);
    let single = diverged((0..1000).try_for_each(|_| one.step()));
    let mut many = world(&v);
    let stretch = diverged(many.advance(1000));
    assert_eq!(
        (stretch.step, stretch.disc, &stretch.reason),
        (single.step, single.disc, &single.reason)
    );
    assert_eq!(stretch.time.to_bits(), single.time.to_bits());
    // The disc at fault is left as its kick left it.
    let (a, b) = (&one.discs, &many.discs);
    let i = single.disc;
    assert_eq!(
        [a.pos[i].x, a.pos[i].y, a.vel[i].x, a.vel[i].y].map(f64::to_bits),
        [b.pos[i].x, b.pos[i].y, b.vel[i].x, b.vel[i].y].map(f64::to_bits)
    );
}
