"""The Typer application and what every command shares: the user-error wrapper (one line, exit
code 2), the scenario argument and the numeric option type.

User errors (bad scenario, bad table, bad option, an output path that cannot be written) print one
clear message and exit with code 2, never a traceback. Help texts are plain text
(``rich_markup_mode=None``), so the units in square brackets (``[m/s]``) are printed as written.
"""

from __future__ import annotations

import functools
import inspect
import math
from pathlib import Path
from typing import Optional

import typer

from tailglide.errors import OutputError, TailglideError

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="Design and simulation of a gliding tail decoy.")


def user_errors(func):
    """Print a :class:`TailglideError` as one ``error:`` line and exit with code 2; an operating
    system error met while writing (disk full, a file removed under the run) as one line, exit 1."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except OutputError as exc:  # a write that failed (disk full): a run-time failure, exit 1
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=1) from None
        except TailglideError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(code=2) from None
        except OSError as exc:
            where = f"{exc.filename}: " if exc.filename else ""
            typer.echo(f"error: {where}{exc.strerror or exc}", err=True)
            raise typer.Exit(code=1) from None

    return wrapper


def _bound(x: float) -> str:
    """A bound as a user reads it: whole numbers in full (``1000000000``, not ``1e+09``)."""
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f"{x:g}"


class Number:
    """What a numeric option accepts: a finite number in a range (see :func:`numbers`).

    Parameters
    ----------
    low, high : float, optional
        Bounds (``None``: open on that side).
    unit : str
        Unit shown in the message (``"deg"``, ``"m/s"``).
    integer : bool
        Whole numbers only.
    low_open, high_open : bool
        The bound itself is not allowed (``> low`` instead of ``>= low``; ``< high``).
    """

    def __init__(self, low: float | None = None, high: float | None = None, unit: str = "", *,
                 integer: bool = False, low_open: bool = False, high_open: bool = False) -> None:
        self.low, self.high, self.unit, self.integer = low, high, unit, integer
        self.low_open, self.high_open = low_open, high_open

    def allowed(self) -> str:
        """What the option accepts, in words."""
        kind = "a whole number" if self.integer else "a finite number"
        unit = f" {self.unit}" if self.unit else ""
        if self.low is not None and self.high is not None:
            left, right = "(" if self.low_open else "[", ")" if self.high_open else "]"
            return f"{kind} in {left}{_bound(self.low)}, {_bound(self.high)}{right}{unit}"
        if self.low is not None:
            return f"{kind} {'>' if self.low_open else '>='} {_bound(self.low)}{unit}"
        if self.high is not None:
            return f"{kind} {'<' if self.high_open else '<='} {_bound(self.high)}{unit}"
        return kind + unit

    def accepts(self, value: float) -> bool:
        """Whether ``value`` is finite, whole if it must be, and in range."""
        if not math.isfinite(value) or (self.integer and not float(value).is_integer()):
            return False
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return self.high is None or (value < self.high if self.high_open else value <= self.high)

    def check(self, option: str, value: float) -> None:
        """Raise :class:`ScenarioError` naming ``option``, ``value`` and what is allowed, unless accepted."""
        if not self.accepts(value):
            from tailglide.errors import ScenarioError

            raise ScenarioError(f"{option} = {value!r}: allowed: {self.allowed()}")


def _flag(param: inspect.Parameter) -> str:
    decls = [d for d in getattr(param.default, "param_decls", None) or () if d.startswith("-")]
    long = [d for d in decls if d.startswith("--")]
    return (long or decls or ["--" + param.name.replace("_", "-")])[0]


def numbers(**specs: Number):
    """Check the command's numeric options before it runs: ``@numbers(alpha_deg=Number(-180, 180, "deg"))``.

    Typer's parser lets ``nan``, ``inf`` and any magnitude through; this refuses them with a
    :class:`ScenarioError` (one ``error:`` line, exit code 2 under :func:`user_errors`, which
    must wrap it). Every numeric option of every command is listed (a test checks that).
    """
    def decorate(func):
        sig = inspect.signature(func)
        unknown = set(specs) - set(sig.parameters)
        if unknown:
            raise TypeError(f"{func.__name__}: no options {sorted(unknown)}")
        flags = {name: _flag(sig.parameters[name]) for name in specs}

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            given = sig.bind_partial(*args, **kwargs).arguments
            for name, spec in specs.items():
                if given.get(name) is not None:
                    spec.check(flags[name], given[name])
            return func(*args, **kwargs)

        wrapper.numeric_options = dict(specs)
        return wrapper

    return decorate


def count(low: int = 1, high: int = 10**9) -> Number:
    """A whole-number option (workers, samples, iterations) in ``[low, high]``."""
    return Number(low, high, integer=True)


def scenario_or_default(path: Optional[Path], default_name: str = "paper_baseline"):
    """The scenario in ``path`` (its warnings, e.g. an empty file, as ``warning:`` lines on
    stderr), or the built-in defaults for None."""
    import warnings

    from tailglide.config import Scenario, load_scenario

    if path is None:
        return Scenario(name=default_name)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        scenario = load_scenario(path)
    for w in caught:
        typer.echo(f"warning: {w.message}", err=True)
    return scenario


ScenarioArg = typer.Argument(None, help="Scenario TOML file; omitted: the paper's baseline (built-in defaults).")
