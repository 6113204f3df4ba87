"""Behaviour-cloning warm start of a PPO policy from a baseline (``init_from``'s source).

``python -m agents.ppo_pretrain --teacher ramp --env DualRotorSealSpeed-v2 --out DIR
[PPO flags as for train]`` (or :func:`pretrain`) builds the PPO model a run with those flags
would start from, rolls the ``teacher`` (any :func:`agents.make_agent` name) out on the
run's own training env (the native vector env, ``n_envs`` rotors), and fits

- the actor's mean action to the teacher's action (mean squared error, in policy units:
  the teacher's env action divided by ``action_scale``, clipped to [-1, 1]), and
- the critic to the discounted return of the teacher's rewards to the episode's end (a
  time-limit truncation counts as an end, so the targets of an episode's last ~1 / (1 -
  gamma) steps are short: a rough start the run's ``critic_warmup`` can correct), scaled
  as the run's ``VecNormalize`` scales them (the rewards divided by the standard
  deviation of the running discounted return, SB3's rule, estimated on the same
  rollouts);

then writes a policy directory (``model.zip``, ``vecnormalize.pkl``, ``config.json``
with a ``"pretrain"`` entry) that ``dualrotor-gym train --init-from DIR`` starts from (same
flags), or that :func:`agents.make_agent` evaluates as ``ppo:DIR``.

The rollouts execute the teacher's action plus a piecewise-constant Gaussian offset
(``noise`` in policy units, redrawn every ``noise_hold`` steps per rotor, clipped to the
action range), so that the data holds states off the teacher's own path labelled with the
teacher's corrections (the "DART" idea, Laskey et al. 2017); the labels are always the
teacher's noise-free action. Needs ``norm_obs=False`` (as ``init_from`` does).

Why it exists: on the speed task a PPO run from a random initialisation never found the
run-up (docs/speed_v1.md); starting from a baseline makes the question "does PPO improve
on it" instead of "does it find it".
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from numpy.typing import NDArray
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv
from tqdm import tqdm

from agents import make_agent
from agents.ppo_callbacks import save_policy
from agents.ppo_config import PPOConfig
from agents.train_ppo import _model, _space_json, check_env_kwargs, make_venv

__all__ = ["Rollouts", "collect", "discounted_returns", "fit", "main", "pretrain"]


@dataclasses.dataclass(frozen=True)
class Rollouts:
    """Teacher rollouts: ``obs`` (n, d), ``labels`` (n, a) in policy units and the critic's
    ``returns`` (n,), scaled; ``reward_scale`` the divisor of the raw rewards;
    ``teacher_reward`` the mean raw reward per step of the rollouts."""

    obs: NDArray[np.float32]
    labels: NDArray[np.float32]
    returns: NDArray[np.float32]
    reward_scale: float
    teacher_reward: float


def discounted_returns(rewards: NDArray[np.float64], dones: NDArray[np.bool_], gamma: float
                       ) -> NDArray[np.float64]:
    """Per step the discounted sum of the rewards to the episode's end (``rewards``,
    ``dones``: (T, n_envs); an episode's last step has ``dones`` True; after the last
    step of the data nothing is added)."""
    out = np.zeros_like(rewards)
    acc = np.zeros(rewards.shape[1])
    for t in range(rewards.shape[0] - 1, -1, -1):
        acc = rewards[t] + gamma * acc * (~dones[t])
        out[t] = acc
    return out


def return_scale(rewards: NDArray[np.float64], dones: NDArray[np.bool_], gamma: float) -> float:
    """SB3 ``VecNormalize``'s reward divisor on these rewards: the standard deviation of
    the running discounted return ``R_t = gamma R_{t-1} + r_t`` (reset after a done),
    over all steps and envs (SB3's ``sqrt(var + 1e-8)``)."""
    run = np.zeros(rewards.shape[1])
    seq = np.empty_like(rewards)
    for t in range(rewards.shape[0]):
        run = gamma * run + rewards[t]
        seq[t] = run
        run = run * (~dones[t])
    return float(np.sqrt(seq.var() + 1e-8))


def horizon(env_id: str) -> int:
    """The registration's ``max_episode_steps`` of ``env_id`` (ValueError if it has none)."""
    steps = gym.spec(env_id).max_episode_steps
    if not steps:
        raise ValueError(f"{env_id} has no max_episode_steps: pass pretrain(..., steps=N)")
    return int(steps)


def collect(cfg: PPOConfig, teacher: str, steps: int, noise: float, noise_hold: int,
            seed: int, progress: bool = True, venv: VecEnv | None = None) -> Rollouts:
    """Roll ``teacher`` out for ``steps`` steps of each rotor of the run's vector env
    (module notes; ``venv``: that env, as :func:`agents.train_ppo.make_venv` builds it,
    left open; default: a new one, closed after); ``seed`` seeds the offsets, ``cfg.seed``
    the envs."""
    own = venv is None
    if venv is None:
        venv = make_venv(cfg)
    probe = gym.make(cfg.env_id, **cfg.env_kwargs)
    agent = make_agent(teacher, probe)
    rng = np.random.default_rng(seed)
    venv.seed(cfg.seed)
    obs = venv.reset()
    n = cfg.n_envs
    O, A, R, D = [], [], [], []
    state, start = None, np.ones(n, dtype=bool)
    offset = np.zeros((n, int(np.prod(venv.action_space.shape or (1,)))))
    for t in tqdm(range(steps), desc=f"{teacher} rollouts", disable=not progress):
        act, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        label = np.clip(np.asarray(act, dtype=np.float64) / cfg.action_scale, -1.0, 1.0)
        if t % noise_hold == 0:
            offset = noise * rng.standard_normal(offset.shape)
        run = np.clip(label + offset, -1.0, 1.0).astype(np.float32)
        O.append(np.asarray(obs, dtype=np.float32))
        A.append(label.astype(np.float32))
        obs, rew, done, _ = venv.step(run)
        R.append(np.asarray(rew, dtype=np.float64))
        D.append(np.asarray(done, dtype=bool))
        start = D[-1]
    if own:
        venv.close()
    probe.close()
    rewards, dones = np.array(R), np.array(D)
    scale = return_scale(rewards, dones, cfg.gamma)
    rets = discounted_returns(rewards / scale, dones, cfg.gamma)
    return Rollouts(np.concatenate(O), np.concatenate(A),
                    rets.reshape(-1).astype(np.float32), scale,
                    float(rewards.mean()))


def _forward(model: PPO, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The policy's mean action and value (differentiable)."""
    pol = model.policy
    feats = pol.extract_features(obs)
    if pol.share_features_extractor:
        latent_pi, latent_vf = pol.mlp_extractor(feats)
    else:
        latent_pi = pol.mlp_extractor.forward_actor(feats[0])
        latent_vf = pol.mlp_extractor.forward_critic(feats[1])
    return pol.action_net(latent_pi), pol.value_net(latent_vf).squeeze(-1)


def fit(model: PPO, data: Rollouts, epochs: int, lr: float, batch: int, seed: int,
        progress: bool = True) -> dict[str, float]:
    """Fit the actor's mean to the labels and the critic to the returns (Adam, minibatches);
    the final full-data losses: ``actor_mse`` (policy units^2) and ``critic_mse``."""
    gen = torch.Generator().manual_seed(seed)
    obs = torch.as_tensor(data.obs)
    lab = torch.as_tensor(data.labels)
    ret = torch.as_tensor(data.returns)
    params = [p for name, p in model.policy.named_parameters() if name != "log_std"]
    opt = torch.optim.Adam(params, lr=lr)
    n = obs.shape[0]
    for _ in tqdm(range(epochs), desc="fit", disable=not progress):
        for idx in torch.randperm(n, generator=gen).split(batch):
            mean, value = _forward(model, obs[idx])
            loss = ((mean - lab[idx]) ** 2).mean() + ((value - ret[idx]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        mean, value = _forward(model, obs)
        return {"actor_mse": float(((mean - lab) ** 2).mean()),
                "critic_mse": float(((value - ret) ** 2).mean()),
                "critic_target_var": float(ret.var())}


def pretrain(cfg: PPOConfig, teacher: str, out: str | Path, *, episodes: int = 1,
             steps: int | None = None, noise: float = 0.3, noise_hold: int = 256,
             epochs: int = 30, lr: float = 1e-3, batch: int = 1024, progress: bool = True
             ) -> dict[str, Any]:
    """Write a behaviour-cloned policy directory for ``cfg`` into ``out`` (module notes).

    Parameters
    ----------
    cfg : PPOConfig
        The run's config (``norm_obs`` must be False).
    teacher : str
        An :func:`agents.make_agent` name (e.g. ``"ramp"``, ``"planner"``).
    out : path
        The policy directory to write.
    episodes : int
        Teacher episodes per rotor of the vector env (>= 1), of the registration's length.
    steps : int, optional
        Rollout steps per rotor instead (>= 1; e.g. shorter than an episode).
    noise : float
        Std of the executed action's offset from the teacher's, policy units (>= 0).
    noise_hold : int
        Steps between new offsets (>= 1).
    epochs, lr, batch : int, float, int
        Adam epochs over the data, step size and minibatch size.

    Returns
    -------
    dict
        The ``"pretrain"`` entry written into ``config.json``.
    """
    if cfg.norm_obs:
        raise ValueError("pretrain needs norm_obs=False (as init_from does)")
    n_steps = episodes * horizon(cfg.env_id) if steps is None else steps
    for name, val, lo in (("episodes", episodes, 1), ("steps", n_steps, 1),
                          ("noise_hold", noise_hold, 1),
                          ("epochs", epochs, 1), ("batch", batch, 1)):
        if isinstance(val, bool) or not isinstance(val, int) or val < lo:
            raise ValueError(f"{name} must be an integer >= {lo}, got {val!r}")
    if not (np.isfinite(noise) and noise >= 0):
        raise ValueError(f"noise must be finite and >= 0, got {noise!r}")
    if not (np.isfinite(lr) and lr > 0):
        raise ValueError(f"lr must be finite and > 0, got {lr!r}")
    torch.manual_seed(cfg.seed)
    torch.set_num_threads(cfg.torch_threads)
    model, env = _model(cfg, make_venv(cfg), None, None, 0)
    # the rollouts on the model's own env below its VecNormalize (no torch drawn in them)
    data = collect(cfg, teacher, n_steps, noise, noise_hold, cfg.seed, progress, env.venv)
    losses = fit(model, data, epochs, lr, batch, cfg.seed, progress)
    info = {"teacher": teacher, "steps_per_env": n_steps, "noise": noise,
            "noise_hold": noise_hold, "epochs": epochs, "lr": lr, "batch": batch,
            "samples": int(data.obs.shape[0]), "reward_scale": data.reward_scale,
            "teacher_reward_per_step": data.teacher_reward, **losses}
    meta = {**cfg.to_json(), "observation_space": _space_json(env.observation_space),
            "action_space": _space_json(env.action_space), "pretrain": info}
    save_policy(model, Path(out), meta)
    env.close()
    return info


def main(argv: list[str] | None = None) -> int:
    """CLI: ``python -m agents.ppo_pretrain --teacher NAME --out DIR [train's flags]``."""
    from agents.train_ppo import _parser

    p = _parser()
    p.prog = "python -m agents.ppo_pretrain"
    p.add_argument("--teacher", required=True, help="agents.make_agent name, e.g. ramp")
    p.add_argument("--episodes", type=int, default=1, help="episodes per env (default 1)")
    p.add_argument("--noise", type=float, default=0.3, help="offset std (default 0.3)")
    p.add_argument("--noise-hold", type=int, default=256, help="steps per offset (256)")
    p.add_argument("--epochs", type=int, default=30, help="fit epochs (default 30)")
    p.add_argument("--fit-lr", type=float, default=1e-3, help="fit step (default 1e-3)")
    args = p.parse_args(argv)
    names = {f.name for f in dataclasses.fields(PPOConfig)} - {"env_id", "env_kwargs"}
    kw = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    if args.out is None:
        print("error: give --out DIR", file=sys.stderr)
        return 2
    try:
        if args.env_kwargs is not None:
            kw["env_kwargs"] = json.loads(args.env_kwargs)
        cfg = PPOConfig.tuned(args.env, **kw)
        check_env_kwargs(cfg.env_id, cfg.env_kwargs)
        info = pretrain(cfg, args.teacher, args.out, episodes=args.episodes, noise=args.noise,
                        noise_hold=args.noise_hold, epochs=args.epochs, lr=args.fit_lr,
                        progress=not args.no_progress)
    except (ValueError, RuntimeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(info))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
