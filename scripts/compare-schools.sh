#!/usr/bin/env bash
# The comparison of the two schools on the paper's example: law (12) and PD against
# reference spreading and the hybrid PD. Runs every experiment of the manual's page "The other
# school" into OUT (default out/schools), renders its figures and prints its tables (Markdown).
# Needs a build (scripts/build.sh). About a minute on two cores.
set -euo pipefail
cd "$(dirname "$(readlink -f "$0")")/.."
out=${1:-out/schools}
hytrack=./build/apps/hytrack
scenario=examples/scenarios/schools.yaml
strong=(--set gains.kp=4 --set gains.kd=4 --set gains.P=synthesize)  # poles at -2, -2
mkdir -p "$out"
run() { echo "+ $*" >&2; "$@" > /dev/null; }

# The paper's gains (k_p, k_d) = (0.2, 0.4) and a stronger pair, x(0) = (2, 10), 30 s.
run $hytrack simulate $scenario --out "$out/paper"
run $hytrack simulate $scenario --out "$out/strong" "${strong[@]}"
# Regions of attraction, 26 x 26 (t_end = 28.5 lies between two impacts).
run $hytrack sweep --scenario $scenario --x1 0:5:26 --x2 -5:15:26 -j2 --set t_end=28.5:28.5:1 --out "$out/roa"
run $hytrack sweep --scenario $scenario --x1 0:5:26 --x2 -5:15:26 -j2 --set t_end=28.5:28.5:1 \
  "${strong[@]}" --out "$out/roa_strong"
# Robustness at x(0) = (2, 10) with the stronger gains, one key at a time.
run $hytrack sweep --scenario $scenario -j2 "${strong[@]}" --set implementation.sample_period=0.001:0.05:50 \
  --out "$out/sample_period"
run $hytrack sweep --scenario $scenario -j2 "${strong[@]}" --set implementation.sample_period=0.001:0.001:1 \
  --set implementation.delay=0:0.001:11 --out "$out/delay"
for law in reference-spreading hybrid-pd; do
  run $hytrack sweep --scenario $scenario -j2 "${strong[@]}" --controllers dissipative,$law \
    --set controllers.$law.detection_delay=0:0.05:26 --out "$out/detection_$law"
done
run $hytrack sweep --scenario $scenario -j2 "${strong[@]}" --set implementation.sample_period=0.001:0.001:1 \
  --set implementation.noise_std=0:0.1:11 --set implementation.seed=1:1:1 --out "$out/noise"
run $hytrack sweep --scenario $scenario -j2 "${strong[@]}" --set implementation.u_max=2:40:39 --out "$out/u_max"
# A wrong ε: the plant's ε differs from the 0.5 that (15), (14) and the laws assume.
run $hytrack sweep --scenario $scenario -j2 "${strong[@]}" --set reference.source=analytic \
  --set plant.restitution=0.3:0.7:17 --out "$out/plant_eps"

# The error each law feeds back (paper's gains), from its CSV: PD x − r; law (12) x − r, x + r/ε
# or x + εr by its mode; the spreading laws x − ρ, ρ the extended reference of their mode (the
# parabolas of (15) continued: G = 10, ε = 1/2, v = 5, impacts at 3k).
/usr/bin/python3 - "$out" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
out = sys.argv[1]
G, EPS, V, T = 10.0, 0.5, 5.0, 3.0
def ante(tk, t):  # the flight ending at t_k, continued
    s = t - tk
    return (-V / EPS * s - 0.5 * G * s * s, -V / EPS - G * s)
def post(tk, t):  # the flight starting at t_k, run backwards
    s = t - tk
    return (V * s - 0.5 * G * EPS * EPS * s * s, V - G * EPS * EPS * s)
fig, ax = plt.subplots(figsize=(10, 4.5))
for law, colour in (("pd", "tab:purple"), ("dissipative", "tab:green"), ("reference-spreading", "tab:blue")):
    t, e = [], []
    for row in csv.DictReader(open(f"{out}/paper/{law}.csv")):
        tt, jr, mode = float(row["t"]), int(row["j_r"]), int(row["mode"])
        r = (float(row["r1"]), float(row["r2"]))
        x = (float(row["x1"]), float(row["x2"]))
        rho = r
        if law == "dissipative" and mode == 1:
            rho = (-r[0] / EPS, -r[1] / EPS)
        elif law == "dissipative" and mode == 2:
            rho = (-EPS * r[0], -EPS * r[1])
        elif law == "reference-spreading" and mode in (1, 3):
            rho = ante(T * jr, tt)
        elif law == "reference-spreading" and mode == 2:
            rho = post(T * (jr + 1), tt)
        t.append(tt)
        e.append(max(1e-16, ((x[0] - rho[0]) ** 2 + (x[1] - rho[1]) ** 2) ** 0.5))
    ax.semilogy(t, e, color=colour, lw=1.2, label=law)
ax.set_xlabel("t [s]")
ax.set_ylabel("|error the law feeds back| (m and m/s)")
ax.set_title("the error each law regulates: PD x − r; (12) x − r, x + r/ε, x + εr; reference spreading x − ρ")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(f"{out}/feedback_error.png", dpi=100)
PY

/usr/bin/python3 - "$out" <<'PY'
import csv, json, math, sys
out = sys.argv[1]

def fmt(v, digits=2):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{digits}e}" if isinstance(v, float) else str(v)

for name, title in (("paper", "paper's gains (0.2, 0.4)"), ("strong", "gains (4, 4)")):
    summary = json.load(open(f"{out}/{name}/summary.json"))
    print(f"\n**x(0) = (2, 10), {title}, 30 s**\n")
    print("| law | verdict | d_eps(30) | d_eps_ultimate | converged by [s] | max / last impact mismatch [s] | max \\|u\\| asked |")
    print("|---|---|---|---|---|---|---|")
    for c in summary["controllers"]:
        ttc = c.get("time_to_converge")
        print(f"| {c['name']} | {c['verdict']} | {fmt(c['d_eps_final'])} | {fmt(c['d_eps_ultimate'])} | "
              f"{'-' if ttc is None else f'{ttc:.0f} (extrapolated)'} | "
              f"{fmt(c['max_impact_mismatch'])} / {fmt(c['last_impact_mismatch'])} | {c['u_requested_max']:.1f} |")

print("\n**Region of attraction, 26 x 26 initial states at t = 28.5: converged / converging / stuck "
      "(the verdicts of summary.json)**\n")
print("| law | paper's gains | gains (4, 4) |")
print("|---|---|---|")
counts = {}
for name in ("roa", "roa_strong"):
    for row in csv.DictReader(open(f"{out}/{name}/sweep.csv")):
        c = counts.setdefault(row["controller"], {}).setdefault(name, {})
        c[row["verdict"]] = c.get(row["verdict"], 0) + 1
def verdicts(c):
    return " / ".join(str(c.get(v, 0)) for v in ("converged", "converging", "stuck"))
for law, c in counts.items():
    print(f"| {law} | {verdicts(c.get('roa', {}))} | {verdicts(c.get('roa_strong', {}))} |")

def curve(name, key):
    rows = list(csv.DictReader(open(f"{out}/{name}/sweep.csv")))
    laws = {}
    for r in rows:
        laws.setdefault(r["controller"], []).append((float(r[key]), r))
    return laws

def tracks(r):  # the README's rule: d_eps_ultimate <= 1 % of max(1, d_eps(0))
    return float(r["d_eps_ultimate"]) <= 0.01 * max(1.0, float(r["d_eps_initial"]))

print("\n**Robustness with gains (4, 4) at x(0) = (2, 10): the values at which the law tracks "
      "(d_eps_ultimate <= 0.01 max(1, d_eps(0))), the range from the nominal value over which "
      "every value tracks, and the largest d_eps_ultimate over that range**\n")
print("| key | " + " | ".join(counts) + " |")
print("|---" * (len(counts) + 1) + "|")
for name, key, label in (("sample_period", "implementation.sample_period", "sample period h [s]"),
                         ("delay", "implementation.delay", "delay d at h = 1 ms [s]"),
                         ("noise", "implementation.noise_std", "noise σ at h = 1 ms"),
                         ("u_max", "implementation.u_max", "input bound u_max (from 40 down)")):
    laws = curve(name, key)
    cells = []
    for law in counts:
        pts = sorted(laws.get(law, []), key=lambda p: p[0], reverse=(name == "u_max"))
        run, worst = [], 0.0
        for v, r in pts:
            if not tracks(r):
                break
            run.append(v)
            worst = max(worst, float(r["d_eps_ultimate"]))
        n = sum(tracks(r) for v, r in pts)
        span = "none" if not run else f"{min(run):g}..{max(run):g}"
        cells.append(f"{n}/{len(pts)}; {span}" + (f" ({worst:.1e})" if run else ""))
    print(f"| {label} | " + " | ".join(cells) + " |")
cells = []
laws_eps = curve("plant_eps", "plant.restitution")
for law in counts:
    pts = sorted(laws_eps.get(law, []), key=lambda p: p[0])
    ok = [v for v, r in pts if tracks(r)]
    worst = max((float(r["d_eps_ultimate"]) for v, r in pts if tracks(r)), default=0.0)
    cells.append(f"{len(ok)}/{len(pts)}" + (f"; {min(ok):g}..{max(ok):g} ({worst:.1e})" if ok else ""))
print("| plant's ε (the model's: 0.5) | " + " | ".join(cells) + " |")
for law in ("reference-spreading", "hybrid-pd"):
    laws = curve(f"detection_{law}", f"controllers.{law}.detection_delay")
    pts = sorted(laws[law], key=lambda p: p[0])
    ok = [v for v, r in pts if tracks(r)]
    worst = max(float(r["d_eps_ultimate"]) for v, r in pts)
    first_fail = next((v for v, r in pts if not tracks(r)), None)
    print(f"\n{law}, detection delay 0..0.05 s: tracks at {len(ok)} of {len(pts)} values, "
          f"every value below {first_fail:g} s; the largest d_eps_ultimate is {worst:.2e}")
PY
