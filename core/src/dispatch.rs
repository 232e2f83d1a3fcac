//! One body of generated code, compiled for the build's target and again for AVX2, and the
//! run-time choice between them. A generated function hands its arguments to [`fastest`] with
//! its body's type, so the `unsafe` call of the AVX2 copy lives here, not in the user's crate
//! (which may forbid unsafe code).
//!
//! The AVX2 (and, for wide batches, AVX-512) copies give the same bits as the baseline one:
//! Rust never contracts a multiplication and an addition into an FMA unasked (AVX-512F
//! implies the FMA feature, but nothing here or in generated code asks for a fused
//! `mul_add`), and each operation is IEEE-rounded alike at any width.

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

/// Whether this CPU runs AVX2 (x86-64). Detected once at run time with `std` (a cached flag
/// afterwards); without `std`, whether the build targets AVX2.
#[inline]
pub fn avx2() -> bool {
    cpu_has!("avx2")
}

/// Whether this CPU runs AVX-512F (x86-64), for batches of eight states or more: one
/// 512-bit register per value, and 32 of them. Detected as [`avx2`] is.
#[inline]
pub fn avx512() -> bool {
    cpu_has!("avx512f")
}

/// A body of generated code: a type with one function, so that [`fastest`] can call it
/// directly (a direct call of an `#[inline(always)]` function is inlined into each copy; a
/// closure or function pointer would leave one shared, baseline body behind a call).
pub trait Compiled<A> {
    type Output;
    fn run(args: A) -> Self::Output;
}

/// `B::run(args)`, compiled for AVX2 when the CPU has it (three-operand instructions and
/// four f64 lanes per instruction), for the build's target otherwise.
#[inline(always)]
pub fn fastest<B: Compiled<A>, A>(args: A) -> B::Output {
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY: the CPU has AVX2, checked just now.
        return unsafe { with_avx2::<B, A>(args) };
    }
    B::run(args)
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

/// The AVX2 copy alone, `None` where the CPU lacks AVX2: for tests that hold the two copies
/// to the same bits.
pub fn avx2_copy<B: Compiled<A>, A>(args: A) -> Option<B::Output> {
    #[cfg(target_arch = "x86_64")]
    if avx2() {
        // SAFETY: the CPU has AVX2, checked just now.
        return Some(unsafe { with_avx2::<B, A>(args) });
    }
    let _ = args;
    None
}

/// The baseline copy alone (what [`fastest`] runs without AVX2), for the same tests.
pub fn baseline_copy<B: Compiled<A>, A>(args: A) -> B::Output {
    B::run(args)
}

/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn with_avx2<B: Compiled<A>, A>(args: A) -> B::Output {
    B::run(args)
}

/// # Safety
/// The CPU must have AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<B: Compiled<A>, A>(args: A) -> B::Output {
    B::run(args)
}
