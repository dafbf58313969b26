//! Which vector instructions the kernels use: the one switch for every SIMD path (the smoothing
//! operator's accumulation, grid and scattered evaluation). Every AVX2 kernel gives the same
//! bits as its portable twin (the same operations in the same order: separate multiplies and
//! adds in the operator and the normal and curvature formulas; fused multiply-adds in the
//! evaluation's sums, `mul_add` in the portable twins), so the choice changes speed only.
//! Setting the environment variable `G1CC_PORTABLE_KERNELS` (to anything but `0`) before the
//! first call picks the portable kernels on any CPU: the tests run both and compare bits.

use std::sync::OnceLock;

/// True when the AVX2 kernels are to be used: the CPU has AVX2 and FMA and
/// `G1CC_PORTABLE_KERNELS` is not set. Decided once per process. (An x86-64 without FMA gets
/// the portable kernels, whose `mul_add` is a C-library call there: right, and slower.)
#[inline]
pub fn use_avx2_fma() -> bool {
    static DECISION: OnceLock<bool> = OnceLock::new();
    *DECISION.get_or_init(|| {
        let portable = std::env::var_os("G1CC_PORTABLE_KERNELS").is_some_and(|v| v != "0");
        #[cfg(target_arch = "x86_64")]
        let available = std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let available = false;
        available && !portable
    })
}
