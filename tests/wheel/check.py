"""Installs the built wheel into a fresh venv per CPython and runs the smoke suite there.

``make test-wheel`` runs this after ``make wheel``. For each CPython from 3.11 that the
machine has (on ``PATH`` as ``python3.X``, or under pyenv's root), it

1. makes a venv in a temporary directory, outside the source tree;
2. installs ``dist/*.whl`` with pip (its dependencies from PyPI; pip may not build
   anything: ``--only-binary :all:``), and times the install;
3. runs ``smoke.py`` with ``python -I`` (no current directory, no ``PYTHONPATH``) from
   an empty directory, with a ``PATH`` of the venv and the system's directories only,
   so that neither ``cargo`` nor the source tree's ``python/`` folder can be reached.

It also checks that the sdist beside the wheel is complete: pip builds a wheel from it
(``--no-deps``, sharing this tree's ``target/`` so that only our two crates compile)
with the same files and the same tag. The summary table goes to stdout and, with
``--markdown``, to a file.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SMOKE = Path(__file__).with_name("smoke.py")
MINORS = range(11, 15)
#: The directories a user's shell has without a Rust toolchain (rustup lives in ~/.cargo).
SYSTEM_PATH = ["/usr/local/bin", "/usr/bin", "/bin"]


@dataclass
class Outcome:
    python: str
    install_s: float
    passed: bool


def find_interpreters() -> list[Path]:
    """Every CPython 3.11+ the machine has, one per minor version."""
    found = []
    pyenv_versions = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"
    for minor in MINORS:
        name = f"python3.{minor}"
        candidates = sorted(pyenv_versions.glob(f"3.{minor}.*/bin/{name}"), reverse=True)
        candidates += [Path(d) / name for d in os.environ.get("PATH", "").split(os.pathsep)]
        for candidate in candidates:
            if runs(candidate):
                found.append(candidate)
                break
    return found


def runs(python: Path) -> bool:
    if not python.is_file():
        return False
    probe = subprocess.run([python, "-c", "import venv"], capture_output=True, check=False)
    return probe.returncode == 0


def only_file(pattern: str) -> Path:
    matches = sorted((REPO / "dist").glob(pattern))
    if len(matches) != 1:
        sys.exit(f"expected one {pattern} in dist/ (run `make wheel`), found {len(matches)}")
    return matches[0]


def clean_env(venv: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env.pop("PYENV_VERSION", None)
    env["PATH"] = os.pathsep.join([str(venv / "bin"), *SYSTEM_PATH])
    return env


def install_and_smoke(python: Path, wheel: Path, scratch: Path) -> Outcome:
    venv = scratch / f"venv-{python.name}"
    subprocess.run([python, "-m", "venv", venv], check=True)
    env = clean_env(venv)
    pip = [venv / "bin" / "python", "-m", "pip", "--disable-pip-version-check", "--quiet"]
    start = time.perf_counter()
    subprocess.run([*pip, "install", "--only-binary", ":all:", wheel], env=env, check=True)
    install_s = time.perf_counter() - start
    # The suite runs as a copy in the scratch directory, from an empty one: nothing of
    # the source tree is on sys.path.
    smoke_copy = scratch / "smoke.py"
    smoke_copy.write_text(SMOKE.read_text())
    empty = scratch / f"cwd-{python.name}"
    empty.mkdir()
    command = [venv / "bin" / "python", "-I", smoke_copy]
    smoke = subprocess.run(command, cwd=empty, env=env, check=False)
    return Outcome(python.name, install_s, smoke.returncode == 0)


def sdist_builds_the_same_wheel(sdist: Path, wheel: Path, scratch: Path) -> bool:
    out = scratch / "from-sdist"
    env = {**os.environ, "CARGO_TARGET_DIR": str(REPO / "target")}
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", out, sdist],
        env=env,
        check=True,
    )
    rebuilt = only_wheel_in(out)
    # pip's build skips maturin's manylinux check, so its platform tag is plain `linux`.
    same_tag = python_tags(rebuilt) == python_tags(wheel)
    same_files = wheel_files(rebuilt) == wheel_files(wheel)
    print(f"sdist: {sdist.name} builds {rebuilt.name}: same tags {same_tag}, files {same_files}")
    return same_tag and same_files


def python_tags(wheel: Path) -> tuple[str, ...]:
    """Name, version, Python and ABI tags of a wheel's file name (the platform tag aside)."""
    return tuple(wheel.name.split("-")[:4])


def only_wheel_in(folder: Path) -> Path:
    (wheel,) = folder.glob("*.whl")
    return wheel


def wheel_files(wheel: Path) -> set[str]:
    with zipfile.ZipFile(wheel) as archive:
        return set(archive.namelist())


def summary(wheel: Path, outcomes: list[Outcome], sdist_ok: bool | None) -> str:
    """The markdown summary: the wheel, each CPython's install time and result, the sdist."""
    size_mb = wheel.stat().st_size / 1e6
    build_s = REPO / "dist" / ".build_s"
    built_in = f", built in {float(build_s.read_text()):.0f} s" if build_s.exists() else ""
    lines = [
        f"wheel: `{wheel.name}`, {size_mb:.1f} MB{built_in} (wheel and sdist, `make wheel`)",
        "",
        "| CPython | pip install of the wheel / s | smoke suite |",
        "|---|---|---|",
    ]
    lines += [
        f"| {o.python} | {o.install_s:.1f} | {'passed' if o.passed else 'FAILED'} |"
        for o in outcomes
    ]
    tried = {o.python for o in outcomes}
    missing = [f"python3.{m}" for m in MINORS if f"python3.{m}" not in tried]
    if missing:
        lines += ["", f"Not on this machine, so not tried: {', '.join(missing)}."]
    if sdist_ok is not None:
        lines += ["", f"sdist builds the same wheel: {'yes' if sdist_ok else 'NO'}"]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", type=Path, help="also write the summary table here")
    parser.add_argument("--skip-sdist", action="store_true", help="do not rebuild from the sdist")
    args = parser.parse_args()
    wheel = only_file("*.whl")
    interpreters = find_interpreters()
    print("CPythons found:", ", ".join(str(p) for p in interpreters))
    with tempfile.TemporaryDirectory(prefix="hexapod-wheel-") as tmp:
        scratch = Path(tmp)
        outcomes = [install_and_smoke(python, wheel, scratch) for python in interpreters]
        sdist_ok = None
        if not args.skip_sdist:
            sdist_ok = sdist_builds_the_same_wheel(only_file("*.tar.gz"), wheel, scratch)
    table = summary(wheel, outcomes, sdist_ok)
    print(table)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(table)
    if not interpreters or not all(o.passed for o in outcomes) or sdist_ok is False:
        sys.exit("the installed wheel failed (see above)")


if __name__ == "__main__":
    main()
