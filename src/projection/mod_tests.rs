//! Tests of `mod`.

use super::*;

#[test]
fn a_part_renumbers_its_tets_and_holds_what_does_not_move() {
    let tets = [[0, 1, 2, 3], [1, 2, 3, 4], [2, 3, 4, 5]];
    let reference = Reference {
        r_inv: (0..3).map(|j| Matrix3::identity() * (j + 1) as f64).collect(),
        weight: vec![1.0, 2.0, 3.0],
    };
    let pinned = [false, false, false, true, false, false];
    let problem = Problem { tets: &tets, reference: &reference, pinned: &pinned, slide: None };
    // vertex 3 would move but is pinned; vertex 0 moves but is in no tet of the part
    let part = Part::new(&problem, &[1, 2], |v| [0, 3, 4].contains(&v));
    assert_eq!(part.vertices, vec![1, 2, 3, 4, 5]);
    assert_eq!(part.tets, vec![[0, 1, 2, 3], [1, 2, 3, 4]]);
    assert_eq!(part.fixed, vec![true, true, true, false, true]);
    assert_eq!(part.reference.weight, vec![2.0, 3.0]);
    assert_eq!(part.reference.r_inv[1], Matrix3::identity() * 3.0);
    let w: Vec<Point> = (0..6).map(|v| [v as f64, 10.0 * v as f64, 0.5]).collect();
    assert_eq!(part.positions(&w), w[1..].to_vec());
    let local: Vec<Point> = (0..5).map(|k| [-(k as f64), 0.0, 0.0]).collect();
    assert_eq!(part.moved(&local), vec![(4, [-3.0, 0.0, 0.0])]);
}
