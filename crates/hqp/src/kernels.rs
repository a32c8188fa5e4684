//! The workspace's one SIMD layer: small dense kernels (dot, axpy, plane rotations and the
//! matrix loops built on them) and the run-time dispatch that compiles them, and whole loops of
//! osid-tasks, for the best instruction set the CPU has.
//!
//! The dispatch is [`pulp::Arch`]: x86-64-v3 (AVX2 + FMA, four `f64` lanes) on x86-64 (the
//! workspace builds for baseline x86-64, so the compiler alone emits SSE2 only), NEON (two
//! lanes) on aarch64, and the scalar path everywhere else, or when it is forced:
//!
//! * cargo feature `scalar` of osid-hqp (forwarded by the facade `osid` as `scalar`), or
//! * the environment variable `OSID_SIMD=scalar`, read once, at the first kernel call.
//!
//! [`lanes`] tells which path runs (1 on the scalar path). pulp's x86-64-v3 also asks for BMI1,
//! BMI2 and LZCNT (every AVX2 CPU we know has them); its AVX-512 path (pulp feature `x86-v4`) is
//! not enabled here: if another crate of a build turns it on, the kernels run on eight lanes,
//! within the same rounding bounds but no longer bit-identical to the four-lane path.
//!
//! Two families of kernels:
//!
//! * the solver's (`dot`, `axpy`, `rot`, `gemv_t`, `gemv_n`, `gemm_tn`, `rank1`, crate-private):
//!   on a vector path they accumulate with fused multiply-adds, so their results differ from
//!   the scalar path's by rounding only (`kernels/tests.rs`: `2 n ε Σ|aᵢbᵢ|` at most);
//! * [`portable`]'s (`dot_lanes`, `axpy_lanes`): no FMA and a summation order fixed by the
//!   source, so every path, on every architecture, gives the same bits. osid-tasks builds its
//!   QR and row maps from them, compiled whole per path by [`multiversion!`](crate::multiversion).

mod matrix;
pub mod portable;
mod vector;

pub(crate) use matrix::{gemm_tn, gemv_n, gemv_t, rank1};
pub(crate) use vector::{axpy, dot, norm, rot, support};

pub use pulp::{Simd, WithSimd};
use std::sync::OnceLock;

/// The instruction set the kernels run on, chosen once: scalar when forced (feature
/// `scalar`, `OSID_SIMD=scalar`), else the best [`pulp::Arch`] detects.
#[inline(always)]
fn arch() -> pulp::Arch {
    static ARCH: OnceLock<pulp::Arch> = OnceLock::new();
    *ARCH.get_or_init(|| if scalar_forced() { pulp::Arch::Scalar } else { pulp::Arch::new() })
}

/// Whether the scalar path is forced: cargo feature `scalar`, or `OSID_SIMD=scalar` (any case).
fn scalar_forced() -> bool {
    cfg!(feature = "scalar") || std::env::var("OSID_SIMD").is_ok_and(|v| v.trim().eq_ignore_ascii_case("scalar"))
}

/// Runs `op` compiled for the chosen instruction set (see the module's documentation).
/// `op.with_simd` should be `#[inline(always)]`, so that its body is compiled for that set.
#[inline(always)]
pub fn dispatch<Op: WithSimd>(op: Op) -> Op::Output {
    arch().dispatch(op)
}

/// The number of `f64` lanes of the path the kernels run on: 1 on the scalar path, 4 on
/// x86-64-v3, 2 on NEON.
pub fn lanes() -> usize {
    struct Lanes;
    impl WithSimd for Lanes {
        type Output = usize;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> usize {
            S::F64_LANES
        }
    }
    dispatch(Lanes)
}

/// Declares a function that runs a kernel compiled for the instruction set chosen at run time
/// ([`kernels::dispatch`](crate::kernels::dispatch)): the kernel, `#[inline(always)]`, is
/// compiled into each path whole (loops of short dots and axpys get vector code without a call
/// per kernel).
///
/// * `multiversion!(pub fn name(a: A, b: B) -> R = kernel);` calls `kernel(a, b)`;
/// * `multiversion!(pub fn name(a: A, b: B) -> R = simd kernel);` calls `kernel(simd, a, b)`
///   with the path's [`Simd`](crate::kernels::Simd) token, for kernels written on its lanes.
///
/// Argument types may borrow (elided lifetimes); the return type may not.
#[macro_export]
macro_rules! multiversion {
    (@out) => { () };
    (@out $ret:ty) => { $ret };
    (@call $s:ident, [simd] $kernel:path, $($arg:ident),*) => { $kernel($s, $($arg),*) };
    (@call $s:ident, [] $kernel:path, $($arg:ident),*) => { $kernel($($arg),*) };
    (@def [$($m:tt)*] $vis:vis $name:ident ($($arg:ident : $ty:ty),*) [$($ret:ty)?] [$($simd:ident)?] $kernel:path) => {
        $($m)*
        #[inline]
        $vis fn $name($($arg: $ty),*) -> $crate::multiversion!(@out $($ret)?) {
            struct Op<T>(T);
            impl $crate::kernels::WithSimd for Op<($($ty,)*)> {
                type Output = $crate::multiversion!(@out $($ret)?);
                #[inline(always)]
                #[allow(unused_variables)]
                fn with_simd<Isa: $crate::kernels::Simd>(self, s: Isa) -> Self::Output {
                    let ($($arg,)*) = self.0;
                    $crate::multiversion!(@call s, [$($simd)?] $kernel, $($arg),*)
                }
            }
            $crate::kernels::dispatch(Op(($($arg,)*)))
        }
    };
    ($(#[$m:meta])* $vis:vis fn $name:ident ( $($arg:ident : $ty:ty),* $(,)? ) $(-> $ret:ty)? = simd $kernel:path) => {
        $crate::multiversion!(@def [$(#[$m])*] $vis $name ($($arg: $ty),*) [$($ret)?] [simd] $kernel);
    };
    ($(#[$m:meta])* $vis:vis fn $name:ident ( $($arg:ident : $ty:ty),* $(,)? ) $(-> $ret:ty)? = $kernel:path) => {
        $crate::multiversion!(@def [$(#[$m])*] $vis $name ($($arg: $ty),*) [$($ret)?] [] $kernel);
    };
}

/// Sum of the lanes of `v` (memory order `v₀, v₁, …`) in log₂(lanes) rounds of pairwise sums:
/// neighbours (`pairs`; four lanes: `(v₀ + v₁) + (v₂ + v₃)`) or the upper half folded onto the
/// lower one (four lanes: `(v₀ + v₂) + (v₁ + v₃)`).
#[inline(always)]
fn reduce_lanes<S: Simd>(v: S::f64s, pairs: bool) -> f64 {
    let l: &[f64] = pulp::bytemuck::cast_slice(std::slice::from_ref(&v));
    let mut t = [0.0f64; 8];
    t[..l.len()].copy_from_slice(l);
    let mut n = l.len();
    while n > 1 {
        n /= 2;
        for i in 0..n {
            t[i] = if pairs { t[2 * i] + t[2 * i + 1] } else { t[i] + t[i + n] };
        }
    }
    t[0]
}

/// [`reduce_lanes`] folding halves: the horizontal sum of `dot`.
#[inline(always)]
fn sum_halves<S: Simd>(v: S::f64s) -> f64 {
    reduce_lanes::<S>(v, false)
}

/// [`reduce_lanes`] of neighbours: the horizontal sums of `gemm_tn`.
#[inline(always)]
fn sum_pairs<S: Simd>(v: S::f64s) -> f64 {
    reduce_lanes::<S>(v, true)
}

/// The register at the start of `x` (which holds at least one register's lanes).
#[inline(always)]
fn load<S: Simd>(x: &[f64]) -> S::f64s {
    S::as_simd_f64s(x).0[0]
}

#[cfg(test)]
mod tests;
