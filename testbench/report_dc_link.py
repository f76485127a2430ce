"""The DC-link part of the emb-bench compare report (issue 15 item 5): per parameter set, every run's
peak and lowest bus voltage and the energy the brake chopper burnt, and for the gear and
fault_chopper_open scenarios a plot of force, q current and bus voltage against the chopper's
thresholds and the SUPPLY window. Imported by report.py (same folder); matplotlib from Debian's
python3-matplotlib."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PLOTTED = ("gear", "fault_chopper_open")
# The calibrated sets' thresholds (plant/dc_link.hpp, supervisor/monitors.hpp), drawn for orientation.
LEVELS = ((60.0, "SUPPLY max 60 V"), (58.0, "chopper on 58 V"), (57.0, "chopper off 57 V"))


def _fmt(v, unit="", digits=2):
    return "-" if v is None else f"{v:.{digits}f}{unit}"


def _plot(out, set_name, scenario, runs, read_trace):
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for r in runs:
        tr = read_trace(os.path.join(out, r["trace"]))
        if "bus_V" not in tr:
            continue
        label = f'{r["controller"]} {r["loops"]}'
        axes[0].plot(tr["t_s"], [v / 1000 for v in tr["force_N"]], lw=1.1, label=label)
        axes[1].plot(tr["t_s"], tr["i_q_A"], lw=0.9, label=label)
        axes[2].plot(tr["t_s"], tr["bus_V"], lw=0.9, label=label)
        for f in r.get("faults", []):
            for a in axes:
                a.axvline(f["t_s"], color="r", lw=0.8, alpha=0.6)
    for level, text in LEVELS:
        axes[2].axhline(level, color="grey", lw=0.7, ls="--")
        axes[2].text(0, level + 0.3, text, fontsize=7, color="grey")
    axes[0].set_ylabel("clamping force (kN)")
    axes[0].set_title(f"{scenario} on {set_name}: DC link")
    axes[1].set_ylabel("i_q (A)")
    axes[2].set_ylabel("bus (V)")
    axes[2].set_xlabel("time (s)")
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    name = f"plot_{set_name}_{scenario}_dc_link.png"
    fig.savefig(os.path.join(out, name), dpi=90)
    plt.close(fig)
    return name


def dc_link_section(out, runs, set_name, read_trace):
    """Markdown lines for one parameter set's DC link (every run that reports one)."""
    mine = [r for r in runs if r["param_set"] == set_name and "dc_link" in r]
    if not mine:
        return []
    if all(r["dc_link"]["peak_bus_V"] == r["dc_link"]["min_bus_V"] for r in mine if not r["faults"]):
        return [f"### DC link on `{set_name}`", "",
                "An ideal source (plant.dc_link.capacitance_F = 0, the paper's model): the bus is the source's "
                "voltage; regeneration is not modelled on this set.", ""]
    md = [f"### DC link on `{set_name}`", "",
          "plant/PARAMETERS.md 'DC link', spec/safety_concept.md 'DC link and regeneration': a 1 mF capacitor fed "
          "through 0.1 ohm by a converter that cannot take current back; the brake chopper (4 ohm) conducts from "
          "58 V until 57 V. SUPPLY latches after 5 ms outside 36-60 V. Peak and lowest: the true bus, every tick.",
          "", "| scenario | controller | loops | peak bus | lowest bus | chopper energy | bus events | faults |",
          "|---|---|---|---|---|---|---|---|"]
    for r in mine:
        d = r["dc_link"]
        events = ", ".join(f'{e["code"]}@{e["t_s"]:.4f}' for e in d.get("events", [])) or "none"
        faults = ", ".join(f'{f["code"]}@{f["t_s"]:.4f}' for f in r.get("faults", [])) or "none"
        md.append(f'| {r["scenario"]} | {r["controller"]} | {r["loops"]} | {_fmt(d["peak_bus_V"], " V")} | '
                  f'{_fmt(d["min_bus_V"], " V")} | {_fmt(d["chopper_energy_J"], " J")} | {events} | {faults} |')
    md.append("")
    for sc in PLOTTED:
        sruns = [r for r in mine if r["scenario"] == sc]
        if sruns:
            name = _plot(out, set_name, sc, sruns, read_trace)
            md.append(f"![{sc} DC link on {set_name}]({name})")
    md.append("")
    return md
