"""Training end to end on a small synthetic cache: logs, checkpoints, resume, and DDP on gloo."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from dataclasses import replace

import numpy as np
import pytest
import torch

from bodiffusion.cli import main
from bodiffusion.core.rotations import geodesic_angle, sixd_to_matrix
from safetensors.torch import load_file

from bodiffusion.model.diffusion import GaussianDiffusion, split_output
from bodiffusion.model.train import (TrainConfig, load_weights, optimizer_path, read_checkpoint, scheduled_lr, slim_checkpoint,
                                    train)

from test_dataset_cli import folder


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("train")
    assert main(["data", "build", "--mocap", str(folder(tmp)), "--out", str(tmp / "cache"), "--workers", "1"]) == 0
    return tmp / "cache"


def config(cache, out, **kw):
    return TrainConfig(cache=str(cache), out=str(out), model="tiny", batch_size=8, log_every=2, val_every=4,
                       checkpoint_every=4, threads=1, **kw)


def test_a_run_folder_for_a_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a checkpoint file.*checkpoint.safetensors"):
        load_weights(tmp_path)
    with pytest.raises(FileNotFoundError, match="not a checkpoint file"):
        read_checkpoint(tmp_path / "missing.safetensors")


@pytest.mark.parametrize("kind", ["diffusion", "regression"])
def test_trains_logs_checkpoints_and_resumes(cache, tmp_path, kind):
    out = tmp_path / kind
    train(config(cache, out, kind=kind, max_steps=6))
    tensors, meta = read_checkpoint(out / "checkpoint.safetensors")
    assert meta["step"] == 6 and meta["kind"] == kind
    assert any(k.startswith("ema.") for k in tensors) and not any(k.startswith("optim.") for k in tensors)
    assert any(k.startswith("optim.") for k in load_file(str(optimizer_path(out / "checkpoint.safetensors"))))
    rows = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows if "loss" in r] == [2, 4, 6]
    assert any("val_loss" in r for r in rows) and (out / "loss.png").exists()
    # A diffusion run standardises the motion with the training set's statistics, kept on resume.
    assert (len(meta.get("data_std", [])) == 132 and min(meta["data_std"]) > 0) == (kind == "diffusion")
    train(config(cache, out, kind=kind, max_steps=10))  # resumes at 6
    _, resumed = read_checkpoint(out / "checkpoint.safetensors")
    assert resumed["step"] == 10 and resumed.get("data_mean") == meta.get("data_mean")
    model, _ = load_weights(out / "checkpoint.safetensors")
    assert sum(p.numel() for p in model.parameters()) == meta["parameters"]
    optimizer_path(out / "checkpoint.safetensors").unlink()  # the weights alone still resume
    train(config(cache, out, kind=kind, max_steps=12))
    assert read_checkpoint(out / "checkpoint.safetensors")[1]["step"] == 12
    # Slimmed to the EMA alone: half the tensors, the same exported model, and it still resumes.
    slim = slim_checkpoint(out / "checkpoint.safetensors", out / "slim.safetensors")
    full, _ = read_checkpoint(out / "checkpoint.safetensors")
    tensors, meta = read_checkpoint(slim)
    assert set(tensors) == {k for k in full if k.startswith("ema.")} and meta["slim"] and meta["step"] == 12
    ema, _ = load_weights(out / "checkpoint.safetensors")
    assert all(torch.equal(a, b) for a, b in zip(ema.state_dict().values(), load_weights(slim)[0].state_dict().values()))
    resumed = tmp_path / f"{kind}-slim"
    resumed.mkdir()
    shutil.copy(slim, resumed / "checkpoint.safetensors")
    train(config(cache, resumed, kind=kind, max_steps=14))
    assert read_checkpoint(resumed / "checkpoint.safetensors")[1]["step"] == 14
    # In float16 (to and from a GPU machine): a quarter of the full size, loaded as float32, and it resumes.
    half = slim_checkpoint(out / "checkpoint.safetensors", out / "half.safetensors", float16=True)
    assert all(v.dtype == torch.float16 for v in read_checkpoint(half)[0].values())
    for a, b in zip(ema.state_dict().values(), load_weights(half)[0].state_dict().values()):
        assert b.dtype == torch.float32 and torch.allclose(a, b, rtol=1e-3, atol=1e-4)
    shutil.copy(half, resumed / "checkpoint.safetensors")
    train(config(cache, resumed, kind=kind, max_steps=16))
    assert read_checkpoint(resumed / "checkpoint.safetensors")[1]["step"] == 16


def test_a_packed_cache_unpacks_to_what_training_reads(cache, tmp_path, capsys):
    """scripts/gpu_data.py: the cache small enough to travel to a GPU machine comes back with its
    clips, windows and names as they were, its quaternions within the quantisation (to a sign) and
    its roots within 0.1 mm, and a run started on the original resumes on it as on the same data."""
    import importlib.util
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.data.dataset import WindowCache
    spec = importlib.util.spec_from_file_location("gpu_data", Path(__file__).parents[2] / "scripts/gpu_data.py")
    gpu_data = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gpu_data)
    gpu_data.pack(Path(cache), tmp_path / "packed")
    gpu_data.unpack(tmp_path / "packed", tmp_path / "cache")
    for split in ("train", "val"):
        with np.load(Path(cache) / f"{split}.npz") as was, np.load(tmp_path / "cache" / f"{split}.npz") as now:
            for key in ("clip_start", "names", "sources", "subjects", "starts"):
                np.testing.assert_array_equal(now[key], was[key])
            sign = np.where(was["quat"][..., 3:4] < 0, -1.0, 1.0)
            assert now["quat"].dtype == np.float32 and np.abs(now["quat"] - sign * was["quat"]).max() < 1e-3
            assert np.abs(now["root"] - was["root"]).max() < 1e-4
    windows = WindowCache(tmp_path / "cache" / "train.npz", Skeleton.load())
    assert len(windows) == len(WindowCache(Path(cache) / "train.npz", Skeleton.load()))
    train(config(cache, tmp_path / "run", max_steps=2))
    capsys.readouterr()
    train(config(tmp_path / "cache", tmp_path / "run", max_steps=4))
    assert "EMA restarted" not in capsys.readouterr().out


def test_resuming_on_changed_data_restandardises(cache, tmp_path, capsys):
    out = tmp_path / "run"
    train(config(cache, out, max_steps=2))
    first = read_checkpoint(out / "checkpoint.safetensors")[1]
    changed = tmp_path / "changed"
    shutil.copytree(cache, changed)
    with np.load(changed / "train.npz") as data:
        arrays = dict(data)
    arrays["quat"] = arrays["quat"][::-1].copy()  # the same clips' frames, reversed: other windows
    np.savez(changed / "train.npz", **arrays)
    capsys.readouterr()
    train(config(changed, out, max_steps=4))
    assert "new statistics, EMA restarted" in capsys.readouterr().out
    assert read_checkpoint(out / "checkpoint.safetensors")[1]["data_mean"] != first["data_mean"]
    train(config(changed, out, max_steps=6))  # the same data again: nothing to say
    assert "EMA restarted" not in capsys.readouterr().out


def test_the_final_fit_trains_on_train_and_val_standardised_as_on_train(cache, tmp_path, capsys):
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.data.dataset import WindowCache
    sk = Skeleton.load()
    train_split, val_split = (WindowCache(Path(cache) / f"{s}.npz", sk) for s in ("train", "val"))
    both = WindowCache.joined([train_split, val_split])
    assert len(both) == len(train_split) + len(val_split) and both.sources == train_split.sources + val_split.sources
    k = np.array([0, len(val_split) - 1])
    for got, want in zip(both.poses(len(train_split) + k), val_split.poses(k)):  # val's windows, its own frames
        np.testing.assert_array_equal(got, want)
    clip = np.searchsorted(both.clip_start, both.starts[len(train_split) + k], side="right") - 1
    assert [both.names[c] for c in clip] == [val_split.names[c] for c in
                                             np.searchsorted(val_split.clip_start, val_split.starts[k], side="right") - 1]
    out = tmp_path / "final"
    train(config(cache, out, max_steps=2))
    before = read_checkpoint(out / "checkpoint.safetensors")[1]
    capsys.readouterr()
    train(config(cache, out, max_steps=4, final_fit=True))  # resumes: the training split's statistics still
    after = read_checkpoint(out / "checkpoint.safetensors")[1]
    assert "EMA restarted" not in capsys.readouterr().out
    assert after["data_mean"] == before["data_mean"] and after["train"]["final_fit"] and after["step"] == 4


@pytest.fixture(scope="module")
def two_performer_cache(tmp_path_factory):
    """The synthetic folder with a second validation performer (CMU subject 61) beside subject 02."""
    from synthetic import bvh_text, random_motion, write_bvh
    from test_dataset_cli import SKELETON as SOURCE_SKELETON
    tmp = tmp_path_factory.mktemp("performers")
    mocap = folder(tmp)
    local, root = random_motion(240, seed=9)
    write_bvh(mocap / "cmu/61/61_01.bvh.gz", bvh_text(SOURCE_SKELETON, local, root, fps=60.0))
    assert main(["data", "build", "--mocap", str(mocap), "--out", str(tmp / "cache"), "--workers", "1"]) == 0
    return tmp / "cache"


def test_validation_performers_join_training_and_the_rest_still_judges(two_performer_cache, tmp_path):
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.data.dataset import WindowCache, fitting_splits
    sk = Skeleton.load()
    train_split, val_split = (WindowCache(Path(two_performer_cache) / f"{s}.npz", sk) for s in ("train", "val"))
    assert sorted(set(val_split.performers)) == ["cmu/02", "cmu/61"]
    fit, judged = fitting_splits(train_split, val_split, fit_performers=["cmu/61"])
    assert judged.performers == ["cmu/02"] and fit.performers == train_split.performers + ["cmu/61"]
    only_61 = val_split.of_performers({"cmu/61"})
    assert len(fit) == len(train_split) + len(only_61) and len(judged) + len(only_61) == len(val_split)
    first_61 = int(np.searchsorted(np.searchsorted(val_split.clip_start, val_split.starts, side="right") - 1,
                                   val_split.performers.index("cmu/61")))
    for got, want in zip(fit.poses(np.array([len(train_split), len(fit) - 1])),
                         val_split.poses(np.array([first_61, first_61 + len(only_61) - 1]))):
        np.testing.assert_array_equal(got, want)  # its windows, on its own frames
    for bad, match in ((dict(fit_performers=["cmu/99"]), "not validation performers"),
                       (dict(fit_performers=["cmu/02", "cmu/61"]), "nothing left to judge"),
                       (dict(final_fit=True, fit_performers=["cmu/61"]), "would add nothing")):
        with pytest.raises(ValueError, match=match):
            fitting_splits(train_split, val_split, **bad)
    train(config(two_performer_cache, tmp_path / "proxy", max_steps=2, fit_performers=["cmu/61"]))
    meta = read_checkpoint(tmp_path / "proxy/checkpoint.safetensors")[1]
    from bodiffusion.browser.export_onnx import sidecar
    assert meta["train"]["fit_performers"] == ["cmu/61"] and sidecar(meta, "proxy")["trained_on"] == "train + cmu/61"


def test_the_contact_estimator_trains_to_its_steps_resumes_and_scores_each_performer(two_performer_cache, tmp_path):
    from bodiffusion.model.train_contact import train_contact
    out = tmp_path / "contact"
    train_contact(two_performer_cache, out, minutes=5, batch_size=8, checkpoint_every=2, max_steps=3,
                  fit_performers=["cmu/61"])
    meta = json.loads((out / "meta.json").read_text())
    assert meta["step"] == 3 and meta["fit_performers"] == ["cmu/61"]
    assert 0 <= meta["fcacc_cmu/02"] <= 100 and "fcacc_cmu/61" not in meta  # judged on the performer left out only
    train_contact(two_performer_cache, out, minutes=5, batch_size=8, checkpoint_every=2, max_steps=4)
    meta = json.loads((out / "meta.json").read_text())
    assert meta["step"] == 4 and {"fcacc_cmu/02", "fcacc_cmu/61"} <= set(meta)  # resumed, the whole split judges
    assert len((out / "log.jsonl").read_text().splitlines()) == 3  # steps 2, 3 and 4
    from bodiffusion.browser.export_onnx import export_contact
    side = json.loads(export_contact(out / "checkpoint.safetensors", tmp_path / "models")[1].read_text())
    assert side["trained_on"] == "train" and side["trained_steps"] == 4 and side["validation"]["contact_fcacc"] >= 0
    train_contact(two_performer_cache, out, minutes=5, batch_size=8, max_steps=5, final_fit=True)
    side = json.loads(export_contact(out / "checkpoint.safetensors", tmp_path / "models")[1].read_text())
    assert side["trained_on"] == "train + val (final fit)" and side["validation"] == {}  # no measure of it now


def test_a_contact_window_with_history_is_what_online_inference_reads_at_its_frame(cache):
    from bodiffusion.core.features import tracked_from_pose
    from bodiffusion.core.rotations import quat_to_matrix
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.model.train_contact import ContactBatches
    from bodiffusion.synthesis.inference import _front_padded, _window_conditions
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "val.npz", sk)
    history = 30
    batches = ContactBatches(windows, sk, 0, augment=False, history=history)
    w = windows.window + history
    assert batches.window == w
    clip = np.searchsorted(windows.clip_start, windows.starts, side="right") - 1
    # The first window of a clip (its history all before the clip: held) and one well inside it.
    for index in (0, int(np.flatnonzero(windows.starts - windows.clip_start[clip] > history)[0])):
        cond, _ = batches.sample(0, np.array([index]))
        assert cond.shape == (1, w, 54)
        first, end = windows.clip_start[clip[index]], windows.clip_start[clip[index] + 1]
        track_rot, track_pos = tracked_from_pose(sk, quat_to_matrix(windows.quat[first:end].astype(np.float64)),
                                                 windows.root[first:end].astype(np.float64))
        rot, pos, pad = _front_padded(track_rot, track_pos, w)
        label_frame = windows.starts[index] + windows.window - first  # the window's last frame, in its clip
        online, _ = _window_conditions(rot, pos, windows.fps, np.array([label_frame + pad]), w)
        np.testing.assert_allclose(cond[0].numpy(), online[0], atol=1e-5)


def test_a_contact_estimator_with_history_reads_all_of_it_keeps_its_shape_and_resumes_only_so(cache, tmp_path):
    from bodiffusion.model.contact import ContactNet, dilations_for
    from bodiffusion.model.train_contact import load_contact, train_contact
    assert dilations_for(41) == (1, 2, 4, 8, 16) and dilations_for(121) == (1, 2, 4, 8, 16, 32)
    out = tmp_path / "contact"
    train_contact(cache, out, minutes=5, batch_size=8, checkpoint_every=2, max_steps=2, history=80, width=16)
    model, meta = load_contact(out / "checkpoint.safetensors")
    assert meta["window"] == 121 and model.dilations == (1, 2, 4, 8, 16, 32) and model.width == 16
    cond = torch.randn(1, 121, 54)
    changed = cond.clone()
    changed[:, 0] += 1.0  # the window's first frame
    with torch.no_grad():
        assert not torch.allclose(model(cond), model(changed))  # the shipped estimator reads its last 31 frames only
        short = ContactNet().eval()
        assert torch.allclose(short(cond), short(changed))
    with pytest.raises(ValueError, match="windows of 121 frames.*same --history"):
        train_contact(cache, out, minutes=5, batch_size=8, max_steps=4)


def test_a_cooldown_takes_the_rate_linearly_towards_zero_at_the_last_step_and_a_resumed_run_follows_it(cache, tmp_path):
    cooled = TrainConfig(lr=1e-3, max_steps=100, lr_cooldown_steps=40)
    assert [scheduled_lr(cooled, s) for s in (0, 60)] == [1e-3, 1e-3]
    assert scheduled_lr(cooled, 80) == pytest.approx(5e-4) and scheduled_lr(cooled, 99) == pytest.approx(2.5e-5)
    assert scheduled_lr(TrainConfig(lr=1e-3, max_steps=100), 99) == 1e-3  # none: constant
    # A constant-rate run resumed for 4 more steps, at its rate or cooled over them (rates ¼ … 1 of it, 2.5 steps' worth).
    train(config(cache, tmp_path / "start", max_steps=4, ema_decay=0.0))
    before = load_weights(tmp_path / "start/checkpoint.safetensors")[0].state_dict()
    moved = {}
    for name, cooldown in (("constant", None), ("cooled", 4)):
        shutil.copytree(tmp_path / "start", tmp_path / name)
        train(config(cache, tmp_path / name, max_steps=8, lr_cooldown_steps=cooldown, ema_decay=0.0))
        after = load_weights(tmp_path / name / "checkpoint.safetensors")[0].state_dict()
        moved[name] = sum(float((after[k] - before[k]).abs().sum()) for k in before)
    assert 0 < moved["cooled"] < 0.8 * moved["constant"]


def test_a_mismatched_config_does_not_resume(cache, tmp_path):
    train(config(cache, tmp_path, max_steps=2))
    with pytest.raises(ValueError, match="not this config's model"):
        train(config(cache, tmp_path, kind="regression", max_steps=4))


def test_an_x0_model_starts_as_the_regression_and_trains_with_pose_losses(cache, tmp_path):
    reg = tmp_path / "reg"
    train(config(cache, reg, kind="regression", max_steps=4))
    regression, _ = load_weights(reg / "checkpoint.safetensors")
    out = tmp_path / "x0"
    x0_config = config(cache, out, prediction="x0", init=str(reg / "checkpoint.safetensors"), vlb_weight=0.0,
                       position_weight=10.0, velocity_weight=0.1, unroll_steps=5, max_steps=0)
    train(x0_config)  # step 0: the model as it starts
    model, meta = load_weights(out / "checkpoint.safetensors")
    assert meta["prediction"] == "x0"
    diffusion = GaussianDiffusion.of(meta)
    cond = torch.randn(3, 41, 54)
    with torch.no_grad():
        want = regression(cond)
        for x_t in (torch.zeros(3, 41, 132), torch.randn(3, 41, 132)):  # whatever x_t is, at t = 0
            got = diffusion.denormalize(split_output(model(x_t, torch.zeros(3), cond))[0])
            assert torch.allclose(got, want, atol=1e-4)
    train(replace(x0_config, max_steps=4))
    rows = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    assert all(r["pos"] > 0 and r["vel"] > 0 for r in rows if "loss" in r)
    with pytest.raises(ValueError, match="predicting x0, not this config's model"):
        train(config(cache, out, max_steps=6))  # an ε config does not resume an x̂0-model
    with pytest.raises(ValueError, match=r"only an x̂0-model \(x0 or edm\) starts as a regression"):
        train(config(cache, tmp_path / "eps", init=str(reg / "checkpoint.safetensors"), max_steps=1))
    with pytest.raises(ValueError, match="are for x̂0-models"):
        train(config(cache, tmp_path / "eps2", position_weight=1.0, max_steps=1))
    # An edm-model starts as the regression where x_t says nothing (the top step: x̂0 is F) and trains alike.
    edm_out = tmp_path / "edm"
    train(replace(x0_config, out=str(edm_out), prediction="edm"))
    model, meta = load_weights(edm_out / "checkpoint.safetensors")
    diffusion = GaussianDiffusion.of(meta)
    assert meta["prediction"] == "edm"
    with torch.no_grad():
        top = torch.full((3,), 999)
        x0_of = lambda x_t: diffusion.predicted_x0(x_t, top, split_output(model(x_t, top.float(), cond))[0])  # noqa: E731
        assert torch.allclose(diffusion.denormalize(x0_of(torch.zeros(3, 41, 132))), regression(cond), atol=1e-4)
        x_t = torch.randn(3, 41, 132)  # read through the skip alone, at √ᾱ_999 = 0.0064
        assert torch.allclose(x0_of(x_t) - x0_of(torch.zeros_like(x_t)), float(np.sqrt(diffusion.alphas_cumprod[999])) * x_t, atol=1e-5)
    train(replace(x0_config, out=str(edm_out), prediction="edm", max_steps=2))
    # Weighted by 1 + min(SNR_t, γ), the logged loss is the weighted one; ε-models are refused it.
    train(replace(x0_config, out=str(edm_out), prediction="edm", max_steps=4, snr_gamma=5.0, log_every=1))
    rows = [json.loads(line) for line in (edm_out / "log.jsonl").read_text().splitlines() if '"loss"' in line]
    ratios = [r["loss"] / (r["mse"] + 10.0 * r["pos"] + 0.1 * r["vel"]) for r in rows[-4:]]
    assert min(ratios) >= 1 - 1e-6 and max(ratios) > 1.05
    with pytest.raises(ValueError, match="snr_gamma weights an x̂0 loss"):
        train(config(cache, tmp_path / "eps3", snr_gamma=5.0, max_steps=1))


@pytest.mark.parametrize("kind", ["diffusion", "regression"])
def test_a_deepened_model_starts_as_the_shallower_one_and_continues_its_steps(cache, tmp_path, kind):
    shallow = tmp_path / "shallow"
    train(config(cache, shallow, kind=kind, prediction="edm", max_steps=4))
    small, small_meta = load_weights(shallow / "checkpoint.safetensors")
    deep_model = {**small_meta["model"], "depth": small_meta["model"]["depth"] + 2}
    deep = replace(config(cache, tmp_path / "deep", kind=kind, prediction="edm", max_steps=4), model=deep_model,
                   deepen_from=str(shallow / "checkpoint.safetensors"))
    train(deep)  # at the shallower model's step already: the model as it starts
    model, meta = load_weights(tmp_path / "deep" / "checkpoint.safetensors")
    assert meta["model"]["depth"] == small_meta["model"]["depth"] + 2 and meta["step"] == 4
    cond, x_t, t = torch.randn(2, 41, 54), torch.randn(2, 41, 132), torch.tensor([999.0, 400.0])
    with torch.no_grad():
        if kind == "regression":
            assert torch.allclose(model(cond), small(cond), atol=1e-6)
        else:
            assert torch.allclose(model(x_t, t, cond), small(x_t, t, cond), atol=1e-6)
    train(replace(deep, max_steps=8))  # trains on, its new blocks too
    trained, meta = load_weights(tmp_path / "deep" / "checkpoint.safetensors")
    assert meta["step"] == 8 and trained.blocks[-1].adaLN_modulation[-1].weight.abs().max() > 0
    with pytest.raises(ValueError, match="with fewer blocks"):
        train(replace(deep, out=str(tmp_path / "same"), model=small_meta["model"]))
    with pytest.raises(ValueError, match="not this config's model"):
        train(replace(deep, out=str(tmp_path / "other"), kind="diffusion" if kind == "regression" else "regression"))
    with pytest.raises(ValueError, match="not both"):
        train(replace(deep, out=str(tmp_path / "both"), init=str(shallow / "checkpoint.safetensors")))


def test_the_foot_loss_is_the_world_speed_of_the_truly_planted_feet(cache, tmp_path):
    """The foot contact loss reads a window's feet in the world (the condition's head plus the feet about
    it) where the labels of its true motion say planted; training adds it, weighted, to the loss."""
    from bodiffusion.core.skeleton import FOOT_JOINTS, Skeleton
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.model.contact import CONTACT_SPEED_M_S, contact_labels
    from bodiffusion.model.pose_losses import PoseLosses
    from bodiffusion.model.train import Batches
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "train.npz", sk)
    index = np.arange(0, len(windows), max(1, len(windows) // 16))[:16]
    cond, target, planted = Batches(windows, sk, 5).sample_planted(0, index)
    rot, root = windows.poses(index)
    np.testing.assert_array_equal(planted.numpy(), contact_labels(sk, rot, root, windows.fps))
    _, pos = sk.forward_kinematics(rot, root)
    speed = np.linalg.norm(np.diff(pos[:, 1:, FOOT_JOINTS], axis=1), axis=-1) * windows.fps  # the window's frames 1 … W - 1
    losses = PoseLosses(sk, windows.fps)
    np.testing.assert_allclose(losses.planted_foot_speed(target, cond, torch.ones_like(planted)).numpy(),
                               (speed ** 2).mean(axis=(1, 2)), rtol=1e-3, atol=1e-6)
    own = losses.planted_foot_speed(target, cond, planted)  # the truth's planted feet are slower than the labels' speed
    assert planted.sum() > 0 and torch.all(own < CONTACT_SPEED_M_S ** 2)
    out = tmp_path / "foot"
    train(replace(config(cache, out, kind="regression", foot_weight=1.0, max_steps=2), log_every=1))
    rows = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines() if '"loss"' in line]
    assert len(rows) == 2 and all(r["foot"] > 0 and r["loss"] > r["foot"] for r in rows)
    # A diffusion model's windows take it from `foot_from_t` on: none past the last timestep.
    for from_t, out in ((0, tmp_path / "x0-all"), (1000, tmp_path / "x0-none")):
        train(replace(config(cache, out, prediction="x0", vlb_weight=0.0, foot_weight=1.0, foot_from_t=from_t,
                             max_steps=2), log_every=1))
        feet = [json.loads(line)["foot"] for line in (out / "log.jsonl").read_text().splitlines() if '"loss"' in line]
        assert len(feet) == 2 and (all(f > 0 for f in feet) if from_t == 0 else all(f == 0 for f in feet))
    with pytest.raises(ValueError, match="are for x̂0-models"):
        train(config(cache, tmp_path / "eps", foot_weight=1.0, max_steps=1))


def test_torchrun_two_processes_on_gloo(cache, tmp_path):
    cfg = config(cache, tmp_path / "ddp", max_steps=4)
    path = tmp_path / "ddp.json"
    path.write_text(json.dumps({k: v for k, v in cfg.__dict__.items() if k != "extra"}))
    torchrun = Path(sys.executable).with_name("torchrun")
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    result = subprocess.run([str(torchrun), "--standalone", "--nproc_per_node", "2", "-m", "bodiffusion", "train",
                             "--config", str(path)], capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stderr[-2000:]
    _, meta = read_checkpoint(tmp_path / "ddp/checkpoint.safetensors")
    assert meta["step"] == 4


def test_mirroring_flips_about_half_the_random_windows(cache):
    """With mirroring, a random batch holds the same windows as without, about half of them as
    their mirror images; evaluation windows (given indices) are never mirrored."""
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.core.features import window_sample
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.model.train import Batches
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "train.npz", sk)
    plain, mirrored = Batches(windows, sk, 5), Batches(windows, sk, 5, mirror=True)
    cond, target = plain.sample(64)
    m_cond, m_target = mirrored.sample(64)
    index = np.random.default_rng(5).integers(0, len(windows), 64)
    same = np.isclose(m_target.numpy(), target.numpy(), atol=1e-6).all(axis=(1, 2))
    assert 16 < same.sum() < 48
    rot, root = windows.poses(index[~same])
    expected_cond, expected_target = window_sample(sk, *sk.mirror(rot, root), windows.fps)
    np.testing.assert_allclose(m_target.numpy()[~same], expected_target.reshape(*expected_target.shape[:-2], -1), atol=1e-6)
    np.testing.assert_allclose(m_cond.numpy()[~same], expected_cond, atol=1e-5)
    fixed = np.arange(8)
    assert np.array_equal(mirrored.sample(0, fixed)[1].numpy(), plain.sample(0, fixed)[1].numpy())


def test_proportions_change_the_condition_and_never_the_target(cache):
    """Posed on random bodies, a random batch keeps its windows' targets; its conditions are those of
    the calibrated tracking of other bodies; evaluation windows (given indices) stay on ours."""
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.model.train import Batches
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "train.npz", sk)
    plain, varied = Batches(windows, sk, 5), Batches(windows, sk, 5, proportions=True)
    (cond, target), (v_cond, v_target) = plain.sample(32), varied.sample(32)
    np.testing.assert_array_equal(v_target.numpy(), target.numpy())
    moved = np.abs(v_cond.numpy() - cond.numpy()).max(axis=(1, 2))
    assert np.all(moved > 1e-3)
    fixed = np.arange(8)
    assert np.array_equal(varied.sample(0, fixed)[0].numpy(), plain.sample(0, fixed)[0].numpy())


def test_tracking_noise_changes_half_the_conditions_and_never_the_target(cache):
    """Read as a headset's, about half of a random batch's conditions move (its hands' grips, every
    frame's jitter), never its motion: the joints' rotations are the same, the root's the same one in
    the canonical frame the jittered head gives (a fraction of a degree off); evaluation windows (given
    indices) keep the exact tracking."""
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.model.train import Batches
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "train.npz", sk)
    plain, noisy = Batches(windows, sk, 5), Batches(windows, sk, 5, tracking_noise=True)
    (cond, target), (n_cond, n_target) = plain.sample(64), noisy.sample(64)
    target, n_target = target.numpy().reshape(64, -1, 22, 6), n_target.numpy().reshape(64, -1, 22, 6)
    np.testing.assert_array_equal(n_target[:, :, 1:], target[:, :, 1:])
    turn = geodesic_angle(sixd_to_matrix(n_target[:, :, 0]), sixd_to_matrix(target[:, :, 0]))
    assert 0 < np.degrees(turn).max() < 2
    moved = np.abs(n_cond.numpy() - cond.numpy()).max(axis=(1, 2)) > 1e-4
    assert 16 < moved.sum() < 48
    fixed = np.arange(8)
    assert np.array_equal(noisy.sample(0, fixed)[0].numpy(), plain.sample(0, fixed)[0].numpy())


def test_source_balance_evens_out_the_sources_shares(cache):
    """Windows of a source with 3× the windows of another: drawn as recorded (¾), in proportion to
    √n (~0.63) with source_balance ½, equally with 1; the random batches draw through it."""
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.model.train import Batches
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "train.npz", sk)
    big, small = len(windows) * 3 // 4, len(windows) - len(windows) * 3 // 4
    windows.window_sources = np.where(np.arange(len(windows)) < big, "big", "small")
    for balance in (0.0, 0.5, 1.0):  # a source's share ∝ n · n^-balance
        share = big ** (1 - balance) / (big ** (1 - balance) + small ** (1 - balance))
        drawn = windows.draw(np.random.default_rng(1), 20000, balance)
        assert abs(np.mean(windows.window_sources[drawn] == "big") - share) < 0.02, balance
    balanced, plain = Batches(windows, sk, 5, source_balance=1.0), Batches(windows, sk, 5)
    assert not np.array_equal(balanced.sample(16)[1].numpy(), plain.sample(16)[1].numpy())


def test_every_shipped_config_loads_and_starts_from_what_is_there():
    """configs/*.json: known options only, a known model and prediction, and an `init` that exists
    (the GPU schedule runs them unattended)."""
    from bodiffusion.model.diffusion import PREDICTIONS
    root = Path(__file__).parents[2]
    configs = sorted((root / "configs").glob("*.json"))
    assert len(configs) >= 10
    for path in configs:
        c = TrainConfig.load(path)
        c.model_config()
        assert c.kind in ("diffusion", "regression") and c.prediction in PREDICTIONS, path.name
        assert c.init is None or (root / c.init).exists(), path.name
        assert c.deepen_from is None or (root / c.deepen_from).exists(), path.name



def test_the_gpu_schedule_runs_configs_that_load_from_starts_that_travel():
    """scripts/train_gpu_schedule.sh's runs: unique names, a config that loads, and a start that is '-' or a
    checkpoint here that scripts/gpu_tree.sh packs (STARTS), for a device call carries only those."""
    import re
    root = Path(__file__).parents[2]
    script = (root / "scripts/train_gpu_schedule.sh").read_text()
    runs = [line.split()[:3] for line in re.search(r'\nSCHEDULE="\n(.*?)\n"\n', script, re.S).group(1).splitlines() if line.strip()]
    travels = re.search(r"\nSTARTS=\((.*?)\)", (root / "scripts/gpu_tree.sh").read_text()).group(1).split()
    assert len(runs) >= 2 and len({name for name, _, _ in runs}) == len(runs)
    assert len(runs) + 1 <= 8  # each run's weights and the logs come back: at most 8 files a call
    for name, config, start in runs:
        loaded = TrainConfig.load(root / config)
        loaded.model_config()
        if loaded.deepen_from:  # a deepened run starts from a checkpoint that travels too
            assert re.fullmatch(r"checkpoints/([\w-]+)/checkpoint\.safetensors", loaded.deepen_from).group(1) in travels, name
        if start != "-":
            assert (root / start).exists(), name
            assert re.fullmatch(r"checkpoints/([\w-]+)/checkpoint\.safetensors", start).group(1) in travels, name

def test_clip_starts_front_pad_about_a_quarter_of_the_random_windows_of_both_trainers(cache):
    """With `clip_starts`, a random batch holds the same windows as without, about a quarter of them with
    their first frames held (condition and target alike: data/clip_start.py); the newest frame stays its own;
    evaluation windows (given indices) are never padded. The contact estimator's batches alike."""
    from bodiffusion.data.dataset import WindowCache
    from bodiffusion.core.skeleton import Skeleton
    from bodiffusion.model.train import Batches
    from bodiffusion.model.train_contact import ContactBatches
    sk = Skeleton.load()
    windows = WindowCache(Path(cache) / "train.npz", sk)
    plain, started = Batches(windows, sk, 5), Batches(windows, sk, 5, clip_starts=True)
    cond, target = plain.sample(256)
    s_cond, s_target = started.sample(256)
    padded = ~np.isclose(s_cond.numpy(), cond.numpy(), atol=1e-6).all(axis=(1, 2))
    assert 0.15 < padded.mean() < 0.35
    np.testing.assert_allclose(s_target.numpy()[~padded], target.numpy()[~padded], atol=1e-6)
    np.testing.assert_allclose(s_target.numpy()[:, -1], target.numpy()[:, -1], atol=1e-6)
    # (one held frame is the one before the window, read only for velocities: the target's own frames move from two)
    held = ~np.isclose(s_target.numpy(), target.numpy(), atol=1e-6).all(axis=(1, 2))
    assert held[padded].mean() > 0.8 and not held[~padded].any()
    np.testing.assert_allclose(s_target.numpy()[held, 0], s_target.numpy()[held, 1], atol=1e-6)
    fixed = np.arange(8)
    assert np.array_equal(started.sample(0, fixed)[1].numpy(), plain.sample(0, fixed)[1].numpy())
    c_plain, c_started = ContactBatches(windows, sk, 5), ContactBatches(windows, sk, 5, clip_starts=True)
    held_first = lambda c: np.isclose(c[:, 0], c[:, 1], atol=1e-6).all(axis=-1)  # noqa: E731 (the same frame twice)
    assert not held_first(c_plain.sample(256)[0].numpy()).any()
    assert 0.15 < held_first(c_started.sample(256)[0].numpy()).mean() < 0.35
