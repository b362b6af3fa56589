//! quality_phases: where the time of `tetbound quality MESH` goes, measured through the
//! library (no changes to src/). For each mesh and each repetition it times, in one
//! process and in the order `tetbound quality` runs them:
//!
//!   file_read  std::fs::read of the input file(s) (page cache; a lower bound of the
//!              I/O hidden inside `read`)
//!   read       tetbound::io::read: read + parse + Mesh::validate + orientation check
//!   topology   Mesh::topology (boundary faces, non-manifold faces, unused vertices)
//!   quality    tetbound::measure::quality::mesh_quality (per-tet K and dihedral angles, rayon)
//!   summarize  tetbound::measure::quality::summarize (max/mean/p99, extremes)
//!
//! and prints one CSV row per repetition on stdout:
//!   mesh,tets,run,file_read_s,read_s,topology_s,quality_s,summarize_s,total_s
//! (total = read + topology + quality + summarize; file_read is not part of it).
//!
//! Usage: quality_phases [--runs N] MESH...
//!
//! Built by benchmarks/run.sh directly with rustc against the release rlib, so it needs
//! no Cargo.toml entry; as a cargo example it would be
//!   [[example]]
//!   name = "quality_phases"
//!   path = "benchmarks/quality_phases.rs"

use std::path::{Path, PathBuf};
use std::time::Instant;

fn input_files(path: &Path) -> Vec<PathBuf> {
    match tetbound::io::Format::from_path(path) {
        Some(tetbound::io::Format::Medit) | Some(tetbound::io::Format::Vtk) | Some(tetbound::io::Format::Gmsh) => {
            vec![path.to_path_buf()]
        }
        _ => ["node", "ele", "face"]
            .iter()
            .map(|e| tetbound::io::tetgen::with_ext(path, e))
            .filter(|p| p.exists())
            .collect(),
    }
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut runs = 5usize;
    if args.len() >= 2 && args[0] == "--runs" {
        runs = args[1].parse().expect("--runs N");
        args.drain(0..2);
    }
    if args.is_empty() {
        eprintln!("usage: quality_phases [--runs N] MESH...");
        std::process::exit(2);
    }
    println!("mesh,tets,run,file_read_s,read_s,topology_s,quality_s,summarize_s,total_s");
    for a in &args {
        let path = Path::new(a);
        for run in 1..=runs {
            let t = Instant::now();
            let mut bytes = 0usize;
            for f in input_files(path) {
                bytes += std::fs::read(&f).expect("read").len();
            }
            let file_read = t.elapsed().as_secs_f64();
            std::hint::black_box(bytes);

            let t0 = Instant::now();
            let loaded = match tetbound::io::read(path, None) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("quality_phases: {}", e);
                    std::process::exit(2);
                }
            };
            let t1 = Instant::now();
            let topo = loaded.mesh.topology();
            let t2 = Instant::now();
            let q = tetbound::measure::quality::mesh_quality(&loaded.mesh);
            let t3 = Instant::now();
            let s = tetbound::measure::quality::summarize(&q);
            let t4 = Instant::now();
            std::hint::black_box((&topo.boundary.len(), &s.k_max));
            let d = |x: Instant, y: Instant| (y - x).as_secs_f64();
            println!(
                "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                a,
                loaded.mesh.tets.len(),
                run,
                file_read,
                d(t0, t1),
                d(t1, t2),
                d(t2, t3),
                d(t3, t4),
                d(t0, t4)
            );
        }
    }
}
