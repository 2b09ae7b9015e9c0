//! Digital PID algorithms (seed 001 §3.2).

use crate::{Real, Status};

/// How the integrator is kept from winding up while the output is limited.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AntiWindup<T> {
    /// No protection (the textbook algorithm).
    None,
    /// Conditional integration: the integral is not advanced when that would push a saturated output
    /// further into its limit.
    Clamping,
    /// Back-calculation with tracking time constant `Tt` (s): the integral is corrected by
    /// `(theta/Tt) (u_sat - u)` (Åström & Hägglund, *Advanced PID Control*, §3.5).
    BackCalculation(T),
}

/// Automatic or manual operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The controller computes the output.
    Auto,
    /// The output follows the manual value; the controller tracks it for a bumpless return to automatic.
    Manual,
}

/// Parameters of a digital PID with gain `K`, integral time `Ti`, derivative time `Td` (standard form,
/// seed 001 eq. 1) at sample time `theta`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidConfig<T> {
    /// Proportional gain `K`.
    pub k: T,
    /// Integral time `Ti` (s); `None` for no integral action.
    pub ti: Option<T>,
    /// Derivative time `Td` (s).
    pub td: T,
    /// Sample time `theta` (s).
    pub theta: T,
    /// Derivative filter: the D term is low-passed with time constant `Td/N` (`None`: the pure backward
    /// difference of eq. 24).
    pub n: Option<T>,
    /// Set-point weight on P (`b`, 1 for the textbook PID).
    pub b: T,
    /// Set-point weight on D (`c`, 1 for the textbook PID, 0 for PI-D).
    pub c: T,
    /// Output limits `(lo, hi)`.
    pub limits: (T, T),
    /// Anti-windup (position algorithm; the velocity algorithm is free of windup by construction).
    pub anti_windup: AntiWindup<T>,
}

impl<T: Real> PidConfig<T> {
    /// A textbook PID (`b = c = 1`, no filter, no limits, no anti-windup).
    pub fn new(k: T, ti: Option<T>, td: T, theta: T) -> Self {
        PidConfig {
            k,
            ti,
            td,
            theta,
            n: None,
            b: T::ONE,
            c: T::ONE,
            limits: (T::from_f64(-1e300_f64.min(f64::MAX)), T::from_f64(1e300)),
            anti_windup: AntiWindup::None,
        }
    }
}

/// The total (position) algorithm, seed 001 eq. (25):
/// `u[k] = K { e_p[k] + (theta/Ti) sum_{i<=k} (e[i-1] + e[i])/2 + (Td/theta)(e_d[k] - e_d[k-1]) }`,
/// `e = r - y`, `e_p = b r - y`, `e_d = c r - y`, the result limited; started at rest (`e[-1] = 0`).
#[derive(Clone, Debug)]
pub struct PositionPid<T> {
    cfg: PidConfig<T>,
    integral: T,
    e_prev: T,
    ed_prev: T,
    d_state: T,
    u_prev: T,
    mode: Mode,
}

impl<T: Real> PositionPid<T> {
    /// A controller at rest.
    pub fn new(cfg: PidConfig<T>) -> Self {
        PositionPid {
            cfg,
            integral: T::ZERO,
            e_prev: T::ZERO,
            ed_prev: T::ZERO,
            d_state: T::ZERO,
            u_prev: T::ZERO,
            mode: Mode::Auto,
        }
    }

    /// Starts as if the loop had been running with output `u` and errors `e = r - y` (no derivative or
    /// proportional kick at start-up).
    pub fn preset(&mut self, u: T, r: T, y: T) {
        let c = &self.cfg;
        self.e_prev = r - y;
        self.ed_prev = c.c * r - y;
        self.integral = u - c.k * (c.b * r - y);
        self.u_prev = u;
    }

    /// Switches mode; on the return to automatic the integral is set so that the output continues from the
    /// manual value (bumpless transfer).
    pub fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
    }

    /// The last output.
    pub fn output(&self) -> T {
        self.u_prev
    }

    /// One sample: reference `r`, measurement `y`, and the manual value used in [`Mode::Manual`].
    pub fn update(&mut self, r: T, y: T, manual: T) -> (T, Status) {
        let mut st = Status::default();
        if !(r.is_finite() && y.is_finite() && manual.is_finite()) {
            st.bad_input = true;
            return (self.u_prev, st);
        }
        let c = &self.cfg;
        let e = r - y;
        let ep = c.b * r - y;
        let ed = c.c * r - y;
        // From rest: e[-1] = 0 (the controller is the LTI system K[1 + (theta/(2Ti))(z+1)/(z-1) +
        // (Td/theta)(z-1)/z] started at rest; seed 001 eq. (25) starts its trapezoid sum at i = 1, which
        // differs by the constant K theta e[0]/(2 Ti)). Use `preset` to start from a running plant.
        // Derivative: backward difference, optionally filtered (Td/N time constant, backward Euler).
        let raw_d = c.k * c.td / c.theta * (ed - self.ed_prev);
        let d = match c.n {
            None => raw_d,
            Some(n) => {
                let tf = c.td / n;
                let a = tf / (tf + c.theta);
                self.d_state = a * self.d_state + (T::ONE - a) * raw_d;
                self.d_state
            }
        };
        let i_step = match c.ti {
            Some(ti) => c.k * c.theta / ti * (self.e_prev + e) / T::from_f64(2.0),
            None => T::ZERO,
        };
        let p = c.k * ep;
        let (lo, hi) = c.limits;
        let u = match self.mode {
            Mode::Manual => {
                // Track: the integral makes p + i + d equal the manual output.
                self.integral = manual - p - d;
                manual.clamp_to(lo, hi)
            }
            Mode::Auto => {
                let trial = p + self.integral + i_step + d;
                let sat = trial.clamp_to(lo, hi);
                match c.anti_windup {
                    AntiWindup::None => self.integral = self.integral + i_step,
                    AntiWindup::Clamping => {
                        let pushing =
                            (trial > hi && i_step > T::ZERO) || (trial < lo && i_step < T::ZERO);
                        if !pushing {
                            self.integral = self.integral + i_step;
                        }
                    }
                    AntiWindup::BackCalculation(tt) => {
                        self.integral = self.integral + i_step + c.theta / tt * (sat - trial);
                    }
                }
                sat
            }
        };
        st.saturated = u <= lo || u >= hi;
        self.e_prev = e;
        self.ed_prev = ed;
        self.u_prev = u;
        (u, st)
    }
}

/// The velocity algorithm, seed 001 eqs. (26)–(33): `u[k] = sat(u[k-1] + d[k])` with
/// `d[k] = K_P (y[k-1] - y[k]) + K_I (r[k] - y[k]) + K_D (2 y[k-1] - y[k-2] - y[k])`,
/// `K_P = K - K_I/2`, `K_I = K theta/Ti`, `K_D = K Td/theta`. The reference enters through the integral
/// term only (no set-point kick), and a limited output cannot wind up.
#[derive(Clone, Debug)]
pub struct VelocityPid<T> {
    kp: T,
    ki: T,
    kd: T,
    limits: (T, T),
    y1: T,
    y2: T,
    u_prev: T,
    samples: u8,
    mode: Mode,
}

impl<T: Real> VelocityPid<T> {
    /// From the standard-form parameters (integral action is required: the reference enters through it).
    pub fn new(cfg: &PidConfig<T>) -> Option<Self> {
        let ti = cfg.ti?;
        let ki = cfg.k * cfg.theta / ti;
        Some(VelocityPid {
            kp: cfg.k - ki / T::from_f64(2.0),
            ki,
            kd: cfg.k * cfg.td / cfg.theta,
            limits: cfg.limits,
            y1: T::ZERO,
            y2: T::ZERO,
            u_prev: T::ZERO,
            samples: 0,
            mode: Mode::Auto,
        })
    }

    /// The digital gains `(K_P, K_I, K_D)` of eqs. (30)–(32).
    pub fn gains(&self) -> (T, T, T) {
        (self.kp, self.ki, self.kd)
    }

    /// Switches mode (bumpless by construction: the increment starts from the held output).
    pub fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
    }

    /// Starts from a given output and past measurements (e.g. after a restart).
    pub fn preset(&mut self, u: T, y: T) {
        self.u_prev = u;
        self.y1 = y;
        self.y2 = y;
        self.samples = 2;
    }

    /// One sample.
    pub fn update(&mut self, r: T, y: T, manual: T) -> (T, Status) {
        let mut st = Status::default();
        if !(r.is_finite() && y.is_finite() && manual.is_finite()) {
            st.bad_input = true;
            return (self.u_prev, st);
        }
        if self.samples == 0 {
            self.y1 = y;
            self.y2 = y;
        } else if self.samples == 1 {
            self.y2 = self.y1;
        }
        let (lo, hi) = self.limits;
        let u = match self.mode {
            Mode::Manual => manual.clamp_to(lo, hi),
            Mode::Auto => {
                let d = self.kp * (self.y1 - y)
                    + self.ki * (r - y)
                    + self.kd * (T::from_f64(2.0) * self.y1 - self.y2 - y);
                (self.u_prev + d).clamp_to(lo, hi)
            }
        };
        st.saturated = u <= lo || u >= hi;
        self.y2 = self.y1;
        self.y1 = y;
        self.u_prev = u;
        if self.samples < 2 {
            self.samples += 1;
        }
        (u, st)
    }
}
