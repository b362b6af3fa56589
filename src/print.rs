//! What the binary says on stderr while `improve` runs and when it ends: the progress
//! lines, the stages, and the before/after summary. Nothing here computes.

use std::path::Path;

use tetbound::improve::{Event, Improvement, Method, Observer};
use tetbound::mesh::Topology;
use tetbound::projection::Iteration;

/// Prints progress and stage lines on stderr, nothing when `quiet` (warnings always).
pub struct Printer<'a> {
    /// The input mesh, named in warnings.
    pub input: &'a Path,
    pub quiet: bool,
    pub method: Method,
}

impl Observer for Printer<'_> {
    /// One line per QP; the fast method runs hundreds of cheap iterations: the first few,
    /// then every 25th.
    fn iteration(&mut self, it: &Iteration) {
        let shown = self.method == Method::Qp || it.n <= 5 || it.n.is_multiple_of(25);
        if self.quiet || !shown {
            return;
        }
        if it.n == 1 {
            eprintln!(
                "{:>4}  {:>10}  {:>12}  {:>8}  {:>8}  {:>8}",
                "iter", "Dist", "max K", "over K", "inverted", "seconds"
            );
        }
        let c = &it.certificate;
        eprintln!(
            "{:>4}  {:>10.3e}  {:>12.6}  {:>8}  {:>8}  {:>8.2}",
            it.n, it.dist, c.max_k, c.over_bound, c.inverted, it.seconds
        );
    }

    fn event(&mut self, event: &Event) {
        match event {
            Event::Topology(topo) => topology_warnings(self.input, topo),
            _ if !self.quiet => stage(event),
            _ => {}
        }
    }
}

/// Warnings about the input's connectivity: faces of more than two tets, vertices of none.
pub fn topology_warnings(path: &Path, topo: &Topology) {
    if topo.non_manifold_faces > 0 {
        eprintln!(
            "tetbound: warning: {}: {} faces are shared by more than two tets",
            path.display(),
            topo.non_manifold_faces
        );
    }
    if topo.unreferenced_vertices > 0 {
        eprintln!("tetbound: warning: {}: {} vertices belong to no tet", path.display(), topo.unreferenced_vertices);
    }
}

/// The line of one stage.
fn stage(event: &Event) {
    match event {
        Event::Topology(_) => {}
        Event::Rescaled { diagonal, exponent } => eprintln!(
            "tetbound: the mesh's size ({:.3e}) is far from 1: it is improved scaled by 2^{} (exactly) and scaled back",
            diagonal, exponent
        ),
        Event::Flipped { flips: f, tets_before, tets_after } => eprintln!(
            "tetbound: {} 3-2 flips of the {} interior edges shared by three tets ({} such edges remain); the mesh now has {} tets instead of {}, worst K {:.4} -> {:.4} (connectivity changed, vertices and boundary surface unchanged)",
            f.flips, f.candidates, f.remaining, tets_after, tets_before, f.k_before, f.k_after
        ),
        Event::Split { split: s, vertices, tets } => eprintln!(
            "tetbound: split {} interior edges of {} of the {} tets with all four vertices on the boundary ({} such tets remain); the mesh now has {} vertices and {} tets (connectivity changed, boundary surface unchanged)",
            s.edges, s.splittable, s.boundary_tets, s.remaining, vertices, tets
        ),
        Event::Planned { boundary_tets: b, slide } => {
            if !b.tets.is_empty() {
                eprintln!(
                    "tetbound: {} tets have all four vertices on the boundary (worst K {:.4}{}); no interior vertex can fix them: pinned they are a floor, sliding they change only as far as their vertices slide",
                    b.tets.len(),
                    b.k,
                    if b.inverted > 0 { format!(", {} flat or inverted", b.inverted) } else { String::new() }
                );
            }
            if let Some((delta, c)) = slide {
                eprintln!(
                    "tetbound: sliding boundary within {:.4e} of the input surface: {} vertices in curved patches, {} on flat faces, {} on {} feature lines ({} feature edges), {} corners fixed",
                    delta, c.band, c.plane, c.line, c.chains, c.feature_edges, c.fixed
                );
            }
        }
        Event::UndoRound(r) => eprintln!(
            "tetbound: undo round {}: {} free, {} by local projection{}, {} flips left ({} iterations, {:.2} s)",
            r.n,
            r.free,
            r.local,
            if r.tried == 0 { String::new() } else { format!(", {} tried {}", r.tried, if r.accepted { "and kept certified" } else { "and refused" }) },
            r.left,
            r.iterations,
            r.seconds
        ),
        Event::Restored { restoration: r, tets, input_tets } => match (r.used, r.kept) {
            (false, _) => eprintln!("tetbound: the map with {} flips undone failed its final check; the flipped mesh is kept", r.undone),
            (true, 0) => eprintln!("tetbound: all {} flips undone: the output has the input's connectivity", r.undone),
            (true, n) => eprintln!(
                "tetbound: {} of {} flips undone; {} kept: the output's connectivity differs from the input's only around {} interior edge{} ({} tets instead of {})",
                r.undone,
                r.undone + n,
                n,
                n,
                if n == 1 { "" } else { "s" },
                tets,
                input_tets
            ),
        },
    }
}

/// The before/after quality, the boundary's fidelity and bijectivity.
pub fn summary(run: &Improvement) {
    eprintln!(
        "tetbound: K {:.4} -> {:.4}, dihedral [{:.2}, {:.2}] -> [{:.2}, {:.2}] deg, {} iterations, {:.2} s, boundary moved up to {:.3}% of the bbox diagonal, volume {:+.3}%",
        run.before.k_max, run.after.k_max, run.before.dihedral_min, run.before.dihedral_max, run.after.dihedral_min,
        run.after.dihedral_max, run.outcome.history.len(), run.seconds, 100.0 * run.boundary_displacement, 100.0 * run.volume_change
    );
    let f = &run.fidelity;
    eprintln!(
        "tetbound: output boundary vs input surface (% of the bbox diagonal): max {:.4}%, mean {:.4}%, Hausdorff {:.4}% (sampled, within {:.3}%)",
        100.0 * f.max_deviation, 100.0 * f.mean_deviation, 100.0 * f.hausdorff, 100.0 * f.resolution
    );
    bijectivity(run);
}

/// Theorem 3: bijective, or which boundary triangles intersect.
fn bijectivity(run: &Improvement) {
    let b = &run.bijectivity;
    if b.bijective {
        eprintln!("tetbound: bijective=true (no tet inverted, output boundary embedded: Theorem 3)");
        return;
    }
    let boundary = &run.topology.boundary;
    let shown: Vec<String> = b
        .crossings
        .iter()
        .take(10)
        .map(|&(i, j)| {
            let t = |k: usize| boundary[k].map(|v| v + 1);
            format!("{:?} x {:?}", t(i), t(j))
        })
        .collect();
    eprintln!(
        "tetbound: bijective=false ({} tets inverted, {} pairs of boundary triangles intersect{}{})",
        b.inverted,
        b.crossings.len(),
        if shown.is_empty() { "" } else { "; by 1-based vertex numbers: " },
        shown.join(", ")
    );
}

/// The remedy for tets left over the bound around valence-3 edges (`flip_hint`'s counts).
pub fn flip_hint((n, over): (usize, usize)) -> String {
    format!(
        "\ntetbound: {} of the {} tets still over the bound lie around interior edges shared by three tets; --flip-valence3 flips such edges away first (it changes the connectivity), which let TetGen meshes that stall here reach K = 5, and --fewest-flips then undoes every flip it can (on TetGen meshes all but a few)",
        n, over
    )
}
