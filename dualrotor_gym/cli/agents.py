"""The agent subcommands: ``evaluate`` and ``train``. Both import the repository's
``agents`` package lazily, inside the command: ``dualrotor_gym`` does not depend on it."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from dualrotor_gym.cli._common import (
    _nonneg_int,
    _positive_int,
    add_quiet_option,
    show_progress,
)
from dualrotor_gym.errors import ParameterError
from dualrotor_gym.parallel import add_backend_options, backend_from_args


def _env_kwargs(text: str | None) -> dict[str, Any] | None:
    """``--env-kwargs`` parsed: a JSON object, or None when not given."""
    if text is None:
        return None
    try:
        env_kwargs = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"--env-kwargs must be a JSON object: {exc}") from exc
    if not isinstance(env_kwargs, dict):
        raise ParameterError(f"--env-kwargs must be a JSON object, got {text}")
    return env_kwargs


def cmd_evaluate(args: argparse.Namespace) -> int:
    """``evaluate``: the protocol of :mod:`agents.evaluate` (imported here, lazily: this
    package does not depend on the agents)."""
    try:
        from agents.evaluate import evaluate, format_table
    except ImportError as exc:
        print("dualrotor-gym: error: evaluate needs the repository's agents package "
              f"(pip install -e . from the repository root): {exc}", file=sys.stderr)
        return 2
    env_kwargs = _env_kwargs(args.env_kwargs)
    try:
        res = evaluate(args.env, args.agent, args.episodes, seed=args.seed, split=args.split,
                       env_kwargs=env_kwargs, progress=show_progress(args),
                       max_episode_steps=args.max_episode_steps,
                       backend=backend_from_args(args))
    except ImportError as exc:
        print(f"dualrotor-gym: error: agent {args.agent!r} is not available: {exc}",
              file=sys.stderr)
        return 2
    except ValueError as exc:  # bad options, unknown agent, kwargs the env rejects
        print(f"dualrotor-gym: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(res, indent=1) if args.json else format_table(res))
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    """``train``: :func:`agents.train_ppo.main` with the remaining arguments."""
    try:
        from agents.train_ppo import main as train_main
    except ImportError as exc:
        print("dualrotor-gym: error: train needs the repository's agents package and the "
              f"rl extra (pip install -e '.[rl]'): {exc}", file=sys.stderr)
        return 2
    return train_main(list(args.args))


def add_parsers(sub: Any) -> None:
    """``evaluate`` and ``train`` on the subparsers action ``sub``."""
    e = sub.add_parser("evaluate", help="evaluate an agent with the published protocol")
    e.add_argument("--env", default="DualRotorSeal-v1",
                   help="environment id (default: %(default)s; DualRotorSeal-v0 reproduces "
                        "the v0 numbers)")
    e.add_argument("--agent", default="zero",
                   help="zero, velocity, static, lqr, lqg, ppo or ppo:PATH (default: zero; "
                        "ppo alone: the policy shipped for --env, which brings its own env "
                        "kwargs); for DualRotorSealSpeed-v1 also ramp, planner and, with "
                        "control_forces, velocity_sched, lqr_sched, lqg_sched (reported with "
                        "the run-up metrics)")
    e.add_argument("--episodes", type=_positive_int, default=20,
                   help="evaluation episodes")
    e.add_argument("--seed", type=_nonneg_int, default=0,
                   help="protocol seed: episode seeds SeedSequence(seed).generate_state(N)")
    e.add_argument("--split", choices=("train", "test"), help="parameter split of the env")
    e.add_argument("--env-kwargs", help='env arguments as a JSON object, e.g. \'{"mu": 0.4}\'')
    e.add_argument("--max-episode-steps", type=_positive_int,
                   help="time limit, steps (default: the registration's)")
    add_backend_options(e)
    e.add_argument("--json", action="store_true", help="print the JSON contract")
    add_quiet_option(e)
    e.set_defaults(func=cmd_evaluate)

    t = sub.add_parser("train", add_help=False,
                       help="train a PPO policy (agents.train_ppo; 'train --help' lists the "
                            "options and the tuned defaults)")
    # no arguments of its own: main() hands everything after "train" to agents.train_ppo
    # (an argparse.REMAINDER positional would not take a leading option such as --help)
    t.set_defaults(func=cmd_train)
