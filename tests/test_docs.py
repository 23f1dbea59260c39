"""The docs' generated tables are current, name every task once, and link to what exists.

The README's tasks table and docs/RESULTS.md's per-task tables are written by
docs/tables.py from docs/results.toml and the package's task list; these tests fail
when a task is added or renamed without its row, when a table was edited by hand or
not regenerated, and when a link or a path in the docs points at nothing.
"""

from __future__ import annotations

import glob
import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType

import gymnasium
import pytest

import hexapod_gym

ROOT = Path(__file__).resolve().parent.parent
DOCS = [
    ROOT / "README.md",
    ROOT / "CHANGELOG.md",
    ROOT / "docs" / "RESULTS.md",
    ROOT / "docs" / "BENCHMARKS.md",
    *sorted((ROOT / "docs" / "experiments").glob("*.md")),
]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```.*?^```", re.MULTILINE | re.DOTALL)
#: Backticked repository paths in the README (``configs/...``, ``env-core/src/...``), not
#: Gymnasium ids (``hexapod_gym/Stairs-v2``).
REPO_PATH = re.compile(
    r"`((?!hexapod_gym/[A-Z])(?:configs|env-core|hexapod_gym|baselines|tests|docs)/[^`\s]*)`"
)


def _tables() -> ModuleType:
    spec = importlib.util.spec_from_file_location("docs_tables", ROOT / "docs" / "tables.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


tables = _tables()


def _block(text: str, name: str) -> str:
    start, end = f"<!-- {name}:start -->", f"<!-- {name}:end -->"
    return text.split(start, 1)[1].split(end, 1)[0]


def _slugs(markdown: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces as hyphens."""
    slugs: set[str] = set()
    for line in FENCE.sub("", markdown).splitlines():
        if not line.startswith("#"):
            continue
        slug = re.sub(r"[^\w\- ]", "", line.lstrip("#").strip().lower()).replace(" ", "-")
        unique, n = slug, 0
        while unique in slugs:
            n += 1
            unique = f"{slug}-{n}"
        slugs.add(unique)
    return slugs


def test_the_generated_tables_are_current() -> None:
    """The README's and RESULTS.md's blocks are what docs/tables.py writes now."""
    wanted = tables.render(tables.load(), tables.package_tasks())
    for path, text in wanted.items():
        assert path.read_text() == text, (
            f"{path.relative_to(ROOT)} seems outdated: run python docs/tables.py"
        )


def test_every_registered_task_is_in_the_tasks_table_once() -> None:
    """One row per Gymnasium id the package registers, and one results table per task."""
    registered = {env_id for env_id in gymnasium.registry if env_id.startswith("hexapod_gym/")}
    assert registered == set(hexapod_gym.ENV_IDS.values())
    block = _block((ROOT / "README.md").read_text(), "tasks-table")
    for env_id in registered:
        assert block.count(f"`{env_id}`") == 1, env_id
    assert set(tables.load()) == set(hexapod_gym.TASKS)
    results = (ROOT / "docs" / "RESULTS.md").read_text()
    for task in hexapod_gym.TASKS:
        assert f"<!-- results:{task}:start -->" in results, task


def test_every_task_has_a_gait_row_and_its_best_row_a_recipe() -> None:
    """The README's cells resolve: the gait's rows exist, the best row says how to run it."""
    for task, table in tables.load().items():
        keys = [row["key"] for row in table["rows"]]
        assert len(keys) == len(set(keys)), task
        assert table["gait"] and set(table["gait"]) <= set(keys), task
        if "best" in table:
            best = next(row for row in table["rows"] if row["key"] == table["best"])
            assert "command" in best and "recipe" in best, task
        for row in table["rows"]:
            assert row["success"], (task, row["key"])
            assert all(0 <= value <= 100 for value in row["success"]), (task, row["key"])


@pytest.mark.parametrize("path", DOCS, ids=lambda path: str(path.relative_to(ROOT)))
def test_every_link_points_at_a_file_and_heading_that_exist(path: Path) -> None:
    """Relative links (and their #anchors) in the README, changelog and docs resolve."""
    text = FENCE.sub("", path.read_text())
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue  # https:, mailto:
        file, _, anchor = target.partition("#")
        linked = (path.parent / file).resolve() if file else path
        assert linked.exists(), f"{path.name}: {target} does not exist"
        if anchor:
            assert linked.suffix == ".md", f"{path.name}: {target}"
            assert anchor in _slugs(linked.read_text()), f"{path.name}: no heading #{anchor}"


def test_every_repository_path_in_the_readme_exists() -> None:
    """Backticked paths such as `env-core/src/physics/` name files or folders that exist."""
    readme = (ROOT / "README.md").read_text()
    paths = set(REPO_PATH.findall(readme))
    assert paths, "no repository paths found"
    for name in paths - {name for name in paths if "<" in name}:  # not placeholders
        assert glob.glob(str(ROOT / name)), f"README.md: `{name}` does not exist"


def test_the_readme_example_is_python() -> None:
    """The first screen's ten lines parse (running them trains PPO: too slow for a test)."""
    readme = (ROOT / "README.md").read_text()
    example = readme.split("```python\n", 1)[1].split("```", 1)[0]
    compile(example, "README.md", "exec")
    assert len(example.strip().splitlines()) <= 10
