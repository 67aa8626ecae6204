"""Fitting the logged person's gaze as a two-state chain, and the population of those chains."""

import csv
import json

import numpy as np
import pytest

from hri_sim.participants.fitting import NotFittable, bernoulli_rate, fit_gaze, fit_log
from hri_sim.participants.markov import HumanTraits, SyntheticHuman
from study.population import fit_population, load_population, population_document
from tests.cli import in_process
from tests.cli import run_cli as hri_sim
from tests.conftest import HEADER_ONLY_LOG, REGULAR_LOGS, TUNING_LOG

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow


def test_the_rates_are_switches_over_time_at_risk():
    # 1 1 0 0 0 1 1 0: at risk of looking away on 4 steps (1, 1, 1, 1 before the last), 2 switches;
    # of looking back on 3 steps, 1 switch.
    fit = fit_gaze([1, 1, 0, 0, 0, 1, 1, 0], dt=0.5)
    assert (fit.look_away.switches, fit.look_away.at_risk_s) == (2, 2.0)
    assert (fit.look_back.switches, fit.look_back.at_risk_s) == (1, 1.5)
    assert fit.look_away.rate == 1.0 and fit.look_back.rate == pytest.approx(1 / 1.5)
    assert fit.fraction_looking == 0.5
    assert fit.mean_away_s == 1.5 and fit.mean_look_s == 1.0      # the complete runs only


def test_the_interval_is_the_exact_binomial_interval():
    # Clopper-Pearson for 10 of 40 trials: 0.1269..0.4119 (standard tables); at dt = 0.5 s
    # the rate is the per-step probability over dt.
    estimate = bernoulli_rate(10, 40, 0.5)
    assert estimate.rate == 0.5 and estimate.at_risk_s == 20.0
    assert estimate.ci95 == pytest.approx((0.1269 / 0.5, 0.4119 / 0.5), abs=1e-3)


@pytest.mark.parametrize("away, back", [(0.15, 0.45), (0.5, 0.2)])
def test_the_fit_recovers_a_simulated_persons_rates(away, back):
    human = SyntheticHuman(HumanTraits(look_away_rate=away, look_back_rate=back), 1 / 3,
                           np.random.default_rng(4))
    fit = fit_gaze([human.step() for _ in range(60_000)], dt=1 / 3)
    assert fit.look_away.rate == pytest.approx(away, rel=0.05)
    assert fit.look_back.rate == pytest.approx(back, rel=0.05)
    assert fit.look_away.ci95[0] < away < fit.look_away.ci95[1]
    assert fit.look_back.ci95[0] < back < fit.look_back.ci95[1]


@pytest.mark.parametrize("gaze, message", [
    ([1], "fewer than two"), ([0] * 50, "never switches"), ([1] * 20 + [0] * 20, "never looks back"),
])
def test_a_gaze_that_does_not_identify_both_rates_is_refused(gaze, message):
    with pytest.raises(NotFittable, match=message):
        fit_gaze(gaze)


def test_the_population_is_the_log_normal_of_the_per_log_rates():
    fits = [fit_log(p)[0] for p in REGULAR_LOGS]
    population = fit_population(fits)
    logs = np.log([[f.look_away.rate, f.look_back.rate] for f in fits])
    assert np.log(population.median_rates) == pytest.approx(logs.mean(axis=0))
    assert np.array(population.log_cov) == pytest.approx(np.cov(logs.T))
    away, back = population.draw(np.random.default_rng(0), 200_000)
    assert np.median(away) == pytest.approx(population.median_rates[0], rel=0.02)
    assert np.corrcoef(np.log(away), np.log(back))[0, 1] == pytest.approx(
        population.log_cov[0][1] / np.sqrt(population.log_cov[0][0] * population.log_cov[1][1]),
        abs=0.02)


def test_fit_participants_fits_the_good_logs_and_names_the_bad(tmp_path):
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    lines = REGULAR_LOGS[0].read_text().splitlines()
    truncated = tmp_path / "truncated.txt"
    truncated.write_text("\n".join(lines[:6]) + "\n" + lines[6][:20] + "\n")   # header, half a row
    out = tmp_path / "population.json"
    files = [str(p) for p in REGULAR_LOGS[:3]] + [str(empty), str(HEADER_ONLY_LOG), str(truncated),
                                                 str(TUNING_LOG)]
    run = hri_sim("fit-participants", *files, "--out", str(out), "--json")
    assert run.returncode == 1
    result = json.loads(run.stdout)
    assert [f["source"] for f in result["logs"]] == [str(p) for p in REGULAR_LOGS[:3]] + [str(TUNING_LOG)]
    errors = [line for line in run.stderr.splitlines() if "error" in line]
    assert len(errors) == 3
    assert all(name in run.stderr for name in ("empty.txt", "12-53-44", "truncated.txt"))
    assert "truncated last line ignored" in run.stderr            # the tuning log, still fitted
    document = json.loads(out.read_text())
    assert [e["log"] for e in document["fitted_from"]] == [p.name for p in REGULAR_LOGS[:3]] + [TUNING_LOG.name]


@pytest.mark.parametrize("repeat", ["the same path", "a copy"])
def test_a_log_given_twice_is_one_line_exit_2_and_writes_nothing(tmp_path, repeat):
    log = str(REGULAR_LOGS[0])
    again = log
    if repeat == "a copy":
        again = str(tmp_path / "copy.txt")
        (tmp_path / "copy.txt").write_bytes(REGULAR_LOGS[0].read_bytes())
    out = tmp_path / "population.json"
    out.write_text("the previous population")
    run = hri_sim("fit-participants", log, str(REGULAR_LOGS[1]), again, "--out", str(out))
    assert run.returncode == 2
    assert run.stdout == "" and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert run.stderr.startswith(f"hri-sim fit-participants: error: {again}: the same log as {log}")
    assert "given twice" in run.stderr
    assert out.read_text() == "the previous population"


def test_a_log_without_gaze_switches_is_named(tmp_path):
    def always_looking(line):
        # The second bracket of a row holds u0..u4: set u1 to 1.
        parts = line.split("[")
        if len(parts) != 3:
            return line
        values = parts[2].split("]")[0].split()
        values[1] = "1."
        return "[".join(parts[:2]) + "[" + "  ".join(values) + "]" + parts[2].split("]", 1)[1]
    lines = [always_looking(line) for line in REGULAR_LOGS[0].read_text().splitlines()]
    constant = tmp_path / "constant.txt"
    constant.write_text("\n".join(lines) + "\n")
    run = hri_sim("fit-participants", str(constant), str(REGULAR_LOGS[0]))
    assert run.returncode == 1
    assert "constant.txt" in run.stderr and "never switches" in run.stderr
    assert REGULAR_LOGS[0].name in run.stdout


def test_fit_participants_table_and_json_agree_and_are_deterministic():
    table = hri_sim("fit-participants", *map(str, REGULAR_LOGS))
    as_json = hri_sim("fit-participants", *map(str, REGULAR_LOGS), "--json")
    again = hri_sim("fit-participants", *map(str, REGULAR_LOGS), "--json")
    assert table.returncode == as_json.returncode == 0
    assert as_json.stdout == again.stdout
    for fit in json.loads(as_json.stdout)["logs"]:
        assert f"{fit['look_away']['rate']:6.3f}" in table.stdout


def write_population(path, **changes):
    fits = [fit_log(p)[0] for p in REGULAR_LOGS]
    document = population_document(fit_population(fits), fits)
    for key, value in changes.items():
        document[key] = value
    path.write_text(json.dumps(document))
    return path


@pytest.mark.parametrize("content, message", [
    (None, "no such file"), ("{not json", "not JSON"), ('{"format": "other/1"}', "format"),
    ("[1, 2]", "format"),
    ({"medians": {"look_away_rate": 0.0, "look_back_rate": 0.2}}, "positive"),
    ({"medians": {"look_away_rate": 0.2, "look_back_rate": -1}}, "positive"),
    ({"clip": [0.0, 3.0]}, "clip"),
    ({"log_cov": [[1.0, 2.0], [2.0, 1.0]]}, "semi-definite"),
    ({"log_cov": "x"}, "malformed"),
])
def test_a_bad_population_file_is_one_line_and_writes_nothing(tmp_path, content, message):
    path = tmp_path / "population.json"
    if isinstance(content, str):
        path.write_text(content)
    elif isinstance(content, dict):
        write_population(path, **content)
    out = tmp_path / "study"
    run = hri_sim("study", "--participants", "2", "--seconds", "5", "--kinematic", "--quiet",
                  "--population", str(path), "--out", str(out))
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and message in run.stderr, run.stderr
    assert not out.exists()


def test_a_study_on_a_fitted_population_draws_both_rates_and_names_the_population(tmp_path):
    population = write_population(tmp_path / "fitted.json")
    args = ["study", "--participants", "6", "--seconds", "10-12", "--kinematic", "--quiet",
            "--workers", "1", "--seed", "3", "--population", str(population)]
    first, second = (in_process(*args, "--out", str(tmp_path / name)) for name in ("a", "b"))
    assert first.returncode == second.returncode == 0, first.stderr
    rows = list(csv.DictReader(open(tmp_path / "a" / "participants.csv")))
    away = [float(r["human_look_away_rate"]) for r in rows]
    back = [float(r["human_look_back_rate"]) for r in rows]
    assert all(a != b for a, b in zip(away, back)) and len(set(away)) == 6
    expected = load_population(str(population)).draw(
        np.random.default_rng(np.random.SeedSequence(3).spawn(3)[1]), 6)
    assert away == list(expected[0]) and back == list(expected[1])
    assert "fitted to 12 session logs (fitted.json)" in (tmp_path / "a" / "report.md").read_text()

    def stable(folder):
        return [{k: v for k, v in r.items() if k not in ("wall_s", "realtime_factor", "mpc_solve_ms_median",
                                                          "mpc_solve_ms_p99")}
                for r in csv.DictReader(open(tmp_path / folder / "participants.csv"))]
    assert stable("a") == stable("b")


def test_the_paper_population_is_the_default_and_named(tmp_path):
    run = in_process("study", "--participants", "2", "--seconds", "5", "--kinematic", "--quiet",
                     "--workers", "1", "--population", "paper", "--out", str(tmp_path / "s"))
    assert run.returncode == 0, run.stderr
    assert "the paper's: one symmetric gaze switch rate" in (tmp_path / "s" / "report.md").read_text()


def test_a_reactive_fit_gives_the_four_rates_with_intervals_and_the_test_against_markov():
    logs = [str(p) for p in REGULAR_LOGS if "18-24-48" in p.name or "12-56-23" in p.name
            or "13-3-37" in p.name]
    run = in_process("fit-participants", *logs, "--model", "reactive", "--json")
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    by_name = {log["source"].rsplit("_", 1)[-1]: log for log in doc["logs"]}
    reactive = by_name["18-24-48.txt"]["models"]["reactive"]
    for name in ("away_rate_robot_looking", "away_rate_robot_away", "back_rate_robot_looking",
                 "back_rate_robot_away"):
        estimate = reactive["parameters"][name]
        low, high = estimate["ci95"]
        assert low <= estimate["value"] <= high
        # Per second: the per-step ML probability over dt.
        assert estimate["value"] == pytest.approx(estimate["switches"] / estimate["at_risk_steps"] * 3)
    [test] = [t for t in reactive["tests"] if t["against"] == "markov"]
    assert test["df"] == 2 and test["p"] == pytest.approx(0.0498, abs=1e-4)


def test_a_population_file_of_the_first_format_still_reads(tmp_path):
    path = tmp_path / "population.json"
    path.write_text(json.dumps({
        "format": "hri-sim population/1", "median_rates": {"look_away_rate": 0.26, "look_back_rate": 0.19},
        "log_cov": [[0.14, 0.07], [0.07, 0.3]], "clip": [0.01, 3.0],
        "fitted_from": [{"log": "a.txt"}, {"log": "b.txt"}, {"log": "c.txt"}]}))
    population = load_population(str(path))
    assert population.model == "markov" and population.median_rates == (0.26, 0.19)
