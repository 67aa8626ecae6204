"""Every command the documentation shows is run here, or marked as not run, with why.

The blocks: fenced code in README.md and docs/*.md whose language is sh, bash,
console or shell; unlabelled blocks that start like a command (`hri-sim`,
`.venv/bin/`, `make`, `python`, `cd`, ...); and the Python examples. Each one is
either in RUNS below, and run for real in a temporary folder laid out like this
checkout (`.venv/bin/hri-sim` and `hri-sim` are this checkout's
`python -m hri_sim.cli`, `python` and `.venv/bin/python` this interpreter with the
checkout first on its path, the 2016 logs copied into tests/fixtures/mpc_hri_2016/),
or marked on the line before its fence:

    <!-- not run: why -->

A block whose full size takes minutes runs shortened, by the replacements its RUNS
entry lists (`--participants 48` -> `--participants 4`, say); each replacement must
apply, and the block still counts as run. Where a page shows what a command prints
(`hri-sim --version`, `hri-sim mpc`'s JSON line, the fitted rates' table), the run
checks that it prints that.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import shutil
import stat
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

from tests.conftest import LOG_DIR, REPO

pytestmark = pytest.mark.docs

#: A guard against a hang, not a timing: the slowest block takes seconds.
GUARD_S = 600

PAGES = ("README.md", *sorted(f"docs/{p.name}" for p in (REPO / "docs").glob("*.md")))
SHELL = {"sh", "bash", "console", "shell"}
#: How an unlabelled block that is a command starts.
COMMAND_START = re.compile(r"^(hri-sim|\.venv/bin/|\.\./|\./|make\b|python\b|cd\b|pip\b|echo\b|"
                           r"rerun\b|[A-Z_]+=)")
FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})\s*([\w+-]*)")
NOT_RUN = re.compile(r"^<!--\s*not run:(.*?)-->\s*$")
#: The hri-sim subcommands at least one run block exercises.
FAMILIES = {"session", "study", "inspect", "replay", "fit-participants", "validate", "mpc",
            "assist", "bench", "robot"}
#: The 2016 logs' 12 regular logs, as the pages select them.
REGULAR = "$(ls 2016-*.txt | grep -v -e 12-53-44 -e 18-44-59)"


@dataclass(frozen=True)
class Block:
    page: str
    line: int           # the opening fence's line, from 1
    lang: str
    text: str
    marker: str | None  # the line before the fence, when it is an HTML comment

    @property
    def first(self) -> str:
        return next((line for line in self.text.splitlines() if line.strip()), "")

    @property
    def not_run_reason(self) -> str | None:
        match = NOT_RUN.match(self.marker or "")
        return match[1].strip() if match else None


def blocks_of(text: str, page: str) -> list[Block]:
    """The fenced code blocks of a Markdown text."""
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        opening = FENCE.match(lines[i])
        if not opening:
            i += 1
            continue
        fence, lang = opening[1], opening[2].lower()
        end = i + 1
        while end < len(lines) and not (lines[end].strip().startswith(fence[0] * len(fence))
                                        and not lines[end].strip().strip(fence[0])):
            end += 1
        before = lines[i - 1].strip() if i > 0 else ""
        out.append(Block(page, i + 1, lang, "\n".join(lines[i + 1:end]) + "\n",
                         before if before.startswith("<!--") else None))
        i = end + 1
    return out


def is_command(block: Block) -> bool:
    return block.lang in SHELL or (block.lang == "" and bool(COMMAND_START.match(block.first)))


def needs_a_decision(block: Block) -> bool:
    """A command, or a Python example: run here or marked as not run."""
    return is_command(block) or block.lang in {"python", "py", "pycon"}


# --- what is run, and how ---------------------------------------------------------------

@dataclass
class Sandbox:
    root: Path
    env: dict

    def sh(self, script: str, cwd: str = ".") -> subprocess.CompletedProcess:
        return subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=self.root / cwd,
                              env=self.env, capture_output=True, text=True, timeout=GUARD_S)

    def json(self, path: str) -> dict:
        return json.loads((self.root / path).read_text())


@dataclass(frozen=True)
class Run:
    """How one block runs: the page, the block's first line, and what is checked."""

    page: str
    first: str
    #: (old, new) replacements that shorten the block; each must apply.
    shorten: tuple[tuple[str, str], ...] = ()
    #: Where the block runs, from the sandbox's root (a block that goes on from the
    #: page's block before it, after its `cd`).
    cwd: str = "."
    #: Commands run first, in the sandbox's root (what the block expects to exist).
    before: tuple[str, ...] = ()
    #: Python modules of the same page (by their first line) written into the
    #: sandbox under the name given, for a block that uses them.
    modules: tuple[tuple[str, str], ...] = ()
    #: The block's last lines that are its output, not commands.
    output_lines: int = 0
    #: For a Python block: lines run after it, printing what `check` reads.
    then: str = ""
    exit_code: int = 0
    check: Callable[[Sandbox, subprocess.CompletedProcess, Block], None] | None = None


# Checks of what the commands print and write, against what the pages say.

def _version_is_the_comment(box, run, block):
    shown = block.text.split("#", 1)[1].strip()          # "hri-sim 0.1.0"
    assert run.stdout.strip() == shown


def _mpc_line_is_the_one_shown(box, run, block):
    shown = json.loads(block.text.strip().splitlines()[-1])
    got = json.loads(run.stdout.strip())
    assert got.keys() == shown.keys()
    assert got["robot_gaze"] == shown["robot_gaze"]
    assert got["cost"] == pytest.approx(shown["cost"], rel=1e-9)
    assert got["solve_ms"] > 0                               # a time: not compared


def _a_session(out: str, **expected):
    def check(box, run, block):
        summary = box.json(f"{out}/summary.json")
        for key, value in expected.items():
            assert summary[key] == value, key
        assert (box.root / out / "session.rrd").stat().st_size > 0
    return check


def _camera_session(box, run, block):
    summary = box.json("logs/seen/summary.json")
    assert summary["perception"] == "camera" and summary["perception_camera"] == "shoulder"
    assert 0 <= summary["perception_accuracy_previous_step"] <= 1


def _inspect_reads_it_back(box, run, block):
    assert "10.0 s simulated" in run.stdout, run.stdout
    assert re.search(r"^\s+goal\s+connection$", run.stdout, re.M), run.stdout


def _files_written(out: str, files: tuple[str, ...]):
    def check(box, run, block):
        for name in files:
            assert (box.root / out / name).stat().st_size > 0, name
    return check


def _a_study(out: str, rows: int, files: tuple[str, ...]):
    def check(box, run, block):
        for name in files:
            assert (box.root / out / name).is_file(), name
        with open(box.root / out / "participants.csv") as f:
            assert len(list(csv.DictReader(f))) == rows
    return check


def _a_power_analysis(out: str, sizes: tuple[int, ...]):
    def check(box, run, block):
        for name in ("power.json", "power.png", "power.svg", "report.md"):
            assert (box.root / out / name).is_file(), name
        document = json.loads((box.root / out / "power.json").read_text())
        assert [s["n"] for s in document["sizes"]] == list(sizes)
    return check


def _replay_reproduces_every_decision(box, run, block):
    page = (REPO / block.page).read_text()
    assert "reproduce **all 6,137 decisions of the\n12 regular logs**" in page
    assert "agreement: 1.0000 over 6137 decisions" in run.stdout, run.stdout


def _fitted_rates_are_the_table(box, run, block):
    """The page's table of the 12 logs and its population figures, from this run."""
    fitted = json.loads(run.stdout)
    page = (REPO / block.page).read_text()
    rows = re.findall(r"^\| (\d+-\d+-\d+) \| (\w+) \| ([\d.]+) % \| ([\d.]+) \[([\d.]+), ([\d.]+)\] \| "
                      r"([\d.]+) \[([\d.]+), ([\d.]+)\] \| ([\d.]+) / ([\d.]+) \|$", page, re.M)
    assert len(rows) == len(fitted["logs"]) == 12
    by_name = {Path(log["source"]).stem.split("_", 1)[1]: log for log in fitted["logs"]}
    for name, _goal, looking, away, away_lo, away_hi, back, back_lo, back_hi, dwell_look, dwell_away in rows:
        log = by_name[name]
        assert f"{100 * log['fraction_looking']:.1f}" == looking, name
        assert [f"{v:.3f}" for v in (log["look_away"]["rate"], *log["look_away"]["ci95"])] == \
            [away, away_lo, away_hi], name
        assert [f"{v:.3f}" for v in (log["look_back"]["rate"], *log["look_back"]["ci95"])] == \
            [back, back_lo, back_hi], name
        assert [f"{log['mean_look_s']:.1f}", f"{log['mean_away_s']:.1f}"] == [dwell_look, dwell_away], name
    population = fitted["population"]
    (va, cab), (_, vb) = population["log_cov"]
    median = population["medians"]
    shown = (f"median look-away {median['look_away_rate']:.3f} /s, look-back "
             f"{median['look_back_rate']:.3f} /s, log-SDs {math.sqrt(va):.2f} and "
             f"{math.sqrt(vb):.2f}, correlation of the log-rates {cab / math.sqrt(va * vb):.2f}")
    assert shown in " ".join(page.split())
    written = box.json("tests/fixtures/mpc_hri_2016/population.json")
    assert (written["format"], written["model"]) == ("hri-sim population/2", "markov")


def _validate_writes_its_files(box, run, block):
    out = box.root / "tests/fixtures/mpc_hri_2016/logs/validate"
    for name in ("validate.json", "validate.png", "verdict.md"):
        assert (out / name).is_file(), name
    assert len(json.loads((out / "validate.json").read_text())["logs"]) == 12


def _assist_and_its_benchmark(box, run, block):
    out = box.root / "logs/assist-b"
    for name in ("trajectory.csv", "summary.json", "assist.png", "assist.rrd"):
        assert (out / name).is_file(), name
    assert len(re.findall(r"^case [ab], (paper|original-code) +median", run.stdout, re.M)) == 4, run.stdout


def _the_robot_refusal_is_the_line_shown(box, run, block):
    assert run.stderr.strip() == block.text.strip().splitlines()[-1]
    assert not (box.root / "logs/robot-nobody").exists()


def _the_frame_is_the_size_shown(box, run, block):
    shown = re.search(r"# (\d+) x (\d+) x (\d+)", block.text).groups()
    assert run.stdout.strip().splitlines()[-1] == "(%s, %s, %s)" % shown


def _the_batch_is_the_size_shown(box, run, block):
    n = int(re.search(r"EyeContactBatchEnv\((\d+)", block.text).group(1))
    shown = re.search(r"# \((\d+), (\d+)\)", block.text).groups()
    assert run.stdout.strip().splitlines()[-1] == f"({shown[0]}, {shown[1]}) [0, 1, 2] ({n},)"


#: Every block that is run, with its shortening. The full sizes take minutes of CPU
#: (a 48-participant physics study, 200 sessions per log in validate, 30 s runs of
#: SCIP); these keep the whole file near a minute.
RUNS = (
    Run("docs/getting-started.md", "hri-sim --version                              # hri-sim 0.1.0",
        check=_version_is_the_comment),
    Run("docs/sessions.md",
        ".venv/bin/hri-sim session --goal connection --seconds 90 --seed 0 --out logs/my-session",
        shorten=(("--seconds 90", "--seconds 2"),),
        check=_a_session("logs/my-session", goal="connection", seed=0, policy="mpc")),
    Run("docs/perception.md",
        ".venv/bin/hri-sim session --perception camera --perception-camera shoulder "
        "--appearance varied --out logs/seen",
        shorten=(("--out logs/seen", "--seconds 2 --out logs/seen"),),
        check=_camera_session),
    Run("docs/recordings.md", ".venv/bin/hri-sim inspect logs/session-connection-0/session.rrd",
        before=(".venv/bin/hri-sim session --kinematic --seconds 10",),
        check=_inspect_reads_it_back),
    Run("docs/studies.md",
        ".venv/bin/hri-sim study --participants 48 --conditions connection,awkward --seconds 60-90 "
        "--seed 0 --out logs/study-0",
        shorten=(("--participants 48", "--participants 4"), ("--seconds 60-90", "--seconds 2-3")),
        check=_a_study("logs/study-0", 4, ("summary.json", "gaze.png", "report.md"))),
    Run("docs/cluster.md",
        ".venv/bin/hri-sim study --participants 48 --kinematic --engine ray --seed 0 "
        "--out logs/study-ray",
        shorten=(("--participants 48", "--participants 4 --seconds 2-3"),),
        check=_a_study("logs/study-ray", 4, ("summary.json", "gaze.png", "report.md"))),
    Run("docs/power.md",
        ".venv/bin/hri-sim power --compare mpc --conditions connection,awkward --design between \\",
        shorten=(("--n 8,12,16,24,32,48,64,96", "--n 4,8"), ("--replicates 1000", "--replicates 20"),
                 ("--kinematic", "--kinematic --seconds 10-15")),
        check=_a_power_analysis("logs/power-0", (4, 8))),
    Run("docs/motion.md", ".venv/bin/hri-sim bench motion --seconds 90 --runs 5 --out logs/motion",
        shorten=(("--seconds 90", "--seconds 4"), ("--runs 5", "--runs 1")),
        check=_files_written("logs/motion", ("motion.png", "motion.svg"))),
    Run("docs/policies.md", ".venv/bin/hri-sim session --kinematic --policy aversion --goal connection",
        check=_a_session("logs/session-connection-0", policy="aversion", kinematic=True)),
    Run("docs/policies.md", "PYTHONPATH=. .venv/bin/hri-sim session --kinematic --policy my_policy:make",
        modules=(("# my_policy.py: look back while the person looks, but never longer than 2 s at a time",
                  "my_policy.py"),),
        check=_a_session("logs/session-connection-0", policy="my_policy:make")),
    Run("docs/policies.md",
        ".venv/bin/hri-sim study --policies mpc,mpc-aware,aversion,reciprocate,random \\",
        shorten=(("--participants 48", "--participants 2"), ("--seconds 60-90", "--seconds 2-3")),
        check=_a_study("logs/policies-0", 2 * 5, ("summary.json", "policies.png", "report.md"))),
    Run("docs/model.md",
        "echo '{\"connection\": 40, \"awkwardness\": 5, \"duration\": 1.0, \"threshold\": 6.3, "
        "\"human_gaze\": 1, \"switched\": 0}' \\",
        output_lines=1, check=_mpc_line_is_the_one_shown),
    Run("docs/logs.md", "cd tests/fixtures/mpc_hri_2016",
        shorten=(("[--backend exact|miqp]", "--backend exact"),),
        check=_replay_reproduces_every_decision),
    Run("docs/participants.md", "cd tests/fixtures/mpc_hri_2016",
        shorten=(("[--json]", "--json"),),
        check=_fitted_rates_are_the_table),
    Run("docs/participants.md",
        f"../../../.venv/bin/hri-sim validate {REGULAR} [--sessions 200] [--seed 0] "
        "[--out logs/validate]",
        cwd="tests/fixtures/mpc_hri_2016",
        shorten=(("[--sessions 200]", "--sessions 20"), ("[--seed 0]", "--seed 0"),
                 ("[--out logs/validate]", "--out logs/validate")),
        check=_validate_writes_its_files),
    Run("docs/assist.md",
        ".venv/bin/hri-sim assist --case a|b [--preset paper|original-code] [--seconds 10] [--out DIR]",
        shorten=(("--case a|b [--preset paper|original-code] [--seconds 10] [--out DIR]",
                  "--case b --preset original-code --seconds 2 --out logs/assist-b"),
                 ("bench assist        # 30 s runs", "bench assist --seconds 1  # 30 s runs")),
        check=_assist_and_its_benchmark),
    Run("docs/robots.md", "hri-sim robot --url http://127.0.0.1:9 --seconds 5 --out logs/robot-nobody",
        output_lines=1, exit_code=2, check=_the_robot_refusal_is_the_line_shown),
    Run("docs/environments.md", "import gymnasium", then="print(frame.shape)\n",
        check=_the_frame_is_the_size_shown),
    Run("docs/environments.md", "from hri_sim.envs.batch import EyeContactBatchEnv",
        then="print(obs.shape, info['session_seed'][:3].tolist(), rewards.shape)\n",
        check=_the_batch_is_the_size_shown),
)

#: Python examples that are modules, run through the command of their page that uses
#: them (RUNS' `modules`) rather than alone.
MODULES = {(run.page, first) for run in RUNS for first, _ in run.modules}

#: Pages with commands, and how many of their blocks at least are run.
MIN_RUNS = {"docs/getting-started.md": 1, "docs/sessions.md": 1, "docs/perception.md": 1,
            "docs/recordings.md": 1, "docs/studies.md": 1, "docs/power.md": 1, "docs/policies.md": 4,
            "docs/model.md": 1, "docs/logs.md": 1, "docs/participants.md": 2,
            "docs/assist.md": 1, "docs/environments.md": 2, "docs/robots.md": 1,
            "docs/motion.md": 1, "docs/cluster.md": 1}


def _run_for(block: Block, runs=RUNS) -> Run | None:
    return next((r for r in runs if r.page == block.page and r.first == block.first), None)


def problems(blocks: list[Block], runs=RUNS, modules=None) -> list[str]:
    """What is wrong with the blocks: one line each (none: every block is decided)."""
    modules = {(r.page, first) for r in runs for first, _ in r.modules} if modules is None else modules
    out = []
    for block in blocks:
        if block.marker and block.marker.startswith("<!-- not run") and block.not_run_reason is None:
            out.append(f"{block.page}:{block.line}: a malformed marker {block.marker!r}")
            continue
        if not needs_a_decision(block):
            continue
        run = _run_for(block, runs) or ((block.page, block.first) in modules or None)
        reason = block.not_run_reason
        if reason is not None and run:
            out.append(f"{block.page}:{block.line}: marked not run, but tests/test_docs.py runs it")
        elif reason is not None and len(reason) < 10:
            out.append(f"{block.page}:{block.line}: says it is not run without saying why")
        elif reason is None and not run:
            out.append(f"{block.page}:{block.line}: a command block ({block.first!r}) that "
                       "tests/test_docs.py does not run and that is not marked "
                       "<!-- not run: why --> on the line before it")
    keys = {(b.page, b.first) for b in blocks}
    for run in runs:
        if (run.page, run.first) not in keys:
            out.append(f"{run.page}: no block starts with {run.first!r} (RUNS is out of date)")
        for first, _ in run.modules:
            if (run.page, first) not in keys:
                out.append(f"{run.page}: no Python block starts with {first!r}")
    return out


def all_blocks() -> list[Block]:
    return [b for page in PAGES for b in blocks_of((REPO / page).read_text(), page)]


# --- the decisions ------------------------------------------------------------------------

def test_every_command_block_is_run_or_marked_not_run():
    blocks = all_blocks()
    decided = [b for b in blocks if needs_a_decision(b)]
    assert len(decided) >= 20, f"only {len(decided)} command blocks found: is the parser broken?"
    assert problems(blocks) == []
    run = [b for b in decided if b.not_run_reason is None]
    assert len(run) == len(RUNS) + len(MODULES)
    for page, least in MIN_RUNS.items():
        assert sum(b.page == page for b in run) >= least, page
    # Every page whose blocks are all marked is one of these: nothing else has commands.
    assert {b.page for b in decided} - set(MIN_RUNS) <= {"README.md", "docs/index.md"}


def test_every_command_family_is_run():
    blocks = {(b.page, b.first): b for b in all_blocks()}
    run_text = "\n".join(blocks[(r.page, r.first)].text for r in RUNS if (r.page, r.first) in blocks)
    assert FAMILIES <= set(re.findall(r"hri-sim ([a-z][a-z-]*)", run_text))


SYNTHETIC = textwrap.dedent("""\
    # A page

    <!-- not run: opens a viewer window -->
    ```sh
    .venv/bin/rerun
    ```

    ```sh
    .venv/bin/hri-sim study --participants 480
    ```

    ```
    hri-sim replay a.txt
    ```

    ```
    controllers/    not a command
    ```

    <!-- not run -->
    ```bash
    make test
    ```

    <!-- not run: x -->
    ```console
    make run
    ```

    ```python
    print("an example")
    ```

    <!-- example policy: p.py -->
    ````sh
    ```
    hri-sim session
    ````
    """)


def test_the_check_refuses_an_unmarked_block_that_is_not_run():
    blocks = blocks_of(SYNTHETIC, "docs/synthetic.md")
    assert [(b.line, b.lang, b.first) for b in blocks] == [
        (4, "sh", ".venv/bin/rerun"), (8, "sh", ".venv/bin/hri-sim study --participants 480"),
        (12, "", "hri-sim replay a.txt"), (16, "", "controllers/    not a command"),
        (21, "bash", "make test"), (26, "console", "make run"), (30, "python", 'print("an example")'),
        (35, "sh", "```")]
    assert [is_command(b) for b in blocks] == [True, True, True, False, True, True, False, True]
    found = problems(blocks, runs=())
    assert [line.split(":")[1] for line in found] == ["8", "12", "21", "26", "30", "35"]
    assert "not marked <!-- not run: why -->" in found[0]
    assert "malformed marker" in found[2] and "without saying why" in found[3]
    assert "without saying why" in problems(blocks_of("<!-- not run: -->\n```sh\nmake\n```\n", "p.md"),
                                            runs=())[0]
    # Run, the unmarked ones pass; a stale entry or a marked block that is also run does not.
    runs = (Run("docs/synthetic.md", ".venv/bin/hri-sim study --participants 480"),
            Run("docs/synthetic.md", "hri-sim replay a.txt"),
            Run("docs/synthetic.md", 'print("an example")'),
            Run("docs/synthetic.md", "```"))
    assert [line.split(":")[1] for line in problems(blocks, runs=runs)] == ["21", "26"]
    stale = runs + (Run("docs/synthetic.md", "hri-sim gone"), Run("docs/synthetic.md", ".venv/bin/rerun"))
    found = problems(blocks, runs=stale)
    assert any("marked not run, but" in line for line in found)
    assert any("RUNS is out of date" in line for line in found)
    # The same text with the unmarked study appended to a real page fails the real check.
    page = (REPO / "docs/studies.md").read_text() + "\n```sh\n.venv/bin/hri-sim study --seconds 600\n```\n"
    assert any("does not run" in line for line in problems(blocks_of(page, "docs/studies.md")))


# --- the runs -----------------------------------------------------------------------------

def _shim(path: Path, script: str) -> None:
    path.write_text(script)
    path.chmod(path.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)


@pytest.fixture
def sandbox(tmp_path) -> Sandbox:
    """A folder laid out like this checkout, where `hri-sim` is this checkout's."""
    bin_ = tmp_path / ".venv" / "bin"
    bin_.mkdir(parents=True)
    path = f'export PYTHONPATH="{REPO}${{PYTHONPATH:+:$PYTHONPATH}}"\n'
    _shim(bin_ / "hri-sim", f'#!/bin/sh\n{path}exec "{sys.executable}" -m hri_sim.cli "$@"\n')
    _shim(bin_ / "python", f'#!/bin/sh\n{path}exec "{sys.executable}" "$@"\n')
    (tmp_path / "tests" / "fixtures").mkdir(parents=True)
    shutil.copytree(LOG_DIR, tmp_path / "tests" / "fixtures" / LOG_DIR.name)
    (tmp_path / "logs").mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(PATH=f"{bin_}{os.pathsep}{env.get('PATH', '')}", MUJOCO_GL="egl")
    return Sandbox(tmp_path, env)


def _shortened(block: Block, run: Run) -> str:
    text = block.text
    for old, new in run.shorten:
        assert old in text, f"{block.page}:{block.line}: the shortening {old!r} no longer applies"
        text = text.replace(old, new)
    if run.output_lines:
        text = "\n".join(text.rstrip("\n").splitlines()[:-run.output_lines]) + "\n"
    return text


@pytest.mark.parametrize("run", RUNS, ids=lambda r: f"{r.page.removeprefix('docs/')}:{r.first[:40]}")
def test_a_documented_command_runs(run, sandbox):
    blocks = [b for b in blocks_of((REPO / run.page).read_text(), run.page) if b.first == run.first]
    assert len(blocks) == 1, f"{run.page}: {len(blocks)} blocks start with {run.first!r}"
    block = blocks[0]
    assert block.not_run_reason is None
    page_blocks = blocks_of((REPO / run.page).read_text(), run.page)
    for first, name in run.modules:
        (sandbox.root / name).write_text(next(b.text for b in page_blocks if b.first == first))
    for command in run.before:
        done = sandbox.sh(command)
        assert done.returncode == 0, done.stderr
    text = _shortened(block, run)
    if block.lang == "python":
        (sandbox.root / "example.py").write_text(text + run.then)
        result = sandbox.sh("python example.py", run.cwd)
    else:
        result = sandbox.sh(text, run.cwd)
    assert result.returncode == run.exit_code, f"{text}\n{result.stdout[-2000:]}\n{result.stderr[-4000:]}"
    assert "Traceback" not in result.stderr, result.stderr
    if run.check:
        run.check(sandbox, result, block)
