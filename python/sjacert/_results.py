"""Result objects: a command's JSON document with attribute access and NumPy arrays."""

import json
import numbers

import numpy as np


def _is_number(v):
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _array(values):
    """A list of numbers (null: not a finite number) or of equal-length such lists as an
    array, else None."""
    if not values:
        return None
    if all(_is_number(v) or v is None for v in values):
        if any(v is None for v in values) or not all(isinstance(v, int) for v in values):
            return np.array([np.nan if v is None else v for v in values], dtype=np.float64)
        return np.array(values, dtype=np.int64)
    if all(isinstance(v, list) for v in values):
        rows = [_array(v) for v in values]
        if all(r is not None and r.ndim == 1 for r in rows) and len({len(r) for r in rows}) == 1:
            dtype = np.int64 if all(r.dtype == np.int64 for r in rows) else np.float64
            return np.array(rows, dtype=dtype)
    return None


def wrap(value):
    """JSON values as Python ones: objects as Record, numeric lists as NumPy arrays."""
    if isinstance(value, dict):
        return Record(value)
    if isinstance(value, list):
        a = _array(value)
        return a if a is not None else [wrap(v) for v in value]
    return value


class Record:
    """A JSON object: its keys as attributes (and items); numeric lists are NumPy arrays.

    ``to_dict()`` gives the plain document, as the command line's ``--json`` prints it."""

    def __init__(self, document):
        object.__setattr__(self, "_document", document)

    def __getattr__(self, name):
        document = object.__getattribute__(self, "_document")
        if name in document:
            return wrap(document[name])
        raise AttributeError(f"{type(self).__name__} has no field '{name}' (fields: {', '.join(document)})")

    def __getitem__(self, key):
        return wrap(self._document[key])

    def __contains__(self, key):
        return key in self._document

    def keys(self):
        return self._document.keys()

    def get(self, key, default=None):
        return wrap(self._document[key]) if key in self._document else default

    def to_dict(self):
        """The document as plain Python values (dicts, lists, numbers, strings)."""
        return json.loads(json.dumps(self._document))

    def __dir__(self):
        return sorted(set(super().__dir__()) | {k for k in self._document if k.isidentifier()})

    def __repr__(self):
        shown = ", ".join(k for k in self._document)
        return f"<{type(self).__name__}: {shown}>"


class Result(Record):
    """A command's result: the fields of its JSON document as attributes.

    ``json`` is the document's text (as ``sjacert COMMAND --json`` prints it), ``guarantee`` what
    kind of statement the result is (exact, verified, optimized, sampled), and ``files`` what
    ``--out`` would write, as {relative path: bytes}."""

    #: The kind of statement the command makes when its document states none of its own.
    kind = ""

    def __init__(self, text, files=()):
        super().__init__(json.loads(text))
        object.__setattr__(self, "json", text)
        object.__setattr__(self, "files", {name: content for name, content in files})

    @property
    def guarantee(self):
        """What the result guarantees: the document's own "guarantee" field when it has one,
        else the kind of statement the command makes."""
        g = self._document.get("guarantee")
        return g if g is not None else self.kind

    def guarantees(self):
        """Every "guarantee" field of the document: {JSON pointer of its object: text}."""
        found = {}

        def walk(value, path):
            if isinstance(value, dict):
                for k, v in value.items():
                    if k in ("guarantee", "guarantee_kind") and isinstance(v, str):
                        found[path + "/" + k] = v
                    else:
                        walk(v, f"{path}/{k}")
            elif isinstance(value, list):
                for i, v in enumerate(value):
                    walk(v, f"{path}/{i}")

        walk(self._document, "")
        return found

    def __setattr__(self, name, value):
        object.__setattr__(self, name, value)
