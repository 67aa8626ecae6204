"""validate: the logs placed in simulated distributions, seeded, with its bad input."""

import json

import numpy as np
import pytest

from hri_sim.original_logs.log_format import read_original_log
from hri_sim.participants.fitting import fit_gaze
from hri_sim.participants.markov import HumanTraits, SyntheticHuman
from study.validation import STATISTICS, place, reaction_test
from tests.cli import in_process
from tests.cli import run_cli as hri_sim
from tests.conftest import HEADER_ONLY_LOG, REGULAR_LOGS

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

FOUR = [str(p) for p in REGULAR_LOGS[:4]]
STATISTIC_KEYS = [key for key, _ in STATISTICS]




def test_a_value_is_placed_by_mid_rank_percentile_and_z_score():
    simulated = np.arange(1.0, 101.0)         # 1..100
    middle = place(50.0, simulated)
    assert middle["percentile"] == pytest.approx(49.5) and middle["inside"]
    assert middle["z"] == pytest.approx((50.0 - 50.5) / simulated.std(ddof=1))
    assert not place(0.5, simulated)["inside"] and place(0.5, simulated)["percentile"] == 0.0
    assert not place(100.0, simulated)["inside"]                 # above the 97.5th percentile
    assert place(3.0, np.full(10, 3.0))["z"] == 0.0


def test_a_markov_person_shows_no_reaction_and_a_reacting_one_does():
    rng = np.random.default_rng(2)
    human = SyntheticHuman(HumanTraits(look_away_rate=0.3, look_back_rate=0.2), 1 / 3, rng)
    robot = (np.arange(3000) // 10) % 2                          # the robot alternates every 10 steps
    markov = np.column_stack([robot, [human.step() for _ in range(3000)]])
    assert reaction_test(markov)["p"] > 0.05
    # A person who looks back (p = 0.6 a step) only while the robot looks away.
    gaze = [0]
    for k in range(1, 3000):
        p = 0.1 if gaze[-1] == 1 else (0.6 if robot[k - 1] == 0 else 0.02)
        gaze.append(1 - gaze[-1] if rng.random() < p else gaze[-1])
    reacting = reaction_test(np.column_stack([robot, gaze]))
    assert reacting["p"] < 1e-6
    assert reacting["rates"]["back_rate_robot_away"] > 10 * reacting["rates"]["back_rate_robot_looking"]


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    """One run over four logs, 20 sessions each, one worker: (the run, its folder)."""
    out = tmp_path_factory.mktemp("validate")
    run = in_process("validate", *FOUR, "--sessions", "20", "--workers", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    return run, out


def test_validate_is_seeded_whatever_the_worker_count(validated, tmp_path):
    one, folder = validated
    two = hri_sim("validate", *FOUR, "--sessions", "20", "--workers", "2", "--out", str(tmp_path / "two"))
    assert two.returncode == 0, two.stderr
    assert (folder / "validate.json").read_text() == (tmp_path / "two" / "validate.json").read_text()
    assert one.stdout == two.stdout
    other = in_process("validate", *FOUR, "--sessions", "20", "--seed", "1", "--workers", "1",
                       "--out", str(tmp_path / "seed1"))
    assert (tmp_path / "seed1" / "validate.json").read_text() != (folder / "validate.json").read_text()


def test_validate_places_every_log_and_statistic_against_the_others_population(validated):
    run, tmp_path = validated
    result = json.loads((tmp_path / "validate.json").read_text())
    assert [e["log"] for e in result["logs"]] == [p.split("/")[-1] for p in FOUR]
    for entry in result["logs"]:
        others = [p.split("/")[-1] for p in FOUR if not p.endswith(entry["log"])]
        markov = entry["models"]["markov"]
        assert markov["population_fitted_from"] == others              # leave-one-out
        for statistic in STATISTIC_KEYS:
            for variant in ("own", "population"):
                placed = markov["statistics"][statistic][variant]
                assert 0.0 <= placed["percentile"] <= 100.0
                assert placed["inside"] == (placed["p2.5"] <= placed["observed"] <= placed["p97.5"])
    inside = sum(e["models"]["markov"]["statistics"][k]["own"]["inside"] for e in result["logs"]
                 for k in ("robot_gaze", "staring", "switches_per_min"))
    assert result["verdict"][0].startswith(f"markov, the person drawn from the own fit: {inside} "
                                           "of 12 robot statistics")
    assert result["verdict"][0] in run.stdout
    assert (tmp_path / "validate.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "validate.svg").read_bytes()[:1000]
    assert (tmp_path / "verdict.md").read_text().startswith("# The simulation against the 2016 logs")


def test_the_logged_statistics_are_the_logs_own(validated):
    from hri_sim.original_logs.log_format import read_original_log
    _, tmp_path = validated
    for entry, path in zip(json.loads((tmp_path / "validate.json").read_text())["logs"], FOUR):
        u = read_original_log(path).u
        stats = entry["models"]["markov"]["statistics"]
        assert stats["robot_gaze"]["own"]["observed"] == u[:, 0].mean()
        assert stats["staring"]["population"]["observed"] == u[:, 3].mean()
        assert stats["switches_per_min"]["own"]["observed"] == pytest.approx(
            u[:, 4].sum() / (len(u) / 180))
        assert stats["human_gaze"]["own"]["observed"] == u[:, 1].mean()
        assert entry["models"]["markov"]["fit"]["look_away_rate"] == fit_gaze(u[:, 1]).look_away.rate


def test_a_bad_log_is_named_and_the_others_still_validated(tmp_path):
    run = hri_sim("validate", *FOUR[:3], str(HEADER_ONLY_LOG), "--sessions", "20", "--out", str(tmp_path))
    assert run.returncode == 1
    assert "12-53-44" in run.stderr and "header only" in run.stderr
    assert len(json.loads((tmp_path / "validate.json").read_text())["logs"]) == 3


@pytest.mark.parametrize("args, message", [
    (FOUR[:2], "at least 3"),
    (FOUR[:2] + [str(HEADER_ONLY_LOG)], "at least 3"),
    (FOUR + ["--sessions", "5"], "expected 20.."),
    (FOUR[:3] + [FOUR[0]], "given twice"),
    (FOUR[:3] + ["{tmp}/copy.txt"], "(a copy: the same content), given twice"),
    (FOUR[:3] + ["{tmp}/" + FOUR[0].split("/")[-1]], "the same file name as"),
])
def test_validate_bad_input_is_one_line_and_writes_nothing(tmp_path, args, message):
    # {tmp}/copy.txt: a copy of the first log; {tmp}/NAME: the fourth log under the first's name.
    (tmp_path / "copy.txt").write_bytes(open(FOUR[0], "rb").read())
    (tmp_path / FOUR[0].split("/")[-1]).write_bytes(open(FOUR[3], "rb").read())
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    out = tmp_path / "never"
    run = hri_sim("validate", *args, "--out", str(out))
    assert run.returncode == 2
    errors = [line for line in run.stderr.strip().splitlines() if "header only" not in line]
    assert len(errors) == 1 and message in run.stderr, run.stderr
    assert not out.exists()


def near_miss_entry(with_sessions=False):
    """18-50-33's log placed in simulated distributions made so that its staring (2/540 =
    0.37 %) lies below the population's range (0.42-1.08 %), a miss that one decimal
    prints as "0.4 % is below 0.4 %"; everything else inside."""
    from hri_sim.participants.fitting import log_transitions
    from hri_sim.participants.hazard import MARKOV
    from hri_sim.participants.model_fit import fit_model
    from study.population import fit_population
    from study.validation import DT, log_entry, session_statistics
    path = next(p for p in REGULAR_LOGS if "18-50-33" in p.name)
    log = read_original_log(path)
    fit = fit_model(MARKOV, log_transitions(log, str(path)))
    others = fit_population([fit_model(MARKOV, log_transitions(read_original_log(p), str(p)))
                             for p in REGULAR_LOGS[:2]])
    observed = {k: float(v) for k, v in session_statistics(log.u, DT).items()}
    around = {k: list(v * np.linspace(0.5, 1.5, 200)) for k, v in observed.items()}
    simulated = {"markov": {"own": around,
                            "population": {**around, "staring": list(np.linspace(0.004, 0.011, 200))}}}
    entry = log_entry(path.name, "connection", len(log), log.u, {"markov": (fit, others)}, simulated)
    return (entry, simulated) if with_sessions else entry


def test_a_miss_prints_its_value_apart_from_the_range_it_misses():
    from study.validation import verdict
    entry = near_miss_entry()
    staring = entry["models"]["markov"]["statistics"]["staring"]["population"]
    assert not staring["inside"] and staring["observed"] < staring["p2.5"]
    [line] = [text for text in verdict([entry], 200, ["markov"]) if text.startswith(entry["log"])]
    assert ("staring fraction 0.37 % is below the markov leave-one-out population's 95 % range "
            "0.42 %-1.08 %") in line


def test_the_table_shows_each_range_and_a_miss_apart_from_it(capsys):
    from hri_sim.commands.validate import _print_table
    _print_table([near_miss_entry()])
    rows = {line.split()[2]: line for line in capsys.readouterr().out.splitlines()
            if line.startswith("18-50-33")}
    assert rows["staring"].split()[4:] == ["0.37%", "0.19-0.55%", "50.0", "+0.00",
                                           "0.42-1.08%*", "0.0", "-1.86"]


def test_every_printed_comparison_is_true_as_printed(validated):
    """In the printed table, a starred log value lies outside the printed range, an
    unstarred one inside it (ends included); a miss of the verdict reads true as printed."""
    import re
    run, _ = validated
    cells = re.compile(r"^(\S+)\s+\S+\s+.{20}\s+([\d.]+)%?\s+([\d.]+)-([\d.]+)%?([* ])\s+[\d.]+\s+\S+"
                       r"\s+([\d.]+)-([\d.]+)%?([* ])\s+[\d.]+\s+\S+$")
    rows = [cells.match(line) for line in run.stdout.splitlines()[1:] if line[:1] == "1"]
    assert len(rows) == 4 * len(STATISTIC_KEYS) and all(rows)
    for row in rows:
        value = float(row[2])
        for low, high, mark in (row.groups()[2:5], row.groups()[5:8]):
            assert (float(low) <= value <= float(high)) == (mark == " "), row[0]
    for miss in re.finditer(r" ([\d.]+)( %)? is (below|above) the [^;]*?95 % range ([\d.]+)( %)?-"
                            r"([\d.]+)", run.stdout):
        value, low, high = float(miss[1]), float(miss[4]), float(miss[6])
        assert value < low if miss[3] == "below" else value > high, miss[0]



def test_the_figures_whiskers_end_at_the_percentiles_inside_is_judged_by():
    # matplotlib's own whiskers stop at the last simulated value within the percentiles.
    from study.validation import PLAIN, STATISTICS, VARIANTS
    from study.validation_figure import validation_plot
    entry, simulated = near_miss_entry(with_sessions=True)
    fig = validation_plot([entry], {entry["log"]: simulated}, 200)
    for ax, (key, _) in zip(fig.axes, STATISTICS):
        scale = 1.0 if key in PLAIN else 100.0
        level = {round(line.get_ydata()[0], 12) for line in ax.lines
                 if len(line.get_ydata()) == 2 and line.get_ydata()[0] == line.get_ydata()[1]}
        for variant, _ in VARIANTS:
            placed = entry["models"]["markov"]["statistics"][key][variant]
            values = np.asarray(simulated["markov"][variant][key])
            for end in ("p2.5", "p97.5"):
                assert round(scale * placed[end], 12) in level, (key, variant, end)
            assert values[values <= placed["p97.5"]].max() < placed["p97.5"]   # they differ here


@pytest.mark.parametrize("values, decimals", [
    ([0.37037, 0.4175], 2),           # 18-50-33's staring (%) and a range's end: 0.4 and 0.4 at one
    ([2.45, 2.5, 97.5], 2),           # a percentile of 1000 sessions and the central 95 %: 2.5 at one
    ([7.7, 8.0, 8.0], 1),             # values that are equal may print alike
    ([1.0, 1.0 + 1e-9], 9),
])
def test_values_that_differ_print_apart(values, decimals):
    from study.validation import distinct_decimals
    assert distinct_decimals(values) == decimals
    printed = [f"{v:.{decimals}f}" for v in values]
    assert all((a == b) == (x == y) for a, x in zip(printed, values) for b, y in zip(printed, values))


def test_the_reaction_test_is_the_exact_bernoulli_likelihood_ratio():
    """18-24-48: p = 0.0498 on the chain's per-step likelihood (the Poisson
    approximation of before gave 0.056)."""
    path = next(p for p in REGULAR_LOGS if "18-24-48" in p.name)
    test = reaction_test(read_original_log(path).u)
    assert test["p"] == pytest.approx(0.0498, abs=1e-4)
    assert test["rates"]["away_rate_robot_looking"] == pytest.approx(0.044, abs=1e-3)


def test_validate_every_model_side_by_side(tmp_path):
    run = in_process("validate", *FOUR, "--model", "all", "--sessions", "20", "--workers", "1",
                     "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "validate.json").read_text())
    models = ["markov", "semi-markov", "reactive", "reactive-semi-markov"]
    assert result["models"] == models
    for entry in result["logs"]:
        assert list(entry["models"]) == models
        for model in models:
            for key in STATISTIC_KEYS:
                assert set(entry["models"][model]["statistics"][key]) == {"own", "population"}
    for model in models:
        assert any(line.startswith(f"{model} explains ") for line in result["verdict"])
    assert any("the comparison prefers" in line for line in result["verdict"])
    assert set(result["comparison"]["models"]) == set(models)
