"""The README's Python example runs as written."""

import os
import re

from conftest import SOURCE_DIR


def test_readme_python_example(capsys):
    text = open(os.path.join(SOURCE_DIR, "README.md"), encoding="utf-8").read()
    section = text[text.index("\n## Python\n"):]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    exec(compile(block, "README.md (Python)", "exec"), {})
    printed = capsys.readouterr().out.split("\n")
    assert len([line for line in printed if line]) == 2
