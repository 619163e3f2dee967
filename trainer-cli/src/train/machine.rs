//! The CPU a run was trained on.
//!
//! burn's CPU backend multiplies matrices with `gemm`, which picks its kernels by the CPU's
//! features at run time; kernels of another width sum in another order and round differently.
//! The same seed and config repeat a run to the bit on one machine, but not always on a machine
//! with other features (docs/training/README.md, "A sixth seed of the pair"). Each run records
//! the features it was trained with, so that a run which does not repeat can be told from a bug.

/// The features that choose gemm's kernels, as one line: the architecture, then each feature
/// this CPU has, e.g. `x86_64 sse4.1 sse4.2 avx fma avx2`.
pub fn cpu_features() -> String {
    let mut line = String::from(std::env::consts::ARCH);
    for feature in detected() {
        line.push(' ');
        line.push_str(feature);
    }
    line
}

#[cfg(target_arch = "x86_64")]
fn detected() -> Vec<&'static str> {
    let mut found = Vec::new();
    macro_rules! probe {
        ($($name:tt),*) => {
            $(if std::arch::is_x86_feature_detected!($name) {
                found.push($name);
            })*
        };
    }
    probe!(
        "sse4.1", "sse4.2", "avx", "fma", "avx2", "avx512f", "avx512vl", "avx512bw"
    );
    found
}

#[cfg(target_arch = "aarch64")]
fn detected() -> Vec<&'static str> {
    let mut found = Vec::new();
    if std::arch::is_aarch64_feature_detected!("neon") {
        found.push("neon");
    }
    if std::arch::is_aarch64_feature_detected!("fp16") {
        found.push("fp16");
    }
    found
}

#[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
fn detected() -> Vec<&'static str> {
    Vec::new()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The features `detected` probes, in its order (the probe macros need literals, so the
    /// probes cannot read this list).
    const X86_64: [&str; 8] = [
        "sse4.1", "sse4.2", "avx", "fma", "avx2", "avx512f", "avx512vl", "avx512bw",
    ];
    const AARCH64: [&str; 2] = ["neon", "fp16"];

    #[test]
    fn the_line_starts_with_the_architecture_and_names_only_probed_features() {
        let line = cpu_features();
        let mut words = line.split(' ');
        assert_eq!(words.next(), Some(std::env::consts::ARCH));
        for word in words {
            assert!(
                X86_64.contains(&word) || AARCH64.contains(&word),
                "unexpected feature {word:?} in {line:?}"
            );
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn an_x86_64_line_agrees_with_the_runtime_probe() {
        let line = cpu_features();
        let has = |f: &str| line.split(' ').any(|w| w == f);
        assert_eq!(has("avx2"), std::arch::is_x86_feature_detected!("avx2"));
        assert_eq!(
            has("avx512f"),
            std::arch::is_x86_feature_detected!("avx512f")
        );
        // x86_64's baseline does not include AVX2, so a line of only the architecture is fine;
        // but the features are listed in the probe's order.
        let positions: Vec<usize> = line
            .split(' ')
            .skip(1)
            .map(|w| X86_64.iter().position(|o| *o == w).unwrap_or(usize::MAX))
            .collect();
        assert!(positions.windows(2).all(|p| p[0] < p[1]), "{line:?}");
    }
}
