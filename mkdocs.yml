# The documentation site: `make docs` builds it into site/ (warnings are errors).
# Nothing is fetched at build or view time: the theme's fonts are off, formulas are turned
# into MathML at build time (docs/hooks/pages.py), the search index is local.
site_name: parallelgrasp
site_description: A hand holding an object in a fingertip grasp, studied as a parallel robot.
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
exclude_docs: |
  hooks/

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks/pages.py

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_options:
              warn_missing_types: false  # numba kernels and duck-typed streams stay unannotated
              warn_unknown_params: false  # the house style documents 'a, b: ...' together
            show_source: true
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            show_if_no_docstring: true
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorial: tutorial.md
  - Reproducing the paper: reproduction.md
  - Commands: commands.md
  - Guides:
      - The model and its conventions: model.md
      - Statics and contact models: statics.md
      - Design search: explore.md
      - Stiffness and stability: stiffness.md
      - Robust grasps: robust.md
      - Moving the object: manipulation.md
      - Simulating the grasp: simulate.md
      - Real hands: hands.md
      - Sidecar files: sidecar.md
      - Geometry synthesis: synthesize.md
      - The grasp viewer: viewer.md
      - Figures: figures.md
      - What input is refused: input.md
      - Development and speed: development.md
  # the API reference's pages are added by docs/hooks/pages.py, one per public package
