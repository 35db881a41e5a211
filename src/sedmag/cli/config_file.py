"""``--config FILE.toml`` and ``--print-config``: a command's options from a file, and the
effective options written back as one.

The file holds any of the command's options under their long names without the dashes
(``tx-power = 0.0``, ``altitude = 20.0``, ``planner = "ssedmag"``, ``option =
["order_method=exact-dft"]`` for a repeatable one). It fills click's ``default_map``, so
a flag on the command line overrides the file and every value goes through the same type
and range checks as on the command line. Paths in the file are read as on the command
line, relative to the working directory. ``--print-config`` writes the effective options
(the file's, the flags', the defaults) in the same form and exits without running, so
``sedmag run ... --print-config > c.toml`` then ``sedmag run --config c.toml`` runs the
same mission.

TOML is read with the standard library's :mod:`tomllib` and written with ``tomli_w``
(its writing counterpart, by the same maintainers), which round-trips floats exactly.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from typing import Any, TypeVar

import click

__all__ = ["config_options", "print_config"]

F = TypeVar("F", bound=Callable[..., Any])

#: The largest ``--config`` file read, bytes: a configuration is a few hundred bytes.
MAX_CONFIG_BYTES = 1 << 20

#: Parameters that are about the configuration itself, never written to or read from it.
_OWN = ("config_path", "print_config", "help")


def _key(param: click.Parameter) -> str:
    """A parameter's name in the file: its first long flag without the dashes."""
    longs = [o for o in getattr(param, "opts", ()) if o.startswith("--")]
    return longs[0][2:] if longs else str(param.name)


def _settable(ctx: click.Context) -> dict[str, click.Option]:
    assert isinstance(ctx.command, click.Command)
    return {_key(p): p for p in ctx.command.params
            if isinstance(p, click.Option) and p.name not in _OWN}


def _read(path: str) -> dict[str, Any]:
    from sedmag.core.inputs import InputError, collection_paused, read_input_text

    try:
        text = read_input_text(path, "--config", max_bytes=MAX_CONFIG_BYTES)
    except InputError as exc:
        raise click.BadParameter(str(exc), param_hint="--config") from None
    try:
        with collection_paused():
            return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise click.BadParameter(f"{path}: not valid TOML: {exc}",
                                 param_hint="--config") from None
    except (ValueError, RecursionError) as exc:  # a 5,000-digit integer, deep nesting
        what = "nested too deep" if isinstance(exc, RecursionError) else \
            str(exc).split(";")[0][:120]
        raise click.BadParameter(f"{path}: not a usable TOML file: {what}",
                                 param_hint="--config") from None


def _load(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    """Eager callback of ``--config``: the file's values become the command's defaults."""
    if value is None:
        return None
    data = _read(value)
    settable = _settable(ctx)
    defaults: dict[str, Any] = {}
    for key, item in data.items():
        option = settable.get(key)
        if option is None:
            close = [k for k in settable if k.replace("-", "") == key.replace("-", "")
                     .replace("_", "")]
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise click.BadParameter(f"{value}: unknown option {key!r}{hint}; the keys are "
                                     f"the command's long option names without dashes",
                                     param_hint="--config")
        if isinstance(item, dict):
            raise click.BadParameter(f"{value}: {key!r} must be a value, not a table",
                                     param_hint="--config")
        if option.multiple:
            if not isinstance(item, list):
                raise click.BadParameter(f"{value}: {key!r} is repeatable: give a list",
                                         param_hint="--config")
        elif isinstance(item, list):
            raise click.BadParameter(f"{value}: {key!r} takes one value, not a list",
                                     param_hint="--config")
        if option.is_flag and not isinstance(item, bool):
            raise click.BadParameter(f"{value}: {key!r} is a flag: true or false",
                                     param_hint="--config")
        defaults[str(option.name)] = item
    ctx.default_map = {**(ctx.default_map or {}), **defaults}
    return value


def config_options(command: F) -> F:
    """Add ``--config FILE.toml`` and ``--print-config`` to a command."""
    command = click.option(
        "--print-config", "print_config", is_flag=True,
        help="Write the effective options as TOML (for --config) and exit.")(command)
    return click.option(
        "--config", "config_path", type=str, default=None, metavar="FILE.toml",
        is_eager=True, expose_value=True, callback=_load,
        help="Read options from a TOML file (long option names without dashes); flags "
             "on the command line override it.")(command)


def print_config(ctx: click.Context, values: dict[str, Any], *,
                 without: tuple[str, ...] = ()) -> str:
    """The effective options ``values`` (parameter name -> value) as TOML text: unset
    options (``None``), empty repeatable ones and the parameters ``without`` (ones that
    have no effect here, e.g. ``sensors`` beside a deployment file) are left out."""
    import tomli_w

    out: dict[str, Any] = {}
    for key, param in _settable(ctx).items():
        value = values.get(str(param.name))
        if value is None or (param.multiple and not value) or param.name in without:
            continue
        out[key] = list(value) if isinstance(value, tuple) else value
    return tomli_w.dumps(out)
