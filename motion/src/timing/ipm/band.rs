//! The band matrix of the interior-point method's Newton system ([`super`]): symmetric,
//! half-width [`BAND`], stored by its lower part, factored as `LDLᵀ` without pivoting (the
//! system is quasi-definite, regularised) in time linear in its size.

// Index loops mirror the band formulas and stay.
#![allow(clippy::needless_range_loop)]

/// Half-width of the Newton system's band.
pub(super) const BAND: usize = 4;

/// A symmetric band matrix, lower part: `(r, c)` for `r − BAND ≤ c ≤ r` at `r·(BAND+1) + r − c`.
pub(super) struct Band {
    pub(super) dim: usize,
    pub(super) v: Vec<f64>,
    /// `1 / D` once factored.
    inv: Vec<f64>,
}

impl Band {
    pub(super) fn new(dim: usize) -> Self {
        Self {
            dim,
            v: vec![0.0; dim * (BAND + 1)],
            inv: Vec::new(),
        }
    }

    pub(super) fn add(&mut self, r: usize, c: usize, x: f64) {
        let (r, c) = if r >= c { (r, c) } else { (c, r) };
        self.v[r * (BAND + 1) + r - c] += x;
    }

    /// `LDLᵀ` in place (unit `L` below the diagonal, `D` on it, `1 / D` in `inv`); `None` at
    /// a zero pivot. Row `k` needs `t_j = L(k, j) D(j)` for the `BAND` columns before it,
    /// from the rows above (unrolled past the first `BAND` rows: the same operations in the
    /// same order).
    pub(super) fn factor(self) -> Option<Band> {
        let mut f = self;
        let w = BAND + 1;
        f.inv.resize(f.dim, 0.0);
        for k in 0..f.dim.min(BAND) {
            let mut t = [0.0; BAND];
            for j in 0..k {
                let mut x = f.v[k * w + k - j];
                for p in 0..j {
                    x -= t[p] * f.v[j * w + j - p];
                }
                t[j] = x;
            }
            let mut d = f.v[k * w];
            for j in 0..k {
                let l = t[j] * f.inv[j];
                f.v[k * w + k - j] = l;
                d -= t[j] * l;
            }
            f.inv[k] = pivot(d)?;
            f.v[k * w] = d;
        }
        let (rows, _) = f.v.as_chunks_mut::<{ BAND + 1 }>();
        for k in BAND..f.dim {
            let (above, below) = rows.split_at_mut(k);
            let [_, r3, r2, r1] = &above[k - BAND..] else {
                unreachable!("four rows above row {k}")
            };
            let row = &mut below[0];
            let t0 = row[4];
            let t1 = row[3] - t0 * r3[1];
            let t2 = row[2] - t0 * r2[2] - t1 * r2[1];
            let t3 = row[1] - t0 * r1[3] - t1 * r1[2] - t2 * r1[1];
            let inv = &f.inv[k - BAND..k];
            let (l0, l1, l2, l3) = (t0 * inv[0], t1 * inv[1], t2 * inv[2], t3 * inv[3]);
            let d = row[0] - t0 * l0 - t1 * l1 - t2 * l2 - t3 * l3;
            *row = [d, l3, l2, l1, l0];
            f.inv[k] = pivot(d)?;
        }
        Some(f)
    }

    /// Solves `L D Lᵀ y = rhs` with the factor (row `k` of `L` is `v[k·(BAND+1) + d]` for
    /// `L(k, k − d)`, `d = 1…BAND`): forward `y_k −= Σ_d L(k, k − d) y_{k−d}`, then `y /= D`,
    /// then backward `y_k −= Σ_d L(k + d, k) y_{k+d}` (`d` from `BAND` down to 1), the last
    /// `BAND` values of each pass held in registers.
    pub(super) fn solve(&self, rhs: &mut [f64]) {
        self.solve_from(None, rhs);
    }

    /// [`Band::solve`] of `src` into `rhs` (read as the forward pass reaches each value: no
    /// copy first), or of `rhs` in place without one.
    pub(super) fn solve_from(&self, src: Option<&[f64]>, rhs: &mut [f64]) {
        let (rows, _) = self.v.as_chunks::<{ BAND + 1 }>();
        let rows = &rows[..self.dim];
        let head = self.dim.min(BAND);
        for k in 0..head {
            if let Some(src) = src {
                rhs[k] = src[k];
            }
            for d in 1..=k {
                rhs[k] -= rows[k][d] * rhs[k - d];
            }
        }
        if self.dim > BAND {
            let (mut y1, mut y2, mut y3, mut y4) = (rhs[3], rhs[2], rhs[1], rhs[0]);
            let rows = rows[BAND..].iter().zip(&mut rhs[BAND..self.dim]);
            match src {
                Some(src) => {
                    for ((row, y), &b) in rows.zip(&src[BAND..self.dim]) {
                        *y = b - (row[1] * y1 + row[2] * y2 + row[3] * y3 + row[4] * y4);
                        (y4, y3, y2, y1) = (y3, y2, y1, *y);
                    }
                }
                None => {
                    for (row, y) in rows {
                        *y -= row[1] * y1 + row[2] * y2 + row[3] * y3 + row[4] * y4;
                        (y4, y3, y2, y1) = (y3, y2, y1, *y);
                    }
                }
            }
        }
        // (`y /= D` as each value is reached: the same operations in the same order)
        let tail = self.dim.saturating_sub(BAND);
        for k in (tail..self.dim).rev() {
            rhs[k] *= self.inv[k];
            for d in (1..=(self.dim - 1 - k)).rev() {
                rhs[k] -= rows[k + d][d] * rhs[k + d];
            }
        }
        if self.dim > BAND {
            let k = tail;
            let (mut x1, mut x2, mut x3, mut x4) = (rhs[k], rhs[k + 1], rhs[k + 2], rhs[k + 3]);
            for k in (0..tail).rev() {
                let [r1, r2, r3, r4] = &rows[k + 1..k + 1 + BAND] else {
                    unreachable!("four rows below row {k}")
                };
                let x = &mut rhs[k];
                *x *= self.inv[k];
                *x -= r4[4] * x4;
                *x -= r3[3] * x3;
                *x -= r2[2] * x2;
                *x -= r1[1] * x1;
                (x4, x3, x2, x1) = (x3, x2, x1, *x);
            }
        }
    }
}

/// `1 / d` for a pivot `d`; `None` where it is zero or not finite.
fn pivot(d: f64) -> Option<f64> {
    (d != 0.0 && d.is_finite()).then(|| 1.0 / d)
}
