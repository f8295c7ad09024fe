"""Ship the repository's notebooks inside the package (as ``curiousq/notebooks/``).

Everything else about the package is in ``pyproject.toml``. The notebooks stay
in the repository's ``notebooks/`` folder; building a wheel (``pip install .``)
copies them into the built package, so that ``curiousq notebooks DIR`` (see
``curiousq/notebook_files.py``) can hand them to a user who has no clone. An
editable install (``pip install -e .``) reads them from ``notebooks/`` itself.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

NOTEBOOKS = Path(__file__).resolve().parent / "notebooks"


class BuildWithNotebooks(build_py):
    def run(self):
        super().run()
        if self.editable_mode:
            return
        notebooks = [p for p in NOTEBOOKS.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts]
        if not notebooks:
            raise FileNotFoundError(f"no notebooks in {NOTEBOOKS} to ship in the package")
        target = Path(self.build_lib) / "curiousq" / "notebooks"
        for notebook in notebooks:
            out = target / notebook.relative_to(NOTEBOOKS)
            out.parent.mkdir(parents=True, exist_ok=True)
            self.copy_file(str(notebook), str(out))


setup(cmdclass={"build_py": BuildWithNotebooks})
