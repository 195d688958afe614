#!/usr/bin/python3
"""Cross-checks dptune's closed loop against an independent implementation in SciPy
(bench/peers/closed_loop.py: the same equations written again with full matrices, integrated by
solve_ivp's RK45). Both use Dormand-Prince 5(4) at rtol 1e-6 / atol 1e-9, so the ISE must agree to
the integration tolerance: 1e-6 relative is the bound (they agree to ~1e-11 in practice, because
both drivers use the same RMS error norm and step-size rule).

usage: scipy_crosscheck.py DPTUNE_BIN    (exit 77 = skipped: SciPy is not installed)
"""
import json
import os
import subprocess
import sys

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


def main():
    binary = sys.argv[1]
    failures = 0
    for kq in ([1, 1, 1], [10, 10, 10], [0.5, 3, 7]):
        gains = ",".join(f"kq{i + 1}={v}" for i, v in enumerate(kq))
        out = subprocess.run([binary, "simulate", "--json", "--gains", gains], check=True,
                             capture_output=True, text=True).stdout
        ours = json.loads(out)
        x0 = np.zeros(13)
        x0[0:3] = [-10, -10, 4]
        sol = solve_ivp(closed_loop.rhs, (0, 1500), x0, method="RK45", rtol=1e-6, atol=1e-9,
                        args=(np.array(kq, dtype=float),))
        for key, index in (("ise", 9), ("iae", 10), ("effort", 12)):
            theirs = sol.y[index, -1]
            rel = abs(ours[key] - theirs) / abs(theirs)
            status = "ok" if rel < 1e-6 else "MISMATCH"
            failures += status != "ok"
            print(f"kq={kq} {key}: dptune {ours[key]:.10g} scipy {theirs:.10g} rel {rel:.2e} {status}")
    print(f"{3 * 3 - failures} passed, {failures} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
