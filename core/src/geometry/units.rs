//! [`unit`](super::unit) for many angles at once, four at a time, with the same bits.
//!
//! `libm::sincos` is FreeBSD's: reduce the angle by a multiple n of π/2 into a head and a tail,
//! evaluate the sine and cosine polynomials there, and pick and negate them by n mod 4. For
//! 0 < θ ≤ 9π/4 the reduction is one subtraction of n·π/2 in two parts (n from the angle's
//! high word alone), so four such angles can run through the same operations side by side:
//! the same IEEE additions and multiplications in the same order as `libm`'s scalar code (no
//! fused multiply-add: Rust never contracts), lane by lane: in 4-lane AVX vectors on x86-64
//! CPUs that have it (detected at run time), otherwise four scalar lanes (wasm, where the step
//! was never the browser's cost). An angle outside that range, or at one of the few high words
//! where `libm` takes its careful "medium" reduction (near π/2, π, 3π/2, 2π), or below 2⁻²⁶,
//! goes through the scalar [`unit`](super::unit) instead. The other UAVs' random perturbations, angles in
//! [0, 2π), meet the fast path nearly always (tested against `libm::cos` and `libm::sin` bit
//! for bit).

use super::unit;
use crate::Vec2;

// `libm`'s constants (rem_pio2.rs, k_sin.rs, k_cos.rs), by their bits as its comments give them.
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // first 33 bits of π/2
const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331); // π/2 - PIO2_1

const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);

const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);

/// The multiples of π/2 `libm`'s reduction takes off four angles on its short path (0 for
/// 2⁻²⁶ ≤ θ ≤ π/4, no reduction), or `None` where it does something else for any of them.
/// From the high words alone, without a branch a lane.
#[inline]
fn quadrants(theta: &[f64; 4]) -> Option<[u32; 4]> {
    let mut n = [0u32; 4];
    let mut fast = true;
    for (n, &t) in n.iter_mut().zip(theta) {
        // With its sign bit: a negative angle's is above every bound below.
        let hi = (t.to_bits() >> 32) as u32;
        *n = u32::from(hi > 0x3fe9_21fb)
            + u32::from(hi > 0x4002_d97c)
            + u32::from(hi > 0x400f_6a7a)
            + u32::from(hi > 0x4015_fdbc);
        // Where `libm` reduces with more care: near π/2 and π (these two high words), 3π/2
        // and 2π.
        let medium =
            hi == 0x3ff9_21fb || hi == 0x4009_21fb || hi == 0x4012_d97c || hi == 0x4019_21fb;
        // From 2⁻²⁶ (`unit`'s own switch to `sincos`) to 9π/4.
        fast &= (0x3e50_0000..=0x401c_463b).contains(&hi) & !medium;
    }
    fast.then_some(n)
}

/// Writes `unit(θ)` for every `θ` of `thetas` into `out` (as long), bit for bit.
pub fn units(thetas: &[f64], out: &mut [Vec2]) {
    assert_eq!(thetas.len(), out.len(), "units: one output per angle");
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (just checked).
        #[allow(unsafe_code)]
        unsafe {
            units_avx(thetas, out);
        }
        return;
    }
    units_with(thetas, out);
}

/// [`units`] with four angles a vector where they all take the short path; callers check
/// that the CPU has AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn units_avx(thetas: &[f64], out: &mut [Vec2]) {
    by_fours(thetas, out, |t| avx::four(t));
}

/// [`quadrants`] and [`four`] in 4-lane AVX vectors of `f64`: the same operations in the same
/// order.
#[cfg(target_arch = "x86_64")]
mod avx {
    use super::*;
    use std::arch::x86_64::{
        __m256d, _CMP_EQ_OQ, _CMP_GE_OQ, _CMP_LT_OQ, _mm256_add_pd, _mm256_and_pd,
        _mm256_andnot_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_movemask_pd, _mm256_mul_pd,
        _mm256_or_pd, _mm256_set1_pd, _mm256_sub_pd, _mm256_xor_pd,
    };

    /// The least positive `f64` whose high word is `hi`.
    const fn from_high(hi: u64) -> f64 {
        f64::from_bits(hi << 32)
    }

    /// `unit` of four angles if all take `libm`'s short path, else `None`. A positive angle's
    /// high word is above `hi` exactly where the angle is at least `from_high(hi + 1)`, so the
    /// bounds of [`quadrants`] become comparisons of the angles themselves (false for NaN).
    #[inline]
    #[target_feature(enable = "avx")]
    pub(super) fn four(x: [f64; 4]) -> Option<[Vec2; 4]> {
        let k = _mm256_set1_pd;
        let (add, sub, mul) = (_mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
        let ge = |a, b| _mm256_cmp_pd::<_CMP_GE_OQ>(a, b);
        let x = bytemuck::cast::<[f64; 4], __m256d>(x);
        let within = |lo: u64, hi: u64| {
            _mm256_and_pd(
                ge(x, k(from_high(lo))),
                _mm256_cmp_pd::<_CMP_LT_OQ>(x, k(from_high(hi))),
            )
        };
        let medium = _mm256_or_pd(
            _mm256_or_pd(
                within(0x3ff9_21fb, 0x3ff9_21fc),
                within(0x4009_21fb, 0x4009_21fc),
            ),
            _mm256_or_pd(
                within(0x4012_d97c, 0x4012_d97d),
                within(0x4019_21fb, 0x4019_21fc),
            ),
        );
        let fast = _mm256_andnot_pd(medium, within(0x3e50_0000, 0x401c_463c));
        if _mm256_movemask_pd(fast) != 0b1111 {
            return None;
        }
        let one = k(1.0);
        let step = |hi: u64| _mm256_and_pd(ge(x, k(from_high(hi))), one);
        let f = add(
            add(step(0x3fe9_21fc), step(0x4002_d97d)),
            add(step(0x400f_6a7b), step(0x4015_fdbd)),
        );
        // rem_pio2's short path, as `super::four`.
        let z = sub(x, mul(f, k(PIO2_1)));
        let ft = mul(f, k(PIO2_1T));
        let y0 = sub(z, ft);
        let y1 = sub(sub(z, y0), ft);
        let (x, y) = (y0, y1);
        // k_sin, both forms.
        let z = mul(x, x);
        let w = mul(z, z);
        let r = add(
            add(k(S2), mul(z, add(k(S3), mul(z, k(S4))))),
            mul(mul(z, w), add(k(S5), mul(z, k(S6)))),
        );
        let v = mul(z, x);
        let short = add(x, mul(v, add(k(S1), mul(z, r))));
        let long = sub(
            x,
            sub(
                sub(mul(z, sub(mul(k(0.5), y), mul(v, r))), y),
                mul(v, k(S1)),
            ),
        );
        let eq = |n: f64| _mm256_cmp_pd::<_CMP_EQ_OQ>(f, k(n));
        let s = _mm256_blendv_pd(long, short, eq(0.0));
        // k_cos.
        let r = add(
            mul(z, add(k(C1), mul(z, add(k(C2), mul(z, k(C3)))))),
            mul(mul(w, w), add(k(C4), mul(z, add(k(C5), mul(z, k(C6)))))),
        );
        let hz = mul(k(0.5), z);
        let w = sub(one, hz);
        let c = add(w, add(sub(sub(one, w), hz), sub(mul(z, r), mul(x, y))));
        // By n mod 4, as `super::four` picks (n = 4 as n = 0).
        let (e1, e2, e3) = (eq(1.0), eq(2.0), eq(3.0));
        let swap = _mm256_or_pd(e1, e3);
        let sign = k(-0.0);
        let cos_neg = _mm256_and_pd(_mm256_or_pd(e1, e2), sign);
        let sin_neg = _mm256_and_pd(_mm256_or_pd(e2, e3), sign);
        let cos = _mm256_xor_pd(_mm256_blendv_pd(c, s, swap), cos_neg);
        let sin = _mm256_xor_pd(_mm256_blendv_pd(s, c, swap), sin_neg);
        let (cos, sin) = (
            bytemuck::cast::<__m256d, [f64; 4]>(cos),
            bytemuck::cast::<__m256d, [f64; 4]>(sin),
        );
        Some([
            Vec2::new(cos[0], sin[0]),
            Vec2::new(cos[1], sin[1]),
            Vec2::new(cos[2], sin[2]),
            Vec2::new(cos[3], sin[3]),
        ])
    }
}

/// [`units`] four lanes of scalars at a time.
fn units_with(thetas: &[f64], out: &mut [Vec2]) {
    by_fours(thetas, out, |t| quadrants(&t).map(|n| four(t, n)));
}

/// `unit` of `thetas` into `out`: by `fast` four at a time where it can (`Some`), the rest
/// one by one.
#[inline(always)]
fn by_fours(thetas: &[f64], out: &mut [Vec2], fast: impl Fn([f64; 4]) -> Option<[Vec2; 4]>) {
    let mut chunks = thetas.chunks_exact(4);
    let mut outs = out.chunks_exact_mut(4);
    for (t, o) in (&mut chunks).zip(&mut outs) {
        let t = [t[0], t[1], t[2], t[3]];
        match fast(t) {
            Some(u) => o.copy_from_slice(&u),
            None => {
                for (u, &theta) in o.iter_mut().zip(&t) {
                    *u = unit(theta);
                }
            }
        }
    }
    for (u, &theta) in outs.into_remainder().iter_mut().zip(chunks.remainder()) {
        *u = unit(theta);
    }
}

/// Four angles on the short path, reduced by `n` quarter turns each.
#[inline(always)]
fn four(x: [f64; 4], n: [u32; 4]) -> [Vec2; 4] {
    let mut y0 = [0.0; 4];
    let mut y1 = [0.0; 4];
    for i in 0..4 {
        // rem_pio2's short path: z = x - n·PIO2_1, y0 = z - n·PIO2_1T, y1 = (z - y0) - n·PIO2_1T
        // (n·PIO2_1 is exact; n·PIO2_1T rounds as `libm`'s constant `n.0 * PIO2_1T` does).
        // For n = 0 this gives y0 = x, y1 = 0, what sincos passes its kernels there.
        let f = f64::from(n[i]);
        let z = x[i] - f * PIO2_1;
        y0[i] = z - f * PIO2_1T;
        y1[i] = (z - y0[i]) - f * PIO2_1T;
    }
    let mut s = [0.0; 4];
    let mut c = [0.0; 4];
    for i in 0..4 {
        let (x, y) = (y0[i], y1[i]);
        // k_sin(x, y, iy) in both forms, iy = 0 for n = 0 and 1 after a reduction.
        let z = x * x;
        let w = z * z;
        let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
        let v = z * x;
        let short = x + v * (S1 + z * r);
        let long = x - ((z * (0.5 * y - v * r) - y) - v * S1);
        s[i] = if n[i] == 0 { short } else { long };
        // k_cos(x, y).
        let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
        let hz = 0.5 * z;
        let w = 1.0 - hz;
        c[i] = w + (((1.0 - w) - hz) + (z * r - x * y));
    }
    // sincos's (sin, cos) by n mod 4: (s, c), (c, -s), (-s, -c), (-c, s); as unit's
    // (cos, sin), with the negations as flips of the sign bit.
    std::array::from_fn(|i| {
        let q = n[i] & 3;
        let (cos, sin) = if q & 1 == 0 {
            (c[i], s[i])
        } else {
            (s[i], c[i])
        };
        let cos_neg = u64::from(q == 1 || q == 2) << 63;
        let sin_neg = u64::from(q >= 2) << 63;
        Vec2::new(
            f64::from_bits(cos.to_bits() ^ cos_neg),
            f64::from_bits(sin.to_bits() ^ sin_neg),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    type Units = fn(&[f64], &mut [Vec2]);

    /// Both paths (AVX where the CPU has it, and the scalar lanes wasm runs) against `libm`.
    fn check(thetas: &[f64]) {
        for (path, units) in [units as Units, units_with].into_iter().enumerate() {
            let mut out = vec![Vec2::ZERO; thetas.len()];
            units(thetas, &mut out);
            for (&t, u) in thetas.iter().zip(&out) {
                assert_eq!(
                    (u.x.to_bits(), u.y.to_bits()),
                    (libm::cos(t).to_bits(), libm::sin(t).to_bits()),
                    "path {path}, θ = {t:e} ({:#x})",
                    t.to_bits()
                );
            }
        }
    }

    #[test]
    fn the_perturbations_angles_give_the_bits_of_cos_and_sin() {
        // As the world draws them: u·2π, u uniform in [0, 1).
        let mut rng = crate::rng::WorldRng::seed_from_u64(11);
        let thetas: Vec<f64> = (0..400_000)
            .map(|_| rng.random::<f64>() * std::f64::consts::TAU)
            .collect();
        check(&thetas);
        // Every lane count of the last chunk.
        for n in 0..8 {
            check(&thetas[..n]);
        }
    }

    #[test]
    fn every_boundary_of_the_short_path_gives_the_bits_of_cos_and_sin() {
        // Around each high word where the quadrant or the path changes, and the multiples of
        // π/4 themselves, in chunks that mix fast and scalar lanes.
        let mut thetas = Vec::new();
        for hi in [
            0x3e50_0000u64,
            0x3fe9_21fb,
            0x3fe9_21fc,
            0x3ff9_21fb,
            0x4002_d97c,
            0x4002_d97d,
            0x4009_21fb,
            0x400f_6a7a,
            0x400f_6a7b,
            0x4012_d97c,
            0x4015_fdbc,
            0x4015_fdbd,
            0x4019_21fb,
            0x401c_463b,
            0x401c_463c,
        ] {
            for lo in [0u64, 1, 0x5444_2d18, 0x8000_0000, 0xffff_ffff] {
                let t = f64::from_bits(hi << 32 | lo);
                thetas.extend([t, t.next_down(), t.next_up()]);
            }
        }
        for k in 0..=16 {
            let t = k as f64 * std::f64::consts::FRAC_PI_4;
            thetas.extend([t, t.next_down(), t.next_up()]);
        }
        check(&thetas);
        // Anything else falls back to `unit`: negative, huge, tiny, zero, not finite.
        check(&[
            -1.0,
            -0.0,
            0.0,
            1e-300,
            1e-8,
            20.0,
            1e300,
            f64::MIN_POSITIVE,
            3.0,
            4.0,
            5.0,
            6.0,
        ]);
        let mut out = [Vec2::ZERO; 4];
        units(&[f64::NAN, f64::INFINITY, 1.0, 2.0], &mut out);
        assert!(out[0].x.is_nan() && out[1].y.is_nan());
        assert_eq!(out[2], unit(1.0));
    }

    #[test]
    fn random_angles_over_the_fast_range_give_the_bits_of_cos_and_sin() {
        let mut rng = crate::rng::WorldRng::seed_from_u64(12);
        let thetas: Vec<f64> = (0..400_000)
            .map(|_| rng.random_range(-1.0..8.0) * rng.random::<f64>())
            .collect();
        check(&thetas);
    }
}
