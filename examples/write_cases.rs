//! Writes the race's two scenes (the settled pile and its flow, `sand bench --issue19`'s
//! `Case::Pile` and `Case::Flow`) as scene files, for profiling them through `sand run`:
//! `cargo run --release --example write_cases -- DIR` writes `DIR/pile.json` and
//! `DIR/flow.json`.

use sand::bench::pile;
use sand::bench::users::Case;

fn main() {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let p = pile::shared_dir().expect("shared/bench/lammps/pile_10k.data beside the project");
    let pile = pile::read_data(&p.join("pile_10k.data")).expect("pile_10k.data reads");
    for (case, name) in [(Case::Pile, "pile.json"), (Case::Flow, "flow.json")] {
        let path = dir.join(name);
        case.scene(&pile)
            .save(&path)
            .expect("the scene file writes");
        println!("{}", path.display());
    }
}
