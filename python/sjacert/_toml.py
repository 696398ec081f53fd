"""A small TOML writer for configuration dictionaries (Scenario.from_dict).

Only what a configuration holds: tables, numbers, booleans, strings and (nested) arrays of
them.  NumPy arrays and scalars are written as the equivalent lists and numbers.  The text is
read by the library's own TOML reader, which validates every key and value.
"""

import json
import math
import numbers

import numpy as np


def _scalar(value, key):
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    raise TypeError(f"{key}: cannot write a {type(value).__name__} to a configuration")


def _value(value, key):
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v, key) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(v, key + '.' + str(k))}" for k, v in value.items()) + " }"
    return _scalar(value, key)


def _key(k):
    k = str(k)
    if k and all(c.isalnum() or c in "_-" for c in k):
        return k
    return json.dumps(k)


def dumps(document):
    """The TOML text of a nested dictionary (tables for dictionaries, inline values else)."""
    lines = []

    def table(d, path):
        scalars = [(k, v) for k, v in d.items() if not isinstance(v, dict)]
        tables = [(k, v) for k, v in d.items() if isinstance(v, dict)]
        if path and (scalars or not tables):
            lines.append("[" + ".".join(_key(p) for p in path) + "]")
        for k, v in scalars:
            lines.append(f"{_key(k)} = {_value(v, '.'.join(map(str, path + [k])))}")
        if scalars:
            lines.append("")
        for k, v in tables:
            table(v, path + [k])

    if not isinstance(document, dict):
        raise TypeError("a configuration is a dict of tables")
    table(document, [])
    return "\n".join(lines) + "\n"
