//! The problem data: a strict hierarchy of linear levels `lo_k ≤ A_k x ≤ hi_k`
//! (3.35) ordered lexicographically (3.36), optional hard bounds
//! `lo ≤ x ≤ hi` above level 1 and a final regularization `min ‖x − x_ref‖²_W`.
use crate::hcod::fit;
use crate::error::HqpError;
use faer::{MatMut, MatRef};

/// One priority level: `lo ≤ A x ≤ hi`, rows stored row-major (row `i` is contiguous).
#[derive(Debug, Clone)]
pub struct Level {
    pub(crate) name: String,
    pub(crate) m: usize,
    /// Row-major `m × n` (equivalently `Aᵀ` column-major).
    pub(crate) a: Vec<f64>,
    pub(crate) lo: Vec<f64>,
    pub(crate) hi: Vec<f64>,
    pub(crate) damping: f64,
}

impl Level {
    /// Level name given at construction.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.m
    }
    /// Row `i` of `A` (length `n`).
    pub fn row(&self, i: usize) -> &[f64] {
        let n = if self.m == 0 { 0 } else { self.a.len() / self.m };
        &self.a[i * n..(i + 1) * n]
    }
    /// `A` as a faer view (`m × n`).
    pub fn a(&self, n: usize) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.a, n, self.m).transpose()
    }
    /// Lower bounds (may contain `-inf`).
    pub fn lo(&self) -> &[f64] {
        &self.lo
    }
    /// Upper bounds (may contain `+inf`).
    pub fn hi(&self) -> &[f64] {
        &self.hi
    }
    /// Damping factor of the level (0 = exact least squares).
    pub fn damping(&self) -> f64 {
        self.damping
    }
}

/// Mutable access to a level's numbers (shape fixed, no reallocation).
pub struct LevelMut<'a> {
    n: usize,
    level: &'a mut Level,
}

impl LevelMut<'_> {
    /// `A` as a mutable faer view (`m × n`), writing into the level's storage.
    pub fn a_mut(&mut self) -> MatMut<'_, f64> {
        let m = self.level.m;
        MatMut::from_column_major_slice_mut(&mut self.level.a, self.n, m).transpose_mut()
    }
    /// Row `i` of `A`, mutable.
    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        let n = self.n;
        &mut self.level.a[i * n..(i + 1) * n]
    }
    /// Lower bounds, mutable.
    pub fn lo_mut(&mut self) -> &mut [f64] {
        &mut self.level.lo
    }
    /// Upper bounds, mutable.
    pub fn hi_mut(&mut self) -> &mut [f64] {
        &mut self.level.hi
    }
    /// Lower and upper bounds at once.
    pub fn bounds_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.level.lo, &mut self.level.hi)
    }
}

/// Final regularization `min ‖x − x_ref‖²_W`, `W = diag(weights)`.
#[derive(Debug, Clone, Default)]
pub struct Regularization {
    /// Reference (default 0).
    pub x_ref: Option<Vec<f64>>,
    /// Positive diagonal weights (default 1).
    pub weights: Option<Vec<f64>>,
}

/// A lexicographic hierarchy of linear levels over `n` variables.
#[derive(Debug, Clone)]
pub struct Hierarchy {
    pub(crate) n: usize,
    pub(crate) levels: Vec<Level>,
    pub(crate) bounds: Option<(Vec<f64>, Vec<f64>)>,
    pub(crate) reg: Regularization,
}

fn check_interval(level: Option<usize>, row: usize, lo: f64, hi: f64) -> Result<(), HqpError> {
    if lo.is_nan() {
        return Err(HqpError::NonFinite { what: "lo", level, row, col: None, value: lo });
    }
    if hi.is_nan() {
        return Err(HqpError::NonFinite { what: "hi", level, row, col: None, value: hi });
    }
    if lo > hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
        return Err(HqpError::EmptyInterval { level, row, lo, hi });
    }
    Ok(())
}

impl Hierarchy {
    /// An empty hierarchy over `n` variables (no levels, no bounds, `min ‖x‖²`).
    pub fn new(n: usize) -> Self {
        Self { n, levels: Vec::new(), bounds: None, reg: Regularization::default() }
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Number of levels.
    pub fn num_levels(&self) -> usize {
        self.levels.len()
    }
    /// Level `k` (0-based; level 0 has the highest priority).
    pub fn level(&self, k: usize) -> &Level {
        &self.levels[k]
    }
    /// All levels.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }
    /// Hard bounds, if any.
    pub fn bounds(&self) -> Option<(&[f64], &[f64])> {
        self.bounds.as_ref().map(|(l, h)| (l.as_slice(), h.as_slice()))
    }
    /// The final regularization.
    pub fn regularization(&self) -> &Regularization {
        &self.reg
    }
    /// Total number of level rows.
    pub fn total_rows(&self) -> usize {
        self.levels.iter().map(|l| l.m).sum()
    }

    /// Appends a level `lo ≤ A x ≤ hi` below the existing ones; returns its index.
    /// `lo[i] = hi[i]` is an equality, `±inf` makes the row one-sided.
    pub fn push_level(&mut self, a: MatRef<'_, f64>, lo: &[f64], hi: &[f64], name: &str) -> Result<usize, HqpError> {
        if a.ncols() != self.n {
            return Err(HqpError::DimensionMismatch { what: "A columns", expected: self.n, got: a.ncols() });
        }
        let m = a.nrows();
        let mut data = vec![0.0; m * self.n];
        for i in 0..m {
            for j in 0..self.n {
                data[i * self.n + j] = a[(i, j)];
            }
        }
        self.push_level_row_major(m, &data, lo, hi, name)
    }

    /// Like [`push_level`](Self::push_level) with `A` given row-major (`m·n` values).
    pub fn push_level_row_major(&mut self, m: usize, a: &[f64], lo: &[f64], hi: &[f64], name: &str) -> Result<usize, HqpError> {
        let k = self.levels.len();
        if a.len() != m * self.n {
            return Err(HqpError::DimensionMismatch { what: "A entries (m*n)", expected: m * self.n, got: a.len() });
        }
        if lo.len() != m {
            return Err(HqpError::DimensionMismatch { what: "lo", expected: m, got: lo.len() });
        }
        if hi.len() != m {
            return Err(HqpError::DimensionMismatch { what: "hi", expected: m, got: hi.len() });
        }
        let level = Level { name: name.to_string(), m, a: a.to_vec(), lo: lo.to_vec(), hi: hi.to_vec(), damping: 0.0 };
        Self::validate_level(self.n, k, &level)?;
        self.levels.push(level);
        Ok(k)
    }

    /// Re-shapes in place: `n` variables and one level of `rows[k]` zero rows with bounds
    /// `[0, 0]`, named `name(k)`, per entry of `rows`; no hard bounds, no damping, the default
    /// regularization. The same hierarchy as `Hierarchy::new(n)` followed by
    /// [`push_level_row_major`](Self::push_level_row_major) of those levels, but the levels'
    /// allocations are reused (with room to grow): a controller whose contact set changes
    /// re-shapes its hierarchy on that tick and fills it through [`level_mut`](Self::level_mut).
    pub fn reshape_zeroed(&mut self, n: usize, rows: &[usize], name: impl Fn(usize) -> String) {
        self.n = n;
        self.bounds = None;
        self.reg = Regularization::default();
        self.levels.truncate(rows.len());
        for (k, &m) in rows.iter().enumerate() {
            if k == self.levels.len() {
                self.levels.push(Level { name: String::new(), m: 0, a: Vec::new(), lo: Vec::new(), hi: Vec::new(), damping: 0.0 });
            }
            let l = &mut self.levels[k];
            l.name = name(k);
            l.m = m;
            fit(&mut l.a, m * n, 0.0);
            fit(&mut l.lo, m, 0.0);
            fit(&mut l.hi, m, 0.0);
            l.damping = 0.0;
        }
    }

    /// Removes all levels (keeps bounds and regularization).
    pub fn clear_levels(&mut self) {
        self.levels.clear();
    }

    /// In-place access to level `k`'s numbers. Call [`validate`](Self::validate)
    /// (the solvers do) after writing.
    pub fn level_mut(&mut self, k: usize) -> Result<LevelMut<'_>, HqpError> {
        let count = self.levels.len();
        let n = self.n;
        match self.levels.get_mut(k) {
            Some(level) => Ok(LevelMut { n, level }),
            None => Err(HqpError::LevelOutOfRange { index: k, count }),
        }
    }

    /// Hard bounds `lo ≤ x ≤ hi` (above every level; `±inf` allowed).
    pub fn set_bounds(&mut self, lo: &[f64], hi: &[f64]) -> Result<(), HqpError> {
        if lo.len() != self.n {
            return Err(HqpError::DimensionMismatch { what: "bounds lo", expected: self.n, got: lo.len() });
        }
        if hi.len() != self.n {
            return Err(HqpError::DimensionMismatch { what: "bounds hi", expected: self.n, got: hi.len() });
        }
        for i in 0..self.n {
            check_interval(None, i, lo[i], hi[i])?;
        }
        match &mut self.bounds {
            Some((l, h)) => {
                l.copy_from_slice(lo);
                h.copy_from_slice(hi);
            }
            None => self.bounds = Some((lo.to_vec(), hi.to_vec())),
        }
        Ok(())
    }
    /// Removes the hard bounds.
    pub fn clear_bounds(&mut self) {
        self.bounds = None;
    }

    /// Final regularization `min ‖x − x_ref‖²_W` with `W = diag(weights)` (defaults: 0 and 1).
    pub fn set_regularization(&mut self, x_ref: Option<&[f64]>, weights: Option<&[f64]>) -> Result<(), HqpError> {
        if let Some(r) = x_ref {
            if r.len() != self.n {
                return Err(HqpError::DimensionMismatch { what: "x_ref", expected: self.n, got: r.len() });
            }
            if let Some((i, &v)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(HqpError::NonFinite { what: "x_ref", level: None, row: i, col: None, value: v });
            }
        }
        if let Some(w) = weights {
            if w.len() != self.n {
                return Err(HqpError::DimensionMismatch { what: "weights", expected: self.n, got: w.len() });
            }
            if let Some(&v) = w.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(HqpError::InvalidParameter { what: "regularization weight (must be finite and > 0)", value: v });
            }
        }
        fn put(dst: &mut Option<Vec<f64>>, src: Option<&[f64]>) {
            match (dst.as_mut(), src) {
                (Some(d), Some(s)) => d.copy_from_slice(s),
                (None, Some(s)) => *dst = Some(s.to_vec()),
                (_, None) => *dst = None,
            }
        }
        put(&mut self.reg.x_ref, x_ref);
        put(&mut self.reg.weights, weights);
        Ok(())
    }

    /// Damped least squares at level `k`: the level minimizes
    /// `‖w_k‖² + d²‖x − x_start‖²` over its free directions (`d ≥ 0`).
    pub fn set_damping(&mut self, k: usize, d: f64) -> Result<(), HqpError> {
        if !(d.is_finite() && d >= 0.0) {
            return Err(HqpError::InvalidParameter { what: "damping", value: d });
        }
        let count = self.levels.len();
        match self.levels.get_mut(k) {
            Some(l) => {
                l.damping = d;
                Ok(())
            }
            None => Err(HqpError::LevelOutOfRange { index: k, count }),
        }
    }

    fn validate_level(n: usize, k: usize, level: &Level) -> Result<(), HqpError> {
        if level.a.len() != level.m * n || level.lo.len() != level.m || level.hi.len() != level.m {
            return Err(HqpError::DimensionMismatch { what: "level storage", expected: level.m * n, got: level.a.len() });
        }
        // fast path: every entry finite (branch-free over chunks), errors located below
        // (‖A‖² finite ⇒ every entry finite; an overflowing sum only takes the exact
        // per-entry path below)
        let all_finite = crate::kernels::dot(&level.a, &level.a).is_finite();
        for i in 0..level.m {
            if all_finite {
                check_interval(Some(k), i, level.lo[i], level.hi[i])?;
                continue;
            }
            for j in 0..n {
                let v = level.a[i * n + j];
                if !v.is_finite() {
                    return Err(HqpError::NonFinite { what: "A", level: Some(k), row: i, col: Some(j), value: v });
                }
            }
            check_interval(Some(k), i, level.lo[i], level.hi[i])?;
        }
        if !(level.damping.is_finite() && level.damping >= 0.0) {
            return Err(HqpError::InvalidParameter { what: "damping", value: level.damping });
        }
        Ok(())
    }

    /// Checks every number (after in-place edits through [`level_mut`](Self::level_mut)).
    pub fn validate(&self) -> Result<(), HqpError> {
        for (k, l) in self.levels.iter().enumerate() {
            Self::validate_level(self.n, k, l)?;
        }
        if let Some((lo, hi)) = &self.bounds {
            for i in 0..self.n {
                check_interval(None, i, lo[i], hi[i])?;
            }
        }
        if let Some(r) = &self.reg.x_ref {
            if let Some((i, &v)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(HqpError::NonFinite { what: "x_ref", level: None, row: i, col: None, value: v });
            }
        }
        if let Some(w) = &self.reg.weights {
            if let Some(&v) = w.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(HqpError::InvalidParameter { what: "regularization weight", value: v });
            }
        }
        Ok(())
    }

    /// Shape signature (n, rows per level, bounds present): the solver workspace
    /// depends on it only.
    pub fn same_shape(&self, other_n: usize, rows: &[usize], has_bounds: bool) -> bool {
        self.n == other_n
            && self.bounds.is_some() == has_bounds
            && self.levels.len() == rows.len()
            && self.levels.iter().zip(rows).all(|(l, &m)| l.m == m)
    }
}

