"""Ship the repository's notebooks, and the stored results they load, inside the package.

Everything else about the package is in ``pyproject.toml``. The notebooks stay
in the repository's ``notebooks/`` folder; building a wheel (``pip install .``)
copies them into the built package as ``curiousq/notebooks/``, so that
``curiousq notebooks DIR`` (see ``curiousq/notebook_files.py``) can hand them
to a user who has no clone. Notebooks 08 and 11 show stored full-budget runs
from ``docs/results/``; the part they read (:data:`RESULTS`, about 5 MB of
JSON, under 1 MB in the wheel, and three figures) is copied as
``curiousq/results/``, where ``curiousq.notebook_files.stored_results`` finds
it. An editable install (``pip install -e .``) reads both from the clone.
"""

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
NOTEBOOKS = ROOT / "notebooks"
DOCS_RESULTS = ROOT / "docs" / "results"
# glob patterns under docs/results/ (MANIFEST.in lists the same files for the sdist)
RESULTS = [
    "ablation/*.json",
    "reproduce/run.json",
    "reproduce/records/**/*.json",
    "reproduce/figures/paths_30x30.png",
    "reproduce/figures/fig14_mean_length.png",
    "reproduce/figures/fig15_cumulative_reward.png",
]


class BuildWithNotebooks(build_py):
    def run(self):
        super().run()
        if self.editable_mode:
            return
        notebooks = [p for p in NOTEBOOKS.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts]
        if not notebooks:
            raise FileNotFoundError(f"no notebooks in {NOTEBOOKS} to ship in the package")
        self.copy_tree_of(notebooks, NOTEBOOKS, "notebooks")
        for pattern in RESULTS:
            found = sorted(DOCS_RESULTS.glob(pattern))
            if not found:
                raise FileNotFoundError(f"no {pattern} in {DOCS_RESULTS} to ship in the package")
            self.copy_tree_of(found, DOCS_RESULTS, "results")

    def copy_tree_of(self, files, source_root, target_name):
        target = Path(self.build_lib) / "curiousq" / target_name
        for path in files:
            out = target / path.relative_to(source_root)
            out.parent.mkdir(parents=True, exist_ok=True)
            self.copy_file(str(path), str(out))


setup(cmdclass={"build_py": BuildWithNotebooks})
