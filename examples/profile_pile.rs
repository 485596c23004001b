//! Runs the settled pile of the bench for profiling (`valgrind --tool=callgrind`, `perf`):
//! `cargo run --release --example profile_pile -- [N] [STEPS]`. The steps are one
//! `World::advance`; `STEPWISE=1` takes them one `World::step` at a time. The world is the
//! scaling table's (`pile::world_direct`); `ORDER=rows` lists its discs first row by row
//! across the whole width (as a lattice generator does), `ORDER=hilbert` along the Hilbert
//! curve, `ORDER=shuffle` at random, to measure what the order in memory costs.

use sand::bench::pile;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let steps: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(100);
    // On a worker of the pool, as the bench runs (a call from outside the pool pays for a
    // hand-over at every parallel loop).
    rayon::ThreadPoolBuilder::new()
        .build()
        .expect("a thread pool")
        .install(|| profile(n, steps));
}

fn profile(n: usize, steps: u64) {
    let reference = pile::reference();
    let (mut atoms, width) = reference.sized(n);
    reorder(
        &mut atoms,
        std::env::var("ORDER").unwrap_or_default().as_str(),
    );
    let mut w = pile::world_direct(&atoms, width, sand::sim::detect::Broad::Nbs);
    w.timing = Some(Default::default());
    let start = std::time::Instant::now();
    if std::env::var("STEPWISE").is_ok() {
        for _ in 0..steps {
            w.step().expect("the pile runs");
        }
    } else {
        w.advance(steps).expect("the pile runs");
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{n} discs, {steps} steps: {:.3e} particle-steps/s, {} contacts of {} listed pairs, {} list builds, {} near pairs, {} sifts",
        n as f64 * steps as f64 / secs,
        w.contact_count(),
        w.neighbours().links().len(),
        w.neighbours().builds(),
        w.neighbours().near_links(),
        w.neighbours().sifts()
    );
    let t = w.timing.unwrap_or_default();
    let per = |d: std::time::Duration| d.as_secs_f64() * 1e9 / (n as f64 * steps as f64);
    println!(
        "ns per particle-step: detection {:.1}, forces {:.1}, integration {:.1}",
        per(t.detection),
        per(t.forces),
        per(t.integration)
    );
}

/// The atoms in the order `how` names (see the module doc); as they are otherwise.
fn reorder(atoms: &mut Vec<pile::Atom>, how: &str) {
    let mean_d = 2.0 * atoms.iter().map(|a| a.r).sum::<f64>() / atoms.len() as f64;
    match how {
        "rows" => atoms.sort_by(|a, b| {
            let band = |a: &pile::Atom| (a.y / mean_d).floor() as i64;
            band(a).cmp(&band(b)).then(a.x.total_cmp(&b.x))
        }),
        "hilbert" => {
            let pos: Vec<_> = atoms.iter().map(|a| glam::DVec2::new(a.x, a.y)).collect();
            let r: Vec<_> = atoms.iter().map(|a| a.r).collect();
            let order = sand::sim::particles::order::hilbert_order(&pos, &r);
            *atoms = order.iter().map(|&i| atoms[i as usize]).collect();
        }
        "shuffle" => {
            // A fixed linear congruential shuffle: the same order every run.
            let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
            for i in (1..atoms.len()).rev() {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                atoms.swap(i, (s >> 33) as usize % (i + 1));
            }
        }
        _ => {}
    }
}
