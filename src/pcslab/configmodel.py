"""The base of every validated config (TOML tables and CLI flags): strict about what a number is.

Pydantic's lax mode reads ``true`` as 1 and accepts ``inf`` and ``nan`` for a float; in a
scaffold config those are mistakes (``cell_count = true``, ``--cell-force-nn inf``), refused here
with the key and the value.
"""

from __future__ import annotations

import types
import typing

from pydantic import BaseModel, ConfigDict, model_validator

NUMBERS = (int, float)
#: a repr longer than this is cut in messages (a 100 kB value would make a 100 kB error line)
MAX_SHOWN = 80


def shown(value) -> str:
    """``repr(value)``, cut to ``MAX_SHOWN`` characters."""
    text = repr(value)
    return text if len(text) <= MAX_SHOWN else text[: MAX_SHOWN - 5] + " ...'"


def type_mistake(annotation, value, name: str) -> str | None:
    """What is wrong with ``value`` for ``annotation`` that pydantic's lax mode would let through:
    ``true`` or ``"10"`` for a number, ``1`` or ``"no"`` for a switch (None if nothing)."""
    origin = typing.get_origin(annotation)
    args = [a for a in typing.get_args(annotation) if a is not type(None) and a is not Ellipsis]
    if origin in (typing.Union, types.UnionType):  # Optional[X] and X | None
        if value is None:
            return None
        problems = [type_mistake(a, value, name) for a in args]
        return None if any(m is None for m in problems) else problems[0]
    if origin in (tuple, list) and isinstance(value, str) and any(a in NUMBERS for a in args):
        return f"{name} must be a number or a list of numbers, got the string {shown(value)}"
    if origin in (tuple, list) and isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            item_type = args[i] if origin is tuple and len(args) == len(value) else (args[0] if args else None)
            message = type_mistake(item_type, item, f"{name}[{i}]") if item_type is not None else None
            if message:
                return message
        return None
    if origin is dict and isinstance(value, dict) and len(args) == 2:
        for key, item in value.items():
            message = type_mistake(args[1], item, f"{name}.{key}")
            if message:
                return message
        return None
    if annotation in NUMBERS:
        if isinstance(value, bool):
            return f"{name} must be a number, got the boolean {value!r}"
        if isinstance(value, str):
            return f"{name} must be a number, got the string {shown(value)}"
    if annotation is bool and not isinstance(value, bool):
        return f"{name} must be true or false, got {shown(value)}"
    if annotation is str and isinstance(value, str) and not value.strip():
        return f"{name} must not be empty"
    return None


#: the word that switches off a key whose default is a value but that may be None (TOML has no
#: null, a flag no empty value): ``doubling_time_h = "none"``, ``--doubling-time-h none``
NONE_WORD = "none"


def switchable(field) -> bool:
    """Whether a field may be None although its default is a value (``NONE_WORD`` sets it so)."""
    optional = typing.get_origin(field.annotation) in (typing.Union, types.UnionType) and type(None) in typing.get_args(
        field.annotation
    )
    return optional and field.default is not None


def read_as_now(model: type[BaseModel], dumped) -> BaseModel | None:
    """A config that an earlier run wrote (its ``model_dump``), read as this version reads it: a
    key added since takes its default (which does what the run did then); None where this version
    refuses it (a key removed or renamed, a value now out of range), which makes it another config."""
    try:
        return model.model_validate(dumped)
    except ValueError:  # pydantic's ValidationError
        return None


def same_as_now(cfg: BaseModel, dumped, key=lambda c: c.model_dump(mode="json")) -> bool:
    """Whether an earlier run's config ``dumped``, read as this version reads it
    (:func:`read_as_now`), is ``cfg`` by ``key`` (its dump, or a study's fingerprint)."""
    old = read_as_now(type(cfg), dumped) if dumped is not None else None
    return old is not None and key(old) == key(cfg)


class ConfigModel(BaseModel):
    """Frozen, no unknown keys, no ``inf``/``nan``, no booleans or strings where a number is
    expected, nothing but ``true``/``false`` for a switch, no empty strings."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    def changed(self, name: str) -> bool:
        """Whether key ``name`` differs from its default: a key set that another key makes unread is
        refused by its value, not by whether it was given, so that a config rebuilt from another's
        dump (a sweep's cases) passes as the original did."""
        return getattr(self, name) != type(self).model_fields[name].get_default(call_default_factory=True)

    @model_validator(mode="before")
    @classmethod
    def _strict_types(cls, data):
        if isinstance(data, dict):
            data = {
                k: None
                if isinstance(v, str)
                and v.strip().lower() == NONE_WORD
                and k in cls.model_fields
                and switchable(cls.model_fields[k])
                else v
                for k, v in data.items()
            }
            for name, field in cls.model_fields.items():
                if name in data:
                    message = type_mistake(field.annotation, data[name], name)
                    if message:
                        raise ValueError(message)
        return data
