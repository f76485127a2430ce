"""index.html of the evidence bundle: one self-contained page (inline CSS, inline SVG, plots as
data URIs) for an assessor. Every gap is red; reviews are marked as reviews, not tests."""
import base64
import html
import os
import re

CSS = """
body{font-family:Helvetica,Arial,sans-serif;margin:24px;max-width:1400px;color:#222}
h1{font-size:22px} h2{font-size:18px;margin-top:32px;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:12px;margin:8px 0}
td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}
th{background:#f2f2f2;text-align:left} .pass{color:#1e7d32;font-weight:bold} .review{color:#1f4e9c;font-weight:bold}
.fail,.missing,.gap{color:#c0392b;font-weight:bold} tr.gaprow td{background:#fde2e1}
.gaps li{color:#c0392b} .gaps li.ok{color:#1e7d32} .ok{color:#1e7d32}
.box{border:1px solid #ccc;padding:8px;overflow:auto;max-height:900px}
.fit svg{height:auto} code{font-size:11px} .small{font-size:11px;color:#555}
img{max-width:680px;border:1px solid #ddd;margin:4px}
"""


def e(x):
    return html.escape(str(x))


def num(x, digits=4):
    """A measured float for a table: 4 significant digits; anything else as it is."""
    return f"{x:.{digits}g}" if isinstance(x, float) else ("-" if x is None else str(x))


def _cls(result):
    return {"pass": "pass", "review": "review", "verified": "pass", "reviewed": "review"}.get(result, "fail")


def _table(head, rows, row_class=None):
    out = ["<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in head) + "</tr>"]
    for i, r in enumerate(rows):
        cls = f' class="{row_class[i]}"' if row_class and row_class[i] else ""
        out.append(f"<tr{cls}>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _summary(ev, rows, gaps):
    n = len(rows)
    ver = sum(1 for r in rows if r["status"] == "verified")
    rev = sum(1 for r in rows if r["status"] == "reviewed")
    reviews = sum(1 for r in rows for v in r["verifications"] if v["kind"] == "review")
    p = ev["provenance"]
    # id=verdict: what evidence/browser_check.py reads back from the rendered page.
    verdict = ('<p id=verdict class="ok"><b>PASS</b>: every requirement verified, every gate met.</p>' if not gaps
               else f'<p id=verdict class="fail"><b>FAIL</b>: {len(gaps)} gap(s), listed below.</p>')
    dirty = " <span class=fail>(dirty: " + e(", ".join(p["dirty_files"])) + ")</span>" if p["dirty"] else " (clean)"
    items = [f"commit <code>{e(p['commit'])}</code> on {e(p['branch'])}{dirty}",
             f"generated {e(ev['generated_utc'])}",
             f"{n} requirements: {ver} verified by test/analysis evidence, {rev} by review alone, "
             f"{n - ver - rev} with gaps; {reviews} verification(s) are reviews (analysis), listed as such",
             f"{sum(len(c or {}) for c in (ev['tags'] or {}).values())} test cases in "
             f"{len(ev['tags'] or {})} Catch2 binaries; {len(ev['junit'])} JUnit results (Release + ASan)"]
    gl = "".join(f"<li>{e(g)}</li>" for g in gaps) or "<li class=ok>none</li>"
    return verdict + "<ul>" + "".join(f"<li>{i}</li>" for i in items) + f"</ul><h3>Gaps</h3><ul class=gaps>{gl}</ul>"


def _trace_table(rows):
    body, cls = [], []
    for r in rows:
        vers = "<br>".join(
            f"<span class={_cls(v['result'])}>{e(v['result'])}</span> {e(v['kind'])} <code>{e(v['name'])}</code>: "
            f"{e(v['detail'])}"
            + (f"<br><span class=small>{e(', '.join(v['artefacts'][:3]))}</span>" if v['artefacts'] else "")
            for v in r["verifications"]) or "<span class=fail>none</span>"
        body.append([f"<b>{e(r['id'])}</b>", e(r["text"]), e(", ".join(r["goals"])), vers,
                     f"<span class={_cls(r['status'])}>{e(r['status'])}</span>"])
        cls.append("gaprow" if r["status"] == "gap" else "")
    return _table(["requirement", "text", "goals", "verifications (result, kind, name: detail, artefact)", "status"],
                  body, cls)


def _modelcheck(mc):
    if not mc or "properties" not in mc:
        return "<p class=fail>no model-check results (build/modelcheck/modelcheck.json)</p>"
    rows, cls = [], []
    for r in mc["properties"]:
        ok = r["result"] == "pass" and r.get("mutant_killed") and r.get("exhaustive")
        rows.append([e(r["property"]), e(r["kind"]), f"<span class={_cls('pass' if r['result'] == 'pass' else 'fail')}>"
                     f"{e(r['result'])}</span>", e(r["states_stored"]), e(r["depth_reached"]),
                     e("yes" if r.get("exhaustive") else "NO"), e(r.get("mutant")),
                     f"<span class={_cls('pass' if r.get('mutant_killed') else 'fail')}>"
                     f"{'killed' if r.get('mutant_killed') else 'SURVIVED'}</span>", e(f"{r['seconds']:.1f}")])
        w = r.get("witness")
        rows[-1].append("-" if w is None else (f"{e(w['premise'])}: {e(w['trail_steps'])}-step trail "
                                               f"(<code>{e(w['trail'])}</code>)" if w.get("reachable")
                                               else f"<span class=fail>{e(w['premise'])}: not reachable</span>"))
        cls.append("" if ok else "gaprow")
    return (f"<p>{e(mc.get('tool'))}; model <code>{e(mc.get('model'))}</code> over the real "
            f"<code>{e(mc.get('code'))}</code>; {mc.get('mutants_killed')} of {mc.get('mutants_run')} "
            "mutants killed. Non-vacuity: each property's premise is shown reachable by a witness trail.</p>"
            + _table(["property", "kind", "result", "states", "depth", "exhaustive", "mutant", "mutant result", "s",
                      "premise witness"], rows, cls))


def _prove(p):
    if not p:
        return "<p class=fail>no Frama-C results (build/prove/prove.json; ci/prove)</p>"
    return (f"<p class={_cls('pass' if p.get('ok') else 'fail')}>Frama-C EVA over <code>{e(p['function'])}</code> "
            f"(<code>{e(p['code'])}</code>, harness <code>{e(p['harness'])}</code>: every input, every parameter in "
            f"its validated range, every state value): <b>{e(p['alarms'])} alarms</b>, "
            f"{e(p.get('properties_validated'))} properties validated, options <code>{e(p['options'])}</code>, "
            f"{e(p['seconds'])} s.</p>" + _wp(p.get("wp")))


def _wp(w):
    if not isinstance(w, dict):
        return "<p class=fail>no WP results (ci/prove did not run WP)</p>"
    provers = ", ".join(f"{e(k)} {e(v)}" for k, v in (w.get("per_prover") or {}).items())
    rows = [[e(c["function"]), e(c["ensures"]), e(c["goals"]),
             f"<span class={_cls('pass' if c['proved'] else 'fail')}>"
             f"{'proved' if c['proved'] else 'NOT proved'}</span>"]
            for c in w.get("contracts") or []]
    return (f"<p class={_cls('pass' if w.get('ok') else 'fail')}>Frama-C WP over the ACSL contracts of "
            f"<code>{e(w['code'])}</code>: <b>{e(w.get('proved'))} / {e(w.get('goals'))} goals proved</b> "
            f"({provers}; {e(w.get('rte_goals'))} of them run-time-error guards), model {e(w.get('model'))}, "
            f"{e(w.get('seconds'))} s. Contracts and assumptions: spec/prove/README.md.</p>"
            + _table(["function", "ensures", "goals", "result"], rows))


def _properties(props):
    rows, cls = [], []
    for p in props:
        rows.append([e(p["name"]), e(p["preset"]), e(p["statement"] or ""), e(" ".join(p["tags"])),
                     e(p["cases"]), e(p["seed"]), f"<span class={_cls(p['result'])}>{e(p['result'])}</span>"])
        cls.append("" if p["result"] == "pass" else "gaprow")
    return _table(["property", "build", "statement", "tags", "cases", "seed", "result"], rows, cls)


def _fuzz(runs):
    if not isinstance(runs, list):
        return "<p class=fail>no fuzz results (build/fuzz/fuzz.json)</p>"
    rows = [[e(r["target"]), e(r["seconds"]), e(f"{r['execs']:,}"), e(r["corpus"]),
             f"<span class={_cls('pass' if not r['crashes'] else 'fail')}>{e(r['crashes'])}</span>"] for r in runs]
    return _table(["target", "seconds", "executions", "corpus", "crashes"], rows,
                  ["gaprow" if r["crashes"] else "" for r in runs])


def _coverage(cov, gate):
    if not cov:
        return "<p class=fail>no coverage export (build/mcdc/report/coverage.json: ci/mcdc did not run)</p>"
    rows, cls = [], []
    for folder, d in cov["folders"].items():
        g = gate.get(folder)
        low = g and ((d["line_pct"] or 0) < g[0] or (d["branch_pct"] or 0) < g[1])
        rows.append([e(folder + "/"), e(f"{d['line_pct']} % ({d['line_covered']}/{d['line_total']})"),
                     e(f"{d['branch_pct']} % ({d['branch_covered']}/{d['branch_total']})"),
                     e(f"lines >= {g[0]} %, branches >= {g[1]} %" if g else "not gated"),
                     f"<span class={'fail' if low else 'pass'}>{'BELOW' if low else 'met' if g else '-'}</span>"])
        cls.append("gaprow" if low else "")
    return _table(["folder", "lines", "branches", "gate", "result"], rows, cls)


def _integration(vm):
    if not vm or "checks" not in vm:
        return "<p class=fail>no ci/can-vm-test results (build/can-vm/vm_checks.json)</p>"

    def verdict(passed):
        return f"<span class={_cls('pass' if passed else 'fail')}>{'pass' if passed else 'FAIL'}</span>"
    rows = [[e(c["check"]), verdict(c["passed"]), e(c.get("detail", ""))] for c in vm["checks"]]
    fig = vm.get("figures") or {}
    return (_table(["check", "result", "detail"], rows, ["" if c["passed"] else "gaprow" for c in vm["checks"]]) +
            "<p class=small>" + e(", ".join(f"{k} {v}" for k, v in fig.items())) + "</p>")


PLOTS = ["step15k", "step25k_gap", "sine", "clearance", "calibration", "fault_force_dropout", "fault_command_loss",
         "fault_phase_open"]


def _campaign(c):
    if not c:
        return "<p class=fail>no campaign results (build/campaign/campaign.json)</p>"
    rows = "".join(
        f"<tr><td>{e(cl.get('claim'))}</td><td>{e(cl.get('n'))}</td><td>{e(num(cl.get('mean'), 4))}</td>"
        f"<td>[{e(num((cl.get('ci95') or [None, None])[0], 4))}, {e(num((cl.get('ci95') or [None, None])[1], 4))}]"
        f"</td><td>{e(cl.get('verdict'))}</td></tr>" for cl in c.get("claims", []))
    cost = c.get("cost") or {}
    return (f"<p>Held-out plants: {e((c.get('sets') or {}).get('held_out', {}).get('plants'))}; "
            f"{e(cost.get('runs'))} runs, {e(num(cost.get('runs_per_s'), 3))} runs/s.</p>"
            "<table><tr><th>paper claim</th><th>cases</th><th>mean difference</th><th>95 % CI</th>"
            f"<th>verdict</th></tr>{rows}</table>")


def _pil(p):
    if not p:
        return "<p class=fail>no PIL results (build/pil/pil.json; ci/pil)</p>"
    agree = sum(1 for c in p["cases"] if not c.get("findings"))
    rows = [[e(k), e(r.get("current_tick_max")), e(r.get("speed_tick_max")), e(r.get("outer_tick_max")),
             e(r.get("supervisor_step_max")), e(r.get("stack_used_bytes"))]
            for k, r in ((p.get("instructions") or {}).get("per_law") or {}).items()]
    img = p.get("node_image_sizes") or {}
    sizes = _table(["component", "flash B", "static RAM B"],
                   [[e(r["component"]), e(r["flash_bytes"]), e(r["ram_bytes"])] for r in img.get("components", [])] +
                   [["total", e(img.get("flash_bytes")), e(img.get("static_ram_bytes"))]])
    return (f"<p>{agree} of {len(p['cases'])} cases agree with the host's float32 build (same decisions on the "
            "same tick, settling within 1 ms, peak force within one sensor LSB) and with its double build (same "
            "decisions within 1 ms, the release at rest measured, settling within 1 ms, peak within two LSB); "
            "hostile checks: "
            f"{sum(1 for c in p.get('hostile_checks') or [] if c.get('ok'))} of {len(p.get('hostile_checks') or [])}"
            " pass. Instructions per base tick (QEMU -icount, worst over the cases):</p>" +
            _table(["law, loops", "10 kHz current tick", "2 kHz speed tick", "1 kHz outer tick", "supervisor step",
                    "stack B"], rows) + "<p>The node image (target/src/node_image.cpp), flash and RAM:</p>" + sizes)


def _float32(f):
    if not f:
        return "<p class=fail>no float32 comparison (build/float32-compare/float32.json; ci/float32)</p>"
    ms = 1e3
    return (f"<p>{e(f['cases'] - f['failed'])} of {e(f['cases'])} cases (every built-in scenario, family and loop "
            "structure) take the same decisions in float as in double, each within 1 ms (largest "
            f"{e(num(f['decision_diff_max_s'] * ms, 3))} ms), and peak within two LSB. Measured, not gated "
            f"(docs/float32.md): release decisions {e(f['release_within_1ms'])}/{e(f['release_decisions'])} within "
            f"1 ms (largest {e(num(f['release_diff_max_s'] * ms, 3))} ms); settling {e(f['settling_within_1ms'])}/"
            f"{e(f['segments'])} segments within 1 ms (largest {e(num(f['settling_diff_max_s'] * ms, 3))} ms); "
            f"force trace {e(f['traces_within_2lsb'])}/{e(f['cases'])} within two LSB (largest "
            f"{e(num(f['trace_diff_max_N'], 4))} N).</p>")


def _mcdc(m):
    if not m:
        return "<p class=fail>no MC/DC results (build/mcdc/mcdc.json; ci/mcdc)</p>"
    groups = _table(["group", "conditions", "shown independent", "excepted (reviewed)", "MC/DC %", "gate %"],
                    [[e(g["group"]), e(g["conditions"]), e(g["covered"]), e(g["excepted"]), e(g["percent"]),
                      e(g["minimum"])] for g in m["groups"]])
    files = _table(["file", "conditions", "shown independent"],
                   [[e(f), e(r["conditions"]), e(r["covered"])] for f, r in sorted((m.get("files") or {}).items())])
    left = _table(["uncovered condition", "decision"],
                  [[e(f"{u['file']}:{u['line']} C{u['condition']}" + (" (excepted)" if u.get("excepted") else "")),
                    f"<code>{e(u['source'])}</code>"] for u in m.get("uncovered") or []])
    return ("<p>Modified condition/decision coverage (clang 19 <code>-fcoverage-mcdc</code>, every test; "
            "tests/mcdc/gate.py): a condition counts when a pair of executed test vectors shows it deciding "
            "its decision alone.</p>" + groups + files + "<p>Conditions no test shows deciding alone:</p>" + left)


def _mutation(m):
    if not m:
        return "<p class=fail>no mutation results (build/mutation/mutation.json; ci/mutation)</p>"
    groups = _table(["group", "killed", "survived", "equivalent (reviewed)", "stillborn", "killed %", "gate %"],
                    [[e(g["name"]), e(g["killed"]), e(g["survived"]), e(g["equivalent"]), e(g["stillborn"]),
                      e(g["score_pct"]), e(g["gate_pct"])] for g in m["groups"].values()],
                    ["" if g["pass"] else "gaprow" for g in m["groups"].values()])
    keep = [r for r in m.get("mutants", []) if r["verdict"] in ("survived", "equivalent")]
    rows = [[e(r["verdict"]), e(f"{r['file']}:{r['line']} {r['kind']}"), f"<code>{e(r['original'])}</code>",
             f"<code>{e(r['mutated'])}</code>", e(r["detail"])] for r in keep]
    return (f"<p>{e(m['sampled'])} of {e(m['population'])} mutants (seed {e(m['seed'])}"
            f"{', headers too' if m.get('headers') else ', .c/.cpp files'}; tests/mutation/run.py), "
            f"{e(m['seconds'])} s.</p>" + groups + "<p>Survivors and reviewed equivalents:</p>" +
            _table(["verdict", "where", "original", "mutant", "reason / detail"], rows))


def _defeaters(ds):
    rows = [[e(d.get("id")), e(d.get("challenges")), e(d.get("doubt")),
             e("resolved" if d.get("resolution") else "residual risk"),
             e(d.get("resolution") or d.get("residual_risk"))]
            for d in ds or []]
    return ("<p>Counter-evidence against the confidence branch (spec/defeaters.yaml), each with its resolution or "
            "the residual risk that stays.</p>" + _table(["defeater", "challenges", "doubt", "status", "answer"], rows))


def _bench(bench, report_dir, max_plots=8):
    if not bench:
        return "<p class=fail>no bench results (emb-bench compare runs.json)</p>"
    runs = bench["data"].get("runs", [])
    rows = []
    for r in runs:
        if r.get("param_set") != "calibrated" or r.get("loops", r.get("loop_structure")) not in (None, "multi"):
            continue
        seg = (r.get("segments") or [{}])[0]
        faults = ", ".join(f"{f.get('code')}@{f.get('t_s')}" for f in r.get("faults") or []) or "-"
        rows.append([e(r.get("scenario")), e(r.get("controller")), e(num(seg.get("settling_time_s"))),
                     e(num(seg.get("overshoot_pct"), 3)), e(num(seg.get("steady_state_error_pct"), 3)),
                     e(num(r.get("peak_force_N"), 6)),
                     e(r.get("final_state")), e(faults)])
    imgs = []
    wanted = [f"plot_calibrated_{n}.png" for n in PLOTS]
    for rel in [p for p in wanted if p in bench["plots"]][:max_plots]:
        with open(os.path.join(report_dir, rel), "rb") as f:
            imgs.append(f'<img alt="{e(rel)}" title="{e(rel)}" src="data:image/png;base64,'
                        f'{base64.b64encode(f.read()).decode()}">')
    return (f"<p>{len(runs)} runs of <code>emb-bench compare</code> (seed {e(bench['data'].get('seed'))}); "
            f"the full report is <code>{e(os.path.relpath(report_dir))}/report.html</code>. Calibrated set, "
            f"multi-loop structure, first segment:</p>" +
            _table(["scenario", "controller", "settling s", "overshoot %", "steady error %", "peak N", "final state",
                    "faults (code@s)"], rows) +
            "<div>" + "".join(imgs) + "</div>")


def _fit(svg):
    """Scale an inline Graphviz SVG to the page width (its viewBox keeps the proportions)."""
    return re.sub(r'<svg width="[^"]*" height="[^"]*"', '<svg width="100%"', svg, count=1)


def write(path, ev, rows, gaps, svg_text, gate, report_dir):
    p = ev["provenance"]
    concept = ev["concept"]
    hz = _table(["hazard", "description", "worst case"],
                [[e(h["id"]), e(h["hazard"]), e(h["worst_case"])] for h in concept["hazards"]])
    sg = _table(["goal", "against", "statement", "FTTI"],
                [[e(g["id"]), e(", ".join(g["against"])), e(g["statement"]), e(g["ftti"])]
                 for g in concept["safety_goals"]])
    tools = _table(["tool", "version"], [[e(k), e(v)] for k, v in p["tools"].items()] +
                   [[e(k), e(v)] for k, v in p["debian_packages"].items()])
    untraced = ", ".join(ev["untraced_tags"]) or "none"
    parts = [
        "<!doctype html><html><head><meta charset=utf-8><title>emb-guard evidence</title>",
        f"<style>{CSS}</style></head><body>",
        "<h1>emb-guard safety-case evidence bundle</h1>", _summary(ev, rows, gaps),
        "<h2>Hazards and safety goals (spec/safety_concept.md)</h2>", hz, sg,
        "<h2>GSN argument (safety_case.yaml, gsn2x dialect)</h2>",
        "<p class=small>Goals are boxes, strategies parallelograms, contexts and solutions rounded, the "
        "assumption an ellipse; red rests on a gap. Overview down to the requirement goals (each says its "
        "solutions); the full argument with one solution per verification is below and in safety_case.svg.</p>",
        f"<div class=fit>{_fit(svg_text[1])}</div>",
        f"<details><summary>Full GSN argument with solutions</summary><div class=box>{svg_text[0]}</div></details>",
        "<h2>Traceability: requirement - verifications - result - artefact</h2>", _trace_table(rows),
        f"<p class=small>Requirement tags carried by tests but named by no requirement: {e(untraced)}</p>",
        "<h2>Model checking (ci/modelcheck, SPIN)</h2>", _modelcheck(ev["modelcheck"]),
        "<h2>Proofs of the decision core (ci/prove, Frama-C EVA and WP)</h2>", _prove(ev.get("prove")),
        "<h2>Property tests (RapidCheck)</h2>", _properties(ev["properties"]),
        "<h2>Fuzzing (libFuzzer, ci/fuzz)</h2>", _fuzz(ev["fuzz"]),
        "<h2>Line and branch coverage per folder (llvm-cov source-based, ci/mcdc)</h2>",
        _coverage(ev["coverage"], gate),
        "<h2>MC/DC (clang 19, ci/mcdc)</h2>", _mcdc(ev.get("mcdc")),
        "<h2>Mutation score (ci/mutation)</h2>", _mutation(ev.get("mutation")),
        "<h2>Defeaters (spec/defeaters.yaml)</h2>", _defeaters(ev.get("defeaters")),
        "<h2>CAN node on a real kernel (ci/can-vm-test)</h2>", _integration(ev["integration"]),
        "<h2>The node on a Cortex-M4F, processor in the loop (ci/pil)</h2>", _pil(ev.get("pil")),
        "<h2>The node in float against double (ci/float32)</h2>", _float32(ev.get("float32")),
        "<h2>Bench (emb-bench compare)</h2>", _bench(ev["bench"], report_dir),
        "<h2>Comparison campaign (emb-bench campaign, ci/test)</h2>", _campaign(ev.get("campaign")),
        "<h2>Provenance</h2>",
        f"<p>{len(p['binaries'])} binaries and {len(p['inputs'])} input files hashed (sha256) in evidence.json.</p>",
        tools, "</body></html>"]
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(parts))
    os.replace(path + ".tmp", path)
