//! The hierarchy handed to osid-hqp: its shape (one task level per priority, below the
//! formulation's top level) and the task rows written through the formulation's maps.
use super::TaskEntry;
use crate::error::TaskError;
use crate::formulation::{set_bounds, RowMap};
use crate::task::Space;
use crate::task::TaskRows;
use osid_hqp::{Hierarchy, LevelMut};

/// The hierarchy handed to osid-hqp and the workspace of its assembly.
pub(crate) struct Levels {
    pub(crate) hier: Hierarchy,
    /// The priorities the hierarchy's task levels were built for.
    pub(crate) hier_prios: Vec<i32>,
    /// This tick's distinct priorities and the row count of each level (top level first).
    pub(crate) prios: Vec<i32>,
    pub(crate) level_rows: Vec<usize>,
    /// Per task level (priority `prios[k]`): its tasks' rows in it.
    pub(crate) members: Vec<Vec<Member>>,
    /// The nonzeros of a force row and of the task rows.
    pub(crate) nz: Vec<(usize, f64)>,
    pub(crate) rnz: RowNonzeros,
}

/// A task's rows in its level: the task's index in the stack, its first row and row count.
#[derive(Clone, Copy)]
pub(crate) struct Member {
    pub(crate) task: usize,
    pub(crate) row0: usize,
    pub(crate) rows: usize,
}

impl Levels {
    pub(crate) fn new() -> Levels {
        Levels { hier: Hierarchy::new(0), hier_prios: vec![], prios: vec![], level_rows: vec![], members: vec![], nz: vec![], rnz: RowNonzeros::default() }
    }

    /// This tick's priorities and level sizes (`m0` rows at the top, `n` variables); the
    /// hierarchy is reshaped (its buffers reused) only when they changed: a contact or task change.
    pub(crate) fn shape(&mut self, tasks: &[TaskEntry], n: usize, m0: usize) {
        self.prios.clear();
        self.prios.extend(tasks.iter().map(|t| t.priority));
        self.prios.sort_unstable();
        self.prios.dedup();
        self.level_rows.clear();
        self.level_rows.push(m0);
        for &p in &self.prios {
            self.level_rows.push(tasks.iter().filter(|t| t.priority == p).map(|t| t.rows.rows()).sum());
        }
        let same_shape = self.hier.n() == n
            && self.hier.num_levels() == self.level_rows.len()
            && self.hier.levels().iter().zip(&self.level_rows).all(|(l, &r)| l.rows() == r)
            && self.hier_prios == self.prios;
        if !same_shape {
            let prios = &self.prios;
            self.hier.reshape_zeroed(n, &self.level_rows, |k| if k == 0 { "contacts".to_string() } else { format!("priority {}", prios[k - 1]) });
            self.hier_prios.clone_from(&self.prios);
        }
    }

    /// One level per priority: its tasks' rows, in stack order, through the formulation's maps
    /// (`map(space)`: the dynamic formulations' maps, or the kinematic mode's `q̇ = x`).
    pub(crate) fn write_task_levels<'f>(&mut self, tasks: &[TaskEntry], map: impl Fn(Space) -> RowMap<'f>) -> Result<(), TaskError> {
        self.members.truncate(self.prios.len());
        while self.members.len() < self.prios.len() {
            self.members.push(Vec::new());
        }
        for (li, &p) in self.prios.iter().enumerate() {
            let mut lvl = self.hier.level_mut(li + 1)?;
            let members = &mut self.members[li];
            members.clear();
            let mut i = 0;
            for (ti, te) in tasks.iter().enumerate() {
                if te.priority != p {
                    continue;
                }
                members.push(Member { task: ti, row0: i, rows: te.rows.rows() });
                i = write_task_rows(&mut self.rnz, map(te.task.space()), &te.rows, &mut lvl, i)?;
            }
        }
        Ok(())
    }
}

/// A task's rows `lo ≤ A y ≤ hi` over its space `y = M x + y0` as rows `A M x ∈ [lo, hi] − A y0`
/// of a level, from row `i` (skipping `A`'s zeros: joint-space rows have a single one). Returns
/// the next row.
fn write_task_rows(rnz: &mut RowNonzeros, map: RowMap<'_>, rows: &TaskRows, lvl: &mut LevelMut<'_>, mut i: usize) -> Result<usize, TaskError> {
    let map_scale = map.scale().max(1e-300);
    let ra = &rows.a;
    let (rm, nc) = (ra.nrows(), ra.ncols());
    if !rnz.scan(ra.as_slice(), rm, nc) {
        return Err(TaskError::NonFinite("task rows"));
    }
    for r in 0..rm {
        let (rnzr, rn2) = rnz.row(r);
        let row = lvl.row_mut(i);
        let (shift, n2) = map.write_row(rnzr, row);
        // A row that the map sends to (numerically) zero — e.g. a task direction fixed by a
        // contact, which the reduced variables cannot move — is exactly zero: rounding noise
        // must not become a constraint direction when frozen.
        if n2.sqrt() <= 1e-10 * rn2.sqrt() * map_scale {
            row.fill(0.0);
        }
        set_bounds(lvl, i, rows.lo[r] - shift, rows.hi[r] - shift);
        i += 1;
    }
    Ok(i)
}

/// The nonzeros of each row of a column-major `rm × nc` matrix, found in one contiguous pass
/// over its storage (the row-by-row scan strides through every column): row `r`'s entries
/// `(column, value)`, in column order, are `buf[r·nc .. r·nc + len[r]]`; `n2[r]` is their
/// squared norm.
#[derive(Default)]
pub(crate) struct RowNonzeros {
    buf: Vec<(usize, f64)>,
    len: Vec<usize>,
    n2: Vec<f64>,
    nc: usize,
}

impl RowNonzeros {
    /// Scans `a`; false when it holds a NaN (which compares unequal to zero, so it is seen).
    fn scan(&mut self, a: &[f64], rm: usize, nc: usize) -> bool {
        debug_assert_eq!(a.len(), rm * nc);
        if self.buf.len() < rm * nc {
            self.buf.resize(rm * nc, (0, 0.0));
        }
        self.len.clear();
        self.len.resize(rm, 0);
        self.n2.clear();
        self.n2.resize(rm, 0.0);
        self.nc = nc;
        let mut nan = false;
        for (c, col) in a.chunks_exact(rm.max(1)).enumerate().take(nc) {
            // Eight entries at a time: a bit mask of the nonzeros (a vector compare), then only
            // the set bits are visited, so a joint-space row's column of zeros costs little.
            let mut chunks = col.chunks_exact(8);
            let mut r0 = 0;
            for ch in &mut chunks {
                let mut mask = 0u32;
                for (k, w) in ch.iter().enumerate() {
                    mask |= ((*w != 0.0) as u32) << k;
                }
                while mask != 0 {
                    let r = r0 + mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    nan |= self.push(r, c, col[r]);
                }
                r0 += 8;
            }
            for (k, &w) in chunks.remainder().iter().enumerate() {
                if w != 0.0 {
                    nan |= self.push(r0 + k, c, w);
                }
            }
        }
        !nan
    }
    /// Appends `(c, w)` to row `r`; true when `w` is NaN.
    #[inline(always)]
    fn push(&mut self, r: usize, c: usize, w: f64) -> bool {
        let l = self.len[r];
        self.buf[r * self.nc + l] = (c, w);
        self.len[r] = l + 1;
        self.n2[r] += w * w;
        w.is_nan()
    }
    fn row(&self, r: usize) -> (&[(usize, f64)], f64) {
        (&self.buf[r * self.nc..r * self.nc + self.len[r]], self.n2[r])
    }
}
