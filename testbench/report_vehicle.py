#!/usr/bin/env python3
"""Plots of emb-vehicle's report (issue 20): speed, distance, clamping forces and slip against time.

Usage: /usr/bin/python3 report_vehicle.py OUT  (reads OUT/vehicle.json, writes OUT/vehicle_*.png)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after the backend is chosen)

WHEELS = ("FL", "FR", "RL", "RR")


def plot_group(stops, title, path):
    fig, ax = plt.subplots(4, 1, figsize=(9, 11), sharex=True)
    for s in stops:
        tr = s.get("trace")
        if not tr:
            continue
        t = [p["t_s"] for p in tr]
        ax[0].plot(t, [p["v_m_s"] for p in tr], label=s["name"])
        ax[1].plot(t, [p["x_m"] for p in tr], label=s["name"])
        ax[2].plot(t, [p["force_N"][0] / 1000 for p in tr], label=s["name"] + " FL")
        ax[3].plot(t, [p["slip"][0] for p in tr], label=s["name"] + " FL")
    for a, lab in zip(ax, ("speed m/s", "distance m", "clamping force FL kN", "slip FL")):
        a.set_ylabel(lab)
        a.grid(True)
    ax[0].legend(fontsize=6)
    ax[3].set_xlabel("time from the demand, s")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "vehicle.json")) as f:
        rep = json.load(f)
    stops = rep["stops"]
    plain = [s for s in stops if s["failure"] == "none" and not s["abs"] and s["surface"] == "concrete_dry"
             and s["hold_creep_m"] == 0.0 and s["laden"] and s["grade"] == 0.0 and s["speed_m_s"] < 8]
    plot_group(plain, "laden, 7 m/s, level, dry concrete: EMB (each law) and THB",
               os.path.join(out, "vehicle_emb_thb.png"))
    mud = [s for s in rep["abs"] if s.get("trace")]
    plot_group(mud, "roadway_muddy: slip control against none", os.path.join(out, "vehicle_abs.png"))
    # Every wheel's slip of each ABS stop.
    for s in mud:
        if not s["abs"]:
            continue
        fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        t = [p["t_s"] for p in s["trace"]]
        for w, name in enumerate(WHEELS):
            ax[0].plot(t, [p["slip"][w] for p in s["trace"]], label=name)
            ax[1].plot(t, [p["force_N"][w] / 1000 for p in s["trace"]], label=name)
        ax[0].set_ylabel("slip")
        ax[1].set_ylabel("clamping force kN")
        ax[0].legend()
        for a in ax:
            a.grid(True)
        fig.suptitle(s["name"])
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"vehicle_{s['name']}.png"), dpi=90)
        plt.close(fig)


if __name__ == "__main__":
    main()
