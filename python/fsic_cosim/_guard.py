"""The main-guard check before worker processes start.

Dask's LocalCluster starts its workers with multiprocessing's *spawn* method: each worker
process re-imports the script that was run (``python script.py``) under the name
``__mp_main__``, so a script that starts a cluster at its top level, outside an
``if __name__ == "__main__":`` guard, starts it again in every worker, and the run dies in
pages of "Nanny failed to start". The check finds the script's top-level frame on the call
stack, reads the script's syntax tree, and refuses with one error that names the guard, before
any process is started. Notebooks, the interactive interpreter and ``python -c`` have no script
file to re-import, and pass; a program read from standard input (``python -``) names
``<stdin>`` as its file, which no worker can re-import, and is refused with the same advice.
"""

from __future__ import annotations

import ast
import sys
import types
from pathlib import Path
from typing import Optional

from ._native import UsageError


def _guarded_lines(tree: ast.Module) -> list[tuple[int, int]]:
    """The line spans of the top-level ``if __name__ == "__main__":`` bodies."""
    spans = []
    for node in tree.body:
        if not isinstance(node, ast.If):
            continue
        test = node.test
        if (isinstance(test, ast.Compare) and len(test.ops) == 1 and isinstance(test.ops[0], ast.Eq)
                and {_text(test.left), _text(test.comparators[0])} == {"__name__", "'__main__'"}):
            spans.append((node.body[0].lineno, node.body[-1].end_lineno or node.body[-1].lineno))
    return spans


def _text(node: ast.expr) -> str:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return repr(node.value)
    return ""


def _script_frame() -> Optional[types.FrameType]:
    """The frame running the main script's top level, if the script is on the call stack."""
    main = sys.modules.get("__main__")
    frame = sys._getframe(1)
    while frame is not None:
        if frame.f_code.co_name == "<module>" and main is not None and frame.f_globals is vars(main):
            return frame
        if frame.f_code.co_name == "<module>" and frame.f_globals.get("__name__") == "__mp_main__":
            return frame
        frame = frame.f_back
    return None


def require_main_guard(what: str) -> None:
    """Refuses to start worker processes from a script's top level outside a main guard."""
    main = sys.modules.get("__main__")
    if getattr(main, "__file__", None) == "<stdin>":
        raise UsageError(
            f"{what} starts Dask worker processes, which re-import the main program, and a program "
            f"read from standard input cannot be re-imported: save it as a script with its work under "
            f'`if __name__ == "__main__":`, run it with `python -c`, or pass a running client or '
            f"scheduler address.")
    frame = _script_frame()
    if frame is None:
        return
    path = Path(frame.f_code.co_filename)
    if not path.is_file():
        return  # python -c, standard input, an embedded interpreter: nothing is re-imported
    line = frame.f_lineno
    if frame.f_globals.get("__name__") != "__mp_main__":
        try:
            tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        except (OSError, SyntaxError, UnicodeDecodeError):
            return
        if any(a <= line <= b for a, b in _guarded_lines(tree)):
            return
    raise UsageError(
        f"{what} starts Dask worker processes, and {path}, line {line}, calls it at the script's "
        f"top level: each worker re-imports the script and would run it again. Put the script's "
        f'work under `if __name__ == "__main__":`, or pass a running client or scheduler address.')
