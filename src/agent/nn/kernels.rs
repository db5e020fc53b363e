//! The matrix kernels of the layers: a GEMM over `matrixmultiply`, and the matrix–vector product that
//! skips the inputs ReLU or a sparse encoding left at zero.

/// Output block width of [`sparse_affine`]: four 512-bit registers of accumulators.
const CHUNK: usize = 64;

/// Writes bit masks of the non-zero entries of `a` into `masks` (bit `k` of word `w`: entry `64·w + k`),
/// without a branch per entry: which entries are zero (which ReLUs fired) is unpredictable, and a
/// mispredicted branch per entry would cost more than the weight row it lets us skip.
pub(super) fn nonzero_masks(a: &[f32], masks: &mut Vec<u64>) {
    masks.clear();
    masks.extend(a.chunks(64).map(|c| c.iter().enumerate().fold(0u64, |m, (k, &v)| m | (((v != 0.0) as u64) << k))));
}

/// `out = bias + Σ a[j] · W[j, :]` over the non-zero `a[j]` marked in `masks`, for a row-major
/// `W[n_in × n_out]`: a matrix–vector product that skips zero inputs. Outputs go in blocks of CHUNK, so
/// that a block's accumulators stay in vector registers while the weight rows stream past.
#[inline(always)]
pub(super) fn sparse_affine(w: &[f32], bias: &[f32], a: &[f32], masks: &[u64], out: &mut [f32]) {
    let n_out = out.len();
    let mut o0 = 0;
    while o0 + CHUNK <= n_out {
        let mut acc: [f32; CHUNK] = bias[o0..o0 + CHUNK].try_into().expect("chunk");
        for_each_set_bit(masks, |j| {
            let v = a[j];
            let start = j * n_out + o0;
            let row: &[f32; CHUNK] = w[start..start + CHUNK].try_into().expect("chunk");
            for k in 0..CHUNK {
                acc[k] = v.mul_add(row[k], acc[k]);
            }
        });
        out[o0..o0 + CHUNK].copy_from_slice(&acc);
        o0 += CHUNK;
    }
    if o0 < n_out {
        let tail = &mut out[o0..];
        tail.copy_from_slice(&bias[o0..]);
        for_each_set_bit(masks, |j| {
            let v = a[j];
            for (o, &wv) in tail.iter_mut().zip(&w[j * n_out + o0..(j + 1) * n_out]) {
                *o = v.mul_add(wv, *o);
            }
        });
    }
}

/// Whether a network input is mostly zeros (one-hot encodings): then the first layer adds up the weight
/// rows of the non-zero inputs instead of multiplying dense matrices, several times less work.
pub(super) fn is_sparse(x: &[f32]) -> bool {
    4 * x.iter().filter(|&&v| v != 0.0).count() <= x.len()
}

/// Calls `f` with the index of every set bit of `words` (bit `k` of word `w` is index `64·w + k`).
#[inline(always)]
pub(super) fn for_each_set_bit(words: &[u64], mut f: impl FnMut(usize)) {
    for (w, &word) in words.iter().enumerate() {
        let mut m = word;
        while m != 0 {
            f(64 * w + m.trailing_zeros() as usize);
            m &= m - 1;
        }
    }
}

/// `c[m × n] = beta·c + a[m × k] · b[k × n]`, `a` and `b` with their (row, column) strides, `c` row-major.
#[allow(clippy::too_many_arguments)]
pub(super) fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    sa: (usize, usize),
    b: &[f32],
    sb: (usize, usize),
    beta: f32,
    c: &mut [f32],
) {
    assert!(a.len() > (m - 1) * sa.0 + (k - 1) * sa.1, "gemm: a too short");
    assert!(b.len() > (k - 1) * sb.0 + (n - 1) * sb.1, "gemm: b too short");
    assert!(c.len() >= m * n, "gemm: c too short");
    // SAFETY: the asserts above keep every index the kernel touches inside the three slices, and `c`
    // is borrowed mutably, so it aliases neither `a` nor `b`.
    unsafe {
        matrixmultiply::sgemm(
            m,
            k,
            n,
            1.0,
            a.as_ptr(),
            sa.0 as isize,
            sa.1 as isize,
            b.as_ptr(),
            sb.0 as isize,
            sb.1 as isize,
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}
