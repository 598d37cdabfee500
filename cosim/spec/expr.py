"""Spec arithmetic: `constants:` and parameter values written as "= expression".

A parameter value that is a string starting with "=" is evaluated over the spec's constants
(+ - * / ** and parentheses, numbers, names, and pi, sqrt, sin, cos, min, max, abs);
constants may use earlier ones. This keeps one physical quantity in one place across
components and specs.
"""

from __future__ import annotations

import ast
import math
import operator

from cosim.errors import ExprError

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow, ast.USub: operator.neg,
        ast.UAdd: operator.pos}
_FUNCS = {"sqrt": math.sqrt, "sin": math.sin, "cos": math.cos, "min": min, "max": max,
          "abs": abs}
_NAMES = {"pi": math.pi}


def evaluate(text: str, names: dict[str, float]) -> float:
    """Evaluate one arithmetic expression; unknown names and other syntax are errors."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        raise ExprError(f"cannot read expression {text!r}") from None

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
                and not isinstance(node.value, bool):
            return node.value
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        if isinstance(node, ast.Name):
            if node.id in names:
                return names[node.id]
            if node.id in _NAMES:
                return _NAMES[node.id]
            raise ExprError(f"unknown name {node.id!r} in {text!r} (constants: "
                            f"{', '.join(sorted(names)) or 'none'})")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                and node.func.id in _FUNCS and not node.keywords:
            return _FUNCS[node.func.id](*[ev(a) for a in node.args])
        raise ExprError(f"{text!r}: only numbers, constants, + - * / ** and "
                        f"{', '.join(_FUNCS)} are allowed")

    value = ev(tree)
    return float(value) if isinstance(value, float) else value


def is_expression(value: object) -> bool:
    return isinstance(value, str) and value.lstrip().startswith("=")
