"""Users have no ``shared/`` folder: nothing they read may point to one."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_no_file_users_read_cites_shared():
    offenders = []
    for folder in ("curiousq", "docs", "notebooks"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix not in (".py", ".md", ".ipynb") or "vendor" in path.parts:
                continue
            if "shared/" in path.read_text(encoding="utf-8", errors="replace"):
                offenders.append(str(path.relative_to(ROOT)))
    assert offenders == []
