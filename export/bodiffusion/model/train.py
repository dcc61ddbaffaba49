"""`bodiffusion train --config <file>`: train the diffusion denoiser or the regression baseline.

AdamW, EMA of the weights, tqdm progress, a JSONL log and a loss-curve PNG, safetensors
checkpoints with resume. Under `torchrun` it runs DistributedDataParallel (gloo on CPU, nccl on
GPUs): each process draws its own batches and the gradients are averaged.
"""
from __future__ import annotations

import copy
import json
import os
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch
import torch.distributed as dist
from safetensors.torch import load_file, save_file
from tqdm import tqdm

from ..core.features import tracked_from_pose, window_sample
from ..core.skeleton import Skeleton
from ..data.clip_start import as_clip_starts
from ..data.dataset import WindowCache, fitting_splits
from ..data.proportions import calibrated_tracking, proportioned, random_scales
from ..data.tracking_noise import noisy_tracking
from .contact import contact_labels
from .diffusion import GaussianDiffusion
from .dit import MODEL_CONFIGS, OUT_CHANNELS, POSE_DIM, BoDiffusionDiT, ModelConfig, parameter_count
from .pose_losses import PoseLosses
from .regression import RegressionModel, regression_loss


MIN_STD = 1e-3  # a channel that hardly moves is not blown up into pure noise


@dataclass
class TrainConfig:
    cache: str = "cache/data"
    out: str = "runs/web"
    kind: str = "diffusion"  # or "regression": the same backbone without diffusion
    model: str | dict = "web"  # a name in MODEL_CONFIGS or the fields of ModelConfig
    batch_size: int = 128
    lr: float = 1e-4
    weight_decay: float = 0.0
    dropout: float = 0.0  # of the DiT blocks' residual branches, in training only (BoDiffusionDiT)
    ema_decay: float = 0.999
    vlb_weight: float = 1.0
    max_steps: int = 1_000_000
    max_hours: float | None = None  # stop after this much wall time (summed over resumes)
    run_minutes: float | None = None  # and after this much wall time of this run
    log_every: int = 25
    val_every: int = 250
    checkpoint_every: int = 250
    threads: int | None = None
    seed: int = 0
    mirror: bool = False  # train on each window or, half the time, its mirror image (left ↔ right)
    time_warp: float | None = None  # play each random window at a speed drawn log-uniformly in [1/x, x]
    proportions: bool = False  # pose each random window on a body of random proportions (data/proportions.py)
    tracking_noise: bool = False  # read half the random windows as a headset's (grip and jitter: data/tracking_noise.py)
    clip_starts: bool = False  # cut a quarter of the random windows as a clip's first frames are shown (data/clip_start.py)
    source_balance: float = 0.0  # draw windows with weight (windows of their source)^-x (WindowCache.draw)
    # Train on train + val: the final fit, once the recipe is chosen on validation (its val loss is then no
    # measure). The standardisation stays the training split's, so that it resumes a model fitted on train.
    final_fit: bool = False
    # Or only these validation performers ("cmu/61") join train, and validation reads the rest: the final
    # fit's proxy, at equal steps against training on train alone (data.dataset.fitting_splits).
    fit_performers: list[str] | None = None
    prediction: str = "epsilon"  # what the diffusion network predicts: "epsilon" (the paper) or "x0"
    init: str | None = None  # a regression checkpoint to start a fresh x̂0-model from (`start_from_regression`)
    # Or a checkpoint of this kind and width with fewer blocks: its weights, the blocks it lacks appended as the
    # identity (`deepened_from`): capacity screened from a trained model rather than from nothing.
    deepen_from: str | None = None
    position_weight: float = 0.0  # losses on x̂0 (x̂0-models) or the regression's motion: joint positions, m²
    velocity_weight: float = 0.0  # and their velocities, (m/s)²
    foot_weight: float = 0.0  # and the world speed of its feet where the true ones are planted, (m/s)² (MDM's foot contact loss)
    # … on the windows at t ≥ this only (diffusion): the page's one step shows x̂0 at the top step, while at
    # middle t x̂0 still carries x_t's noise, whose frame-to-frame speed would swamp the loss (30–100 × the top step's)
    foot_from_t: int = 0
    unroll_steps: int | None = None  # half of each batch as that many DDIM steps feed the network
    snr_gamma: float | None = None  # x̂0-models: each window's loss × 1 + min(SNR_t, γ) (GaussianDiffusion.x0_loss_weight)
    # The learning rate falls linearly to 0 over the last this many steps before max_steps: the decay of a
    # warmup-stable-decay schedule (Hägele et al. 2024), which cools a constant-rate run at whatever step it is.
    lr_cooldown_steps: int | None = None
    extra: dict = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | Path) -> "TrainConfig":
        data = json.loads(Path(path).read_text())
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"{path}: unknown training options: {', '.join(sorted(unknown))}")
        return cls(**data)

    def model_config(self) -> ModelConfig:
        if isinstance(self.model, str):
            if self.model not in MODEL_CONFIGS:
                raise ValueError(f"unknown model {self.model!r}; known: {', '.join(MODEL_CONFIGS)}")
            return MODEL_CONFIGS[self.model]
        return ModelConfig(**self.model)


def scheduled_lr(config: TrainConfig, step: int) -> float:
    """The learning rate of the step after `step`: constant, or cooling linearly to 0 at max_steps."""
    if not config.lr_cooldown_steps:
        return config.lr
    return config.lr * min(1.0, (config.max_steps - step) / config.lr_cooldown_steps)


def build_model(kind: str, config: ModelConfig, dropout: float = 0.0) -> torch.nn.Module:
    if kind == "diffusion":
        return BoDiffusionDiT(config, dropout)
    if kind == "regression":
        return RegressionModel(config, dropout)
    raise ValueError(f"unknown model kind {kind!r} (diffusion or regression)")


class Batches:
    """Random training pairs (condition, target) cut from the window cache; with `mirror`, each
    random window is mirrored (left ↔ right) with probability ½, which doubles the motions seen;
    with `time_warp` x, each is played at a speed in [1/x, x] (people move at their own tempo); with
    `proportions`, each is posed on a body of random proportions, the condition from that body's
    calibrated tracking and the target unchanged (people have their own arms and legs); with
    `tracking_noise`, half of them are read as a headset and controllers would (each hand's grip, every
    frame's jitter), the target unchanged; with `clip_starts`, a quarter of them are front-padded as
    online inference pads a clip's first frames, motion and tracking alike (data/clip_start.py); with
    `source_balance`, the sources' shares are evened out (`WindowCache.draw`)."""

    def __init__(self, cache: WindowCache, skeleton: Skeleton, seed: int, mirror: bool = False,
                 time_warp: float | None = None, proportions: bool = False, source_balance: float = 0.0,
                 tracking_noise: bool = False, clip_starts: bool = False):
        self.cache, self.skeleton, self.mirror, self.time_warp = cache, skeleton, mirror, time_warp
        self.proportions, self.source_balance, self.tracking_noise = proportions, source_balance, tracking_noise
        self.clip_starts = clip_starts
        self.rng = np.random.default_rng(seed)

    def sample(self, size: int, index: np.ndarray | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """`size` random windows (or the windows `index`, never augmented): condition (N, W, 54) and
        target (N, W, 132)."""
        return self._sample(size, index, planted=False)

    def sample_planted(self, size: int, index: np.ndarray | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """`sample`, and which FOOT_JOINTS of each window's true motion are planted (N, W, 4; 0 or 1):
        model/contact.py's labels, for the foot contact loss."""
        return self._sample(size, index, planted=True)

    def _sample(self, size: int, index: np.ndarray | None, planted: bool) -> tuple[torch.Tensor, ...]:
        random = index is None
        speed = None
        if random:
            index = self.cache.draw(self.rng, size, self.source_balance)
            if self.time_warp:
                speed = np.exp(self.rng.uniform(-1, 1, size) * np.log(self.time_warp))
        rot, root = self.cache.poses(index, speed)
        if random and self.mirror:
            flip = self.rng.random(len(index)) < 0.5
            rot[flip], root[flip] = self.skeleton.mirror(rot[flip], root[flip])
        if random and self.clip_starts:
            rot, root = as_clip_starts(self.rng, rot, root)
        tracking = None
        if random and self.proportions:
            body = proportioned(self.skeleton, random_scales(self.rng, len(index)))
            tracking = calibrated_tracking(self.skeleton, body, rot, root)[:2]
        if random and self.tracking_noise:
            tracking = noisy_tracking(self.rng, *(tracking or tracked_from_pose(self.skeleton, rot, root)))
        cond, target = window_sample(self.skeleton, rot, root, self.cache.fps, tracking)
        out = (torch.from_numpy(cond.astype(np.float32)),
               torch.from_numpy(target.reshape(*target.shape[:-2], -1).astype(np.float32)))
        if planted:
            out += (torch.from_numpy(contact_labels(self.skeleton, rot, root, self.cache.fps).astype(np.float32)),)
        return out


def motion_statistics(cache: WindowCache, skeleton: Skeleton, windows: int = 16384) -> tuple[list, list]:
    """Per-channel mean and standard deviation of the target motion over random training windows
    as recorded, never mirrored (a fixed draw, so that every run of a cache gets the same
    standardisation)."""
    batches = Batches(cache, skeleton, seed=2024)
    targets = torch.cat([batches.sample(1024)[1].flatten(0, 1) for _ in range(max(1, windows // 1024))])
    std = targets.std(dim=0).clamp_min(MIN_STD)
    return targets.mean(dim=0).tolist(), std.tolist()


def _same_statistics(stats: dict, meta: dict) -> bool:
    """Whether the data is the one a checkpoint was standardised with: to within what packing the cache
    for a GPU machine moves them (scripts/gpu_data.py: means 3e-5, deviations 0.07 %)."""
    return all(k in meta and np.allclose(stats[k], meta[k], rtol=2e-3, atol=1e-4) for k in stats)


def _state_tensors(prefix: str, state: dict) -> dict[str, torch.Tensor]:
    return {f"{prefix}.{k}": v.detach().contiguous().clone() for k, v in state.items()}


def _optimizer_tensors(opt: torch.optim.Optimizer) -> dict[str, torch.Tensor]:
    out = {}
    for i, state in opt.state_dict()["state"].items():
        for k, v in state.items():
            out[f"optim.{i}.{k}"] = v if torch.is_tensor(v) else torch.tensor(v)
    return out


def optimizer_path(checkpoint: Path) -> Path:
    """The optimizer's state lives beside the weights, so that the weights alone can be committed."""
    return checkpoint.with_name("optimizer.safetensors")


def _write(path: Path, tensors: dict, meta: dict) -> None:
    tmp = path.with_suffix(".tmp")
    save_file(tensors, str(tmp), metadata={"meta": json.dumps(meta)})
    os.replace(tmp, path)  # never leave a half-written checkpoint behind


def save_checkpoint(path: Path, model, ema, opt, meta: dict) -> None:
    path = Path(path)
    _write(path, {**_state_tensors("model", model.state_dict()), **_state_tensors("ema", ema.state_dict())}, meta)
    _write(optimizer_path(path), _optimizer_tensors(opt), {"step": meta.get("step", 0)})


def save_untrained(path: Path, kind: str, config: ModelConfig, fps: float = 30.0) -> torch.nn.Module:
    """A checkpoint of a freshly initialised model (for speed measurements and tests)."""
    model = build_model(kind, config)
    meta = {"kind": kind, "model": config.to_dict(), "parameters": parameter_count(model), "step": 0,
            "hours": 0.0, "fps": fps, "window": config.window}
    save_checkpoint(Path(path), model, model, torch.optim.AdamW(model.parameters()), meta)
    return model


def slim_checkpoint(path: str | Path, out: str | Path, float16: bool = False) -> Path:
    """The checkpoint with its EMA weights alone (half the size, for committing): what export and
    evaluate read, and what a resume starts both the weights and their average from. `float16`: those
    weights halved again (to travel to and from a GPU machine, 16 MiB a file); they load as float32."""
    tensors, meta = read_checkpoint(path)
    ema = {k: v.half() if float16 and v.is_floating_point() else v for k, v in tensors.items() if k.startswith("ema.")}
    _write(Path(out), ema, {**meta, "slim": True})
    return Path(out)


def read_checkpoint(path: str | Path) -> tuple[dict[str, torch.Tensor], dict]:
    from safetensors import safe_open
    if not Path(path).is_file():  # safetensors' own error for a folder is "No such device (os error 19)"
        hint = f" (the run's weights: {Path(path) / 'checkpoint.safetensors'})" if Path(path).is_dir() else ""
        raise FileNotFoundError(f"{path}: not a checkpoint file{hint}")
    with safe_open(str(path), framework="pt") as f:
        meta = json.loads(f.metadata()["meta"])
    return load_file(str(path)), meta


def load_weights(path: str | Path, use_ema: bool = True) -> tuple[torch.nn.Module, dict]:
    """The model of a checkpoint (its EMA weights by default) and the checkpoint's metadata."""
    tensors, meta = read_checkpoint(path)
    model = build_model(meta["kind"], ModelConfig(**meta["model"]))
    prefix = "ema." if use_ema else "model."
    model.load_state_dict({k[len(prefix):]: v for k, v in tensors.items() if k.startswith(prefix)})
    return model.eval(), meta


def start_from_regression(model: BoDiffusionDiT, path: str | Path, diffusion: GaussianDiffusion) -> None:
    """Load a regression checkpoint's EMA weights (the same backbone) into a fresh x̂0-model so that
    it starts as that regression: the x_t input columns, never trained there (its input was zero),
    are zeroed, and the output's x̂0 rows take the standardisation the diffusion runs in (an
    edm-model's F rows alike: its x̂0 is F where x_t is noise, and x_t itself near t = 0)."""
    regression, meta = load_weights(path)
    if meta["kind"] != "regression" or ModelConfig(**meta["model"]) != model.config:
        raise ValueError(f"{path} is a {meta['kind']} {meta['model']}, not a regression of this model")
    if not diffusion.predicts_x0:
        raise ValueError("only an x̂0-model (x0 or edm) starts as a regression (an ε-model predicts the noise)")
    model.load_state_dict(regression.state_dict())
    with torch.no_grad():
        model.input_proj.weight[:, :POSE_DIM] = 0
        rows = torch.arange(POSE_DIM)
        rows = rows // 6 * OUT_CHANNELS + rows % 6  # each pose channel's row in the 12-per-joint output
        linear = model.final_layer.linear
        mean, std = diffusion.data_mean, diffusion.data_std
        linear.weight[rows] /= std[:, None]
        linear.bias[rows] = (linear.bias[rows] - mean) / std


def _trained_as(meta: dict, kind: str, prediction: str) -> bool:
    """Whether a checkpoint's metadata is a model of this kind (a diffusion model's: predicting this)."""
    return meta["kind"] == kind and (kind != "diffusion" or meta.get("prediction", "epsilon") == prediction)


def deepened_from(model: BoDiffusionDiT, path: str | Path, kind: str, prediction: str) -> tuple[int, float]:
    """Load a shallower checkpoint's EMA weights into `model` (its first blocks and everything around
    them); the blocks it lacks keep their adaLN-Zero start (zero gates: the identity), so that `model`
    starts as that checkpoint's model. → its (step, hours), which the run continues."""
    shallow, meta = load_weights(path)
    if not _trained_as(meta, kind, prediction):
        raise ValueError(f"{path} is a {meta['kind']} predicting {meta.get('prediction', '-')}, not this config's model")
    if replace(shallow.config, depth=model.config.depth) != model.config or shallow.config.depth >= model.config.depth:
        raise ValueError(f"{path} is {shallow.config}: deepen_from takes a model like {model.config} with fewer blocks")
    model.load_state_dict(shallow.state_dict(), strict=False)  # the same keys but the new blocks': see the config check
    return meta["step"], meta["hours"]


def _restore_optimizer(opt: torch.optim.Optimizer, tensors: dict[str, torch.Tensor]) -> None:
    state = opt.state_dict()
    for key, value in tensors.items():
        if key.startswith("optim."):
            _, i, name = key.split(".", 2)
            state["state"].setdefault(int(i), {})[name] = value
    opt.load_state_dict(state)


def _plot(log_path: Path, png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [json.loads(line) for line in log_path.read_text().splitlines() if line.strip()]
    train = [r for r in rows if "loss" in r]
    val = [r for r in rows if "val_loss" in r]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([r["step"] for r in train], [r["loss"] for r in train], label="train loss", lw=1)
    if val:
        ax.plot([r["step"] for r in val], [r["val_loss"] for r in val], "o-", label="validation loss", ms=3)
    ax.set_yscale("log")
    ax.set_xlabel("step")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=90)
    plt.close(fig)


def train(config: TrainConfig) -> Path:
    if config.init and config.deepen_from:
        raise ValueError("a run starts from a regression (init) or from a shallower model (deepen_from), not both")
    distributed = "WORLD_SIZE" in os.environ and int(os.environ["WORLD_SIZE"]) > 1
    if distributed:
        dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
    rank = dist.get_rank() if distributed else 0
    world = dist.get_world_size() if distributed else 1
    device = torch.device(f"cuda:{int(os.environ.get('LOCAL_RANK', 0))}" if torch.cuda.is_available() else "cpu")
    if config.threads:
        torch.set_num_threads(config.threads)
    torch.manual_seed(config.seed + rank)
    out = Path(config.out)
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path = out / "checkpoint.safetensors"
    log_path = out / "log.jsonl"

    model_cfg = config.model_config()
    model = build_model(config.kind, model_cfg, config.dropout).to(device)
    ema = copy.deepcopy(model).requires_grad_(False).eval()  # (validated without dropout)
    opt = torch.optim.AdamW(model.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    step, hours_done, resumed = 0, 0.0, {}
    if ckpt_path.exists():
        tensors, meta = read_checkpoint(ckpt_path)
        if optimizer_path(ckpt_path).exists():  # absent: resume with fresh optimizer moments
            tensors.update(load_file(str(optimizer_path(ckpt_path))))
        if not _trained_as(meta, config.kind, config.prediction) or meta["model"] != model_cfg.to_dict():
            raise ValueError(f"{ckpt_path} is a {meta['kind']} {meta['model']} predicting "
                             f"{meta.get('prediction', 'epsilon')}, not this config's model")
        ema.load_state_dict({k[4:]: v for k, v in tensors.items() if k.startswith("ema.")})
        # A slimmed checkpoint (`slim_checkpoint`) has no raw weights: they go on from the EMA.
        model.load_state_dict({k[6:]: v for k, v in tensors.items() if k.startswith("model.")} or ema.state_dict())
        _restore_optimizer(opt, tensors)
        step, hours_done, resumed = meta["step"], meta["hours"], meta
        if rank == 0:
            print(f"resumed from {ckpt_path} at step {step} ({hours_done:.2f} h trained)")
    if config.deepen_from and not resumed:  # before the batches, seeded by the step as a resumed run's
        step, hours_done = deepened_from(model, config.deepen_from, config.kind, config.prediction)
        ema.load_state_dict(model.state_dict())
        if rank == 0:
            print(f"started from {config.deepen_from} ({step} steps, {hours_done:.2f} h), "
                  f"{model_cfg.depth} blocks where it has fewer")
    net = torch.nn.parallel.DistributedDataParallel(model) if distributed else model

    skeleton = Skeleton.load()
    train_cache, val_cache = (WindowCache(Path(config.cache) / f"{split}.npz", skeleton) for split in ("train", "val"))
    fit_cache, val_cache = fitting_splits(train_cache, val_cache, config.final_fit, config.fit_performers)
    batches = Batches(fit_cache, skeleton,
                      config.seed + 1000 * rank + step, config.mirror, config.time_warp, config.proportions,
                      config.source_balance, config.tracking_noise, config.clip_starts)
    val_index = np.random.default_rng(12345).integers(0, len(val_cache), 512)

    def batch_of(source: Batches, size: int, index: np.ndarray | None = None) -> list:
        """Condition, target and planted labels on the device; the labels (forward kinematics of every
        window) only where the foot loss reads them, else None."""
        if config.foot_weight:
            return [b.to(device) for b in source.sample_planted(size, index)]
        return [b.to(device) for b in source.sample(size, index)] + [None]
    val_batch = batch_of(Batches(val_cache, skeleton, 0), 0, val_index)
    stats = {}
    if config.kind == "diffusion":
        # Recomputed at every start (a fixed draw): different from the checkpoint's, the cache changed.
        stats = dict(zip(("data_mean", "data_std"), motion_statistics(train_cache, skeleton)))
        if resumed and not _same_statistics(stats, resumed):
            ema.load_state_dict(model.state_dict())  # an average over the old data space is no use
            if rank == 0:
                print(f"{config.cache} is not the data {ckpt_path} was standardised with: new statistics, EMA restarted")
    diffusion = GaussianDiffusion.of({**stats, "prediction": config.prediction}, vlb_weight=config.vlb_weight)
    if config.init and not resumed:
        start_from_regression(model, config.init, diffusion)
        ema.load_state_dict(model.state_dict())
        if rank == 0:
            print(f"started from the regression {config.init}")
    pose_losses = PoseLosses(skeleton, batches.cache.fps)
    x0_model = config.kind == "diffusion" and diffusion.predicts_x0
    if config.snr_gamma is not None and not x0_model:
        raise ValueError("snr_gamma weights an x̂0 loss (prediction: x0 or edm)")
    if config.unroll_steps and not x0_model:
        raise ValueError("unrolled training is for x̂0-models (prediction: x0 or edm)")
    geometric = config.position_weight or config.velocity_weight or config.foot_weight
    if geometric and config.kind == "diffusion" and not x0_model:
        raise ValueError("position, velocity and foot losses are for x̂0-models (prediction: x0 or edm) and the regression")

    def with_pose_losses(losses, motion, target, cond, planted):
        """`losses` plus the weighted geometric losses of the predicted motion (when configured)."""
        if config.position_weight or config.velocity_weight:
            geo = pose_losses(motion, target)
            losses.update(geo)
            losses["loss"] = losses["loss"] + config.position_weight * geo["pos"] + config.velocity_weight * geo["vel"]
        if config.foot_weight:
            losses["foot"] = pose_losses.planted_foot_speed(motion, cond, planted)
            losses["loss"] = losses["loss"] + config.foot_weight * losses["foot"]
        return losses

    def diffusion_losses(module, cond, target, planted, t=None, unroll=None):
        losses = diffusion.training_losses(module, target, cond, t, unroll)
        t = losses.pop("t")
        if planted is not None:
            planted = planted * (t >= config.foot_from_t).reshape(-1, 1, 1)
        losses = with_pose_losses(losses, losses.pop("x0"), target, cond, planted)
        if config.snr_gamma is not None:
            losses["loss"] = losses["loss"] * diffusion.x0_loss_weight(t, config.snr_gamma)
        return losses

    def loss_of(module, cond, target, planted, generator_seed=None):
        if config.kind == "regression":
            motion = module(cond)
            return with_pose_losses({"loss": regression_loss(motion, target)}, motion, target, cond, planted)
        if generator_seed is None:
            if not config.unroll_steps:
                return diffusion_losses(module, cond, target, planted)
            half = cond.shape[0] // 2  # one half at uniform t, the other as the few-step sampler feeds it
            first, second = (None, None) if planted is None else (planted[:half], planted[half:])
            parts = diffusion_losses(module, cond[:half], target[:half], first), \
                diffusion_losses(module, cond[half:], target[half:], second, unroll=config.unroll_steps)
            return {k: torch.cat([parts[0][k], parts[1][k]]) for k in parts[0]}
        saved = torch.get_rng_state()  # the same t and noise at every validation, training RNG untouched
        torch.manual_seed(generator_seed)
        t = torch.randint(0, diffusion.num_timesteps, (cond.shape[0],))
        losses = diffusion_losses(module, cond, target, planted, t.to(device))
        torch.set_rng_state(saved)
        return losses

    meta = {"kind": config.kind, "model": model_cfg.to_dict(), "train": asdict(config),
            "parameters": parameter_count(model), "fps": batches.cache.fps, "window": batches.cache.window, **stats}
    if config.kind == "diffusion":
        meta["prediction"] = config.prediction
    start = time.time()
    stop_hours = config.max_hours if config.max_hours is not None else float("inf")
    stop_hours = min(stop_hours, hours_done + config.run_minutes / 60) if config.run_minutes is not None else stop_hours
    bar = tqdm(total=config.max_steps, initial=step, disable=rank != 0, desc=f"train {config.kind}", unit="step")
    log = log_path.open("a") if rank == 0 else None
    while step < config.max_steps and hours_done + (time.time() - start) / 3600 < stop_hours:
        losses = loss_of(net, *batch_of(batches, config.batch_size // world))
        loss = losses["loss"].mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        for group in opt.param_groups:
            group["lr"] = scheduled_lr(config, step)
        opt.step()
        with torch.no_grad():
            for p_ema, p in zip(ema.parameters(), model.parameters()):
                p_ema.lerp_(p, 1 - config.ema_decay)
        step += 1
        bar.update(1)
        hours = hours_done + (time.time() - start) / 3600
        if rank == 0 and step % config.log_every == 0:
            row = {"step": step, "hours": round(hours, 4), **{k: float(v.detach().mean()) for k, v in losses.items()}}
            log.write(json.dumps(row) + "\n")
            log.flush()
            bar.set_postfix(loss=f"{row['loss']:.4f}")
        if rank == 0 and step % config.val_every == 0:
            with torch.no_grad():
                val = loss_of(ema, *val_batch, generator_seed=0)
            log.write(json.dumps({"step": step, "hours": round(hours, 4), "val_loss": float(val["loss"].mean())}) + "\n")
            log.flush()
        if rank == 0 and step % config.checkpoint_every == 0:
            save_checkpoint(ckpt_path, model, ema, opt, {**meta, "step": step, "hours": hours})
            _plot(log_path, out / "loss.png")
    if rank == 0:
        hours = hours_done + (time.time() - start) / 3600
        save_checkpoint(ckpt_path, model, ema, opt, {**meta, "step": step, "hours": hours})
        _plot(log_path, out / "loss.png")
        log.close()
        print(f"stopped at step {step} after {hours:.2f} h; checkpoint {ckpt_path}")
    bar.close()
    if distributed:
        dist.destroy_process_group()
    return ckpt_path
