site_name: curiousq
site_description: Zhao et al. (Symmetry 2025) rebuilt in pure NumPy with hand-written backprop
repo_url: ""
docs_dir: docs
strict: true
# a run in progress (curiousq reproduce) leaves lock and temporary files under docs/results
exclude_docs: |
  *.lock
  *.tmp

theme:
  name: material
  font: false  # system fonts: the site loads nothing from another host
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    primary: indigo

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

# MathJax is served by the site itself (javascripts/vendor/README.md): no CDN.
# Notebook pages with widgets also load javascripts/vendor/html-manager/embed.js
# (added by tools/site_hooks.py).
extra_javascript:
  - javascripts/mathjax.js
  - javascripts/vendor/mathjax/tex-mml-chtml.js
  - javascripts/figures.js
  - javascripts/tables.js

extra_css:
  - stylesheets/extra.css

hooks:
  - tools/mkdocs_hooks.py
  - tools/site_hooks.py

plugins:
  - search
  - glightbox:  # click a figure to see it at full size
      skip_classes: [no-lightbox]
  - mkdocs-jupyter:
      # tools/mkdocs_hooks.py executes every notebook first (a time limit per
      # cell, a retry when the kernel hangs, a cache keyed on the notebook and
      # the library); mkdocs-jupyter renders the executed copy
      execute: false
      include_source: true
      cache: false
      include: ["*.ipynb"]
  - mkdocstrings:
      handlers:
        python:
          options:
            # the docstrings' Sphinx roles and math, as Markdown (the files are untouched)
            extensions:
              - tools/docstring_markup.py:SphinxMarkup
            docstring_style: numpy
            show_source: true
            # module attributes (EQUATIONS, PRESETS...): their docstring, not their value
            show_attribute_values: false
            show_root_heading: true
            members_order: source
            merge_init_into_class: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Course: course.md
  - The paper: paper.md
  - Equation index: equations-index.md
  - Guide:
      - guide/gridworld.md
      - guide/maps.md
      - guide/equations.md
      - guide/tabular.md
      - guide/exploration.md
      - guide/nn.md
      - guide/replay.md
      - guide/curiosity.md
      - guide/agents.md
      - guide/planners.md
      - guide/learning-results.md
      - guide/reproduce.md
      - guide/testing-your-own.md
  - Notebooks:
      - notebooks/README.md
      - notebooks/00_gridworld.ipynb
      - notebooks/01_q_learning.ipynb
      - notebooks/02_double_q.ipynb
      - notebooks/03_neural_networks.ipynb
      - notebooks/04_exploration.ipynb
      - notebooks/05_prioritized_replay.ipynb
      - notebooks/06_dqn_to_dueling_double_dqn.ipynb
      - notebooks/07_curiosity.ipynb
      - notebooks/08_improved_agent.ipynb
      - notebooks/09_classical_planners.ipynb
      - notebooks/10_metaheuristics.ipynb
      - Reproducing the paper: notebooks/11_reproducing_the_paper.ipynb
      - Solutions:
          - notebooks/solutions/00_gridworld.ipynb
          - notebooks/solutions/01_q_learning.ipynb
          - notebooks/solutions/02_double_q.ipynb
          - notebooks/solutions/03_neural_networks.ipynb
          - notebooks/solutions/04_exploration.ipynb
          - notebooks/solutions/05_prioritized_replay.ipynb
          - notebooks/solutions/06_dqn_to_dueling_double_dqn.ipynb
          - notebooks/solutions/07_curiosity.ipynb
          - notebooks/solutions/08_improved_agent.ipynb
          - notebooks/solutions/09_classical_planners.ipynb
          - notebooks/solutions/10_metaheuristics.ipynb
          - notebooks/solutions/11_reproducing_the_paper.ipynb
  - API:
      - api/equations.md
      - api/rng.md
      - api/files.md
      - api/validate.md
      - api/exercises.md
      - api/testing.md
      - api/envs.md
      - api/nn.md
      - api/explore.md
      - api/replay.md
      - api/tabular.md
      - api/curiosity.md
      - api/agents.md
      - api/experiments.md
      - api/planners.md
      - api/widgets.md
