"""The command-line contract: ``modal --json`` and ``campbell`` on the default and a user file."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from rotor_files import SMALL_TOML

from dualrotor_gym.cli import main


@pytest.fixture()
def small_toml(tmp_path: Path) -> Path:
    p = tmp_path / "small.toml"
    p.write_text(SMALL_TOML)
    return p


def _check_modal_contract(doc: dict, lp: float, hp: float, n: int) -> None:
    assert doc["lp_rpm"] == pytest.approx(lp) and doc["hp_rpm"] == pytest.approx(hp)
    modes = doc["modes"]
    assert len(modes) == n
    freqs = [m["frequency_hz"] for m in modes]
    assert freqs == sorted(freqs) and freqs[0] > 0
    for m in modes:
        assert m["whirl"] in ("FW", "BW", "mixed")
        assert m["rotor"] in ("LP", "HP", "coupled")
        assert isinstance(m["damping_ratio"], float)


def test_modal_json_default(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["modal", "--lp-rpm", "10780", "--hp-rpm", "14000", "--n-modes", "8",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    _check_modal_contract(doc, 10780.0, 14000.0, 8)
    # the default model's 8th mode at the operating point is the calibrated HP 2nd FW mode
    assert doc["modes"][7]["frequency_hz"] == pytest.approx(119.5, abs=0.05)
    assert doc["modes"][7]["whirl"] == "FW" and doc["modes"][7]["rotor"] == "HP"


def test_modal_json_user_file(small_toml: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["modal", str(small_toml), "--lp-rpm", "3000", "--hp-rpm", "4000",
                 "--n-modes", "6", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    _check_modal_contract(doc, 3000.0, 4000.0, 6)
    assert {m["rotor"] for m in doc["modes"]} <= {"LP", "HP"}  # no coupling element


def test_campbell_png_and_json(small_toml: Path, tmp_path: Path,
                               capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "c.png"
    assert main(["campbell", str(small_toml), "--out", str(png), "--n-speeds", "9",
                 "--n-modes", "6", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(doc["lp_rpm"]) == 9 and len(doc["branches"]) == 6
    for cs in doc["critical_speeds"]:
        assert cs["excitation"] in ("LP", "HP")
        assert cs["frequency_hz"] > 0


def test_bad_file_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL_TOML.replace("kxx = 1e7", "kxx = -1e7", 1))
    assert main(["modal", str(bad), "--json"]) == 2
    err = capsys.readouterr().err
    assert "bearings[0].kxx must be >= 0" in err


def test_missing_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["modal", "/nonexistent/rotor.toml"]) == 2
    assert "No such file" in capsys.readouterr().err


def test_installed_entry_point_runs() -> None:
    """``python -m dualrotor_gym.cli`` works as the console script does."""
    out = subprocess.run([sys.executable, "-m", "dualrotor_gym.cli", "modal", "--n-modes", "3",
                          "--json"], capture_output=True, text=True, check=True)
    assert len(json.loads(out.stdout)["modes"]) == 3


def test_simulate_json_contract(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "run.npz"
    assert main(["simulate", "--t-end", "0.05", "--dt", "1e-4", "--k-s", "1e7", "--json",
                 "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] in ("ok", "diverged", "rub") and doc["t_end"] == pytest.approx(0.05)
    assert set(doc["supports"]) == {"1#", "2#", "3#", "4#", "5#"}
    for sup in doc["supports"].values():
        assert sup["peak_m"] >= sup["rms_m"] > 0
        assert sup["whirl"] in ("FW", "BW", "mixed")
        amps = [p["amplitude_m"] for p in sup["peaks"]]
        assert amps == sorted(amps, reverse=True)
        for p in sup["peaks"]:
            assert p["frequency_hz"] > 0 and (p["label"] is None or isinstance(p["label"], str))
    assert out.exists()


def test_simulate_reports_divergence(capsys: pytest.CaptureFixture[str]) -> None:
    """An unstable seal (k_s 5e7, mu 0.5: the fan's forward mode grows at ~10/s in the
    current, uncalibrated model) passes a 0.1 mm limit, 50x its unbalance response, and the
    run stops with a status, not NaN."""
    assert main(["simulate", "--t-end", "0.8", "--dt", "1e-4", "--k-s", "5e7", "--mu", "0.5",
                 "--divergence-limit", "1e-4", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "diverged" and "divergence_limit" in doc["message"]
    assert doc["t_stop"] < 0.8
    assert max(s["peak_m"] for s in doc["supports"].values()) <= 1e-4


def test_waterfall_json_and_png(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """A two-speed waterfall with the seal (tiny window): the JSON carries the spectra of
    both supports, the 1x lines, the statuses and the seal defaults of the rotor file."""
    png, npz = tmp_path / "w.png", tmp_path / "w.npz"
    assert main(["waterfall", "--lp-rpm-min", "8000", "--lp-rpm-max", "10780",
                 "--n-speeds", "2", "--settle", "0", "--window", "0.02", "--dt", "1e-4",
                 "--mu", "0.25", "--f-max", "600", "--json", "--out", str(png),
                 "--save", str(npz)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["lp_rpm"] == pytest.approx([8000.0, 10780.0])
    assert doc["hp_rpm"] == pytest.approx([8000.0 * 14000 / 10780, 14000.0])
    assert doc["statuses"] == ["ok", "ok"] and doc["channels"] == ["2#.x", "3#.x"]
    # options win, the rest comes from the shipped file's [seal] table
    assert doc["params"]["seal"]["mu"] == 0.25 and doc["params"]["seal"]["k_s"] == 2e7
    assert max(doc["frequency_hz"]) <= 600.0
    for c in ("2#.x", "3#.x"):
        spectra = doc["amplitudes_m"][c]
        assert len(spectra) == 2 and len(spectra[0]) == len(doc["frequency_hz"])
        assert all(a > 0 for a in doc["orders"][c]["1xLP_m"] + doc["orders"][c]["1xHP_m"])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and npz.exists()


def test_waterfall_without_seal_on_a_user_file(small_toml: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["waterfall", str(small_toml), "--k-s", "0", "--n-speeds", "1",
                 "--lp-rpm-min", "3000", "--lp-rpm-max", "3000", "--window", "0.02",
                 "--settle", "0", "--model", "full", "--unbalance-hp-node", "1"]) == 0
    out = capsys.readouterr().out
    assert "no seal" in out and "3000" in out and " ok " in out


def test_waterfall_bad_range_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["waterfall", "--lp-rpm-min", "9000", "--lp-rpm-max", "8000"]) == 2
    assert "--lp-rpm-min <= --lp-rpm-max" in capsys.readouterr().err


def test_stability_json_and_png(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """2 x 2 grid at the operating point: the low-friction soft seal is stable and the
    stiff high-friction one unstable (tests/test_stability.py), so the boundary is in."""
    png = tmp_path / "s.png"
    assert main(["stability", "--k-s-range", "1e7", "5e7", "2", "--mu-range", "0.1", "0.5",
                 "2", "--json", "--out", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["k_s"] == [1e7, 5e7] and doc["mu"] == [0.1, 0.5]
    assert doc["N0"] == 50.0 and doc["r_s"] == 0.04  # the file's [seal] values
    g = doc["growth_per_s"]
    assert g[0][0] < 0 < g[1][1]
    row = doc["boundary"]["along_x"][1]
    assert row["mu"] == 0.5 and len(row["k_s"]) == 1 and 1e7 < row["k_s"][0] < 5e7
    assert 0 < doc["boundary"]["stable_fraction"] < 1
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_stability_text_and_bad_range(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["stability", "--k-s-range", "2e7", "2e7", "1", "--mu-range", "0", "0.4",
                 "2", "--n0", "40"]) == 0
    out = capsys.readouterr().out
    assert "N0 40 N" in out and "boundary (growth = 0):" in out
    assert main(["stability", "--k-s-range", "0", "5e7", "3"]) == 2
    assert "--k-s-range LO must be finite and > 0" in capsys.readouterr().err
    assert main(["stability", "--mu-range", "0", "0.5", "x"]) == 2
    assert "--mu-range takes LO HI N" in capsys.readouterr().err


def test_train_passes_every_argument_on(monkeypatch: pytest.MonkeyPatch) -> None:
    """``train`` hands what follows it, leading options included, to agents.train_ppo."""
    train_ppo = pytest.importorskip("agents.train_ppo")
    seen: list[list[str]] = []
    monkeypatch.setattr(train_ppo, "main", lambda argv: seen.append(argv) or 0)
    argv = ["--env", "DualRotorSeal-v0", "--net-arch", "8", "16", "--no-progress"]
    assert main(["train", *argv]) == 0
    assert seen == [argv]


def test_train_help_and_unknown_options(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("agents.train_ppo")
    with pytest.raises(SystemExit) as exc:
        main(["train", "--help"])
    assert exc.value.code == 0 and "usage: dualrotor-gym train" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:  # other subcommands still reject unknown options
        main(["modal", "--bogus"])
    assert exc.value.code == 2 and "unrecognized arguments: --bogus" in capsys.readouterr().err
