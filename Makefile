# make demo : build everything into .venv and run the main job on the example data
# make test : cargo tests of the workspace + the pytest suite (after building the docs)
# make docs : the documentation site into docs/_build/html (open docs/_build/html/index.html)
# Needs only python3 (with venv) and cargo; dependencies come from the package registries.

PYTHON ?= python3
VENV   := .venv
PY     := $(CURDIR)/$(VENV)/bin/python
# Build the extension and run cargo against the venv's interpreter (one pyo3 configuration).
export PYO3_PYTHON := $(PY)

# The main job: the report reproducing the paper (DEMO_OUT/index.html), then the eval examples.
DEMO_OUT := out/demo
DEMO_CMD  = $(VENV)/bin/quatcurve paper --out $(DEMO_OUT) && \
            $(VENV)/bin/quatcurve eval examples/keyframes.csv --curve bspline --samples 400 \
              --out $(DEMO_OUT)/bspline.csv --plot $(DEMO_OUT)/bspline.png && \
            $(VENV)/bin/quatcurve eval examples/keyframes.json --curve slerp --samples 400 \
              --out $(DEMO_OUT)/slerp.csv --plot $(DEMO_OUT)/slerp.png

.PHONY: all demo test fuzz build venv web chromium clean-venv docs

all: test

$(VENV)/.deps: requirements-dev.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip >/dev/null
	$(PY) -m pip install -r requirements-dev.txt
	touch $@

venv: $(VENV)/.deps

# The JavaScript tools of web/package-lock.json (the Khronos glTF validator the tests run on every
# glTF file they write; three.js and esbuild for the viewer page), installed by npm ci only when
# the lockfile changes; then three.js + web/viewer.js bundled into the package for `quatcurve view`.
WEB_STAMP := web/node_modules/.npm-ci-done
VIEWER_JS := python/quatcurve/_viewer/viewer.js

$(WEB_STAMP): web/package-lock.json web/package.json
	@command -v npm >/dev/null || { echo "make: npm not found: the tests need node and npm (Debian: apt-get install nodejs npm)" >&2; exit 1; }
	cd web && npm ci --ignore-scripts --no-audit --no-fund
	touch $@

$(VIEWER_JS): web/viewer.js $(WEB_STAMP)
	mkdir -p $(dir $@)
	web/node_modules/.bin/esbuild web/viewer.js --bundle --minify --format=iife --target=es2020 --outfile=$@

web: $(VIEWER_JS)

# Headless Chromium for tests/test_viewer.py (Debian's package; installed when missing).
chromium:
	command -v chromium >/dev/null || (apt-get update && apt-get install -y chromium)

# Release build of the Rust extension, installed (editable Python sources) into the venv.
build: venv web
	VIRTUAL_ENV=$(CURDIR)/$(VENV) $(VENV)/bin/maturin develop --release

# The property tests draw from a fixed seed here (the same cases every run); `make fuzz` is the long,
# freshly seeded run of the same suites.
PROPTEST_SEED := 20261216

test: build chromium docs
	PROPTEST_RNG_SEED=$(PROPTEST_SEED) cargo test --workspace
	cargo test -p quatcurve --features rayon --test batch
	$(PY) -m pytest -q tests/

fuzz: build
	PROPTEST_CASES=4096 cargo test -p quatcurve --release --test proptest_no_panic --test proptest_curves
	QUATCURVE_FUZZ=long $(PY) -m pytest -q tests/test_fuzz_api.py tests/test_fuzz_files.py tests/test_fuzz_keyframes.py

demo: build
	mkdir -p $(DEMO_OUT)
	$(DEMO_CMD)
	@echo "demo outputs written to: $(CURDIR)/$(DEMO_OUT) (open $(CURDIR)/$(DEMO_OUT)/index.html)"

# The documentation site: Sphinx (warnings are errors: numpydoc validation, broken references,
# failing gallery examples; -E: every page is read again, so no warning hides in a cached page),
# then the Rust crate's cargo doc copied in as rust/ (linked from the site; rust/index.html, which
# rustdoc's own pages link to, forwards to the crate).
DOCS_HTML := docs/_build/html
CARGO_DOC := $(or $(CARGO_TARGET_DIR),target)/doc

docs: build
	RUSTDOCFLAGS="-D warnings" cargo doc -p quatcurve --no-deps
	$(PY) -m sphinx -E -W --keep-going -b html docs $(DOCS_HTML)
	rm -rf $(DOCS_HTML)/rust && cp -r $(CARGO_DOC) $(DOCS_HTML)/rust
	printf '%s\n' '<!DOCTYPE html><meta charset="utf-8"><title>quatcurve (Rust)</title>' \
	  '<meta http-equiv="refresh" content="0; url=quatcurve/index.html"><a href="quatcurve/index.html">quatcurve</a>' \
	  > $(DOCS_HTML)/rust/index.html
	@echo "docs written to: $(CURDIR)/$(DOCS_HTML)/index.html"

clean-venv:
	rm -rf $(VENV)
