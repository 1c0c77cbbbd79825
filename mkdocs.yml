site_name: segslip
site_description: Running gaits of spring-legged robots, what they cost, and which leg to build.
docs_dir: docs
strict: true
# the docs are read offline: no external fonts, no edit links, nothing fetched at build time
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Getting started: index.md
  - Tutorial: tutorial.md
  - From design to simulator: simulator.md
  - The model: model.md
  - Validation: validation.md
  - Explore: explore.md
  - Gallery: gallery.md
  - Extending segslip: extending.md
  - CLI reference: cli.md
  - API reference: api.md
  - Adding a leg kind: extending-legs.md
  - Adding a CLI command: extending-cli.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - attr_list
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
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
            show_root_full_path: false
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
            show_bases: false
            docstring_options:
              warn_missing_types: false
              warn_unknown_params: false
extra_javascript:
  - javascripts/mathjax-config.js
  - javascripts/mathjax/tex-chtml.js
exclude_docs: |
  javascripts/mathjax/README.md
  _hooks/
hooks:
  - docs/_hooks/cli_reference.py
