//! Linear discrete controllers with fixed sizes.

use crate::{Real, Status};

/// `x[k+1] = A x[k] + B e[k]`, `u[k] = C x[k] + D e[k]` for `N` states, scalar in and out.
#[derive(Clone, Debug)]
pub struct StateSpaceController<T, const N: usize> {
    a: [[T; N]; N],
    b: [T; N],
    c: [T; N],
    d: T,
    x: [T; N],
    u_prev: T,
}

impl<T: Real, const N: usize> StateSpaceController<T, N> {
    /// From its matrices, at rest.
    pub fn new(a: [[T; N]; N], b: [T; N], c: [T; N], d: T) -> Self {
        StateSpaceController {
            a,
            b,
            c,
            d,
            x: [T::ZERO; N],
            u_prev: T::ZERO,
        }
    }

    /// One sample of the error signal `e`.
    pub fn update(&mut self, e: T) -> (T, Status) {
        if !e.is_finite() {
            return (
                self.u_prev,
                Status {
                    bad_input: true,
                    saturated: false,
                },
            );
        }
        let mut u = self.d * e;
        for i in 0..N {
            u = u + self.c[i] * self.x[i];
        }
        let mut next = [T::ZERO; N];
        for (i, ni) in next.iter_mut().enumerate() {
            let mut acc = self.b[i] * e;
            for j in 0..N {
                acc = acc + self.a[i][j] * self.x[j];
            }
            *ni = acc;
        }
        self.x = next;
        self.u_prev = u;
        (u, Status::default())
    }
}

/// A second-order section `(b0 + b1 z^-1 + b2 z^-2)/(1 + a1 z^-1 + a2 z^-2)`, direct form II transposed.
#[derive(Clone, Copy, Debug)]
pub struct Biquad<T> {
    b: [T; 3],
    a: [T; 2],
    s: [T; 2],
    y_prev: T,
}

impl<T: Real> Biquad<T> {
    /// From its coefficients (`a0 = 1`).
    pub fn new(b: [T; 3], a: [T; 2]) -> Self {
        Biquad {
            b,
            a,
            s: [T::ZERO; 2],
            y_prev: T::ZERO,
        }
    }

    /// One sample.
    pub fn update(&mut self, x: T) -> (T, Status) {
        if !x.is_finite() {
            return (
                self.y_prev,
                Status {
                    bad_input: true,
                    saturated: false,
                },
            );
        }
        let y = self.b[0] * x + self.s[0];
        self.s[0] = self.b[1] * x - self.a[0] * y + self.s[1];
        self.s[1] = self.b[2] * x - self.a[1] * y;
        self.y_prev = y;
        (y, Status::default())
    }
}

/// A discrete Smith predictor around a controller `C` for a plant model `G_m z^-L` (`L` whole samples,
/// `L <= M`): the controller sees `e = r - y - (y_m - y_m z^-L)`, i.e. the measured output corrected by the
/// model's undelayed minus delayed output (seed 002 Fig. 5). The model is a biquad; the delay line a ring
/// buffer of `M` samples.
#[derive(Clone, Debug)]
pub struct SmithPredictor<T, const M: usize> {
    model: Biquad<T>,
    delay: usize,
    ring: [T; M],
    head: usize,
    u_prev: T,
}

impl<T: Real, const M: usize> SmithPredictor<T, M> {
    /// A predictor with plant model `model` and a delay of `delay` samples (clamped to `M`).
    pub fn new(model: Biquad<T>, delay: usize) -> Self {
        SmithPredictor {
            model,
            delay: if delay > M { M } else { delay },
            ring: [T::ZERO; M],
            head: 0,
            u_prev: T::ZERO,
        }
    }

    /// The corrected feedback signal for this sample, given the controller output of the last sample `u`
    /// and the measurement `y`: `y + y_m[k] - y_m[k - L]`.
    pub fn feedback(&mut self, u: T, y: T) -> (T, Status) {
        if !(u.is_finite() && y.is_finite()) {
            return (
                self.u_prev,
                Status {
                    bad_input: true,
                    saturated: false,
                },
            );
        }
        let (ym, _) = self.model.update(u);
        let delayed = if self.delay == 0 || M == 0 {
            ym
        } else {
            // ring[head] holds y_m from `delay` samples ago once the buffer has filled.
            let idx = (self.head + M - self.delay) % M;
            let old = self.ring[idx];
            self.ring[self.head] = ym;
            self.head = (self.head + 1) % M;
            old
        };
        let f = y + ym - delayed;
        self.u_prev = f;
        (f, Status::default())
    }
}
