"""The tutorial's files: its code blocks whose first line is `# FILENAME`."""

import re
from pathlib import Path

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"


def tutorial_files() -> dict[str, str]:
    files = {}
    for m in re.finditer(r"^```(\w*)\n(.*?)^```", TUTORIAL.read_text(), re.S | re.M):
        first, _, rest = m.group(2).partition("\n")
        name = re.fullmatch(r"# (\S+\.(?:py|toml))", first)
        if name:
            files[name.group(1)] = rest
    return files


def write_tutorial_files(files: dict[str, str], folder: Path) -> None:
    """The tutorial's files into `folder`, with the folders their names hold
    (`reach_study/plan.py`)."""
    for name, text in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text)
