"""Sliding-window synthesis, metrics, evaluation, ONNX export and its verification."""
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from bodiffusion.browser.export_onnx import export_model
from bodiffusion.cli import main
from bodiffusion.core.features import mirror_condition, mirror_motion, tracked_from_pose
from bodiffusion.core.rotations import axis_rotation, geodesic_angle, yaw_rotation
from bodiffusion.core.skeleton import Skeleton
from bodiffusion.evaluation.evaluate import evaluate
from bodiffusion.evaluation.metrics import clip_sums, summarise
from bodiffusion.model.dit import MODEL_CONFIGS
from bodiffusion.model.noise import frame_noise
from bodiffusion.model.train import read_checkpoint, save_checkpoint, save_untrained
from bodiffusion.synthesis.inference import (FIXED_NOISE, MirrorAveraged, StandingPredictor, default_noise, load_predictor, numbered,
                                            synthesize)

from test_dataset_cli import folder

SKELETON = Skeleton.load()


def standing_walk(frames=137):
    """A standing body (the trivial baseline's pose) walking and turning on the floor."""
    local = np.broadcast_to(np.eye(3), (frames, 22, 3, 3)).copy()
    local[:, 16] = axis_rotation("Z", np.deg2rad(-75.0))
    local[:, 17] = axis_rotation("Z", np.deg2rad(75.0))
    local[:, 0] = yaw_rotation(np.linspace(0, 4, frames))
    root = np.stack([np.linspace(0, 3, frames), np.full(frames, 0.95), np.sin(np.linspace(0, 3, frames))], -1)
    return local, root


@pytest.mark.parametrize("mode", ["offline", "online"])
def test_windows_are_cut_mapped_back_and_blended_exactly(mode):
    local, root = standing_walk()
    track_rot, track_pos = tracked_from_pose(SKELETON, local, root)
    pred_rot, pred_root = synthesize(StandingPredictor(), SKELETON, track_rot, track_pos, mode)
    assert np.rad2deg(geodesic_angle(pred_rot, local)).max() < 1e-4  # the predictor speaks float32
    np.testing.assert_allclose(pred_root, root, atol=1e-6)


def test_mirror_averaging_keeps_a_mirror_symmetric_body_and_averages_a_models_two_readings():
    """The standing body is its own mirror image: averaged with it, nothing changes (which a wrong
    mirror_condition or mirror_motion would break). A trained graph reads a walk and its mirror image
    differently: its mirror average is the mean of both readings, the second mirrored back, the window
    count, noise numbers and batching unchanged for the caller; load_predictor makes it so with `mirror`."""
    local, root = standing_walk(60)
    track_rot, track_pos = tracked_from_pose(SKELETON, local, root)
    standing = StandingPredictor()
    for mode in ("offline", "online"):
        plain = synthesize(standing, SKELETON, track_rot, track_pos, mode)
        mirrored = synthesize(MirrorAveraged(standing), SKELETON, track_rot, track_pos, mode)
        assert np.rad2deg(geodesic_angle(mirrored[0], plain[0])).max() < 1e-4
    fixture = json.loads((Path(__file__).parents[1] / "fixtures/features.json").read_text())
    cond = np.array(fixture["condition"], np.float32)[None].repeat(3, 0)
    cond[1:] += np.float32(0.01) * np.arange(1, 3, dtype=np.float32)[:, None, None]
    frames = numbered(np.arange(3), cond.shape[1])
    model = load_predictor(str(Path(__file__).parents[1] / "fixtures/tiny-regression.onnx"))
    averaged = load_predictor(str(Path(__file__).parents[1] / "fixtures/tiny-regression.onnx"), mirror=True)
    assert isinstance(averaged, MirrorAveraged) and averaged.window == model.window
    own, of_mirror = model.predict(cond, frames), mirror_motion(model.predict(mirror_condition(cond), frames))
    assert np.abs(own - of_mirror).max() > 1e-3
    np.testing.assert_allclose(averaged.predict(cond, frames), (own + of_mirror) / 2, atol=1e-6)


class _CallRecorder:
    """An ONNX session stand-in that keeps the conditions of each call and answers zeros."""

    def __init__(self):
        self.calls = []

    def run(self, names, feeds):
        self.calls.append(feeds["cond"])
        return [np.zeros(feeds["cond"].shape[:2] + (132,), np.float32)]


def test_mirror_averaging_runs_each_window_beside_its_mirror_image_in_one_call():
    """An int8 graph runs one window a call (its activations' scale is the call's): mirror-averaged, each
    call holds a window and its mirror image, as the page's calls do; a batched model's calls take twice
    the windows, pairs never split."""
    from bodiffusion.synthesis.inference import RegressionPredictor
    cond = np.random.default_rng(0).normal(size=(5, 41, 54)).astype(np.float32)
    frames = numbered(np.arange(5), 41)
    for batch, sizes in ((1, [2] * 5), (4, [8, 2])):
        session = _CallRecorder()
        MirrorAveraged(RegressionPredictor(session, 41, 30.0, batch=batch)).predict(cond, frames)
        assert [len(c) for c in session.calls] == sizes, batch
        pairs = np.concatenate(session.calls)
        np.testing.assert_array_equal(pairs[0::2], cond)
        np.testing.assert_array_equal(pairs[1::2], mirror_condition(cond))


def test_noise_belongs_to_frames():
    """A frame's noise is the same in every window holding it, whatever the batch; frames differ."""
    noise = frame_noise(7, np.array([[-2, -1, 0], [-1, 0, 1]]), draws=2)
    assert noise.shape == (2, 2, 3, 132)
    assert torch.equal(noise[:, 0, 1:], noise[:, 1, :2])
    assert (noise[:, 0, 0] - noise[:, 0, 1]).abs().max() > 0.1
    assert not torch.equal(frame_noise(8, np.array([[0]]), 1), frame_noise(7, np.array([[0]]), 1))
    assert not torch.equal(frame_noise(7, np.array([[0]]), 1, sample=1), frame_noise(7, np.array([[0]]), 1))
    # x_T does not depend on how many step draws follow it.
    assert torch.equal(frame_noise(7, np.array([[0, 1]]), 3)[0], frame_noise(7, np.array([[0, 1]]), 1)[0])


def test_frame_noise_is_standard_normal():
    z = frame_noise(0, np.arange(-500, 500), 2).numpy().ravel()
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1) < 0.01
    assert abs(np.mean(z[0::2] * z[1::2])) < 0.01  # Box–Muller's pairs are uncorrelated
    assert abs(np.mean(z > 1.96) - 0.025) < 0.002


class _RecordingPredictor(StandingPredictor):
    def predict(self, cond, frames):
        self.frames = np.asarray(frames)
        self.starts = self.frames[:, 0]
        return super().predict(cond, frames)


@pytest.mark.parametrize("mode,noise,expected", [
    ("online", "per-frame", np.arange(100) - 40),  # the window ending at frame f starts at f − W + 1
    ("offline", "per-frame", np.array([0, 20, 40, 59])),
    ("online", "per-window", np.arange(100) * 41),  # disjoint: every window its own noise
    ("online", "fixed", np.zeros(100)),  # every window the same draw
    ("offline", "constant", np.zeros(4)),  # and every frame of it the same noise
    ("offline", None, np.arange(4) * 41),  # the modes' own: per window offline
    ("online", None, np.arange(100) - 40),  # and per frame online
])
def test_synthesis_numbers_the_frames_of_its_windows(mode, noise, expected):
    local, root = standing_walk(100)
    predictor = _RecordingPredictor()
    synthesize(predictor, SKELETON, *tracked_from_pose(SKELETON, local, root), mode, noise)
    np.testing.assert_array_equal(predictor.starts, expected)
    frames = predictor.frames
    np.testing.assert_array_equal(frames[:, -1] - frames[:, 0], 0 if noise == "constant" else 40)
    with pytest.raises(ValueError, match="noise must be one of per-frame, per-window, fixed, constant"):
        synthesize(predictor, SKELETON, *tracked_from_pose(SKELETON, local, root), mode, "shared")


@pytest.mark.parametrize("mode", ["online", "offline"])
def test_a_model_that_reads_its_noise_gets_one_draw_for_every_window(mode):
    """An edm-model's own scheme (FIXED_NOISE, its sidecar's fixed_noise) is the default in both modes."""
    local, root = standing_walk(100)
    predictor = _RecordingPredictor()
    predictor.fixed_noise = FIXED_NOISE["edm"]
    synthesize(predictor, SKELETON, *tracked_from_pose(SKELETON, local, root), mode)
    assert len(predictor.frames) > 1
    if mode == "online":  # each window's frames numbered from 0 (`fixed`)
        np.testing.assert_array_equal(predictor.frames, np.broadcast_to(np.arange(41), predictor.frames.shape))
    else:  # offline every frame of a window is drawn: one noise pose for all of them (`constant`)
        assert not predictor.frames.any()
    assert default_noise(mode, fixed=True) == ("fixed" if mode == "online" else "constant")
    assert not FIXED_NOISE["x0"] and not FIXED_NOISE["epsilon"]


def test_diffusion_samples_depend_on_frame_numbers_not_on_batching(tmp_path):
    save_untrained(tmp_path / "ck.safetensors", "diffusion", MODEL_CONFIGS["tiny"])
    predictor = load_predictor(str(tmp_path / "ck.safetensors"), steps=3, eta=0.5)
    for p in predictor.denoiser.module.parameters():  # away from adaLN-Zero's all-zero output
        torch.nn.init.normal_(p, std=0.05, generator=torch.Generator().manual_seed(p.numel()))
    cond = np.repeat(np.random.default_rng(0).normal(size=(1, 41, 54)).astype(np.float32), 3, axis=0)
    batched = predictor.predict(cond, numbered(np.array([5, 5, 46]), 41))
    assert np.abs(batched[1] - batched[0]).max() < 1e-6  # the same frames: the same sample
    assert np.abs(batched[2] - batched[0]).max() > 1e-3  # other frames: another sample
    predictor.batch = 1
    np.testing.assert_allclose(predictor.predict(cond, numbered(np.array([5, 5, 46]), 41)), batched, rtol=1e-4, atol=1e-4)
    # The mean of samples: sample s draws from (seed, s, frame), sample 0 is the single sample.
    predictor.samples = 3
    mean = predictor.predict(cond[:1], numbered(np.array([5]), 41))
    draws = [torch.stack([frame_noise(0, np.arange(5, 46)[None], 4, s)[i, 0] for i in range(4)]) for s in range(3)]
    alone = [predictor.diffusion.ddim_sample(predictor.denoiser, torch.from_numpy(cond[:1]), 3, 0.5, noise=d[:1],
                                             step_noise=list(d[1:, None])).numpy() for d in draws]
    np.testing.assert_allclose(alone[0], batched[:1], rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(mean, np.mean(alone, axis=0), rtol=1e-4, atol=1e-4)
    assert np.abs(alone[1] - alone[0]).max() > 1e-3
    predictor.samples = 0
    with pytest.raises(ValueError, match="samples must be at least 1"):
        predictor.predict(cond, numbered(np.array([5, 5, 46]), 41))


def test_metrics_of_a_perfect_and_an_offset_prediction():
    local, root = standing_walk()
    perfect = summarise([clip_sums(SKELETON, local, root, local, root, 30.0)])
    assert perfect["mpjpe_cm"] == 0 and perfect["mpjre_deg"] == 0 and perfect["fcacc"] == 100
    assert perfect["jitter"] == perfect["jitter_gt"]
    shifted = summarise([clip_sums(SKELETON, local, root + [0, 0.05, 0], local, root, 30.0)])
    assert shifted["mpjpe_cm"] == pytest.approx(5.0) and shifted["root_pe_cm"] == pytest.approx(5.0)
    assert shifted["mpjve_cm_s"] == pytest.approx(0.0, abs=1e-9)
    # Foot skating: horizontal foot speed where the true feet are in contact (a body standing still).
    still_rot, still_root = np.broadcast_to(np.eye(3), (30, 22, 3, 3)).copy(), np.tile([0.0, 0.9, 0.0], (30, 1))
    frames = np.arange(30)[:, None]
    still = summarise([clip_sums(SKELETON, still_rot, still_root, still_rot, still_root, 30.0)])
    assert still["foot_skate_cm_s"] == still["foot_skate_gt_cm_s"] == 0
    sliding = summarise([clip_sums(SKELETON, still_rot, still_root + frames * [0.03, 0, 0], still_rot, still_root, 30.0)])
    assert sliding["foot_skate_cm_s"] == pytest.approx(90.0) and sliding["foot_skate_gt_cm_s"] == 0
    lifted = summarise([clip_sums(SKELETON, still_rot, still_root + frames * [0, 0.03, 0], still_rot, still_root, 30.0)])
    assert lifted["foot_skate_cm_s"] == pytest.approx(0.0, abs=1e-9)  # only horizontal speed counts


def test_the_lag_of_a_delayed_prediction():
    # A pelvis bobbing as in a walk; the prediction is the same motion late by 0, 2 and 2.5 frames, then early by
    # one (the parabola through the best three lags is close, not exact, for a cost that is not a parabola).
    frames = np.arange(120)
    bob = lambda t: np.stack([0.04 * np.sin(t / 3.0), 0.9 + 0.03 * np.sin(t / 2.0), 0.01 * t], -1)  # noqa: E731
    rot = np.broadcast_to(np.eye(3), (120, 22, 3, 3))
    assert summarise([clip_sums(SKELETON, rot, bob(frames), rot, bob(frames), 30.0)])["lag_frames"] == pytest.approx(0.0, abs=0.05)
    assert summarise([clip_sums(SKELETON, rot, bob(frames - 2.0), rot, bob(frames), 30.0)])["lag_frames"] == pytest.approx(2.0, abs=0.05)
    half = summarise([clip_sums(SKELETON, rot, bob(frames - 2.5), rot, bob(frames), 30.0)])["lag_frames"]
    assert 2.3 < half < 2.7
    early = summarise([clip_sums(SKELETON, rot, bob(frames + 1.0), rot, bob(frames), 30.0)])["lag_frames"]
    assert early == pytest.approx(-1.0, abs=0.05)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("export")
    model = save_untrained(tmp / "untrained.safetensors", "diffusion", MODEL_CONFIGS["tiny"])
    torch.manual_seed(0)
    for p in model.parameters():  # away from adaLN-Zero's all-zero output, so the check means something
        p.data.normal_(0, 0.1)
    _, meta = read_checkpoint(tmp / "untrained.safetensors")
    save_checkpoint(tmp / "model.safetensors", model, model, torch.optim.AdamW(model.parameters()), meta)
    onnx_path, json_path, diff = export_model(tmp / "model.safetensors", tmp / "models")
    return tmp, onnx_path, json_path, diff


def test_export_matches_torch_and_describes_itself(exported):
    _, onnx_path, json_path, diff = exported
    assert 0 < diff < 1e-4
    side = json.loads(json_path.read_text())
    assert side["format"] == 1 and side["kind"] == "diffusion" and side["window"] == 41 and side["fps"] == 30.0
    assert side["tracked_joints"] == [15, 20, 21] and len(side["skeleton"]["offsets"]) == 22
    assert len(side["diffusion"]["alphas_cumprod"]) == 1000 and side["inputs"] == ["x_t", "timestep", "cond"]
    assert side["diffusion"]["prediction"] == "epsilon" and side["diffusion"]["default_steps"] == 5
    import onnx
    model = onnx.load(str(onnx_path))
    assert model.opset_import[0].version == 18
    assert model.graph.input[0].type.tensor_type.shape.dim[0].dim_param  # dynamic batch


def test_a_re_export_keeps_the_contact_model_its_sidecar_named(tmp_path):
    save_untrained(tmp_path / "ck.safetensors", "regression", MODEL_CONFIGS["tiny"])
    out = tmp_path / "models"
    out.mkdir()
    (out / "contact.onnx").write_bytes(b"x" * 3)
    (out / "contact.json").write_text("{}")
    (out / "regression.json").write_text(json.dumps({"contact_model": "contact.onnx"}))
    json_path = export_model(tmp_path / "ck.safetensors", out)[1]
    side = json.loads(json_path.read_text())
    assert side["contact_model"] == "contact.onnx" and [f["name"] for f in side["files"]["wasm"]][1:] == ["contact.json", "contact.onnx"]
    (out / "contact.onnx").unlink()  # gone: no longer named
    assert "contact_model" not in json.loads(export_model(tmp_path / "ck.safetensors", out)[1].read_text())


def test_wasm_variant_quantises_the_blocks_and_keeps_the_ends_float(exported, tmp_path):
    import shutil

    import onnx
    from bodiffusion.browser.quantize import KEPT_FLOAT, name_scopes, quantize_for_wasm, weight_products
    _, onnx_path, json_path, _ = exported
    for p in (onnx_path, json_path):
        shutil.copy(p, tmp_path / p.name)
    quantised, kept = weight_products(onnx.load(str(onnx_path)))
    out, diff = quantize_for_wasm(tmp_path / onnx_path.name)
    assert 0 < diff < 0.1
    assert json.loads((tmp_path / json_path.name).read_text())["wasm_variant"] == out.name == "bodiffusion.int8.onnx"
    graph = onnx.load(str(out)).graph
    assert sum(n.op_type == "MatMulInteger" for n in graph.node) == len(quantised) > 0
    # Only the per-frame products of the blocks are quantised; the embeddings, the timestep MLP, every
    # adaLN modulation (Gemms, which the quantiser rewrites as `<name>_MatMul`) and the final layer stay float.
    nodes = {n.name: n for n in onnx.load(str(onnx_path)).graph.node}
    assert all(".attn" in name_scopes(nodes[q]) or ".mlp" in name_scopes(nodes[q]) for q in quantised)
    assert sum("adaLN_modulation" in name_scopes(nodes[k]) for k in kept) == MODEL_CONFIGS["tiny"].depth + 1
    assert len(kept) > len(KEPT_FLOAT)
    floats = {n.name for n in graph.node if n.op_type == "MatMul"}
    assert all(k in floats or f"{k}_MatMul" in floats for k in kept)
    assert load_predictor(str(out), steps=2).window == 41  # read with the sidecar that names it
    assert load_predictor(str(onnx_path), steps=2).batch > 1


def test_the_wasm_variant_runs_each_window_alone_as_the_page(exported, tmp_path):
    """Its activations are scaled over the whole input tensor: batched, a window's output would depend
    on its neighbours; the predictor runs one window a call, as the live page does."""
    import shutil

    from bodiffusion.browser.quantize import quantize_for_wasm
    _, onnx_path, json_path, _ = exported
    for p in (onnx_path, json_path):
        shutil.copy(p, tmp_path / p.name)
    out, _ = quantize_for_wasm(tmp_path / onnx_path.name)
    predictor = load_predictor(str(out), steps=2)
    assert predictor.batch == 1
    rng = np.random.default_rng(1)
    cond = rng.normal(size=(2, 41, 54)).astype(np.float32)
    cond[1] *= 4  # a neighbour of wider range
    alone = predictor.predict(cond[:1], numbered(np.array([0]), 41))
    np.testing.assert_array_equal(predictor.predict(cond, numbered(np.array([0, 60]), 41))[:1], alone)
    predictor.batch = 2
    assert np.abs(predictor.predict(cond, numbered(np.array([0, 60]), 41))[:1] - alone).max() > 1e-4
    (tmp_path / "other.int8.onnx").write_bytes(out.read_bytes())
    with pytest.raises(FileNotFoundError, match="no sidecar"):
        load_predictor(str(tmp_path / "other.int8.onnx"))


def test_evaluate_through_onnx_equals_torch(exported, tmp_path):
    tmp, onnx_path, _, _ = exported
    mocap = folder(tmp_path)
    reports = [evaluate(load_predictor(str(p), steps=5), mocap, SKELETON, "offline")
               for p in (str(tmp / "model.safetensors"), str(onnx_path))]
    for key, value in reports[0]["overall"].items():
        assert reports[1]["overall"][key] == pytest.approx(value, rel=1e-4, abs=1e-6), key


def test_evaluate_command_writes_every_metric(tmp_path):
    out, npz = tmp_path / "ev.json", tmp_path / "pos.npz"
    assert main(["evaluate", "--model", "standing", "--mocap", str(folder(tmp_path)), "--mode", "online",
                 "--json", str(out), "--save-positions", str(npz)]) == 0
    report = json.loads(out.read_text())
    assert set(report["overall"]) >= {"mpjre_deg", "mpjpe_cm", "mpjve_cm_s", "jitter", "jitter_gt", "hand_pe_cm",
                                      "upper_pe_cm", "lower_pe_cm", "root_pe_cm", "fcacc",
                                      "foot_skate_cm_s", "foot_skate_gt_cm_s"}
    assert report["clips"] == 3 and report["mode"] == "online" and len(report["failed"]) == 1
    assert set(report["per_source"]) == {"cmu"}
    data = np.load(npz)
    assert float(data["fps"]) == 30.0 and data["02_01/pred"].shape == data["02_01/gt"].shape
    assert data["02_01/pred"].shape[1:] == (22, 3)


def test_evaluate_with_the_true_contact_plants_on_the_ground_truths_own_labels(tmp_path):
    """`--contact truth`: the foot stage given the labels the metrics score against (a bound on what
    an estimator can give it): its contact scores are perfect, and it skates no more than with none."""
    mocap = folder(tmp_path)
    reports = {}
    for contact in ("truth", "none"):
        out = tmp_path / f"{contact}.json"
        assert main(["evaluate", "--model", "standing", "--mocap", str(mocap), "--mode", "online", "--feet", "locked",
                     "--contact", contact, "--json", str(out)]) == 0
        reports[contact] = json.loads(out.read_text())
    truth = reports["truth"]
    assert truth["contact_model"] == "truth" and reports["none"]["contact_model"] is None
    assert truth["overall"]["contact_fcacc"] == pytest.approx(100.0) and truth["overall"]["contact_f1"] == pytest.approx(100.0)
    assert truth["overall"]["foot_skate_cm_s"] <= reports["none"]["overall"]["foot_skate_cm_s"] + 1e-9


def test_one_run_reports_the_feet_free_and_the_true_contact_as_runs_of_their_own_do(tmp_path):
    """`--json-free`, `--json-true-contact`: the foot stage comes after everything else, so the body before it and
    the stage on the true labels are the same run's: their reports are exactly those of runs of their own."""
    common = ["evaluate", "--model", "standing", "--mocap", str(folder(tmp_path)), "--mode", "online"]
    path = {name: tmp_path / f"{name}.json" for name in ("locked", "free", "truth", "free alone", "truth alone")}
    assert main([*common, "--feet", "locked", "--json", str(path["locked"]), "--json-free", str(path["free"]),
                 "--json-true-contact", str(path["truth"])]) == 0
    assert main([*common, "--json", str(path["free alone"])]) == 0
    assert main([*common, "--feet", "locked", "--contact", "truth", "--json", str(path["truth alone"])]) == 0
    report = {name: json.loads(p.read_text()) for name, p in path.items()}
    assert report["free"] == report["free alone"] and report["truth"] == report["truth alone"]
    assert report["free"]["feet"] is None and report["truth"]["contact_model"] == "truth"
    assert report["locked"]["contact_model"] == "public/models/contact.onnx"
    assert report["locked"]["overall"]["foot_skate_cm_s"] != report["free"]["overall"]["foot_skate_cm_s"]
    with pytest.raises(SystemExit, match="with --feet locked"):
        main([*common, "--json", str(tmp_path / "x.json"), "--json-free", str(tmp_path / "y.json")])


def test_a_foot_sweep_places_the_same_runs_feet_with_each_setting(tmp_path, capsys):
    """`--foot-sweep`: each named setting's report beside --json; the defaults give the locked body's report,
    another setting another body; a field the stage does not have is named in the error."""
    common = ["evaluate", "--model", "standing", "--mocap", str(folder(tmp_path)), "--mode", "online", "--feet", "locked"]
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({"default": {}, "held": {"follow_s": 0.0, "leash_m": 5.0}}))
    assert main([*common, "--json", str(tmp_path / "shown.json"), "--foot-sweep", str(sweep)]) == 0
    shown, default, held = (json.loads((tmp_path / f).read_text()) for f in ("shown.json", "shown.default.json", "shown.held.json"))
    assert default == shown and held["feet"]["leash_m"] == 5.0 and held["contact_model"] == shown["contact_model"]
    assert held["overall"]["foot_skate_cm_s"] < shown["overall"]["foot_skate_cm_s"]
    sweep.write_text(json.dumps({"wide": {"leash": 0.3}}))
    assert main([*common, "--json", str(tmp_path / "x.json"), "--foot-sweep", str(sweep)]) != 0
    assert "wide: no foot setting ['leash']" in capsys.readouterr().err and not (tmp_path / "x.json").exists()


def test_proportions_say_what_the_true_motion_itself_scores_under_their_protocol(tmp_path):
    """On a body of other proportions the comparison is with our skeleton walking the calibrated path,
    while every prediction's pelvis hangs under the calibrated head: where the torso or legs differ
    those do not meet, so that even the true motion scores above zero (the report's floor); where
    only the arms or shoulders differ, or on our own body, it scores zero."""
    out = tmp_path / "p.json"
    assert main(["evaluate", "--model", "standing", "--mocap", str(folder(tmp_path)), "--mode", "offline",
                 "--proportions", "--json", str(out)]) == 0
    variants = json.loads(out.read_text())["variants"]
    for name in ("ours", "arms +8 %", "shoulders +15 %"):
        assert variants[name]["floor_mpjpe_cm"] == pytest.approx(0.0, abs=1e-4), name
    for name in ("legs +7 %", "legs −7 %", "torso +8 %"):
        assert 0.3 < variants[name]["floor_mpjpe_cm"] < variants[name]["overall"]["mpjpe_cm"], name
    # Against the hung truth the floor is gone: on our own body it is the comparison itself, and on a body
    # of other proportions the standing body is scored on its pose alone, not also on where its head hangs.
    assert variants["ours"]["hung_mpjpe_cm"] == pytest.approx(variants["ours"]["overall"]["mpjpe_cm"], abs=1e-6)
    for name, row in variants.items():
        assert row["hung_vs_ours"] == pytest.approx(row["hung_mpjpe_cm"] / variants["ours"]["hung_mpjpe_cm"]), name


def test_the_shipped_sidecars_sample_as_the_export_would():
    """The page's steps, samples, mirror-averaging and noise per window are the export's for the model's
    prediction (an edm-model 1 step × 1 sample mirror-averaged, the ε-model 5 × 4), so that a re-export changes none."""
    from bodiffusion.browser.export_onnx import DEFAULT_MIRROR, DEFAULT_SAMPLES, DEFAULT_STEPS
    root = Path(__file__).parents[2]
    for name in ("public/models/bodiffusion.json", "checkpoints/web-epsilon/spread.json"):  # (the ε-model: the card's)
        d = json.loads((root / name).read_text())["diffusion"]
        assert (d["default_steps"], d["default_samples"]) == (DEFAULT_STEPS[d["prediction"]], DEFAULT_SAMPLES[d["prediction"]]), name
        assert d.get("fixed_noise", False) == FIXED_NOISE[d["prediction"]], name
        assert d.get("default_mirror", False) == DEFAULT_MIRROR[d["prediction"]], name


def test_contact_evaluate_scores_what_the_shown_evaluation_scores_and_averages_its_estimators(tmp_path):
    """`bodiffusion contact evaluate` (the tracking alone) gives the contact FCAcc / F1 that `evaluate` gives the
    foot stage's estimate, and the mean of two estimators is scored as an estimator of its own."""
    from bodiffusion.evaluation.contact_accuracy import MEAN, contact_accuracy
    from bodiffusion.model.contact import ContactNet
    from bodiffusion.synthesis.feet import FootSettings
    from bodiffusion.synthesis.inference import ContactEstimator
    mocap, skeleton = folder(tmp_path), Skeleton.load()
    torch.manual_seed(0)
    first, second = (ContactEstimator(ContactNet(width=16).eval()) for _ in range(2))
    shown = evaluate(StandingPredictor(), mocap, skeleton, mode="online", feet=FootSettings(), contact=first)
    report = contact_accuracy({"first": first}, mocap, skeleton, split="all")
    assert len(report["failed"]) == len(shown["failed"]) == 1  # the broken file named, as evaluate names it
    alone = report["estimators"]
    assert set(alone) == {"first"}
    for key in ("contact_fcacc", "contact_f1"):
        assert alone["first"]["overall"][key] == pytest.approx(shown["overall"][key])
        assert alone["first"]["per_source"]["cmu"][key] == pytest.approx(shown["per_source"]["cmu"][key])
    both = contact_accuracy({"first": first, "second": second}, mocap, skeleton, split="all")["estimators"]
    assert set(both) == {"first", "second", MEAN} and both["first"] == alone["first"]
    with pytest.raises(ValueError, match="no estimator"):
        contact_accuracy({}, mocap, skeleton)
