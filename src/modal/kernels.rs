//! Dense kernels of the time step: the effective matrix's Cholesky factor stored by column panels
//! without the blocks the track's layout makes zero ([`PanelFactor`]), a symmetric matrix stored
//! by its nonzero blocks ([`BlockSymmetric`]), and the column primitives they share
//! ([`Kernels`]: y += Σ s_c a_c and the dot products a_c · x).
//!
//! A time step reads the factor twice (forward and backward substitution), its rail block once
//! more (the wheels) and the damping blocks once; it is bound by how fast those entries come from
//! the cache, not by arithmetic. The kernels read each stored entry once per use, several columns
//! at a time (eight in the factor's panels, four elsewhere), so that every load of x or y serves
//! several multiply–adds. pulp picks AVX2 with FMA at run time where the processor has it and
//! falls back to scalar code elsewhere (the tests run both).

use faer::{Mat, MatRef};
use pulp::{Arch, Simd, WithSimd};

/// Columns processed together by the kernels (and the most a caller passes per call to make
/// full use of them).
pub const WIDTH: usize = 4;

/// Columns of the factor stored and substituted together: a wider panel serves more
/// multiply–adds per load and store of x and has fewer per-panel costs.
const PANEL: usize = 8;

/// y += Σ_c s[c] · a[c], with every a[c] as long as y.
#[inline(always)]
fn axpy<S: Simd, const W: usize>(simd: S, y: &mut [f64], a: [&[f64]; W], s: [f64; W]) {
    let n = y.len();
    for col in &a {
        assert_eq!(col.len(), n, "column and vector lengths");
    }
    let (yh, yt) = S::as_mut_simd_f64s(y);
    let heads: [&[S::f64s]; W] = std::array::from_fn(|c| S::as_simd_f64s(a[c]).0);
    let sv: [S::f64s; W] = std::array::from_fn(|c| simd.splat_f64s(s[c]));
    for (i, yi) in yh.iter_mut().enumerate() {
        let mut acc = *yi;
        for c in 0..W {
            acc = simd.mul_add_f64s(sv[c], heads[c][i], acc);
        }
        *yi = acc;
    }
    let off = n - yt.len();
    for (i, yi) in yt.iter_mut().enumerate() {
        for c in 0..W {
            *yi += s[c] * a[c][off + i];
        }
    }
}

/// a[c] · x for every c, with every a[c] as long as x. Two accumulators per column keep the
/// multiply–add latency off the critical path (wider groups have enough chains with one; two
/// would not fit the registers).
#[inline(always)]
fn dots<S: Simd, const W: usize>(simd: S, x: &[f64], a: [&[f64]; W]) -> [f64; W] {
    let n = x.len();
    for col in &a {
        assert_eq!(col.len(), n, "column and vector lengths");
    }
    let (xh, xt) = S::as_simd_f64s(x);
    let heads: [&[S::f64s]; W] = std::array::from_fn(|c| S::as_simd_f64s(a[c]).0);
    let zero = simd.splat_f64s(0.0);
    let (mut even, mut odd) = ([zero; W], [zero; W]);
    if W > WIDTH {
        for (i, &xi) in xh.iter().enumerate() {
            for c in 0..W {
                even[c] = simd.mul_add_f64s(heads[c][i], xi, even[c]);
            }
        }
    } else {
        dots_pairs(simd, xh, &heads, &mut even, &mut odd);
    }
    let mut out: [f64; W] =
        std::array::from_fn(|c| simd.reduce_sum_f64s(simd.add_f64s(even[c], odd[c])));
    let off = n - xt.len();
    for (i, &xi) in xt.iter().enumerate() {
        for c in 0..W {
            out[c] += a[c][off + i] * xi;
        }
    }
    out
}

/// The vector part of [`dots`] with two accumulators per column.
#[inline(always)]
fn dots_pairs<S: Simd, const W: usize>(
    simd: S,
    xh: &[S::f64s],
    heads: &[&[S::f64s]; W],
    even: &mut [S::f64s; W],
    odd: &mut [S::f64s; W],
) {
    let pairs = xh.len() / 2;
    for i in 0..pairs {
        let (x0, x1) = (xh[2 * i], xh[2 * i + 1]);
        for c in 0..W {
            even[c] = simd.mul_add_f64s(heads[c][2 * i], x0, even[c]);
            odd[c] = simd.mul_add_f64s(heads[c][2 * i + 1], x1, odd[c]);
        }
    }
    if xh.len() % 2 == 1 {
        let i = xh.len() - 1;
        for c in 0..W {
            even[c] = simd.mul_add_f64s(heads[c][i], xh[i], even[c]);
        }
    }
}

/// y_k += Σ_c s[k][c] · a[c] for R vectors y_k at once: each load of a serves R × 4 multiply–adds.
#[inline(always)]
fn axpy_rhs<S: Simd, const W: usize, const R: usize>(
    simd: S,
    y: [&mut [f64]; R],
    a: [&[f64]; W],
    s: [[f64; W]; R],
) {
    let n = a[0].len();
    for col in &a {
        assert_eq!(col.len(), n, "column lengths");
    }
    for v in &y {
        assert_eq!(v.len(), n, "column and vector lengths");
    }
    let heads: [&[S::f64s]; W] = std::array::from_fn(|c| S::as_simd_f64s(a[c]).0);
    let nh = heads[0].len();
    let sv: [[S::f64s; W]; R] =
        std::array::from_fn(|k| std::array::from_fn(|c| simd.splat_f64s(s[k][c])));
    let mut y = y;
    let parts: [(&mut [S::f64s], &mut [f64]); R] = y.each_mut().map(|v| S::as_mut_simd_f64s(v));
    for i in 0..nh {
        let ai: [S::f64s; W] = std::array::from_fn(|c| heads[c][i]);
        for k in 0..R {
            let yi = &mut parts[k].0[i];
            let mut acc = *yi;
            for c in 0..W {
                acc = simd.mul_add_f64s(sv[k][c], ai[c], acc);
            }
            *yi = acc;
        }
    }
    let off = n - parts[0].1.len();
    for k in 0..R {
        for (i, yi) in parts[k].1.iter_mut().enumerate() {
            for c in 0..W {
                *yi += s[k][c] * a[c][off + i];
            }
        }
    }
}

/// y += Σ_c s[c] · a[c] for any number of columns.
#[inline(always)]
fn axpy_cols<S: Simd>(simd: S, y: &mut [f64], a: &[&[f64]], s: &[f64]) {
    assert_eq!(a.len(), s.len(), "one coefficient per column");
    for (a, s) in a.chunks(WIDTH).zip(s.chunks(WIDTH)) {
        match a.len() {
            1 => axpy(simd, y, [a[0]], [s[0]]),
            2 => axpy(simd, y, [a[0], a[1]], [s[0], s[1]]),
            3 => axpy(simd, y, [a[0], a[1], a[2]], [s[0], s[1], s[2]]),
            _ => axpy(simd, y, [a[0], a[1], a[2], a[3]], [s[0], s[1], s[2], s[3]]),
        }
    }
}

/// out[c] = a[c] · x (or += when `add`) for any number of columns.
#[inline(always)]
fn dots_cols<S: Simd>(simd: S, x: &[f64], a: &[&[f64]], out: &mut [f64], add: bool) {
    assert_eq!(a.len(), out.len(), "one output per column");
    for (a, out) in a.chunks(WIDTH).zip(out.chunks_mut(WIDTH)) {
        let d: [f64; WIDTH] = match a.len() {
            1 => {
                let [d0] = dots(simd, x, [a[0]]);
                [d0, 0.0, 0.0, 0.0]
            }
            2 => {
                let [d0, d1] = dots(simd, x, [a[0], a[1]]);
                [d0, d1, 0.0, 0.0]
            }
            3 => {
                let [d0, d1, d2] = dots(simd, x, [a[0], a[1], a[2]]);
                [d0, d1, d2, 0.0]
            }
            _ => dots(simd, x, [a[0], a[1], a[2], a[3]]),
        };
        for (o, d) in out.iter_mut().zip(d) {
            if add {
                *o += d;
            } else {
                *o = d;
            }
        }
    }
}

/// The column primitives, dispatched to the processor's vector instructions.
#[derive(Clone, Copy, Debug)]
pub struct Kernels {
    arch: Arch,
}

impl Default for Kernels {
    fn default() -> Self {
        Self { arch: Arch::new() }
    }
}

impl Kernels {
    /// `y += Σ_c s[c] · a[c]`; every column as long as y.
    pub fn axpy(&self, y: &mut [f64], a: &[&[f64]], s: &[f64]) {
        struct Op<'a, 'b> {
            y: &'a mut [f64],
            a: &'a [&'b [f64]],
            s: &'a [f64],
        }
        impl WithSimd for Op<'_, '_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                axpy_cols(simd, self.y, self.a, self.s);
            }
        }
        self.arch.dispatch(Op { y, a, s });
    }

    /// `out[j] = a_j[row0..] · x` for every column j of `a`, in one pass.
    pub fn gemv_t(&self, a: &Mat<f64>, row0: usize, x: &[f64], out: &mut [f64]) {
        assert_eq!(a.nrows(), row0 + x.len(), "matrix rows and vector length");
        assert_eq!(a.ncols(), out.len(), "matrix columns and output length");
        struct Op<'a> {
            a: &'a Mat<f64>,
            row0: usize,
            x: &'a [f64],
            out: &'a mut [f64],
        }
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                let Op { a, row0, x, out } = self;
                let n = a.ncols();
                for (j0, out) in (0..n).step_by(WIDTH).zip(out.chunks_mut(WIDTH)) {
                    let cols: [&[f64]; WIDTH] =
                        std::array::from_fn(|c| &a.col_as_slice((j0 + c).min(n - 1))[row0..]);
                    dots_cols(simd, x, &cols[..out.len()], out, false);
                }
            }
        }
        self.arch.dispatch(Op { a, row0, x, out });
    }

    /// `out[i + k m] = a_{idx[i]}[row0..] · v_k` for the m = idx.len() selected columns of `a` and
    /// the vectors v_k stored one after the other in `v` (a.nrows() − row0 entries each).
    pub fn dots_selected(
        &self,
        a: &Mat<f64>,
        idx: &[usize],
        row0: usize,
        v: &[f64],
        out: &mut [f64],
    ) {
        let m = a.nrows() - row0;
        let nv = v.len().checked_div(m).unwrap_or(0);
        assert_eq!(v.len(), nv * m, "whole vectors of {m} entries");
        assert_eq!(
            out.len(),
            nv * idx.len(),
            "one product per column and vector"
        );
        struct Op<'a> {
            a: &'a Mat<f64>,
            idx: &'a [usize],
            row0: usize,
            v: &'a [f64],
            out: &'a mut [f64],
        }
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                let Op {
                    a,
                    idx,
                    row0,
                    v,
                    out,
                } = self;
                let m = a.nrows() - row0;
                let nv = v.len().checked_div(m).unwrap_or(0);
                let ns = idx.len();
                let mut d = [0.0; WIDTH];
                for (i, &j) in idx.iter().enumerate() {
                    let col = &a.col_as_slice(j)[row0..];
                    for k0 in (0..nv).step_by(WIDTH) {
                        let w = WIDTH.min(nv - k0);
                        let vs: [&[f64]; WIDTH] = std::array::from_fn(|c| {
                            let k = (k0 + c).min(nv - 1);
                            &v[k * m..(k + 1) * m]
                        });
                        dots_cols(simd, col, &vs[..w], &mut d[..w], false);
                        for c in 0..w {
                            out[i + (k0 + c) * ns] = d[c];
                        }
                    }
                }
            }
        }
        self.arch.dispatch(Op {
            a,
            idx,
            row0,
            v,
            out,
        });
    }

    /// `out[c] = a[c] · x`; every column as long as x.
    pub fn dots(&self, x: &[f64], a: &[&[f64]], out: &mut [f64]) {
        struct Op<'a, 'b> {
            x: &'a [f64],
            a: &'a [&'b [f64]],
            out: &'a mut [f64],
        }
        impl WithSimd for Op<'_, '_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                dots_cols(simd, self.x, self.a, self.out, false);
            }
        }
        self.arch.dispatch(Op { x, a, out });
    }
}

/// Columns `c0..c1` of a lower triangular factor that share one pattern: dense from the diagonal
/// to row `dense_end`, zero from there to row `tail0`, dense again from `tail0` to the last row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColumnPattern {
    /// First column.
    pub c0: usize,
    /// One past the last column.
    pub c1: usize,
    /// End of the dense rows below the diagonal (≥ c1).
    pub dense_end: usize,
    /// Start of the dense tail (≥ dense_end; n for no tail).
    pub tail0: usize,
}

/// Up to [`PANEL`] columns stored together: rows c0..dense_end, then rows tail0..n, per column.
#[derive(Clone, Copy, Debug)]
struct Panel {
    c0: usize,
    w: usize,
    dense_end: usize,
    tail0: usize,
    offset: usize,
    ld: usize,
    /// Reciprocals of the diagonal entries (a multiplication is quicker than a division on the
    /// substitution's critical path).
    inv: [f64; PANEL],
}

impl Panel {
    /// The stored entries of column `c` of the panel.
    fn column<'a>(&self, data: &'a [f64], c: usize) -> &'a [f64] {
        &data[self.offset + c * self.ld..self.offset + (c + 1) * self.ld]
    }
}

/// A lower triangular Cholesky factor L stored by panels of four columns, each without the rows
/// its [`ColumnPattern`] declares zero, with forward (L x = b) and backward (Lᵀ x = b)
/// substitution in place.
#[derive(Clone, Debug)]
pub struct PanelFactor {
    n: usize,
    panels: Vec<Panel>,
    data: Vec<f64>,
    kernels: Kernels,
}

impl PanelFactor {
    /// Stores the lower triangle of `l` by the column groups `patterns`, which must cover the
    /// columns 0..n in order. A group whose declared zero rows hold anything but zeros is stored
    /// without the gap, so the factor is always exact.
    pub fn new(l: MatRef<'_, f64>, patterns: &[ColumnPattern]) -> Self {
        let n = l.nrows();
        assert_eq!(l.ncols(), n, "a square factor");
        let mut panels = Vec::new();
        let mut data = Vec::new();
        let mut next = 0;
        for p in patterns {
            assert!(
                p.c0 == next && p.c0 <= p.c1 && p.c1 <= p.dense_end && p.dense_end <= p.tail0,
                "column patterns in order, with c1 ≤ dense_end ≤ tail0: {p:?}"
            );
            assert!(p.tail0 <= n, "tail start {} beyond {n} rows", p.tail0);
            next = p.c1;
            let zero_gap = (p.c0..p.c1).all(|j| (p.dense_end..p.tail0).all(|i| l[(i, j)] == 0.0));
            let tail0 = if zero_gap { p.tail0 } else { p.dense_end };
            let mut c0 = p.c0;
            while c0 < p.c1 {
                let w = PANEL.min(p.c1 - c0);
                let ld = (p.dense_end - c0) + (n - tail0);
                let mut inv = [0.0; PANEL];
                for (c, inv) in inv[..w].iter_mut().enumerate() {
                    *inv = 1.0 / l[(c0 + c, c0 + c)];
                }
                let panel = Panel {
                    c0,
                    w,
                    dense_end: p.dense_end,
                    tail0,
                    offset: data.len(),
                    ld,
                    inv,
                };
                for c in 0..w {
                    let j = c0 + c;
                    // Rows above the diagonal inside the panel's triangle are stored as zeros.
                    data.extend((c0..p.dense_end).map(|i| if i >= j { l[(i, j)] } else { 0.0 }));
                    data.extend((tail0..n).map(|i| l[(i, j)]));
                }
                panels.push(panel);
                c0 += w;
            }
        }
        assert_eq!(next, n, "column patterns must cover all {n} columns");
        Self {
            n,
            panels,
            data,
            kernels: Kernels::default(),
        }
    }

    /// Number of stored entries.
    #[cfg(test)]
    pub fn stored(&self) -> usize {
        self.data.len()
    }

    /// Solves L x = b in place.
    pub fn solve_lower(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n, "right-hand side length");
        self.solve_lower_trailing(0, x, 1);
    }

    /// Solves L₂₂ X = B in place for the trailing block of L from row and column `first` (a panel
    /// boundary): `x` holds `cols` right-hand sides of n − first rows, column after column.
    pub fn solve_lower_trailing(&self, first: usize, x: &mut [f64], cols: usize) {
        let m = self.n - first;
        assert_eq!(x.len(), m * cols, "{cols} right-hand sides of {m} rows");
        let start = self.panels.partition_point(|p| p.c0 < first);
        assert!(
            start == self.panels.len() || self.panels[start].c0 == first,
            "row {first} is not a panel boundary"
        );
        struct Op<'a> {
            f: &'a PanelFactor,
            start: usize,
            first: usize,
            x: &'a mut [f64],
        }
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                let Op { f, start, first, x } = self;
                let m = f.n - first;
                // Up to four right-hand sides share each pass over the factor.
                for x in x.chunks_mut(WIDTH * m) {
                    match x.len() / m {
                        1 => forward::<S, 1>(simd, f, start, first, x),
                        2 => forward::<S, 2>(simd, f, start, first, x),
                        3 => forward::<S, 3>(simd, f, start, first, x),
                        _ => forward::<S, 4>(simd, f, start, first, x),
                    }
                }
            }
        }
        self.kernels.arch.dispatch(Op {
            f: self,
            start,
            first,
            x,
        });
    }

    /// Solves Lᵀ x = b in place.
    pub fn solve_upper(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n, "right-hand side length");
        struct Op<'a> {
            f: &'a PanelFactor,
            x: &'a mut [f64],
        }
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                let Op { f, x } = self;
                for p in f.panels.iter().rev() {
                    match p.w {
                        1 => backward::<S, 1>(simd, f, p, x),
                        2 => backward::<S, 2>(simd, f, p, x),
                        3 => backward::<S, 3>(simd, f, p, x),
                        4 => backward::<S, 4>(simd, f, p, x),
                        5 => backward::<S, 5>(simd, f, p, x),
                        6 => backward::<S, 6>(simd, f, p, x),
                        7 => backward::<S, 7>(simd, f, p, x),
                        _ => backward::<S, 8>(simd, f, p, x),
                    }
                }
            }
        }
        self.kernels.arch.dispatch(Op { f: self, x });
    }
}

/// Forward substitution with the panels from `start` on for R right-hand sides of n − first rows
/// each, stored one after the other in `x`.
#[inline(always)]
fn forward<S: Simd, const R: usize>(
    simd: S,
    f: &PanelFactor,
    start: usize,
    first: usize,
    x: &mut [f64],
) {
    for p in &f.panels[start..] {
        match p.w {
            1 => forward_panel::<S, 1, R>(simd, f, p, first, x),
            2 => forward_panel::<S, 2, R>(simd, f, p, first, x),
            3 => forward_panel::<S, 3, R>(simd, f, p, first, x),
            4 => forward_panel::<S, 4, R>(simd, f, p, first, x),
            5 => forward_panel::<S, 5, R>(simd, f, p, first, x),
            6 => forward_panel::<S, 6, R>(simd, f, p, first, x),
            7 => forward_panel::<S, 7, R>(simd, f, p, first, x),
            _ => forward_panel::<S, 8, R>(simd, f, p, first, x),
        }
    }
}

/// One panel of W columns of the forward substitution, for R right-hand sides.
#[inline(always)]
fn forward_panel<S: Simd, const W: usize, const R: usize>(
    simd: S,
    f: &PanelFactor,
    p: &Panel,
    first: usize,
    x: &mut [f64],
) {
    let m = f.n - first;
    let a: [&[f64]; W] = std::array::from_fn(|c| p.column(&f.data, c));
    let base = p.c0 - first;
    // The panel's triangle, right-hand side by right-hand side.
    let mut s = [[0.0; W]; R];
    for (k, sk) in s.iter_mut().enumerate() {
        let xk = &mut x[k * m..(k + 1) * m];
        for c in 0..W {
            let xj = xk[base + c] * p.inv[c];
            xk[base + c] = xj;
            for r in c + 1..W {
                xk[base + r] -= xj * a[c][r];
            }
            sk[c] = -xj;
        }
    }
    // The rows below it, then the tail, for all right-hand sides in one pass.
    let mid = p.dense_end - p.c0;
    let (lo, hi) = (base + W, p.dense_end - first);
    let mut cols = x.chunks_exact_mut(m);
    let y: [&mut [f64]; R] = std::array::from_fn(|_| &mut cols.next().expect("R columns")[lo..hi]);
    axpy_rhs(simd, y, std::array::from_fn(|c| &a[c][W..mid]), s);
    if p.tail0 < f.n {
        let lo = p.tail0 - first;
        let mut cols = x.chunks_exact_mut(m);
        let y: [&mut [f64]; R] =
            std::array::from_fn(|_| &mut cols.next().expect("R columns")[lo..]);
        axpy_rhs(simd, y, std::array::from_fn(|c| &a[c][mid..]), s);
    }
}

/// One panel of W columns of the backward substitution.
#[inline(always)]
fn backward<S: Simd, const W: usize>(simd: S, f: &PanelFactor, p: &Panel, x: &mut [f64]) {
    let a: [&[f64]; W] = std::array::from_fn(|c| p.column(&f.data, c));
    let mid = p.dense_end - p.c0;
    let mut d: [f64; W] = dots(
        simd,
        &x[p.c0 + W..p.dense_end],
        std::array::from_fn(|c| &a[c][W..mid]),
    );
    if p.tail0 < f.n {
        let t: [f64; W] = dots(simd, &x[p.tail0..], std::array::from_fn(|c| &a[c][mid..]));
        for c in 0..W {
            d[c] += t[c];
        }
    }
    for c in (0..W).rev() {
        let mut s = x[p.c0 + c] - d[c];
        for r in c + 1..W {
            s -= a[c][r] * x[p.c0 + r];
        }
        x[p.c0 + c] = s * p.inv[c];
    }
}

/// A symmetric matrix stored as its nonzero blocks on and below the diagonal of a partition of
/// its rows and columns, for y += A x. Nonzero blocks side by side in one block row are kept as
/// one (fewer, longer kernel calls).
#[derive(Clone, Debug)]
pub struct BlockSymmetric {
    n: usize,
    blocks: Vec<Tile>,
    kernels: Kernels,
}

/// Rows r0..r1 and columns c0..c1, entries column by column; `diagonal` when the rows and
/// columns are the same part (its transpose is not applied again).
#[derive(Clone, Debug)]
struct Tile {
    r0: usize,
    r1: usize,
    c0: usize,
    c1: usize,
    diagonal: bool,
    data: Vec<f64>,
}

impl BlockSymmetric {
    /// Keeps the blocks of the symmetric `a` that hold a nonzero entry, for the partition
    /// `bounds` (0 = b₀ < b₁ < … = n; empty parts are dropped).
    pub fn new(a: MatRef<'_, f64>, bounds: &[usize]) -> Self {
        let n = a.nrows();
        assert_eq!(a.ncols(), n, "a square matrix");
        let mut b: Vec<usize> = bounds.to_vec();
        b.dedup();
        assert!(
            b.first() == Some(&0) && b.last() == Some(&n) && b.windows(2).all(|w| w[0] < w[1]),
            "partition of 0..{n} in order: {bounds:?}"
        );
        let mut blocks: Vec<Tile> = Vec::new();
        for bi in 0..b.len() - 1 {
            for bj in 0..=bi {
                let (r0, r1, c0, c1) = (b[bi], b[bi + 1], b[bj], b[bj + 1]);
                if !(c0..c1).any(|j| (r0..r1).any(|i| a[(i, j)] != 0.0)) {
                    continue;
                }
                let diagonal = bi == bj;
                let columns = (c0..c1).flat_map(|j| (r0..r1).map(move |i| a[(i, j)]));
                match blocks.last_mut() {
                    Some(last) if !diagonal && !last.diagonal && last.r0 == r0 && last.c1 == c0 => {
                        last.data.extend(columns);
                        last.c1 = c1;
                    }
                    _ => blocks.push(Tile {
                        r0,
                        r1,
                        c0,
                        c1,
                        diagonal,
                        data: columns.collect(),
                    }),
                }
            }
        }
        Self {
            n,
            blocks,
            kernels: Kernels::default(),
        }
    }

    /// Number of stored entries.
    #[cfg(test)]
    pub fn stored(&self) -> usize {
        self.blocks.iter().map(|b| b.data.len()).sum()
    }

    /// y += A x.
    pub fn apply_add(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.n, "vector length");
        assert_eq!(y.len(), self.n, "vector length");
        struct Op<'a> {
            m: &'a BlockSymmetric,
            x: &'a [f64],
            y: &'a mut [f64],
        }
        impl WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                let Op { m, x, y } = self;
                for blk in &m.blocks {
                    let rows = blk.r1 - blk.r0;
                    debug_assert_eq!(blk.data.len(), rows * (blk.c1 - blk.c0));
                    for (k, cols) in blk.data.chunks(rows * WIDTH).enumerate() {
                        let j0 = blk.c0 + k * WIDTH;
                        let w = cols.len() / rows;
                        let mut a = [&[][..]; WIDTH];
                        for (c, a) in a.iter_mut().enumerate().take(w) {
                            *a = &cols[c * rows..(c + 1) * rows];
                        }
                        axpy_cols(simd, &mut y[blk.r0..blk.r1], &a[..w], &x[j0..j0 + w]);
                        if !blk.diagonal {
                            let (xr, yc) = (&x[blk.r0..blk.r1], &mut y[j0..j0 + w]);
                            dots_cols(simd, xr, &a[..w], yc, true);
                        }
                    }
                }
            }
        }
        self.kernels.arch.dispatch(Op { m: self, x, y });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, Side};

    /// The kernels this processor dispatches to and, on x86-64, the scalar fallback that a
    /// processor without AVX2 runs: every test below runs with both.
    fn variants() -> Vec<Kernels> {
        let mut v = vec![Kernels::default()];
        #[cfg(target_arch = "x86_64")]
        v.push(Kernels {
            arch: pulp::Arch::Scalar,
        });
        v
    }

    fn random(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// A symmetric positive definite matrix with the block pattern of the track's layout: a
    /// block uncoupled from the rest, blocks coupled only to the last two, and two dense blocks.
    fn patterned(seed: &mut u64) -> (Mat<f64>, Vec<ColumnPattern>, Vec<usize>) {
        let (nv, per, slabs, nh, nr) = (7, 3, 5, 9, 13);
        let n = nv + per * slabs + nh + nr;
        let h0 = nv + per * slabs;
        let r0 = h0 + nh;
        let block = |i: usize| {
            if i < nv {
                0
            } else if i < h0 {
                1 + (i - nv) / per
            } else if i < r0 {
                100
            } else {
                101
            }
        };
        // The vehicle is coupled to nothing else, the slabs to themselves and to the base and
        // rail, the base and rail to everything but the vehicle.
        let coupled = |i: usize, j: usize| {
            let (bi, bj) = (block(i), block(j));
            bi == bj || (bi != 0 && bj != 0 && (bi >= 100 || bj >= 100))
        };
        let mut b = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..=i {
                if coupled(i, j) {
                    b[(i, j)] = random(seed);
                    b[(j, i)] = b[(i, j)];
                }
            }
            b[(i, i)] = n as f64;
        }
        let mut patterns = vec![ColumnPattern {
            c0: 0,
            c1: nv,
            dense_end: nv,
            tail0: n,
        }];
        for s in 0..slabs {
            let c0 = nv + s * per;
            patterns.push(ColumnPattern {
                c0,
                c1: c0 + per,
                dense_end: c0 + per,
                tail0: h0,
            });
        }
        patterns.push(ColumnPattern {
            c0: h0,
            c1: r0,
            dense_end: n,
            tail0: n,
        });
        patterns.push(ColumnPattern {
            c0: r0,
            c1: n,
            dense_end: n,
            tail0: n,
        });
        let mut bounds = vec![0, nv];
        bounds.extend((1..=slabs).map(|s| nv + s * per));
        bounds.extend([r0, n]);
        (b, patterns, bounds)
    }

    /// Forward, trailing and backward substitution with the panel factor agree with faer's dense
    /// triangular solves to 1e-13 (relative to the solution; the factor is well conditioned), and
    /// the declared zero blocks are dropped.
    #[test]
    fn panel_factor_solves_like_the_dense_factor() {
        let mut seed = 0x2545_F491_4F6C_DD1D_u64;
        let (a, patterns, _) = patterned(&mut seed);
        let l = a
            .llt(Side::Lower)
            .expect("positive definite")
            .L()
            .to_owned();
        for kernels in variants() {
            let mut f = PanelFactor::new(l.as_ref(), &patterns);
            f.kernels = kernels;
            check_panel_factor(&f, l.as_ref(), &patterns, &mut seed);
        }
    }

    fn check_panel_factor(
        f: &PanelFactor,
        l: MatRef<'_, f64>,
        patterns: &[ColumnPattern],
        seed: &mut u64,
    ) {
        use faer::linalg::triangular_solve::{
            solve_lower_triangular_in_place, solve_upper_triangular_in_place,
        };
        let n = l.nrows();
        assert!(f.stored() < n * (n + 1) / 2, "zero blocks are not stored");
        let b: Vec<f64> = (0..n).map(|_| random(seed)).collect();
        let check = |got: &[f64], want: MatRef<'_, f64>| {
            let scale = (0..want.nrows())
                .map(|i| want[(i, 0)].abs())
                .fold(0.0, f64::max);
            for i in 0..want.nrows() {
                assert!((got[i] - want[(i, 0)]).abs() < 1e-13 * scale, "row {i}");
            }
        };
        let mut x = b.clone();
        f.solve_lower(&mut x);
        let mut want = Mat::from_fn(n, 1, |i, _| b[i]);
        solve_lower_triangular_in_place(l.as_ref(), want.as_mut(), faer::Par::Seq);
        check(&x, want.as_ref());

        let mut x = b.clone();
        f.solve_upper(&mut x);
        let mut want = Mat::from_fn(n, 1, |i, _| b[i]);
        solve_upper_triangular_in_place(l.as_ref().transpose(), want.as_mut(), faer::Par::Seq);
        check(&x, want.as_ref());

        let first = patterns.last().expect("rail block").c0;
        let m = n - first;
        let mut x: Vec<f64> = (0..3 * m).map(|_| random(seed)).collect();
        let mut want = Mat::from_fn(m, 3, |i, k| x[k * m + i]);
        f.solve_lower_trailing(first, &mut x, 3);
        solve_lower_triangular_in_place(
            l.as_ref().submatrix(first, first, m, m),
            want.as_mut(),
            faer::Par::Seq,
        );
        for k in 0..3 {
            check(&x[k * m..(k + 1) * m], want.as_ref().col(k).as_mat());
        }
    }

    /// A pattern that declares a nonzero block zero is stored without the gap: still exact.
    #[test]
    fn a_wrong_pattern_costs_storage_not_accuracy() {
        let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
        let n = 11;
        let mut a = Mat::from_fn(n, n, |_, _| random(&mut seed));
        a = &a * a.transpose() + Mat::<f64>::identity(n, n) * n as f64;
        let l = a
            .llt(Side::Lower)
            .expect("positive definite")
            .L()
            .to_owned();
        let f = PanelFactor::new(
            l.as_ref(),
            &[
                ColumnPattern {
                    c0: 0,
                    c1: 5,
                    dense_end: 5,
                    tail0: 8,
                },
                ColumnPattern {
                    c0: 5,
                    c1: n,
                    dense_end: n,
                    tail0: n,
                },
            ],
        );
        let b: Vec<f64> = (0..n).map(|_| random(&mut seed)).collect();
        let mut x = b.clone();
        f.solve_lower(&mut x);
        f.solve_upper(&mut x);
        // x = A⁻¹ b: check A x = b.
        for i in 0..n {
            let r: f64 = (0..n).map(|j| a[(i, j)] * x[j]).sum();
            assert!(
                (r - b[i]).abs() < 1e-12 * n as f64,
                "row {i}: {r} vs {}",
                b[i]
            );
        }
    }

    /// The block product equals the dense product to 1e-14 of the largest entry and keeps only
    /// the nonzero blocks.
    #[test]
    fn block_symmetric_product_matches_the_dense_one() {
        let mut seed = 0xD1B5_4A32_D192_ED03_u64;
        let (a, _, bounds) = patterned(&mut seed);
        let r0 = bounds[bounds.len() - 2];
        // The part before the rail, as the damping operator uses it.
        let a0 = a.as_ref().submatrix(0, 0, r0, r0);
        let mut b0 = bounds.clone();
        b0.pop();
        let mut m = BlockSymmetric::new(a0, &b0);
        for kernels in variants() {
            m.kernels = kernels;
            check_block_product(&m, a0, &mut seed);
        }
    }

    fn check_block_product(m: &BlockSymmetric, a0: MatRef<'_, f64>, seed: &mut u64) {
        let r0 = a0.nrows();
        assert!(m.stored() < r0 * r0, "zero blocks are not stored");
        let x: Vec<f64> = (0..r0).map(|_| random(seed)).collect();
        let mut y = vec![1.0; r0];
        m.apply_add(&x, &mut y);
        let scale = (0..r0)
            .map(|i| (0..r0).map(|j| (a0[(i, j)] * x[j]).abs()).sum::<f64>())
            .fold(0.0, f64::max);
        for i in 0..r0 {
            let want = 1.0 + (0..r0).map(|j| a0[(i, j)] * x[j]).sum::<f64>();
            assert!((y[i] - want).abs() < 1e-14 * scale, "row {i}");
        }
    }

    /// The column primitives against plain loops, for every column count up to nine and lengths
    /// that are not multiples of the vector width.
    #[test]
    fn column_primitives_match_plain_loops() {
        let mut seed = 0xA076_1D64_78BD_642F_u64;
        for k in variants() {
            check_primitives(&k, &mut seed);
        }
    }

    fn check_primitives(k: &Kernels, seed: &mut u64) {
        for len in [1, 3, 4, 7, 17] {
            for ncols in 1..=9 {
                let cols: Vec<Vec<f64>> = (0..ncols)
                    .map(|_| (0..len).map(|_| random(seed)).collect())
                    .collect();
                let refs: Vec<&[f64]> = cols.iter().map(|c| &c[..]).collect();
                let s: Vec<f64> = (0..ncols).map(|_| random(seed)).collect();
                let x: Vec<f64> = (0..len).map(|_| random(seed)).collect();
                let mut y = x.clone();
                k.axpy(&mut y, &refs, &s);
                let mut d = vec![0.0; ncols];
                k.dots(&x, &refs, &mut d);
                for i in 0..len {
                    let want = x[i] + (0..ncols).map(|c| s[c] * cols[c][i]).sum::<f64>();
                    assert!((y[i] - want).abs() < 1e-15 * ncols as f64);
                }
                for c in 0..ncols {
                    let want: f64 = (0..len).map(|i| cols[c][i] * x[i]).sum();
                    assert!((d[c] - want).abs() < 1e-15 * len as f64);
                }
            }
        }
    }
}
