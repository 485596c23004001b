//! What the processor offers the hot loops.

/// Whether the hot loops (the pair loop's lanes, the drift) take AVX2: where the processor has
/// it. `SAND_LANES=sse2` asks for the code of any x86-64 instead (and `avx2` for AVX2, where the
/// processor has it); the bits are the same either way.
pub(crate) fn use_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static CHOICE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *CHOICE.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx2")
                && std::env::var("SAND_LANES").as_deref() != Ok("sse2")
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}
