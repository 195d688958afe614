#!/usr/bin/python3
"""Cross-checks dptune's closed loop against an independent implementation in SciPy
(bench/peers/closed_loop.py: the same equations written again with full matrices, integrated by
solve_ivp's RK45 and DOP853). Both use Dormand-Prince 5(4), then DOP853, at rtol 1e-6 / atol 1e-9,
so the ISE must agree to the integration tolerance: 1e-6 relative is the bound (they agree to
~1e-11 in practice, because both drivers use the same error norms and step-size rules); and the
accepted steps must be as many.

usage: scipy_crosscheck.py DPTUNE_BIN    (exit 77 = skipped: SciPy is not installed)
"""
import json
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np  # noqa: F401
    from scipy.integrate import solve_ivp
except ImportError:
    if os.environ.get("CI") == "true":
        print("FAIL: python3-scipy is not installed, and CI installs every tool")
        sys.exit(1)
    print("SKIP: python3-scipy is not installed")
    sys.exit(77)

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench", "peers"))
import closed_loop  # noqa: E402


# Relative bounds on dptune vs SciPy. 1e-6, the integration tolerance, but for DOP853's IAE: its
# integrand |e| has a kink where each error component crosses zero, and there one accept/reject
# decision that falls the other way (the two sum their error norms in other orders) moves the IAE
# by the method's own IAE error. Measured at K_q = (0.5, 3, 7) against DOP853 at rtol 1e-12:
# dptune's DOP853 IAE is off by 9.9e-6, SciPy's by 7.4e-6 (its RK45 by 4.6e-6), and the two
# 2.5e-6 apart. 1e-5 bounds that, 4x the difference seen.
BOUND = {(m, k): 1e-6 for m in ("RK45", "DOP853") for k in ("ise", "iae", "effort")}
BOUND["DOP853", "iae"] = 1e-5


def main():
    binary = sys.argv[1]
    failures = 0
    checks = 0
    # The paper's config with integrator { kind: DOP853 }: dptune's DOP853 against SciPy's.
    paper = os.path.join(os.path.dirname(__file__), "..", "..", "configs", "paper.textproto")
    with open(paper) as f:
        text = f.read()
    assert "kind: DORMAND_PRINCE" in text
    with tempfile.TemporaryDirectory() as tmp:
        dop853 = os.path.join(tmp, "dop853.textproto")
        with open(dop853, "w") as f:
            f.write(text.replace("kind: DORMAND_PRINCE", "kind: DOP853"))
        for method, config in (("RK45", paper), ("DOP853", dop853)):
            for kq in ([1, 1, 1], [10, 10, 10], [0.5, 3, 7]):
                gains = ",".join(f"kq{i + 1}={v}" for i, v in enumerate(kq))
                out = subprocess.run([binary, "simulate", "--json", "-c", config, "--gains", gains],
                                     check=True, capture_output=True, text=True).stdout
                ours = json.loads(out)
                x0 = np.zeros(13)
                x0[0:3] = [-10, -10, 4]
                sol = solve_ivp(closed_loop.rhs, (0, 1500), x0, method=method, rtol=1e-6,
                                atol=1e-9, args=(np.array(kq, dtype=float),))
                for key, index in (("ise", 9), ("iae", 10), ("effort", 12)):
                    theirs = sol.y[index, -1]
                    rel = abs(ours[key] - theirs) / abs(theirs)
                    status = "ok" if rel < BOUND[method, key] else "MISMATCH"
                    checks += 1
                    failures += status != "ok"
                    print(f"{method} kq={kq} {key}: dptune {ours[key]:.10g} scipy {theirs:.10g} "
                          f"rel {rel:.2e} {status}")
                # The same step rule: the same accepted steps (SciPy's sol.t holds each); for
                # DOP853 within 1 % (a near-tie of accept/reject can fall the other way).
                steps = len(sol.t) - 1
                slack = 0 if method == "RK45" else max(1, steps // 100)
                status = "ok" if abs(ours["steps"] - steps) <= slack else "MISMATCH"
                checks += 1
                failures += status != "ok"
                print(f"{method} kq={kq} steps: dptune {ours['steps']} scipy {steps} {status}")
    print(f"{checks - failures} passed, {failures} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
