//! The hot loops of mkt-gmm, in a crate of their own so that they are always built at
//! `opt-level = 3` (Cargo.toml: `[profile.release.package.mkt-gmm-kernels]`), also when the
//! rest of the WebAssembly start module is built for size (scripts/build-wasm.sh builds every
//! other crate of it at `opt-level = "z"`, which would make these loops 2–3× slower: no
//! unrolling, and the iterator adapters and small helpers are not inlined).
//!
//! Each kernel is the inner loop of one step of the method, over plain slices; the caller in
//! `mkt-gmm` prepares the inputs and owns the mathematics' documentation:
//!
//! - [`em`]: the fused EM pass over one chunk of samples (E-step by forward substitution and
//!   log-sum-exp, M-step statistics about the current means) — `mkt_gmm::gmm::pass`;
//! - [`priors`]: the Eq. 10 objective F(z) of the target priors and its gradient —
//!   `mkt_gmm::transfer::priors`;
//! - [`gmr`]: the GMR activations β_k(t) and mean ξ̂(t) of a fitted model — `mkt_gmm::gmr`;
//! - [`mixture_mean`]: the GMR mean Σ_k β_k(t) (μ_k + slope_k (t − μ_t,k)) of the interactive
//!   transfer on its output grid — `mkt_gmm::transfer::interactive`;
//! - [`exp_inline`]: e^x, inlined, for the loops above.
//!
//! The generic kernels are instantiated here for every dimension the method uses (non-generic
//! entry points such as [`em::chunk_pass_2`], or a runtime dimension): code generic over the
//! dimension would otherwise be compiled in the calling crate, at its opt-level. For the same
//! reason the entry points carry no `#[inline]` (an inline function is compiled where it is
//! called); only [`exp_inline`], which is called from here, does.
#![warn(missing_docs, missing_debug_implementations, rust_2018_idioms)]

pub mod em;
pub mod gmr;
pub mod mixture_mean;
pub mod priors;

/// Bound on the relative error of [`exp_inline`] against `f64::exp` on [−708, 709] (a few ulp,
/// measured about 4e-16; the bound leaves room).
pub const EXP_MAX_RELATIVE_ERROR: f64 = 1e-15;

/// e^x by Cody–Waite range reduction x = n ln 2 + r, |r| ≤ ln 2 / 2, and the
/// degree-13 Taylor polynomial of e^r (truncation below 5e-18; Estrin's scheme), scaled by 2^n
/// built from the exponent bits. Branch-free and inlined, so the loops over components that
/// call it vectorise, unlike calls into libm. Below −708 it returns 0 (the true value is below
/// 3.3e-308), above 709 it returns e^709; NaN gives NaN.
#[inline(always)]
pub fn exp_inline(x: f64) -> f64 {
    // ln 2 split so that n · LN2_HI is exact for |n| < 2^11 (fdlibm's constants).
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    // Adding 1.5 · 2^52 rounds to an integer, which then sits in the low mantissa bits.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let xc = x.clamp(-708.0, 709.0);
    let t = xc * std::f64::consts::LOG2_E + SHIFT;
    let n = t - SHIFT;
    let r = (xc - n * LN2_HI) - n * LN2_LO;
    // Σ_{i ≤ 13} r^i / i! by Estrin's scheme (pairs, then powers r², r⁴, r⁸): a dependency
    // chain of 4 multiply-adds instead of Horner's 13. No mul_add: without a hardware FMA it
    // is a libm call.
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    let (r2, pair) = (r * r, |i: usize| C[i] + C[i + 1] * r);
    let r4 = r2 * r2;
    let low = (pair(0) + r2 * pair(2)) + r4 * (pair(4) + r2 * pair(6));
    let high = (pair(8) + r2 * pair(10)) + r4 * pair(12);
    let p = low + (r4 * r4) * high;
    // 2^n: n + 1023 in the exponent field (n ∈ [−1022, 1023] after the clamp).
    let scale = f64::from_bits((t.to_bits().wrapping_sub(SHIFT.to_bits()).wrapping_add(1023)) << 52);
    if x < -708.0 {
        0.0
    } else {
        p * scale
    }
}
