"""``python -m feedfreq``: the study commands of ``cargo xtask`` through :class:`feedfreq.Study`.

    python -m feedfreq status experiments/table3.toml --scale quick
    python -m feedfreq reproduce experiments/table3.toml --scale quick --jobs 2
    python -m feedfreq reproduce crates/py/tests/data/study-nao2.toml \\
        --learner examples/python/numpy_cacla.py:make_agent --shard 0/4

``--learner`` names an agent factory (see ``feedfreq.learner``) as ``module:attribute`` or
``path/to/file.py:attribute``; without it the built-in CACLA+Var trains, exactly as ``cargo xtask
reproduce`` does. A shard trains its slice; the analysis runs once every run is in the folder.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys
from typing import Any, List, Optional, Tuple

from .study import Study


def _shard(text: str) -> Tuple[int, int]:
    k, sep, n = text.partition("/")
    if not sep or not k.isdigit() or not n.isdigit() or not 0 <= int(k) < int(n):
        raise argparse.ArgumentTypeError(f"--shard {text}: allowed is K/N with 0 <= K < N, e.g. 0/8 (K is 0-based, as SLURM_ARRAY_TASK_ID)")
    return int(k), int(n)


def _learner(text: str) -> Any:
    where, sep, attribute = text.rpartition(":")
    if not sep or not where or not attribute:
        raise SystemExit(f"--learner {text}: allowed is module:attribute or path/to/file.py:attribute")
    if where.endswith(".py"):
        if not os.path.isfile(where):
            raise SystemExit(f"--learner {text}: no file {where}")
        spec = importlib.util.spec_from_file_location(os.path.splitext(os.path.basename(where))[0], where)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # so that worker processes can unpickle the learner
        spec.loader.exec_module(module)
    else:
        try:
            module = importlib.import_module(where)
        except ImportError as e:
            raise SystemExit(f"--learner {text}: {e}") from None
    try:
        return getattr(module, attribute)
    except AttributeError:
        raise SystemExit(f"--learner {text}: {where} has no attribute {attribute}") from None


def _status(study: Study, shard: Optional[Tuple[int, int]]) -> None:
    s = study.status(shard)
    who = "CACLA+Var" if study.learner is None else " ".join(study.learner)
    print(f"{study.name} ({study.scale} scale, learner {who}): {s['runs']} runs -> {s['folder']}")
    for g in s["groups"]:
        print(
            f"  {g['condition']:<14} L={g['schedule']:<6} finished {g['finished']:>3}  archived {g['archived']:>3}  "
            f"shared {g['shared']:>3}  to train {g['to_train']:>3}"
        )
    print(f"to train: {s['to_train']} of {s['runs']}")


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m feedfreq", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    for name, text in (("status", "where a study's runs stand"), ("reproduce", "train what is missing, then analyse")):
        p = commands.add_parser(name, help=text)
        p.add_argument("spec", help="a spec file, e.g. experiments/table3.toml")
        p.add_argument("--scale", default="paper", choices=["paper", "quick"])
        p.add_argument("--results", default="results", help="the results folder (default: results)")
        p.add_argument("--root", default=None, help="the working tree (default: found above the spec)")
        p.add_argument("--shard", type=_shard, default=None, metavar="K/N")
        if name == "reproduce":
            p.add_argument("--jobs", type=int, default=0, help="threads or processes (0: all cores)")
            p.add_argument("--learner", default=None, metavar="MODULE:ATTR", help="a Python agent factory (default: the built-in CACLA+Var)")
            p.add_argument("--no-train", action="store_true", help="fail if a run is missing")
            p.add_argument("--fresh", action="store_true", help="start afresh if the folder holds another spec's or learner's runs")
    args = parser.parse_args(argv)
    try:
        study = Study(args.spec, scale=args.scale, results=args.results, root=args.root)
        if args.command == "status":
            _status(study, args.shard)
            return 0
        learner = None if args.learner is None else _learner(args.learner)
        outcome = study.run(learner=learner, jobs=args.jobs, shard=args.shard, fresh=args.fresh, no_train=args.no_train, progress=True)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{study.name}: trained {outcome['completed']} runs, {outcome['missing']} of the grid still missing")
    for path in outcome["outputs"] or []:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
