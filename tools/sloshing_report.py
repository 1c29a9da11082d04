#!/usr/bin/python3
"""Sloshing and moving-tank validation report (the prescribed-motion issue's figures).

Runs, each with its wall time beside its error:
  1. free:  the 2D tank (L = 0.5 m, h = 0.15 m) released from a tilted surface (scenarios/
            sloshing-free-2d.toml): the period of the right-wall gauge against the first linear
            sloshing mode, omega1^2 = g k tanh(k h), k = pi / L;
  2. surge: forced surge x = A sin(omega t), A = 0.01 m, omega = 0.7 omega1 (scenarios/
            sloshing-surge-2d.toml): the right-wall gauge against linear potential theory
            (Faltinsen 1978, the modal series below), amplitude per forcing period, and a plot;
  3. translation: the hydrostatic tank (scenarios/hydrostatic-90-2d.toml, l0 = 0.005 m, 3 s) moving
            at a constant 0.2 m/s, against the same tank at rest: bottom probe in the tank frame;
  4. acceleration: the sloshing tank brought over 3 s (3.2 T1) to a uniform 1 m/s^2 along x,
            then held: the free-surface tilt against tan(theta) = a / g;
  5. weight: the tank at rest (run 3's baseline): the wall load against the water's weight.
About 35 minutes on 2 cores. Writes DIR/sloshing.md, DIR/sloshing.json and DIR/*.png.

Linear theory of the surge (tank frame, x from the tank's centre, impulsive start of x_T = A sin wt,
after which the fluid moves with the tank): eta(x, t) = -(1/g) [sum_n a_n'(t) sin(k_n x) - A w^2
sin(wt) x], n odd, k_n = n pi / L, w_n^2 = g k_n tanh(k_n h), b_n = 4 (-1)^((n-1)/2) / (L k_n^2),
a_n(t) = b_n A w^3 / (w_n^2 - w^2) (cos wt - cos w_n t).

Usage: tools/sloshing_report.py [--out DIR] [--slosh PATH] [--threads N] [--quick]
Runs under Debian's /usr/bin/python3 (numpy, matplotlib).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
G = 9.81
L, H = 0.5, 0.15  # m, the sloshing tank and its water depth
K1 = math.pi / L
W1 = math.sqrt(G * K1 * math.tanh(K1 * H))
T1 = 2 * math.pi / W1


def run(args, scene_text_or_path, out, sets=()):
    """Runs slosh on a scene file (or a scene text written beside the run) and returns its summary."""
    os.makedirs(args.out, exist_ok=True)
    if scene_text_or_path.endswith(".toml") and os.path.exists(scene_text_or_path):
        scene = scene_text_or_path
    else:
        scene = out + ".toml"
        with open(scene, "w") as f:
            f.write(scene_text_or_path)
    cmd = [args.slosh, "run", scene, "--out", out, "-q"] + [a for s in sets for a in ("--set", s)]
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    print("running:", " ".join(cmd), flush=True)
    rc = subprocess.call(cmd)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    s["exit_status"] = rc
    return s


def probes(run_dir):
    d = np.genfromtxt(os.path.join(run_dir, "probes.csv"), delimiter=",", names=True, deletechars="")
    return d


def surge_theory(t, x_from_centre, A, w, modes=200):
    eta = A * w * w * np.sin(w * t) * x_from_centre
    for n in range(1, 2 * modes, 2):
        k = n * math.pi / L
        wn = math.sqrt(G * k * math.tanh(k * H))
        b = 4 * (-1) ** ((n - 1) // 2) / (L * k * k)
        c = b * A * w ** 3 / (wn * wn - w * w)
        eta -= c * (-w * np.sin(w * t) + wn * np.sin(wn * t)) * math.sin(k * x_from_centre)
    return eta / G


# A gauge at coarse l0 reads the surface in steps and jitters about zero, so a plain sign change
# counts several crossings per period (l0 = 0.01 m: T = 0.41 s against 0.9 s). A crossing counts
# only after the signal has been below -HYSTERESIS times its typical amplitude (the 90th
# percentile of |e|) since the last one: jitter smaller than that cannot add one.
HYSTERESIS = 0.25


def without_third_mode(t, e):
    """The gauge's record averaged over one period of the third mode (linear theory), centred: that
    nulls the third mode, which the tilted start excites and which at l0 = 0.01 m puts extra
    crossings into every period, and keeps the first mode's phase (its amplitude falls to 0.64).
    Returns the times and values where the whole window lies inside the record."""
    k3 = 3 * math.pi / L
    T3 = 2 * math.pi / math.sqrt(G * k3 * math.tanh(k3 * H))
    dt = float(np.median(np.diff(t)))
    n = max(1, int(round(T3 / dt)))
    if n >= len(e):
        return t, e
    kernel = np.ones(n) / n
    smooth = np.convolve(e, kernel, mode="valid")
    return t[(n - 1) // 2:(n - 1) // 2 + len(smooth)], smooth


def upward_crossings(t, e):
    h = HYSTERESIS * np.nanpercentile(np.abs(e), 90)
    crossings, armed = [], False
    for i in range(len(e) - 1):
        if e[i] < -h:
            armed = True
        if armed and e[i] < 0 <= e[i + 1]:
            crossings.append(t[i] - e[i] * (t[i + 1] - t[i]) / (e[i + 1] - e[i]))
            armed = False
    return np.array(crossings)


def first_mode_period(t, e):
    """The first mode's period from a gauge record after the start (t > 0.2 s): the mean spacing
    of its upward crossings once the third mode is averaged out. Returns (period, periods counted);
    NaN when fewer than two crossings remain."""
    tc = upward_crossings(*without_third_mode(t[t > 0.2], e[t > 0.2]))
    return ((tc[-1] - tc[0]) / (len(tc) - 1) if len(tc) >= 2 else float("nan")), max(len(tc) - 1, 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "runs", "sloshing-report"))
    ap.add_argument("--slosh", default=os.path.join(ROOT, "build", "release", "slosh"))
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--quick", action="store_true", help="short, coarse runs (a smoke test of the tool)")
    args = ap.parse_args()
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    os.makedirs(args.out, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    l0 = "0.01" if args.quick else "0.005"
    rows = []

    # 1. Free oscillation.
    end = 2.5 if args.quick else 6.0
    d_free = os.path.join(args.out, "free")
    s = run(args, os.path.join(ROOT, "scenarios", "sloshing-free-2d.toml"), d_free,
            [f"simulation.l0={l0}", f"simulation.end_time={end}"])
    p = probes(d_free)
    t, e = p["time"], p["gauge_right"]
    e = e - np.nanmean(e[t > 0.5])
    period, periods = first_mode_period(t, e)
    rows.append({"case": "free oscillation (2D)", "l0_m": float(l0), "particles": s["particles"], "steps": s["steps"],
                 "wall_time_s": round(s["wall_time_s"], 1), "us_per_particle_step": round(s["us_per_particle_step"], 2),
                 "measured": f"T = {period:.4f} s over {periods} periods", "theory": f"T1 = {T1:.4f} s",
                 "error_pct": round(100 * abs(period - T1) / T1, 2), "target": "2 %", "particles_lost": s["particles_lost"]})
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, e * 1000, lw=1, label="gauge 1 cm from the right wall")
    ax.set_xlabel("time (s)"); ax.set_ylabel("elevation about the mean (mm)")
    ax.set_title(f"Free sloshing: T = {period:.4f} s, linear theory T1 = {T1:.4f} s")
    ax.grid(alpha=0.3); ax.legend(); fig.tight_layout(); fig.savefig(os.path.join(args.out, "free.png"), dpi=110)

    # 2. Forced surge against linear theory.
    A, Tf = 0.01, 1.332
    w = 2 * math.pi / Tf
    end = 2.0 if args.quick else 6.0
    d_surge = os.path.join(args.out, "surge")
    s = run(args, os.path.join(ROOT, "scenarios", "sloshing-surge-2d.toml"), d_surge,
            [f"simulation.l0={l0}", f"simulation.end_time={end}"])
    p = probes(d_surge)
    t = p["time"]
    # The antisymmetric part of the two end gauges, (eta_right - eta_left) / 2: linear theory's surge
    # response is antisymmetric (eta_left = -eta_right), and this cancels any symmetric change of the
    # mean level (the square seed's first-second expansion towards the close-packed reference).
    e = 0.5 * (p["gauge_right"] - p["gauge_left"])
    e = e - e[0]
    theory = surge_theory(t, 0.485 - 0.25, A, w)
    ratios = []
    for k in range(int(t[-1] / Tf)):
        m = (t >= k * Tf) & (t < (k + 1) * Tf)
        ratios.append(float(np.nanmax(np.abs(e[m])) / np.max(np.abs(theory[m]))))
    worst = max(abs(r - 1) for r in ratios)
    rows.append({"case": "forced surge (2D), A = 1 cm, w = 0.7 w1", "l0_m": float(l0), "particles": s["particles"],
                 "steps": s["steps"], "wall_time_s": round(s["wall_time_s"], 1),
                 "us_per_particle_step": round(s["us_per_particle_step"], 2),
                 "measured": "peak abs(eta) per period / theory: " + ", ".join(f"{r:.3f}" for r in ratios),
                 "theory": "linear (Faltinsen 1978)", "error_pct": round(100 * worst, 1), "target": "10 %",
                 "particles_lost": s["particles_lost"]})
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, e * 1000, lw=1, label="slosh, gauges 1.5 cm from the walls: (right - left) / 2")
    ax.plot(t, theory * 1000, "k--", lw=1, label="linear theory (Faltinsen 1978)")
    ax.set_xlabel("time (s)"); ax.set_ylabel("wave elevation (mm)")
    ax.set_title(f"Surge A = {A} m, T = {Tf} s (w = 0.7 w1), l0 = {l0} m")
    ax.grid(alpha=0.3); ax.legend(); fig.tight_layout(); fig.savefig(os.path.join(args.out, "surge.png"), dpi=110)

    # 3. + 5. Uniform translation against rest, and the weight: l0 = 0.005 m, 3 s (at l0 = 0.01 m the
    # settled bulk is 2-3 % under hydrostatic, which both comparisons inherit; docs/validation.md).
    end = 1.5 if args.quick else 3.0
    base = open(os.path.join(ROOT, "scenarios", "hydrostatic-90-2d.toml")).read()
    force = '\n[[probes]]\nname = "tank_load"\nkind = "force"\nwall = "tank"\n'
    tank_probe = '\n[[probes]]\nname = "bottom_tank"\nkind = "pressure"\nframe = "tank"\nposition = [0.3, 0.0]\n'
    moving = base + force + tank_probe + '\n[walls.motion]\nkind = "constant_velocity"\ndirection = [1.0, 0.0]\nspeed = 0.2\n'
    # [walls.motion] after [[probes]] would bind to the last [[walls]]: TOML's rule for sub-tables.
    d_rest = os.path.join(args.out, "rest")
    d_move = os.path.join(args.out, "translating")
    l0h = "0.02" if args.quick else "0.005"
    s_rest = run(args, base + force, d_rest, [f"simulation.l0={l0h}", f"simulation.end_time={end}"])
    s_move = run(args, moving, d_move, [f"simulation.l0={l0h}", f"simulation.end_time={end}"])
    pr, pm = probes(d_rest), probes(d_move)
    win_r = pr["time"] >= end - 0.5
    win_m = pm["time"] >= end - 0.5
    rest_p = float(np.mean(pr["bottom_centre"][win_r]))
    move_p = float(np.mean(pm["bottom_tank"][win_m]))
    rows.append({"case": "uniform translation 0.2 m/s (2D), bottom probe in the tank frame", "l0_m": float(l0h),
                 "particles": s_move["particles"], "steps": s_move["steps"], "wall_time_s": round(s_move["wall_time_s"], 1),
                 "us_per_particle_step": round(s_move["us_per_particle_step"], 2),
                 "measured": f"{move_p:.1f} Pa moving, {rest_p:.1f} Pa at rest (mean over the last 0.5 s)",
                 "theory": "the tank at rest", "error_pct": round(100 * abs(move_p - rest_p) / rest_p, 2), "target": "1 %",
                 "particles_lost": s_move["particles_lost"]})
    weight = s_rest["particles"] * 1000.0 * float(l0h) ** 2 * G
    fy = float(np.mean(pr["tank_load.fy"][win_r]))
    rows.append({"case": "wall load at rest (2D): floor force against weight", "l0_m": float(l0h),
                 "particles": s_rest["particles"], "steps": s_rest["steps"], "wall_time_s": round(s_rest["wall_time_s"], 1),
                 "us_per_particle_step": round(s_rest["us_per_particle_step"], 2),
                 "measured": f"F_y = {fy:.2f} N/m (mean over the last 0.5 s)", "theory": f"-M g = {-weight:.2f} N/m",
                 "error_pct": round(100 * abs(fy + weight) / weight, 2), "target": "2 %",
                 "particles_lost": s_rest["particles_lost"]})

    # 4. Uniform acceleration: the tilted surface.
    a, ramp = 1.0, 3.0
    end = 3.0 if args.quick else 6.0
    slosh = open(os.path.join(ROOT, "scenarios", "sloshing-free-2d.toml")).read().replace("surface_slope = 0.04", "surface_slope = 0.0")
    gauges = ('\n[[probes]]\nname = "g_back"\nkind = "wave_gauge"\nframe = "tank"\nstart = [0.05, 0.02]\nend = [0.05, 0.33]\n'
              '\n[[probes]]\nname = "g_front"\nkind = "wave_gauge"\nframe = "tank"\nstart = [0.45, 0.02]\nend = [0.45, 0.33]\n')
    accel = (slosh + gauges + f'\n[walls.motion]\nkind = "constant_acceleration"\ndirection = [1.0, 0.0]\n'
             f'acceleration = {a}\nramp = {ramp}\n')
    # The slosh-free scene's own gauges are world-fixed; the tank leaves them, they read NaN.
    d_acc = os.path.join(args.out, "accelerating")
    s = run(args, accel, d_acc, [f"simulation.l0={l0}", f"simulation.end_time={end}"])
    p = probes(d_acc)
    win = p["time"] >= end - 1.0
    slope = float(np.nanmean((p["g_back"][win] - p["g_front"][win]) / 0.4))
    theta, theta_theory = math.degrees(math.atan(slope)), math.degrees(math.atan(a / G))
    rows.append({"case": f"uniform acceleration {a} m/s^2 after a {ramp} s ramp (2D)", "l0_m": float(l0), "particles": s["particles"],
                 "steps": s["steps"], "wall_time_s": round(s["wall_time_s"], 1),
                 "us_per_particle_step": round(s["us_per_particle_step"], 2),
                 "measured": f"theta = {theta:.2f} deg (gauges 0.4 m apart, mean over the last 1 s)",
                 "theory": f"atan(a/g) = {theta_theory:.2f} deg", "error_pct": f"{abs(theta - theta_theory):.2f} deg",
                 "target": "2 deg", "particles_lost": s["particles_lost"]})
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(p["time"], np.degrees(np.arctan((p["g_back"] - p["g_front"]) / 0.4)), lw=1, label="surface tilt from two tank-frame gauges")
    ax.axhline(theta_theory, color="k", ls="--", lw=1, label="atan(a/g)")
    ax.set_xlabel("time (s)"); ax.set_ylabel("tilt (deg)"); ax.grid(alpha=0.3); ax.legend()
    fig.tight_layout(); fig.savefig(os.path.join(args.out, "acceleration.png"), dpi=110)

    # Whether each error is within its target (both "1.2" or "1.2 deg": the number first).
    for r in rows:
        error, target = float(str(r["error_pct"]).split()[0]), float(str(r["target"]).split()[0])
        r["met"] = "yes" if error <= target else "no"
    with open(os.path.join(args.out, "sloshing.json"), "w") as f:
        json.dump(rows, f, indent=1)
    keys = ["case", "l0_m", "particles", "steps", "wall_time_s", "us_per_particle_step", "measured", "theory", "error_pct",
            "target", "met", "particles_lost"]
    with open(os.path.join(args.out, "sloshing.md"), "w") as f:
        f.write(f"Sloshing tank L = {L} m, h = {H} m: omega1 = {W1:.4f} rad/s, T1 = {T1:.4f} s.\n\n")
        f.write("| " + " | ".join(keys) + " |\n|" + "---|" * len(keys) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(r[k]) for k in keys) + " |\n")
    print(open(os.path.join(args.out, "sloshing.md")).read())
    return 0 if all(r["particles_lost"] == 0 for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
