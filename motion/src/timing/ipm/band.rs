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
    /// a zero pivot.
    pub(super) fn factor(self) -> Option<Band> {
        let mut f = self;
        let w = BAND + 1;
        f.inv.resize(f.dim, 0.0);
        for k in 0..f.dim {
            let lo = k.saturating_sub(BAND);
            // t_j = L(k, j) D(j), from the rows above
            let mut t = [0.0; BAND];
            for j in lo..k {
                let mut x = f.v[k * w + k - j];
                for p in lo..j {
                    x -= t[p - lo] * f.v[j * w + j - p];
                }
                t[j - lo] = x;
            }
            let mut d = f.v[k * w];
            for j in lo..k {
                let l = t[j - lo] * f.inv[j];
                f.v[k * w + k - j] = l;
                d -= t[j - lo] * l;
            }
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            f.v[k * w] = d;
            f.inv[k] = 1.0 / d;
        }
        Some(f)
    }

    /// Solves `L D Lᵀ y = rhs` with the factor (row `k` of `L` is `v[k·(BAND+1) + d]` for
    /// `L(k, k − d)`, `d = 1…BAND`: the forward pass reads it, the backward one subtracts
    /// with it once `y_k` is known).
    pub(super) fn solve(&self, rhs: &mut [f64]) {
        let w = BAND + 1;
        let rows = self.v.chunks_exact(w).take(self.dim);
        for (k, row) in rows.clone().enumerate() {
            if k >= BAND {
                let r = &rhs[k - BAND..k];
                rhs[k] -= row[1] * r[3] + row[2] * r[2] + row[3] * r[1] + row[4] * r[0];
            } else {
                for d in 1..=k {
                    rhs[k] -= row[d] * rhs[k - d];
                }
            }
        }
        for (x, inv) in rhs.iter_mut().zip(&self.inv) {
            *x *= inv;
        }
        for (k, row) in rows.enumerate().rev() {
            let x = rhs[k];
            if k >= BAND {
                let r = &mut rhs[k - BAND..k];
                r[3] -= row[1] * x;
                r[2] -= row[2] * x;
                r[1] -= row[3] * x;
                r[0] -= row[4] * x;
            } else {
                for d in 1..=k {
                    rhs[k - d] -= row[d] * x;
                }
            }
        }
    }
}
