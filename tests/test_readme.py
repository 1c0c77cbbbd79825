"""The README's two fresh-machine commands are the ones CI runs."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _bash_blocks(text: str) -> list[str]:
    return [block.strip() for block in re.findall(r"```bash\n(.*?)```", text, flags=re.S)]


def test_ci_runs_the_readme_install_and_test_commands():
    readme = (ROOT / "README.md").read_text()
    first_screen = readme.split("## A worked example")[0]
    setup, tests = _bash_blocks(first_screen)[:2]
    ci = (ROOT / ".ci" / "run").read_text()
    install = setup.split("&&")[1].strip()  # the install step of the setup command
    assert install == '.venv/bin/pip install -e ".[test]"'
    assert install in ci
    assert tests in ci
    assert "segslip paper" in setup  # the main job with its defaults
