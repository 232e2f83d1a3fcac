//! One body of generated code, compiled for the build's target and again for AVX2, and the
//! run-time choice between them. A generated function hands its arguments to [`fastest`] with
//! its body's type, so the `unsafe` call of the AVX2 copy lives here, not in the user's crate
//! (which may forbid unsafe code).
//!
//! The copies differ in one thing besides the instructions' width: where generated code
//! adds a product (`a * b + c`, written [`Fusion::mul_add`]), the baseline copy multiplies
//! and adds ([`Unfused`]: Rust never contracts the two unasked), while the AVX2 and AVX-512
//! copies make one fused multiply-add of it ([`Fused`]: one rounding instead of two, and one
//! instruction, which is what shrinks long bodies enough to stay in the instruction cache).
//! So the fused copies' results can differ from the baseline's in the last bits. Every type's
//! copies fuse the same products, so a batch's lane and the `f64` function still give the
//! same bits on one CPU.

use crate::real::Real;

/// Whether the CPU has the x86 feature `$feature`: detected once at run time with `std` (a
/// cached flag afterwards); without `std`, whether the build targets it.
macro_rules! cpu_has {
    ($feature:tt) => {{
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        {
            std::is_x86_feature_detected!($feature)
        }
        #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
        {
            cfg!(target_feature = $feature)
        }
    }};
}

/// Whether this CPU runs AVX2 and FMA (x86-64), which the AVX2 copy needs. Detected once at
/// run time with `std` (a cached flag afterwards); without `std`, whether the build targets
/// both.
#[inline]
pub fn avx2() -> bool {
    cpu_has!("avx2") && cpu_has!("fma")
}

/// Whether this CPU runs AVX-512F (x86-64), for batches of eight states or more: one
/// 512-bit register per value, and 32 of them. Detected as [`avx2`] is.
#[inline]
pub fn avx512() -> bool {
    cpu_has!("avx512f")
}

/// A body of generated code: a type with one function, so that [`fastest`] can call it
/// directly (a direct call of an `#[inline(always)]` function is inlined into each copy; a
/// closure or function pointer would leave one shared, baseline body behind a call). `F`
/// says whether the copy fuses the body's products into multiply-adds.
pub trait Compiled<A> {
    type Output;
    fn run<F: Fusion>(args: A) -> Self::Output;
}

/// How a copy of a body evaluates `a * b + c`: [`Unfused`] or [`Fused`].
pub trait Fusion {
    /// `a * b + c`.
    fn mul_add<T: Real>(a: T, b: T, c: T) -> T;
    /// `a * k + c` for one of the robot's constants `k` (an `f64` beside `Lanes` values).
    fn mul_add_constant<T: Real>(a: T, k: T::Constant, c: T) -> T;
}

/// A multiplication, then an addition, each rounded: the baseline copy, and what Rust
/// computes for `a * b + c`.
pub enum Unfused {}

impl Fusion for Unfused {
    #[inline(always)]
    fn mul_add<T: Real>(a: T, b: T, c: T) -> T {
        a * b + c
    }
    #[inline(always)]
    fn mul_add_constant<T: Real>(a: T, k: T::Constant, c: T) -> T {
        a * T::splat(k) + c
    }
}

/// [`Unfused`]'s two operations as free functions, for generated code compiled once (the f32
/// variants, `use unfused as __F;`): a module, not a type, so that no trait in the caller's
/// scope with a method of the same name can make the call ambiguous.
pub mod unfused {
    use super::{Fusion, Real, Unfused};

    /// `a * b + c`, each rounded.
    #[inline(always)]
    pub fn mul_add<T: Real>(a: T, b: T, c: T) -> T {
        Unfused::mul_add(a, b, c)
    }

    /// `a * k + c`, each rounded, for one of the robot's constants `k`.
    #[inline(always)]
    pub fn mul_add_constant<T: Real>(a: T, k: T::Constant, c: T) -> T {
        Unfused::mul_add_constant(a, k, c)
    }
}

/// One fused multiply-add, rounded once ([`Real::fused_mul_add`]): the AVX2 and AVX-512
/// copies, compiled with the FMA feature, where it is one instruction.
pub enum Fused {}

impl Fusion for Fused {
    #[inline(always)]
    fn mul_add<T: Real>(a: T, b: T, c: T) -> T {
        a.fused_mul_add(b, c)
    }
    #[inline(always)]
    fn mul_add_constant<T: Real>(a: T, k: T::Constant, c: T) -> T {
        a.fused_mul_add(T::splat(k), c)
    }
}

/// `B::run(args)`, compiled for AVX2 and FMA when the CPU has them (three-operand
/// instructions, four f64 lanes per instruction, [`Fused`] multiply-adds), for the build's
/// target otherwise ([`Unfused`]).
#[inline(always)]
pub fn fastest<B: Compiled<A>, A>(args: A) -> B::Output {
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY: the CPU has AVX2 and FMA, checked just now.
        return unsafe { with_avx2::<B, A>(args) };
    }
    B::run::<Unfused>(args)
}

/// [`fastest`] for a body on `Lanes<L>`: from eight lanes on, a third copy compiled for
/// AVX-512F where the CPU has it (eight lanes per instruction, and registers enough to hold
/// them); narrower batches gain nothing from it.
#[inline(always)]
pub fn fastest_lanes<B: Compiled<A>, A, const L: usize>(args: A) -> B::Output {
    #[cfg(target_arch = "x86_64")]
    if L >= 8 && avx512() {
        // SAFETY: the CPU has AVX-512F, checked just now.
        return unsafe { with_avx512::<B, A>(args) };
    }
    fastest::<B, A>(args)
}

/// The AVX2 copy alone, `None` where the CPU lacks AVX2 or FMA: for tests that compare the
/// copies.
pub fn avx2_copy<B: Compiled<A>, A>(args: A) -> Option<B::Output> {
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY: the CPU has AVX2 and FMA, checked just now.
        return Some(unsafe { with_avx2::<B, A>(args) });
    }
    let _ = args;
    None
}

/// The baseline copy alone (what [`fastest`] runs without AVX2), for the same tests.
pub fn baseline_copy<B: Compiled<A>, A>(args: A) -> B::Output {
    B::run::<Unfused>(args)
}

/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn with_avx2<B: Compiled<A>, A>(args: A) -> B::Output {
    B::run::<Fused>(args)
}

/// # Safety
/// The CPU must have AVX-512F (which implies FMA).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<B: Compiled<A>, A>(args: A) -> B::Output {
    B::run::<Fused>(args)
}
