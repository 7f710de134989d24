"""Assemble docs/reproduction.md from a template and a ``reproduce`` output folder.

The template holds the prose; a line ``{{NAME}}`` is replaced by the markdown
that ``uavsearch reproduce NAME`` wrote (``OUT/NAME/NAME.md``, its heading
dropped), followed by its pictures, which are copied to ``docs/reproduction/``.
So the tables in the docs are always the ones the command produced.

    python -m uavsearch.experiments.assemble OUT docs/reproduction.in.md docs/reproduction.md
"""

from __future__ import annotations

import re
import shutil
import sys
from pathlib import Path

from ..files import write_text

PLACEHOLDER = re.compile(r"^\{\{([a-z0-9-]+)\}\}$")


def section(out: Path, name: str, pictures: Path, link: str) -> str:
    md = (out / name / f"{name}.md").read_text().splitlines()
    body = "\n".join(line for line in md if not line.startswith("## ")).strip()
    pics = []
    for png in sorted((out / name).glob("*.png")):
        pictures.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(png, pictures / png.name)
        pics.append(f"![{png.stem}]({link}/{png.name})")
    return body + ("\n\n" + "\n\n".join(pics) if pics else "") + "\n"


def assemble(out: Path, template: Path, target: Path) -> str:
    pictures = target.parent / target.stem
    lines = []
    for line in template.read_text().splitlines():
        m = PLACEHOLDER.match(line.strip())
        lines.append(section(out, m.group(1), pictures, target.stem) if m else line)
    text = "\n".join(lines) + "\n"
    write_text(target, text)
    return text


if __name__ == "__main__":  # pragma: no cover - a maintainer's tool
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    assemble(Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]))
