# The documentation site: `make docs` builds it into site/ with `mkdocs build --strict`
# (a broken link, a missing reference or any warning fails). Its pages are in docs/; the
# reference pages and the performance tables are generated at build time by
# tools/docs_reference.py from the code itself (the public names' docstrings, the argparse
# parsers, the manipulator file's declaration, docs/performance/*.json).
site_name: upu3
site_description: Kinematics and dynamics of the 3-UPU parallel manipulator (Staicu & Popa)
docs_dir: docs
site_dir: site
strict: true
# No site_url: every link stays relative, so the built folder opens from anywhere.
use_directory_urls: true
exclude_docs: |
  performance/*.json

theme:
  name: material
  # No web fonts: the site requests nothing outside itself (system fonts are used).
  font: false
  features:
    - navigation.tabs
    - navigation.sections
    - navigation.top
    - navigation.footer
    - search.highlight
    - content.code.copy
  palette:
    - scheme: default
      primary: indigo

extra_css:
  - stylesheets/reference.css

extra:
  generator: false  # no "Made with" link out of the site

hooks:
  - tools/docs_reference.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - A designer's session: tutorials/designer-session.md
      - Reproduce the paper: tutorials/reproduce-paper.md
  - How-to guides:
      - The manipulator file: how-to/manipulator-file.md
      - Trajectories: how-to/trajectories.md
      - Joint limits: how-to/limits.md
      - Workspace: how-to/workspace.md
      - Sizing the actuators: how-to/sizing.md
      - Cycle time: how-to/cycle-time.md
      - Stiffness, frequencies, clearance, buckling: how-to/stiffness.md
      - Results in Python: how-to/python-results.md
      - Plots and the report: how-to/plots-and-report.md
      - Forward kinematics: how-to/forward-kinematics.md
      - Simulation and the engines: how-to/simulation-and-engines.md
      - Sweeps: how-to/sweeps.md
      - Identification: how-to/identification.md
      - Bad input: how-to/bad-input.md
  - Reference:
      - Python API: reference/api.md
      - Which call to use when: reference/entry-points.md
      - Command line: reference/cli.md
      - Manipulator file: reference/manipulator-file.md
  - Theory: theory.md
  - Architecture: architecture.md
  - Performance: performance.md
  - Changelog: changelog.md
