//! Runs the piles of `sand bench --polygons` for profiling (`valgrind --tool=callgrind`):
//!
//! - `cargo run --release --example profile_polygons -- write DIR` settles the bench's two
//!   tiles (polygons and discs, as `sand bench --polygons` does) and writes them to
//!   `DIR/polygon_tile.json` and `DIR/disc_tile.json` (natively: the settling is 110,000
//!   steps, too long under valgrind);
//! - `... -- run FILE N WARM STEPS` builds the tile of `FILE` tiled to `N` particles (the
//!   bench's `tiled`), runs `WARM` steps (the bench's warm-up: the histories the tiling
//!   dropped come back) and then `STEPS` more, each an `advance` as the bench's blocks.
//!
//! Two runs of different `STEPS` under callgrind, their difference divided by the steps
//! between them and `N`, give the instructions per particle-step with the building and the
//! warm-up dropped out. `SAND_LANES=sse2` takes the discs' portable lanes (valgrind stops at
//! the AVX2 kernels); the thread count is rayon's (`RAYON_NUM_THREADS`).

use sand::bench::polygons::{Kind, settled_tile, tiled};
use sand::scene::{Scene, build_with};
use sand::sim::Kernel;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // On a worker of the pool, as the bench runs.
    rayon::ThreadPoolBuilder::new()
        .build()
        .expect("a thread pool")
        .install(|| match args.first().map(String::as_str) {
            Some("write") => write(args.get(1).map_or(".", String::as_str)),
            Some("run") => {
                let num = |k: usize, d: u64| args.get(k).and_then(|a| a.parse().ok()).unwrap_or(d);
                run(&args[1], num(2, 1000) as usize, num(3, 200), num(4, 100));
            }
            _ => eprintln!("usage: profile_polygons write DIR | run FILE N WARM STEPS"),
        });
}

fn kernel() -> Kernel {
    match std::env::var("SAND_LANES").as_deref() {
        Ok("sse2") => Kernel::Portable,
        _ => Kernel::Auto,
    }
}

fn write(dir: &str) {
    for (kind, name) in [
        (Kind::Polygons, "polygon_tile.json"),
        (Kind::Discs, "disc_tile.json"),
    ] {
        let tile = settled_tile(kind);
        let path = std::path::Path::new(dir).join(name);
        std::fs::write(
            &path,
            serde_json::to_string(&tile).expect("a scene serialises"),
        )
        .expect("the tile is written");
        println!("{}", path.display());
    }
}

fn run(file: &str, n: usize, warm: u64, steps: u64) {
    let text = std::fs::read_to_string(file).expect("the tile reads");
    let tile: Scene = serde_json::from_str(&text).expect("the tile parses");
    let mut w = build_with(&tiled(&tile, n), kernel()).expect("the pile builds");
    w.advance(warm).expect("the pile warms up");
    let start = std::time::Instant::now();
    w.advance(steps).expect("the pile runs");
    let secs = start.elapsed().as_secs_f64();
    let particles = w.polygons().len().max(w.discs().len());
    println!(
        "{particles} particles, {steps} steps after {warm}: {:.1} ns per particle-step, {} polygon contacts, {} disc contacts, state {:016x}",
        secs * 1e9 / (particles as f64 * steps as f64),
        w.polygon_contacts().len(),
        w.contact_count(),
        state_hash(&w)
    );
}

/// FNV-1a of the bits of every position, velocity, angle and spin: the same hash means the
/// same state to the bit (a change meant to keep the bits is checked by it).
fn state_hash(w: &sand::sim::World) -> u64 {
    let (p, d) = (w.polygons(), w.discs());
    let values = (0..p.len())
        .flat_map(|i| {
            [
                p.pos[i].x, p.pos[i].y, p.vel[i].x, p.vel[i].y, p.angle[i], p.omega[i],
            ]
        })
        .chain(
            (0..d.len()).flat_map(|i| [d.pos[i].x, d.pos[i].y, d.vel[i].x, d.vel[i].y, d.omega[i]]),
        );
    values.fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
        v.to_bits()
            .to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
    })
}
