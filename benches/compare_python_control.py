"""Side-by-side timing with python-control on the same work (run from the repository root):

    pip install control numpy scipy
    python3 benches/compare_python_control.py
    cargo bench -p seigyo --bench core

python-control has no exact delays, so the delay loop is compared through its 5th-order Padé model there
(seigyo keeps the delay exact; its work is not smaller).
"""
import timeit
import control
import numpy as np

def per_call(stmt, n=2000):
    return min(timeit.repeat(stmt, number=n, repeat=5)) / n

r = control.tf([2.125, 3.15], [0.25, 1.25, 1.0, 0.0])
print(f"margin_seed003_rational (python-control stability_margins): {per_call(lambda: control.stability_margins(r)) * 1e6:.1f} us")

num, den = control.pade(0.1, 5)
l = control.tf([0.8, 0.8], np.polymul([1, 0], np.polymul([0.5, 1], np.polymul([0.2, 1], [0.1, 1])))) * control.tf(num, den)
print(f"margin_4th_order_with_delay (python-control, Pade(5) model): {per_call(lambda: control.stability_margins(l), 500) * 1e6:.1f} us")

g = control.tf([1, 1], [1, 2, 3, 4, 5])
w = np.logspace(-2, 3, 1000)
print(f"freqresp_1000 (python-control frequency_response, no delay): {per_call(lambda: control.frequency_response(g, w), 500) * 1e6:.1f} us")

# Closed-loop step of exp(-0.1 s)/(0.1 s + 1) under PI (Kp = 0.8, Ti = 1), 2000 points over 5 s:
# python-control needs a rational model, here the Pade(5) approximation of the delay.
num, den = control.pade(0.1, 5)
plant = control.tf([1], [0.1, 1]) * control.tf(num, den)
pi = control.tf([0.8, 0.8], [1, 0])
cl = control.feedback(pi * plant, 1)
t = np.linspace(0, 5, 2000)
print(f"step_pi_foptd_2000_points (python-control step_response, Pade(5)): {per_call(lambda: control.step_response(cl, t), 50) * 1e6:.1f} us")

# The 10 rightmost roots: python-control can only give the poles of a Pade model (no exact delay roots).
num, den = control.pade(0.1, 10)
l4 = control.tf([0.8, 0.8], np.polymul([1, 0], np.polymul([0.5, 1], np.polymul([0.2, 1], [0.1, 1])))) * control.tf(num, den)
cl4 = control.feedback(l4, 1)
print(f"roots_10_rightmost (python-control poles of a Pade(10) model): {per_call(lambda: cl4.poles(), 200) * 1e6:.1f} us")
