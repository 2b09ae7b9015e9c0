//! `seigyo`: the command-line front end. It parses arguments, calls the core, and formats results as text
//! tables or one JSON object (`--json`). No control theory is computed here.
//!
//! Exit codes (conventions): 0 success, 2 bad input, 1 a computation that could not be done.

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde_json::{Value, json};

use seigyo::freq::{self, Margins};
use seigyo::serde_util::ReIm;
use seigyo::{C64, Error, Tf, expr, routh};

#[derive(Parser, Debug)]
#[command(name = "seigyo", version, about = "Control-system analysis for plants with exact dead time", long_about = None)]
struct Cli {
    /// Print exactly one JSON object on stdout.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(clap::Args, Debug, Clone)]
struct Range {
    /// Lowest frequency (rad/s, or Hz with --hz).
    #[arg(long, allow_hyphen_values = true)]
    w_min: Option<f64>,
    /// Highest frequency (rad/s, or Hz with --hz).
    #[arg(long, allow_hyphen_values = true)]
    w_max: Option<f64>,
    /// Number of log-spaced points (default: an automatic grid that resolves resonances and delays).
    #[arg(long)]
    points: Option<usize>,
    /// Frequencies in Hz: the range options are read in Hz and the output adds `f_hz`.
    #[arg(long)]
    hz: bool,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Poles, zeros, DC gain and delays of a model.
    Model {
        /// A model expression, e.g. "exp(-0.1*s)/(0.1*s+1)".
        expr: String,
    },
    /// Bode data: magnitude (ratio, dB) and unwrapped phase (degrees).
    Bode {
        /// A model expression.
        expr: String,
        #[command(flatten)]
        range: Range,
    },
    /// Nyquist data `L(jw)` and the closed-loop stability verdict.
    Nyquist {
        /// A loop expression.
        expr: String,
        #[command(flatten)]
        range: Range,
    },
    /// Gain, phase and delay margins of a loop under unity negative feedback (MATLAB `allmargin`).
    Margin {
        /// A loop expression L(s).
        expr: String,
    },
    /// Sensitivity S = 1/(1+L), complementary sensitivity T = L/(1+L), their peaks Ms, Mt.
    Sensitivity {
        /// A loop expression L(s).
        expr: String,
        #[command(flatten)]
        range: Range,
    },
    /// The Routh–Hurwitz table of a polynomial ("1 2 3 4", "[1,2,3,4]" or "s^3+2*s^2+3*s+4").
    Routh {
        /// A polynomial: coefficients in descending powers, or an expression in s.
        poly: String,
    },
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    kind: String,
    message: String,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure {
            code: if e.is_input_error() { 2 } else { 1 },
            kind: e.kind().into(),
            message: e.to_string(),
        }
    }
}

fn usage(message: String) -> Failure {
    Failure {
        code: 2,
        kind: "usage".into(),
        message,
    }
}

type Out = Result<(Value, String), Failure>;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let json_requested = args.iter().any(|a| a == "--json");
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return ExitCode::from(
                    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                        2
                    } else {
                        0
                    },
                );
            }
            let msg = e.to_string();
            let first = msg
                .lines()
                .next()
                .unwrap_or("usage error")
                .trim_start_matches("error: ")
                .to_string();
            return report(
                Failure {
                    code: 2,
                    kind: "usage".into(),
                    message: first,
                },
                json_requested,
                Some(msg),
            );
        }
    };
    let json = cli.json;
    match run(cli.cmd) {
        Ok((v, text)) => {
            let mut out = std::io::stdout().lock();
            let s = if json {
                serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into())
            } else {
                text
            };
            let _ = writeln!(out, "{s}");
            ExitCode::SUCCESS
        }
        Err(f) => report(f, json, None),
    }
}

fn report(f: Failure, json: bool, full: Option<String>) -> ExitCode {
    eprintln!(
        "{}",
        full.unwrap_or_else(|| format!("error: {}", f.message))
            .trim_end()
    );
    if json {
        println!(
            "{}",
            json!({"error": {"kind": f.kind, "message": f.message}})
        );
    }
    ExitCode::from(f.code)
}

fn parse_model(e: &str) -> Result<Tf, Failure> {
    Ok(expr::parse(e)?)
}

fn grid(g: &Tf, r: &Range) -> Result<Vec<f64>, Failure> {
    let k = if r.hz {
        2.0 * std::f64::consts::PI
    } else {
        1.0
    };
    for (name, v) in [("--w-min", r.w_min), ("--w-max", r.w_max)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(usage(format!(
                    "{name} must be a positive finite frequency, got {v}"
                )));
            }
        }
    }
    if let Some(n) = r.points {
        if !(2..=1_000_000).contains(&n) {
            return Err(usage(format!(
                "--points must be between 2 and 1000000, got {n}"
            )));
        }
    }
    let (dlo, dhi) = freq::default_range(g);
    let lo = r.w_min.map(|v| v * k).unwrap_or(dlo);
    let hi = r.w_max.map(|v| v * k).unwrap_or(dhi.max(lo * 10.0));
    if hi <= lo {
        return Err(usage(format!(
            "--w-max ({}) must exceed --w-min ({})",
            hi / k,
            lo / k
        )));
    }
    Ok(match r.points {
        Some(n) => freq::logspace(lo, hi, n),
        None => freq::grid_between(g, lo, hi),
    })
}

fn fmt(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e6 {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" { "0".into() } else { s }
    } else {
        format!("{x:.6e}")
    }
}

fn fmt_opt(x: Option<f64>, none: &str) -> String {
    x.map(fmt).unwrap_or_else(|| none.into())
}

fn fmt_c(z: &C64) -> String {
    if z.im == 0.0 {
        fmt(z.re)
    } else {
        format!(
            "{} {} {}j",
            fmt(z.re),
            if z.im < 0.0 { '-' } else { '+' },
            fmt(z.im.abs())
        )
    }
}

fn cvec(v: &[C64]) -> Value {
    Value::Array(
        v.iter()
            .map(|z| serde_json::to_value(ReIm(*z)).unwrap_or(Value::Null))
            .collect(),
    )
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn run(cmd: Cmd) -> Out {
    match cmd {
        Cmd::Model { expr } => model(&expr),
        Cmd::Bode { expr, range } => bode(&expr, &range),
        Cmd::Nyquist { expr, range } => nyquist(&expr, &range),
        Cmd::Margin { expr } => margin(&expr),
        Cmd::Sensitivity { expr, range } => sensitivity(&expr, &range),
        Cmd::Routh { poly } => routh_cmd(&poly),
    }
}

fn model(e: &str) -> Out {
    let g = parse_model(e)?;
    let mut notes = Vec::new();
    let poles = g.poles().map_err(|e| notes.push(e.to_string())).ok();
    let zeros = g.zeros().map_err(|e| notes.push(e.to_string())).ok();
    let dc = g.dc_gain();
    let delays = g.delays();
    let class = g.den().classify();
    let mut v = json!({
        "expression": g.to_string(),
        "poles": poles.as_deref().map(cvec),
        "zeros": zeros.as_deref().map(cvec),
        "dc_gain": dc.map(finite),
        "delays_s": delays,
        "internal_delays": g.has_internal_delays(),
        "characteristic_equation": g.den().to_string(),
        "characteristic_class": class,
        "proper": g.is_proper(),
        "notes": notes,
    });
    if let Some((n, d, t)) = g.as_rational_delay() {
        v["num"] = json!(n.coeffs());
        v["den"] = json!(d.coeffs());
        v["io_delay_s"] = json!(t);
    }
    let mut s = String::new();
    s += &format!("model:      {g}\n");
    if let Some((n, d, t)) = g.as_rational_delay() {
        s += &format!(
            "num:        {:?}\nden:        {:?}\nio delay:   {} s\n",
            n.coeffs(),
            d.coeffs(),
            fmt(t)
        );
    } else {
        s += &format!("characteristic equation ({class:?}): {} = 0\n", g.den());
    }
    s += &format!(
        "delays:     {}\n",
        if delays.is_empty() {
            "none".into()
        } else {
            delays
                .iter()
                .map(|t| format!("{} s", fmt(*t)))
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    s += &format!("dc gain:    {}\n", fmt_opt(dc, "inf"));
    let list = |v: &Option<Vec<C64>>| match v {
        Some(v) if v.is_empty() => "none".to_string(),
        Some(v) => v.iter().map(fmt_c).collect::<Vec<_>>().join(", "),
        None => "not finite in number (see note)".into(),
    };
    s += &format!("poles:      {}\n", list(&poles));
    s += &format!("zeros:      {}", list(&zeros));
    for n in &notes {
        s += &format!("\nnote: {n}");
    }
    Ok((v, s))
}

fn bode(e: &str, r: &Range) -> Out {
    let g = parse_model(e)?;
    let w = grid(&g, r)?;
    let b = freq::bode(&g, &w)?;
    let mut v = serde_json::to_value(&b).map_err(|e| Failure {
        code: 1,
        kind: "internal".into(),
        message: e.to_string(),
    })?;
    let two_pi = 2.0 * std::f64::consts::PI;
    if r.hz {
        v["f_hz"] = json!(w.iter().map(|w| w / two_pi).collect::<Vec<_>>());
    }
    v["delays_s"] = json!(g.delays());
    let mut s = format!(
        "{:>14} {:>14} {:>12} {:>12}\n",
        if r.hz { "f [Hz]" } else { "w [rad/s]" },
        "|G|",
        "|G| [dB]",
        "phase [deg]"
    );
    for i in 0..w.len() {
        let x = if r.hz { w[i] / two_pi } else { w[i] };
        s += &format!(
            "{:>14} {:>14} {:>12} {:>12}\n",
            fmt(x),
            fmt(b.mag[i]),
            fmt(b.mag_db[i]),
            fmt(b.phase_deg[i])
        );
    }
    Ok((v, s.trim_end().to_string()))
}

fn nyquist(e: &str, r: &Range) -> Out {
    let g = parse_model(e)?;
    let w = grid(&g, r)?;
    let n = freq::nyquist(&g, &w);
    let st = freq::nyquist_stability(&g)?;
    let mut v = serde_json::to_value(&n).map_err(|e| Failure {
        code: 1,
        kind: "internal".into(),
        message: e.to_string(),
    })?;
    v["stability"] = serde_json::to_value(&st).unwrap_or(Value::Null);
    if r.hz {
        v["f_hz"] = json!(
            w.iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .collect::<Vec<_>>()
        );
    }
    let mut s = format!("{:>14} {:>14} {:>14}\n", "w [rad/s]", "Re L", "Im L");
    for i in 0..w.len() {
        s += &format!(
            "{:>14} {:>14} {:>14}\n",
            fmt(w[i]),
            fmt(n.re[i]),
            fmt(n.im[i])
        );
    }
    s += &stability_text(&st);
    Ok((v, s))
}

fn stability_text(st: &freq::NyquistStability) -> String {
    let mut s = format!(
        "Nyquist: P = {} open-loop RHP poles, N = {} clockwise encirclements of -1, Z = {} -> closed loop {}",
        st.open_loop_rhp_poles,
        st.encirclements_cw,
        st.closed_loop_rhp_poles
            .map(|z| z.to_string())
            .unwrap_or_else(|| "undefined".into()),
        if st.stable { "stable" } else { "NOT stable" }
    );
    if let Some(r) = &st.reason {
        s += &format!("\n  ({r})");
    }
    s
}

fn margin_json(m: &Margins) -> Value {
    serde_json::to_value(m).unwrap_or(Value::Null)
}

fn margin(e: &str) -> Out {
    let g = parse_model(e)?;
    let m = freq::margins(&g)?;
    let v = margin_json(&m);
    let mut s = String::new();
    s += &format!("loop:            {g}\n");
    s += &format!(
        "gain margin:     {} ({} dB) at {} rad/s\n",
        fmt_opt(m.gain_margin, "inf"),
        fmt_opt(m.gain_margin_db, "inf"),
        fmt_opt(m.phase_crossover_rad_s, "-")
    );
    s += &format!(
        "phase margin:    {} deg at {} rad/s\n",
        fmt_opt(m.phase_margin_deg, "inf"),
        fmt_opt(m.gain_crossover_rad_s, "-")
    );
    s += &format!("delay margin:    {} s\n", fmt_opt(m.delay_margin_s, "inf"));
    s += &format!(
        "closed loop:     {}\n",
        if m.closed_loop_stable {
            "stable"
        } else {
            "NOT stable"
        }
    );
    s += "gain crossovers (|L| = 1):\n";
    if m.crossings.gain.is_empty() {
        s += "  none\n";
    }
    for c in &m.crossings.gain {
        s += &format!(
            "  w = {:>12} rad/s   PM = {:>10} deg   DM = {} s\n",
            fmt(c.w_rad_s),
            fmt(c.phase_margin_deg),
            fmt(c.delay_margin_s)
        );
    }
    match m.phase_crossover_bound_rad_s {
        Some(b) => {
            s += &format!(
                "phase crossovers (arg L = -180 deg), up to {} rad/s:\n",
                fmt(b)
            )
        }
        None => s += "phase crossovers (arg L = -180 deg):\n",
    }
    if m.crossings.phase.is_empty() {
        s += "  none\n";
    }
    for c in &m.crossings.phase {
        s += &format!(
            "  w = {:>12} rad/s   GM = {:>12} ({} dB)\n",
            fmt(c.w_rad_s),
            fmt(c.gain_margin),
            fmt(20.0 * c.gain_margin.log10())
        );
    }
    if let Some(x) = m.max_gain_beyond_bound {
        s += &format!(
            "  beyond the bound |L| <= {} (sampled): GM >= {}\n",
            fmt(x),
            fmt(1.0 / x)
        );
    }
    s += &stability_text(&m.nyquist);
    for w in &m.warnings {
        s += &format!("\nwarning: {w}");
    }
    Ok((v, s))
}

fn sensitivity(e: &str, r: &Range) -> Out {
    let g = parse_model(e)?;
    let w = if r.points.is_some() || r.w_min.is_some() || r.w_max.is_some() {
        Some(grid(&g, r)?)
    } else {
        None
    };
    let sres = freq::sensitivity(&g, w.as_deref())?;
    let v = serde_json::to_value(&sres).map_err(|e| Failure {
        code: 1,
        kind: "internal".into(),
        message: e.to_string(),
    })?;
    let mut s = format!(
        "Ms = {} ({} dB) at {} rad/s\nMt = {} ({} dB) at {} rad/s",
        fmt(sres.ms),
        fmt(sres.ms_db),
        fmt(sres.ms_w_rad_s),
        fmt(sres.mt),
        fmt(sres.mt_db),
        fmt(sres.mt_w_rad_s)
    );
    for w in &sres.warnings {
        s += &format!("\nwarning: {w}");
    }
    Ok((v, s))
}

fn routh_cmd(p: &str) -> Out {
    let poly = expr::parse_poly(p)?;
    let t = routh::routh(&poly)?;
    let v = serde_json::to_value(&t).map_err(|e| Failure {
        code: 1,
        kind: "internal".into(),
        message: e.to_string(),
    })?;
    let mut s = format!("polynomial: {poly}\n");
    let width = t
        .rows_text
        .iter()
        .flatten()
        .map(|x| x.len())
        .max()
        .unwrap_or(4)
        .max(6);
    for (row, pw) in t.rows_text.iter().zip(t.row_powers.iter()) {
        s += &format!("s^{pw:<3}|");
        for x in row {
            s += &format!(" {x:>width$}");
        }
        s += "\n";
    }
    for (pw, a) in &t.auxiliary_polynomials {
        s += &format!(
            "all-zero row below s^{pw}: auxiliary polynomial {}\n",
            seigyo::Poly::new(a.clone())
        );
    }
    if !t.eps_rows.is_empty() {
        s += &format!(
            "zero first element replaced by eps in row(s) s^{:?}\n",
            t.eps_rows
        );
    }
    s += &format!("right-half-plane roots: {}\n", t.rhp_roots);
    s += &format!(
        "imaginary-axis roots:   {}\n",
        if t.imaginary_axis_roots.is_empty() {
            "none".into()
        } else {
            t.imaginary_axis_roots
                .iter()
                .map(fmt_c)
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    s += &format!(
        "stable:                 {}",
        if t.stable { "yes" } else { "no" }
    );
    Ok((v, s))
}
