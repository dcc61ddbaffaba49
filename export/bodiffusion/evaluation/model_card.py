"""`bodiffusion card`: the model card's generated sections.

Between `<!-- results:start -->` and `<!-- results:end -->`: the tables of every `*.json`
evaluation report in the evaluation folder, and the live-budget comparison with the regression.
Between `<!-- recipes:start -->` and `<!-- recipes:end -->`: the training recipes screened on the
validation subset (`recipes/*.json` there, written by scripts/screen_recipes.sh). Between
`<!-- training:start -->` and `<!-- training:end -->`: size, steps and hours of each shipped model,
read from its sidecar. Between `<!-- spread:start -->` and `<!-- spread:end -->`: how well each
model's sample spread ranks the shown body's error (`spread/*.json`, written by `bodiffusion
spread`). Between `<!-- shown:start -->` and `<!-- shown:end -->`: the body as the live page shows
it, feet free and locked (`shown/*.json`, written by `bodiffusion evaluate --shown`), with the foot
stage's goals and the per-performer rows. Between `<!-- proportions:start -->` and
`<!-- proportions:end -->`: bodies of other proportions (`proportions/*.json`, `evaluate --proportions`).
Between `<!-- diffusion:start -->` and `<!-- diffusion:end -->`: does diffusion earn its steps — each
shipped model's denoising curve (`denoising/*.json`, `bodiffusion denoising`), its own samples' spread
and the body it shows, side by side, with the goals they are held to.
No number in them is copied by hand.
"""
from __future__ import annotations

import json
from pathlib import Path

from ..browser.export_onnx import DEFAULT_SAMPLES, DEFAULT_STEPS
from ..model.contact import TRUE_CONTACT
from .denoising import CURVE_GOAL_CM, CURVE_GOAL_T
from ..synthesis.inference import default_noise

START, END = "<!-- results:start -->", "<!-- results:end -->"
RECIPES = ("<!-- recipes:start -->", "<!-- recipes:end -->")
TRAINING = ("<!-- training:start -->", "<!-- training:end -->")
SPREAD = ("<!-- spread:start -->", "<!-- spread:end -->")
SHOWN = ("<!-- shown:start -->", "<!-- shown:end -->")
PROPORTIONS = ("<!-- proportions:start -->", "<!-- proportions:end -->")
DIFFUSION = ("<!-- diffusion:start -->", "<!-- diffusion:end -->")
SPREAD_GOAL_RHO = 0.5  # issue 25: a model's own samples spread where its body errs (Spearman ρ per window)
SOURCE_MARGIN = 0.10  # no source's MPJPE more than 10 % over the regression's
COLUMNS = [("mpjre_deg", "MPJRE°"), ("mpjre_geodesic_deg", "geodesic°"), ("mpjpe_cm", "MPJPE"),
           ("mpjve_cm_s", "MPJVE"), ("jitter", "Jitter"), ("jitter_gt", "Jitter GT"), ("hand_pe_cm", "Hand PE"),
           ("upper_pe_cm", "Upper PE"), ("lower_pe_cm", "Lower PE"), ("root_pe_cm", "Root PE"), ("fcacc", "FCAcc %"),
           ("foot_skate_cm_s", "Skate"), ("foot_skate_gt_cm_s", "Skate GT")]


NAMES = {"bodiffusion": "BoDiffusion (ours)", "regression": "regression baseline", "standing": "trivial: standing body",
         "spread": "ε-model (the paper's recipe)"}
PAPER_RECIPE = "BoDiffusion, the paper's recipe (ε)"  # reports in eval/epsilon: the model shipped before the x̂0 one


def _model_of(report: dict) -> str:
    """Which model a report is of: its file's stem (bodiffusion, regression) or standing."""
    return Path(report.get("model", "?")).stem


def _reports(dir_: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(dir_.glob("*.json"))]


def _label(report: dict, names: dict = NAMES) -> str:
    model = _model_of(report)
    label = names.get(model, model)
    if report.get("steps") or report.get("mirror"):
        label += f", {_setting(report)}"
    if report.get("noise") and report["noise"] != default_noise(report["mode"], report.get("fixed_noise") or False):
        label += {"per-window": ", a noise draw per window", "fixed": ", one noise for every window",
                  "constant": ", one noise pose for every frame"}.get(report["noise"], ", noise per frame")
    if report.get("smoothing"):
        label += ", 1€ filter"
    if report.get("reach"):
        label += ", IK to the tracking"
    return label


def _setting(report: dict) -> str:
    return _budget_words(report.get("steps"), report.get("samples") or 1, report.get("mirror", False))


def _budget_words(steps: int | None, samples: int, mirror: bool = False) -> str:
    """A model's sampling in words: its steps and samples (a diffusion model's), mirror-averaged or not (any model's)."""
    words = [f"{steps} DDIM step{'s' if steps != 1 else ''}"] if steps else []
    words += [f"mean of {samples} samples"] if steps and samples > 1 else []
    return ", ".join(words + (["mirror-averaged"] if mirror else []))


def _row(report: dict, names: dict) -> str:
    cells = [f"{report['overall'][k]:.2f}" if k in report["overall"] else "–" for k, _ in COLUMNS]  # – : older report
    return f"| {_label(report, names)} | " + " | ".join(cells) + " |"


def _table(reports: list[dict], names: dict = NAMES) -> list[str]:
    lines = ["| model | " + " | ".join(c for _, c in COLUMNS) + " |", "|---|" + "---|" * len(COLUMNS)]
    order = lambda r: (_model_of(r) != "bodiffusion", r.get("samples") or 1, r.get("steps") or 0,  # noqa: E731
                       _label(r, names))
    return lines + [_row(r, names) for r in sorted(reports, key=order)]


def _compared(offline: list[dict]) -> tuple[dict, dict, dict] | None:
    """The best offline diffusion report (by MPJPE), the regression's and the standing body's, all
    as the models give them (no IK after them)."""
    offline = [r for r in offline if not r.get("reach")]
    by = {_model_of(r): r for r in offline if not r.get("steps")}
    diffusion = [r for r in offline if _model_of(r) == "bodiffusion"]
    if not diffusion or "standing" not in by or "regression" not in by:
        return None
    return min(diffusion, key=lambda r: r["overall"]["mpjpe_cm"]), by["regression"], by["standing"]


def _checks(best: dict, regression: dict, standing: dict) -> list[str]:
    d, g, s = best["overall"], regression["overall"], standing["overall"]
    gain = 100 * (1 - d["lower_pe_cm"] / s["lower_pe_cm"])
    return [
        f"- Best offline setting: {_setting(best)}, MPJPE {d['mpjpe_cm']:.2f} cm "
        f"({'under' if d['mpjpe_cm'] < 7 else 'NOT under'} the 7 cm minimum; goal 4.5 cm).",
        f"- Lower PE {d['lower_pe_cm']:.2f} cm against the standing body's {s['lower_pe_cm']:.2f} cm: "
        f"{abs(gain):.0f}% {'better' if gain >= 0 else 'worse'} (minimum: 30% better).",
        f"- Jitter {d['jitter']:.2f} against the regression baseline's {g['jitter']:.2f} "
        f"({'below' if d['jitter'] < g['jitter'] else 'NOT below'}) and the ground truth's {d['jitter_gt']:.2f} "
        f"({d['jitter'] / d['jitter_gt']:.2f}×; goal within 1.5×).",
    ]


def _is_live(report: dict, budgets: dict) -> bool:
    """BoDiffusion as the page runs it on WASM: its live budget's steps and samples, as the model gives it."""
    return (_model_of(report) == "bodiffusion"
            and (report.get("steps"), report.get("samples") or 1, report.get("mirror", False)) == budgets["bodiffusion"]
            and not report.get("smoothing") and not report.get("reach")
            and report.get("noise") in (None, default_noise(report["mode"], report.get("fixed_noise") or False)))


def _live_goal(group: list[dict], budgets: dict) -> list[str]:
    """BoDiffusion at the live budget against the regression baseline: MPJPE, jitter and Lower PE at
    or below, FCAcc at or above, and no source more than SOURCE_MARGIN worse on MPJPE."""
    live = [r for r in group if _is_live(r, budgets)]
    regression = [r for r in group if _model_of(r) == "regression" and not r.get("smoothing")
                  and not r.get("reach")]
    if not live or not regression:
        return []
    d, g = live[0]["overall"], regression[0]["overall"]
    verdict = lambda ok: "met" if ok else "NOT met"  # noqa: E731
    cells = [(name, d[k], g[k], d[k] <= g[k] if lower else d[k] >= g[k])
             for k, name, lower in (("mpjpe_cm", "MPJPE", True), ("jitter", "jitter", True),
                                    ("lower_pe_cm", "Lower PE", True), ("fcacc", "FCAcc", False))]
    lines = [f"Live budget ({_budget_words(*budgets['bodiffusion'])}, as the page runs on WASM), BoDiffusion against "
             "the regression baseline:", ""]
    lines += [f"- {name} {a:.2f} against {b:.2f}: {verdict(ok)} ({'at or below' if name != 'FCAcc' else 'at or above'})."
              for name, a, b, ok in cells]
    for source, mine in live[0]["per_source"].items():
        ratio = mine["mpjpe_cm"] / regression[0]["per_source"][source]["mpjpe_cm"]
        lines.append(f"- {source}: MPJPE {mine['mpjpe_cm']:.2f} against {regression[0]['per_source'][source]['mpjpe_cm']:.2f} "
                     f"({100 * (ratio - 1):+.1f} %): {verdict(ratio <= 1 + SOURCE_MARGIN)} (at most +{100 * SOURCE_MARGIN:.0f} %).")
    return lines


def recipes_section(recipes_dir: Path) -> str:
    """Screened recipes: each `NAME_{offline,online}.json` pair a row, offline | online."""
    keys = (("mpjpe_cm", "MPJPE"), ("jitter", "Jitter"), ("lower_pe_cm", "Lower PE"), ("hand_pe_cm", "Hand PE"),
            ("fcacc", "FCAcc %"))
    reports = {p.stem: json.loads(p.read_text()) for p in sorted(recipes_dir.glob("*.json"))}
    names = sorted({stem.rsplit("_", 1)[0] for stem in reports})
    if not names:
        return "\n".join([RECIPES[0], "", "(no screening reports)", "", RECIPES[1]])
    head = " | ".join(f"{mode} {name}" for mode in ("offline", "online") for _, name in keys)
    lines = [RECIPES[0], "", f"| recipe | {head} | offline MPJPE per source |", "|---|" + "---|" * (2 * len(keys) + 1)]
    for name in names:
        cells = []
        for mode in ("offline", "online"):
            r = reports.get(f"{name}_{mode}")
            cells += [f"{r['overall'][k]:.2f}" if r else "–" for k, _ in keys]
        off = reports.get(f"{name}_offline")
        sources = ", ".join(f"{src} {v['mpjpe_cm']:.2f}" for src, v in off["per_source"].items()) if off else "–"
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {sources} |")
    return "\n".join(lines + ["", RECIPES[1]])


def _per_source(best: dict, regression: dict, standing: dict) -> list[str]:
    """MPJPE, Hand PE and Lower PE of the three per source: the pooled numbers weigh sources by frames."""
    metrics = (("mpjpe_cm", "MPJPE"), ("hand_pe_cm", "Hand PE"), ("lower_pe_cm", "Lower PE"))
    lines = [f"Per source, {_setting(best)} / regression / standing (cm):", "",
             "| source | clips | frames | " + " | ".join(name for _, name in metrics) + " |",
             "|---|---|---|" + "---|" * len(metrics)]
    for source, mine in best["per_source"].items():
        cells = [" / ".join(f"{r['per_source'][source][k]:.2f}" for r in (best, regression, standing)) for k, _ in metrics]
        lines.append(f"| {source} | {mine.get('clips', '?')} | {mine.get('frames', '?')} | " + " | ".join(cells) + " |")
    return lines


def _scope(report: dict) -> tuple:
    """Which frames a report measured: its mode and its subset (reports of one scope share a table)."""
    return report["mode"], report.get("max_clips_per_source"), report.get("clip_seconds")


def results_section(eval_dir: str | Path, budgets: dict) -> str:
    reports = _reports(Path(eval_dir))
    if not reports:
        raise ValueError(f"{eval_dir}: no evaluation reports")
    paper = _reports(Path(eval_dir) / "epsilon")
    lines = [START, ""]
    for key in sorted({_scope(r) for r in reports}, key=lambda k: (k[0] != "offline", k[1] is not None, k[2] or 0)):
        group = [r for r in reports if _scope(r) == key]
        mode = key[0]
        earlier = [r for r in paper if _scope(r) == key]
        r0 = group[0]
        scope = f"{r0['clips']} validation clips, {r0['frames']} frames at 30 Hz"
        if r0.get("max_clips_per_source"):
            scope += f"; at most {r0['max_clips_per_source']} clips per source, evenly spread"
        else:
            scope += ": the whole split"
        if r0.get("clip_seconds"):
            scope += f"; the first {r0['clip_seconds']:g} s of each"
        lines += [f"**{mode.capitalize()}** ({'stride-20 windows, blended' if mode == 'offline' else 'causal: each window ends at the current frame'}; {scope}). "
                  "Positions in cm, MPJVE in cm/s, jitter in m/s³ ÷ 100; FCAcc threshold "
                  f"{r0['fcacc_threshold_m_s']} m/s; Skate: horizontal foot speed (cm/s) where the true foot is in contact.", ""]
        lines += _table(group) + [""]
        compared = _compared(group) if mode == "offline" else None
        if compared:
            lines += _checks(*compared) + [""] + _per_source(*compared) + [""]
        goal = _live_goal(group, budgets)
        if goal:
            lines += goal + [""]
        if earlier:
            lines += [f"{PAPER_RECIPE}, {mode}, the same clips:", ""] + \
                _table(earlier, {**NAMES, "bodiffusion": PAPER_RECIPE}) + [""]
    lines.append(END)
    return "\n".join(lines)


def spread_section(spread_dir: Path) -> str:
    """Each `bodiffusion spread` report a row: which samples, their spread, how well it ranks the error."""
    reports = _reports(spread_dir)
    if not reports:
        return "\n".join([SPREAD[0], "", "(no spread reports)", "", SPREAD[1]])
    rho = lambda v: "–" if v is None else f"{v:.2f}"  # noqa: E731
    lines = [SPREAD[0], "", "| samples of | shown body | windows × samples | spread (lower / upper body) | "
             "ρ joint-frames | ρ within joint | ρ windows | shown MPJPE: most uncertain tenth / rest |", "|---|" + "---|" * 7]
    for r in reports:
        s, c = r["spread_cm"], r["rank_correlation"]
        lines.append(f"| {Path(r['spread_model']).name}, {r['steps']} steps | {Path(r['model']).name} | "
                     f"{r['windows']} × {r['samples']} | {s['all']:.2f} ({s['lower_body']:.2f} / {s['upper_body']:.2f}) | "
                     f"{rho(c['joint_frames'])} | {rho(c['within_joint'])} | {rho(c['windows'])} | "
                     f"{r['shown_mpjpe_cm_most_uncertain_tenth']:.2f} / {r['shown_mpjpe_cm_rest']:.2f} |")
    return "\n".join(lines + ["", SPREAD[1]])


def _shipped_onnx(sidecar_path: Path, sidecar: dict) -> str:
    """The graph a sidecar describes: its own .onnx, or its int8 variant alone where that is all that ships."""
    own = sidecar_path.with_suffix(".onnx")
    return own.name if own.exists() or "wasm_variant" not in sidecar else sidecar["wasm_variant"]


def training_section(models_dir: Path) -> str:
    lines = [TRAINING[0], "", "| file | kind | blocks × hidden (heads) | parameters | steps | hours | weights | data |",
             "|---|---|---|---|---|---|---|---|"]
    for path in sorted(models_dir.glob("*.json")):
        side = json.loads(path.read_text())
        if "trained_steps" not in side:
            continue
        if side["kind"] == "contact":
            lines.append(f"| {path.with_suffix('.onnx').name} | contact estimator | temporal convolutions | "
                         f"{side['parameters'] / 1e6:.2f} M | {side['trained_steps']} | {side['trained_hours']:.2f} | ema | "
                         f"{side.get('trained_on', 'train')} |")
            continue
        m = side["model"]
        lines.append(f"| {_shipped_onnx(path, side)} | {side['kind']} | {m['depth']} × {m['hidden']} ({m['heads']}) | "
                     f"{side['parameters'] / 1e6:.2f} M | {side['trained_steps']} | {side['trained_hours']:.2f} | "
                     f"{side.get('weights', 'ema')} | {side.get('trained_on', 'train')} |")
    return "\n".join(lines + ["", TRAINING[1]])


# The foot stage's goals (issue 23), as shown, against the same body with its feet free.
FEET_GOALS = {"skate_ratio": 2.0, "floor_cm": 0.3, "mpjpe_rise": 0.02, "jitter_rise": 0.05, "contact_fcacc": 90.0}


# How the feet of an as-shown row were placed: free, locked on the contact estimate, or locked on the
# ground truth's own labels (`evaluate --contact truth`: what a perfect estimate would give the stage).
FEET_ROWS = ("free", "locked", "locked, true contact")


def _shown_reports(shown_dir: Path) -> dict[tuple[str, str, str, int | None], dict]:
    """(model, backend, one of FEET_ROWS, DDIM steps or None) → its as-shown report."""
    out = {}
    for p in sorted(shown_dir.glob("*.json")):
        r = json.loads(p.read_text())
        feet = FEET_ROWS[0 if not r.get("feet") else 2 if r.get("contact_model") == TRUE_CONTACT else 1]
        out[(_model_of(r).split(".")[0], r.get("backend") or "wasm", feet, r.get("steps"))] = r
    return out


def live_budgets(models_dir: Path) -> dict[str, tuple[int, int, bool]]:
    """(DDIM steps, samples a window, mirror-averaged) the page runs each shipped diffusion model at: its sidecar's
    defaults in `models_dir`; without one there, the export's for BoDiffusion as an x̂0-model and the paper-recipe ε-model."""
    budgets = {"bodiffusion": (DEFAULT_STEPS["x0"], DEFAULT_SAMPLES["x0"], False),
               "spread": (DEFAULT_STEPS["epsilon"], DEFAULT_SAMPLES["epsilon"], False)}
    for name in budgets:
        side = models_dir / f"{name}.json"
        schedule = json.loads(side.read_text()).get("diffusion") if side.exists() else None
        if schedule:
            budgets[name] = (schedule["default_steps"], schedule.get("default_samples", 1), schedule.get("default_mirror", False))
    return budgets


def _live_steps(model: str, budgets: dict) -> int | None:
    """The steps the page runs a shipped model at (the regression has none)."""
    return budgets[model][0] if model in budgets else None


def _shown_label(model: str, steps: int | None, backend: str = "wasm", report: dict | None = None) -> str:
    """The model's name, its sampling (`steps`, and the samples and mirror-averaging of its `report`), its backend."""
    r = report or {}
    words = _budget_words(steps, r.get("samples") or 1, r.get("mirror", False))
    return NAMES.get(model, model) + (f", {words}" if words else "") + (", WebGPU (float32)" if backend == "webgpu" else "")


def _feet_cells(row: dict) -> list[str]:
    skate = row["foot_skate_cm_s"] / row["foot_skate_gt_cm_s"]
    contact = f"{row['contact_fcacc']:.1f} / {row['contact_f1']:.1f}" if "contact_fcacc" in row else "–"
    return [f"{row['mpjpe_cm']:.2f}", f"{row['lower_pe_cm']:.2f}", f"{row['jitter']:.2f} ({row['jitter_gt']:.2f})",
            f"{row['foot_skate_cm_s']:.1f} ({row['foot_skate_gt_cm_s']:.1f}, {skate:.1f}×)",
            f"{row['floor_cm']:.2f} ({row['floor_gt_cm']:.2f})", f"{row['foot_slide_mm']:.2f} ({row['foot_slide_gt_mm']:.2f})",
            f"{row['fcacc']:.1f}", contact, f"{row['lag_frames']:.2f}" if "lag_frames" in row else "–"]


def _feet_goals(free: dict, locked: dict) -> list[str]:
    verdict = lambda ok: "met" if ok else "NOT met"  # noqa: E731
    o, f = locked["overall"], free["overall"]
    rows = {"pooled": o, **locked["per_source"]}
    lines = []
    for name, r in rows.items():
        ratio = r["foot_skate_cm_s"] / r["foot_skate_gt_cm_s"]
        lines.append(f"- {name}: skating {ratio:.2f}× the ground truth's ({verdict(ratio <= FEET_GOALS['skate_ratio'])}, "
                     f"at most {FEET_GOALS['skate_ratio']:g}×); floor {r['floor_cm']:.2f} cm "
                     f"({verdict(r['floor_cm'] <= FEET_GOALS['floor_cm'])}, at most {FEET_GOALS['floor_cm']:g} cm)")
    mpjpe, jitter = o["mpjpe_cm"] / f["mpjpe_cm"] - 1, o["jitter"] / f["jitter"] - 1
    lines += [f"- MPJPE {o['mpjpe_cm']:.2f} against {f['mpjpe_cm']:.2f} with the feet free ({100 * mpjpe:+.1f} %: "
              f"{verdict(mpjpe <= FEET_GOALS['mpjpe_rise'])}, at most +{100 * FEET_GOALS['mpjpe_rise']:g} %); jitter "
              f"{o['jitter']:.2f} against {f['jitter']:.2f} ({100 * jitter:+.1f} %: {verdict(jitter <= FEET_GOALS['jitter_rise'])}, "
              f"at most +{100 * FEET_GOALS['jitter_rise']:g} %)"]
    if "contact_fcacc" in o:
        lines.append(f"- contact estimate: balanced accuracy {o['contact_fcacc']:.1f} % "
                     f"({verdict(o['contact_fcacc'] >= FEET_GOALS['contact_fcacc'])}, at least {FEET_GOALS['contact_fcacc']:g} %), "
                     f"F1 {o['contact_f1']:.1f} %")
    return lines


def shown_section(shown_dir: Path, budgets: dict) -> str:
    reports = _shown_reports(shown_dir)
    if not reports:
        return "\n".join([SHOWN[0], "", "(no as-shown reports)", "", SHOWN[1]])
    r0 = next(iter(reports.values()))
    head = ["MPJPE", "Lower PE", "Jitter (GT)", "Skate cm/s (GT, ratio)", "Floor cm (GT)", "Slide mm/frame (GT)",
            "FCAcc % (pose)", "contact FCAcc / F1 %", "lag frames"]
    lines = [SHOWN[0], "", f"Online, as the live page shows the body ({r0['clips']} validation clips, {r0['frames']} frames: "
             "the whole split; the weights the page loads on WASM — BoDiffusion's int8 graph, each window run alone as "
             "the page runs it —, or on WebGPU where the row says so, the 1€ filter, the arms' IK, then the feet free or "
             "locked by the foot stage; *locked, true contact*: the stage planting on the ground truth's own labels "
             "instead of the estimate, what a perfect contact estimate would give it). In brackets the ground truth's own. *Lag*: the delay (30 Hz frames) of the "
             "shown pelvis's velocity behind the true one that matches them best (the model's own and the 1€ "
             "filter's; the foot stage does not move the pelvis).", "",
             "| model | feet | " + " | ".join(head) + " |", "|---|---|" + "---|" * len(head)]
    order = lambda kv: (kv[0][0] != "bodiffusion", kv[0][3] != _live_steps(kv[0][0], budgets), kv[0][3] or 0, kv[0][1] != "wasm",  # noqa: E731
                        FEET_ROWS.index(kv[0][2]))
    shown = sorted(reports.items(), key=order)
    for (model, backend, feet, steps), r in shown:
        lines.append(f"| {_shown_label(model, steps, backend, r)} | {feet} | " + " | ".join(_feet_cells(r["overall"])) + " |")
    lines += ["", "Per source:", "", "| model | feet | source | " + " | ".join(head) + " |", "|---|---|---|" + "---|" * len(head)]
    for (model, backend, feet, steps), r in shown:
        for source, row in r["per_source"].items():
            lines.append(f"| {_shown_label(model, steps, backend, r)} | {feet} | {source} | " + " | ".join(_feet_cells(row)) + " |")
    for model, backend in (("bodiffusion", "wasm"), ("bodiffusion", "webgpu"), ("regression", "wasm")):
        live = {feet: reports.get((model, backend, feet, _live_steps(model, budgets))) for feet in ("free", "locked")}
        if live["free"] and live["locked"]:
            label = _shown_label(model, _live_steps(model, budgets), backend, live["locked"])
            lines += ["", f"The foot stage's goals, {label}:", ""] + _feet_goals(live["free"], live["locked"])
    performers = [(_shown_label(m, None, b), r) for (m, b, feet, steps), r in shown
                  if feet == "locked" and steps == _live_steps(m, budgets) and "per_subject" in r]
    if performers:
        lines += ["", "Per performer (as shown, feet locked), MPJPE / Lower PE cm — Bandai names no actors: its rows are its two datasets:", "",
                  "| performer | clips | frames | " + " | ".join(label for label, _ in performers) + " |",
                  "|---|---|---|" + "---|" * len(performers)]
        for name, row in performers[0][1]["per_subject"].items():
            cells = [f"{r['per_subject'][name]['mpjpe_cm']:.2f} / {r['per_subject'][name]['lower_pe_cm']:.2f}" for _, r in performers]
            lines.append(f"| {name} | {row['clips']} | {row['frames']} | " + " | ".join(cells) + " |")
    return "\n".join(lines + ["", SHOWN[1]])


def proportions_section(dir_: Path) -> str:
    reports = _reports(dir_)
    if not reports:
        return "\n".join([PROPORTIONS[0], "", "(no proportions reports)", "", PROPORTIONS[1]])
    r0 = reports[0]
    mode = f"{r0['mode']}, {r0['steps']} DDIM steps" if r0.get("steps") else r0["mode"]
    floors = "floor_mpjpe_cm" in r0["variants"]["ours"]
    hung = [r for r in reports if "hung_mpjpe_cm" in r["variants"]["ours"]]
    names = [NAMES.get(_model_of(r).split('.')[0], _model_of(r)) for r in reports]
    lines = [PROPORTIONS[0], "", f"MPJPE cm (× the model's own skeleton) on bodies of other proportions, calibrated by head height "
             f"as the page does ({r0['clips']} validation clips, {mode}{', as shown' if r0.get('shown') else ''})"
             + ("; *floor*: what the true motion itself scores so, its pelvis hung under the calibrated head as every "
                "prediction's is — the part no model can remove" if floors else "")
             + ("; *pose only*: against that hung truth instead (the same motion on our skeleton, its head at the "
                "calibrated head: what the page draws for a perfect model), where the floor is 0" if hung else "") + ":", "",
             "| body | " + " | ".join(names) + (" | floor |" if floors else " |")
             + "".join(f" {NAMES.get(_model_of(r).split('.')[0], _model_of(r))}, pose only |" for r in hung),
             "|---|" + "---|" * (len(reports) + floors + len(hung))]
    for name in r0["variants"]:
        cells = [f"{r['variants'][name]['overall']['mpjpe_cm']:.2f} ({r['variants'][name]['mpjpe_vs_ours']:.2f}×)" for r in reports]
        cells += [f"{r0['variants'][name]['floor_mpjpe_cm']:.2f}"] if floors else []
        cells += [f"{r['variants'][name]['hung_mpjpe_cm']:.2f} ({r['variants'][name]['hung_vs_ours']:.2f}×)" for r in hung]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines + ["", PROPORTIONS[1]])


def diffusion_section(eval_dir: Path, budgets: dict) -> str:
    """Issue 25's comparison: per shipped model at the live budget, as shown with the feet locked, whether
    it reads x_t (its x̂0 given the truth noised to t, on the graph the page runs), whether its own
    samples spread where its body errs, and its body; then the goals and which model wins."""
    shown = {m: r for (m, backend, feet, steps), r in _shown_reports(eval_dir / "shown").items()
             if backend == "wasm" and feet == "locked" and steps == _live_steps(m, budgets)}
    if not shown:
        return "\n".join([DIFFUSION[0], "", "(no as-shown reports)", "", DIFFUSION[1]])
    curves = {Path(r["model"]).name: r["mpjpe_cm_at_t"] for r in _reports(eval_dir / "denoising")}
    spreads = {(Path(r["model"]).name, r["steps"]): r for r in _reports(eval_dir / "spread") if r["model"] == r["spread_model"]}
    times = next(iter(curves.values())).keys() if curves else []
    lines = [DIFFUSION[0], "", "Each model at the page's live budget (the ε-model: the paper's recipe, no longer shipped): the graph the page runs on WASM; x̂0's MPJPE (cm, "
             "head-relative, 256 validation windows) given the true motion noised to t; its own samples (4 per window, "
             "1 024 validation windows, the last frame) — their spread (cm, lower body) and Spearman's ρ per window "
             "between that spread and its body's error; its body online as the page shows it (the whole validation "
             "split, feet locked).", "",
             "| model | forwards a window | x̂0 error at t = " + " / ".join(times) + " | own samples' spread, lower body (ρ windows) | "
             "MPJPE | Lower PE | Jitter (GT) | Skate cm/s (× GT) | FCAcc % (pose) |", "|---|" + "---|" * 8]
    order = sorted(shown, key=lambda m: (m != "bodiffusion", m))
    for m in order:
        r, o = shown[m], shown[m]["overall"]
        graph = Path(r["model"]).name
        curve = curves.get(graph)
        spread = spreads.get((graph, r.get("steps")))
        rho = "–" if spread is None or spread["rank_correlation"]["windows"] is None else f"{spread['rank_correlation']['windows']:.2f}"
        lines.append(f"| {_shown_label(m, r.get('steps'), report=r)} ({graph}) | {(r.get('steps') or 1) * (r.get('samples') or 1) * (2 if r.get('mirror') else 1)} | "
                     + (" / ".join(f"{v:.2f}" for v in curve.values()) if curve else "– (no noisy input)") + " | "
                     + (f"{spread['spread_cm']['lower_body']:.2f} ({rho})" if spread else "–") + " | "
                     f"{o['mpjpe_cm']:.2f} | {o['lower_pe_cm']:.2f} | {o['jitter']:.2f} ({o['jitter_gt']:.2f}) | "
                     f"{o['foot_skate_cm_s']:.1f} ({o['foot_skate_cm_s'] / o['foot_skate_gt_cm_s']:.2f}×) | {o['fcacc']:.1f} |")
    verdict = lambda ok: "met" if ok else "NOT met"  # noqa: E731
    lines += ["", "Its goals (issue 25):", ""]
    regression = shown.get("regression", {}).get("overall")
    for m in order:
        r, o = shown[m], shown[m]["overall"]
        if r.get("steps") is None:
            continue
        graph = Path(r["model"]).name
        curve, spread = curves.get(graph), spreads.get((graph, r.get("steps")))
        parts = []
        if curve:
            worst = max(v for t, v in curve.items() if int(t) <= CURVE_GOAL_T)
            parts.append(f"x̂0 within {worst:.2f} cm at t ≤ {CURVE_GOAL_T} ({verdict(worst <= CURVE_GOAL_CM)}, at most {CURVE_GOAL_CM:g})")
        if spread:
            rho = spread["rank_correlation"]["windows"]
            parts.append(f"its samples' ρ {'–' if rho is None else f'{rho:.2f}'} ({verdict(rho is not None and rho >= SPREAD_GOAL_RHO)}, "
                         f"at least {SPREAD_GOAL_RHO:g}; spread {spread['spread_cm']['all']:.2f} cm)")
        if regression:
            better = lambda key, lower=True: (o[key] <= regression[key]) if lower else (o[key] >= regression[key])  # noqa: E731
            parts.append(f"against the regression's: MPJPE {o['mpjpe_cm']:.2f} and {regression['mpjpe_cm']:.2f} ({verdict(better('mpjpe_cm'))}, at or below), "
                         f"skating {o['foot_skate_cm_s']:.2f} and {regression['foot_skate_cm_s']:.2f} cm/s ({verdict(better('foot_skate_cm_s'))}, at or below), "
                         f"jitter {o['jitter']:.3f} and {regression['jitter']:.3f} ({verdict(better('jitter'))}, at or below), "
                         f"FCAcc {o['fcacc']:.1f} and {regression['fcacc']:.1f} % ({verdict(better('fcacc', False))}, at or above)")
        lines.append(f"- {_shown_label(m, r.get('steps'), report=r)}: " + "; ".join(parts))
    best = min(shown, key=lambda m: shown[m]["overall"]["mpjpe_cm"])
    b = shown[best]["overall"]
    rivals = [m for m in shown if m != best]
    calm = all(b["foot_skate_cm_s"] <= shown[m]["overall"]["foot_skate_cm_s"] and b["jitter"] <= shown[m]["overall"]["jitter"] for m in rivals)
    lines.append(f"- the winner on MPJPE: {_shown_label(best, shown[best].get('steps'), report=shown[best])} ({b['mpjpe_cm']:.2f} cm), "
                 f"{'at' if calm else 'NOT at'} equal or better skating and jitter than "
                 + ", ".join(f"{NAMES.get(m, m)} ({shown[m]['overall']['foot_skate_cm_s']:.2f} cm/s, {shown[m]['overall']['jitter']:.3f})" for m in rivals)
                 + f" against its {b['foot_skate_cm_s']:.2f} cm/s, {b['jitter']:.3f}")
    return "\n".join(lines + ["", DIFFUSION[1]])


def _replace(text: str, markers: tuple[str, str], section: str, card: Path) -> str:
    if markers[0] not in text or markers[1] not in text:
        raise ValueError(f"{card}: no {markers[0]} … {markers[1]} markers")
    head, rest = text.split(markers[0], 1)
    return head + section + rest.split(markers[1], 1)[1]


def update_card(card: str | Path, eval_dir: str | Path) -> None:
    card = Path(card)
    budgets = live_budgets(card.parent)
    text = _replace(card.read_text(), (START, END), results_section(eval_dir, budgets), card)
    text = _replace(text, RECIPES, recipes_section(Path(eval_dir) / "recipes"), card)
    text = _replace(text, SPREAD, spread_section(Path(eval_dir) / "spread"), card)
    text = _replace(text, SHOWN, shown_section(Path(eval_dir) / "shown", budgets), card)
    text = _replace(text, PROPORTIONS, proportions_section(Path(eval_dir) / "proportions"), card)
    text = _replace(text, DIFFUSION, diffusion_section(Path(eval_dir), budgets), card)
    card.write_text(_replace(text, TRAINING, training_section(card.parent), card))
