# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # posture-opt from Python
#
# Analyse a posture, optimise it, walk the nominal and the optimal posture and plot the DRMSI along both walks.
# Runs as a notebook (`jupytext --to notebook examples/notebook.py`) or as a script from the repository root:
#
#     python examples/notebook.py [--problem problems/even.json] [--out out/notebook]
#
# Needs `pip install ./python matplotlib`. Units: m, rad, s; K_p in N/m.

# %%
import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, not a window, when run as a script
import matplotlib.pyplot as plt
import numpy as np

import posture_opt as po

args = argparse.ArgumentParser(description="posture-opt from Python: analyse, solve, walk, plot")
args.add_argument("--problem", default="problems/even.json")
args.add_argument("--out", default="out/notebook")
args.add_argument("--gain", default="20,290,1050", help="K_p = diag[k_x, k_y, k_z], N/m")
opts = args.parse_args([] if "ipykernel" in sys.modules else None)
gain = tuple(float(g) for g in opts.gain.split(","))
out = Path(opts.out)
out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Analyse the nominal posture

# %%
problem = po.Problem.load(opts.problem)
a = problem.analyze()
print(f"{problem.name}: DRMSI = {a.drmsi:.3f}   (σ in {a.sigma_unit})")
for name, sigma, rank, v in zip(a.links, a.sigma, a.ranks, a.weighted_volumes):
    print(f"  {name:<12} σ = {sigma[0]:.3e}, {sigma[1]:.3e}   rank {rank}   a·V = {v:.4g}")

# %% [markdown]
# ## Optimise it

# %%
s = problem.solve()
print(f"{s.status} after {s.iterations} iterations: DRMSI {s.nominal['drmsi']:.1f} → {s.drmsi:.1f}, "
      f"waist height {s.nominal['waist_height']:.4f} → {s.optimal['waist_height']:.4f} m")

# %% [markdown]
# ## Walk both postures and plot the DRMSI over time

# %%
walks = {p: problem.simulate(p, gain=gain) for p in ("nominal", "optimal")}
fig, ax = plt.subplots(figsize=(9, 4.5), dpi=110)
for label, colour in (("nominal", "tab:blue"), ("optimal", "tab:red")):
    ts = walks[label].timeseries
    summary = walks[label].summary
    mean = summary["drmsi"]["all"]["mean"]
    ax.plot(ts["t"], ts["drmsi"], color=colour, lw=1.2,
            label=f"{label}: mean {mean:.4g}, {summary['steps_completed']}/{summary['steps_planned']} steps")
    ax.axhline(mean, color=colour, lw=0.8, ls="--")
ax.set_yscale("log")
ax.set_xlabel("time t [s]")
ax.set_ylabel("DRMSI (log scale)")
ax.set_title(f"{problem.name}: DRMSI along the walk, K_p = diag{list(gain)} N/m")
ax.grid(True, which="both", alpha=0.3)
ax.legend(loc="center right")  # the empty band between the two curves
fig.tight_layout()
png = out / "drmsi_over_time.png"
fig.savefig(png)
ratio = walks["optimal"].summary["drmsi"]["all"]["mean"] / walks["nominal"].summary["drmsi"]["all"]["mean"]
print(f"optimal / nominal mean DRMSI along the walk: {ratio:.1f}; wrote {png}")
assert np.isfinite(ratio)
