import json

from bodiffusion.core.skeleton import Skeleton
from bodiffusion.evaluation.evaluate import evaluate
from bodiffusion.evaluation.model_card import diffusion_section, live_budgets, update_card
from bodiffusion.synthesis.inference import StandingPredictor

from test_dataset_cli import folder


def mpjpe_of(report):
    return f"{report['overall']['mpjpe_cm']:.2f}"


def test_card_tables_come_from_the_reports_and_sidecars(tmp_path):
    mocap = folder(tmp_path)
    evals = tmp_path / "models/eval"
    evals.mkdir(parents=True)
    report = evaluate(StandingPredictor(), mocap, Skeleton.load(), "offline")
    for name, steps, samples in (("standing", None, None), ("models/regression.onnx", None, None),
                                 ("models/bodiffusion.onnx", 2, 1), ("models/bodiffusion.onnx", 10, 4)):
        (evals / f"{name.split('/')[-1]}{samples}.json").write_text(json.dumps(
            {**report, "model": name, "steps": steps, "samples": samples, "noise": "per-window" if steps else None}))
    ik = {**report, "overall": {**report["overall"], "mpjpe_cm": 0.01, "lower_pe_cm": 0.01}}  # better, but after IK
    (evals / "bodiffusion_reach.json").write_text(json.dumps(
        {**ik, "model": "models/bodiffusion.onnx", "steps": 10, "samples": 4, "noise": "per-window", "reach": True}))
    (tmp_path / "models/bodiffusion.json").write_text(json.dumps(
        {"kind": "diffusion", "model": {"depth": 3, "hidden": 256, "heads": 4}, "parameters": 4.2e6,
         "trained_steps": 1234, "trained_hours": 1.5, "weights": "model", "trained_on": "train + val (final fit)"}))
    card = tmp_path / "models/MODEL_CARD.md"
    card.write_text("# card\n<!-- training:start -->\nold\n<!-- training:end -->\n"
                    "<!-- results:start -->\nold\n<!-- results:end -->\n<!-- recipes:start -->\nold\n<!-- recipes:end -->\n"
                    "<!-- spread:start -->\nold\n<!-- spread:end -->\n<!-- shown:start -->\nold\n<!-- shown:end -->\n"
                    "<!-- proportions:start -->\nold\n<!-- proportions:end -->\n"
                    "<!-- diffusion:start -->\nold\n<!-- diffusion:end -->\ntail\n")
    (tmp_path / "models/spread.json").write_text(json.dumps(  # shipped as its int8 variant alone
        {"kind": "diffusion", "model": {"depth": 3, "hidden": 256, "heads": 4}, "parameters": 4.0e6,
         "trained_steps": 99, "trained_hours": 9.2, "wasm_variant": "spread.int8.onnx"}))
    (evals / "spread").mkdir()
    (evals / "spread/eps.json").write_text(json.dumps(
        {"model": "models/bodiffusion.int8.onnx", "spread_model": "models/spread.int8.onnx", "steps": 5, "windows": 64,
         "samples": 4, "spread_cm": {"all": 5.891, "lower_body": 9.2, "upper_body": 4.0},
         "rank_correlation": {"joint_frames": 0.692, "within_joint": None, "windows": 0.565},
         "shown_mpjpe_cm_most_uncertain_tenth": 8.66, "shown_mpjpe_cm_rest": 4.78}))
    (evals / "epsilon").mkdir()  # the paper's recipe, an earlier model: a table of its own
    (evals / "epsilon/diffusion.json").write_text(json.dumps({**report, "model": "models/bodiffusion.onnx", "steps": 50,
                                                               "samples": 1, "noise": "per-window"}))
    (evals / "recipes").mkdir()
    for mode in ("offline", "online"):
        (evals / f"recipes/x0-fk_{mode}.json").write_text(json.dumps({**report, "mode": mode}))
    # As shown: feet free and locked; the locked body skates at the ground truth's own speed, one
    # source in the floor, and its contact estimate is scored.
    (evals / "shown").mkdir()
    o = report["overall"]
    (evals / "shown/free.json").write_text(json.dumps({**report, "model": "models/bodiffusion.int8.onnx", "steps": 2, "feet": None}))
    locked = {**o, "foot_skate_cm_s": o["foot_skate_gt_cm_s"], "contact_fcacc": 91.0, "contact_f1": 95.0}
    sources = {src: {**row, "floor_cm": 0.5 if src == "cmu" else 0.0} for src, row in report["per_source"].items()}
    (evals / "shown/locked.json").write_text(json.dumps({**report, "overall": locked, "per_source": sources,
                                                         "model": "models/bodiffusion.int8.onnx", "steps": 2,
                                                         "feet": {"plant_above": 0.7}}))
    # The stage on the ground truth's own labels (evaluate --contact truth): a row of its own, not the goals'.
    (evals / "shown/truth.json").write_text(json.dumps({**report, "overall": {**locked, "mpjpe_cm": 55.0},
                                                        "model": "models/bodiffusion.int8.onnx", "steps": 2,
                                                        "feet": {"plant_above": 0.7}, "contact_model": "truth"}))
    # The same at 5 steps: a row of its own, not the one the goals are judged on (the page runs 2).
    (evals / "shown/free5.json").write_text(json.dumps({**report, "overall": {**o, "mpjpe_cm": 99.0},
                                                        "model": "models/bodiffusion.int8.onnx", "steps": 5, "feet": None}))
    # On WebGPU the float32 graph: rows and goals of its own, beside WASM's.
    (evals / "shown/gpu_free.json").write_text(json.dumps({**report, "overall": {**o, "mpjpe_cm": 77.0},
                                                           "model": "models/bodiffusion.onnx", "steps": 2, "feet": None,
                                                           "backend": "webgpu"}))
    (evals / "shown/gpu_locked.json").write_text(json.dumps({**report, "model": "models/bodiffusion.onnx", "steps": 2,
                                                             "feet": {"plant_above": 0.7}, "backend": "webgpu"}))
    (evals / "proportions").mkdir()
    (evals / "proportions/regression.json").write_text(json.dumps(
        {**report, "model": "models/regression.onnx", "variants": {
            "ours": {"overall": {"mpjpe_cm": 4.0}, "mpjpe_vs_ours": 1.0, "floor_mpjpe_cm": 0.0,
                     "hung_mpjpe_cm": 4.0, "hung_vs_ours": 1.0},
            "legs +7 %": {"overall": {"mpjpe_cm": 4.4}, "mpjpe_vs_ours": 1.1, "floor_mpjpe_cm": 1.5,
                          "hung_mpjpe_cm": 4.2, "hung_vs_ours": 1.05}}}))
    update_card(card, evals)
    text = card.read_text()
    assert "\nold\n" not in text and text.endswith("tail\n")
    assert "| BoDiffusion (ours), 2 DDIM steps | locked | " in text and "| BoDiffusion (ours), 2 DDIM steps | free | " in text
    assert "| BoDiffusion (ours), 5 DDIM steps | free | 99.00 |" in text and "against 99.00" not in text
    assert "| BoDiffusion (ours), 2 DDIM steps | locked, true contact | 55.00 |" in text and "55.00 against" not in text
    assert text.index("| BoDiffusion (ours), 2 DDIM steps | locked | ") < text.index("| locked, true contact | 55.00")
    assert "| BoDiffusion (ours), 2 DDIM steps, WebGPU (float32) | free | 77.00 |" in text
    assert "The foot stage's goals, BoDiffusion (ours), 2 DDIM steps, WebGPU (float32):" in text
    assert "| performer | clips | frames | BoDiffusion (ours) | BoDiffusion (ours), WebGPU (float32) |" in text
    assert "- pooled: skating 1.00× the ground truth's (met, at most 2×)" in text
    assert "- cmu: skating" in text and "floor 0.50 cm (NOT met, at most 0.3 cm)" in text
    assert "- contact estimate: balanced accuracy 91.0 % (met, at least 90 %), F1 95.0 %" in text
    assert "| legs +7 % | 4.40 (1.10×) | 1.50 | 4.20 (1.05×) |" in text
    assert "| body | regression baseline | floor | regression baseline, pose only |" in text
    # The live budget (2 steps, one sample) against the regression: equal numbers meet "at or below".
    assert f"- MPJPE {mpjpe_of(report)} against {mpjpe_of(report)}: met (at or below)." in text
    assert "- cmu: MPJPE" in text and "(+0.0 %): met (at most +10 %)." in text
    o = report["overall"]
    assert "| BoDiffusion, the paper's recipe (ε), 50 DDIM steps |" in text
    assert f"| x0-fk | {o['mpjpe_cm']:.2f} | {o['jitter']:.2f} |" in text  # the screened recipe, offline first
    assert "| bodiffusion.onnx | diffusion | 3 × 256 (4) | 4.20 M | 1234 | 1.50 | model | train + val (final fit) |" in text
    assert "| spread.int8.onnx | diffusion | 3 × 256 (4) | 4.00 M | 99 | 9.20 | ema | train |" in text  # sidecars before the field
    assert "| spread.int8.onnx | diffusion | 3 × 256 (4) | 4.00 M | 99 | 9.20 | ema |" in text
    assert "| spread.int8.onnx, 5 steps | bodiffusion.int8.onnx | 64 × 4 | 5.89 (9.20 / 4.00) | 0.69 | – | 0.56 | 8.66 / 4.78 |" in text
    mpjpe = f"{report['overall']['mpjpe_cm']:.2f}"
    assert f"| BoDiffusion (ours), 2 DDIM steps | " in text and mpjpe in text
    assert f"| BoDiffusion (ours), 10 DDIM steps, mean of 4 samples | " in text  # offline's own noise: not named
    assert "| trivial: standing body |" in text and "| regression baseline |" in text
    assert "Lower PE" in text and "0% better (minimum: 30% better)" in text  # the same numbers: no gain
    assert "| BoDiffusion (ours), 10 DDIM steps, mean of 4 samples, IK to the tracking | " in text  # listed, not compared
    cmu = report["per_source"]["cmu"]
    assert cmu["clips"] == report["clips"] and cmu["frames"] == report["frames"]  # one source
    m = f"{cmu['mpjpe_cm']:.2f}"
    assert f"| cmu | {cmu['clips']} | {cmu['frames']} | {m} / {m} / {m} |" in text  # per source: diffusion / regression / standing


def test_the_live_goal_says_where_it_is_not_met(tmp_path):
    mocap = folder(tmp_path)
    evals = tmp_path / "eval"
    evals.mkdir()
    report = evaluate(StandingPredictor(), mocap, Skeleton.load(), "online")
    worse = {**report, "overall": {**report["overall"], "mpjpe_cm": report["overall"]["mpjpe_cm"] * 1.2},
             "per_source": {"cmu": {**report["per_source"]["cmu"], "mpjpe_cm": report["per_source"]["cmu"]["mpjpe_cm"] * 1.2}}}
    (evals / "regression.json").write_text(json.dumps({**report, "model": "models/regression.onnx"}))
    (evals / "diffusion.json").write_text(json.dumps({**worse, "model": "models/bodiffusion.onnx", "steps": 2,
                                                       "samples": 1, "noise": "per-frame"}))
    subset = {**report, "model": "models/regression.onnx", "max_clips_per_source": 1, "clip_seconds": 2.0}
    (evals / "regression_subset.json").write_text(json.dumps(subset))  # another scope: a table of its own
    card = tmp_path / "MODEL_CARD.md"
    card.write_text("<!-- training:start --><!-- training:end --><!-- results:start --><!-- results:end -->"
                    "<!-- recipes:start --><!-- recipes:end --><!-- spread:start --><!-- spread:end -->"
                    "<!-- shown:start --><!-- shown:end --><!-- proportions:start --><!-- proportions:end -->"
                    "<!-- diffusion:start --><!-- diffusion:end -->")
    update_card(card, evals)
    text = card.read_text()
    assert f"- MPJPE {mpjpe_of(worse)} against {mpjpe_of(report)}: NOT met (at or below)." in text
    assert "(+20.0 %): NOT met (at most +10 %)." in text and "(no screening reports)" in text
    assert "(no spread reports)" in text
    assert text.count("**Online**") == 2 and ": the whole split)." in text and "the first 2 s of each" in text
    assert text.index(": the whole split") < text.index("the first 2 s of each")  # the whole split first


def test_the_diffusion_section_holds_each_model_to_its_goals(tmp_path):
    """Issue 25's table: each shipped model at the live budget with its denoising curve (on the graph
    the page runs), its own samples' spread and its body as shown; a curve that stays above 1 cm at
    t ≤ 100, a ρ under 0.5 or a body worse than the regression's is NOT met; the MPJPE winner is named,
    and whether it is also at equal or better skating and jitter."""
    (tmp_path / "shown").mkdir()
    (tmp_path / "denoising").mkdir()
    (tmp_path / "spread").mkdir()
    body = {"mpjpe_cm": 4.9, "lower_pe_cm": 8.7, "jitter": 1.43, "jitter_gt": 1.07, "foot_skate_cm_s": 5.7,
            "foot_skate_gt_cm_s": 3.1, "fcacc": 87.0}
    shown = {"bodiffusion": ("models/bodiffusion.int8.onnx", 2, body),
             "regression": ("models/regression.onnx", None, {**body, "mpjpe_cm": 4.94, "jitter": 1.38, "foot_skate_cm_s": 5.6}),
             "spread": ("models/spread.int8.onnx", 5, {**body, "mpjpe_cm": 7.1, "jitter": 2.4, "foot_skate_cm_s": 10.2})}
    for name, (model, steps, overall) in shown.items():
        (tmp_path / f"shown/{name}.json").write_text(json.dumps(
            {"model": model, "steps": steps, "samples": 1 if steps else None, "feet": {"plant_above": 0.5},
             "overall": overall, "per_source": {}}))
    curves = {"bodiffusion.int8": {"0": 4.9, "50": 4.9, "100": 4.9, "999": 5.0},
              "spread.int8": {"0": 0.17, "50": 0.89, "100": 0.95, "999": 42.0}}
    for name, curve in curves.items():
        (tmp_path / f"denoising/{name}.json").write_text(json.dumps({"model": f"models/{name}.onnx", "mpjpe_cm_at_t": curve}))
    for name, steps, rho in (("bodiffusion.int8", 2, 0.74), ("spread.int8", 5, 0.45), ("bodiffusion.int8", 5, 0.1)):
        (tmp_path / f"spread/{name}{steps}.json").write_text(json.dumps(
            {"model": f"models/{name}.onnx", "spread_model": f"models/{name}.onnx", "steps": steps,
             "spread_cm": {"all": 0.1 if "bodiffusion" in name else 4.0, "lower_body": 0.2}, "rank_correlation": {"windows": rho}}))
    text = diffusion_section(tmp_path, live_budgets(tmp_path))
    assert "| BoDiffusion (ours), 2 DDIM steps (bodiffusion.int8.onnx) | 2 | 4.90 / 4.90 / 4.90 / 5.00 | 0.20 (0.74) | 4.90 |" in text
    assert "| regression baseline (regression.onnx) | 1 | – (no noisy input) | – | 4.94 |" in text
    assert "| ε-model (the paper's recipe), 5 DDIM steps (spread.int8.onnx) | 5 | 0.17 / 0.89 / 0.95 / 42.00 | 0.20 (0.45) |" in text
    assert "- BoDiffusion (ours), 2 DDIM steps: x̂0 within 4.90 cm at t ≤ 100 (NOT met, at most 1); its samples' ρ 0.74 (met" in text
    assert "against the regression's: MPJPE 4.90 and 4.94 (met, at or below), skating 5.70 and 5.60 cm/s (NOT met, at or below)" in text
    assert "- ε-model (the paper's recipe), 5 DDIM steps: x̂0 within 0.95 cm at t ≤ 100 (met, at most 1); its samples' ρ 0.45 (NOT met" in text
    assert "- the winner on MPJPE: BoDiffusion (ours), 2 DDIM steps (4.90 cm), NOT at equal or better skating and jitter" in text
