//! The first pass of ORCA's neighbour search: which of up to 64 agents lie within a range of
//! an agent, as one bit each, without a branch. With AVX (x86-64, detected at run time) four
//! agents at a time, their positions laid out coordinate by coordinate once for all the agents
//! asking; otherwise one at a time. Both compute every squared distance as `(p − q)
//! .length_squared()` does (`dx · dx + dy · dy`, nothing fused), so the bits agree.

use std::ops::Range;

use super::AgentState;

/// Pushes to `out`, for each agent `i` of `who`, the bits `j` of the agents of `agents` (at
/// most 64) whose squared distance from agent `i` is below `range_sq`; `None` where any of
/// those squared distances, or `range_sq`, is NaN.
pub(super) fn within(
    agents: &[AgentState],
    who: Range<usize>,
    range_sq: f64,
    out: &mut Vec<Option<u64>>,
) {
    debug_assert!(agents.len() <= 64, "{} agents", agents.len());
    out.clear();
    if range_sq.is_nan() {
        out.extend(who.map(|_| None));
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (just checked).
        #[allow(unsafe_code)]
        unsafe {
            avx::within(agents, who, range_sq, out);
        }
        return;
    }
    within_scalar(agents, who, range_sq, out);
}

/// Whether [`within`] takes four agents at a time here (x86-64 with AVX).
pub(super) fn vectorised() -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        return true;
    }
    false
}

/// [`within`] one agent at a time (for a range that is not NaN).
pub(super) fn within_scalar(
    agents: &[AgentState],
    who: Range<usize>,
    range_sq: f64,
    out: &mut Vec<Option<u64>>,
) {
    for me in &agents[who] {
        let (mut near, mut nan) = (0u64, false);
        for (j, other) in agents.iter().enumerate() {
            let dist_sq = (me.position - other.position).length_squared();
            near |= u64::from(dist_sq < range_sq) << j;
            nan |= dist_sq.is_nan();
        }
        out.push((!nan).then_some(near));
    }
}

/// [`within`] four agents at a time in 4-lane AVX vectors of `f64`.
#[cfg(target_arch = "x86_64")]
pub(super) mod avx {
    use super::{AgentState, Range};
    use std::arch::x86_64::{
        __m256d, _CMP_LT_OQ, _CMP_UNORD_Q, _mm256_add_pd, _mm256_cmp_pd, _mm256_movemask_pd,
        _mm256_mul_pd, _mm256_or_pd, _mm256_set1_pd, _mm256_setzero_pd, _mm256_sub_pd,
    };

    /// [`super::within`] with AVX, for a range that is not NaN; callers check that the CPU
    /// has AVX.
    #[target_feature(enable = "avx")]
    pub(in crate::orca) fn within(
        agents: &[AgentState],
        who: Range<usize>,
        range_sq: f64,
        out: &mut Vec<Option<u64>>,
    ) {
        // Every agent's position, coordinate by coordinate, four a quad (the last padded with
        // zeros, whose bits are dropped).
        let (mut xs, mut ys) = ([[0.0; 4]; 16], [[0.0; 4]; 16]);
        for (j, a) in agents.iter().enumerate() {
            (xs[j / 4][j % 4], ys[j / 4][j % 4]) = (a.position.x, a.position.y);
        }
        let quads = agents.len().div_ceil(4);
        let (xs, ys) = (&xs[..quads], &ys[..quads]);
        let lanes = u64::MAX >> (64 - agents.len().max(1));
        let range = _mm256_set1_pd(range_sq);
        for me in &agents[who] {
            let (px, py) = (_mm256_set1_pd(me.position.x), _mm256_set1_pd(me.position.y));
            let (mut near, mut nan) = (0u64, _mm256_setzero_pd());
            // The last quad first, so that each quad's four bits shift in at the bottom.
            for (x, y) in xs.iter().zip(ys).rev() {
                let dx = _mm256_sub_pd(px, bytemuck::cast::<[f64; 4], __m256d>(*x));
                let dy = _mm256_sub_pd(py, bytemuck::cast::<[f64; 4], __m256d>(*y));
                let dist_sq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
                let lt = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(dist_sq, range));
                near = near << 4 | u64::from(lt as u8);
                nan = _mm256_or_pd(nan, _mm256_cmp_pd::<_CMP_UNORD_Q>(dist_sq, dist_sq));
            }
            // A padding lane (at 0, 0) is NaN only where `me` is at a NaN position, which
            // makes its own lane NaN as well.
            let nan = _mm256_movemask_pd(nan) != 0;
            out.push((!nan).then_some(near & lanes));
        }
    }
}
