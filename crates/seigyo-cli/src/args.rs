//! The command line: every subcommand and option (clap derive). A closed set of values is a `ValueEnum`, so
//! clap refuses anything else (exit 2) and lists the choices in `--help`; `tune RULE` is one subcommand per
//! rule, each with only the options its rule reads.

use clap::{Args, Parser, Subcommand};

mod tune;
mod values;

pub use tune::*;
pub use values::*;

#[derive(Parser, Debug)]
#[command(name = "seigyo", version, about = "Control-system analysis for plants with exact dead time", long_about = None)]
pub struct Cli {
    /// Print exactly one JSON object on stdout.
    #[arg(long, global = true)]
    pub json: bool,
    /// Stop the computation if it runs longer than SECONDS (exit 1, kind "cancelled")
    #[arg(long, global = true, value_name = "SECONDS")]
    pub time_limit: Option<f64>,
    #[command(subcommand)]
    pub cmd: Cmd,
}

#[derive(Args, Debug, Clone)]
pub struct Range {
    /// Lowest frequency (rad/s, or Hz with --hz).
    #[arg(long, allow_hyphen_values = true)]
    pub w_min: Option<f64>,
    /// Highest frequency (rad/s, or Hz with --hz).
    #[arg(long, allow_hyphen_values = true)]
    pub w_max: Option<f64>,
    /// Number of log-spaced points (default: an automatic grid that resolves resonances and delays).
    #[arg(long)]
    pub points: Option<usize>,
    /// Frequencies in Hz: the range options are read in Hz and the output adds `f_hz`.
    #[arg(long)]
    pub hz: bool,
}

/// A model for the state-space commands: an expression (in s, or in z with --ts) or `--a --b --c [--d]`.
#[derive(Args, Debug, Clone)]
pub struct SsModel {
    /// A rational model expression, e.g. "(s+3)/(s^2+3*s+2)" (in z with --ts); or give --a --b --c.
    #[arg(allow_hyphen_values = true)]
    pub expr: Option<String>,
    /// State-space input: A in MATLAB syntax, "0 1; -2 -3".
    #[arg(long, allow_hyphen_values = true)]
    pub a: Option<String>,
    /// State-space input: B.
    #[arg(long, allow_hyphen_values = true)]
    pub b: Option<String>,
    /// State-space input: C.
    #[arg(long, allow_hyphen_values = true)]
    pub c: Option<String>,
    /// State-space input: D (default zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub d: Option<String>,
    /// Sample time (s): the model is discrete-time.
    #[arg(long, allow_hyphen_values = true)]
    pub ts: Option<f64>,
}

// parsed once per process: the size of the largest variant (tune's options) costs nothing
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
pub enum Cmd {
    /// Poles, zeros, DC gain and delays of a model.
    Model {
        /// A model expression, e.g. "exp(-0.1*s)/(0.1*s+1)".
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Sample time (s): EXPR is then a discrete-time model in z.
        #[arg(long, allow_hyphen_values = true)]
        ts: Option<f64>,
    },
    /// Bode data: magnitude (ratio, dB) and unwrapped phase (degrees).
    Bode {
        /// A model expression.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        #[command(flatten)]
        range: Range,
        /// Sample time (s): EXPR is then a discrete-time model in z.
        #[arg(long, allow_hyphen_values = true)]
        ts: Option<f64>,
    },
    /// Nyquist data `L(jw)` and the closed-loop stability verdict.
    Nyquist {
        /// A loop expression.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        #[command(flatten)]
        range: Range,
    },
    /// Gain, phase and delay margins of a loop under unity negative feedback (MATLAB `allmargin`), of a
    /// model or an FRD file.
    ///
    /// An FRD file (FILE.json, as `ident frd -o` writes it) is read as measured data: the margins are
    /// interpolated between its lines and its closed-loop stability is unknown unless declared.
    Margin {
        /// A loop expression L(s), or an FRD file: an argument ending in .json is read as one.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Sample time (s): EXPR is then a discrete-time model in z.
        #[arg(long, allow_hyphen_values = true)]
        ts: Option<f64>,
        /// A controller C: the margins are those of the loop C*EXPR (for an FRD, C(jw) times the data
        /// at the measured lines).
        #[arg(long, allow_hyphen_values = true)]
        controller: Option<String>,
        /// FRD only: declare the open loop stable (no right-half-plane poles), so that the Nyquist count
        /// of the data gives a closed-loop verdict; without it an FRD loop's stability is unknown.
        #[arg(long)]
        open_loop_stable: bool,
    },
    /// Sensitivity S = 1/(1+L), complementary sensitivity T = L/(1+L), their peaks Ms, Mt.
    Sensitivity {
        /// A loop expression L(s).
        #[arg(allow_hyphen_values = true)]
        expr: String,
        #[command(flatten)]
        range: Range,
    },
    /// The Routh–Hurwitz table of a polynomial ("1 2 3 4", "[1,2,3,4]" or "s^3+2*s^2+3*s+4").
    Routh {
        /// A polynomial: coefficients in descending powers, or an expression in s.
        #[arg(allow_hyphen_values = true)]
        poly: String,
    },
    /// Unit step response with the exact delays, and its metrics (stepinfo).
    Step {
        /// A model expression (for a closed loop, write feedback(...)).
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Horizon (s); default: chosen from the dynamics and reported.
        #[arg(long, allow_hyphen_values = true)]
        t_final: Option<f64>,
        /// Number of output samples.
        #[arg(long, default_value_t = 1000)]
        points: usize,
        /// Settling band as a fraction (0.05 is the seeds' 5 % settling time).
        #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
        settling_band: f64,
        /// Rise-time thresholds LO,HI as fractions.
        #[arg(long, default_value = "0.1,0.9", allow_hyphen_values = true)]
        rise: String,
        /// A controller C: EXPR is then the plant G of the loop u = C (r - y), and the output adds u(t).
        /// The actuator flags (applied in the order rate limit, saturation, dead zone, backlash,
        /// quantizer) and a digital PID (--ts) are simulated with the exact delays.
        #[arg(long, allow_hyphen_values = true)]
        controller: Option<String>,
        /// With --controller: the response to a unit step disturbance at the plant input instead of r.
        #[arg(long)]
        disturbance: bool,
        /// Sample time (s): EXPR is then a discrete-time model in z (samples t = k Ts); with --controller,
        /// C is a PID (continuous form) run as a digital controller at Ts (see --algorithm).
        #[arg(long, allow_hyphen_values = true)]
        ts: Option<f64>,
        /// With --ts and --controller: the digital PID's algorithm (default position).
        #[arg(long)]
        algorithm: Option<Algorithm>,
        /// With --controller: actuator limits LO,HI (LO < HI) on the control signal.
        #[arg(long, allow_hyphen_values = true, value_name = "LO,HI")]
        saturation: Option<String>,
        /// With --controller: a dead zone LO,HI (LO < HI), or one width W > 0 for the zone [-W/2, W/2].
        #[arg(long, allow_hyphen_values = true, value_name = "LO,HI|W")]
        dead_zone: Option<String>,
        /// With --controller: the largest rate of change of the control signal (per s, both ways; > 0).
        #[arg(long, allow_hyphen_values = true, value_name = "R")]
        rate_limit: Option<f64>,
        /// With --controller: backlash (play) of this total width (> 0) between controller and plant.
        #[arg(long, allow_hyphen_values = true, value_name = "W")]
        backlash: Option<f64>,
        /// With --controller: quantization of the plant input in steps of Q (> 0).
        #[arg(long, allow_hyphen_values = true, value_name = "Q")]
        quantizer: Option<f64>,
    },
    /// Impulse response with the exact delays (a strictly proper model).
    Impulse {
        /// A model expression.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Horizon (s); default: chosen from the dynamics.
        #[arg(long, allow_hyphen_values = true)]
        t_final: Option<f64>,
        /// Number of output samples.
        #[arg(long, default_value_t = 1000)]
        points: usize,
    },
    /// Response to an input read from a CSV file with columns t,u (linear between samples).
    Lsim {
        /// A model expression.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// The CSV file: a header line `t,u` (optional), then rows of two numbers with increasing t.
        #[arg(long)]
        input: std::path::PathBuf,
    },
    /// Padé approximant of exp(-T s) (`--delay T --num M --den N`), or a model with every delay replaced
    /// (`EXPR --order N [--num M]`).
    Pade {
        /// A model whose delays are replaced.
        #[arg(allow_hyphen_values = true)]
        expr: Option<String>,
        /// The delay T (s), for the approximant alone.
        #[arg(long, allow_hyphen_values = true)]
        delay: Option<f64>,
        /// Numerator order M.
        #[arg(long)]
        num: Option<usize>,
        /// Denominator order N.
        #[arg(long)]
        den: Option<usize>,
        /// Order N = M for a model (the same for every delay).
        #[arg(long)]
        order: Option<usize>,
    },
    /// Discretize a model: c2d EXPR --ts T --method zoh|foh|impulse|forward|backward|tustin|prewarp|matched.
    C2d {
        /// A continuous model (rational apart from one input/output delay); or give --a --b --c --d.
        #[arg(allow_hyphen_values = true)]
        expr: Option<String>,
        /// State-space input: A as "[a11 a12; a21 a22]".
        #[arg(long, allow_hyphen_values = true)]
        a: Option<String>,
        /// State-space input: B.
        #[arg(long, allow_hyphen_values = true)]
        b: Option<String>,
        /// State-space input: C.
        #[arg(long, allow_hyphen_values = true)]
        c: Option<String>,
        /// State-space input: D (default zeros).
        #[arg(long, allow_hyphen_values = true)]
        d: Option<String>,
        /// State-space Tustin/Euler scaling of B and C.
        #[arg(long, default_value = "scaled-b")]
        scaling: Scaling,
        /// Sample time (s).
        #[arg(long, allow_hyphen_values = true)]
        ts: f64,
        /// The method.
        #[arg(long, default_value = "zoh")]
        method: DiscMethod,
        /// Prewarp frequency (rad/s) for --method prewarp.
        #[arg(long, allow_hyphen_values = true)]
        prewarp_rad_s: Option<f64>,
        /// A fractional delay under methods other than zoh.
        #[arg(long, default_value = "thiran")]
        fractional: Fractional,
    },
    /// Continuous model of a discrete one: d2c EXPR_IN_Z --ts T --method (any c2d method).
    D2c {
        /// A discrete-time transfer function in z, e.g. "(0.1*z + 0.1)/(z - 0.8)".
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Sample time (s).
        #[arg(long, allow_hyphen_values = true)]
        ts: f64,
        /// The method.
        #[arg(long, default_value = "tustin")]
        method: DiscMethod,
        /// Prewarp frequency (rad/s) for --method prewarp.
        #[arg(long, allow_hyphen_values = true)]
        prewarp_rad_s: Option<f64>,
    },
    /// A ready Rust snippet for `seigyo-runtime` and a JSON coefficient file: a PID from its gains
    /// (`--pid K,Ti,Td --ts T`) or a controller transfer function (`EXPR --ts T`, continuous in s and
    /// discretized with --method, or already discrete with --discrete).
    Export {
        /// A controller transfer function (in s, or in z with --discrete).
        #[arg(allow_hyphen_values = true)]
        expr: Option<String>,
        /// PID gains K,Ti,Td (standard form; Ti = inf for no integral action).
        #[arg(long, allow_hyphen_values = true)]
        pid: Option<String>,
        /// Sample time (s).
        #[arg(long, allow_hyphen_values = true)]
        ts: f64,
        /// Discretization of a continuous EXPR.
        #[arg(long, default_value = "tustin")]
        method: DiscMethod,
        /// Prewarp frequency (rad/s) for --method prewarp.
        #[arg(long, allow_hyphen_values = true)]
        prewarp_rad_s: Option<f64>,
        /// EXPR is already a discrete transfer function in z.
        #[arg(long)]
        discrete: bool,
        /// PID algorithm.
        #[arg(long, default_value = "position")]
        algorithm: Algorithm,
        /// Output limits LO,HI for the PID.
        #[arg(long, allow_hyphen_values = true)]
        limits: Option<String>,
        /// Scalar type of the snippet.
        #[arg(long, default_value = "f32")]
        scalar: Scalar,
        /// Write `controller.rs` and `controller.json` into this directory (else print the snippet).
        #[arg(short = 'o', long)]
        out: Option<std::path::PathBuf>,
    },
    /// Analyse a given PID around a plant: margins, reference and disturbance steps, roots, every form.
    Pid {
        /// The plant.
        #[arg(long, allow_hyphen_values = true)]
        plant: String,
        /// Proportional gain (parallel form), or K of the standard form with --ti/--td.
        #[arg(long, allow_hyphen_values = true)]
        kp: f64,
        /// Integral gain (parallel form).
        #[arg(long, allow_hyphen_values = true)]
        ki: Option<f64>,
        /// Derivative gain (parallel form).
        #[arg(long, allow_hyphen_values = true)]
        kd: Option<f64>,
        /// Derivative filter time constant (parallel form).
        #[arg(long, allow_hyphen_values = true)]
        tf: Option<f64>,
        /// Integral time (standard form).
        #[arg(long, allow_hyphen_values = true)]
        ti: Option<f64>,
        /// Derivative time (standard form).
        #[arg(long, allow_hyphen_values = true)]
        td: Option<f64>,
        /// Derivative filter divisor N (standard form).
        #[arg(long, allow_hyphen_values = true)]
        n: Option<f64>,
        /// The structure (2dof with --b, --c).
        #[arg(value_parser = crate::args::values::core_names::<StructureArg>(), long, default_value = "pid")]
        structure: StructureArg,
        /// Set-point weight on P (2dof).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        b: f64,
        /// Set-point weight on D (2dof).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        c: f64,
        /// Settling band of the step metrics.
        #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
        settling_band: f64,
    },
    /// Tune a PID: zn-ultimate, zn-step, takahashi, cohen-coon, chr, imc, simc, amigo, kitamori, optimal,
    /// spec, loopshape, pole-placement.
    #[command(subcommand_value_name = "RULE", subcommand_help_heading = "Rules")]
    Tune {
        #[command(subcommand)]
        rule: TuneCmd,
    },
    /// Continuous Lyapunov equation `A X + X A^T + Q = 0` (MATLAB `lyap(A, Q)`); with `--discrete`,
    /// `A X A^T - X + Q = 0` (MATLAB `dlyap(A, Q)`). Matrices in MATLAB syntax, e.g. "0 1; -2 -3".
    Lyap {
        /// A (n x n).
        #[arg(long, allow_hyphen_values = true)]
        a: String,
        /// Q (n x n).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// The discrete (Stein) equation instead.
        #[arg(long)]
        discrete: bool,
    },
    /// Sylvester equation `A X + X B = C` (MATLAB `sylvester(A, B, C)`).
    Sylvester {
        /// A (n x n).
        #[arg(long, allow_hyphen_values = true)]
        a: String,
        /// B (m x m).
        #[arg(long, allow_hyphen_values = true)]
        b: String,
        /// C (n x m).
        #[arg(long, allow_hyphen_values = true)]
        c: String,
    },
    /// Continuous algebraic Riccati equation `A^T X + X A - X B R^-1 B^T X + Q = 0`: the stabilizing
    /// solution X, the gain `K = R^-1 B^T X` and the poles of `A - B K` (MATLAB `care`/`icare`).
    Care {
        /// A (n x n).
        #[arg(long, allow_hyphen_values = true)]
        a: String,
        /// B (n x m).
        #[arg(long, allow_hyphen_values = true)]
        b: String,
        /// Q (n x n, symmetric).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// R (m x m, symmetric positive definite; default identity).
        #[arg(long, allow_hyphen_values = true)]
        r: Option<String>,
    },
    /// Discrete algebraic Riccati equation `A^T X A - X - A^T X B (R + B^T X B)^-1 B^T X A + Q = 0`: the
    /// stabilizing solution X, `K = (R + B^T X B)^-1 B^T X A` and the poles of `A - B K` (MATLAB `dare`).
    Dare {
        /// A (n x n).
        #[arg(long, allow_hyphen_values = true)]
        a: String,
        /// B (n x m).
        #[arg(long, allow_hyphen_values = true)]
        b: String,
        /// Q (n x n, symmetric).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// R (m x m, symmetric, invertible; default identity).
        #[arg(long, allow_hyphen_values = true)]
        r: Option<String>,
    },
    /// Linear-quadratic regulator `u = -K x` minimizing `int x'Qx + u'Ru + 2x'Nu` (MATLAB/python-control
    /// `lqr`; with --ts, `dlqr` of the discrete plant).
    Lqr {
        /// A (n x n).
        #[arg(long, allow_hyphen_values = true)]
        a: String,
        /// B (n x m).
        #[arg(long, allow_hyphen_values = true)]
        b: String,
        /// Q (n x n, symmetric).
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// R (m x m, symmetric positive definite; default identity).
        #[arg(long, allow_hyphen_values = true)]
        r: Option<String>,
        /// The cross weight N (n x m).
        #[arg(long, allow_hyphen_values = true)]
        n: Option<String>,
        /// Sample time (s): A, B are then a discrete-time plant.
        #[arg(long, allow_hyphen_values = true)]
        ts: Option<f64>,
    },
    /// System norm of a stable model: `--type hinf` (peak gain, the largest singular value over
    /// frequency, with its frequency) or `--type h2`.
    Norm {
        #[command(flatten)]
        model: SsModel,
        /// Which norm.
        #[arg(long = "type", default_value = "hinf")]
        kind: NormKind,
    },
    /// Balanced model reduction of a stable model to --order states: Hankel singular values, the reduced
    /// model and the error bound `2 sum of the discarded Hankel singular values` (MATLAB `balred`).
    Balred {
        #[command(flatten)]
        model: SsModel,
        /// The order of the reduced model.
        #[arg(long)]
        order: usize,
        /// Truncation, or singular-perturbation approximation (keeps the DC gain).
        #[arg(long, default_value = "truncate")]
        method: BalredArg,
    },
    /// H∞ synthesis from a design file: a generalized plant's matrices (`[plant] a b c d nmeas ncon`) or a
    /// mixed-sensitivity problem (`[mixsyn] g w1 w2 w3`); γ, the central controller, the closed loop's
    /// norm recomputed and its stability (docs/design-files.md, "Robust-control files").
    Hinfsyn {
        /// The design file (TOML, at most 4 MiB).
        file: std::path::PathBuf,
        /// Also write results.json and the singular-value figure into this directory.
        #[arg(short = 'o', long = "out")]
        out: Option<std::path::PathBuf>,
    },
    /// PID+Q design from a design file (seed 001 §6–§8): the PID (given or from LQ), the free parameter Q
    /// by H∞ synthesis (nominal performance recovery, eq. 92, or model matching, eq. 88), the assembled
    /// controller, its balanced reduction with the loop checked, and Tustin (docs/design-files.md).
    Pidq {
        /// The design file (TOML, at most 4 MiB).
        file: std::path::PathBuf,
        /// Also write results.json and the figures (controller gains, σ̄ against γ) into this directory.
        #[arg(short = 'o', long = "out")]
        out: Option<std::path::PathBuf>,
    },
    /// Sweep a design over a parameter: `sweep pole-placement --plant EXPR --from-hz A --to-hz B`.
    Sweep {
        /// What to sweep.
        what: SweepWhat,
        /// The plant.
        #[arg(long, allow_hyphen_values = true)]
        plant: String,
        /// The closed-loop pole pattern.
        #[arg(value_parser = crate::args::values::core_names::<PlacementArg>(), long, default_value = "multiple")]
        placement: PlacementArg,
        /// Lowest pole frequency (Hz).
        #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
        from_hz: f64,
        /// Highest pole frequency (Hz).
        #[arg(long, default_value_t = 200.0, allow_hyphen_values = true)]
        to_hz: f64,
        /// Step (Hz).
        #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
        step_hz: f64,
        /// Also the limits for each delay LO:HI:STEP (s) replacing the plant's (seed 000 Fig. 8).
        #[arg(long)]
        delays: Option<String>,
        /// A second-order low-pass (Hz) in series with each design for its stability verdict.
        #[arg(long, allow_hyphen_values = true)]
        filter_hz: Option<f64>,
    },
    /// Smith predictor or IMC around a plant: loops with the exact delay and robustness to a delay mismatch.
    Smith {
        /// The plant (rational times one delay).
        #[arg(long, allow_hyphen_values = true)]
        plant: String,
        /// The primary controller Gc (rational), designed for the delay-free model.
        #[arg(long, allow_hyphen_values = true)]
        controller: Option<String>,
        /// IMC instead of --controller: the filter time constant lambda (s) of Q = Gm^-1/(lambda s + 1)^r.
        #[arg(long, allow_hyphen_values = true)]
        imc_lambda: Option<f64>,
        /// The model (rational times one delay); default the plant.
        #[arg(long, allow_hyphen_values = true)]
        model: Option<String>,
        /// A filter H (rational) in the measurement path (seed 002 Fig. 7), e.g. "0.8/(0.5*s+1)".
        #[arg(long, allow_hyphen_values = true)]
        filter: Option<String>,
        /// Settling band of the step metrics.
        #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
        settling_band: f64,
    },
    /// Coefficient diagram method: `cdm analyze POLY`, `cdm design --ap .. --bp .. --ac-deg N --bc-deg M`.
    Cdm {
        #[command(subcommand)]
        action: CdmCmd,
    },
    /// Plot to SVG or PNG: `plot KIND EXPR -o FILE.svg|FILE.png`, KIND one of bode, nyquist, step,
    /// impulse, pade, pzmap, cdm, sweep, delays, smith; bode and nyquist also plot an FRD file (FILE.json).
    Plot {
        /// What to draw (sweep and delays read --placement, delays --delays, smith --controller).
        kind: PlotKind,
        /// The model (a polynomial for cdm); for bode and nyquist an argument ending in .json is an FRD
        /// file.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Output file: .svg or .png.
        #[arg(short = 'o', long = "out")]
        out: std::path::PathBuf,
        #[command(flatten)]
        range: Range,
        /// Step: the horizon (s).
        #[arg(long, allow_hyphen_values = true)]
        t_final: Option<f64>,
        /// Step: the settling band drawn.
        #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
        settling_band: f64,
        /// Image size WIDTHxHEIGHT in pixels.
        #[arg(long)]
        size: Option<String>,
        /// sweep/delays: the closed-loop pole pattern.
        #[arg(value_parser = crate::args::values::core_names::<PlacementArg>(), long, default_value = "multiple")]
        placement: PlacementArg,
        /// delays: the delays LO:HI:STEP (s).
        #[arg(long, default_value = "0.005:0.05:0.005")]
        delays: String,
        /// smith: the primary controller Gc (the model is the plant EXPR).
        #[arg(long, allow_hyphen_values = true)]
        controller: Option<String>,
        /// bode/nyquist: also draw this model (repeatable), e.g. a fitted one over an FRD.
        #[arg(long, allow_hyphen_values = true)]
        compare: Vec<String>,
    },
    /// The design app in the browser (a local server on 127.0.0.1 with an access token;
    /// designs kept in SQLite). Prints the URL to open; stops with Ctrl-C.
    Studio {
        /// Port on 127.0.0.1 (0: any free port).
        #[arg(long, default_value_t = 8750)]
        port: u16,
        /// The database file (default: $SEIGYO_STUDIO_DB, else $XDG_DATA_HOME/seigyo/studio.sqlite3, else
        /// ~/.local/share/seigyo/studio.sqlite3).
        #[arg(long)]
        db: Option<std::path::PathBuf>,
        /// Do not open a browser.
        #[arg(long)]
        no_open: bool,
    },
    /// Run a design file: `design FILE.toml -o DIR` writes results.json, report.md (+ SVGs) and report.html
    /// (docs/design-files.md). A mistake in the file exits 2, a design that cannot be computed exits 1.
    Design {
        /// The design file (TOML, at most 4 MiB).
        file: std::path::PathBuf,
        /// The output directory.
        #[arg(short = 'o', long = "out")]
        out: std::path::PathBuf,
    },
    /// Simulate a design file's `[simulation]` block diagram: `sim FILE.toml -o DIR` (report as `design`)
    ///
    /// Nonlinear blocks, sampled controllers, nonlinear plants from expressions and exact delays, with the
    /// file's designs as controllers (docs/design-files.md, "Simulation").
    Sim {
        /// The design file (TOML) with a `[simulation]` section.
        file: std::path::PathBuf,
        /// The output directory.
        #[arg(short = 'o', long = "out")]
        out: std::path::PathBuf,
    },
    /// Identification from measured data: frequency responses, model fits with exact delays, RLS.
    Ident {
        #[command(subcommand)]
        cmd: IdentCmd,
    },
    /// Excitation signals for a test rig (multisine, PRBS, chirp), written as CSV with their crest factor.
    Excite {
        #[command(subcommand)]
        cmd: ExciteCmd,
    },
    /// Relay autotuning (Åström–Hägglund): the relay's limit cycle on the plant with its exact delay, Ku and
    /// Tu (describing function and refined from the cycle's fundamental), and the PID of each rule.
    Relay(RelayArgs),
    /// Any design method by name, its keys as KEY=VALUE: `method lead-lag --plant EXPR wc_rad_s=2 pm_deg=45`
    ///
    /// The keys are those of a design file's `[[design]]` table (docs/design-files.md); the answer is the
    /// controller, its loop and the analysis (delays exact), as one entry of a design file's results.json.
    Method {
        /// The method.
        #[arg(value_parser = crate::args::values::core_names::<seigyo::design::MethodKind>())]
        method: seigyo::design::MethodKind,
        /// The plant.
        #[arg(long, allow_hyphen_values = true)]
        plant: String,
        /// The method's parameters KEY=VALUE, e.g. `wc_rad_s=2 pm_deg=50`; a value is read as JSON
        /// (numbers, `[1, 2]`, `true`) or else as text (`form=pid`).
        params: Vec<String>,
        /// Settling band of the step metrics.
        #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
        settling_band: f64,
        /// Rise-time thresholds LO,HI (fractions of the final value).
        #[arg(long, default_value = "0.1,0.9")]
        rise: String,
    },
    /// Kitamori's denominator series: the Maclaurin coefficients a0, a1, ... of 1/G(s), delay included.
    Series {
        /// A model expression.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// Number of coefficients.
        #[arg(long, default_value_t = 6)]
        terms: usize,
    },
    /// The rightmost roots of the characteristic (quasi-)polynomial and the stability verdict.
    Roots {
        /// A model expression; for feedback(...), the closed loop's characteristic equation.
        #[arg(allow_hyphen_values = true)]
        expr: String,
        /// How many roots.
        #[arg(long, default_value_t = 10)]
        count: usize,
    },
}

/// Where a command reads a measured record (CSV, TSV or whitespace-separated, a header row of names).
#[derive(Args, Debug, Clone)]
pub struct DataArgs {
    /// The input signal's column.
    #[arg(long)]
    pub input: String,
    /// The output signal's column.
    #[arg(long)]
    pub output: String,
    /// The time column (default: `t` or `time` if present, else the first column).
    #[arg(long)]
    pub time_column: Option<String>,
}

/// `seigyo ident` actions.
#[derive(Subcommand, Debug)]
pub enum IdentCmd {
    /// Frequency-response data (FRD) from a periodic (multisine) or a non-periodic experiment.
    Frd(IdentFrdArgs),
    /// A model with exact delay fitted to data (CSV, output-error by simulation) or to an FRD (JSON).
    Fit(IdentFitArgs),
    /// Recursive least squares with forgetting: an ARX model's parameters, tracked sample by sample.
    Rls(IdentRlsArgs),
}

/// Options of `seigyo ident frd`.
#[derive(Args, Debug)]
pub struct IdentFrdArgs {
    /// The measured record (CSV).
    pub data: std::path::PathBuf,
    #[command(flatten)]
    pub columns: DataArgs,
    /// Periodic estimate: samples per period (default: the record split into --periods equal periods).
    #[arg(long)]
    pub period_samples: Option<usize>,
    /// Periodic estimate: the number of periods in the record (with --period-samples omitted).
    #[arg(long)]
    pub periods: Option<usize>,
    /// Periods skipped at the start (the transient).
    #[arg(long, default_value_t = 0)]
    pub skip_periods: usize,
    /// The excited lines as frequencies `A:B` or `A:STEP:B` or a list `1,2,5`, in --f-unit (default: every
    /// line the input excites).
    #[arg(long)]
    pub lines: Option<String>,
    /// The unit of --lines and of the text output.
    #[arg(long, value_enum, default_value_t = FreqUnit::Hz)]
    pub f_unit: FreqUnit,
    /// Welch's H1 estimate (non-periodic data) with this segment length (samples) instead of the periodic one.
    #[arg(long)]
    pub welch_segment: Option<usize>,
    /// Write the FRD document here (FILE.json, `"kind": "frd"`): read by `ident fit`, `margin`, `plot
    /// bode|nyquist` (docs/conventions.md, "Frequency-response data").
    #[arg(short = 'o', long = "out")]
    pub out: Option<std::path::PathBuf>,
}

/// Options of `seigyo ident fit`.
#[derive(Args, Debug)]
pub struct IdentFitArgs {
    /// A measured record (CSV: fitted by simulation with the exact delay) or an FRD (JSON from `ident frd`).
    pub source: std::path::PathBuf,
    /// The model form: k-delay (K e^{-tau s}), fopdt, sopdt, ipdt, or tf:N/D (orders, with a delay);
    /// default fopdt.
    #[arg(long, conflicts_with = "model")]
    pub form: Option<String>,
    /// A free-form model: a plant expression whose names other than s, exp, feedback are the parameters,
    /// e.g. "K*exp(-tau*s)/(T*s+1)" or "K*exp(-L*s)/(s*(T*s+1))".
    #[arg(long)]
    pub model: Option<String>,
    /// Starting values of --model's parameters, `NAME=VALUE,...` (default: from where each appears).
    #[arg(long, requires = "model")]
    pub start: Option<String>,
    /// The input column (CSV source).
    #[arg(long)]
    pub input: Option<String>,
    /// The output column (CSV source).
    #[arg(long)]
    pub output: Option<String>,
    /// The time column (CSV source; default `t`/`time` or the first column).
    #[arg(long)]
    pub time_column: Option<String>,
    /// Bounds of the delay search (s), `LO,HI`.
    #[arg(long)]
    pub delay_bounds: Option<String>,
    /// Confidence level of the parameter intervals.
    #[arg(long, default_value_t = 0.95)]
    pub confidence: f64,
    /// FRD weights: auto (1/std^2 when the FRD has a positive std at every line, else relative),
    /// relative (1/|G|^2) or uniform.
    #[arg(long, value_enum, default_value_t = FitWeighting::Auto)]
    pub weighting: FitWeighting,
    /// A CSV record's input between samples: linear, or held (zoh: a zero-order hold, a DAC's output).
    #[arg(long, value_enum, default_value_t = InputHoldArg::Linear)]
    pub hold: InputHoldArg,
}

/// Options of `seigyo ident rls`.
#[derive(Args, Debug)]
pub struct IdentRlsArgs {
    /// The measured record (CSV, uniformly sampled).
    pub data: std::path::PathBuf,
    #[command(flatten)]
    pub columns: DataArgs,
    /// ARX orders `NA,NB,NK`: `A(q) y = B(q) q^-NK u` with NA poles and NB numerator coefficients.
    #[arg(long, default_value = "1,1,1")]
    pub arx: String,
    /// Forgetting factor (1 = none).
    #[arg(long, default_value_t = 1.0)]
    pub lambda: f64,
    /// Write the parameter track as CSV here.
    #[arg(short = 'o', long = "out")]
    pub out: Option<std::path::PathBuf>,
}

/// `seigyo excite` signals.
#[derive(Subcommand, Debug)]
pub enum ExciteCmd {
    /// A multisine: the chosen lines of `f0 = fs/N`, flat amplitude, Schroeder or low-crest phases.
    Multisine(ExciteMultisineArgs),
    /// A maximum-length pseudo-random binary sequence.
    Prbs(ExcitePrbsArgs),
    /// A linear or logarithmic swept sine.
    Chirp(ExciteChirpArgs),
}

/// Options of `seigyo excite multisine`.
#[derive(Args, Debug)]
pub struct ExciteMultisineArgs {
    /// Lines (Hz): `A:B` (every multiple of --f-res), `A:STEP:B`, or a list `1,2,5`.
    #[arg(long, default_value = "1:200")]
    pub lines: String,
    /// Sample rate (Hz).
    #[arg(long)]
    pub fs: f64,
    /// Frequency resolution (Hz): the period is 1/f_res.
    #[arg(long, default_value_t = 1.0)]
    pub f_res: f64,
    /// Periods written.
    #[arg(long, default_value_t = 1)]
    pub periods: usize,
    /// Peak amplitude.
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Phases.
    #[arg(long, value_enum, default_value_t = PhaseKind::Schroeder)]
    pub phases: PhaseKind,
    /// Seed of random phases.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the CSV here (default: only the summary).
    #[arg(short = 'o', long = "out")]
    pub out: Option<std::path::PathBuf>,
}

/// Options of `seigyo excite prbs`.
#[derive(Args, Debug)]
pub struct ExcitePrbsArgs {
    /// Register length n: the period is 2^n - 1 clock periods.
    #[arg(long)]
    pub order: u32,
    /// Samples per clock period.
    #[arg(long, default_value_t = 1)]
    pub clock_divider: usize,
    /// Sample rate (Hz).
    #[arg(long)]
    pub fs: f64,
    /// Periods written.
    #[arg(long, default_value_t = 1)]
    pub periods: usize,
    /// Amplitude (the signal is +-A).
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Write the CSV here.
    #[arg(short = 'o', long = "out")]
    pub out: Option<std::path::PathBuf>,
}

/// Options of `seigyo excite chirp`.
#[derive(Args, Debug)]
pub struct ExciteChirpArgs {
    /// Start frequency (Hz).
    #[arg(long)]
    pub f0: f64,
    /// End frequency (Hz).
    #[arg(long)]
    pub f1: f64,
    /// Duration (s).
    #[arg(long)]
    pub duration: f64,
    /// Sample rate (Hz).
    #[arg(long)]
    pub fs: f64,
    /// Amplitude.
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Logarithmic sweep (default linear).
    #[arg(long)]
    pub log: bool,
    /// Write the CSV here.
    #[arg(short = 'o', long = "out")]
    pub out: Option<std::path::PathBuf>,
}

/// Options of `seigyo relay`.
#[derive(Args, Debug)]
pub struct RelayArgs {
    /// The plant expression, delays exact.
    #[arg(long, allow_hyphen_values = true)]
    pub plant: String,
    /// Relay amplitude d (the output is +-d).
    #[arg(long, default_value_t = 1.0)]
    pub amplitude: f64,
    /// Hysteresis (the relay switches at +-H of its input).
    #[arg(long, default_value_t = 0.0)]
    pub hysteresis: f64,
    /// Write the experiment (t, u, y) as CSV here.
    #[arg(short = 'o', long = "out")]
    pub out: Option<std::path::PathBuf>,
}

/// `seigyo cdm` actions.
#[derive(Subcommand, Debug)]
pub enum CdmCmd {
    /// Stability indices, their limits, tau, the Lipatov-Sokolov conditions and the roots of P(s).
    Analyze {
        /// The characteristic polynomial: coefficients ("0.25 1.25 3.125 3.125") or an expression in s.
        #[arg(allow_hyphen_values = true)]
        poly: String,
    },
    /// Design Ac, Bc (and Ba) for the plant Bp/Ap by "calculation optimize" (seed 003 Table 4).
    Design(CdmDesignArgs),
}

/// Options of `seigyo cdm design`.
#[derive(Args, Debug)]
pub struct CdmDesignArgs {
    /// Plant denominator Ap (coefficients or an expression in s).
    #[arg(long, allow_hyphen_values = true)]
    pub ap: Option<String>,
    /// Plant numerator Bp.
    #[arg(long, allow_hyphen_values = true)]
    pub bp: Option<String>,
    /// Instead of --ap/--bp: a plant expression; a delay is replaced by its Padé approximant for the design
    /// (said in the warnings) and kept exact in the margins and the step response.
    #[arg(long, allow_hyphen_values = true)]
    pub plant: Option<String>,
    /// Padé order for a plant with dead time.
    #[arg(long, default_value_t = 2)]
    pub pade_order: usize,
    /// Degree of Ac.
    #[arg(long)]
    pub ac_deg: usize,
    /// Degree of Bc.
    #[arg(long)]
    pub bc_deg: usize,
    /// Target stability indices gamma_1,gamma_2,... (each a value or LO:HI); default Manabe's 2.5,2,2,...
    #[arg(long)]
    pub gamma: Option<String>,
    /// Target equivalent time constant (s).
    #[arg(long, allow_hyphen_values = true)]
    pub tau: Option<f64>,
    /// Target range of tau LO:HI (s).
    #[arg(long)]
    pub tau_range: Option<String>,
    /// Integral action: Ac(0) = 0.
    #[arg(long)]
    pub integral: bool,
    /// Fixed controller coefficients, e.g. "ac1=1,bc0=2" (ac<k>/bc<k>: the coefficient of s^k).
    #[arg(long, allow_hyphen_values = true)]
    pub fixed: Option<String>,
    /// Also design the LQ optimal servo and compare (seed 003 Table 7).
    #[arg(long)]
    pub compare_lq: bool,
    /// LQ output weight q (default: the one giving the CDM design's tau).
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<f64>,
    /// LQ input weight r.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub r: f64,
}
