//! Truncated real Fourier series of a periodic response and the alternating
//! frequency-time (AFT) transforms between coefficients and equally spaced time samples,
//! by real FFTs (`realfft`).
//!
//! A response of `n` components with `H` harmonics is
//! `x(theta) = c0 + sum_{k=1..H} (a_k cos(k theta) + b_k sin(k theta))`, `theta` the phase
//! `2 pi t / P` over the response period `P`. Its coefficients are stored in blocks of
//! `n`: block 0 is `c0`, block `2k - 1` is `a_k`, block `2k` is `b_k`.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// Index of the coefficient block of `cos(k theta)` (`k >= 1`).
pub(super) fn cosine_block(k: usize) -> usize {
    2 * k - 1
}

/// Index of the coefficient block of `sin(k theta)` (`k >= 1`).
pub(super) fn sine_block(k: usize) -> usize {
    2 * k
}

/// The number of equally spaced time samples of the AFT for `harmonics` harmonics: the
/// smallest power of two above `4 H`. Products of up to three series of degree `H` (cubic
/// terms) have degree `3 H`, whose aliases `N - 3 H > H` miss the retained harmonics, so
/// the Galerkin projection of a cubic right-hand side is exact; the Jacobian's entries
/// (degree `2 H`) are resolved up to the Nyquist index `N / 2 >= 2 H` that the projected
/// Jacobian needs.
pub(super) fn sample_count(harmonics: usize) -> usize {
    (4 * harmonics + 1).next_power_of_two().max(8)
}

/// The transforms of one series size, with their buffers.
pub(super) struct Aft {
    /// Components of the response.
    pub n: usize,
    /// Retained harmonics `H`.
    pub harmonics: usize,
    /// Time samples `N` per response period.
    pub samples: usize,
    forward: Arc<dyn RealToComplex<f64>>,
    inverse: Arc<dyn ComplexToReal<f64>>,
    time: Vec<f64>,
    spectrum: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Aft {
    /// The transforms of `n` components with `harmonics` harmonics on
    /// [`sample_count`] samples.
    pub fn new(n: usize, harmonics: usize) -> Self {
        let samples = sample_count(harmonics);
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(samples);
        let inverse = planner.plan_fft_inverse(samples);
        let scratch =
            vec![Complex::default(); forward.get_scratch_len().max(inverse.get_scratch_len())];
        Aft {
            n,
            harmonics,
            samples,
            time: forward.make_input_vec(),
            spectrum: forward.make_output_vec(),
            forward,
            inverse,
            scratch,
        }
    }

    /// Number of coefficients, `n (2 H + 1)`.
    pub fn coefficients(&self) -> usize {
        self.n * (2 * self.harmonics + 1)
    }

    /// The series `c` at every sample: component `i` at sample `j` into
    /// `out[j * n + i]`.
    pub fn synthesise(&mut self, c: &[f64], out: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            self.spectrum.fill(Complex::default());
            self.spectrum[0] = Complex::new(c[i], 0.0);
            for k in 1..=self.harmonics {
                let (a, b) = (c[cosine_block(k) * n + i], c[sine_block(k) * n + i]);
                self.spectrum[k] = Complex::new(0.5 * a, -0.5 * b);
            }
            // The Nyquist entry is zero (N / 2 > H), so the spectrum is a valid one.
            self.inverse
                .process_with_scratch(&mut self.spectrum, &mut self.time, &mut self.scratch)
                .expect("buffers of the planned length and a real-valued spectrum");
            for (j, x) in self.time.iter().enumerate() {
                out[j * n + i] = *x;
            }
        }
    }

    /// Transforms the samples `signal(j)`, `j = 0..N`: afterwards [`mean_cos_sin`]
    /// (Self::mean_cos_sin) reads the discrete means of the signal times `cos(m theta)`
    /// and `sin(m theta)`.
    pub fn transform(&mut self, signal: impl Fn(usize) -> f64) {
        for (j, s) in self.time.iter_mut().enumerate() {
            *s = signal(j);
        }
        self.forward
            .process_with_scratch(&mut self.time, &mut self.spectrum, &mut self.scratch)
            .expect("buffers of the planned length");
    }

    /// `((1/N) sum_j g_j cos(m theta_j), (1/N) sum_j g_j sin(m theta_j))` of the last
    /// [`transform`](Self::transform)ed signal `g`, for any integer `m` with `|m| <= N / 2`.
    pub fn mean_cos_sin(&self, m: isize) -> (f64, f64) {
        let z = self.spectrum[m.unsigned_abs()] / self.samples as f64;
        (z.re, if m < 0 { z.im } else { -z.im })
    }

    /// The coefficients of the last transformed signal as a series, component `i` of the
    /// blocks of `out` (the Galerkin projection onto the retained harmonics).
    pub fn project(&self, i: usize, out: &mut [f64]) {
        let n = self.n;
        out[i] = self.mean_cos_sin(0).0;
        for k in 1..=self.harmonics {
            let (c, s) = self.mean_cos_sin(k as isize);
            out[cosine_block(k) * n + i] = 2.0 * c;
            out[sine_block(k) * n + i] = 2.0 * s;
        }
    }
}

/// Component `i` of the series `c` (`n` components, `harmonics` harmonics) at the phase
/// `theta`, with its first and second derivatives in `theta`.
pub(super) fn value_at(c: &[f64], n: usize, harmonics: usize, i: usize, theta: f64) -> [f64; 3] {
    let mut value = [c[i], 0.0, 0.0];
    // cos(k theta), sin(k theta) by the angle-addition recurrence: one sin_cos a call.
    let (sin1, cos1) = theta.sin_cos();
    let (mut sin, mut cos) = (0.0, 1.0);
    for k in 1..=harmonics {
        let kf = k as f64;
        (sin, cos) = (sin * cos1 + cos * sin1, cos * cos1 - sin * sin1);
        let (a, b) = (c[cosine_block(k) * n + i], c[sine_block(k) * n + i]);
        value[0] += a * cos + b * sin;
        value[1] += kf * (b * cos - a * sin);
        value[2] -= kf * kf * (a * cos + b * sin);
    }
    value
}

/// The amplitude `sqrt(a_k^2 + b_k^2)` of harmonic `k >= 1` of component `i`.
pub(super) fn amplitude(c: &[f64], n: usize, k: usize, i: usize) -> f64 {
    c[cosine_block(k) * n + i].hypot(c[sine_block(k) * n + i])
}

/// The phase `atan2(b_k, a_k)` of harmonic `k >= 1` of component `i`: the harmonic is
/// `A cos(k theta - phase)`.
pub(super) fn phase(c: &[f64], n: usize, k: usize, i: usize) -> f64 {
    c[sine_block(k) * n + i].atan2(c[cosine_block(k) * n + i])
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    /// A series with every coefficient set, two components, three harmonics.
    fn series() -> (Vec<f64>, usize, usize) {
        let (n, h) = (2, 3);
        let c: Vec<f64> = (0..n * (2 * h + 1))
            .map(|k| 0.3 + (k as f64 * 0.7).sin())
            .collect();
        (c, n, h)
    }

    #[test]
    fn synthesis_matches_the_direct_sum() {
        let (c, n, h) = series();
        let mut aft = Aft::new(n, h);
        let mut x = vec![0.0; aft.samples * n];
        aft.synthesise(&c, &mut x);
        for j in 0..aft.samples {
            for i in 0..n {
                let theta = 2.0 * PI * j as f64 / aft.samples as f64;
                let direct = value_at(&c, n, h, i, theta)[0];
                assert!((x[j * n + i] - direct).abs() < 1e-14, "{j} {i}");
            }
        }
    }

    #[test]
    fn projection_inverts_synthesis() {
        let (c, n, h) = series();
        let mut aft = Aft::new(n, h);
        let mut x = vec![0.0; aft.samples * n];
        aft.synthesise(&c, &mut x);
        let mut back = vec![0.0; c.len()];
        for i in 0..n {
            aft.transform(|j| x[j * n + i]);
            aft.project(i, &mut back);
        }
        for (a, b) in c.iter().zip(&back) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    /// The cube of a series of degree H is projected exactly (no aliasing): against the
    /// closed form cos^3 = (3 cos + cos 3)/4 at the top harmonic.
    #[test]
    fn cubes_do_not_alias() {
        for h in 1..8 {
            let mut aft = Aft::new(1, h);
            let theta = |j: usize| 2.0 * PI * j as f64 / aft.samples as f64;
            let top = h as f64;
            let samples: Vec<f64> = (0..aft.samples)
                .map(|j| (top * theta(j)).cos().powi(3))
                .collect();
            aft.transform(|j| samples[j]);
            let mut out = vec![0.0; aft.coefficients()];
            aft.project(0, &mut out);
            for (k, v) in out.iter().enumerate() {
                let expected = if k == cosine_block(h) { 0.75 } else { 0.0 };
                assert!((v - expected).abs() < 1e-14, "H {h}, coefficient {k}: {v}");
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (c, n, h) = series();
        let (theta, d) = (0.4, 1e-5);
        for i in 0..n {
            let [_, d1, d2] = value_at(&c, n, h, i, theta);
            let plus = value_at(&c, n, h, i, theta + d);
            let minus = value_at(&c, n, h, i, theta - d);
            assert!((d1 - (plus[0] - minus[0]) / (2.0 * d)).abs() < 1e-8);
            assert!((d2 - (plus[1] - minus[1]) / (2.0 * d)).abs() < 1e-8);
        }
    }
}
