//! `tetbound project` in 2D (Section 5.4): disks cut from libcgal-demo surfaces (Debian's
//! package) and flattened by a cotangent harmonic map (pipelines/tools/maps.py), whose
//! negative weights flip triangles on poor surface triangulations. Every output is
//! checked by benchmarks/check_map.py: exact orient2d, numpy's SVD, exact boundary
//! segment tests.

mod common;

use std::path::Path;
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn tetbound(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetbound")).args(args).output().unwrap()
}

/// A flattening of a disk around vertex `seed` of libcgal-demo's `surface`; returns its
/// prefix and what maps.py said.
fn flatten(dir: &Path, surface: &str, seed: &str) -> (String, String) {
    let off = common::surface(surface, dir);
    let prefix = dir.join(format!("{}-{}", surface, seed)).display().to_string();
    let o = Command::new(common::python_with("numpy"))
        .arg(format!("{}/pipelines/tools/maps.py", ROOT))
        .args(["flatten", off.to_str().unwrap(), &prefix, "--triangles", "3000", "--seed", seed])
        .output()
        .unwrap();
    assert!(o.status.success(), "maps.py: {}", String::from_utf8_lossy(&o.stderr));
    (prefix, String::from_utf8_lossy(&o.stdout).to_string())
}

#[test]
fn a_flattening_with_flips_becomes_a_bijective_k_bounded_map() {
    if !common::have_meshing_tools("a_flattening_with_flips_becomes_a_bijective_k_bounded_map") {
        return;
    }
    // triceratops has triangles with 0.00-degree angles; its harmonic map flips some
    let dir = common::scratch("planar_flatten");
    let (p, said) = flatten(&dir, "triceratops", "500");
    let flipped: usize = said.split(" flipped").next().unwrap().rsplit(", ").next().unwrap().parse().unwrap();
    assert!(flipped > 0, "the source must have flips: {}", said);
    let (rest, mapped) = (format!("{}.rest.obj", p), format!("{}.mapped.obj", p));
    let (ok, line) = common::check_map(&[rest.clone(), mapped.clone(), mapped.clone(), "5".into()]);
    assert!(!ok && line.contains("flipped"), "{}", line);
    let out = format!("{}.out.obj", p);
    let o = tetbound(&["project", &rest, &mapped, "-o", &out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ok, line) = common::check_map(&[rest.clone(), mapped.clone(), out, "5".into()]);
    assert!(ok && line.contains("boundary_embedded"), "{}", line);
    // bounded isometric distortion in 2D too
    let iso = format!("{}.iso.obj", p);
    let o = tetbound(&["project", &rest, &mapped, "-o", &iso, "--isometric", "4", "-q"]);
    if o.status.success() {
        let (ok, line) = common::check_map(&[rest, mapped, iso, "16".into(), "--isometric".into(), "4".into()]);
        assert!(ok, "{}", line);
    } else {
        assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn a_spike_the_plane_cannot_take_is_named_with_the_lowest_bound_reached() {
    if !common::have_meshing_tools("a_spike_the_plane_cannot_take_is_named_with_the_lowest_bound_reached") {
        return;
    }
    // the femur disk holds a vertex whose angles sum to 91.5 degrees: no planar map keeps
    // K <= 5 around it; the run says so, and --best gets a map certified at the bound
    // it names
    let dir = common::scratch("planar_spike");
    let (p, _) = flatten(&dir, "femur", "0");
    let (rest, mapped) = (format!("{}.rest.obj", p), format!("{}.mapped.obj", p));
    let (out, best) = (format!("{}.out.obj", p), format!("{}.best.obj", p));
    let o = tetbound(&["project", &rest, &mapped, "-o", &out, "--best", &best, "-q"]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("angle sum of 91.5 degrees"), "{}", err);
    let at = err.find("the lowest bound reached with these constraints is ").unwrap();
    let k: f64 = err[at + 51..].split(';').next().unwrap().trim().parse().unwrap();
    assert!(k > 5.0 && k < 20.0, "{}", k);
    assert!(!Path::new(&out).exists());
    let (ok, line) = common::check_map(&[rest.clone(), mapped.clone(), best.clone(), format!("{}", k * (1.0 + 1e-4))]);
    assert!(ok, "{}", line);
    let (ok, _) = common::check_map(&[rest, mapped, best, "5".into()]);
    assert!(!ok);
}

#[test]
fn triangle_meshes_that_are_not_one_map_or_not_planar_are_refused() {
    if !common::have_meshing_tools("triangle_meshes_that_are_not_one_map_or_not_planar_are_refused") {
        return;
    }
    let dir = common::scratch("planar_refused");
    let (p, _) = flatten(&dir, "triceratops", "0");
    let (rest, mapped) = (format!("{}.rest.obj", p), format!("{}.mapped.obj", p));
    let out = dir.join("out.obj");
    // the rest patch is not planar: as MAPPED it is refused, naming a vertex
    let o = tetbound(&["project", &rest, &rest, "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the mapped mesh is not planar: vertex"));
    // one triangle's vertices reordered
    let text = std::fs::read_to_string(&mapped).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let at = lines.iter().position(|l| l.starts_with("f ")).unwrap() + 4;
    let f: Vec<&str> = lines[at].split_whitespace().collect();
    lines[at] = format!("f {} {} {}", f[2], f[1], f[3]);
    let swapped = dir.join("swapped.obj");
    std::fs::write(&swapped, lines.join("\n") + "\n").unwrap();
    let o = tetbound(&["project", &rest, swapped.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("triangle 5 has vertices"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // a bad OBJ line is named
    std::fs::write(&swapped, "v 0 0\nv 1 0\nv 0 x\nf 1 2 3\n").unwrap();
    let o = tetbound(&["project", swapped.to_str().unwrap(), swapped.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("swapped.obj:3: expected y (a finite number), found 'x'"));
    assert!(!out.exists());
}

#[test]
fn a_planar_mesh_is_improved_with_its_boundary_pinned() {
    // a jittered grid of the unit square with flipped triangles, improved to K <= 2; K of
    // each output triangle by the closed form (a^2 + b^2 + c^2) / (4 sqrt 3 area) =
    // (K + 1/K) / 2, an independent formula
    let dir = common::scratch("planar_improve");
    let (n, mut rng) = (16usize, 7u64);
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng % 10_000) as f64 / 10_000.0 - 0.5
    };
    let mut obj = String::new();
    let mut pts = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let (mut x, mut y) = (i as f64 / n as f64, j as f64 / n as f64);
            if i > 0 && i < n && j > 0 && j < n {
                x += 0.9 * next() / n as f64;
                y += 0.9 * next() / n as f64;
            }
            pts.push((x, y));
            obj += &format!("v {:?} {:?}\n", x, y);
        }
    }
    let id = |i: usize, j: usize| i * (n + 1) + j + 1;
    for i in 0..n {
        for j in 0..n {
            obj += &format!(
                "f {} {} {}\nf {} {} {}\n",
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1),
                id(i, j),
                id(i + 1, j + 1),
                id(i, j + 1)
            );
        }
    }
    let input = dir.join("grid.obj");
    std::fs::write(&input, obj).unwrap();
    let out = dir.join("grid-k2.obj");
    let o = tetbound(&["improve", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "-K", "2", "--pin-boundary"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let v: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| l.starts_with("v "))
        .map(|l| {
            let f: Vec<f64> = l[2..].split_whitespace().map(|x| x.parse().unwrap()).collect();
            (f[0], f[1])
        })
        .collect();
    let mut worst: f64 = 1.0;
    for l in text.lines().filter(|l| l.starts_with("f ")) {
        let t: Vec<usize> = l[2..].split_whitespace().map(|x| x.parse::<usize>().unwrap() - 1).collect();
        let (a, b, c) = (v[t[0]], v[t[1]], v[t[2]]);
        let area = ((b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)) / 2.0;
        assert!(area > 0.0, "a flipped triangle");
        let d2 = |p: (f64, f64), q: (f64, f64)| (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2);
        let m = (d2(a, b) + d2(b, c) + d2(c, a)) / (4.0 * 3f64.sqrt() * area);
        worst = worst.max(m + (m * m - 1.0).max(0.0).sqrt());
    }
    assert!(worst <= 2.0 * (1.0 + 1e-9), "K {}", worst);
    for (k, p) in pts.iter().enumerate() {
        let (i, j) = (k / (n + 1), k % (n + 1));
        if i == 0 || j == 0 || i == n || j == n {
            assert_eq!(*p, v[k], "boundary vertex {} moved", k + 1);
        }
    }
}
