//! The forward pass, re-laid for speed: each layer's weights in blocks of [`BLOCK`] outputs,
//! only the non-zero inputs (ReLU zeroes most hidden units) multiplied in. Per output the same
//! products are added in the same order as [`Dense::forward`] (the plain reference), so the
//! bits are the same natively, in wasm and whichever vector width runs.
//!
//! Three kernels: 8-lane AVX where the CPU has it (x86-64, detected at run time), 4-lane glam
//! `Vec4` otherwise (SSE2, wasm simd128 or scalar), and a batched AVX kernel that decides many
//! inputs at once, reading each layer's weights once per batch in chunks that stay in L1
//! cache, instead of once per input from L2.

use glam::Vec4;

use super::Dense;

/// Outputs per block: with AVX the 64 sums stay in eight 8-lane registers while the inputs
/// stream past (eight independent additions per input keep the adder busy); with 4-lane
/// vectors the block is summed in two halves of 32, eight registers each.
pub(super) const BLOCK: usize = 64;

/// Inputs per chunk of the batched kernel: a chunk of one block's weights is 64 × 64 floats,
/// 16 KiB, so it stays in L1 cache while every input of the batch runs over it.
#[cfg(target_arch = "x86_64")]
const CHUNK: usize = 64;

/// A dense layer re-laid for the forward pass: for each block of [`BLOCK`] outputs, the
/// weights of every input to those outputs, contiguous (`weights[(b · inputs + i) · BLOCK +
/// j]` is input `i` to output `b · BLOCK + j`), the last block padded with zeros.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Packed {
    pub(super) inputs: usize,
    pub(super) outputs: usize,
    weights: Vec<f32>,
    bias: Vec<f32>,
    /// Per block, the inputs `lo..hi` outside which every weight of the block is exactly
    /// zero: they are skipped (a trained layer's span is all its inputs; an ensemble's
    /// block-diagonal layers, [`super::ensemble`], skip the other members' units). Adding
    /// `x · 0` changes no sum but the sign of an exact zero, which neither ReLU nor the
    /// next layer's list of non-zero inputs nor the argmax tells apart.
    pub(super) spans: Vec<(u32, u32)>,
}

/// The entries of the sorted list `nonzero` within `lo..hi`.
#[inline]
fn within(nonzero: &[u32], (lo, hi): (u32, u32), inputs: usize) -> &[u32] {
    if lo == 0 && hi as usize == inputs {
        return nonzero;
    }
    let from = nonzero.partition_point(|&i| i < lo);
    let to = nonzero.partition_point(|&i| i < hi);
    &nonzero[from..to]
}

/// Scratch buffers of a batched forward pass ([`super::QNet::forward_batch`]; without AVX
/// only the single-input pass's).
#[derive(Clone, Debug, Default)]
pub struct BatchScratch {
    #[cfg(target_arch = "x86_64")]
    a: Vec<f32>,
    #[cfg(target_arch = "x86_64")]
    b: Vec<f32>,
    /// The non-zero inputs of every row, row after row, each chunk of [`CHUNK`] inputs in
    /// turn, up to the last of `bounds` (what follows is left from earlier batches).
    #[cfg(target_arch = "x86_64")]
    nonzero: Vec<u32>,
    /// Where each row's chunks begin in `nonzero`: row r's chunk c is
    /// `nonzero[bounds[r · (chunks + 1) + c]..bounds[r · (chunks + 1) + c + 1]]`.
    #[cfg(target_arch = "x86_64")]
    bounds: Vec<usize>,
    #[cfg(target_arch = "x86_64")]
    acc: Vec<f32>,
    single: super::Scratch,
}

/// Appends `offset` plus the index of each non-zero entry of `row` to `nonzero`, in increasing
/// order (a NaN counts as non-zero, both zeros as zero): with AVX eight entries at a time,
/// otherwise [`push_nonzero_scalar`]. The same list either way.
pub(super) fn push_nonzero(row: &[f32], offset: u32, nonzero: &mut Vec<u32>) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (just checked), as for `Packed::forward`.
        #[allow(unsafe_code)]
        unsafe {
            avx::push_nonzero(row, offset, nonzero)
        };
        return;
    }
    push_nonzero_scalar(row, offset, nonzero);
}

/// [`push_nonzero`] one entry at a time, branch-free (every index is written, the end moves
/// only past non-zeros): about half of a hidden layer's units are zero in no predictable
/// pattern, which a branch would mispredict.
pub(super) fn push_nonzero_scalar(row: &[f32], offset: u32, nonzero: &mut Vec<u32>) {
    let start = nonzero.len();
    nonzero.resize(start + row.len() + 1, 0);
    let n = write_nonzero_scalar(row, offset, &mut nonzero[start..]);
    nonzero.truncate(start + n);
}

/// Writes `offset` plus the index of each non-zero entry of `row` to the start of `buf` (at
/// least `row.len() + 1` long), one entry at a time, and returns how many.
#[inline]
fn write_nonzero_scalar(row: &[f32], offset: u32, buf: &mut [u32]) -> usize {
    let mut n = 0;
    for (i, &v) in row.iter().enumerate() {
        buf[n] = offset + i as u32;
        n += usize::from(v != 0.0);
    }
    n
}

impl Packed {
    pub(super) fn of(d: &Dense) -> Self {
        let blocks = d.outputs.div_ceil(BLOCK);
        let mut weights = vec![0.0; blocks * d.inputs * BLOCK];
        let mut bias = vec![0.0; blocks * BLOCK];
        bias[..d.outputs].copy_from_slice(&d.bias);
        for i in 0..d.inputs {
            for o in 0..d.outputs {
                let (b, j) = (o / BLOCK, o % BLOCK);
                weights[(b * d.inputs + i) * BLOCK + j] = d.weights[i * d.outputs + o];
            }
        }
        let spans = (0..blocks)
            .map(|b| {
                let w = &weights[b * d.inputs * BLOCK..(b + 1) * d.inputs * BLOCK];
                let used = |i: &usize| w[i * BLOCK..(i + 1) * BLOCK].iter().any(|&v| v != 0.0);
                match (0..d.inputs).find(used) {
                    Some(lo) => {
                        let hi = (0..d.inputs).rev().find(used).unwrap_or(lo) + 1;
                        (lo as u32, hi as u32)
                    }
                    None => (0, 0),
                }
            })
            .collect();
        Self {
            inputs: d.inputs,
            outputs: d.outputs,
            weights,
            bias,
            spans,
        }
    }

    /// `out = bias + xᵀ W` over the inputs listed in `nonzero` (in increasing order): per
    /// output the same sums in the same order as [`Dense::forward`], so the same bits.
    pub(super) fn forward(&self, x: &[f32], nonzero: &[u32], out: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU has AVX (just checked): the one requirement for calling a
            // `#[target_feature(enable = "avx")]` function, whose body is safe code.
            #[allow(unsafe_code)]
            unsafe {
                avx::forward(self, x, nonzero, out)
            };
            return;
        }
        self.forward_vec4(x, nonzero, out);
    }

    /// [`Packed::forward`] with 4-lane vectors (glam's `Vec4`: SSE2, wasm simd128, or scalar).
    pub(super) fn forward_vec4(&self, x: &[f32], nonzero: &[u32], out: &mut [f32]) {
        const HALF: usize = BLOCK / 2;
        const VECTORS: usize = HALF / 4;
        let blocks = self.bias.chunks_exact(BLOCK);
        let weights = self.weights.chunks_exact(self.inputs * BLOCK);
        for (b, (bias, w)) in blocks.zip(weights).enumerate() {
            let nonzero = within(nonzero, self.spans[b], self.inputs);
            for (h, bias) in bias.chunks_exact(HALF).enumerate() {
                let start = b * BLOCK + h * HALF;
                if start >= self.outputs {
                    break;
                }
                let mut acc = [Vec4::ZERO; VECTORS];
                for (a, l) in acc.iter_mut().zip(bias.chunks_exact(4)) {
                    *a = Vec4::from_slice(l);
                }
                for &i in nonzero {
                    let i = i as usize;
                    let xi = Vec4::splat(x[i]);
                    let at = i * BLOCK + h * HALF;
                    for (a, w) in acc.iter_mut().zip(w[at..at + HALF].chunks_exact(4)) {
                        *a += Vec4::from_slice(w) * xi;
                    }
                }
                let n = (self.outputs - start).min(HALF);
                let mut lanes = [0.0; HALF];
                for (l, a) in lanes.chunks_exact_mut(4).zip(&acc) {
                    a.write_to_slice(l);
                }
                out[start..start + n].copy_from_slice(&lanes[..n]);
            }
        }
    }
}

/// Q values of the rows of `xs` (each `layers[0].inputs` long) into the rows of `qs`, ReLU
/// between layers: row by row the values of the single-input pass.
pub(super) fn forward_batch(
    layers: &[Packed],
    xs: &[f32],
    scratch: &mut BatchScratch,
    qs: &mut [f32],
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        let BatchScratch {
            a,
            b,
            nonzero,
            bounds,
            acc,
            ..
        } = scratch;
        // The layers' outputs go to `b`, then become the next layer's input in `a`; both
        // only grow (every output is written before it is read, so none is zeroed first).
        let last = layers.len() - 1;
        let mut len = 0;
        for (k, layer) in layers.iter().enumerate() {
            let input: &[f32] = if k == 0 { xs } else { &a[..len] };
            // SAFETY: the CPU has AVX (just checked), as for `Packed::forward`.
            #[allow(unsafe_code)]
            unsafe {
                avx::list_nonzero(input, layer.inputs, nonzero, bounds)
            };
            let rows = bounds.len() / (layer.inputs.div_ceil(CHUNK) + 1);
            let n = rows * layer.outputs;
            let out: &mut [f32] = if k == last {
                qs
            } else {
                if b.len() < n {
                    b.resize(n, 0.0);
                }
                &mut b[..n]
            };
            // SAFETY: the CPU has AVX (just checked), as for `Packed::forward`.
            #[allow(unsafe_code)]
            unsafe {
                avx::forward_batch(layer, input, nonzero, bounds, acc, out)
            };
            if k != last {
                for v in &mut b[..n] {
                    *v = v.max(0.0);
                }
                std::mem::swap(a, b);
                len = n;
            }
        }
        return;
    }
    // Without AVX: one row at a time.
    let (n, m) = (layers[0].inputs, layers[layers.len() - 1].outputs);
    for (x, q) in xs.chunks_exact(n).zip(qs.chunks_exact_mut(m)) {
        single_forward(layers, x, &mut scratch.single, q);
    }
}

/// The single-input pass over packed layers, ReLU between them.
pub(super) fn single_forward(
    layers: &[Packed],
    x: &[f32],
    scratch: &mut super::Scratch,
    q: &mut [f32],
) {
    single_forward_with(layers, x, scratch, q, Packed::forward);
}

/// A layer's kernel: `out = bias + xᵀ W` over the listed non-zero inputs.
pub(super) type Kernel = fn(&Packed, &[f32], &[u32], &mut [f32]);

/// [`single_forward`] with the layer kernel `kernel` (tests run each kernel on its own).
pub(super) fn single_forward_with(
    layers: &[Packed],
    x: &[f32],
    scratch: &mut super::Scratch,
    q: &mut [f32],
    kernel: Kernel,
) {
    let super::Scratch { a, b, nonzero } = scratch;
    a.clear();
    a.extend_from_slice(x);
    let last = layers.len() - 1;
    for (k, layer) in layers.iter().enumerate() {
        nonzero.clear();
        push_nonzero(a, 0, nonzero);
        if k == last {
            kernel(layer, a, nonzero, q);
        } else {
            b.resize(layer.outputs, 0.0);
            kernel(layer, a, nonzero, b);
            for v in b.iter_mut() {
                *v = v.max(0.0);
            }
            std::mem::swap(a, b);
        }
    }
}

/// The packed kernels with 8-lane AVX vectors (x86-64 CPUs that have AVX, detected at run
/// time by their callers). Lane by lane the same multiply, then add, as the 4-lane pass: the
/// same bits.
#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{BLOCK, CHUNK, Packed, within};
    use std::arch::x86_64::{
        __m256, _CMP_NEQ_UQ, _mm256_add_ps, _mm256_cmp_ps, _mm256_movemask_ps, _mm256_mul_ps,
        _mm256_set1_ps, _mm256_setzero_ps,
    };

    const VECTORS: usize = BLOCK / 8;

    /// For each 8-bit mask, the lanes whose bit is set, in increasing order (the rest 0), and
    /// how many there are.
    const LANES: [([u32; 8], u32); 256] = {
        let mut table = [([0; 8], 0); 256];
        let mut mask = 0;
        while mask < 256 {
            let (mut n, mut lane) = (0, 0);
            while lane < 8 {
                if mask >> lane & 1 == 1 {
                    table[mask].0[n] = lane as u32;
                    n += 1;
                }
                lane += 1;
            }
            table[mask].1 = n as u32;
            mask += 1;
        }
        table
    };

    /// [`super::push_nonzero`] eight entries at a time ([`write_nonzero`]).
    #[target_feature(enable = "avx")]
    pub(super) fn push_nonzero(row: &[f32], offset: u32, nonzero: &mut Vec<u32>) {
        let start = nonzero.len();
        nonzero.resize(start + row.len() + 8, 0);
        let n = write_nonzero(row, offset, &mut nonzero[start..]);
        nonzero.truncate(start + n);
    }

    /// Writes `offset` plus the index of each non-zero entry of `row` to the start of `buf`
    /// (at least `row.len() + 8` long) and returns how many: one comparison gives eight
    /// entries' mask, [`LANES`] the non-zero lanes' indices, written all eight (the end moves
    /// past the non-zeros only), then the tail one at a time ([`super::write_nonzero_scalar`]).
    #[inline]
    #[target_feature(enable = "avx")]
    fn write_nonzero(row: &[f32], offset: u32, buf: &mut [u32]) -> usize {
        let mut n = 0;
        let (octets, tail) = row.as_chunks::<8>();
        for (k, v) in octets.iter().enumerate() {
            let nonzero = _mm256_cmp_ps::<_CMP_NEQ_UQ>(load(v), _mm256_setzero_ps());
            let (lanes, count) = &LANES[(_mm256_movemask_ps(nonzero) & 0xff) as usize];
            let base = offset + (k * 8) as u32;
            for (slot, lane) in buf[n..n + 8].iter_mut().zip(lanes) {
                *slot = base + lane;
            }
            n += *count as usize;
        }
        let base = offset + (octets.len() * 8) as u32;
        n + super::write_nonzero_scalar(tail, base, &mut buf[n..])
    }

    /// Lists the non-zero entries of each row of `a` (rows of `width`) chunk by chunk of
    /// [`CHUNK`] inputs into `nonzero`, and in `bounds` where each chunk's begin, then where
    /// the row's list ends ([`super::BatchScratch::bounds`]).
    #[target_feature(enable = "avx")]
    pub(super) fn list_nonzero(
        a: &[f32],
        width: usize,
        nonzero: &mut Vec<u32>,
        bounds: &mut Vec<usize>,
    ) {
        // Room for every entry and one octet's overrun. Grown, never cleared: every entry a
        // bound covers is written before it is read, so what an earlier batch left beyond the
        // last bound is never looked at (and zeroing it again would cost more than listing).
        if nonzero.len() < a.len() + 8 {
            nonzero.resize(a.len() + 8, 0);
        }
        bounds.clear();
        let mut n = 0;
        for row in a.chunks_exact(width) {
            for (c, chunk) in row.chunks(CHUNK).enumerate() {
                bounds.push(n);
                n += write_nonzero(chunk, (c * CHUNK) as u32, &mut nonzero[n..]);
            }
            bounds.push(n);
        }
    }

    /// Eight lanes from a slice of eight.
    #[inline(always)]
    fn load(s: &[f32]) -> __m256 {
        bytemuck::pod_read_unaligned(bytemuck::cast_slice(s))
    }

    /// The first `8 · V` sums of a block from a slice of at least as many.
    #[inline]
    #[target_feature(enable = "avx")]
    fn load_block<const V: usize>(s: &[f32]) -> [__m256; V] {
        let mut acc = [_mm256_set1_ps(0.0); V];
        for (a, l) in acc.iter_mut().zip(s.chunks_exact(8)) {
            *a = load(l);
        }
        acc
    }

    /// Adds `x[i] · w[i]` for every `i` in `nonzero` to `acc`, the first `8 · V` lanes of a
    /// block (`w`: rows of [`BLOCK`]).
    #[inline]
    #[target_feature(enable = "avx")]
    fn accumulate<const V: usize>(acc: &mut [__m256; V], w: &[f32], x: &[f32], nonzero: &[u32]) {
        let (rows, _) = w.as_chunks::<BLOCK>();
        // Both cut to one length, so one bounds check per input covers both reads.
        let n = rows.len().min(x.len());
        let (rows, x) = (&rows[..n], &x[..n]);
        for &i in nonzero {
            let i = i as usize;
            let xi = _mm256_set1_ps(x[i]);
            let (row, _) = rows[i].as_chunks::<8>();
            for (a, w) in acc.iter_mut().zip(row) {
                *a = _mm256_add_ps(*a, _mm256_mul_ps(load(w), xi));
            }
        }
    }

    /// Calls `$f::<V>($args)` with `V` the 8-lane vectors that `$lanes` outputs need (1 to
    /// [`VECTORS`]): a last block's padding is not summed.
    macro_rules! by_vectors {
        ($lanes:expr, $f:ident($($args:expr),*)) => {
            match ($lanes).div_ceil(8) {
                1 => $f::<1>($($args),*),
                2 => $f::<2>($($args),*),
                3 => $f::<3>($($args),*),
                4 => $f::<4>($($args),*),
                5 => $f::<5>($($args),*),
                6 => $f::<6>($($args),*),
                7 => $f::<7>($($args),*),
                _ => $f::<VECTORS>($($args),*),
            }
        };
    }

    #[target_feature(enable = "avx")]
    pub(super) fn forward(p: &Packed, x: &[f32], nonzero: &[u32], out: &mut [f32]) {
        let blocks = p.bias.chunks_exact(BLOCK);
        let weights = p.weights.chunks_exact(p.inputs * BLOCK);
        for (b, (bias, w)) in blocks.zip(weights).enumerate() {
            let start = b * BLOCK;
            let out = &mut out[start..start + (p.outputs - start).min(BLOCK)];
            let nonzero = within(nonzero, p.spans[b], p.inputs);
            by_vectors!(out.len(), block_sums(bias, w, x, nonzero, out));
        }
    }

    /// One block of [`forward`]: `out` (up to [`BLOCK`] outputs) from `bias` and the listed
    /// inputs, in `V` vectors.
    #[inline]
    #[target_feature(enable = "avx")]
    fn block_sums<const V: usize>(
        bias: &[f32],
        w: &[f32],
        x: &[f32],
        nonzero: &[u32],
        out: &mut [f32],
    ) {
        let mut acc = load_block::<V>(bias);
        accumulate(&mut acc, w, x, nonzero);
        let lanes: &[f32] = bytemuck::cast_slice(&acc);
        out.copy_from_slice(&lanes[..out.len()]);
    }

    /// One layer for a batch of rows (`a`: rows of `p.inputs`; their non-zero inputs listed
    /// chunk by chunk in `nonzero`, where `bounds` says, as [`list_nonzero`] writes it) into
    /// `out` (rows of `p.outputs`). For each block of outputs the inputs go by in chunks of
    /// [`CHUNK`]; each row's sums are kept in `acc` between chunks, so every row adds its
    /// products in increasing input order, as the single-row pass does.
    #[target_feature(enable = "avx")]
    pub(super) fn forward_batch(
        p: &Packed,
        a: &[f32],
        nonzero: &[u32],
        bounds: &[usize],
        acc: &mut Vec<f32>,
        out: &mut [f32],
    ) {
        let chunks = p.inputs.div_ceil(CHUNK);
        let rows = bounds.len() / (chunks + 1);
        let blocks = p.bias.chunks_exact(BLOCK);
        let weights = p.weights.chunks_exact(p.inputs * BLOCK);
        for (b, (bias, w)) in blocks.zip(weights).enumerate() {
            acc.clear();
            for _ in 0..rows {
                acc.extend_from_slice(bias);
            }
            let batch = BatchBlock {
                p,
                b,
                a,
                nonzero,
                bounds,
                chunks,
                w,
            };
            let start = b * BLOCK;
            let n = (p.outputs - start).min(BLOCK);
            by_vectors!(n, batch_block_sums(&batch, acc));
            for (r, sums) in acc.chunks_exact(BLOCK).enumerate() {
                let at = r * p.outputs + start;
                out[at..at + n].copy_from_slice(&sums[..n]);
            }
        }
    }

    /// What [`batch_block_sums`] reads for block `b` of layer `p`.
    struct BatchBlock<'a> {
        p: &'a Packed,
        b: usize,
        a: &'a [f32],
        nonzero: &'a [u32],
        bounds: &'a [usize],
        chunks: usize,
        w: &'a [f32],
    }

    /// Adds every row's products for block `k.b` to its sums in `acc` (rows of [`BLOCK`]),
    /// chunk by chunk, in `V` vectors.
    #[inline]
    #[target_feature(enable = "avx")]
    fn batch_block_sums<const V: usize>(k: &BatchBlock<'_>, acc: &mut [f32]) {
        let (p, chunks) = (k.p, k.chunks);
        let rows = k.bounds.len() / (chunks + 1);
        for c in 0..chunks {
            for r in 0..rows {
                let (from, to) = (
                    k.bounds[r * (chunks + 1) + c],
                    k.bounds[r * (chunks + 1) + c + 1],
                );
                let listed = within(&k.nonzero[from..to], p.spans[k.b], p.inputs);
                if listed.is_empty() {
                    continue;
                }
                let sums = &mut acc[r * BLOCK..r * BLOCK + 8 * V];
                let mut regs = load_block::<V>(sums);
                let x = &k.a[r * p.inputs..(r + 1) * p.inputs];
                accumulate(&mut regs, k.w, x, listed);
                sums.copy_from_slice(bytemuck::cast_slice(&regs));
            }
        }
    }
}
