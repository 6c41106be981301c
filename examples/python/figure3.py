"""Figure 3 of the paper from Python: |x - r| and d_eps under the dissipative law (12).

Run from the repository root after scripts/build.sh:
    PYTHONPATH=build/python /usr/bin/python3 examples/python/figure3.py [out.png]
Needs python3-numpy and python3-matplotlib (Debian).
"""
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import hytrack

# %% Run the paper's Section V scenario (the embedded default) for the dissipative law.
out = hytrack.run(controllers=["dissipative", "pd"])
arc = out["runs"]["dissipative"]["arc"]
summary = out["runs"]["dissipative"]["summary"]
print(summary["narrative"])

# %% Figure 3: the Euclidean error peaks at every impact-time mismatch; d_eps converges.
fig, ax = plt.subplots(figsize=(9, 4.5))
ax.semilogy(arc["t"], arc["e_euclid"], lw=1.0, label=r"$|x - r|$")
ax.semilogy(arc["t"], arc["d_eps"], lw=2.0, label=r"$d_\varepsilon(r, x)$")
pd = out["runs"]["pd"]["arc"]
ax.semilogy(pd["t"], pd["d_eps"], lw=1.0, ls="--", label=r"$d_\varepsilon$ under PD")
ax.set_xlabel("t [s]")
ax.set_ylabel("tracking error")
ax.set_title("Figure 3: tracking error measures under the dissipative law (12)")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()
path = sys.argv[1] if len(sys.argv) > 1 else "figure3.png"
fig.savefig(path, dpi=120)
print("wrote", path)
