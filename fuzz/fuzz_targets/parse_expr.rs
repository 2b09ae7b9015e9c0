//! Fuzz target for the expression and polynomial parsers, and the analyses a parsed model feeds:
//! `cargo +nightly fuzz run parse_expr` (from `fuzz/`). Nothing may panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(s) = std::str::from_utf8(data) {
        if let Ok(g) = seigyo::expr::parse(s) {
            let _ = g.poles();
            let _ = g.dc_gain();
            if g.is_proper() && g.den().max_degree() <= 12 {
                let _ = seigyo::freq::margins(&g);
            }
        }
        if let Ok(p) = seigyo::expr::parse_poly(s) {
            let _ = seigyo::routh::routh(&p);
        }
    }
});
