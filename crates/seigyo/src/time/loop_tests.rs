use super::*;
use crate::expr::parse;

/// PI on a first-order plant without delay: `u(0+) = Kp`, `u -> 1/G(0) = 1`; the disturbance response of
/// an integrating controller returns to 0.
#[test]
fn control_signal_and_disturbance() {
    let g = parse("exp(-0.1*s)/(0.5*s+1)").unwrap();
    let c = parse("0.8*(s+2)/s").unwrap(); // Kp = 0.8, Ki = 1.6
    let r = loop_step(
        &g,
        &c,
        LoopInput::Reference,
        Some(20.0),
        2001,
        &StepOptions::default(),
    )
    .unwrap();
    assert!((r.u[0] - 0.8).abs() < 1e-9, "u(0+) = Kp: {}", r.u[0]);
    assert!(
        (r.u.last().unwrap() - 1.0).abs() < 1e-6,
        "u(inf) = 1/G(0): {}",
        r.u.last().unwrap()
    );
    // Before the delay has passed, u = Kp (1 + Ki/Kp t) = 0.8 + 1.6 t exactly.
    for (t, u) in r.output.response.t.iter().zip(&r.u) {
        if *t < 0.1 - 1e-12 {
            assert!((u - (0.8 + 1.6 * t)).abs() < 1e-9, "t={t}: {u}");
        }
    }
    let d = loop_step(
        &g,
        &c,
        LoopInput::InputDisturbance,
        Some(30.0),
        3001,
        &StepOptions::default(),
    )
    .unwrap();
    assert!(d.output.response.y.last().unwrap().abs() < 1e-6);
    assert!(
        (d.u.last().unwrap() + 1.0).abs() < 1e-6,
        "the controller cancels the disturbance: {}",
        d.u.last().unwrap()
    );
    // ideal derivative: refused with the explanation
    let pid = parse("1 + 1/s + 0.1*s").unwrap();
    let e = loop_step(
        &g,
        &pid,
        LoopInput::Reference,
        Some(5.0),
        100,
        &StepOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("derivative"), "{e}");
}
