"""The `bodiffusion` command (also `python -m bodiffusion`); each subcommand imports its stage when it runs."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

from .core.skeleton import SKELETON_JSON, Skeleton


def _workers(value: str | None) -> int:
    return int(value) if value else max(1, os.cpu_count() or 1)


def cmd_data_check(args) -> int:
    from .data.data_check import check_folder, print_report, write_json
    report = check_folder(args.mocap, Skeleton.load(args.skeleton), _workers(args.workers), args.png)
    print_report(report)
    if args.json:
        write_json(report, args.json)
    return 0


def cmd_data_build(args) -> int:
    from .data.dataset import build_cache
    start = time.time()
    summary = build_cache(args.mocap, args.out, Skeleton.load(args.skeleton), args.fps, args.window,
                          args.stride, _workers(args.workers))
    print(f"built {args.out} in {time.time() - start:.0f} s")
    for msg in summary["failed"]:
        print(f"  FAILED {msg}")
    if summary["too_short_for_a_window"]:
        print(f"  {len(summary['too_short_for_a_window'])} clips shorter than {args.window + 1} frames give no window: "
              + ", ".join(summary["too_short_for_a_window"][:10]))
    print(f"{'split':6s} {'source':10s} {'hours':>7s}")
    for split, s in sorted(summary["splits"].items()):
        for source, hours in s["hours"].items():
            print(f"{split:6s} {source:10s} {hours:7.3f}")
        print(f"{split:6s} {'all':10s} {sum(s['hours'].values()):7.3f}  ({s['clips']} clips, {s['windows']} windows)")
    return 0


def cmd_data_skeleton(args) -> int:
    from .data.catalog import split_entries
    from .data.dataset import map_clips
    from .data.skeleton_fit import fit_skeleton
    entries = split_entries(args.mocap, "train")
    motions = [m for _, m in map_clips(_read_or_none, entries, _workers(args.workers), "skeleton") if m is not None]
    skeleton, provenance = fit_skeleton(motions)
    provenance["clips"] = len(motions)
    provenance["split"] = "train"
    with open(args.out, "w") as f:
        json.dump(skeleton.to_json(provenance), f, indent=1)
    print(f"wrote {args.out} from {len(motions)} training clips")
    return 0


def _read_or_none(entry):
    from .data.source import MocapFormatError
    try:
        motion = entry.read()
        motion.rotations = motion.rotations[:1]  # only the skeleton is needed
        motion.translations = motion.translations[:1]
        return motion
    except MocapFormatError:
        return None


def cmd_fixtures(args) -> int:
    from .browser.fixtures import write_fixtures
    for path in write_fixtures(args.mocap, args.out):
        print(f"wrote {path}")
    return 0


def cmd_train(args) -> int:
    from .model.train import TrainConfig, train
    config = TrainConfig.load(args.config)
    for key in ("out", "cache", "max_hours", "run_minutes", "max_steps", "threads", "batch_size", "lr"):
        if getattr(args, key) is not None:
            setattr(config, key, getattr(args, key))
    train(config)
    return 0


def cmd_spread(args) -> int:
    import torch

    from .data.dataset import WindowCache
    from .evaluation.evaluate import write_json
    from .evaluation.spread import print_spread_report, spread_report
    from .synthesis.inference import DiffusionPredictor, load_predictor
    if args.threads:
        torch.set_num_threads(args.threads)
    skeleton = Skeleton.load(args.skeleton)
    spread = load_predictor(args.spread_model, args.steps)
    if not isinstance(spread, DiffusionPredictor):
        raise SystemExit(f"{args.spread_model} is not a diffusion model: it has no samples to spread")
    shown_steps = args.shown_steps or args.steps
    report = spread_report(load_predictor(args.model, shown_steps, samples=args.shown_samples, mirror=args.shown_mirror), spread,
                           WindowCache(f"{args.cache}/{args.split}.npz", skeleton), skeleton, args.windows, args.samples)
    report.update(model=args.model, spread_model=args.spread_model, split=args.split,
                  shown_steps=shown_steps, shown_samples=args.shown_samples, shown_mirror=args.shown_mirror)
    print_spread_report(report)
    if args.json:
        write_json(report, args.json)
    return 0


def cmd_denoising(args) -> int:
    import torch

    from .data.dataset import WindowCache
    from .evaluation.denoising import denoising_curve, print_denoising_curve
    from .evaluation.evaluate import write_json
    from .synthesis.inference import DiffusionPredictor, load_predictor
    if args.threads:
        torch.set_num_threads(args.threads)
    skeleton = Skeleton.load(args.skeleton)
    predictor = load_predictor(args.model)
    if not isinstance(predictor, DiffusionPredictor):
        raise SystemExit(f"{args.model} is not a diffusion model: it has no noisy input to read")
    report = denoising_curve(predictor, WindowCache(f"{args.cache}/{args.split}.npz", skeleton), skeleton, args.windows)
    report.update(model=args.model, split=args.split)
    print_denoising_curve(report)
    if args.json:
        write_json(report, args.json)
    return 0


def cmd_slim(args) -> int:
    from .model.train import slim_checkpoint
    out = slim_checkpoint(args.checkpoint, args.out or args.checkpoint, args.float16)
    print(f"wrote {out}: the EMA weights alone")
    return 0


def cmd_evaluate(args) -> int:
    from pathlib import Path

    import torch

    from .evaluation.evaluate import evaluate_stages, print_report, shown_model, write_json
    from .model.contact import TRUE_CONTACT
    from .synthesis.feet import FootSettings, foot_settings_sweep
    from .synthesis.inference import ContactEstimator, load_predictor
    from .synthesis.smoothing import OneEuro
    if args.threads:
        torch.set_num_threads(args.threads)
    if args.shown:  # everything the page applies to a live pose
        if args.mode != "online":
            raise SystemExit("--shown is the live page's path: online mode (--mode online)")
        args.model, args.smoothing, args.reach = shown_model(args.model, args.backend), "one-euro", True
        args.feet = args.feet or "locked"
    feet = FootSettings() if args.feet == "locked" else None
    contact = None if feet is None or args.contact == "none" else \
        TRUE_CONTACT if args.contact == TRUE_CONTACT else ContactEstimator.load(args.contact)
    # The same run's body before the foot stage, the stage on the true labels, and the stage with other
    # settings (--foot-sweep): reports of their own, each placing the feet of that one run's body.
    named = args.contact if contact else None  # the reports' `contact_model`
    stages = {"": (feet, contact), "free": (None, None), TRUE_CONTACT: (feet, TRUE_CONTACT)}
    labels = {"": named, "free": None, TRUE_CONTACT: TRUE_CONTACT}
    also = {name: path for name, path in (("free", args.json_free), (TRUE_CONTACT, args.json_true_contact)) if path}
    if args.foot_sweep:
        for name, settings in foot_settings_sweep(args.foot_sweep).items():
            stages[f"sweep {name}"], labels[f"sweep {name}"] = (settings, contact), named
            also[f"sweep {name}"] = str(Path(args.json).with_suffix(f".{name}.json"))
    if also and (feet is None or args.proportions):
        raise SystemExit("--json-free, --json-true-contact and --foot-sweep report the foot stage's run: with "
                         "--feet locked (or --shown) and without --proportions")
    predictor = load_predictor(args.model, args.steps, args.eta, args.seed, args.samples, args.mirror)
    skeleton = Skeleton.load(args.skeleton)

    def evaluate_on(body=None, names=("",)):  # one run of the model, a report for each foot stage named
        return evaluate_stages(predictor, args.mocap, skeleton, args.mode, args.split, args.clip_seconds,
                               args.save_positions, args.max_clips, args.noise,
                               OneEuro() if args.smoothing == "one-euro" else None, args.reach,
                               {name: stages[name] for name in names}, body)
    if args.proportions:
        from .evaluation.proportions import print_proportions, proportions_report
        report = proportions_report(lambda body: evaluate_on(body)[""], skeleton)
        print_proportions(report)
    else:
        reports = evaluate_on(names=("", *also))
        report = reports[""]
        print_report(report)
    for out, name, path in ((report, "", args.json), *((reports[name], name, p) for name, p in also.items())):
        out.update(model=args.model, shown=args.shown, backend=args.backend if args.shown else None,
                   contact_model=labels[name])
        write_json(out, path)
    return 0


def cmd_export(args) -> int:
    from .browser.export_onnx import export_model
    onnx_path, json_path, diff = export_model(args.checkpoint, args.out, args.name, args.weights == "ema")
    print(f"wrote {onnx_path} and {json_path}; onnxruntime vs torch max |diff| = {diff:.2e}")
    if json.loads(json_path.read_text())["kind"] == "diffusion":
        return cmd_quantize(argparse.Namespace(model=str(onnx_path)))
    return 0


def cmd_quantize(args) -> int:
    from .browser.quantize import quantize_for_wasm
    out, diff = quantize_for_wasm(args.model)
    print(f"wrote {out} (int8, for WASM; named in the sidecar); max |int8 − float32| = {diff:.1%} of the output")
    return 0


def cmd_bench(args) -> int:
    from pathlib import Path

    from .evaluation.bench import print_bench, run_bench
    results = run_bench(Path(args.model), args.threads, args.repeats)
    print_bench(results)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


def cmd_card(args) -> int:
    from .evaluation.model_card import update_card
    update_card(args.card, args.evals)
    print(f"updated the results in {args.card} from {args.evals}")
    return 0


def cmd_recording(args) -> int:
    from .browser.recording import make_recording, t_pose_recording, write_recording
    if (args.mocap is None) == (not args.t_pose):
        raise SystemExit("bodiffusion recording: give --mocap (a clip) or --t-pose (the body standing in its T-pose), not both")
    body = _body_scales(args.body)
    if args.t_pose:
        rec = t_pose_recording(Skeleton.load(args.skeleton), body, seconds=args.seconds or 1.0)
    else:
        rec = make_recording(args.mocap, Skeleton.load(args.skeleton), start_s=args.start, seconds=args.seconds,
                             true_fps=args.true_fps, licence=args.licence, body=body)
    write_recording(rec, args.out)
    print(f"wrote {args.out}: {rec['frames']} frames at {rec['fps']:g} Hz from {rec['source']}")
    return 0


def _body_scales(text: str | None) -> dict[str, float]:
    """`arms=1.1,legs=0.93` → {"arms": 1.1, "legs": 0.93}; a part or scale that is not one is an error naming it."""
    from .data.proportions import PARTS
    scales: dict[str, float] = {}
    for item in filter(None, (text or "").split(",")):
        part, _, value = item.partition("=")
        try:
            scale = float(value)
        except ValueError:
            scale = float("nan")
        if part not in PARTS or not 0.5 <= scale <= 1.5:
            raise SystemExit(f"bodiffusion recording: --body {item!r}: each item is PART=SCALE, a part of "
                             f"{', '.join(PARTS)} and a scale from 0.5 to 1.5")
        scales[part] = scale
    return scales


def cmd_contact_train(args) -> int:
    import torch

    from .model.contact import WIDTH
    from .model.train_contact import train_contact
    if args.threads:
        torch.set_num_threads(args.threads)
    ckpt = train_contact(args.cache, args.out, args.minutes, source_balance=args.source_balance, max_steps=args.max_steps,
                         final_fit=args.final_fit, fit_performers=args.fit_performers, clip_starts=args.clip_starts,
                         history=args.history, tracking_noise=args.tracking_noise, width=args.width or WIDTH,
                         seed=args.seed)
    print(f"wrote {ckpt}")
    return 0


def cmd_contact_evaluate(args) -> int:
    from pathlib import Path

    import torch

    from .evaluation.contact_accuracy import contact_accuracy
    from .synthesis.inference import ContactEstimator
    torch.set_num_threads(args.threads)
    report = contact_accuracy({m: ContactEstimator.load(m) for m in args.model}, args.mocap, Skeleton.load(args.skeleton),
                              args.split, args.plant_above)
    for why in report["failed"]:
        print(f"could not read: {why}")
    for name, r in report["estimators"].items():
        print(f"{r['overall']['contact_fcacc']:.2f} % FCAcc, F1 {r['overall']['contact_f1']:.2f} %  "
              + "  ".join(f"{s} {v['contact_fcacc']:.1f}" for s, v in r["per_source"].items()) + f"  {name}")
    if args.json:
        Path(args.json).write_text(json.dumps({"split": args.split, "plant_above": args.plant_above, **report}, indent=1))
    return 0


def cmd_contact_export(args) -> int:
    from .browser.export_onnx import export_contact
    onnx_path, json_path, diff = export_contact(args.checkpoint, args.out)
    print(f"wrote {onnx_path} and {json_path}; onnxruntime vs torch max |diff| = {diff:.2e}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bodiffusion", description="BoDiffusion: full body from 3-point tracking")
    sub = parser.add_subparsers(dest="command", required=True)
    data = sub.add_parser("data", help="motion capture: check retargeting, build training windows").add_subparsers(
        dest="data_command", required=True)

    def common(p):
        p.add_argument("--mocap", required=True, help="folder of BVH / ASF+AMC clips (MANIFEST.tsv optional)")
        p.add_argument("--skeleton", default=str(SKELETON_JSON), help="skeleton JSON (default: the shipped one)")
        p.add_argument("--workers", default=None, help="processes (default: all cores)")

    check = data.add_parser("check", help="retarget every clip, report bone-direction error per source")
    common(check)
    check.add_argument("--json", help="write the report here")
    check.add_argument("--png", help="write stick-figure PNGs of a few clips per source into this folder")
    check.set_defaults(func=cmd_data_check)

    build = data.add_parser("build", help="cache 30 Hz clips and window starts per split")
    common(build)
    build.add_argument("--out", required=True)
    build.add_argument("--fps", type=float, default=30.0)
    build.add_argument("--window", type=int, default=41)
    build.add_argument("--stride", type=int, default=1)
    build.set_defaults(func=cmd_data_build)

    skel = data.add_parser("skeleton", help="derive the fixed skeleton from the training clips")
    common(skel)
    skel.add_argument("--out", default=str(SKELETON_JSON))
    skel.set_defaults(func=cmd_data_skeleton)

    tr = sub.add_parser("train", help="train the denoiser (or the regression baseline); resumes from OUT/checkpoint")
    tr.add_argument("--config", required=True, help="JSON training config (see configs/)")
    tr.add_argument("--out", help="override the config's output folder")
    tr.add_argument("--cache", help="override the config's window cache")
    tr.add_argument("--max-hours", dest="max_hours", type=float)
    tr.add_argument("--run-minutes", dest="run_minutes", type=float, help="stop after this much wall time of this run")
    tr.add_argument("--max-steps", dest="max_steps", type=int)
    tr.add_argument("--batch-size", dest="batch_size", type=int)
    tr.add_argument("--lr", type=float)
    tr.add_argument("--threads", type=int, help="torch CPU threads")
    tr.set_defaults(func=cmd_train)

    ev = sub.add_parser("evaluate", help="run a model over a mocap folder and report the field's metrics")
    ev.add_argument("--model", required=True, help="checkpoint (.safetensors), exported .onnx, or 'standing'")
    ev.add_argument("--mocap", required=True)
    ev.add_argument("--steps", type=int, default=50, help="DDIM steps (diffusion models)")
    ev.add_argument("--eta", type=float, default=0.0)
    ev.add_argument("--seed", type=int, default=0, help="seed of the starting noise")
    ev.add_argument("--mode", choices=["offline", "online"], default="offline")
    ev.add_argument("--samples", type=int, default=1, help="diffusion: each window the mean of N DDIM samples")
    ev.add_argument("--mirror", action="store_true",
                    help="each window's motion the mean of the model's on the tracking and on its mirror image "
                         "(left and right swapped, mirrored back): twice the forwards")
    ev.add_argument("--noise", choices=["per-frame", "per-window", "fixed", "constant"],
                    help="diffusion: each frame its own noise in every window holding it, a draw per window, the same "
                         "draw for every window, or one noise pose for every frame of every window (default: the page's — "
                         "per frame online, per window offline; a model whose sidecar says fixed_noise: fixed online, "
                         "constant offline)")
    ev.add_argument("--smoothing", choices=["none", "one-euro"], default="none",
                    help="online: the live page's 1€ filter on the poses (default none, the paper's protocol)")
    ev.add_argument("--reach", action="store_true",
                    help="put the head and wrists at their tracking by IK on the arms, as the page does "
                         "(default off, the paper's protocol)")
    ev.add_argument("--feet", choices=["free", "locked"],
                    help="the page's foot stage after everything else: planted feet held, none under the floor "
                         "(default free, the paper's protocol; locked with --shown, as the page)")
    ev.add_argument("--contact", default="public/models/contact.onnx",
                    help="the foot stage's contact estimator (.onnx or checkpoint; 'none': the floor alone; "
                         "'truth': the ground truth's own labels, what a perfect estimate would give)")
    ev.add_argument("--shown", action="store_true",
                    help="the body as the live page shows it: online, the weights the page loads on --backend, "
                         "the 1€ filter, the arms' IK and the foot stage")
    ev.add_argument("--backend", choices=["wasm", "webgpu"], default="wasm",
                    help="--shown: the page's backend, whose weights are run: on WASM the int8 variant the "
                         "sidecar names (default), on WebGPU the float32 graph itself")
    ev.add_argument("--proportions", action="store_true",
                    help="on bodies of other proportions (arms ± 8 %%, legs ± 7 %%, …), calibrated by head height, "
                         "side by side")
    ev.add_argument("--split", choices=["all", "train", "val"], default="all")
    ev.add_argument("--clip-seconds", dest="clip_seconds", type=float, help="use only the first S seconds of each clip")
    ev.add_argument("--max-clips", dest="max_clips", type=int, help="at most N clips per source, evenly spread")
    ev.add_argument("--json", required=True)
    ev.add_argument("--json-free", dest="json_free",
                    help="with the foot stage: also the same run's body before it (the feet free), to this report")
    ev.add_argument("--json-true-contact", dest="json_true_contact",
                    help="with the foot stage: also the stage on the ground truth's own labels (--contact truth) "
                         "on the same run's body, to this report")
    ev.add_argument("--foot-sweep", dest="foot_sweep", metavar="SWEEP.json",
                    help="with the foot stage: also the stage with each of these settings on the same run's body, "
                         "{name: {FootSettings field: value}}, each report beside --json as JSON-stem.name.json")
    ev.add_argument("--save-positions", dest="save_positions", help="npz of predicted and true joint positions")
    ev.add_argument("--skeleton", default=str(SKELETON_JSON))
    ev.add_argument("--threads", type=int)
    ev.set_defaults(func=cmd_evaluate)

    ct = sub.add_parser("contact", help="the foot-contact estimator of the foot stage").add_subparsers(
        dest="contact_command", required=True)
    ctt = ct.add_parser("train", help="train it on the window cache for a while (resumes from OUT)")
    ctt.add_argument("--cache", default="cache/data")
    ctt.add_argument("--out", default="runs/contact")
    ctt.add_argument("--minutes", type=float, required=True, help="wall time of this run")
    ctt.add_argument("--threads", type=int)
    ctt.add_argument("--max-steps", type=int, help="stop at this step, if the minutes have not run out before")
    ctt.add_argument("--final-fit", action="store_true", help="train on train + val (once the recipe is chosen)")
    ctt.add_argument("--fit-performers", type=lambda s: s.split(","), metavar="SOURCE/SUBJECT,…",
                     help="these validation performers join train; validation reads the rest (the final fit's proxy)")
    ctt.add_argument("--source-balance", type=float, default=0.0,
                     help="draw windows with weight (windows of their source)^-X: 0 as recorded, 1 sources equally")
    ctt.add_argument("--clip-starts", action="store_true",
                     help="train on windows front-padded as a clip's first frames are online, too (data/clip_start.py)")
    ctt.add_argument("--history", type=int, default=0, metavar="FRAMES",
                     help="frames of tracking it reads before the body models' window (its receptive field grows to span them)")
    ctt.add_argument("--width", type=int, help="its channels (default: the shipped estimator's; its cost per window grows with their square)")
    ctt.add_argument("--seed", type=int, default=0, help="its initial weights' and its windows' draw")
    ctt.add_argument("--tracking-noise", action="store_true",
                     help="half the random windows read as a headset's: each hand's grip and every frame's jitter (data/tracking_noise.py)")
    ctt.set_defaults(func=cmd_contact_train)
    from .synthesis.feet import FootSettings  # (numpy only: the default below is the stage's threshold)
    cta = ct.add_parser("evaluate", help="contact FCAcc / F1 on every frame of a split, from the tracking alone (no body model); "
                        "with several estimators, their mean too")
    cta.add_argument("--model", nargs="+", required=True, help="contact checkpoints (.safetensors) or exports (.onnx)")
    cta.add_argument("--mocap", required=True)
    cta.add_argument("--split", default="val")
    cta.add_argument("--skeleton", default=str(SKELETON_JSON))
    cta.add_argument("--plant-above", dest="plant_above", type=float, default=FootSettings.plant_above,
                     help="a joint is planted above this probability (default: the foot stage's)")
    cta.add_argument("--threads", type=int, default=1)
    cta.add_argument("--json")
    cta.set_defaults(func=cmd_contact_evaluate)
    cte = ct.add_parser("export", help="a contact checkpoint → ONNX + sidecar, named in the body models' sidecars")
    cte.add_argument("--checkpoint", required=True)
    cte.add_argument("--out", default="public/models")
    cte.set_defaults(func=cmd_contact_export)

    sp = sub.add_parser("spread", help="does a diffusion model's sample spread tell where the shown body errs? "
                                       "(the page's spread view), on a cache split's windows")
    sp.add_argument("--model", required=True, help="the shown model: checkpoint or exported .onnx")
    sp.add_argument("--spread-model", dest="spread_model", required=True, help="the diffusion model whose samples are drawn")
    sp.add_argument("--cache", default="cache/data")
    sp.add_argument("--split", choices=["train", "val"], default="val")
    sp.add_argument("--windows", type=int, default=1024, help="random windows of the split (fixed draw)")
    sp.add_argument("--samples", type=int, default=4)
    sp.add_argument("--steps", type=int, default=5, help="DDIM steps of the spread model (and of the shown one, unless --shown-steps)")
    sp.add_argument("--shown-steps", dest="shown_steps", type=int, help="DDIM steps of the shown model (its live budget)")
    sp.add_argument("--shown-samples", dest="shown_samples", type=int, default=1, help="samples averaged in the shown model's body")
    sp.add_argument("--shown-mirror", dest="shown_mirror", action="store_true", help="the shown model's body mirror-averaged")
    sp.add_argument("--json")
    sp.add_argument("--skeleton", default=str(SKELETON_JSON))
    sp.add_argument("--threads", type=int)
    sp.set_defaults(func=cmd_spread)

    dn = sub.add_parser("denoising", help="does a diffusion model read its noisy input? x̂0's error given the true "
                                          "motion noised to t, by t, on a cache split's windows")
    dn.add_argument("--model", required=True, help="checkpoint or exported .onnx (its int8 variant too)")
    dn.add_argument("--cache", default="cache/data")
    dn.add_argument("--split", choices=["train", "val"], default="val")
    dn.add_argument("--windows", type=int, default=256, help="random windows of the split (fixed draw)")
    dn.add_argument("--json")
    dn.add_argument("--skeleton", default=str(SKELETON_JSON))
    dn.add_argument("--threads", type=int)
    dn.set_defaults(func=cmd_denoising)

    sl = sub.add_parser("slim", help="a checkpoint with its EMA weights alone (for committing; resumes from them)")
    sl.add_argument("--checkpoint", required=True)
    sl.add_argument("--out", help="where to write it (default: in place)")
    sl.add_argument("--float16", action="store_true",
                    help="the weights in float16 (to and from a GPU machine: 16 MiB a file); they load as float32")
    sl.set_defaults(func=cmd_slim)

    ex = sub.add_parser("export", help="checkpoint → ONNX + JSON sidecar for the browser (verified against torch); a diffusion model also gets its int8 variant for WASM")
    ex.add_argument("--checkpoint", required=True)
    ex.add_argument("--out", default="public/models")
    ex.add_argument("--name", help="file name without extension (default: bodiffusion or regression)")
    ex.add_argument("--weights", choices=["ema", "model"], default="ema",
                    help="the EMA of the weights (default) or the weights as last trained")
    ex.set_defaults(func=cmd_export)

    qu = sub.add_parser("quantize", help="an exported diffusion model → its int8 variant for WASM (written beside it)")
    qu.add_argument("--model", required=True, help="the exported .onnx (its .json sidecar beside it)")
    qu.set_defaults(func=cmd_quantize)

    be = sub.add_parser("bench", help="onnxruntime CPU speed of the shipped and the paper-size model")
    be.add_argument("--model", default="public/models/bodiffusion.onnx")
    be.add_argument("--threads", type=int, default=1)
    be.add_argument("--repeats", type=int, default=50)
    be.add_argument("--json")
    be.set_defaults(func=cmd_bench)

    ca = sub.add_parser("card", help="regenerate a model card's results table from evaluation JSON files")
    ca.add_argument("--evals", required=True, help="folder of `bodiffusion evaluate` JSON reports")
    ca.add_argument("--card", default="public/models/MODEL_CARD.md")
    ca.set_defaults(func=cmd_card)

    rec = sub.add_parser("recording", help="make a demo recording (tracking + ground truth) from a mocap clip")
    rec.add_argument("--mocap", help="one BVH or AMC file (an AMC finds its ASF in ../asf)")
    rec.add_argument("--t-pose", dest="t_pose", action="store_true",
                     help="instead of a clip, the body standing still in its T-pose (a calibration's), --seconds long (1 s)")
    rec.add_argument("--body", help="a person of other proportions, e.g. arms=1.1,legs=0.93 (parts: arms, legs, "
                                    "shoulders, torso): that body's tracking, the ground truth on ours after calibration")
    rec.add_argument("--out", required=True)
    rec.add_argument("--start", type=float, default=0.0, help="seconds into the clip")
    rec.add_argument("--seconds", type=float, help="length (default: to the end)")
    rec.add_argument("--true-fps", dest="true_fps", type=float, help="the capture's real rate, if the file's is wrong")
    rec.add_argument("--licence", default="", help="the data's licence and attribution, stored in the file")
    rec.add_argument("--skeleton", default=str(SKELETON_JSON))
    rec.set_defaults(func=cmd_recording)

    fix = sub.add_parser("fixtures", help="write the shared Python/TypeScript test vectors")
    fix.add_argument("--mocap", required=True, help="folder with the clip the feature fixture is cut from")
    fix.add_argument("--out", default="tests/fixtures")
    fix.set_defaults(func=cmd_fixtures)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (FileNotFoundError, ValueError) as err:
        print(f"bodiffusion: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
