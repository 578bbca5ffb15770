"""Request bodies as JSON, within the server's limits on nesting depth and number size.

Checked while parsing, so that a 5000-deep array or a 400-digit number is a 400 naming the limit
rather than a recursion error or an overflow deep in the message conversion.
"""

from __future__ import annotations

import json
import math
from typing import Any

from davinci.server.limits import LimitExceeded, Limits


def nesting_depth(text: str) -> int:
    """The deepest nesting of arrays and objects in JSON ``text`` (brackets in strings skipped)."""
    depth = deepest = 0
    in_string = escaped = False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    return deepest


def parse_json(body: bytes, limits: Limits) -> Any:
    """``body`` parsed; ValueError for what is not JSON, LimitExceeded beyond the limits."""
    text = body.decode("utf-8")
    brackets = text.count("[") + text.count("{")
    depth = nesting_depth(text) if brackets > limits.max_json_depth else brackets
    if depth > limits.max_json_depth:
        raise LimitExceeded(
            f"the JSON body nests {depth} deep, over the limit of {limits.max_json_depth} "
            "(max_json_depth)"
        )

    def number(literal: str, kind: type) -> Any:
        digits = sum(char.isdigit() for char in literal)
        if digits > limits.max_number_digits:
            raise LimitExceeded(
                f"a number in the JSON body has {digits} digits, over the limit of "
                f"{limits.max_number_digits} (max_number_digits)"
            )
        value = kind(literal)
        if not math.isfinite(value):
            raise LimitExceeded(f"the JSON number {literal} is out of range of a float")
        return value

    def constant(name: str) -> Any:
        raise ValueError(f"{name} is not a JSON number")

    return json.loads(
        text,
        parse_int=lambda literal: number(literal, int),
        parse_float=lambda literal: number(literal, float),
        parse_constant=constant,
    )
