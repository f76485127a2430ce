#!/usr/bin/python3
"""Writes report.md, report.html and PNG plots from the runs.json of `emb-bench compare`.

Run by emb-bench with Debian's /usr/bin/python3 (matplotlib from python3-matplotlib).
Paper figures are those of docs/paper_notes.md (Li & Jiang, Sensors 2024, 24, 2739, Table 6, section 4, section 5).
"""
import csv
import html
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_thermal import thermal_section  # noqa: E402
from report_dc_link import dc_link_section  # noqa: E402

# The paper's numbers, per scenario and segment: (settling s, overshoot %, note). VUF-PID only:
# the paper reports no plain cascaded-PID figures, so the PID rows are compared with these.
PAPER = {
    "step15k": ["multi VUF-PID 0.162 s / 0.36 %; single 0.183 s / 0.40 %; Fuzzy-PID 0.223 s / 1.52 %"],
    "step25k": ["multi VUF-PID 0.198 s / 0.31 %; single 0.220 s / 0.35 %"],
    "gear": ["0->10 kN: multi 0.145 s (sse 0.21 %), single 0.168 s (0.28 %)",
             "10->20 kN: multi 0.081 s (0.18 %), single 0.102 s (0.24 %)",
             "20->6 kN: multi 0.066 s, single 0.088 s"],
    "sine": ["multi 0.127 s, single 0.168 s"],
    "exp_recovery": ["experiment: 1 +/- 0.02 mm in 95 ms including a 30 ms dead zone"],
    "exp_step20k": ["experiment: 35 ms dead zone, 0.208 s settling, 0.21 % overshoot, mean 19,783 N (1.1 %); "
                    "THB 0.37 s"],
}


def fmt(v, unit="", digits=3):
    if v is None:
        return "never"
    return f"{v:.{digits}f}{unit}"


def fmt_na(v, unit="", digits=3):
    """Like fmt, for values that may not apply (a segment without a bound): '-' instead of 'never'."""
    return "-" if v is None else f"{v:.{digits}f}{unit}"


def read_trace(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0].keys()} if rows else {}


STATES = ["INIT", "CALIBRATING", "RELEASED", "GAP_ELIMINATION", "FORCE_TRACKING", "GAP_RECOVERY", "FAULT"]


def plot(out, set_name, scenario, runs):
    has_clearance = scenario in ("clearance", "exp_recovery", "calibration") or scenario.endswith("_gap")
    has_state = scenario.startswith("fault_") or scenario in ("clearance", "calibration")
    n = 1 + int(has_clearance) + int(has_state)
    fig, axes = plt.subplots(n, 1, figsize=(8, 3 + 2.5 * (n - 1) + 1), sharex=True, squeeze=False)
    ax = axes[0][0]
    ref_drawn = False
    for r in runs:
        tr = read_trace(os.path.join(out, r["trace"]))
        label = f'{r["controller"]} {r["loops"]}-loop'
        if not ref_drawn:
            ax.plot(tr["t_s"], [v / 1000 for v in tr["reference_N"]], "k--", lw=1, label="reference")
            ref_drawn = True
        ax.plot(tr["t_s"], [v / 1000 for v in tr["force_N"]], lw=1.2, label=label)
        if has_clearance:
            axes[1][0].plot(tr["t_s"], tr["clearance_mm"], lw=1.2, label=label)
        if has_state:
            axes[-1][0].step(tr["t_s"], tr["state"], where="post", lw=1.2, label=label)
        for f in r.get("faults", []):
            ax.axvline(f["t_s"], color="r", lw=0.8, alpha=0.6)
    ax.set_ylabel("clamping force (kN)")
    ax.set_title(f"{scenario} on {set_name}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if has_clearance:
        a2 = axes[1][0]
        a2.axhspan(0.98, 1.02, color="green", alpha=0.15, label="1 +/- 0.02 mm")
        a2.set_ylabel("clearance (mm)")
        a2.grid(True, alpha=0.3)
        a2.legend(fontsize=8)
    if has_state:
        a3 = axes[-1][0]
        a3.set_yticks(range(len(STATES)))
        a3.set_yticklabels(STATES, fontsize=7)
        a3.set_ylabel("supervisor state")
        a3.grid(True, alpha=0.3)
    axes[-1][0].set_xlabel("time (s)")
    fig.tight_layout()
    name = f"plot_{set_name}_{scenario}.png"
    fig.savefig(os.path.join(out, name), dpi=90)
    plt.close(fig)
    return name


ZOOM_KINDS = ("hold", "ramp")
ZOOM_MAX_PANELS = 8


def zoom_plot(out, set_name, scenario, runs):
    """One panel per settled segment (hold/ramp), zoomed on the settling region with the band drawn
    (+/- max(2 % of the step, 50 N), README metric definitions), so that laws that tie on the full
    plot can be told apart. None when no segment settled in any run."""
    first = runs[0]["segments"]
    idx = [i for i, seg in enumerate(first) if seg.get("kind") in ZOOM_KINDS and
           any(i < len(r["segments"]) and r["segments"][i]["settling_time_s"] is not None for r in runs)]
    idx = idx[:ZOOM_MAX_PANELS]
    if not idx:
        return None
    cols = 2 if len(idx) > 1 else 1
    rows = (len(idx) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(8, 2.6 * rows + 0.6), squeeze=False)
    traces = [(r, read_trace(os.path.join(out, r["trace"]))) for r in runs]
    for k, i in enumerate(idx):
        ax = axes[k // cols][k % cols]
        seg = first[i]
        band = max(0.02 * abs(seg["to_N"] - seg["from_N"]), 50.0)
        t0 = seg["t_start_s"]
        settled = [r["segments"][i]["settling_time_s"] for r in runs
                   if i < len(r["segments"]) and r["segments"][i]["settling_time_s"] is not None]
        t1 = t0 + 1.3 * max(settled) + 0.02
        if i + 1 < len(first):
            t1 = min(t1, first[i + 1]["t_start_s"])
        ax.axhspan(seg["to_N"] - band, seg["to_N"] + band, color="green", alpha=0.15)
        for r, tr in traces:
            sel = [j for j, t in enumerate(tr["t_s"]) if t0 <= t <= t1]
            ax.plot([(tr["t_s"][j] - t0) * 1000 for j in sel], [tr["force_N"][j] for j in sel], lw=1.1,
                    label=f'{r["controller"]} {r["loops"]}')
        ax.set_ylim(seg["to_N"] - 6 * band, seg["to_N"] + 6 * band)
        ax.set_title(f'{i}: {seg["from_N"]:.0f} -> {seg["to_N"]:.0f} N, band +/-{band:.0f} N', fontsize=8)
        ax.set_xlabel("ms after segment start", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for k in range(len(idx), rows * cols):
        axes[k // cols][k % cols].axis("off")
    axes[0][0].legend(fontsize=6)
    fig.suptitle(f"{scenario} on {set_name}: settling regions (force in N)", fontsize=9)
    fig.tight_layout()
    name = f"plot_{set_name}_{scenario}_settling.png"
    fig.savefig(os.path.join(out, name), dpi=90)
    plt.close(fig)
    return name


# The (controller, loops) variants are those of the runs, in their order: the family registry
# (node/src/families.cpp) decides which families `emb-bench compare` runs; none is named here.
VARIANTS = []
# Table 6, section 4 and Fig. 12 of the paper, per (controller, loops): settling s / overshoot %.
PAPER_ROWS = {
    ("vuf-pid", "multi"): {"step15k": (0.162, 0.36), "step25k": (0.198, 0.31), "gear": (0.145, 0.081, 0.066),
                           "sine": 0.127},
    ("vuf-pid", "single"): {"step15k": (0.183, 0.40), "step25k": (0.220, 0.35), "gear": (0.168, 0.102, 0.088),
                            "sine": 0.168},
    ("fuzzy-pid", "multi"): {"step15k": (0.223, 1.52)},
}
CHATTER_SCENARIOS = ("step15k", "step25k", "gear")


def find(runs, s, sc, ctrl, loops):
    for r in runs:
        if r["param_set"] == s and r["scenario"] == sc and r["controller"] == ctrl and r["loops"] == loops:
            return r
    return None


def settle(r, i=0):
    if r is None or i >= len(r["segments"]):
        return None
    return r["segments"][i]["settling_time_s"]


def chatter(runs, s, ctrl, loops):
    vals = [find(runs, s, sc, ctrl, loops) for sc in CHATTER_SCENARIOS]
    vals = [v["chattering_N"] for v in vals if v is not None]
    return sum(vals) / len(vals) if vals else None


def pct(a, b):
    return 100.0 * (b - a) / b if a is not None and b else None


def paper_section(runs, bounds, bounds_fw, s):
    """Table 6 / section 4 / Fig. 12 beside our six variants, and the paper's orderings checked."""
    md = [f"### Against the paper: `{s}`", "",
          "| variant | step15k | step25k | gear 0->10 | gear 10->20 | gear 20->6 | sine (RMS / lag) | chattering "
          "(mean of step15k, step25k, gear) | paper |", "|---|---|---|---|---|---|---|---|---|"]
    for ctrl, loops in VARIANTS:
        def cell(sc, i=0, os=True):
            r = find(runs, s, sc, ctrl, loops)
            if r is None:
                return "-"
            t = settle(r, i)
            o = r["segments"][i]["overshoot_pct"]
            if r["segments"][i].get("kind") == "sine":  # tracked, not settled (README metric definitions)
                seg = r["segments"][i]
                return f'{fmt_na(seg.get("rms_error_pct"), " %", 1)} / {fmt_na(seg.get("phase_lag_s"), " s")}'
            return fmt(t, " s") + (f" / {o:.2f} %" if os else "")
        pr = PAPER_ROWS.get((ctrl, loops), {})
        paper = "; ".join(
            f"{k} " + (f"{v[0]} s / {v[1]} %" if k.startswith("step") else
                       ", ".join(f"{x} s" for x in v) if isinstance(v, tuple) else f"{v} s")
            for k, v in pr.items()) or "not reported"
        c = chatter(runs, s, ctrl, loops)
        md.append(f"| {ctrl} {loops} | {cell('step15k')} | {cell('step25k')} | {cell('gear', 0, False)} | "
                  f"{cell('gear', 1, False)} | {cell('gear', 2, False)} | {cell('sine', 0, False)} | "
                  f"{fmt(c, ' N', 1)} | {paper} |")
    md.append("")
    b = bounds.get(s, {})
    md.append("Physical bound from rest (`emb-bench bound`: least settling time within the current and voltage "
              "limits) with i_d = 0 current control: " + ", ".join(f"{k} N {fmt(v, ' s')}" for k, v in b.items()) +
              "; with i_d free (field weakening, any controller of this actuator): " +
              ", ".join(f"{k} N {fmt(v, ' s')}" for k, v in bounds_fw.get(s, {}).items()) + ".")
    md.append("")
    # The orderings the paper claims. A difference within the metric's resolution (1 ms of settling,
    # 0.01 % of overshoot) is a tie, which does not reproduce a claimed "faster" or "lower".

    def verdict(a, b, tol):
        if a is None:
            return "NO"
        if b is None:
            return "yes"
        if abs(a - b) <= tol:
            return "NO (tie)"
        return "yes" if a < b else "NO"

    checks = []
    for sc in ("step15k", "step25k"):
        vm, vs, fm = (find(runs, s, sc, "vuf-pid", "multi"), find(runs, s, sc, "vuf-pid", "single"),
                      find(runs, s, sc, "fuzzy-pid", "multi"))
        t_vm, t_vs, t_fm = settle(vm), settle(vs), settle(fm)
        checks.append((f"{sc}: multi-loop VUF-PID settles faster than single-loop VUF-PID",
                       verdict(t_vm, t_vs, 0.001), f"{fmt(t_vm, ' s', 4)} vs {fmt(t_vs, ' s', 4)}"))
        checks.append((f"{sc}: multi-loop VUF-PID settles faster than multi-loop Fuzzy-PID",
                       verdict(t_vm, t_fm, 0.001), f"{fmt(t_vm, ' s', 4)} vs {fmt(t_fm, ' s', 4)}"))
        o_vm = vm["segments"][0]["overshoot_pct"] if vm else None
        o_fm = fm["segments"][0]["overshoot_pct"] if fm else None
        checks.append((f"{sc}: multi-loop VUF-PID overshoots less than multi-loop Fuzzy-PID",
                       verdict(o_vm, o_fm, 0.01), f"{fmt(o_vm, ' %', 3)} vs {fmt(o_fm, ' %', 3)}"))
    c_v, c_f, c_p = (chatter(runs, s, "vuf-pid", "multi"), chatter(runs, s, "fuzzy-pid", "multi"),
                     chatter(runs, s, "pid", "multi"))
    for name, other in (("Fuzzy-PID", c_f), ("PID", c_p)):
        red = pct(c_v, other)
        checks.append((f"multi-loop VUF-PID chatters 17 % less than multi-loop {name} (paper's claim)",
                       "yes" if red is not None and red >= 17.0 else "NO",
                       f"{fmt(c_v, ' N', 1)} vs {fmt(other, ' N', 1)}: {fmt(red, ' %', 1)} less"))
    md += ["| paper's claim | reproduces here | measured |", "|---|---|---|"]
    for text, ok, meas in checks:
        md.append(f"| {text} | {ok} | {meas} |")
    md.append("")
    return md


def main():
    out = sys.argv[1]
    data = json.load(open(os.path.join(out, "runs.json")))
    runs = data["runs"]
    for r in runs:
        if (r["controller"], r["loops"]) not in VARIANTS:
            VARIANTS.append((r["controller"], r["loops"]))
    sets = []
    for r in runs:
        if r["param_set"] not in sets:
            sets.append(r["param_set"])
    md = ["# emb-bench compare", "",
          f"Seed {data['seed']}. Settling band: +/- max(2 % of the step, 50 N) around the reference; release: "
          "clearance 1 +/- 0.02 mm. Times from the command (dead zones count). Chattering: standard deviation of "
          "the true force once settled (README, 'Metric definitions').", ""]
    body = []
    md += ["## The paper's comparison", "",
           "`calibrated` uses the paper's Table 4 for Fuzzy-PID and VUF-PID (its adjustment authority relative to "
           "the PID of the same loop structure, controller/fuzzy_pid.hpp); `calibrated_tuned` has every family "
           "tuned by `emb-bench tune` with the same method and budget (params/calibrated_tuned.tuning.json). A "
           "NO is a claim that does not reproduce on this plant; README 'Fuzzy-PID and VUF-PID' says why.", ""]
    for s in sets:
        md += paper_section(runs, data["bounds"], data.get("bounds_fw", {}), s)
    for s in sets:
        md += [f"## Parameter set `{s}`", ""]
        b = data["bounds"].get(s, {})
        md.append("Physical bound (`emb-bench bound`, least settling time from rest, gap 0), i_d = 0: " +
                  ", ".join(f"{k} N: {fmt(v, ' s')}" for k, v in b.items()) + "; field weakening: " +
                  ", ".join(f"{k} N: {fmt(v, ' s')}" for k, v in data.get("bounds_fw", {}).get(s, {}).items()))
        md.append("")
        md.append("Each segment's own bounds (from the previous segment's target, same construction) for both "
                  "actuator models: bound = ideal i_d = 0 current control, FW bound = i_d free (field weakening); "
                  "and settling over each. Sine segments are tracked, not settled: their tracking is in the sse "
                  "column (RMS % of amplitude).")
        md.append("")
        md += ["| scenario | segment | controller | loops | settling | bound | settling / bound | FW bound | "
               "settling / FW bound | overshoot | sse | band entries | dead time | chattering | peak | "
               "final clearance | paper |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        scen_names = []
        for r in runs:
            if r["param_set"] == s and r["scenario"] not in scen_names and not r.get("thermal_run"):
                scen_names.append(r["scenario"])
        plots = []
        for sc in scen_names:
            sruns = [r for r in runs if r["param_set"] == s and r["scenario"] == sc]
            for r in sruns:
                for i, seg in enumerate(r["segments"]):
                    paper = PAPER.get(sc, [])
                    note = paper[i] if i < len(paper) else ""
                    md.append(f'| {sc} | {i}: {seg["from_N"]:.0f} -> {seg["to_N"]:.0f} N | {r["controller"]} | '
                              f'{r["loops"]} | {fmt(seg["settling_time_s"], " s")} | '
                              f'{fmt_na(seg.get("bound_s"), " s")} | '
                              f'{fmt_na(seg.get("settling_over_bound"), "x", 2)} | '
                              f'{fmt_na(seg.get("bound_fw_s"), " s")} | '
                              f'{fmt_na(seg.get("settling_over_fw_bound"), "x", 2)} | '
                              f'{seg["overshoot_pct"]:.2f} % | '
                              f'{seg["steady_state_error_pct"]:.2f} % | {seg.get("band_entries", "")} | '
                              f'{fmt(seg["dead_time_s"], " s")} | '
                              f'{r["chattering_N"]:.1f} N | {r["peak_force_N"]:.0f} N | '
                              f'{r["final_clearance_mm"]:.3f} mm | {note} |')
            plots.append((sc, plot(out, s, sc, sruns)))
            zoom = zoom_plot(out, s, sc, sruns)
            if zoom:
                plots.append((f"{sc} settling regions", zoom))
        md.append("")
        md += ["### Supervisor: transitions, faults and injected-fault checks", "",
               "Red lines in the plots mark latched faults. A check passes when the expected monitor reports "
               "the injected fault within the detection time of spec/safety_concept.md table 3.", "",
               "| scenario | loops | transitions | faults | injected | detected | latency | limit | reaction | "
               "check |", "|---|---|---|---|---|---|---|---|---|---|"]
        for sc in scen_names:
            for r in [r for r in runs if r["param_set"] == s and r["scenario"] == sc]:
                trans = " > ".join(f'{t["to"]}@{t["t_s"]:.3f}' for t in r.get("transitions", []))
                faults = ", ".join(f'{f["code"]}@{f["t_s"]:.4f}' for f in r.get("faults", [])) or "none"
                checks = r.get("fault_checks", [])
                if not checks:
                    md.append(f'| {sc} | {r["loops"]} | {trans} | {faults} | - | - | - | - | - | - |')
                for c in checks:
                    verdict = "pass" if c["within_limit"] else "FAIL"
                    md.append(f'| {sc} | {r["loops"]} | {trans} | {faults} | {c["injected"]}@{c["t_s"]:.3f} | '
                              f'{c["detected_code"] or "never"} | {fmt(c["latency_s"], " s", 4)} | '
                              f'{c["limit_s"]:.4f} s | {c["reaction"]} | {verdict} |')
        md.append("")
        for sc, p in plots:
            md.append(f"![{sc} on {s}]({p})")
        md.append("")
        md += thermal_section(out, runs, s, read_trace)
        md += dc_link_section(out, runs, s, read_trace)
        body.append((s, plots))
    with open(os.path.join(out, "report.md.tmp"), "w") as f:
        f.write("\n".join(md) + "\n")
    os.replace(os.path.join(out, "report.md.tmp"), os.path.join(out, "report.md"))
    # HTML: the same table, rendered, with the plots inline.
    h = ["<!doctype html><html><head><meta charset='utf-8'><title>emb-bench compare</title>",
         "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:12px}"
         "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:800px;display:block;margin:1em 0}</style>",
         "</head><body>"]
    in_table = False
    for line in md:
        if line.startswith("|---"):
            continue
        if line.startswith("|"):
            cells = [html.escape(c.strip()) for c in line.strip("|").split("|")]
            if not in_table:
                h.append("<table><tr>" + "".join(f"<th>{c}</th>" for c in cells) + "</tr>")
                in_table = True
            else:
                style = " style='color:#b00'" if ("never" in line or "FAIL" in line or "| NO" in line) else ""
                h.append(f"<tr{style}>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            h.append("</table>")
            in_table = False
        if line.startswith("# "):
            h.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("### "):
            h.append(f"<h3>{html.escape(line[4:])}</h3>")
        elif line.startswith("## "):
            h.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("!["):
            src = line[line.index("(") + 1:-1]
            h.append(f"<img src='{html.escape(src)}' alt='{html.escape(src)}'>")
        elif line:
            h.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        h.append("</table>")
    h.append("</body></html>")
    with open(os.path.join(out, "report.html.tmp"), "w") as f:
        f.write("\n".join(h) + "\n")
    os.replace(os.path.join(out, "report.html.tmp"), os.path.join(out, "report.html"))
    print(f"report: {os.path.join(out, 'report.html')} ({len(runs)} runs)")


if __name__ == "__main__":
    main()
