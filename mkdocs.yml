# The docs site: the guides of docs/ and the API reference from the docstrings (docs/api/).
# `make docs` builds it into site/; tests/test_docs_site.py builds it with --strict.
site_name: evorobo
site_description: A workbench for evolutionary robotics
docs_dir: docs
site_dir: site
# plain file links (page.html), so that the built site also opens from the file system
use_directory_urls: false
# the studies' stored tables (docs/figures/**/*.md): pages the guides link to, not in the nav
not_in_nav: |
  /figures/
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Install: install.md
  - Tutorial: tutorial.md
  - Strategies:
      - Overview: strategies.md
      - CMA-ES: cmaes.md
      - MAP-Elites: map-elites.md
      - NSGA-II: nsga2.md
  - Callbacks and loggers: loggers.md
  - Architecture: architecture.md
  - Studies:
      - Memory: memory-study.md
      - Symmetry: symmetry-study.md
      - The pursuit model: pursuit-model.md
      - Modular robots: modular-study.md
  - Reliability: reliability.md
  - Scaling: scaling.md
  - Config keys: config-keys.md
  - API reference:
      - Overview: api/index.md
      - Tasks: api/tasks.md
      - Configs and runs: api/runs.md
      - Evolution and strategies: api/evolve.md
      - AskTell: api/asktell.md
      - Callbacks and loggers: api/callbacks.md
      - Store: api/store.md
      - Report: api/report.md
      - Genomes: api/genomes.md
      - Statistics: api/stats.md
markdown_extensions:
  - tables
  - fenced_code
  - toc:
      permalink: true
      # GitHub's rule (lower case, punctuation dropped, spaces to hyphens, no collapsing), so
      # that one `page.md#anchor` works on GitHub and on the site (tests/test_docs_links.py).
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_options:
              # the docstrings' Args name untyped parameters in prose
              warn_missing_types: false
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            members_order: source
            separate_signature: true
            show_signature_annotations: true
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 3
# Every link and anchor must lead somewhere (`mkdocs build --strict` fails on these warnings).
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
