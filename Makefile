# Two commands on a fresh machine: `make book` and `make test`.
# Both create .venv/ (if missing) with the toolchain pinned in pyproject.toml [book].

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
NOTEBOOKS := $(wildcard book/*.ipynb)
# One BLAS thread per process: the book's matrices are small (at most tens of states,
# batched over drives), where threads only add overhead, and two pytest workers with
# two threads each on a 2-core machine made batched expm 40x slower.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MKL_NUM_THREADS := 1
# Bytecode caches are what makes a rerun warm (pytest's rewritten test modules too); an
# environment that turns them off would pay the compilation on every run.
unexport PYTHONDONTWRITEBYTECODE
# matplotlib's font cache, per clone: the per-user one is shared by every clone and venv
# and can go stale (one here listed none of matplotlib's own fonts), and then every
# mathtext label prints findfont warnings into the pages.
export MPLCONFIGDIR := $(CURDIR)/$(VENV)/matplotlib

# Every Python process of `make test` and `make book` (pytest, its workers, each
# chapter's kernel) loads tests/audit/sitecustomize.py: an audit hook that refuses to
# open or list anything beside the repository (tests/test_self_contained.py).
AUDIT := PYTHONPATH=$(CURDIR)/tests/audit$(if $(PYTHONPATH),:$(PYTHONPATH)) \
  ADAPTIVE_SERVO_ROOT=$(CURDIR)

.PHONY: book test unit nbval strip clean venv bench check-html bench-scale pdf firmware

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[book]'
	touch $(STAMP)

# Execute every chapter and build the HTML book; Sphinx warnings are errors.  Then the
# downloads the "How this book works" page links (book/_ext/coursepack.py): the
# package's wheel and sdist, and the course pack (every chapter as a student and a
# teacher notebook, from the values this build computed, with the data they read) in
# _build/html/_downloads/coursepack/.
book: $(STAMP)
	$(AUDIT) $(BIN)/jupyter-book build . -W -n --keep-going
	$(AUDIT) $(BIN)/python book/_ext/coursepack.py _build
	@echo "book: $(CURDIR)/_build/html/index.html"

# Unit tests and every chapter executed by nbval (asserts inside the cells are the
# checks), in one session on two workers: --dist loadscope keeps each notebook's cells,
# and each test module, on one worker in order (nbval's advice for xdist), and units go
# out longest first (conftest.py).  The chapters' kernels are forked from a process that
# has imported the package once (tests/warm_kernels/); KERNEL=--nbval-current-env
# starts a cold kernel per chapter instead.
WORKERS ?= 2
KERNEL ?= --nbval-kernel-name adaptive-servo-warm
test: $(STAMP)
	$(AUDIT) $(BIN)/python -m pytest -n $(WORKERS) --dist loadscope --no-loadscope-reorder \
	  --nbval-lax $(KERNEL) tests/ $(NOTEBOOKS)

# The firmware checks that need the optional [firmware] extra: the fixed-point biquads
# against ARM's CMSIS-DSP bit for bit (tests/test_cmsis_oracle.py skips without it, so
# `make test` stays free of its three-minute source build), and the C firmware
# (tests/test_firmware_c.py, also part of `make test`) against the same model.
firmware: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[book,firmware]'
	$(AUDIT) ADAPTIVE_SERVO_REQUIRE_CMSIS=1 $(BIN)/python -m pytest -rs \
	  tests/test_cmsis_oracle.py tests/test_firmware_c.py

unit: $(STAMP)
	$(BIN)/python -m pytest tests/

nbval: $(STAMP)
	$(BIN)/python -m pytest --nbval-lax $(KERNEL) $(NOTEBOOKS)

# Remove outputs and execution counts from every chapter before committing.
strip: $(STAMP)
	$(BIN)/nbstripout --keep-id $(NOTEBOOKS)

clean:
	rm -rf _build .pytest_cache

# Timing figures (printed, never asserted): kernels against Python, padasip and C,
# then the book and `make test`, chapter by chapter.
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[book,bench]'
	$(BIN)/python benchmarks/bench_kernels.py
	$(BIN)/python benchmarks/time_chapters.py

# Fleet cost against size (10^2 ... 10^6 drives) in process and on a 2-worker dask
# LocalCluster (the optional [scale] extra); minutes of CPU, never part of `make test`.
bench-scale: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[book,scale]'
	$(BIN)/python benchmarks/fleet_scaling.py

# Open every built page in headless Chromium: fails on JavaScript errors, images that do
# not load and unrendered math; screenshots go to _build/screenshots/.  Installs
# Debian's chromium and chromium-driver when they are missing (needs root, as in CI).
check-html: book
	$(BIN)/python -m pip install --quiet -e '.[book,check]'
	test -x /usr/bin/chromium -a -x /usr/bin/chromedriver || \
	  (apt-get update -qq && apt-get install -y -qq chromium chromium-driver)
	$(BIN)/python .ci/check_html.py

# The whole book as one PDF, _build/pdf/book.pdf, and a student edition without the
# solutions, _build/pdf/book-student.pdf: Jupyter Book's LaTeX builder with XeLaTeX
# (book/_ext/pdf_edition.py: the paper's equation tags, numbering as in the HTML, the
# student edition).  Each edition executes the chapters in its own build folder.  Then
# .ci/check_pdf.py: missing figures, "??", overfull lines, no solutions for students;
# page PNGs in _build/pdf/pages/.  Installs Debian's TeX Live and poppler-utils when
# missing (needs root, as in CI).
PDF_PACKAGES := texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended \
  texlive-fonts-extra texlive-xetex latexmk xindy fonts-freefont-otf poppler-utils
pdf: $(STAMP)
	dpkg -s $(PDF_PACKAGES) >/dev/null 2>&1 || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(PDF_PACKAGES))
	rm -rf _build/pdf
	for edition in teacher student; do \
	  ADAPTIVE_SERVO_EDITION=$$edition $(BIN)/jupyter-book build . --builder pdflatex \
	    --path-output _build/pdf/$$edition || exit 1; \
	done
	cp _build/pdf/teacher/_build/latex/book.pdf _build/pdf/book.pdf
	cp _build/pdf/student/_build/latex/book.pdf _build/pdf/book-student.pdf
	$(BIN)/python .ci/check_pdf.py
	@echo "pdf: $(CURDIR)/_build/pdf/book.pdf and book-student.pdf"
