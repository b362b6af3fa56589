//! The large semantic fuzz run of issue 18 (the fast subset is tests/fuzz_semantic.rs):
//! valid jittered Kuhn-grid meshes, written by every writer, mutated semantically and
//! read back; each case is judged against its documented outcome (tests/semantic/mod.rs).
//!
//! Usage: fuzz_semantic [MESHES [OUT]]   (default 950 meshes, about 10^6 cases;
//! OUT defaults to benchmarks/results/fuzz_semantic.md)
//!
//!     TMPDIR=/dev/shm RAYON_NUM_THREADS=1 cargo run --release --example fuzz_semantic -- 950
//!
//! (TMPDIR on a tmpfs: every case writes its files, and the writer syncs each one.)
//!
//! Writes the counts per mutation kind and outcome, the totals (cases, panics, silent
//! misreads, other failures), the machine, date and git revision to OUT; exits 1 when
//! any case failed.

#[path = "../tests/semantic/mod.rs"]
mod semantic;

use semantic::{run_mesh, Budget, Rng, Tally, FAIL};
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let meshes: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(950);
    let out = args.get(2).cloned().unwrap_or_else(|| "benchmarks/results/fuzz_semantic.md".into());
    let dir = std::env::temp_dir().join(format!("tetbound-fuzz-semantic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let start = Instant::now();
    let tally = run(meshes, &dir);
    let seconds = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let report = report(&tally, meshes, seconds);
    std::fs::write(&out, &report).unwrap_or_else(|e| panic!("cannot write {}: {}", out, e));
    print!("{}", report);
    if tally.count(FAIL) > 0 {
        std::process::exit(1);
    }
}

/// Runs `meshes` generated meshes (1 to 5 cubes a side, 6 to 750 tets) with sampled cuts.
fn run(meshes: usize, dir: &std::path::Path) -> Tally {
    let mut tally = Tally::default();
    let mut seeds = Rng(20261218);
    let budget = Budget { line_cuts: Some(80), inside_cuts: 80 };
    for i in 0..meshes {
        let dims = [1 + seeds.below(5), 1 + seeds.below(5), 1 + seeds.below(5)];
        run_mesh(seeds.next_u64(), dims, dir, &budget, &mut tally);
        if (i + 1) % 50 == 0 {
            eprintln!("{} meshes, {} cases, {} failing", i + 1, tally.cases(), tally.count(FAIL));
        }
    }
    tally
}

/// The counts as a markdown page.
fn report(tally: &Tally, meshes: usize, seconds: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Semantic fuzzing of the readers (issue 18)\n");
    let _ = writeln!(
        s,
        "Command: `TMPDIR=/dev/shm RAYON_NUM_THREADS=1 cargo run --release --example fuzz_semantic -- {}`\n",
        meshes
    );
    let _ = writeln!(s, "- date: {}", shell("date -u '+%Y-%m-%d %H:%M UTC'"));
    let _ = writeln!(s, "- git revision: {}", shell("git rev-parse --short HEAD; git status --porcelain --untracked-files=no | grep -q . && echo ' (with uncommitted changes)'"));
    let _ = writeln!(
        s,
        "- machine: {}, {} cores",
        shell("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"),
        shell("nproc")
    );
    let _ = writeln!(s, "- meshes: {} (jittered Kuhn grids of 1 to 5 cubes a side), {:.0} s\n", meshes, seconds);
    let _ = writeln!(s, "| total | count |\n|---|---|");
    let _ = writeln!(s, "| cases | {} |", tally.cases());
    let _ = writeln!(s, "| panics | {} |", tally.count(&format!("{}: panic", FAIL)));
    let _ = writeln!(s, "| silent misreads | {} |", tally.count(&format!("{}: silent misread", FAIL)));
    let _ = writeln!(
        s,
        "| other failures | {} |",
        tally.count(FAIL)
            - tally.count(&format!("{}: panic", FAIL))
            - tally.count(&format!("{}: silent misread", FAIL))
    );
    let _ = writeln!(
        s,
        "| read exactly, quality differs at the scale (awaits scale-invariant quality) | {} |\n",
        tally.count("read exactly, but")
    );
    let _ = writeln!(s, "| mutation | outcome | cases |\n|---|---|---|");
    for (kind, outcomes) in &tally.by_kind {
        for (outcome, n) in outcomes {
            let _ = writeln!(s, "| {} | {} | {} |", kind, outcome, n);
        }
    }
    if !tally.failures.is_empty() {
        let _ = writeln!(s, "\nFirst failing cases:\n\n```\n{}\n```", tally.failures.join("\n"));
    }
    s
}

/// The trimmed output of a shell command, or "?" when it cannot run.
fn shell(cmd: &str) -> String {
    Command::new("sh")
        .args(["-c", cmd])
        .output()
        .map_or("?".into(), |o| String::from_utf8_lossy(&o.stdout).trim().replace('\n', ""))
}
