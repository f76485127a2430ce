"""The GSN argument of the bundle, in the YAML dialect of gsn2x (elements keyed by id with a type
prefix G/S/Sn/C/A/J, attribute `text`, lists `supportedBy` and `inContextOf`, `undeveloped`), and
its picture through Graphviz (dot -Tsvg), with every element that rests on a gap drawn red.

Structure: G0 (the node is acceptably safe) in the context of the safety concept and the vehicle
assumptions -> one strategy per hazard -> the safety goal against it -> a strategy over the
requirements that serve that goal -> one goal per requirement -> one solution per verification."""
import re
import subprocess

import yaml

import confidence


def _sid(text):
    return re.sub(r"[^A-Za-z0-9]", "_", text)


def build(ev, rows, coverage_gate):
    """The argument, each element's status (ok / gap / resolved / residual) and the gaps the confidence
    branch and the defeaters add (confidence.py)."""
    gsn, status = {}, {}
    gsn["G0"] = {"text": "The EMB node (supervisor, cascade and CAN node of this commit) is acceptably safe as the "
                         "service brake actuator of a mine vehicle, for hazards H1-H4.",
                 "supportedBy": [], "inContextOf": ["C_concept", "A_vehicle", "C_commit"]}
    gsn["C_concept"] = {"text": "spec/safety_concept.md: hazards, safety goals with FTTI, detected faults, reactions"}
    gsn["A_vehicle"] = {"text": "spec/safety_concept.md section 6: assumptions on the vehicle (outside the node)"}
    gsn["C_commit"] = {"text": f"commit {ev['provenance']['commit'][:12]}"
                               f"{' (dirty)' if ev['provenance']['dirty'] else ''}; evidence.json provenance"}
    by_goal = {}
    for r in rows:
        for g in r["goals"]:
            by_goal.setdefault(g, []).append(r)
    goals = {g["id"]: g for g in ev["concept"]["safety_goals"]}
    for h in ev["concept"]["hazards"]:
        s_h = f"S_{h['id']}"
        gsn["G0"]["supportedBy"].append(s_h)
        gsn[s_h] = {"text": f"Argument over hazard {h['id']}: {h['hazard']}", "supportedBy": []}
        for gid, g in goals.items():
            if h["id"] not in g["against"]:
                continue
            g_sg = f"G_{gid}"
            gsn[s_h]["supportedBy"].append(g_sg)
            if g_sg in gsn:
                continue
            gsn[g_sg] = {"text": f"{gid}: {g['statement']} (FTTI {g['ftti']})", "supportedBy": [],
                         "inContextOf": [f"C_FTTI_{gid}"]}
            gsn[f"C_FTTI_{gid}"] = {"text": f"FTTI of {gid}: {g['ftti']}"}
            reqs = by_goal.get(gid, [])
            if not reqs:
                gsn[g_sg]["undeveloped"] = True
                status[g_sg] = "gap"
                continue
            s_r = f"S_{gid}_reqs"
            gsn[g_sg]["supportedBy"].append(s_r)
            gsn[s_r] = {"text": f"Argument over the {len(reqs)} requirements of spec/requirements.yaml "
                                f"that serve {gid}", "supportedBy": []}
            for r in reqs:
                g_r = f"G_{_sid(r['id'])}"
                gsn[s_r]["supportedBy"].append(g_r)
                if g_r in gsn:
                    continue
                gsn[g_r] = {"text": f"{r['id']}: {r['text']}", "supportedBy": []}
                status[g_r] = "gap" if r["status"] == "gap" else "ok"
                for v in r["verifications"]:
                    sn = f"Sn_{_sid(r['id'])}_{v['kind']}_{_sid(v['name'])[:40]}"
                    gsn[g_r]["supportedBy"].append(sn)
                    gsn[sn] = {"text": f"{v['kind']} {v['name']}: {v['result']} ({v['detail']})"}
                    if v["artefacts"]:
                        gsn[sn]["url"] = v["artefacts"][0]
                    status[sn] = "gap" if v["result"] in ("fail", "missing") else "ok"
                if not r["verifications"]:
                    gsn[g_r]["undeveloped"] = True
    gaps = confidence.add(gsn, status, ev, ev.get("defeaters") or [], coverage_gate)
    und = confidence.undeveloped(gsn)
    if und:
        gaps.append(f"gsn: {len(und)} undeveloped goal(s): {', '.join(und)}")
    # A parent is red when any child is.

    def red(k):
        if status.get(k) == "gap":
            return True
        kids = gsn[k].get("supportedBy", [])
        bad = any(red(c) for c in kids)
        if bad:
            status[k] = "gap"
        return bad
    red("G0")
    return gsn, status, gaps


def to_yaml(gsn):
    return "# GSN argument of the emb-guard evidence bundle, gsn2x YAML dialect (ci/evidence writes it).\n" + \
        yaml.safe_dump(gsn, sort_keys=False, width=100, allow_unicode=True)


def _wrap(text, width=46, max_lines=7):
    words, lines, cur = text.split(), [], ""
    for w in words:
        if len(cur) + len(w) + 1 > width:
            lines.append(cur)
            cur = w
        else:
            cur = f"{cur} {w}".strip()
    lines.append(cur)
    if len(lines) > max_lines:
        lines = lines[:max_lines - 1] + [lines[max_lines - 1] + " ..."]
    return "\\n".join(line.replace('"', "'") for line in lines)


SHAPES = {"G": "box", "S": "parallelogram", "Sn": "circle", "C": "box", "A": "ellipse", "J": "ellipse",
          "D": "octagon"}


def _kind(k):
    return "Sn" if k.startswith("Sn") else k.split("_")[0].rstrip("0123456789")


def to_dot(gsn, status, with_solutions=True):
    """The picture; without solutions it is the overview (each requirement goal then says how many
    solutions it has and how many rest on a gap), which fits a page."""
    if not with_solutions:
        keep = {k: dict(v) for k, v in gsn.items() if _kind(k) != "Sn"}
        for k, v in keep.items():
            sols = [c for c in gsn[k].get("supportedBy", []) if _kind(c) == "Sn"]
            if sols:
                bad = sum(1 for c in sols if status.get(c) == "gap")
                kinds = sorted({c.split("_")[3] for c in sols if len(c.split("_")) > 3})
                v["text"] = f"{v['text'][:150]} [{len(sols)} solutions: {', '.join(kinds)}; " + \
                    (f"{bad} on a gap]" if bad else "all pass]")
                v["supportedBy"] = [c for c in v.get("supportedBy", []) if _kind(c) != "Sn"]
        gsn = keep
    out = ["digraph gsn {", "  rankdir=LR; ranksep=0.5; nodesep=0.12;",
           '  node [fontname="Helvetica", fontsize=10, style=filled, fillcolor="#ffffff"];',
           "  edge [arrowsize=0.6];"]
    for k, v in gsn.items():
        kind = _kind(k)
        label = f"{k}\\n{_wrap(v['text'], 40 if kind == 'Sn' else 52)}"
        shape = SHAPES.get(kind, "box")
        extra = ""
        if kind == "Sn":
            shape, label = "box", f"{k}\\n{_wrap(v['text'], 44, 4)}"
            extra = ', style="rounded,filled"'
        if kind == "C":
            extra = ', style="rounded,filled", fillcolor="#eef3ff"'
        if kind == "A":
            extra = ', fillcolor="#eef3ff"'
        color = "#c0392b" if status.get(k) == "gap" else "#1e7d32" if status.get(k) == "ok" else "#333333"
        if status.get(k) == "gap":
            extra += ', fillcolor="#fde2e1"'
        if kind == "D":  # counter-evidence: grey when resolved, amber while a residual risk stands
            color = "#777777" if status.get(k) == "resolved" else "#b9770e"
            extra = ', style="dashed,filled", fillcolor="#f4f4f4"' if status.get(k) == "resolved" else \
                ', style="dashed,filled", fillcolor="#fdf2e0"'
        if v.get("undeveloped"):
            label += "\\n(undeveloped)"
        out.append(f'  "{k}" [shape={shape}, label="{label}", color="{color}"{extra}];')
    for k, v in gsn.items():
        for c in v.get("supportedBy", []):
            out.append(f'  "{k}" -> "{c}";')
        for c in v.get("inContextOf", []):
            out.append(f'  "{k}" -> "{c}" [arrowhead=empty, style=dashed];')
        if v.get("challenges"):
            out.append(f'  "{k}" -> "{v["challenges"]}" [arrowhead=tee, style=dashed, color="#b9770e"];')
    out.append("}")
    return "\n".join(out) + "\n"


def render_svg(dot_text, svg_path):
    p = subprocess.run(["dot", "-Tsvg", "-o", svg_path], input=dot_text, text=True, stderr=subprocess.PIPE)
    return p.returncode == 0, p.stderr.strip()
