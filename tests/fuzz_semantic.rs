//! Semantic fuzzing, fast subset (issue 18): valid Kuhn-grid meshes written by every
//! writer, mutated (rescaled, translated, truncated, cells inserted, flipped, vertices
//! duplicated) and read back; every case must give its documented outcome (see
//! tests/semantic/mod.rs). The large run is `cargo run --release --example fuzz_semantic`.

mod common;
mod semantic;

use semantic::{run_mesh, Budget, Tally, FAIL};

/// Prints the counts, then fails on any failing case.
fn check(tally: &Tally) {
    for (kind, outcomes) in &tally.by_kind {
        for (outcome, n) in outcomes {
            eprintln!("{:>7}  {:<40} {}", n, kind, outcome);
        }
    }
    assert!(
        tally.failures.is_empty(),
        "{} failing cases, first ones:\n{}",
        tally.count(FAIL),
        tally.failures.join("\n")
    );
}

#[test]
fn every_mutation_of_valid_meshes_gives_its_documented_outcome() {
    // every mesh-level case goes through io::write, which syncs each file: on a tmpfs
    // that costs nothing, on disk it triples the run time
    let shm = std::path::Path::new("/dev/shm");
    let dir = if shm.is_dir() {
        let d = shm.join(format!("tetbound-fuzz-semantic-test-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("scratch dir");
        d
    } else {
        common::scratch("fuzz_semantic")
    };
    let mut tally = Tally::default();
    let mut seeds = common::Rng(2026);
    // one tiny mesh with every line-boundary cut, then larger ones with sampled cuts
    run_mesh(seeds.next_u64(), [1, 1, 2], &dir, &Budget { line_cuts: None, inside_cuts: 60 }, &mut tally);
    for _ in 0..6 {
        let dims = [1 + seeds.below(4), 1 + seeds.below(4), 1 + seeds.below(4)];
        run_mesh(seeds.next_u64(), dims, &dir, &Budget { line_cuts: Some(40), inside_cuts: 40 }, &mut tally);
    }
    if dir.starts_with(shm) {
        let _ = std::fs::remove_dir_all(&dir);
    }
    check(&tally);
    assert!(tally.cases() > 2000, "only {} cases", tally.cases());
    assert!(tally.count("refused, naming file:line") > 500);
    assert!(tally.count("accepted, same mesh and quality") > 300);
}
