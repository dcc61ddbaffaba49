"""`bodiffusion card`: the model card's results section, generated from evaluation JSON files.

The table between the card's `<!-- results:start -->` and `<!-- results:end -->` markers is
rewritten from every `*.json` report in the evaluation folder, so no number is copied by hand.
"""
from __future__ import annotations

import json
from pathlib import Path

START, END = "<!-- results:start -->", "<!-- results:end -->"
COLUMNS = [("mpjre_deg", "MPJRE°"), ("mpjre_geodesic_deg", "geodesic°"), ("mpjpe_cm", "MPJPE"),
           ("mpjve_cm_s", "MPJVE"), ("jitter", "Jitter"), ("jitter_gt", "Jitter GT"), ("hand_pe_cm", "Hand PE"),
           ("upper_pe_cm", "Upper PE"), ("lower_pe_cm", "Lower PE"), ("root_pe_cm", "Root PE"), ("fcacc", "FCAcc %")]


def _label(report: dict) -> str:
    model = Path(report.get("model", "?")).stem
    name = {"bodiffusion": "BoDiffusion (ours)", "regression": "regression baseline", "standing": "trivial: standing body"}
    label = name.get(model, model)
    return f"{label}, {report['steps']} DDIM steps" if report.get("steps") else label


def _row(report: dict) -> str:
    cells = [f"{report['overall'][k]:.2f}" for k, _ in COLUMNS]
    return f"| {_label(report)} | " + " | ".join(cells) + " |"


def _table(reports: list[dict]) -> list[str]:
    lines = ["| model | " + " | ".join(c for _, c in COLUMNS) + " |", "|---|" + "---|" * len(COLUMNS)]
    order = lambda r: (Path(r.get("model", "")).stem != "bodiffusion", r.get("steps") or 0, _label(r))  # noqa: E731
    return lines + [_row(r) for r in sorted(reports, key=order)]


def _checks(offline: list[dict]) -> list[str]:
    by = {Path(r.get("model", "")).stem + str(r.get("steps") or ""): r["overall"] for r in offline}
    diffusion = [r for r in offline if Path(r.get("model", "")).stem == "bodiffusion"]
    if not diffusion or "standing" not in by or "regression" not in by:
        return []
    best = min(diffusion, key=lambda r: r["overall"]["mpjpe_cm"])
    d, s, g = best["overall"], by["standing"], by["regression"]
    gain = 100 * (1 - d["lower_pe_cm"] / s["lower_pe_cm"])
    return [
        f"- Best offline setting: {best['steps']} steps, MPJPE {d['mpjpe_cm']:.2f} cm "
        f"({'under' if d['mpjpe_cm'] < 7 else 'NOT under'} the 7 cm minimum; goal 4.5 cm).",
        f"- Lower PE {d['lower_pe_cm']:.2f} cm against the standing body's {s['lower_pe_cm']:.2f} cm: "
        f"{gain:.0f}% better (minimum 30%).",
        f"- Jitter {d['jitter']:.2f} against the regression baseline's {g['jitter']:.2f} "
        f"({'below' if d['jitter'] < g['jitter'] else 'NOT below'}) and the ground truth's {d['jitter_gt']:.2f} "
        f"({d['jitter'] / d['jitter_gt']:.2f}×; goal within 1.5×).",
    ]


def results_section(eval_dir: str | Path) -> str:
    reports = [json.loads(p.read_text()) for p in sorted(Path(eval_dir).glob("*.json"))]
    if not reports:
        raise ValueError(f"{eval_dir}: no evaluation reports")
    lines = [START, ""]
    for mode in ("offline", "online"):
        group = [r for r in reports if r["mode"] == mode]
        if not group:
            continue
        r0 = group[0]
        scope = f"{r0['clips']} validation clips, {r0['frames']} frames at 30 Hz"
        if r0.get("max_clips_per_source"):
            scope += f" (at most {r0['max_clips_per_source']} clips per source, evenly spread)"
        lines += [f"**{mode.capitalize()}** ({'stride-20 windows, blended' if mode == 'offline' else 'causal: each window ends at the current frame'}; {scope}). "
                  "Positions in cm, MPJVE in cm/s, jitter in m/s³ ÷ 100; FCAcc threshold "
                  f"{r0['fcacc_threshold_m_s']} m/s.", ""]
        lines += _table(group) + [""]
        if mode == "offline":
            lines += _checks(group) + [""]
    lines.append(END)
    return "\n".join(lines)


def update_card(card: str | Path, eval_dir: str | Path) -> None:
    card = Path(card)
    text = card.read_text()
    if START not in text or END not in text:
        raise ValueError(f"{card}: no {START} … {END} markers")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    card.write_text(head + results_section(eval_dir) + tail)
