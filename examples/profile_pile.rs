//! Runs the settled pile of the bench for profiling (`valgrind --tool=callgrind`, `perf`):
//! `cargo run --release --example profile_pile -- [N] [STEPS]`. The steps are one
//! `World::advance`; `STEPWISE=1` takes them one `World::step` at a time.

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
    let (atoms, width) = reference.sized(n);
    let mut w = pile::world(&pile::scene(&atoms, width, |_| {}));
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
