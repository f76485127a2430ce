"""The thermal part of the emb-bench compare report (issue 15 items 3-4): per parameter set, how long
each force can be held before derating, the derated current and force, the winding's peak, and the
over-temperature check, with a plot of force, current and winding temperature per thermal scenario.
Imported by report.py (same folder); matplotlib from Debian's python3-matplotlib."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _fmt(v, unit="", digits=1):
    return "-" if v is None else f"{v:.{digits}f}{unit}"


def _plot(out, set_name, scenario, runs, read_trace):
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for r in runs:
        tr = read_trace(os.path.join(out, r["trace"]))
        label = r["controller"]
        axes[0].plot(tr["t_s"], [v / 1000 for v in tr["force_N"]], lw=1.2, label=label)
        axes[1].plot(tr["t_s"], [abs(v) for v in tr["i_q_A"]], lw=1.0, label=f"|i_q| {label}")
        axes[1].plot(tr["t_s"], tr["current_limit_A"], "--", lw=1.0, label=f"limit {label}")
        axes[2].plot(tr["t_s"], tr["winding_C"], lw=1.2, label=f"winding {label}")
        axes[2].plot(tr["t_s"], tr["winding_measured_C"], ":", lw=1.0, label=f"NTC {label}")
        for f in r.get("faults", []):
            for a in axes:
                a.axvline(f["t_s"], color="r", lw=0.8, alpha=0.6)
    for level, text in ((125, "derating starts"), (145, "continuous rating"), (155, "trip (class F)")):
        axes[2].axhline(level, color="grey", lw=0.7, ls="--")
        axes[2].text(0, level + 1, text, fontsize=7, color="grey")
    axes[0].set_ylabel("clamping force (kN)")
    axes[0].set_title(f"{scenario} on {set_name}")
    axes[1].set_ylabel("current (A)")
    axes[2].set_ylabel("temperature (C)")
    axes[2].set_xlabel("time (s)")
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    name = f"plot_{set_name}_{scenario}.png"
    fig.savefig(os.path.join(out, name), dpi=90)
    plt.close(fig)
    return name


def thermal_section(out, runs, set_name, read_trace):
    """Markdown lines for one parameter set's thermal runs (runs with thermal_run true)."""
    mine = [r for r in runs if r["param_set"] == set_name and r.get("thermal_run")]
    if not mine:
        return []
    md = [f"### Thermal protection on `{set_name}`", "",
          "Winding model and derating: plant/PARAMETERS.md 'Winding thermal model', spec/safety_concept.md "
          "'Thermal protection'. The current limit falls linearly from the cascade's limit at 125 C (NTC) to "
          "the motor's continuous rating at 145 C; OVER_TEMPERATURE (BRIDGE_OFF) above 155 C for 100 ms. "
          "Force at the end: the last sample before the release (or the run's end).", "",
          "| scenario | controller | derating from | lowest limit | peak winding | force at the end | faults | "
          "over-temperature check |", "|---|---|---|---|---|---|---|---|"]
    scen = []
    for r in mine:
        if r["scenario"] not in scen:
            scen.append(r["scenario"])
    plots = []
    for sc in scen:
        sruns = [r for r in mine if r["scenario"] == sc]
        for r in sruns:
            th = r.get("thermal", {})
            tr = read_trace(os.path.join(out, r["trace"]))
            end_force = None
            for t, ref, f in zip(tr["t_s"], tr["reference_N"], tr["force_N"]):
                if ref > 0:
                    end_force = f
            faults = ", ".join(f'{f["code"]}@{f["t_s"]:.1f} s' for f in r.get("faults", [])) or "none"
            checks = r.get("fault_checks", [])
            check = "-"
            if checks:
                c = checks[0]
                verdict = "pass" if c["within_limit"] else "FAIL"
                cond = c.get("condition_t_s")
                if cond is None:
                    check = f'{c["reaction"]}: {verdict}'
                else:
                    check = (f'{c["detected_code"] or "never"}, {_fmt(c["latency_s"], " s", 4)} after the reading '
                             f'passed the trip ({_fmt(cond, " s")}), limit {c["limit_s"]:.4f} s, {c["reaction"]}: '
                             f'{verdict}')
            md.append(f'| {sc} | {r["controller"]} | {_fmt(th.get("derate_start_s"), " s")} | '
                      f'{_fmt(th.get("min_current_limit_A"), " A", 2)} | {_fmt(th.get("peak_winding_C"), " C")} | '
                      f'{_fmt(None if end_force is None else end_force / 1000, " kN", 2)} | {faults} | {check} |')
        plots.append((sc, _plot(out, set_name, sc, sruns, read_trace)))
    md.append("")
    for sc, p in plots:
        md.append(f"![{sc} on {set_name}]({p})")
    md.append("")
    return md
