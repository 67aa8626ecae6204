"""`hri-sim power`'s bad input: one clear line, exit 2, and no output folder (every
check runs before any session)."""

import pytest

from study.power_plan import MEASURES
from tests.cli import in_process

BASE = ["power", "--kinematic", "--n", "4,8", "--replicates", "20", "--quiet"]


@pytest.mark.parametrize("args, message", [
    (["--compare", "mpc,mpc", "--conditions", "connection"], "arm mpc is named twice"),
    (["--compare", "a=mpc,a=aversion", "--conditions", "connection"], "arm a is named twice"),
    (["--conditions", "connection,connection"], "connection is named twice"),
    (["--compare", "mpc", "--conditions", "connection"], "one arm"),
    (["--conditions", "connection,happy"], "unknown condition 'happy'"),
    (["--compare", "mpc,nosuch", "--conditions", "connection"], "unknown policy 'nosuch'"),
    (["--compare", "=mpc,aversion", "--conditions", "connection"], "expected POLICY or NAME=POLICY"),
    (["--design", "between", "--test", "paired-t"], "fits --design within, not between"),
    (["--design", "between", "--test", "wilcoxon"], "fits --design within, not between"),
    (["--design", "between", "--test", "mixed"], "fits --design within, not between"),
    (["--design", "within", "--test", "welch"], "fits --design between, not within"),
    (["--design", "within", "--test", "mann-whitney"], "fits --design between, not within"),
    (["--compare", "a=mpc,b=mpc,c=mpc", "--conditions", "connection", "--design", "within"],
     "compares two arms, got 3"),
    (["--n", "1,8"], "each N from 2"),
    (["--n", "8,4,8"], "an N is listed twice"),
    (["--n", "8,x"], "expected whole numbers"),
    (["--replicates", "9"], "--replicates: expected 10"),
    (["--alpha", "0"], "--alpha: expected a level between 0 and 1"),
    (["--alpha", "1"], "--alpha: expected a level between 0 and 1"),
    (["--alpha", "1.5"], "--alpha: expected a level between 0 and 1"),
    (["--alpha", "nan"], "--alpha: expected a level between 0 and 1"),
    (["--measure", "happiness"], "--measure: unknown measure 'happiness' (expected one of"),
    (["--pool", "15"], "--pool: expected 16 (two blocks of the largest N, 8)"),
    (["--seconds", "0.1-0.2"], "seconds: expected a range"),
    (["--population", "no-such-population.json"], "no such file"),
])
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, args, message):
    out = tmp_path / "power"
    run = in_process(*BASE, *args, "--out", str(out))
    assert run.returncode == 2, run
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], run.stderr
    assert "Traceback" not in run.stderr and run.stdout == ""
    assert not out.exists()


def test_an_unknown_measures_message_lists_every_measure(tmp_path):
    run = in_process(*BASE, "--measure", "happiness", "--out", str(tmp_path / "power"))
    assert all(m in run.stderr for m in MEASURES) and len(MEASURES) > 8


@pytest.mark.parametrize("args", [["--test", "student"], ["--design", "crossover"],
                                  ["--replicates", "many"], ["--alpha", "five"]])
def test_a_flag_value_argparse_refuses_is_one_line_exit_2(tmp_path, args):
    out = tmp_path / "power"
    run = in_process(*BASE, *args, "--out", str(out))
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run
    assert not out.exists()
