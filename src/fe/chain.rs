//! The track's matrices as a chain of node blocks, and their Cholesky factor in a tree order.
//!
//! Every mesh node carries the same six unknowns ([`Slot`]): rail, slab and base deflection
//! and slope. Neighbouring nodes couple through one element, so mass, damping, stiffness and
//! the Newmark effective matrix are symmetric block tridiagonal with 6 × 6 blocks
//! ([`BlockTridiagonal`]); slots a node does not use (no slab there, a simply supported end)
//! carry a unit diagonal and nothing else.
//!
//! [`TreeFactor`] factors A = L Lᵀ by node blocks in the order: the nodes left of the
//! settlement zone from the left end inwards, the nodes right of it from the right end inwards,
//! then the zone's nodes from left to right. Each node's block row of L then couples it to one
//! *parent* only (its inward neighbour; the zone's last node is the root), so the factor is a
//! tree of chains without fill, forward and backward substitution cost O(nodes), and the zone's
//! subgrade springs — whose contact set changes from iteration to iteration — enter the factor
//! only in its last part: a new contact set refactors the zone's nodes and nothing else.
//!
//! A load on one element enters at two nodes that are parent and child, and its forward
//! substitution L⁻¹ b fills only the path from there to the root ([`Path`]). Along that path it
//! decays exponentially — the Newmark matrix of a beam on supports is strongly local — so the
//! path is cut where it has fallen below a relative tolerance of round-off size: the wheel
//! columns of the contact problem cost O(1) each whatever the track's length.

use pulp::{Arch, Simd, WithSimd};

use crate::SolveError;

/// Runs `f` compiled for the processor's vector instructions (AVX2 and FMA where present):
/// the block kernels below are `#[inline(always)]` so that they are compiled inside it.
#[inline(always)]
pub(crate) fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    struct Op<F>(F);
    impl<R, F: FnOnce() -> R> WithSimd for Op<F> {
        type Output = R;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _simd: S) -> R {
            (self.0)()
        }
    }
    Arch::new().dispatch(Op(f))
}

/// Unknowns per node.
pub const B: usize = 6;

/// A 6 × 6 block of a matrix, row-major.
pub type Mat6 = [[f64; B]; B];

/// The six unknowns of one node.
pub type Vec6 = [f64; B];

/// Where each unknown sits in a node's block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(usize)]
#[allow(
    dead_code,
    reason = "the slopes' slots complete the layout; a slope is reached as its deflection's slot + 1"
)]
pub enum Slot {
    /// Rail deflection, m.
    RailW = 0,
    /// Rail slope.
    RailT = 1,
    /// Slab deflection, m.
    SlabW = 2,
    /// Slab slope.
    SlabT = 3,
    /// Base deflection, m.
    BaseW = 4,
    /// Base slope.
    BaseT = 5,
}

const ZERO: Mat6 = [[0.0; B]; B];

/// A symmetric block-tridiagonal matrix over the mesh nodes.
#[derive(Clone, Debug)]
pub struct BlockTridiagonal {
    /// Diagonal blocks, one per node.
    pub diag: Vec<Mat6>,
    /// Block (i, i + 1), one per element.
    pub upper: Vec<Mat6>,
}

impl BlockTridiagonal {
    /// The zero matrix over `nodes` nodes.
    pub fn zeros(nodes: usize) -> Self {
        Self {
            diag: vec![ZERO; nodes],
            upper: vec![ZERO; nodes.saturating_sub(1)],
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.diag.len()
    }

    /// Adds `f` times the 4 × 4 element matrix `m` of element `i` (nodes i, i + 1), its rows on
    /// the deflection–slope slot pair starting at `rs` of both nodes and its columns on the pair
    /// at `cs` (the same pair for a beam's own matrices, two beams' pairs for a layer between
    /// them). Only the upper off-diagonal block is stored: a coupling between two beams is added
    /// both ways, (rs, cs) and (cs, rs).
    pub fn add_element(&mut self, i: usize, rs: usize, cs: usize, m: &[[f64; 4]; 4], f: f64) {
        for (r, row) in m.iter().enumerate() {
            for (c, &v) in row.iter().enumerate() {
                let (nr, sr) = (r / 2, rs + r % 2);
                let (nc, sc) = (c / 2, cs + c % 2);
                let v = f * v;
                match (nr, nc) {
                    (0, 0) => self.diag[i][sr][sc] += v,
                    (1, 1) => self.diag[i + 1][sr][sc] += v,
                    (0, 1) => self.upper[i][sr][sc] += v,
                    _ => {} // block (i + 1, i) is the transpose of block (i, i + 1)
                }
            }
        }
    }

    /// Adds `f` times the 2 × 2 coupling [[1, −1], [−1, 1]] between slots `a` and `b` of node
    /// `i` (a discrete spring or damper between two beams at a node).
    pub fn add_node_spring(&mut self, i: usize, a: usize, b: usize, f: f64) {
        let d = &mut self.diag[i];
        d[a][a] += f;
        d[b][b] += f;
        d[a][b] -= f;
        d[b][a] -= f;
    }

    /// self = Σ sₖ Aₖ over the given matrices (all of the same size).
    pub fn combine(parts: &[(f64, &BlockTridiagonal)]) -> Self {
        let nodes = parts[0].1.nodes();
        let mut out = Self::zeros(nodes);
        for &(s, m) in parts {
            for (o, b) in out.diag.iter_mut().zip(&m.diag) {
                axpy_block(o, s, b);
            }
            for (o, b) in out.upper.iter_mut().zip(&m.upper) {
                axpy_block(o, s, b);
            }
        }
        out
    }

    /// y += A x (node-major vectors of 6 per node).
    pub fn mul_add(&self, x: &[f64], y: &mut [f64]) {
        let n = self.nodes();
        for i in 0..n {
            let xi = node(x, i);
            let mut acc = mat_vec(&self.diag[i], xi);
            if i + 1 < n {
                add_assign(&mut acc, &mat_vec(&self.upper[i], node(x, i + 1)));
            }
            if i > 0 {
                add_assign(&mut acc, &mat_t_vec(&self.upper[i - 1], node(x, i - 1)));
            }
            add_assign(node_mut(y, i), &acc);
        }
    }

    /// y = g + A x + C w in one pass (gravity, the mass and the damping terms of a Newmark
    /// right-hand side).
    pub fn set_pair(g: &[f64], a: &Self, x: &[f64], c: &Self, w: &[f64], y: &mut [f64]) {
        vectorized(
            #[inline(always)]
            || Self::set_pair_impl(g, a, x, c, w, y),
        )
    }

    #[inline(always)]
    fn set_pair_impl(g: &[f64], a: &Self, x: &[f64], c: &Self, w: &[f64], y: &mut [f64]) {
        let n = a.nodes();
        let (g, x, w, y) = (nodes(g), nodes(x), nodes(w), nodes_mut(y));
        assert!(x.len() == n && w.len() == n && y.len() == n && g.len() == n);
        for i in 0..n {
            let mut acc = g[i];
            add_assign(&mut acc, &mat_vec(&a.diag[i], &x[i]));
            add_assign(&mut acc, &mat_vec(&c.diag[i], &w[i]));
            if i + 1 < n {
                add_assign(&mut acc, &mat_vec(&a.upper[i], &x[i + 1]));
                add_assign(&mut acc, &mat_vec(&c.upper[i], &w[i + 1]));
            }
            if i > 0 {
                add_assign(&mut acc, &mat_t_vec(&a.upper[i - 1], &x[i - 1]));
                add_assign(&mut acc, &mat_t_vec(&c.upper[i - 1], &w[i - 1]));
            }
            y[i] = acc;
        }
    }

    /// Stored entries.
    pub fn stored(&self) -> usize {
        (self.diag.len() + self.upper.len()) * B * B
    }
}

/// The part of a node-major vector at node `i`.
pub fn node(x: &[f64], i: usize) -> &Vec6 {
    &nodes(x)[i]
}

/// The part of a node-major vector at node `i`, mutable.
pub fn node_mut(x: &mut [f64], i: usize) -> &mut Vec6 {
    &mut nodes_mut(x)[i]
}

/// A node-major vector as its nodes.
#[inline(always)]
pub fn nodes(x: &[f64]) -> &[Vec6] {
    let (n, rest) = x.as_chunks::<B>();
    debug_assert!(rest.is_empty(), "six per node");
    n
}

/// A node-major vector as its nodes, mutable.
#[inline(always)]
pub fn nodes_mut(x: &mut [f64]) -> &mut [Vec6] {
    let (n, rest) = x.as_chunks_mut::<B>();
    debug_assert!(rest.is_empty(), "six per node");
    n
}

fn axpy_block(o: &mut Mat6, s: f64, b: &Mat6) {
    for (or, br) in o.iter_mut().zip(b) {
        for (ov, bv) in or.iter_mut().zip(br) {
            *ov += s * bv;
        }
    }
}

#[inline(always)]
fn mat_vec(m: &Mat6, x: &Vec6) -> Vec6 {
    let mut y = [0.0; B];
    for r in 0..B {
        let mut s = 0.0;
        for c in 0..B {
            s += m[r][c] * x[c];
        }
        y[r] = s;
    }
    y
}

#[inline(always)]
fn mat_t_vec(m: &Mat6, x: &Vec6) -> Vec6 {
    let mut y = [0.0; B];
    for r in 0..B {
        for c in 0..B {
            y[c] += m[r][c] * x[r];
        }
    }
    y
}

fn transpose(m: &Mat6) -> Mat6 {
    let mut t = ZERO;
    for r in 0..B {
        for c in 0..B {
            t[c][r] = m[r][c];
        }
    }
    t
}

#[inline(always)]
fn add_assign(y: &mut Vec6, x: &Vec6) {
    for (a, b) in y.iter_mut().zip(x) {
        *a += b;
    }
}

#[inline(always)]
fn sub_assign(y: &mut Vec6, x: &Vec6) {
    for (a, b) in y.iter_mut().zip(x) {
        *a -= b;
    }
}

/// In-place lower Cholesky factor of a symmetric positive definite block (the lower triangle is
/// read; the upper one is zeroed), with the reciprocals of its diagonal on the diagonal so that
/// the solves multiply instead of dividing.
fn cholesky(s: &mut Mat6) -> Result<(), SolveError> {
    for j in 0..B {
        let mut d = s[j][j];
        for k in 0..j {
            d -= s[j][k] * s[j][k];
        }
        // NaN is not positive either.
        if d.is_nan() || d <= 0.0 {
            return Err(SolveError::NotPositiveDefinite);
        }
        let inv = 1.0 / d.sqrt();
        s[j][j] = inv;
        for i in j + 1..B {
            let mut v = s[i][j];
            for k in 0..j {
                v -= s[i][k] * s[j][k];
            }
            s[i][j] = v * inv;
        }
        for k in j + 1..B {
            s[j][k] = 0.0;
        }
    }
    Ok(())
}

/// x = L⁻¹ x for a factor of [`cholesky`] (reciprocal diagonal).
#[inline(always)]
fn solve_l(l: &Mat6, x: &mut Vec6) {
    for i in 0..B {
        let mut v = x[i];
        for k in 0..i {
            v -= l[i][k] * x[k];
        }
        x[i] = v * l[i][i];
    }
}

const NONE: u32 = u32::MAX;

/// The Cholesky factor of a [`BlockTridiagonal`] matrix in the tree order of the module docs.
#[derive(Clone, Debug)]
pub struct TreeFactor {
    /// Node at each elimination position.
    order: Vec<u32>,
    /// Elimination position of each node.
    pos: Vec<u32>,
    /// Parent of each node ([`NONE`] for the root).
    parent: Vec<u32>,
    /// Block L(parent, node) of each node.
    w: Vec<Mat6>,
    /// L⁻¹ of each node's block (of the Cholesky factor of its Schur complement), its transpose,
    /// and Wᵀ — stored so that
    /// every product the substitutions take is a sum of contiguous rows (vector FMAs) and the
    /// triangular solves are products without a chain of dependent divisions.
    linv: Vec<Mat6>,
    linv_t: Vec<Mat6>,
    wt: Vec<Mat6>,
    /// First node of the refactorable tail (the zone's nodes `tail0 ..= tail1`).
    tail0: usize,
    tail1: usize,
}

/// Additions to the matrix on the tail's nodes (the active subgrade springs of the zone):
/// diagonal blocks of nodes `tail0 ..= tail1` and the blocks between them.
#[derive(Clone, Debug)]
pub struct TailDelta {
    /// First node.
    pub first: usize,
    /// Diagonal blocks, node `first + k`.
    pub diag: Vec<Mat6>,
    /// Blocks (first + k, first + k + 1).
    pub upper: Vec<Mat6>,
}

impl TailDelta {
    /// No additions on nodes `first ..= last`.
    pub fn zeros(first: usize, last: usize) -> Self {
        let n = last - first + 1;
        Self {
            first,
            diag: vec![ZERO; n],
            upper: vec![ZERO; n - 1],
        }
    }

    /// Clears every block.
    pub fn clear(&mut self) {
        self.diag.fill(ZERO);
        self.upper.fill(ZERO);
    }

    /// Adds f b bᵀ for a vector b with `bi` on node `i` (slots `s`, `s + 1`) and `bj` on node
    /// `i + 1` (the same slots): a point spring on one element.
    pub fn add_point(&mut self, i: usize, s: usize, bi: [f64; 2], bj: [f64; 2], f: f64) {
        let k = i - self.first;
        for a in 0..2 {
            for b in 0..2 {
                self.diag[k][s + a][s + b] += f * bi[a] * bi[b];
                self.diag[k + 1][s + a][s + b] += f * bj[a] * bj[b];
                self.upper[k][s + a][s + b] += f * bi[a] * bj[b];
            }
        }
    }
}

impl TreeFactor {
    /// The elimination tree for `nodes` nodes with the tail (zone) on nodes `tail0 ..= tail1`.
    pub fn new(nodes: usize, tail0: usize, tail1: usize) -> Self {
        assert!(tail0 <= tail1 && tail1 < nodes, "tail inside the chain");
        let mut order = Vec::with_capacity(nodes);
        order.extend(0..tail0 as u32);
        order.extend((tail1 as u32 + 1..nodes as u32).rev());
        order.extend(tail0 as u32..=tail1 as u32);
        let mut pos = vec![0u32; nodes];
        for (p, &i) in order.iter().enumerate() {
            pos[i as usize] = p as u32;
        }
        let parent = (0..nodes)
            .map(|i| {
                if i < tail1 {
                    (i + 1) as u32
                } else if i > tail1 {
                    (i - 1) as u32
                } else {
                    NONE
                }
            })
            .collect();
        Self {
            order,
            pos,
            parent,
            w: vec![ZERO; nodes],
            linv: vec![ZERO; nodes],
            linv_t: vec![ZERO; nodes],
            wt: vec![ZERO; nodes],
            tail0,
            tail1,
        }
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.order.len()
    }

    /// First elimination position of the tail.
    pub fn tail_position(&self) -> usize {
        self.nodes() - (self.tail1 - self.tail0 + 1)
    }

    /// Elimination position of node `i`.
    pub fn position(&self, i: usize) -> usize {
        self.pos[i] as usize
    }

    /// Factors the whole matrix `a` (with `delta` added on the tail).
    pub fn factor(&mut self, a: &BlockTridiagonal, delta: &TailDelta) -> Result<(), SolveError> {
        self.factor_from(0, a, delta)
    }

    /// Refactors the tail only, after `delta` changed (the rest of `a` as when last factored).
    pub fn refactor_tail(
        &mut self,
        a: &BlockTridiagonal,
        delta: &TailDelta,
    ) -> Result<(), SolveError> {
        self.factor_from(self.tail_position(), a, delta)
    }

    fn block_delta<'a>(&self, delta: &'a TailDelta, i: usize) -> Option<&'a Mat6> {
        (i >= delta.first && i < delta.first + delta.diag.len())
            .then(|| &delta.diag[i - delta.first])
    }

    /// A(p, i) for the parent p of i, with the tail's additions.
    fn coupling(&self, a: &BlockTridiagonal, delta: &TailDelta, i: usize, p: usize) -> Mat6 {
        let mut m = ZERO;
        // A(p, i) = upper[min]ᵀ when p = i + 1, upper[p] when p = i − 1.
        let (lo, transpose) = if p == i + 1 { (i, true) } else { (p, false) };
        let d = (lo >= delta.first && lo + 1 < delta.first + delta.diag.len())
            .then(|| &delta.upper[lo - delta.first]);
        for r in 0..B {
            for c in 0..B {
                let (rr, cc) = if transpose { (c, r) } else { (r, c) };
                m[r][c] = a.upper[lo][rr][cc] + d.map_or(0.0, |d| d[rr][cc]);
            }
        }
        m
    }

    fn factor_from(
        &mut self,
        p0: usize,
        a: &BlockTridiagonal,
        delta: &TailDelta,
    ) -> Result<(), SolveError> {
        assert_eq!(a.nodes(), self.nodes(), "matrix and tree of one chain");
        for p in p0..self.nodes() {
            let i = self.order[p] as usize;
            let mut s = a.diag[i];
            if let Some(d) = self.block_delta(delta, i) {
                axpy_block(&mut s, 1.0, d);
            }
            for c in [i.wrapping_sub(1), i + 1] {
                if c < self.nodes() && self.parent[c] as usize == i {
                    let w = &self.w[c];
                    for r in 0..B {
                        for col in 0..=r {
                            let mut v = 0.0;
                            for k in 0..B {
                                v += w[r][k] * w[col][k];
                            }
                            s[r][col] -= v;
                        }
                    }
                }
            }
            cholesky(&mut s)?;
            // L⁻¹ column by column, and its transpose.
            let mut inv = ZERO;
            for c in 0..B {
                let mut e = [0.0; B];
                e[c] = 1.0;
                solve_l(&s, &mut e);
                for r in 0..B {
                    inv[r][c] = e[r];
                }
            }
            self.linv[i] = inv;
            self.linv_t[i] = transpose(&inv);
            let par = self.parent[i];
            if par != NONE {
                // W = A(p, i) L⁻ᵀ: each row solves L wᵀ = aᵀ.
                let mut w = self.coupling(a, delta, i, par as usize);
                for row in w.iter_mut() {
                    solve_l(&s, row);
                }
                self.w[i] = w;
                self.wt[i] = transpose(&w);
            }
        }
        Ok(())
    }

    /// x = L⁻¹ x over the elimination positions `from .. to` (node-major x). Earlier positions
    /// must have been done already (their pushes are in x).
    pub fn forward(&self, x: &mut [f64], from: usize, to: usize) {
        vectorized(
            #[inline(always)]
            || self.forward_impl(x, from, to),
        )
    }

    #[inline(always)]
    fn forward_impl(&self, x: &mut [f64], from: usize, to: usize) {
        let x = nodes_mut(x);
        for &i in &self.order[from..to] {
            let i = i as usize;
            // z = L⁻¹ x = Σ_c x_c (column c of L⁻¹), a row of L⁻ᵀ each.
            let z = mat_t_vec(&self.linv_t[i], &x[i]);
            x[i] = z;
            let par = self.parent[i];
            if par != NONE {
                sub_assign(&mut x[par as usize], &mat_t_vec(&self.wt[i], &z));
            }
        }
    }

    /// x = L⁻ᵀ x over the elimination positions `from .. to`, last first. Later positions must
    /// have been done already.
    pub fn backward(&self, x: &mut [f64], from: usize, to: usize) {
        vectorized(
            #[inline(always)]
            || self.backward_impl(x, from, to),
        )
    }

    #[inline(always)]
    fn backward_impl(&self, x: &mut [f64], from: usize, to: usize) {
        let x = nodes_mut(x);
        for &i in self.order[from..to].iter().rev() {
            let i = i as usize;
            let mut z = x[i];
            let par = self.parent[i];
            if par != NONE {
                sub_assign(&mut z, &mat_t_vec(&self.w[i], &x[par as usize]));
            }
            x[i] = mat_t_vec(&self.linv[i], &z);
        }
    }

    /// x = A⁻¹ x.
    pub fn solve(&self, x: &mut [f64]) {
        self.forward(x, 0, self.nodes());
        self.backward(x, 0, self.nodes());
    }

    /// L⁻¹ b for b = `b0` on node `child` and `b1` on its parent, into `path`, cut where two
    /// successive nodes have fallen below `tol` times the largest entry so far.
    pub fn column(&self, child: usize, b0: &Vec6, b1: &Vec6, tol: f64, path: &mut Path) {
        vectorized(
            #[inline(always)]
            || self.column_impl(child, b0, b1, tol, path),
        )
    }

    #[inline(always)]
    fn column_impl(&self, child: usize, b0: &Vec6, b1: &Vec6, tol: f64, path: &mut Path) {
        debug_assert!(
            self.parent[child] == NONE || b1.iter().all(|&v| v == 0.0) || {
                let p = self.parent[child] as usize;
                p + 1 == child || child + 1 == p
            }
        );
        path.clear();
        let mut acc = *b0;
        let mut i = child;
        let mut first = true;
        let mut peak = 0.0f64;
        let mut small = 0;
        loop {
            acc = mat_t_vec(&self.linv_t[i], &acc);
            let m = acc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            peak = peak.max(m);
            path.push(i, self.pos[i], acc);
            let par = self.parent[i];
            if par == NONE {
                break;
            }
            small = if !first && m < tol * peak {
                small + 1
            } else {
                0
            };
            if small >= 2 {
                break;
            }
            let z = acc;
            acc = if first { *b1 } else { [0.0; B] };
            sub_assign(&mut acc, &mat_t_vec(&self.wt[i], &z));
            first = false;
            i = par as usize;
        }
    }

    /// The tail's nodes.
    pub fn tail(&self) -> (usize, usize) {
        (self.tail0, self.tail1)
    }

    /// Stored entries.
    pub fn stored(&self) -> usize {
        4 * self.nodes() * B * B
    }
}

/// A forward-substituted load vector L⁻¹ b along its path to the root: nodes in increasing
/// elimination position with their six values.
#[derive(Clone, Debug, Default)]
pub struct Path {
    nodes: Vec<u32>,
    pos: Vec<u32>,
    vals: Vec<Vec6>,
}

impl Path {
    /// An empty path with room for `capacity` nodes.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            nodes: Vec::with_capacity(capacity),
            pos: Vec::with_capacity(capacity),
            vals: Vec::with_capacity(capacity),
        }
    }

    fn clear(&mut self) {
        self.nodes.clear();
        self.pos.clear();
        self.vals.clear();
    }

    fn push(&mut self, node: usize, pos: u32, v: Vec6) {
        self.nodes.push(node as u32);
        self.pos.push(pos);
        self.vals.push(v);
    }

    /// Number of nodes on the path.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the path reaches a node at or after elimination position `p`.
    pub fn reaches(&self, p: usize) -> bool {
        self.pos.last().is_some_and(|&l| l as usize >= p)
    }

    /// y · x for a node-major vector x.
    pub fn dot(&self, x: &[f64]) -> f64 {
        let mut s = 0.0;
        for (&i, v) in self.nodes.iter().zip(&self.vals) {
            let xi = node(x, i as usize);
            for k in 0..B {
                s += v[k] * xi[k];
            }
        }
        s
    }

    /// Whether the two paths can share a node: their ranges of elimination positions meet (a
    /// quick test before [`Path::dot_path`]; paths of distant wheels do not).
    pub fn overlaps(&self, other: &Path) -> bool {
        let (Some(&a0), Some(&a1), Some(&b0), Some(&b1)) = (
            self.pos.first(),
            self.pos.last(),
            other.pos.first(),
            other.pos.last(),
        ) else {
            return false;
        };
        a0 <= b1 && b0 <= a1
    }

    /// The dot product of two paths (over the nodes they share).
    pub fn dot_path(&self, other: &Path) -> f64 {
        let (mut a, mut b, mut s) = (0, 0, 0.0);
        while a < self.len() && b < other.len() {
            match self.pos[a].cmp(&other.pos[b]) {
                std::cmp::Ordering::Less => a += 1,
                std::cmp::Ordering::Greater => b += 1,
                std::cmp::Ordering::Equal => {
                    for k in 0..B {
                        s += self.vals[a][k] * other.vals[b][k];
                    }
                    a += 1;
                    b += 1;
                }
            }
        }
        s
    }

    /// x −= f y on the path's nodes; only those at elimination positions `from ..` when
    /// `from` is given.
    pub fn sub_from(&self, f: f64, x: &mut [f64], from: usize) {
        for ((&i, &p), v) in self.nodes.iter().zip(&self.pos).zip(&self.vals) {
            if (p as usize) < from {
                continue;
            }
            let xi = node_mut(x, i as usize);
            for k in 0..B {
                xi[k] -= f * v[k];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded SPD block-tridiagonal matrix: random blocks made diagonally dominant.
    fn random_chain(nodes: usize, seed: u64) -> BlockTridiagonal {
        let mut s = seed;
        let mut rand = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut a = BlockTridiagonal::zeros(nodes);
        for u in a.upper.iter_mut() {
            for r in 0..B {
                for c in 0..B {
                    u[r][c] = rand();
                }
            }
        }
        for (i, d) in a.diag.iter_mut().enumerate() {
            let _ = i;
            for r in 0..B {
                for c in 0..=r {
                    let v = rand();
                    d[r][c] = v;
                    d[c][r] = v;
                }
                d[r][r] += 2.0 * B as f64 + 1.0;
            }
        }
        a
    }

    fn dense(a: &BlockTridiagonal) -> Vec<Vec<f64>> {
        let n = a.nodes() * B;
        let mut m = vec![vec![0.0; n]; n];
        let mut x = vec![0.0; n];
        for j in 0..n {
            x.fill(0.0);
            x[j] = 1.0;
            let mut y = vec![0.0; n];
            a.mul_add(&x, &mut y);
            for i in 0..n {
                m[i][j] = y[i];
            }
        }
        m
    }

    /// The tree-ordered factor solves A x = b to round-off for a random SPD chain and any tail;
    /// refactoring the tail after a change of the tail's additions gives the same solution as
    /// factoring from scratch; a cut column reproduces the full forward substitution.
    #[test]
    fn tree_factor_solves_and_refactors() {
        let nodes = 30;
        let a = random_chain(nodes, 7);
        let m = dense(&a);
        let n = nodes * B;
        for (t0, t1) in [(0, 0), (10, 17), (29, 29), (0, 29), (5, 5)] {
            let mut f = TreeFactor::new(nodes, t0, t1);
            let mut delta = TailDelta::zeros(t0, t1);
            f.factor(&a, &delta).unwrap();
            let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
            let mut x = b.clone();
            f.solve(&mut x);
            for i in 0..n {
                let r: f64 = (0..n).map(|j| m[i][j] * x[j]).sum::<f64>() - b[i];
                assert!(r.abs() < 1e-12, "tail {t0}..{t1}, row {i}: {r}");
            }
            // A spring on the tail, refactored in place.
            if t1 > t0 {
                delta.add_point(t0, 4, [0.3, 0.1], [0.7, -0.2], 5.0);
                f.refactor_tail(&a, &delta).unwrap();
                let mut fresh = TreeFactor::new(nodes, t0, t1);
                fresh.factor(&a, &delta).unwrap();
                let (mut x1, mut x2) = (b.clone(), b.clone());
                f.solve(&mut x1);
                fresh.solve(&mut x2);
                for i in 0..n {
                    assert!((x1[i] - x2[i]).abs() < 1e-14, "refactor {i}");
                }
            }
            // Column of a load on element (12, 13): the path equals L⁻¹ b.
            let (i, j) = (12, 13);
            let child = if f.position(i) < f.position(j) { i } else { j };
            let other = if child == i { j } else { i };
            let mut b0 = [0.0; B];
            let mut b1 = [0.0; B];
            b0[0] = 1.0;
            b1[1] = -0.5;
            let mut full = vec![0.0; n];
            node_mut(&mut full, child).copy_from_slice(&b0);
            node_mut(&mut full, other).copy_from_slice(&b1);
            f.forward(&mut full, 0, nodes);
            let mut path = Path::with_capacity(nodes);
            f.column(child, &b0, &b1, 0.0, &mut path);
            let probe: Vec<f64> = (0..n).map(|k| (k % 5) as f64).collect();
            let want: f64 = full.iter().zip(&probe).map(|(a, b)| a * b).sum();
            assert!((path.dot(&probe) - want).abs() < 1e-12 * want.abs().max(1.0));
        }
    }
}
