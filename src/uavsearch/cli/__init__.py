"""uavsearch: plan the search path of an aircraft looking for a drifting target, and compare MILP solvers on it.

Exit status: 0 success; 1 a solver failed or backends disagree; 2 bad input (one line naming the field);
130 interrupted.  `uavsearch COMMAND --help` tells more.

The parser is :mod:`.parser`, the commands are :mod:`.commands`; ``main`` ties them together and turns every
refusal into one line and an exit status.
"""

from __future__ import annotations

import os
import sys

from ..errors import InputError, SolverNotAvailable, UavsearchError
from .commands import (_split_platform_option, cmd_conformance, cmd_experiment, cmd_export, cmd_formulations,
                       cmd_instance, cmd_library, cmd_report, cmd_show, cmd_simulate, cmd_solve, cmd_solvers, cmd_sweep,
                       cmd_validate)
from .parser import EXIT_FAIL, EXIT_INPUT, EXIT_OK, build_parser

__all__ = ["COMMANDS", "build_parser", "main"]


COMMANDS = {"conformance": cmd_conformance,
            "validate": cmd_validate, "show": cmd_show, "library": cmd_library, "solve": cmd_solve, "plan": cmd_solve, "export": cmd_export,
            "instance": cmd_instance, "sweep": cmd_sweep, "report": cmd_report, "simulate": cmd_simulate,
            "experiment": cmd_experiment, "solvers": cmd_solvers, "formulations": cmd_formulations}


def _negative_values(argv: list[str]) -> list[str]:
    """``--start -2.0,-2.0`` -> ``--start=-2.0,-2.0`` (and ``--origin -33.9,151.2``): a leading minus of a value
    is not an option."""
    out, it = [], iter(argv)
    for a in it:
        if a in ("--start", "--origin"):
            nxt = next(it, None)
            if nxt is not None and nxt.startswith("-") and len(nxt) > 1 and (nxt[1].isdigit() or nxt[1] == "."):
                out.append(f"{a}={nxt}")
                continue
            out.append(a)
            if nxt is not None:
                out.append(nxt)
            continue
        out.append(a)
    return out


def main(argv: list[str] | None = None) -> int:
    argv = _negative_values(list(sys.argv[1:] if argv is None else argv))
    try:
        return _main(argv)
    except SystemExit as exc:         # argparse's refusals (exit 2), --help and --version (exit 0) as return codes
        return exc.code if isinstance(exc.code, int) else EXIT_INPUT
    except BrokenPipeError:           # `uavsearch ... | head`: the reader went away; not an error of ours
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return EXIT_OK
    except KeyboardInterrupt:
        print("uavsearch: interrupted", file=sys.stderr)
        return 130


def _main(argv: list[str]) -> int:
    args = build_parser().parse_args(argv)      # every value is checked there, once (parser.py's converters)
    try:
        _split_platform_option(args)
        return COMMANDS[args.command](args)
    except (InputError, SolverNotAvailable) as exc:
        print(f"uavsearch: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except UavsearchError as exc:
        print(f"uavsearch: error: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except BrokenPipeError:
        raise                             # `uavsearch ... | head`: main() ends quietly
    except OSError as exc:
        # the last net under the readers' and writers' own checks: a file the system will not read or write is
        # reported in one line; a name, a permission or a device is the user's input (exit 2), a full disk is not
        import errno

        where = f"{exc.filename}: " if exc.filename else ""
        print(f"uavsearch: error: {where}{exc.strerror or exc}", file=sys.stderr)
        bad_input = exc.errno in (errno.ENAMETOOLONG, errno.ELOOP, errno.EIO, errno.EACCES, errno.EPERM, errno.ENOENT,
                                  errno.EISDIR, errno.ENOTDIR, errno.EINVAL, errno.EROFS, errno.ENXIO)
        return EXIT_INPUT if bad_input else EXIT_FAIL


if __name__ == "__main__":
    sys.exit(main())
