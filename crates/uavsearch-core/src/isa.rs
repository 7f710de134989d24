//! Which vector instructions the CPU has, for the hot loops compiled once per
//! instruction set (`maps::prediction`, `objective::shared`). Each build does
//! the same float operations in the same order, so the choice changes speed,
//! never a result (each build is tested against the portable one bit for bit).

/// An instruction-set level of a compiled build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// Any x86-64 (SSE2) or other CPU.
    Portable,
    /// AVX2 and FMA.
    Avx2,
    /// AVX-512 (F, DQ, VL) with AVX2 and FMA.
    Avx512,
}

/// Whether this CPU runs the build of `isa` (detected once; then one load:
/// the hot loops ask before every row or call).
#[inline]
pub fn available(isa: Isa) -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    /// Bit i: the build of level i runs here; bit 7: detected.
    static LEVELS: AtomicU8 = AtomicU8::new(0);
    let bit = |i: Isa| 1u8 << (i as u8);
    let mut m = LEVELS.load(Ordering::Relaxed);
    if m & 0x80 == 0 {
        m = [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|&i| detect(i)).fold(0x80, |m, i| m | bit(i));
        LEVELS.store(m, Ordering::Relaxed);
    }
    m & bit(isa) != 0
}

/// [`available`], asked of the CPU.
fn detect(isa: Isa) -> bool {
    match isa {
        Isa::Portable => true,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => {
            detect(Isa::Avx2)
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512vl")
        }
        #[cfg(not(target_arch = "x86_64"))]
        _ => false,
    }
}

/// The widest build this CPU runs.
pub fn best() -> Isa {
    [Isa::Avx512, Isa::Avx2].into_iter().find(|&i| available(i)).unwrap_or(Isa::Portable)
}

/// Every build this CPU runs, narrowest first (for the tests).
pub fn all_available() -> Vec<Isa> {
    [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|&i| available(i)).collect()
}
