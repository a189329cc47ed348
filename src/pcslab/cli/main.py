"""``pcslab`` entry point: dispatch to the subcommands; user mistakes print one line, no traceback."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import sys

from pcslab import __version__

#: subcommand -> module with ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``
COMMANDS = {
    "lattice": "pcslab.cli.lattice",
    "compress": "pcslab.cli.compress",
    "size-effect": "pcslab.cli.size_effect",
    "cells": "pcslab.cli.cells",
    "culture": "pcslab.cli.culture",
    "sweep": "pcslab.cli.sweep",
    "optimize": "pcslab.cli.optimize",
    "calibrate": "pcslab.cli.calibrate",
    "demo": "pcslab.cli.demo",
    "import": "pcslab.cli.importer",
    "report": "pcslab.cli.report",
}


class OneLineParser(argparse.ArgumentParser):
    """argparse, with a mistake told in one line (its usage block is what ``--help`` is for)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="pcslab", description="In silico mechanobiology of porous collagen scaffolds.")
    parser.add_argument("--version", action="version", version=f"pcslab {__version__}")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="log solver details (steps, iterations, solver choices)"
    )
    parser.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="progress as plain lines, no bars (as when the output is not a terminal)",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module_name in COMMANDS.items():
        module = importlib.import_module(module_name)
        p = sub.add_parser(
            name, help=module.HELP.replace("%", "%%"), description=module.HELP
        )  # argparse %-formats help
        module.add_arguments(p)
        p.set_defaults(_run=module.run, _parser=p)
    return parser


def _cut_long_words(message: str, longest: int = 100) -> str:
    """A message whose echoed values are cut (a 100 kB value would make a 100 kB line)."""
    import re

    return re.sub(rf"\S{{{longest},}}", lambda m: m.group()[: longest - 25] + " ... " + m.group()[-20:], message)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    args._argv = list(sys.argv[1:] if argv is None else argv)  # the command line, for the run's report
    if extra:  # named by the subcommand they were given to
        args._parser.error(f"unrecognized arguments: {' '.join(extra)}")
    from pcslab import mpi
    from pcslab.errors import InputError, ModelError

    try:
        root = mpi.is_root()  # rank 0 of a parallel run writes and speaks; the others stay silent
    except InputError as e:  # started by mpiexec without mpi4py
        print(f"pcslab {args.command}: error: {e}", file=sys.stderr)
        return 2
    level = logging.ERROR if not root else logging.DEBUG if args.verbose else logging.WARNING
    from pcslab.io.progress import set_quiet

    set_quiet(args.quiet)
    if not root:
        from pcslab.io.progress import silence

        silence()
    logging.basicConfig(level=level, format="%(name)s: %(message)s")

    def say(message: str) -> None:
        if root:
            print(message, file=sys.stderr)

    try:
        if not root:
            with open(os.devnull, "w") as devnull, contextlib.redirect_stdout(devnull):
                return _follow(args)
        return _run_in_out(args)
    except KeyboardInterrupt:
        say(
            f"pcslab {args.command}: interrupted; results written so far are kept (run the same command to "
            "resume a culture, a sweep or an optimisation)"
        )
        return 130
    except MemoryError:
        say(
            f"pcslab {args.command}: error: out of memory; try a smaller model (fewer cells or divisions) or a "
            "symmetric specimen"
        )
        return 2
    except (InputError, ModelError) as e:
        say(f"pcslab {args.command}: error: {_cut_long_words(str(e))}")
        return 2
    except OSError as e:  # unwritable --out, a file where a directory should be, ...
        say(f"pcslab {args.command}: error: {e.strerror or e}: {e.filename or ''}".rstrip(": "))
        return 2


def _run_in_out(args) -> int:
    """The command, in its ``--out`` directory held for this run; in a parallel run rank 0 alone
    holds it and tells the other ranks whether it could."""
    from pcslab import mpi

    if getattr(args, "out", None) is None:
        return int(args._run(args) or 0)
    from pcslab.io.outdir import hold, prepare_out, remove_if_unused

    told = False
    try:
        out = prepare_out(args.out)  # checked before any work
        try:
            with hold(out, f"pcslab {args.command}"):  # one run per DIR, one command's results per DIR
                told = mpi.share(True)
                code = int(args._run(args) or 0)
                _report(out, args._argv)
                return code
        except BaseException:
            remove_if_unused(out)
            raise
    finally:
        if not told:
            mpi.share(False)


def _report(out, argv: list[str]) -> None:
    """The run's environment and ``report.html``, last; a report that cannot be built costs the run
    nothing but a warning (its results are written)."""
    from pcslab.io.report import ENVIRONMENT_NAME, REPORT_NAME, record_environment, write_report

    if not any(p.is_file() and not p.name.startswith(".") for p in out.iterdir()):
        return  # nothing written (the command wrote elsewhere, or nothing yet)
    try:
        record_environment(out, argv)
        write_report(out)
    except Exception as e:  # noqa: BLE001 - any failure of the page must leave the results standing
        logging.getLogger("pcslab").warning("report.html not written: %s", e)
        return
    print(f"report: {out / REPORT_NAME} (with {ENVIRONMENT_NAME}: the command line and versions)")


def _follow(args) -> int:
    """Another rank of a parallel run: its share of the work, its files into a scratch directory."""
    import tempfile

    from pcslab import mpi

    if getattr(args, "out", None) is None:
        return int(args._run(args) or 0)
    if not mpi.share(None):  # rank 0 could not take --out and says why
        return 2
    with tempfile.TemporaryDirectory(prefix=f"pcslab-rank{mpi.rank()}-") as scratch:
        args.out = scratch
        return int(args._run(args) or 0)


def entry() -> None:
    from pcslab import mpi
    from pcslab.memory import keep_freed_memory

    keep_freed_memory()  # where PCSLAB_KEEP_FREED_MEMORY=1 asks for it (pcslab.memory)

    try:
        status = main()
    except Exception:
        if mpi.size() > 1:  # the other ranks would wait for this one in PETSc's collective calls forever
            import traceback

            traceback.print_exc()
            mpi.comm().Abort(1)
        raise
    sys.exit(status)


if __name__ == "__main__":
    entry()
