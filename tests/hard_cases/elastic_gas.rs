//! Hard cases: long elastic run (docs/hard-cases.md).

use super::{energy, load, world};
use crate::common::rel;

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
        w.discs().len()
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
