"""A sweep started from a script's top level without a main guard gets one clear error naming
the guard, before any worker process starts; with the guard, the same script runs."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from conftest import write_system
from fsic_cosim._guard import _guarded_lines

SCRIPT = """\
import fsic_cosim as fc

system = fc.load({system!r})
{indent}table = fc.sweep(system, [{{"controller.Kp": 2.0}}], [fc.MaxAbs("plant.theta")], stop=0.1, pandas=False)
{indent}print("rows", len(table["error"]), repr(table["error"][0]))
"""


def run_script(tmp_path: Path, guarded: bool) -> subprocess.CompletedProcess[str]:
    system = write_system(tmp_path / "system")
    text = SCRIPT.format(system=str(system), indent="    " if guarded else "")
    if guarded:
        lines = text.splitlines()
        text = "\n".join(lines[:3] + ['if __name__ == "__main__":'] + lines[3:]) + "\n"
    script = tmp_path / "sweep_script.py"
    script.write_text(text)
    return subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)


def test_a_sweep_at_a_scripts_top_level_names_the_guard(tmp_path: Path):
    done = run_script(tmp_path, guarded=False)
    assert done.returncode != 0
    assert 'if __name__ == "__main__":' in done.stderr
    assert "sweep_script.py, line 4" in done.stderr
    assert "UsageError" in done.stderr
    assert "Nanny" not in done.stderr
    assert done.stderr.count("Traceback") == 1


def test_the_same_script_with_the_guard_runs(tmp_path: Path):
    done = run_script(tmp_path, guarded=True)
    assert done.returncode == 0, done.stderr
    assert "rows 1 ''" in done.stdout


def test_guarded_lines_are_the_bodies_of_main_guards():
    tree = ast.parse('x = 1\nif __name__ == "__main__":\n    a()\n    b()\nif "__main__" == __name__:\n    c()\n'
                     'if __name__ == "other":\n    d()\n')
    assert _guarded_lines(tree) == [(3, 4), (6, 6)]


def test_a_sweep_from_standard_input_is_refused_with_advice(tmp_path: Path):
    system = write_system(tmp_path / "system")
    program = SCRIPT.format(system=str(system), indent="")
    done = subprocess.run([sys.executable, "-"], input=program, cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode != 0
    assert "standard input cannot be re-imported" in done.stderr and "python -c" in done.stderr
    assert "Nanny" not in done.stderr


def test_a_sweep_from_python_c_needs_no_guard(tmp_path: Path):
    system = write_system(tmp_path / "system")
    program = SCRIPT.format(system=str(system), indent="")
    done = subprocess.run([sys.executable, "-c", program], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "rows 1 ''" in done.stdout
