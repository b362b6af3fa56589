//! Exact orientation predicates: `orient3d` and `orient2d` return a value whose sign is
//! the sign of the exact determinant of their (double) inputs, and exactly 0 when the
//! points are exactly coplanar (collinear).
//!
//! Each predicate first evaluates the determinant in plain floating point and accepts the
//! result when it exceeds a semi-static error bound (proved below from the operation
//! count); otherwise it recomputes the determinant exactly as a floating-point expansion
//! (a sum of doubles with no rounding, built from two-sum and fma two-product) and
//! returns its sign as -1, 0 or +1.
//!
//! Assumption, as for every floating-point predicate of this kind: no intermediate
//! result overflows or underflows into the subnormal range (for mesh coordinates this
//! means, roughly, coordinate differences between 1e-90 and 1e90 or exactly zero).
//! Non-finite inputs give an unspecified sign.
//!
//! ## The error bound of the filter
//! Write eps = 2^-53 (the unit roundoff) and gamma_n = n eps / (1 - n eps). Every
//! rounded operation returns x (1 + delta), |delta| <= eps. For orient3d the filter
//! evaluates u = b - a, v = c - a, w = d - a and
//! `D = u_x (v_y w_z - v_z w_y) + u_y (v_z w_x - v_x w_z) + u_z (v_x w_y - v_y w_x)`
//! (last two terms added first). Every one of the six exact
//! products T_k = u_i v_j w_l travels through at most 3 (differences) + 1 (v w
//! product) + 1 (minor) + 1 (u times minor) + 2 (sum) = 8 roundings, and a rounding of a sum
//! multiplies each of its summands by the same (1 + delta), so the computed D~ is
//! sum_k T_k prod(1 + delta) and |D~ - D| <= gamma_8 sum_k |T_k|. The permanent P~ is
//! evaluated from the computed differences with the same shape (at most 5 roundings),
//! and |u_i| <= |u~_i| / (1 - eps), so sum_k |T_k| <= P~ / (1 - eps)^8. With one more
//! rounding for the product bound * P~:
//! |D~ - D| <= gamma_8 (1 - eps)^-9 P~ <= 8 eps (1 + 9 eps)(1 + 10 eps) P~
//! < (8 + 256 eps) eps P~ (1 - eps) <= fl(ERR3 * P~).
//! So |D~| > fl(ERR3 * P~) implies sign(D~) = sign(D). For orient2d the path depth is
//! 2 (differences) + 1 (product) + 1 (subtraction) = 4, the exact products are at most
//! (1 - eps)^-4 times the computed permanent |l~| + |r~|, and with the bound's own
//! product: gamma_4 (1 - eps)^-5 <= 4 eps (1 + 5 eps)(1 + 6 eps) < (4 + 64 eps) eps (1 - eps).

const EPS: f64 = 1.0 / (1u64 << 53) as f64;
/// Relative error bound of the orient3d filter (see module docs).
const ERR3: f64 = (8.0 + 256.0 * EPS) * EPS;
/// Relative error bound of the orient2d filter (see module docs).
const ERR2: f64 = (4.0 + 64.0 * EPS) * EPS;

/// Sign-exact det[b - a, c - a, d - a]: positive when (a, b, c, d) is a positive tet in
/// this crate's convention, exactly 0 when the four points are coplanar.
pub fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    let m0 = v[1] * w[2] - v[2] * w[1];
    let m1 = v[2] * w[0] - v[0] * w[2];
    let m2 = v[0] * w[1] - v[1] * w[0];
    let det = u[0] * m0 + (u[1] * m1 + u[2] * m2);
    let p0 = (v[1] * w[2]).abs() + (v[2] * w[1]).abs();
    let p1 = (v[2] * w[0]).abs() + (v[0] * w[2]).abs();
    let p2 = (v[0] * w[1]).abs() + (v[1] * w[0]).abs();
    let permanent = u[0].abs() * p0 + (u[1].abs() * p1 + u[2].abs() * p2);
    if det.abs() > ERR3 * permanent {
        return det;
    }
    orient3d_exact(a, b, c, d)
}

/// Sign-exact det[b - a, c - a]: positive when a, b, c turn counterclockwise, exactly 0
/// when collinear.
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let l = (b[0] - a[0]) * (c[1] - a[1]);
    let r = (b[1] - a[1]) * (c[0] - a[0]);
    let det = l - r;
    if det.abs() > ERR2 * (l.abs() + r.abs()) {
        return det;
    }
    orient2d_exact(a, b, c)
}

/// The sign (-1, 0, 1) of det[b - a, c - a, d - a], exactly. Each difference is the
/// exact two-term sum (s, e) from `two_diff`, so the determinant is a sum of 6 x 8
/// signed triple products of doubles, each of which `triple_product` splits exactly into
/// four doubles; the 192 doubles are summed exactly into one expansion.
pub(crate) fn orient3d_exact(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let diff = |p: [f64; 3]| [0, 1, 2].map(|k| two_diff(p[k], a[k]));
    let (u, v, w) = (diff(b), diff(c), diff(d));
    // det = sum over permutations (i, j, l) of sign * u_i v_j w_l
    const TERMS: [(usize, usize, usize, f64); 6] =
        [(0, 1, 2, 1.0), (1, 2, 0, 1.0), (2, 0, 1, 1.0), (0, 2, 1, -1.0), (1, 0, 2, -1.0), (2, 1, 0, -1.0)];
    let mut sum = Expansion::default();
    for (i, j, l, sign) in TERMS {
        for x in u[i] {
            for y in v[j] {
                for z in w[l] {
                    for part in triple_product(sign * x, y, z) {
                        sum.add(part);
                    }
                }
            }
        }
    }
    sum.sign()
}

/// The sign (-1, 0, 1) of det[b - a, c - a], exactly, by the same construction as
/// `orient3d_exact` (2 x 4 signed products of doubles, each split into two doubles).
pub(crate) fn orient2d_exact(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let u = [two_diff(b[0], a[0]), two_diff(b[1], a[1])];
    let v = [two_diff(c[0], a[0]), two_diff(c[1], a[1])];
    let mut sum = Expansion::default();
    for (i, j, sign) in [(0, 1, 1.0), (1, 0, -1.0)] {
        for x in u[i] {
            for y in v[j] {
                let (p, e) = two_product(sign * x, y);
                sum.add(e);
                sum.add(p);
            }
        }
    }
    sum.sign()
}

/// Knuth's two-sum: s = fl(a + b) and the exact error e, so a + b = s + e exactly.
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bv = s - a;
    let av = s - bv;
    (s, (a - av) + (b - bv))
}

/// a - b as the exact pair (s, e), s = fl(a - b). Negation is exact, so this is two-sum.
fn two_diff(a: f64, b: f64) -> [f64; 2] {
    let (s, e) = two_sum(a, -b);
    [s, e]
}

/// p = fl(a b) and the exact error e = a b - p, which fma computes without rounding
/// (it is representable whenever a b does not underflow).
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// x y z as four doubles that sum to it exactly: x y = p + e, then p z and e z each
/// split by `two_product`.
fn triple_product(x: f64, y: f64, z: f64) -> [f64; 4] {
    let (p, e) = two_product(x, y);
    let (pp, pe) = two_product(p, z);
    let (ep, ee) = two_product(e, z);
    [pp, pe, ep, ee]
}

/// A floating-point expansion: doubles that are nonoverlapping and sorted by increasing
/// magnitude, with zeros removed, whose exact sum is the value represented.
#[derive(Default)]
struct Expansion(Vec<f64>);

impl Expansion {
    /// Adds a double exactly (Shewchuk's grow-expansion): carry b up through the
    /// components with two-sum, keeping every nonzero rounding error as a component.
    /// The result is again nonoverlapping and increasing (Shewchuk 1997, Theorem 10).
    fn add(&mut self, b: f64) {
        let mut q = b;
        let mut out = Vec::with_capacity(self.0.len() + 1);
        for &e in &self.0 {
            let (s, h) = two_sum(q, e);
            if h != 0.0 {
                out.push(h);
            }
            q = s;
        }
        if q != 0.0 {
            out.push(q);
        }
        self.0 = out;
    }

    /// The sign of the exact sum: that of the largest component, because the others of a
    /// nonoverlapping expansion add up to less than it in magnitude.
    fn sign(&self) -> f64 {
        match self.0.last() {
            None => 0.0,
            Some(&top) => top.signum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sum_and_product_are_exact() {
        let (s, e) = two_sum(1.0, 1e-30);
        assert_eq!((s, e), (1.0, 1e-30));
        let a = 1.0 + EPS * 2.0;
        let (p, e) = two_product(a, a);
        // a^2 = 1 + 4 eps + 4 eps^2: the eps^2 part is the error
        assert_eq!(p, 1.0 + 4.0 * EPS);
        assert_eq!(e, 4.0 * EPS * EPS);
    }

    #[test]
    fn expansion_sums_cancelling_terms_exactly() {
        let mut x = Expansion::default();
        for v in [1e300, 1.0, -1e300, 1e-300, -1.0] {
            x.add(v);
        }
        assert_eq!(x.0, vec![1e-300]);
        x.add(-1e-300);
        assert_eq!(x.sign(), 0.0);
    }

    #[test]
    fn orient2d_on_tiny_offsets_from_a_line() {
        // c sits one ulp above or below the line y = x through a and b
        let a = [0.5, 0.5];
        let b = [12.0, 12.0];
        let up = [24.0, 24.0 + 8.0 * EPS * 4.0];
        assert!(orient2d(a, b, up) > 0.0);
        assert!(orient2d(a, b, [24.0, 24.0]) == 0.0);
        assert!(orient2d(a, b, [24.0, 24.0 - 32.0 * EPS]) < 0.0);
    }
}
