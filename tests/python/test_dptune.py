"""The Python module as a user drives it, against the dptune command it must agree with.

Run by ctest (label python) with PYTHONPATH=build/python and DPTUNE_COMMAND=build/bin/dptune.
Floats are compared exactly: the module and the command run the same code, and both print the
shortest text that reads back as the same double.
"""
import json
import os
import signal
import subprocess
import sys
import threading

import pytest

import dptune

SOURCE = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PAPER = os.path.join(SOURCE, "configs", "paper.textproto")


def cli(*args, stdin=None):
    done = subprocess.run([dptune.command(), *args], input=stdin, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def small_config(tmp_path, optimizer):
    """The paper's config with another optimizer block (t_final kept: the paper's episode)."""
    text = open(PAPER).read()
    text = text[: text.index("\noptimizer {")] + "\noptimizer { " + optimizer + " }\n"
    path = tmp_path / "config.textproto"
    path.write_text(text)
    return str(path)


def test_load_config_describes_the_paper():
    config = dptune.load_config()
    assert config.gain_names == ["kq1", "kq2", "kq3"]
    assert config.bounds == [(0.001, 10.0)] * 3
    assert config.objectives == ["ise"]
    assert len(config.cases) == 1
    assert dptune.load_config(PAPER).text == config.text
    assert "kq1" in repr(config)


def test_load_config_errors_are_the_commands():
    with pytest.raises(ValueError, match="/nonexistent.textproto"):
        dptune.load_config("/nonexistent.textproto")
    with pytest.raises(ValueError, match=r"<text>.*\bsearch\b|search"):
        dptune.load_config(text='search { name: "kq9" lower: 1 upper: 2 }')
    with pytest.raises(ValueError, match="not both"):
        dptune.load_config(PAPER, text="")


def test_simulate_returns_what_simulate_json_prints():
    config = dptune.load_config()
    assert dptune.simulate(config) == json.loads(cli("simulate", "--json"))
    tuned = dptune.simulate(config, gains={"kq1": 10, "kq2": 10, "kq3": 4.125})
    assert tuned == json.loads(cli("simulate", "--json", "--gains", "kq1=10,kq2=10,kq3=4.125"))
    assert tuned["ise"] < dptune.simulate(config)["ise"]
    with pytest.raises(ValueError, match="kq9"):
        dptune.simulate(config, gains={"kq9": 1.0})
    with pytest.raises(ValueError, match="must be > 0"):
        dptune.simulate(config, gains={"kq1": -1.0})
    with pytest.raises(ValueError, match="--case storm"):
        dptune.simulate(config, case="storm")


def test_evaluate_equals_the_command_and_is_the_same_on_any_thread_count():
    config = dptune.load_config()
    gain_sets = [[1.0, 2.0, 3.0], [10.0, 10.0, 4.125], [0.5, 7.25, 0.001], [9.0, 0.1, 2.0]]
    costs = dptune.evaluate(config, gain_sets, threads=1)
    assert dptune.evaluate(config, gain_sets, threads=2) == costs
    named = [dict(zip(config.gain_names, g)) for g in gain_sets]
    assert dptune.evaluate(config, named) == costs
    lines = cli("evaluate", "--log-level", "warn",
                stdin="".join(json.dumps(g) + "\n" for g in gain_sets)).splitlines()
    assert [json.loads(line)["cost"] for line in lines] == costs
    details = dptune.evaluate(config, gain_sets[:1], details=True)
    assert details == [{"cost": costs[0], "status": "ok"}]
    assert dptune.evaluate(config, []) == []


def test_evaluate_takes_numpy_rows():
    numpy = pytest.importorskip("numpy") if os.environ.get("CI") != "true" else __import__("numpy")
    config = dptune.load_config()
    rows = numpy.array([[1.0, 2.0, 3.0], [10.0, 10.0, 4.125]])
    assert dptune.evaluate(config, rows) == dptune.evaluate(config, rows.tolist())


def test_evaluate_names_the_bad_gain_set():
    config = dptune.load_config()
    with pytest.raises(ValueError, match=r"gain set 1: an array of 2 values"):
        dptune.evaluate(config, [[1, 2, 3], [1, 2]])
    with pytest.raises(ValueError, match=r"gain set 0: missing kq3"):
        dptune.evaluate(config, [{"kq1": 1, "kq2": 2}])
    with pytest.raises(ValueError, match=r"gain set 0: kq2 = -2: must be > 0"):
        dptune.evaluate(config, [[1, -2, 3]])
    with pytest.raises(ValueError, match=r"gain set 0: \[1\]: 'x' is not a number"):
        dptune.evaluate(config, [[1, "x", 3]])
    with pytest.raises(ValueError, match="threads = 0"):
        dptune.evaluate(config, [[1, 2, 3]], threads=0)
    no_search = dptune.load_config(text='scenario { t_final_s: 10 }')
    with pytest.raises(ValueError, match="search"):
        dptune.evaluate(no_search, [[1, 2, 3]])


def test_run_equals_the_commands_run(tmp_path):
    config_path = small_config(tmp_path, "swarm_size: 10 max_iterations: 4 seed: 7")
    config = dptune.load_config(config_path)
    best = dptune.run(config, threads=2, output_dir=str(tmp_path / "py"))
    cli("run", "--in-process", "-q", "-c", config_path, "-o", str(tmp_path / "cli"))
    expected = json.load(open(tmp_path / "cli" / "best.json"))
    for key in ("cost", "gains", "iterations", "evaluations", "seed", "stop_reason"):
        assert best[key] == expected[key], key
    assert best["output_dir"] == str(tmp_path / "py")
    assert os.path.exists(tmp_path / "py" / "report.html")
    # The directory now holds a run: another run there needs force=True.
    with pytest.raises(ValueError, match="force=True"):
        dptune.run(config, output_dir=str(tmp_path / "py"))
    # best() reads it back as `dptune best --dir` does.
    read = dptune.best(dir=str(tmp_path / "py"))
    assert read["cost"] == best["cost"] and read["gains"] == best["gains"]
    with pytest.raises(ValueError, match="cannot read"):
        dptune.best(dir=str(tmp_path / "nothing-here"))


def test_ctrl_c_stops_a_run_with_a_checkpoint_and_resume_finishes_it(tmp_path):
    # Long enough that the signal lands mid-run: episodes in lanes make 150 iterations ~0.1 s (and
    # without pruning every episode runs to its end).
    config_path = small_config(tmp_path, "swarm_size: 10 max_iterations: 1500 "
                                         "max_stall_iterations: 1000 seed: 5 cache: false "
                                         "prune: false")
    config = dptune.load_config(config_path)
    timer = threading.Timer(0.25, lambda: signal.raise_signal(signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt, match="interrupted after iteration"):
        dptune.run(config, threads=2, output_dir=str(tmp_path / "parts"))
    timer.cancel()
    partial = json.load(open(tmp_path / "parts" / "best.json"))
    assert 0 < partial["iterations"] < 1500
    resumed = dptune.run(config, threads=2, resume=str(tmp_path / "parts"))
    whole = dptune.run(config, threads=2, output_dir=str(tmp_path / "whole"))
    for key in ("cost", "gains", "iterations", "evaluations"):
        assert resumed[key] == whole[key], key


def test_bounds_prune_exactly():
    config = dptune.load_config()
    gains = [[1.0, 2.0, 3.0], [10.0, 10.0, 4.125]]
    full = dptune.evaluate(config, gains, details=True)
    # A bound below a gain set's cost: it stops early with a lower bound above the bound. A bound
    # above it (or None): the full cost, bit for bit.
    low = full[0]["cost"] * 0.5
    bounded = dptune.evaluate(config, gains, details=True, bounds=[low, None])
    assert bounded[0]["status"] == "pruned"
    assert low < bounded[0]["cost"] <= full[0]["cost"]
    assert bounded[1] == full[1]
    above = dptune.evaluate(config, gains, bounds=[full[0]["cost"] * 2, float("inf")])
    assert above == [f["cost"] for f in full]
    with pytest.raises(ValueError, match=r"bounds: 1 for 2 gain sets"):
        dptune.evaluate(config, gains, bounds=[1.0])
    with pytest.raises(ValueError, match=r"bounds\[0\]: bound: must be a number"):
        dptune.evaluate(config, gains, bounds=[float("nan"), None])


def run_example(*args):
    example = os.path.join(SOURCE, "examples", "scipy_differential_evolution.py")
    done = subprocess.run([sys.executable, example, "--json", *args], capture_output=True,
                          text=True, env=os.environ)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_the_scipy_example_improves_on_the_start_and_pruning_changes_nothing():
    pruned = run_example("--maxiter", "6", "--popsize", "4")
    full = run_example("--maxiter", "6", "--popsize", "4", "--no-prune")
    baseline = dptune.evaluate(dptune.load_config(), [[1.0, 1.0, 1.0]])[0]
    assert pruned["cost"] < baseline
    # The example's best, scored again, is what DE found.
    assert pruned["cost"] == pruned["de_cost"]
    # DE's path is the same with and without pruning: same best, same evaluations.
    for key in ("gains", "cost", "evaluations"):
        assert pruned[key] == full[key], key
    assert full["episodes_pruned"] == 0
    assert pruned["episodes_pruned"] > 0
