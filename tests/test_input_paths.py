"""Files, folders and scripts as a careless user gives them (issue 14): output paths checked
before the computation and the written path printed, ``--help`` and ``--version`` on the
scripts, ``train`` refusing an existing run folder, a corrupt policy file named."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from rotor_files import SMALL_TOML

import dualrotor_gym
from dualrotor_gym.cli import main
from dualrotor_gym.cli._common import FIGURE_SUFFIXES, output_path
from dualrotor_gym.errors import ParameterError

ROOT = Path(__file__).resolve().parents[1]


def test_output_path_rules(tmp_path: Path) -> None:
    assert output_path("--out", None, (".npz",)) is None
    assert output_path("--out", str(tmp_path / "a" / "b" / "r"), (".npz",)) == \
        tmp_path / "a" / "b" / "r.npz"
    assert (tmp_path / "a" / "b").is_dir()  # parents created
    assert output_path("--out", str(tmp_path / "c.PNG"), FIGURE_SUFFIXES) == tmp_path / "c.PNG"
    assert output_path("--out", str(tmp_path / "figs")) == tmp_path / "figs"
    assert (tmp_path / "figs").is_dir()
    (tmp_path / "f").write_text("x")
    with pytest.raises(ParameterError, match=r"--save: .*f exists and is not a folder"):
        output_path("--save", str(tmp_path / "f" / "x.npz"), (".npz",))
    with pytest.raises(ParameterError, match=r"--out must end in \.npz"):
        output_path("--out", str(tmp_path / "r.png"), (".npz",))


def test_campbell_prints_the_file_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                          ) -> None:
    spec = tmp_path / "small.toml"
    spec.write_text(SMALL_TOML)
    out = tmp_path / "new" / "cnoext"
    assert main(["campbell", str(spec), "--out", str(out), "--n-speeds", "3",
                 "--n-modes", "4"]) == 0
    written = out.with_name("cnoext.png")
    assert f"wrote {written}" in capsys.readouterr().out
    assert written.read_bytes()[:4] == b"\x89PNG"


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"dualrotor-gym {dualrotor_gym.__version__}"


@pytest.mark.parametrize("cmd", [[sys.executable, "-m", "agents.velocity", "--help"],
                                 [sys.executable, "experiments/paper/run_all.py", "--help"]])
def test_scripts_have_help(cmd: list[str]) -> None:
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage:")


def test_train_refuses_an_existing_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    pytest.importorskip("stable_baselines3")
    run = tmp_path / "run"
    (run / "checkpoints" / "step_10").mkdir(parents=True)
    (run / "config.json").write_text("{}")
    (run / "notes.txt").write_text("mine")
    assert main(["train", "--out", str(run), "--total-steps", "1"]) == 2
    err = capsys.readouterr().err
    assert "error:" in err and "--out" in err and "--force" in err
    assert (run / "config.json").exists() and (run / "checkpoints").is_dir()
    # --force clears the previous run's files (not the user's) before the new run
    from agents.train_ppo import _new_run_folder

    _new_run_folder(run, force=True)
    assert sorted(p.name for p in run.iterdir()) == ["notes.txt"]


def test_train_names_a_bad_env_kwarg(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                     ) -> None:
    pytest.importorskip("stable_baselines3")
    assert main(["train", "--out", str(tmp_path / "r"), "--env-kwargs", '{"bogus": 1}']) == 2
    err = capsys.readouterr().err
    assert "--env-kwargs" in err and "bogus" in err and "Traceback" not in err
    assert main(["train", "--out", str(tmp_path / "r"), "--env-kwargs", '{"dt": 1e-12}']) == 2
    assert "dt" in capsys.readouterr().err


def test_corrupt_policy_file_is_named(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from agents.ppo import SHIPPED_POLICIES, PPOAgent

    d = tmp_path / "policy"
    shutil.copytree(SHIPPED_POLICIES["DualRotorSeal-v0"], d)
    (d / "vecnormalize.pkl").write_bytes(b"\x80\x04garbage")
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl"):
        PPOAgent.load(d)
    (d / "vecnormalize.pkl").write_bytes(b"")
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl"):
        PPOAgent.load(d)
    (d / "config.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"config\.json"):
        PPOAgent.load(d)
