"""What a PPO training run writes as it goes: policy directories (:func:`save_policy`,
read by :meth:`agents.ppo.PPOAgent.load`), checkpoints every N env steps and the latest one
(:func:`latest_checkpoint`), the per-rollout training log and a progress bar (SB3 callbacks
of :func:`agents.train_ppo.train`)."""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from agents.ppo import CONFIG_FILE, MODEL_FILE, VECNORM_FILE

CHECKPOINT_DIR = "checkpoints"
LOG_FILE = "train_log.csv"


def save_policy(model: PPO, out: Path, config: dict[str, Any]) -> None:
    """Write a policy directory: ``model.zip``, ``vecnormalize.pkl``, ``config.json``
    (``config``, e.g. :meth:`PPOConfig.to_json` plus the spaces) and ``state.json`` (the
    env-step count) into ``out``; :meth:`agents.ppo.PPOAgent.load` reads it."""
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / MODEL_FILE)
    vn = model.get_env()
    if not isinstance(vn, VecNormalize):
        raise TypeError("the model's env must be a VecNormalize")
    vn.save(str(out / VECNORM_FILE))
    (out / CONFIG_FILE).write_text(json.dumps(config, indent=2) + "\n")
    (out / "state.json").write_text(json.dumps({"num_timesteps": int(model.num_timesteps)})
                                    + "\n")


def latest_checkpoint(run_dir: str | Path) -> Path | None:
    """The checkpoint of ``run_dir`` with the most env steps (None: none saved)."""
    root = Path(run_dir) / CHECKPOINT_DIR
    if not root.is_dir():
        return None
    found = []
    for d in root.iterdir():
        state = d / "state.json"
        if state.is_file() and (d / MODEL_FILE).is_file() and (d / VECNORM_FILE).is_file():
            found.append((int(json.loads(state.read_text())["num_timesteps"]), d))
    return max(found)[1] if found else None


class Checkpoints(BaseCallback):
    """Save a checkpoint (a policy directory) every ``every`` env steps into
    ``root/step_<N>``."""

    def __init__(self, root: Path, every: int, config: dict[str, Any]) -> None:
        super().__init__()
        self.root, self.every, self.config = root, every, config
        self._next = 0

    def _on_training_start(self) -> None:
        self._next = (self.num_timesteps // self.every + 1) * self.every

    def _save_if_due(self) -> None:
        if self.num_timesteps >= self._next:
            save_policy(cast(PPO, self.model), self.root / f"step_{self.num_timesteps:010d}",
                        self.config)
            self._next = (self.num_timesteps // self.every + 1) * self.every

    # checked between rollouts (after the update of the last one) and at the end, so that
    # a checkpoint is the model trained on all the steps it counts
    def _on_rollout_start(self) -> None:
        self._save_if_due()

    def _on_training_end(self) -> None:
        self._save_if_due()

    def _on_step(self) -> bool:
        return True


class ProgressBar(BaseCallback):
    """A tqdm progress bar over env steps (SB3's own bar needs ``rich``)."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self._bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm import tqdm
        self._bar = tqdm(total=self.total, initial=self.num_timesteps, unit="step",
                         unit_scale=True, smoothing=0.1)

    def _on_step(self) -> bool:
        self._bar.update(self.num_timesteps - self._bar.n)
        return True

    def _on_training_end(self) -> None:
        self._bar.close()


class CriticWarmup(BaseCallback):
    """Freeze the actor (its layers and the exploration ``log_std``) for the first
    ``steps`` env steps of a run, so that only the critic learns from those rollouts.

    For a warm start (``init_from``, e.g. a behaviour-cloned policy): the source's critic
    was fitted under other reward statistics (``VecNormalize``'s start afresh), and PPO's
    first updates with a wrong critic move a good actor away from where it started. The
    rollouts are still played by the (frozen) actor with its exploration noise."""

    def __init__(self, steps: int) -> None:
        super().__init__()
        self.steps = int(steps)

    def _actor_params(self) -> list[Any]:
        pol: Any = self.model.policy
        out = [*pol.action_net.parameters(), *pol.mlp_extractor.policy_net.parameters()]
        if isinstance(getattr(pol, "log_std", None), torch.nn.Parameter):
            out.append(pol.log_std)
        return out

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:  # runs before the update of this rollout
        frozen = self.num_timesteps <= self.steps
        for p in self._actor_params():
            p.requires_grad_(not frozen)
            if frozen:
                p.grad = None

    def _on_training_end(self) -> None:
        for p in self._actor_params():
            p.requires_grad_(True)


class RolloutLog(BaseCallback):
    """Append one CSV row per rollout: steps, wall s, steps/s, mean return and length."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path
        self._t0 = time.perf_counter()
        self._s0 = 0

    def _on_training_start(self) -> None:
        self._t0, self._s0 = time.perf_counter(), self.num_timesteps
        if not self.path.exists():
            self.path.write_text("num_timesteps,wall_s,steps_per_s,ep_return_mean,"
                                 "ep_len_mean,n_episodes\n")

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        wall = time.perf_counter() - self._t0
        buf = list(self.model.ep_info_buffer or [])
        ret = float(np.mean([e["r"] for e in buf])) if buf else float("nan")
        length = float(np.mean([e["l"] for e in buf])) if buf else float("nan")
        with self.path.open("a", newline="") as f:
            csv.writer(f).writerow([self.num_timesteps, f"{wall:.1f}",
                                    f"{(self.num_timesteps - self._s0) / max(wall, 1e-9):.0f}",
                                    f"{ret:.4g}", f"{length:.0f}", len(buf)])
