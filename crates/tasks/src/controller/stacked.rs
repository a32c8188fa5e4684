//! The contacts' rows stacked in contact order, and `b(q, v)`: what the formulation's maps and
//! top level are built from.
use super::ContactEntry;
use crate::formulation::MapInputs;
use crate::task::{ContactLayout, ContactSlot};
use nalgebra::{DMatrix, DVector};
use osid_rbd::{Data, Model};

/// The stacked contact quantities and `b(q, v)`: what the maps and the top level are built from
/// (filled by the rigid-body and contact phases of a tick).
#[derive(Default)]
pub(super) struct Stacked {
    /// Contact motion rows `C` and drifts `d` (`C q̈ + d = 0`), the force Jacobian `J_f`.
    pub(super) c: DMatrix<f64>,
    pub(super) d: DVector<f64>,
    pub(super) jf: DMatrix<f64>,
    pub(super) b: DVector<f64>,
    /// The contacts' force layout, handed to the tasks.
    pub(super) layout: ContactLayout,
}

impl Stacked {
    /// Stacks the contacts' rows (`mc` motion rows, `nf` forces in all, `nv` columns).
    pub(super) fn stack(&mut self, contacts: &[ContactEntry], mc: usize, nf: usize, nv: usize) {
        if self.c.shape() != (mc, nv) {
            self.c = DMatrix::zeros(mc, nv);
        }
        if self.d.len() != mc {
            self.d = DVector::zeros(mc);
        }
        if self.jf.shape() != (nf, nv) {
            self.jf = DMatrix::zeros(nf, nv);
        }
        self.layout.nf = nf;
        self.layout.slots.truncate(contacts.len());
        let (mut rc, mut rf) = (0, 0);
        for (k, ce) in contacts.iter().enumerate() {
            let r = &ce.rows;
            copy_rows(&mut self.c, rc, &r.c);
            self.d.as_mut_slice()[rc..rc + r.d.len()].copy_from_slice(&r.d);
            copy_rows(&mut self.jf, rf, &r.jf);
            rc += r.c.nrows();
            rf += r.jf.nrows();
            match self.layout.slots.get_mut(k) {
                Some(slot) => copy_slot(slot, &r.slot),
                None => self.layout.slots.push(r.slot.clone()),
            }
        }
    }

    pub(super) fn inputs<'a>(&'a self, model: &'a Model, data: &'a Data, rank_tol: f64) -> MapInputs<'a> {
        MapInputs { model, data, c: &self.c, d: &self.d, jf: &self.jf, b: &self.b, rank_tol }
    }
}

/// Rows `r0 .. r0 + src.nrows()` of `dst` ← `src` (same number of columns), column by column.
fn copy_rows(dst: &mut DMatrix<f64>, r0: usize, src: &DMatrix<f64>) {
    let (m, k) = (dst.nrows(), src.nrows());
    if k == 0 {
        return;
    }
    for (d, s) in dst.as_mut_slice().chunks_exact_mut(m).zip(src.as_slice().chunks_exact(k)) {
        d[r0..r0 + k].copy_from_slice(s);
    }
}

/// `dst ← src` reusing `dst`'s storage.
fn copy_slot(dst: &mut ContactSlot, src: &ContactSlot) {
    if dst.name != src.name {
        dst.name.clone_from(&src.name);
    }
    dst.offset = src.offset;
    dst.num_points = src.num_points;
    dst.points.clear();
    dst.points.extend_from_slice(&src.points);
    dst.normal = src.normal;
    dst.t1 = src.t1;
    dst.t2 = src.t2;
}
