# Jupyter Book 1 configuration: built from the repository root by `make book`.
title: "Adaptive servo: LMS notch tuning and FXLMS compensation, reproduced"
author: adaptive-servo-book developers
copyright: "2026"

only_build_toc_files: true
exclude_patterns:
  - .venv
  - _build
  - .pytest_cache
  - "**/.ipynb_checkpoints"
  - src
  - tests
  - benchmarks
  - README.md
  - book/_ext
  - book/_static

execute:
  execute_notebooks: force
  timeout: 120
  allow_errors: false
  stderr_output: show

bibtex_bibfiles:
  - book/references.bib

repository:
  url: https://github.com/adaptive-servo-book/adaptive-servo-book
  path_to_book: .
  branch: main

html:
  use_repository_button: true
  use_issues_button: true
  use_edit_page_button: false

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
    - deflist

sphinx:
  extra_extensions:
    - sphinx_exercise
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
    - sphinx-mathjax-offline
  local_extensions:
    theme_fixes: book/_ext
    status_table: book/_ext
  config:
    autodoc_member_order: bysource
    autodoc_typehints: none
    napoleon_numpy_docstring: true
    nitpick_ignore_regex:
      - ["py:class", ".*"]
      - ["py:obj", ".*"]
    nb_execution_raise_on_error: true
    bibtex_reference_style: author_year
    html_show_copyright: true
    html_static_path: ["book/_static"]
    html_css_files: ["book.css"]
