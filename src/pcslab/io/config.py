"""Configs: TOML files and CLI flags describing the same pydantic model (flags win).

Every field ``some_key`` of a config model is also the flag ``--some-key``; tuples take several
values (``--cells 7 7 10``), ``Literal`` fields list their choices.
"""

from __future__ import annotations

import argparse
import tomllib
import types
import typing
from pathlib import Path

from pydantic import BaseModel, ValidationError

from pcslab.configmodel import NONE_WORD, shown, switchable
from pcslab.errors import InputError


def flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _unwrap_optional(ann):
    if typing.get_origin(ann) in (typing.Union, types.UnionType):  # Optional[X] and X | None
        args = [a for a in typing.get_args(ann) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return ann


def add_config_arguments(parser: argparse.ArgumentParser, model: type[BaseModel], title: str | None = None) -> None:
    """Add one flag per field of ``model``; each defaults to None (= not given)."""
    group = parser.add_argument_group(title or model.__name__)
    for name, field in model.model_fields.items():
        ann = _unwrap_optional(field.annotation)
        origin = typing.get_origin(ann)
        kwargs: dict = {"default": None, "dest": name}
        default = field.default
        help_text = (field.description or "") + (f" [default: {default}]" if default is not None else "")
        if origin is typing.Literal:
            kwargs["choices"] = list(typing.get_args(ann))
        elif origin is tuple:
            item = typing.get_args(ann)[0]
            kwargs.update(nargs="+", type=item)
        elif origin is list:
            item = typing.get_args(ann)[0]
            if isinstance(item, type) and issubclass(item, BaseModel):
                kwargs["type"] = _json_value  # e.g. --cell-spaces '[{"center_um": [1, 2, 3], "radius_um": 4}]'
            else:
                kwargs.update(nargs="+", type=item)
        elif ann is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        elif ann in (int, float) and switchable(field):  # 'none' switches it off
            kwargs["type"] = _number_or_none(ann)
        elif ann in (int, float, str):
            kwargs["type"] = ann
        else:
            kwargs["type"] = str
        group.add_argument(flag(name), help=help_text.replace("%", "%%"), **kwargs)  # argparse %-formats help


def _number_or_none(kind):
    """An argparse type: ``kind(text)``, or ``NONE_WORD`` kept as it is (the config reads it as None)."""

    def parse(text: str):
        return NONE_WORD if text.strip().lower() == NONE_WORD else kind(text)

    parse.__name__ = kind.__name__  # argparse names the type in its message: "invalid float value"
    return parse


def _json_value(text: str):
    import json

    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise argparse.ArgumentTypeError(f"not valid JSON ({e}): {text!r}") from None


#: the largest file a config or a cell-pair table may be (a mistyped path to a data file)
MAX_INPUT_BYTES = 200 * 2**20


def read_user_file(path: Path, what: str) -> bytes:
    """The bytes of a file the user named, or an :class:`InputError` that says what it is instead."""
    import os
    import stat

    name = f"{what} {str(path)!r}"
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{name} does not exist") from None
    except OSError as e:  # a symlink loop, a name too long, ...
        raise InputError(f"{name} cannot be read: {e.strerror or e}") from None
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise InputError(f"{name} is a directory; give a file")
    if not stat.S_ISREG(mode):
        raise InputError(f"{name} is not a regular file (a device, pipe or socket)")
    if info.st_size > MAX_INPUT_BYTES:
        raise InputError(f"{name} is {info.st_size / 2**20:.0f} MiB; that is not a config or a table")
    try:
        return path.read_bytes()
    except OSError as e:
        raise InputError(f"{name} cannot be read: {e.strerror or e}") from None


def read_toml(path: str | Path) -> dict:
    p = Path(path)
    data = read_user_file(p, "config file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(
            f"config file {str(p)!r} is not a text (UTF-8) TOML file: byte {e.start} is {data[e.start : e.start + 1]!r}"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"config file {str(p)!r} is not valid TOML: {e}") from None


def _is_table_field(model: type[BaseModel], name: str) -> bool:
    field = model.model_fields.get(name)
    if field is None:
        return False
    ann = _unwrap_optional(field.annotation)
    return typing.get_origin(ann) is dict or (isinstance(ann, type) and issubclass(ann, BaseModel))


def section_values(model: type[BaseModel], values: dict, section: str | None, source: str = "config") -> dict:
    """The keys of one command's config in a TOML file: all of ``[section]``, or the top-level keys.

    The two layouts are exclusive, which keeps a table apart from a key of the same name
    (``[cells]``, the cell-matrix table, against ``cells = 7``, cells per axis). Any other table
    is refused by name.
    """
    if section is not None and isinstance(values.get(section), dict):
        outside = sorted(k for k in values if k != section)
        if outside:
            raise InputError(
                f"{source}: {', '.join(map(repr, outside))} {'lies' if len(outside) == 1 else 'lie'} outside the [{section}] table; "
                f"put every key inside [{section}], or use no table at all"
            )
        values = values[section]
    tables = [k for k, v in values.items() if isinstance(v, dict) and not _is_table_field(model, k)]
    if tables:
        where = f"[{section}] or keys at the top level" if section else "keys at the top level"
        raise InputError(f"{source}: table [{tables[0]}] is not read by this command; it reads {where}")
    return values


def _model_at(model: type[BaseModel], loc) -> type[BaseModel] | None:
    """The config model that holds the key at ``loc`` (nested tables and lists of tables)."""
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        ann = _unwrap_optional(field.annotation)
        inner = typing.get_args(ann)[0] if typing.get_origin(ann) is list else ann
        if not (isinstance(inner, type) and issubclass(inner, BaseModel)):
            return None
        model = inner
    return model


def _unknown_key_hint(model: type[BaseModel] | None, loc) -> str:
    import difflib

    holder = _model_at(model, loc[:-1]) if model is not None else None
    if holder is None:
        return ""
    known = list(holder.model_fields)
    close = difflib.get_close_matches(str(loc[-1]), known, n=1, cutoff=0.6)
    if close:
        return f"; did you mean {close[0]!r}?"
    return f"; this table takes {', '.join(known)}" if len(known) <= 8 else ""


def validation_message(error: ValidationError, model: type[BaseModel] | None = None) -> str:
    parts = []
    for e in error.errors():
        msg = e["msg"].removeprefix("Value error, ")
        if not e["loc"]:  # a check across keys: its message names them and their values
            parts.append(msg)
            continue
        loc = ".".join(str(x) for x in e["loc"])
        # a table given as a whole is not echoed, unless it is the wrong type of value itself
        table = isinstance(e.get("input"), dict) and not e["type"].endswith("_type")
        got = "" if table else f" (got {shown(e.get('input'))})"
        hint = _unknown_key_hint(model, e["loc"]) if e["type"] == "extra_forbidden" else ""
        parts.append(f"{loc}: {msg}{got}{hint}")
    return "invalid config: " + "; ".join(parts)


def build_config(model: type[BaseModel], file_values: dict | None = None, overrides: dict | None = None):
    """Validate ``file_values`` updated with the non-None ``overrides``; errors name the value."""
    values = dict(file_values or {})
    values.update({k: v for k, v in (overrides or {}).items() if v is not None})
    try:
        return model(**values)
    except ValidationError as e:
        raise InputError(validation_message(e, model)) from None


def config_from_args(model: type[BaseModel], args: argparse.Namespace, section: str | None = None):
    """The config from ``args.config`` (TOML, optionally one ``[section]`` of it) and the flags."""
    path = getattr(args, "config", None)
    file_values = section_values(model, read_toml(path), section, f"config file {str(path)!r}") if path else {}
    overrides = {name: getattr(args, name, None) for name in model.model_fields}
    refuse_exclusive_keys(model, {**file_values, **{k: v for k, v in overrides.items() if v is not None}})
    return build_config(model, file_values, overrides)


def refuse_exclusive_keys(model: type[BaseModel], given: dict, where: str = "") -> None:
    """Refuse two keys of ``model.EXCLUSIVE_KEYS`` both among the keys a user gave (``given``: key
    -> value, or ``None`` where the values are many, a sweep's): the config itself tells only a
    value from its default, so an explicit default beside its rival would pass unseen."""
    for keys, what in getattr(model, "EXCLUSIVE_KEYS", ()):
        both = [k for k in keys if k in given]
        if len(both) > 1:
            told = " or ".join(k if given[k] is None else f"{k} ({given[k]})" for k in both)
            raise InputError(f"{where}give {told}, not both: each sets {what}")
