"""Mutation testing of the sans-IO core: ``make mutation [MODULES="laws plant"]``.

For each module of ``modules.toml`` this lays out a scratch tree in ``out/mutation/<module>/``
(that package's source under ``src/``, a copy of ``tests/`` and ``pytest.ini``), runs mutmut
there with one worker and a time bound, and writes ``out/mutation/report.md`` (and
``report.json``): per module the mutants killed, surviving, timed out and without tests, the
equivalent ones (``equivalent.toml``, each with its reason) and the score

    score = killed / (all mutants - equivalent)      (timeouts count as killed)

Nothing here runs in ``make test``: a run costs minutes per module on this machine.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
OUT = ROOT / "out" / "mutation"
MUTMUT = [sys.executable, "-m", "mutmut"]
_LINE = re.compile(r"^\s*(\S+): (.+)$")


def _layout(name: str, mod: dict) -> Path:
    work = OUT / name
    shutil.rmtree(work, ignore_errors=True)
    src = ROOT / mod["package"] / "src" / "arcdrive" / mod["package"]
    shutil.copytree(src, work / "src" / "arcdrive" / mod["package"],
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "tests", work / "tests", ignore=shutil.ignore_patterns(
        "__pycache__", ".hypothesis", "mutation"))
    shutil.copy2(ROOT / "pytest.ini", work / "pytest.ini")
    lines = ["[mutmut]", "source_paths = src", "only_mutate ="]
    lines += [f"    src/arcdrive/{mod['package']}/{f}" for f in mod["files"]]
    lines += ["pytest_add_cli_args_test_selection ="] + [f"    {t}" for t in mod["tests"]]
    lines += ["pytest_add_cli_args =", "    -p", "    no:randomly", "    -p", "    no:cacheprovider"]
    lines += ["use_git_change_detection = false", "track_dependencies = false", ""]
    (work / "setup.cfg").write_text("\n".join(lines))
    return work


def _results(work: Path) -> dict[str, str]:
    out = subprocess.run(MUTMUT + ["results", "--all", "true"], cwd=work, capture_output=True,
                         text=True, check=False).stdout
    return {m.group(1): m.group(2).strip() for line in out.splitlines() if (m := _LINE.match(line))}


def _diff(work: Path, mutant: str) -> str:
    out = subprocess.run(MUTMUT + ["show", mutant], cwd=work, capture_output=True, text=True,
                         check=False).stdout
    return "\n".join(line for line in out.splitlines()
                     if line[:1] in "+-" and not line.startswith(("+++", "---")))


def run_module(name: str, mod: dict, equivalent: dict[str, str], limit_s: float) -> dict:
    work = _layout(name, mod)
    t0 = time.monotonic()
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    try:
        proc = subprocess.run(MUTMUT + ["run", "--max-children", "1"], cwd=work, env=env,
                              capture_output=True, text=True, timeout=limit_s, check=False)
        finished, tail = proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    except subprocess.TimeoutExpired:
        finished, tail = False, f"stopped after {limit_s:.0f} s"
    elapsed = time.monotonic() - t0
    status = _results(work)
    counts: dict[str, int] = {}
    for s in status.values():
        counts[s] = counts.get(s, 0) + 1
    survivors = sorted(k for k, s in status.items() if s == "survived")
    equiv = [k for k in survivors if k in equivalent]
    alive = [k for k in survivors if k not in equivalent]
    killed = counts.get("killed", 0) + counts.get("timeout", 0)
    scored = len(status) - len(equiv)
    return {
        "module": name, "files": mod["files"], "tests": mod["tests"], "seconds": round(elapsed, 1),
        "finished": finished, "mutants": len(status), "counts": counts,
        "equivalent": {k: equivalent[k] for k in equiv}, "surviving": {k: _diff(work, k) for k in alive},
        "score": killed / scored if scored else None, "tail": "" if finished else tail,
    }


def _report(results: list[dict]) -> str:
    lines = ["# Mutation report (`make mutation`)", "",
             "| module | mutants | killed | equivalent | surviving | no tests / other | score | time |",
             "|---|---|---|---|---|---|---|---|"]
    for r in results:
        c = r["counts"]
        killed = c.get("killed", 0) + c.get("timeout", 0)
        other = r["mutants"] - killed - c.get("survived", 0)
        score = "–" if r["score"] is None else f"{100 * r['score']:.1f} %"
        lines.append(f"| {r['module']} | {r['mutants']} | {killed} | {len(r['equivalent'])} | "
                     f"{len(r['surviving'])} | {other} | {score} | {r['seconds']:.0f} s"
                     f"{'' if r['finished'] else ' (not finished)'} |")
    for r in results:
        lines += ["", f"## {r['module']}: {', '.join(r['files'])}", "",
                  f"tests: {' '.join(r['tests'])}; counts: {r['counts']}"]
        if r["tail"]:
            lines += ["", "```", r["tail"].strip(), "```"]
        if r["surviving"]:
            lines += ["", "Surviving (neither killed nor listed as equivalent):", ""]
            for k, d in r["surviving"].items():
                lines += [f"- `{k}`", "  ```diff", *("  " + x for x in d.splitlines()), "  ```"]
        if r["equivalent"]:
            lines += ["", "Equivalent (from `tests/mutation/equivalent.toml`):", ""]
            lines += [f"- `{k}`: {why}" for k, why in r["equivalent"].items()]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("modules", nargs="*", help="modules of modules.toml (default: all)")
    ap.add_argument("--limit-s", type=float, default=1800.0, help="time bound of one module's run")
    args = ap.parse_args(argv)
    modules = tomllib.loads((HERE / "modules.toml").read_text())
    equivalent = {k: v for m in tomllib.loads((HERE / "equivalent.toml").read_text()).values()
                  for k, v in m.items()}
    unknown = [m for m in args.modules if m not in modules]
    if unknown:
        print(f"unknown module(s) {', '.join(unknown)}; accepted: {', '.join(modules)}",
              file=sys.stderr)
        return 2
    OUT.mkdir(parents=True, exist_ok=True)
    report_json = OUT / "report.json"
    for name in args.modules or list(modules):
        r = run_module(name, modules[name], equivalent, args.limit_s)
        score = "–" if r["score"] is None else f"{100 * r['score']:.1f} %"
        print(f"{name}: {r['mutants']} mutants, score {score}, {len(r['surviving'])} surviving, "
              f"{r['seconds']:.0f} s{'' if r['finished'] else ' (not finished)'}", flush=True)
        # the other modules' rows as the report holds them now (another run may have added some)
        previous = json.loads(report_json.read_text()) if report_json.exists() else []
        results = {p["module"]: p for p in previous if p["module"] in modules}
        results[name] = r
        ordered = [results[m] for m in modules if m in results]
        report_json.write_text(json.dumps(ordered, indent=1))
        (OUT / "report.md").write_text(_report(ordered))
    print(f"report: {OUT / 'report.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
