"""The ``rangemi`` command line: a thin, lazily imported layer over the API.

Each subcommand lives in its own module of this package and is imported only
when it is run (or when ``--help`` lists it; the command modules import
nothing but click and :mod:`rangemi.cli.options` at the top, so ``rangemi
--help`` never loads numpy or numba). To add a subcommand, write
``rangemi/cli/NAME.py`` defining a click command called ``command`` and
list it in :data:`COMMANDS`. Options shared by several commands are in
:mod:`rangemi.cli.options`, progress display in :mod:`rangemi.cli.progress`.

Errors print one line, ``Error: ...``, on stderr and exit non-zero (2 for
usage errors, 1 otherwise); set ``RANGEMI_DEBUG=1`` to get the traceback.
Ctrl-C (SIGINT) prints ``Error: interrupted`` and exits 130, the shell's
code for a process ended by SIGINT (click would call it "aborted", exit 1:
the group turns the ``KeyboardInterrupt`` into :class:`Interrupted` before
click sees it). A command that has results worth keeping writes them first
(``rangemi explore`` writes the run so far).
"""

from __future__ import annotations

import importlib
import os
import sys

import click

from .. import __version__

__all__ = ["COMMANDS", "Interrupted", "cli", "main"]

#: Exit status of a command stopped by Ctrl-C (128 + SIGINT), as shells report it.
INTERRUPTED_STATUS = 130

#: subcommand name -> module under rangemi.cli that defines ``command``.
COMMANDS = {
    "info": "info",
    "mi": "mi",
    "demo": "demo",
    "bench": "bench",
    "explore": "explore",
    "compare": "compare",
    "bag": "bag",
    "reproduce": "reproduce",
}


class Interrupted(Exception):
    """Ctrl-C during a command, carried past click (which would turn a
    ``KeyboardInterrupt`` into ``Abort``: "aborted", exit 1)."""


class LazyGroup(click.Group):
    """A click group that imports a subcommand's module only when it is needed,
    and reports Ctrl-C inside a command as :class:`Interrupted`."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            raise Interrupted() from None

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, cmd_name):
        module = COMMANDS.get(cmd_name)
        if module is None:
            return None
        return importlib.import_module(f"rangemi.cli.{module}").command


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rangemi")
def cli():
    """rangemi: mutual information between an occupancy map and a range scan at every cell.

    Units are metres and nats. Maps are ROS map_server YAML files (with their
    image), bare images, .npy or .npz arrays, OctoMap .bt/.ot files (3-D) or
    .ply/.pcd point clouds (3-D, mapped by ray casting).
    """


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _describe(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror and exc.filename:
        return _one_line(f"{exc.strerror}: {exc.filename}")
    text = _one_line(str(exc))
    return text or type(exc).__name__


def _fail(message: str, code: int) -> int:
    click.echo(f"Error: {message}", err=True)
    return code


def main(argv=None) -> int:
    """Run the command line; returns (and, as a script, exits with) the status."""
    debug = os.environ.get("RANGEMI_DEBUG", "") not in ("", "0")
    try:
        status = cli.main(args=argv, prog_name="rangemi", standalone_mode=False)
    except click.exceptions.NoArgsIsHelpError as exc:  # bare `rangemi`: show the help
        click.echo(exc.ctx.get_help())
        return _exit(0, argv)
    except click.UsageError as exc:
        hint = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
        return _exit(_fail(_one_line(exc.format_message()) + hint, exc.exit_code), argv)
    except click.ClickException as exc:
        return _exit(_fail(_one_line(exc.format_message()), exc.exit_code), argv)
    except (Interrupted, KeyboardInterrupt):
        return _exit(_fail("interrupted", INTERRUPTED_STATUS), argv)
    except click.Abort as exc:  # Ctrl-C while click parsed the arguments, or a prompt's EOF
        if isinstance(exc.__context__, KeyboardInterrupt):
            return _exit(_fail("interrupted", INTERRUPTED_STATUS), argv)
        return _exit(_fail("aborted", 1), argv)
    except (ValueError, OSError, ImportError) as exc:
        if debug:
            raise
        return _exit(_fail(_describe(exc), 1), argv)
    except MemoryError as exc:
        if debug:
            raise
        detail = f" ({_describe(exc)})" if str(exc) else ""
        return _exit(
            _fail(f"not enough memory{detail}; use a smaller map, fewer beams or orientations", 1),
            argv,
        )
    except Exception as exc:
        if debug:
            raise
        message = f"internal error ({type(exc).__name__}: {_describe(exc)}); set RANGEMI_DEBUG=1 "
        return _exit(_fail(message + "for the traceback and please report it", 1), argv)
    return _exit(status if isinstance(status, int) else 0, argv)


def _exit(code: int, argv) -> int:
    if argv is None:  # run as the console script
        sys.exit(code)
    return code


if __name__ == "__main__":  # pragma: no cover
    main()
