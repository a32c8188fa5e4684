//! A binary record of hierarchies, one per controller tick, to replay a run's solves outside the
//! controller (`examples/replay.rs`; written by `talos_tick --record` and `dump_hqp --record`).
//!
//! Format, little endian, records back to back: `n: u64, p: u64`, then per level
//! `m: u64, damping: f64, A (m × n, row-major f64), lo (m f64), hi (m f64)`. Hard bounds, the
//! regularization's reference and weights and the level names are not recorded.
use crate::error::HqpError;
use crate::hierarchy::Hierarchy;

/// Appends `h` to `out`.
pub fn write(h: &Hierarchy, out: &mut Vec<u8>) {
    let mut put = |x: u64| out.extend_from_slice(&x.to_le_bytes());
    put(h.n() as u64);
    put(h.num_levels() as u64);
    for l in h.levels() {
        put(l.rows() as u64);
        put(l.damping().to_bits());
        for i in 0..l.rows() {
            l.row(i).iter().for_each(|v| put(v.to_bits()));
        }
        l.lo().iter().chain(l.hi()).for_each(|v| put(v.to_bits()));
    }
}

fn truncated(at: usize) -> HqpError {
    HqpError::InvalidParameter { what: "record: truncated at byte", value: at as f64 }
}

fn u64_at(b: &[u8], p: &mut usize) -> Result<u64, HqpError> {
    let s = b.get(*p..*p + 8).ok_or_else(|| truncated(*p))?;
    *p += 8;
    Ok(u64::from_le_bytes(s.try_into().unwrap()))
}

/// Reads every record of `bytes` (at most `max` of them). A truncated or malformed record is an
/// error; the levels are checked as [`Hierarchy::push_level_row_major`] checks them.
pub fn read(bytes: &[u8], max: usize) -> Result<Vec<Hierarchy>, HqpError> {
    let mut p = 0;
    let mut hs = Vec::new();
    while p < bytes.len() && hs.len() < max {
        let n = u64_at(bytes, &mut p)? as usize;
        let nl = u64_at(bytes, &mut p)? as usize;
        let mut h = Hierarchy::new(n);
        for k in 0..nl {
            let m = u64_at(bytes, &mut p)? as usize;
            let d = f64::from_bits(u64_at(bytes, &mut p)?);
            let len = m.checked_mul(n).and_then(|mn| mn.checked_add(2 * m)).ok_or_else(|| truncated(p))?;
            if bytes.len().saturating_sub(p) / 8 < len {
                return Err(truncated(p));
            }
            let mut vals = Vec::with_capacity(len);
            for _ in 0..len {
                vals.push(f64::from_bits(u64_at(bytes, &mut p)?));
            }
            let (a, bounds) = vals.split_at(m * n);
            h.push_level_row_major(m, a, &bounds[..m], &bounds[m..], &format!("level {k}"))?;
            if d > 0.0 {
                h.set_damping(k, d)?;
            }
        }
        hs.push(h);
    }
    Ok(hs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let mut h = Hierarchy::new(3);
        h.push_level_row_major(2, &[1.0, 2.0, 3.0, 0.0, -1.0, 0.5], &[0.0, f64::NEG_INFINITY], &[0.0, 4.0], "a").unwrap();
        h.push_level_row_major(1, &[0.0, 0.0, 1.0], &[1.0], &[1.0], "b").unwrap();
        h.set_damping(1, 1e-3).unwrap();
        let mut buf = vec![];
        write(&h, &mut buf);
        write(&h, &mut buf);
        let hs = read(&buf, usize::MAX).unwrap();
        assert_eq!(hs.len(), 2);
        for g in &hs {
            assert_eq!(g.n(), 3);
            for (l, m) in g.levels().iter().zip(h.levels()) {
                assert_eq!((l.rows(), l.damping()), (m.rows(), m.damping()));
                assert_eq!((l.lo(), l.hi()), (m.lo(), m.hi()));
                for i in 0..l.rows() {
                    assert_eq!(l.row(i), m.row(i));
                }
            }
        }
        assert_eq!(read(&buf, 1).unwrap().len(), 1);
        for cut in [1, 17, buf.len() / 2 - 3] {
            assert!(read(&buf[..cut], usize::MAX).is_err(), "cut at {cut}");
        }
    }
}
