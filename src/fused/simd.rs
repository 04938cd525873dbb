//! The fused passes' AVX2 builds: which CPU features they are compiled
//! for, whether they run, and how a function gets such a build.
//!
//! Every AVX2 build in `fused` is compiled for one list of x86-64 features
//! (AVX2, BMI1, BMI2, FMA, LZCNT, POPCNT), chosen at run time when the CPU
//! has them all. The list is written once, in `avx2_build!`'s `@features`
//! arm: the run-time check (`avx2_detected`) and the attributes of every
//! AVX2 function (`avx2_build!` around an `unsafe fn`) are both made from
//! it, so a build can never be enabled for a feature the check did not
//! look for. (`#[target_feature]` takes only string literals, not a
//! constant, hence a macro.) Every AVX2 build is the portable code compiled
//! with more instructions available, or intrinsics that compute the same
//! words: both builds give the same output, and the tests run both.

/// Set to 0 to keep the fused passes on their portable build.
pub const SIMD_ENV: &str = "GROUNDSEG_SIMD";

/// An AVX2 build of a function, or the run-time check of its features.
///
/// - `avx2_build! { /// docs  pub(super) unsafe fn name(...) { ... } }`:
///   the function compiled (on x86-64 only) with every feature of the
///   list enabled. It may be called only where `avx2_detected` (or
///   `avx2_enabled`) was true, which is the caller's `SAFETY` argument.
/// - `avx2_build!(detect)`: whether this CPU has every feature of the
///   list (an expression; x86-64 only).
macro_rules! avx2_build {
    // The list: the one place the AVX2 builds' features are written.
    (@features $($then:tt)*) => {
        $crate::fused::simd::avx2_build! {
            @with ["avx2", "bmi1", "bmi2", "fma", "lzcnt", "popcnt"] $($then)*
        }
    };
    // (Names as `tt`, not `literal`: `is_x86_feature_detected!` matches
    // them as tokens, which a `literal` fragment no longer is.)
    (@with [$($feature:tt),+] detect) => {
        $(::std::arch::is_x86_feature_detected!($feature))&&+
    };
    (@with [$($feature:tt),+] fn
        $(#[$meta:meta])* $vis:vis unsafe fn $($rest:tt)*) => {
        $(#[$meta])*
        #[cfg(target_arch = "x86_64")]
        $(#[target_feature(enable = $feature)])+
        $vis unsafe fn $($rest)*
    };
    (detect) => {
        $crate::fused::simd::avx2_build!(@features detect)
    };
    ($(#[$meta:meta])* $vis:vis unsafe fn $($rest:tt)*) => {
        $crate::fused::simd::avx2_build!(@features fn $(#[$meta])* $vis unsafe fn $($rest)*);
    };
}
pub(crate) use avx2_build;

/// Whether `GROUNDSEG_SIMD` is anything but `0`, unset included (the AVX2
/// builds may run).
pub fn simd_allowed() -> bool {
    std::env::var(SIMD_ENV).as_deref() != Ok("0")
}

/// Whether the CPU has every feature the AVX2 builds are compiled for
/// (false off x86-64).
pub fn avx2_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx2_build!(detect)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the fused passes run their AVX2 builds: the CPU has AVX2 and
/// `GROUNDSEG_SIMD=0` does not keep them portable.
pub fn avx2_enabled() -> bool {
    simd_allowed() && avx2_detected()
}

#[cfg(test)]
mod tests {
    super::avx2_build! {
        /// One instruction of each feature of the list, called outside
        /// an `unsafe` block: an intrinsic is safe to call only where its
        /// feature is enabled, so this compiles only if the build enables
        /// every feature of the list.
        #[deny(unsafe_op_in_unsafe_fn)]
        unsafe fn one_of_each(x: u32) -> [u32; 6] {
            use std::arch::x86_64::*;
            let v = _mm256_add_epi32(_mm256_set1_epi32(x as i32), _mm256_set1_epi32(1));
            let (two, one) = (_mm256_set1_ps(2.0), _mm256_set1_ps(1.0));
            let fma = _mm256_fmadd_ps(two, _mm256_set1_ps(x as f32), one);
            [
                _mm256_extract_epi32::<0>(v) as u32,
                _andn_u32(x, 0xff),
                _pdep_u32(x, 0xf0),
                _mm256_cvtss_f32(fma) as u32,
                _lzcnt_u32(x),
                _popcnt32(x as i32) as u32,
            ]
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn a_build_runs_every_feature_of_the_list() {
        if !super::avx2_detected() {
            eprintln!("no AVX2 on this CPU: the portable builds are the ones that run");
            return;
        }
        // SAFETY: the CPU has the build's features (checked above).
        let got = unsafe { one_of_each(5) };
        assert_eq!(got, [6, 0xfa, 0x50, 11, 29, 2]);
    }
}
