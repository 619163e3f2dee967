//! The first pass of ORCA's neighbour search: which of up to 64 agents lie within a range of
//! a point, as one bit each, without a branch. With AVX (x86-64, detected at run time) four
//! agents at a time; otherwise one at a time. Both compute every squared distance as
//! `(p − q).length_squared()` does (`dx · dx + dy · dy`, nothing fused), so the bits agree.

use super::AgentState;
use crate::geometry::Vec2;

/// Bit `j` set for each agent `j` of `agents` (at most 64) whose squared distance from
/// `position` is below `range_sq`; `None` when any of those squared distances is NaN.
pub(super) fn within(position: Vec2, agents: &[AgentState], range_sq: f64) -> Option<u64> {
    debug_assert!(agents.len() <= 64, "{} agents", agents.len());
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (just checked).
        #[allow(unsafe_code)]
        return unsafe { avx::within(position, agents, range_sq) };
    }
    within_scalar(position, agents, range_sq)
}

/// Whether [`within`] takes four agents at a time here (x86-64 with AVX).
pub(super) fn vectorised() -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        return true;
    }
    false
}

/// [`within`] one agent at a time.
pub(super) fn within_scalar(position: Vec2, agents: &[AgentState], range_sq: f64) -> Option<u64> {
    let (mut near, mut nan) = (0u64, false);
    for (j, other) in agents.iter().enumerate() {
        let dist_sq = (position - other.position).length_squared();
        near |= u64::from(dist_sq < range_sq) << j;
        nan |= dist_sq.is_nan();
    }
    (!nan).then_some(near)
}

/// [`within`] four agents at a time in 4-lane AVX vectors of `f64`, the rest one at a time.
#[cfg(target_arch = "x86_64")]
pub(super) mod avx {
    use super::{AgentState, Vec2};
    use std::arch::x86_64::{
        _CMP_LT_OQ, _CMP_UNORD_Q, _mm256_add_pd, _mm256_cmp_pd, _mm256_movemask_pd, _mm256_mul_pd,
        _mm256_set_pd, _mm256_set1_pd, _mm256_sub_pd,
    };

    /// [`super::within`] with AVX; callers check that the CPU has it.
    #[target_feature(enable = "avx")]
    pub(in crate::orca) fn within(
        position: Vec2,
        agents: &[AgentState],
        range_sq: f64,
    ) -> Option<u64> {
        let (px, py) = (_mm256_set1_pd(position.x), _mm256_set1_pd(position.y));
        let range = _mm256_set1_pd(range_sq);
        let (mut near, mut nan) = (0u64, 0);
        let (quads, tail) = agents.as_chunks::<4>();
        for (k, [a, b, c, d]) in quads.iter().enumerate() {
            let (a, b, c, d) = (a.position, b.position, c.position, d.position);
            let dx = _mm256_sub_pd(px, _mm256_set_pd(d.x, c.x, b.x, a.x));
            let dy = _mm256_sub_pd(py, _mm256_set_pd(d.y, c.y, b.y, a.y));
            let dist_sq = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            let lt = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(dist_sq, range));
            nan |= _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_UNORD_Q>(dist_sq, dist_sq));
            near |= u64::from(lt as u8) << (4 * k);
        }
        if nan != 0 {
            return None;
        }
        if tail.is_empty() {
            return Some(near);
        }
        let rest = super::within_scalar(position, tail, range_sq)?;
        Some(near | rest << (4 * quads.len()))
    }
}
