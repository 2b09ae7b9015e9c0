//! The plant-expression grammar of the conventions (`docs/conventions.md`, "Plant expressions"):
//!
//! ```text
//! expr    := term (('+' | '-') term)*
//! term    := unary (('*' | '/') unary | <implicit> power)*      implicit: before `s`, `(`, or a name
//! unary   := ('+' | '-') unary | power
//! power   := primary ('^' ['+'|'-'] integer | '^' '(' ['+'|'-'] integer ')')?
//! primary := number | 's' | '(' expr ')' | 'exp' '(' expr ')' | 'feedback' '(' expr [',' expr] ')'
//! ```
//!
//! `exp(arg)` needs `arg = -T*s` with a constant `T >= 0` (or a constant, giving a number). Every error
//! names its 1-based column. The parser evaluates as it goes, into a [`Tf`].

use crate::error::{Error, Result};
use crate::poly::Poly;
use crate::tf::Tf;

/// Deepest nesting of parentheses and unary operators accepted (keeps the recursion bounded).
const MAX_DEPTH: usize = 200;
/// Longest input accepted, in characters.
const MAX_LEN: usize = 20_000;
/// Largest integer exponent accepted.
const MAX_EXPONENT: i64 = 100;

/// A token of the expression grammar (shared with the simulator's expressions, `sim::nonlinear`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
    End,
}

/// The token as messages name it.
pub(crate) fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(x) => format!("number {x}"),
        Tok::Ident(s) => format!("'{s}'"),
        Tok::Plus => "'+'".into(),
        Tok::Minus => "'-'".into(),
        Tok::Star => "'*'".into(),
        Tok::Slash => "'/'".into(),
        Tok::Caret => "'^'".into(),
        Tok::LParen => "'('".into(),
        Tok::RParen => "')'".into(),
        Tok::Comma => "','".into(),
        Tok::End => "end of input".into(),
    }
}

struct Parser<'a> {
    input: &'a str,
    toks: Vec<(Tok, usize)>,
    pos: usize,
    depth: usize,
    /// The variable's name: `s`, or `z` for discrete-time expressions (then `exp` and `feedback` of delays
    /// are not available; `feedback` is).
    var: &'static str,
}

/// Parses a plant expression into a transfer function.
///
/// ```
/// let g = seigyo::expr::parse("exp(-0.1*s)/(0.1*s+1)").unwrap();
/// assert_eq!(g.delays(), vec![0.1]);
/// ```
///
/// A malformed expression is an [`Error::Parse`] that names the column; a meaningless one is an input error:
///
/// ```
/// use seigyo::Error;
/// let e = seigyo::expr::parse("exp(-0.1*s/(s+1)").unwrap_err();
/// assert!(matches!(e, Error::Parse { .. }) && e.is_input_error());
/// let e = seigyo::expr::parse("exp(0.1*s)").unwrap_err(); // a prediction
/// assert!(e.is_input_error() && e.to_string().contains("column"));
/// ```
pub fn parse(input: &str) -> Result<Tf> {
    let mut p = Parser::new(input)?;
    let v = p.expr()?;
    p.expect_end()?;
    // each exp(-T*s) was checked against the longest dead time; a product of delays is checked here
    for tau in v.delays() {
        crate::delay::check_dead_time(tau)?;
    }
    Ok(v)
}

/// Parses a discrete-time expression in `z` (same grammar, variable `z`, no `exp`): a rational function
/// `num(z)/den(z)` returned as `(num, den)` in descending powers of `z`.
///
/// ```
/// let (num, den) = seigyo::expr::parse_z("(z + 1)/(z - 0.5)")?;
/// assert_eq!((num.coeffs(), den.coeffs()), (&[1.0, 1.0][..], &[1.0, -0.5][..]));
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn parse_z(input: &str) -> Result<(Poly, Poly)> {
    let mut p = Parser::new(input)?;
    p.var = "z";
    let v = p.expr()?;
    p.expect_end()?;
    match (v.num().as_poly(), v.den().as_poly()) {
        (Some(n), Some(d)) => Ok((n, d)),
        _ => Err(Error::InvalidInput(format!(
            "\"{input}\" is not a rational function of z"
        ))),
    }
}

/// Parses a polynomial: a coefficient list in descending powers (`"0.25 1.25 1 0"`, `0.25,1.25,1,0`,
/// `"[0.25 1.25 1 0]"`) or an expression in `s` that is a polynomial.
///
/// ```
/// use seigyo::expr::parse_poly;
/// // The three spellings of the conventions are one polynomial, 0.25 s^3 + 1.25 s^2 + s.
/// for text in ["0.25 1.25 1 0", "0.25,1.25,1,0", "0.25*s^3 + 1.25*s^2 + s"] {
///     assert_eq!(parse_poly(text)?.coeffs(), &[0.25, 1.25, 1.0, 0.0]);
/// }
/// # Ok::<(), seigyo::Error>(())
/// ```
pub fn parse_poly(input: &str) -> Result<Poly> {
    let t = input.trim();
    if t.is_empty() {
        return Err(Error::Parse {
            message: "empty polynomial".into(),
            column: 1,
            input: input.into(),
        });
    }
    let looks_like_list = !t.contains(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        && !t.contains(['*', '/', '^', '(', ')'])
        && (t.contains([' ', ',', '[', ']', '\t']) || t.parse::<f64>().is_ok());
    if looks_like_list {
        let inner = t.strip_prefix('[').unwrap_or(t);
        let inner = inner.strip_suffix(']').unwrap_or(inner);
        if inner.contains(['[', ']']) || t.starts_with('[') != t.ends_with(']') {
            return Err(Error::Parse {
                message: "unbalanced brackets in coefficient list".into(),
                column: input.find(['[', ']']).map(|i| i + 1).unwrap_or(1),
                input: input.into(),
            });
        }
        let mut c = Vec::new();
        let mut col = input.find(inner).unwrap_or(0);
        for piece in inner.split(|ch: char| ch == ',' || ch.is_whitespace()) {
            if !piece.is_empty() {
                let v: f64 = piece.parse().map_err(|_| Error::Parse {
                    message: format!("'{piece}' is not a number"),
                    column: col + 1,
                    input: input.into(),
                })?;
                if !v.is_finite() {
                    return Err(Error::Parse {
                        message: format!("coefficient '{piece}' is not finite"),
                        column: col + 1,
                        input: input.into(),
                    });
                }
                c.push(v);
            }
            col += piece.len() + 1;
        }
        if c.is_empty() {
            return Err(Error::Parse {
                message: "empty coefficient list".into(),
                column: 1,
                input: input.into(),
            });
        }
        let p = Poly::new(c);
        if p.is_zero() {
            return Err(Error::InvalidInput(
                "the polynomial is identically zero".into(),
            ));
        }
        return Ok(p);
    }
    let g = parse(input)?;
    match (g.num().as_poly(), g.den().as_poly()) {
        (Some(n), Some(d)) if d.degree() == 0 => {
            if n.is_zero() {
                return Err(Error::InvalidInput(
                    "the polynomial is identically zero".into(),
                ));
            }
            Ok(n.scale(1.0 / d.leading()))
        }
        _ => Err(Error::InvalidInput(format!(
            "\"{input}\" is not a polynomial in s (it has a denominator or a delay)"
        ))),
    }
}

/// Splits an expression into tokens with their 1-based columns, ending with [`Tok::End`]; a bad token is
/// `(column, message)`. A number's exponent is read only when digits follow (`2exp(...)` stays an implicit
/// multiplication).
pub(crate) fn tokens(chars: &[char]) -> core::result::Result<Vec<(Tok, usize)>, (usize, String)> {
    let mut toks = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let col = i + 1;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let single = match c {
            '+' => Some(Tok::Plus),
            '-' => Some(Tok::Minus),
            '*' => Some(Tok::Star),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' => Some(Tok::LParen),
            ')' => Some(Tok::RParen),
            ',' => Some(Tok::Comma),
            _ => None,
        };
        if let Some(t) = single {
            toks.push((t, col));
            i += 1;
            continue;
        }
        if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                // An exponent only if digits follow (so `2exp(...)` stays implicit multiplication).
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = chars[start..i].iter().collect();
            let v: f64 = text
                .parse()
                .map_err(|_| (col, format!("malformed number '{text}'")))?;
            if !v.is_finite() {
                return Err((col, format!("number '{text}' is not finite")));
            }
            toks.push((Tok::Num(v), col));
            continue;
        }
        if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let text: String = chars[start..i].iter().collect();
            toks.push((Tok::Ident(text), col));
            continue;
        }
        return Err((col, format!("unexpected character '{c}'")));
    }
    toks.push((Tok::End, chars.len() + 1));
    Ok(toks)
}

impl<'a> Parser<'a> {
    fn new(input: &'a str) -> Result<Self> {
        let err = |message: String, column: usize| Error::Parse {
            message,
            column,
            input: input.into(),
        };
        if input.chars().count() > MAX_LEN {
            return Err(Error::InvalidInput(format!(
                "expression longer than {MAX_LEN} characters"
            )));
        }
        if input.trim().is_empty() {
            return Err(err(
                "empty expression: expected a model such as exp(-0.1*s)/(0.1*s+1)".into(),
                1,
            ));
        }
        let chars: Vec<char> = input.chars().collect();
        let toks = tokens(&chars).map_err(|(col, m)| err(m, col))?;
        Ok(Parser {
            input,
            toks,
            pos: 0,
            depth: 0,
            var: "s",
        })
    }

    fn peek(&self) -> &Tok {
        &self.toks[self.pos].0
    }

    fn col(&self) -> usize {
        self.toks[self.pos].1
    }

    fn bump(&mut self) -> (Tok, usize) {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn perr(&self, message: String, column: usize) -> Error {
        Error::Parse {
            message,
            column,
            input: self.input.into(),
        }
    }

    /// Attaches the column to an error raised while evaluating (e.g. a division by zero).
    fn at(&self, e: Error, column: usize) -> Error {
        match e {
            Error::InvalidInput(m) | Error::Unsupported(m) | Error::Numerical(m) => {
                self.perr(m, column)
            }
            other => other,
        }
    }

    fn expect(&mut self, t: Tok) -> Result<()> {
        if *self.peek() == t {
            self.bump();
            Ok(())
        } else {
            Err(self.perr(
                format!(
                    "expected {} but found {}",
                    describe(&t),
                    describe(self.peek())
                ),
                self.col(),
            ))
        }
    }

    fn expect_end(&mut self) -> Result<()> {
        match self.peek() {
            Tok::End => Ok(()),
            Tok::RParen => Err(self.perr("unmatched ')'".into(), self.col())),
            t => Err(self.perr(
                format!(
                    "expected an operator or end of input but found {}",
                    describe(t)
                ),
                self.col(),
            )),
        }
    }

    fn enter(&mut self) -> Result<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.perr(
                format!("expression nested deeper than {MAX_DEPTH} levels"),
                self.col(),
            ));
        }
        Ok(())
    }

    #[allow(clippy::while_let_loop)] // the match names the token and its column at once
    fn expr(&mut self) -> Result<Tf> {
        self.enter()?;
        let mut acc = self.term()?;
        loop {
            let (op, col) = match self.peek() {
                Tok::Plus | Tok::Minus => self.bump(),
                _ => break,
            };
            let rhs = self.term()?;
            acc = if op == Tok::Plus {
                acc.add(&rhs)
            } else {
                acc.sub(&rhs)
            }
            .map_err(|e| self.at(e, col))?;
        }
        self.depth -= 1;
        Ok(acc)
    }

    fn term(&mut self) -> Result<Tf> {
        let mut acc = self.unary()?;
        loop {
            match self.peek() {
                Tok::Star | Tok::Slash => {
                    let (op, col) = self.bump();
                    let rhs = self.unary()?;
                    acc = if op == Tok::Star {
                        acc.mul(&rhs)
                    } else {
                        acc.div(&rhs)
                    }
                    .map_err(|e| self.at(e, col))?;
                }
                Tok::Ident(_) | Tok::LParen => {
                    let col = self.col();
                    let rhs = self.power()?;
                    acc = acc.mul(&rhs).map_err(|e| self.at(e, col))?;
                }
                Tok::Num(_) => {
                    return Err(self.perr(
                        "expected an operator before this number (write 2*3, not 2 3)".into(),
                        self.col(),
                    ));
                }
                _ => break,
            }
        }
        Ok(acc)
    }

    fn unary(&mut self) -> Result<Tf> {
        match self.peek() {
            Tok::Minus => {
                self.bump();
                self.enter()?;
                let v = self.unary()?.neg();
                self.depth -= 1;
                Ok(v)
            }
            Tok::Plus => {
                self.bump();
                self.enter()?;
                let v = self.unary()?;
                self.depth -= 1;
                Ok(v)
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Tf> {
        let base = self.primary()?;
        if *self.peek() != Tok::Caret {
            return Ok(base);
        }
        let (_, caret_col) = self.bump();
        let paren = *self.peek() == Tok::LParen;
        if paren {
            self.bump();
        }
        let mut sign = 1i64;
        match self.peek() {
            Tok::Minus => {
                sign = -1;
                self.bump();
            }
            Tok::Plus => {
                self.bump();
            }
            _ => {}
        }
        let col = self.col();
        let k = match self.bump().0 {
            Tok::Num(x) if x.fract() == 0.0 && x.abs() <= MAX_EXPONENT as f64 => sign * x as i64,
            Tok::Num(x) if x.fract() == 0.0 => {
                return Err(self.perr(
                    format!("exponent {x} is too large (at most {MAX_EXPONENT})"),
                    col,
                ));
            }
            Tok::Num(x) => {
                return Err(self.perr(format!("exponent must be an integer, found {x}"), col));
            }
            t => {
                return Err(self.perr(
                    format!(
                        "expected an integer exponent after '^' but found {}",
                        describe(&t)
                    ),
                    col,
                ));
            }
        };
        if paren {
            self.expect(Tok::RParen)?;
        }
        if *self.peek() == Tok::Caret {
            return Err(self.perr(
                "chained '^' is ambiguous: use parentheses".into(),
                self.col(),
            ));
        }
        base.powi(k as i32).map_err(|e| self.at(e, caret_col))
    }

    fn primary(&mut self) -> Result<Tf> {
        let col = self.col();
        match self.bump().0 {
            Tok::Num(x) => Tf::gain(x).map_err(|e| self.at(e, col)),
            Tok::LParen => {
                let v = self.expr()?;
                self.expect(Tok::RParen)?;
                Ok(v)
            }
            Tok::Ident(name) => match name.as_str() {
                v if v == self.var => Ok(Tf::s()),
                "s" | "z" => Err(self.perr(
                    if self.var == "z" {
                        "a discrete-time expression is written in z, not s".into()
                    } else {
                        "discrete-time models (z) are analysed with c2d/d2c: write this model in s"
                            .into()
                    },
                    col,
                )),
                "exp" if self.var == "z" => Err(self.perr(
                    "exp is for dead time in s; in z a delay of d samples is z^-d".into(),
                    col,
                )),
                "exp" => {
                    self.expect(Tok::LParen)?;
                    let arg_col = self.col();
                    let arg = self.expr()?;
                    self.expect(Tok::RParen)?;
                    exp_of(&arg).map_err(|e| self.at(e, arg_col))
                }
                "feedback" => {
                    self.expect(Tok::LParen)?;
                    let g = self.expr()?;
                    let h = if *self.peek() == Tok::Comma {
                        self.bump();
                        Some(self.expr()?)
                    } else {
                        None
                    };
                    self.expect(Tok::RParen)?;
                    match h {
                        Some(h) => g.feedback(&h),
                        None => g.feedback_unity(),
                    }
                    .map_err(|e| self.at(e, col))
                }
                _ => Err(self.perr(
                    format!(
                        "unknown name '{name}' (the variable is s; functions are exp and feedback)"
                    ),
                    col,
                )),
            },
            Tok::End => Err(self.perr("expected an expression but the input ended".into(), col)),
            t => Err(self.perr(
                format!(
                    "expected a number, s, '(' or a function but found {}",
                    describe(&t)
                ),
                col,
            )),
        }
    }
}

/// `exp(arg)`: a dead time when `arg = -T s` with constant `T >= 0`, a number when `arg` is constant.
fn exp_of(arg: &Tf) -> Result<Tf> {
    let (n, d) = match (arg.num().as_poly(), arg.den().as_poly()) {
        (Some(n), Some(d)) if d.degree() == 0 => (n, d.leading()),
        _ => {
            return Err(Error::InvalidInput(format!(
                "the argument of exp must be -T*s with a constant T >= 0; \"{arg}\" is not (a delay must be constant)"
            )));
        }
    };
    if n.degree() == 0 {
        let v = (n.coeff(0) / d).exp();
        if !v.is_finite() {
            return Err(Error::InvalidInput("exp of a constant overflows".into()));
        }
        return Tf::gain(v);
    }
    if n.degree() > 1 || n.coeff(0) != 0.0 {
        return Err(Error::InvalidInput(format!(
            "the argument of exp must be -T*s with a constant T >= 0, found \"{arg}\""
        )));
    }
    let tau = -n.coeff(1) / d;
    if tau < 0.0 {
        return Err(Error::InvalidInput(format!(
            "exp({}*s) is a prediction, not a dead time: a delay must be exp(-T*s) with T >= 0",
            crate::poly::fmt_num(-tau)
        )));
    }
    Tf::delay(crate::delay::check_dead_time(tau)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::C64;

    #[test]
    fn convention_examples() {
        let cases = [
            (
                "0.4*exp(-0.008*s)",
                0.4 * (C64::new(0.0, -0.008 * 3.0)).exp(),
            ),
            (
                "exp(-0.1*s)/(0.1*s+1)",
                (C64::new(0.0, -0.3)).exp() / C64::new(1.0, 0.3),
            ),
        ];
        for (e, want) in cases {
            let g = parse(e).unwrap();
            assert!((g.eval_jw(3.0) - want).norm() < 1e-14, "{e}");
        }
        let g = parse("(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)").unwrap();
        assert_eq!(g.to_string(), "(2.125*s + 3.15)/(0.25*s^3 + 1.25*s^2 + s)");
        let cl = parse("feedback(2*exp(-0.1*s)/(0.1*s+1))").unwrap();
        assert_eq!(cl.den().terms().len(), 2);
        let gh = parse("feedback(1/s, 2/(s+1))").unwrap();
        let s = C64::new(0.0, 1.3);
        let g = 1.0 / s;
        let h = 2.0 / (s + 1.0);
        assert!((gh.eval(s) - g / (1.0 + g * h)).norm() < 1e-14);
    }

    #[test]
    fn implicit_multiplication_and_powers() {
        let a = parse("0.1s + 1").unwrap();
        let b = parse("0.1*s+1").unwrap();
        assert_eq!(a, b);
        assert_eq!(parse("2(s+1)").unwrap(), parse("2*(s+1)").unwrap());
        assert_eq!(parse("s(s+1)").unwrap(), parse("s^2+s").unwrap());
        assert_eq!(parse("(s+1)^-1").unwrap(), parse("1/(s+1)").unwrap());
        assert_eq!(parse("-s^2").unwrap(), parse("-(s^2)").unwrap());
        assert_eq!(parse("1e-3*s").unwrap(), parse("0.001*s").unwrap());
        assert_eq!(parse("2exp(-s)").unwrap(), parse("2*exp(-1*s)").unwrap());
        assert_eq!(parse("exp(-s/10)").unwrap(), parse("exp(-0.1*s)").unwrap());
    }

    #[test]
    fn errors_name_the_column() {
        let e = parse("exp(-0.1*s/(s+1)").unwrap_err().to_string();
        assert!(e.contains("expected ')'") && e.contains("column 17"), "{e}");
        let e = parse("1 + * s").unwrap_err().to_string();
        assert!(e.contains("column 5"), "{e}");
        let e = parse("exp(0.1*s)").unwrap_err().to_string();
        assert!(e.contains("prediction"), "{e}");
        let e = parse("1/(s-s)").unwrap_err().to_string();
        assert!(
            e.contains("division by zero") && e.contains("column 2"),
            "{e}"
        );
        assert!(
            parse("1/0")
                .unwrap_err()
                .to_string()
                .contains("division by zero")
        );
        assert!(parse("").unwrap_err().to_string().contains("empty"));
        assert!(
            parse("1e999")
                .unwrap_err()
                .to_string()
                .contains("not finite")
        );
        assert!(parse("exp(-s^2)").unwrap_err().to_string().contains("-T*s"));
        let e = parse("exp(-s*(s+1))").err();
        assert!(
            matches!(&e, Some(Error::Parse { message, column: 5, .. }) if message.contains("-T*s")),
            "{e:?}"
        );
        assert!(parse("s^0.5").unwrap_err().to_string().contains("integer"));
        assert!(
            parse("x+1")
                .unwrap_err()
                .to_string()
                .contains("unknown name 'x'")
        );
        let e = parse("(s+1").err();
        assert!(
            matches!(&e, Some(Error::Parse { message, column: 5, .. }) if message.contains("expected ')'")),
            "{e:?}"
        );
        assert!(parse("s+1)").unwrap_err().to_string().contains("unmatched"));
        let e = parse("s^2^2").err();
        assert!(
            matches!(&e, Some(Error::Parse { message, column: 4, .. }) if message.contains("chained '^'")),
            "{e:?}"
        );
        let e = parse(&"(".repeat(10_000)).err();
        assert!(
            matches!(&e, Some(Error::Parse { message, column: 201, .. }) if message.contains("deeper than 200")),
            "{:?}",
            e.as_ref().map(Error::kind)
        );
        assert!(
            parse("(s+1)^100*(s+1)^100*(s+1)^100*(s+1)^100*(s+1)^100")
                .unwrap_err()
                .to_string()
                .contains("degree")
        );
    }

    #[test]
    fn polynomial_lists() {
        for t in [
            "0.25 1.25 1 0",
            "0.25,1.25,1,0",
            "[0.25 1.25 1 0]",
            "0.25*s^3 + 1.25*s^2 + s",
        ] {
            assert_eq!(
                parse_poly(t).unwrap().coeffs(),
                &[0.25, 1.25, 1.0, 0.0],
                "{t}"
            );
        }
        assert_eq!(parse_poly("1 -2 3").unwrap().coeffs(), &[1.0, -2.0, 3.0]);
        let e = parse_poly("1 x 3").err();
        assert!(
            matches!(&e, Some(Error::Parse { message, column: 3, .. }) if message.contains("unknown name 'x'")),
            "{e:?}"
        );
        for (t, col) in [("[1 2", 1), ("1 2]", 4), ("[[1 2]]", 1)] {
            let e = parse_poly(t).err();
            assert!(
                matches!(&e, Some(Error::Parse { message, column, .. })
                    if message.contains("unbalanced brackets") && *column == col),
                "{t}: {e:?}"
            );
        }
        // parses, but is not a polynomial / not a valid one
        let e = parse_poly("1/(s+1)").err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("not a polynomial")),
            "{e:?}"
        );
        let e = parse_poly("0 0").err();
        assert!(
            matches!(&e, Some(Error::InvalidInput(m)) if m.contains("identically zero")),
            "{e:?}"
        );
        let e = parse_poly("").err();
        assert!(
            matches!(&e, Some(Error::Parse { message, .. }) if message.contains("empty")),
            "{e:?}"
        );
    }
}
