"""Side-by-side timing with python-control (and slycot) on the robust-control work of issue 15, the same
models as the Rust benches (run from the repository root):

    pip install control slycot numpy scipy
    python3 benches/compare_python_control_robust.py
    cargo bench -p seigyo --bench riccati --bench robust_norms --bench hinf

The models are rebuilt here from the benches' seeded generators (the same integer arithmetic), so both
sides time the same matrices: the 10-state, 2-input LQR plant of benches/riccati.rs, the 20-state and
50-state systems of benches/robust_norms.rs, and the H-infinity problems of tests/fixtures/hinf_python_control.json.
"""
import json
import timeit

import control
import numpy as np

M64 = (1 << 64) - 1


def per_call(stmt, n):
    return min(timeit.repeat(stmt, number=n, repeat=5)) / n


def xorshift(seed):
    s = seed
    while True:
        s ^= (s << 13) & M64
        s ^= s >> 7
        s ^= (s << 17) & M64
        yield (s >> 11) / float(1 << 53) * 2.0 - 1.0


def lqr_plant():
    """benches/riccati.rs plant(): a chain of five lightly damped modes, two unstable."""
    n = 10
    r = xorshift(0x2545F4914F6CDD1D)
    a = np.array([[0.1 * next(r) for _ in range(n)] for _ in range(n)])
    for k in range(5):
        w = 0.3 * 10 ** (k / 2.0)
        zeta = -0.05 if k < 2 else 0.1
        a[2 * k, 2 * k + 1] = 1.0
        a[2 * k + 1, 2 * k] = -w * w
        a[2 * k + 1, 2 * k + 1] = -2.0 * zeta * w
    b = np.array([[next(r) for _ in range(2)] for _ in range(n)])
    return a, b


def lcg(seed):
    s = seed
    while True:
        s = (s * 6364136223846793005 + 1442695040888963407) & M64
        yield (s >> 11) / float(1 << 53)


def system(n, m, p, seed):
    """benches/robust_norms.rs system(): poles -z w +- j w hidden by I + 0.3 N."""
    u = lcg(seed)
    a = np.zeros((n, n))
    i = 0
    while i < n:
        w = 10 ** (2.0 * next(u) - 1.0)
        if i + 1 < n:
            z = 0.05 + 0.45 * next(u)
            a[i, i] = -z * w
            a[i + 1, i + 1] = -z * w
            a[i, i + 1] = w
            a[i + 1, i] = -w
            i += 2
        else:
            a[i, i] = -w
            i += 1
    v = np.array([[(1.0 if i == j else 0.0) + 0.3 * (2.0 * next(u) - 1.0) for j in range(n)] for i in range(n)])
    a = v @ a @ np.linalg.inv(v)
    b = np.array([[2.0 * next(u) - 1.0 for _ in range(m)] for _ in range(n)])
    c = np.array([[2.0 * next(u) - 1.0 for _ in range(n)] for _ in range(p)])
    return control.ss(a, b, c, np.zeros((p, m)))


a, b = lqr_plant()
q, r = np.eye(10), np.eye(2)
print(f"lqr_10_states_2_inputs (python-control lqr, slycot sb02md): {per_call(lambda: control.lqr(a, b, q, r), 500) * 1e6:.1f} us")
g20 = system(20, 1, 1, 1)
print(f"hinfnorm_20_states_siso (python-control linfnorm, slycot ab13dd): {per_call(lambda: control.linfnorm(g20), 200) * 1e6:.1f} us")
g20m = system(20, 2, 2, 2)
print(f"hinfnorm_20_states_2x2 (python-control linfnorm): {per_call(lambda: control.linfnorm(g20m), 200) * 1e6:.1f} us")
print(f"h2norm_20_states_2x2 (python-control h2norm... via gram): {per_call(lambda: control.norm(g20m, 2), 200) * 1e6:.1f} us")
g50 = system(50, 2, 2, 3)
print(f"hsvd_50_states (python-control hsvd, slycot ab09ad-free path): {per_call(lambda: control.hsvd(g50), 100) * 1e6:.1f} us")
print(f"balred_truncate_50_to_10 (python-control balred, slycot ab09ad): {per_call(lambda: control.balred(g50, 10, method='truncate'), 100) * 1e6:.1f} us")
print(f"balred_residualize_50_to_10 (python-control balred matchdc, slycot ab09nd): {per_call(lambda: control.balred(g50, 10, method='matchdc'), 100) * 1e6:.1f} us")

f = json.load(open("crates/seigyo/tests/fixtures/hinf_python_control.json"))
for name, label in [("crane_mixed_sensitivity_15", "hinfsyn_crane_14_states"), ("sp_2_11_S_KS", "hinfsyn_sp_2_11_4_states")]:
    c = next(x for x in f["cases"] if x["name"] == name)
    p = control.ss(np.array(c["a"]), np.array(c["b"]), np.array(c["c"]), np.array(c["d"]))
    nm, nc = c["nmeas"], c["ncon"]
    print(f"{label} (python-control hinfsyn, slycot sb10ad): {per_call(lambda: control.hinfsyn(p, nm, nc), 20) * 1e3:.2f} ms")
