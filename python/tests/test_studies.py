"""roa, robustness and sampling from Python give what the CLI's --json gives (timings aside)."""

import json
import subprocess

import pytest

import armctl
from conftest import plant_table
from test_scenario import CLI

UNCERTAIN = ('\n[uncertainty]\nm2 = {rel = 0.2}\nd1 = {min = 0.2, max = 0.8}\nsamples = 12\n'
             'seed = 5\n')


def without_timings(j):
    if isinstance(j, dict):
        return {k: without_timings(v) for k, v in j.items() if not k.endswith("seconds")}
    if isinstance(j, list):
        return [without_timings(v) for v in j]
    return j


def cli_json(path, *args):
    out = subprocess.run([CLI, "--scenario", str(path), *args, "--json"], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def write(tmp_path, arm):
    text = (f'name = "studies"\n{plant_table(arm)}'
            '[[controller]]\nname = "k"\ntype = "lqr"\nQ = [100, 100, 1, 1]\nR = [1, 1]\n'
            '[[simulation]]\nname = "run"\ncontroller = "k"\nx0 = [0.3, -0.2, 0, 0]\n'
            't_end = 2.0\n' + UNCERTAIN)
    path = tmp_path / "studies.toml"
    path.write_text(text)
    return path, armctl.load_scenario(text)


def test_roa_is_the_clis(tmp_path, other_arm):
    path, s = write(tmp_path, other_arm)
    ours = armctl.roa(s, samples=20, grid=3, threads=2)
    theirs = cli_json(path, "roa", "--samples", "20", "--grid", "3")["roa"]
    assert without_timings(ours) == without_timings(theirs)
    assert ours["k"]["certified"] is not None


def test_robustness_is_the_clis(tmp_path, other_arm):
    path, s = write(tmp_path, other_arm)
    ours = armctl.robustness(s, samples=12, search_runs=10, threads=2)
    theirs = cli_json(path, "robustness", "--samples", "12", "--search-runs", "10")["robustness"]
    assert without_timings(ours) == without_timings(theirs)
    assert ours["run"]["samples"] == 12


def test_sampling_is_the_clis(tmp_path, other_arm):
    path, s = write(tmp_path, other_arm)
    ours = armctl.sampling(s)
    theirs = cli_json(path, "sampling")["sampling"]
    assert without_timings(ours) == without_timings(theirs)
    assert ours["k"]["max_stable_sample_time"] > 0


def test_threads_beyond_the_bound_are_a_value_error(tmp_path, other_arm):
    # A million threads ended in a bare RuntimeError ("Resource temporarily unavailable").
    _, s = write(tmp_path, other_arm)
    with pytest.raises(ValueError, match="threads: at most 256"):
        armctl.roa(s, samples=3, grid=0, threads=1000000)
